#version 430 core
// The fast path's noise (docs/spec.md §14): gaborNoise4's quads (2×2 pixels per fragment,
// .rgba = top-left, top-right, bottom-left, bottom-right), each cell's impulses read from the
// per-frame impulse table (table_build.comp) between the cell's loop bounds instead of being
// regenerated. The same cells, impulses, kernels and order of sums as gaborNoise4 and
// gaborCell4: the quad path's noise bit for bit, without its generator.
#include "previewer_uniforms.glsl"
#define GABOR_TABLE u_table
#include "gabor.glsl"
#include "scene_params.glsl"
#include "table_layout.glsl"

layout(std430, binding = 0) readonly buffer Cells { uint offsets[]; };   // count + 1 bounds
layout(std430, binding = 1) readonly buffer Impulses { vec4 impulses[]; };

out vec4 fragColor;

// gaborCell4 over table cell `index`: dx, dy = points - cell corner (cell units)
vec4 tableCell4(vec4 dx, vec4 dy, uint index, GaborParams g, bool near) {
    uint start = offsets[index];
    uint stop = near ? offsets[index + 1u] : start;  // an out-of-reach cell: an empty range
    vec4 sum = vec4(0.0);
    for (uint k = start; k < stop; k++) {
        vec4 a = impulses[TABLE_STRIDE * k];         // xi, w, phase
        vec2 direction = impulses[TABLE_STRIDE * k + 1u].xy;
        for (int i = 0; i < 4; i++) {
            vec2 d = gaborToRadius(vec2(dx[i], dy[i]) - a.xy, g);
            float d2 = dot(d, d);
            if (d2 < 1.0) sum[i] += a.z * gaborKernelCell(d, d2, direction, a.w, g);  // truncated
        }
    }
    return sum;
}

// gaborNoise4 with the table: q, s and the cells exactly as there
vec4 tableNoise4(vec2 q, vec2 s, GaborParams g) {
    vec2 low = min(q, q + s);
    vec2 own = floor(low);
    vec4 dx = vec4(q.x, q.x + s.x, q.x, q.x + s.x) - own.x;
    vec4 dy = vec4(q.y, q.y, q.y + s.y, q.y + s.y) - own.y;
    ivec2 reach = ivec2(floor(max(q, q + s) - own)) + 1;
    ivec2 local = ivec2(own) - u_tableOrigin;        // the own cell in the table's window
    vec2 lo = vec2(min(dx.x, dx.y), min(dy.x, dy.z));
    vec2 hi = vec2(max(dx.x, dx.y), max(dy.x, dy.z));
    vec4 sum = vec4(0.0);
    for (int dj = -1; dj <= reach.y; dj++)
    for (int di = -1; di <= reach.x; di++) {
        vec2 o = vec2(float(di), float(dj));
        vec2 gap = gaborToRadius(max(max(o - hi, lo - o - 1.0), 0.0), g);
        ivec2 c = clamp(local + ivec2(di, dj), ivec2(0), u_tableSize - 1);
        sum += tableCell4(dx - o.x, dy - o.y, uint(c.y * u_tableSize.x + c.x), g,
                          dot(gap, gap) < 1.0);
    }
    return sum;
}

void main() {
    vec2 pixel = 2.0 * floor(gl_FragCoord.xy) + u_pixelOrigin;  // as render.frag's quads
    vec2 step = vec2(u_cellStep.x, -u_cellStep.y);
    fragColor = tableNoise4(u_frac + pixel * u_cellStep, step, sceneParams());
}
