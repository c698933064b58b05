#version 430 core
// The fast path's noise (docs/spec.md §14): gaborNoise4's quads (2×2 pixels per fragment,
// .rgba = top-left, top-right, bottom-left, bottom-right) summed from the per-frame impulse
// table (table_build.comp) by loop bounds: for each row of sub-cells the kernels' reach
// crosses, the one range of sub-cells within reach of the quad — about π + 1 cells of
// impulses instead of the 9 to 16 cells gaborNoise4 regenerates. Each impulse's offset is
// formed as gaborCellSum4 forms it, so the same impulses pass the |d| < 1 test with the same
// kernel values; only the order of the sums differs (rows of sub-cells, not cells).
#include "previewer_uniforms.glsl"
#define GABOR_TABLE u_table
#include "gabor.glsl"
#include "scene_params.glsl"
#include "table_layout.glsl"

layout(std430, binding = 0) readonly buffer Cells { uint offsets[]; };   // sub-cells + 1 bounds
layout(std430, binding = 1) readonly buffer Impulses { vec4 impulses[]; };

out vec4 fragColor;

#define TABLE_SLACK 1e-3  // cell units added to each reach: float rounding never drops one

// the impulses k = start … stop − 1 at the quad's points dx, dy (cell units from the own cell,
// whose window coordinates are `local`)
vec4 tableRange(vec4 dx, vec4 dy, ivec2 local, uint start, uint stop, GaborParams g) {
    vec4 sum = vec4(0.0);
    for (uint k = start; k < stop; k++) {
        vec4 a = impulses[TABLE_STRIDE * k];         // xi, w, phase
        vec4 b = impulses[TABLE_STRIDE * k + 1u];    // direction, its cell
        vec2 o = b.zw - vec2(local);                 // its cell relative to the own cell
        vec4 ox = dx - o.x, oy = dy - o.y;           // gaborNoise4's dx - o.x, dy - o.y
        for (int i = 0; i < 4; i++) {
            vec2 d = gaborToRadius(vec2(ox[i], oy[i]) - a.xy, g);
            float d2 = dot(d, d);
            if (d2 < 1.0) sum[i] += a.z * gaborKernelCell(d, d2, b.xy, a.w, g);  // truncated
        }
    }
    return sum;
}

vec4 tableNoise4(vec2 q, vec2 s, GaborParams g) {
    GaborQuad quad = gaborQuad(q, s, ivec2(0));
    vec4 dx = quad.dx, dy = quad.dy;
    ivec2 local = quad.base - u_tableOrigin;         // the own cell in the table's window
    vec2 lo = quad.lo, hi = quad.hi;
    vec2 reach = 1.0 / g.reach + TABLE_SLACK;        // the kernel radius in cell units
    float sub = float(TABLE_SUB);
    int wide = u_tableSize.x * TABLE_SUB;
    int first = int(floor((lo.y - reach.y) * sub)), last = int(floor((hi.y + reach.y) * sub));
    vec4 sum = vec4(0.0);
    for (int r = first; r <= last; r++) {
        float gap = max(max(float(r) / sub - hi.y, lo.y - float(r + 1) / sub), 0.0) * g.reach.y;
        float half_ = sqrt(max(1.0 - gap * gap, 0.0)) / g.reach.x + TABLE_SLACK;
        int row = clamp(local.y * TABLE_SUB + r, 0, u_tableSize.y * TABLE_SUB - 1);
        int c0 = clamp(local.x * TABLE_SUB + int(floor((lo.x - half_) * sub)), 0, wide - 1);
        int c1 = clamp(local.x * TABLE_SUB + int(floor((hi.x + half_) * sub)), 0, wide - 1);
        sum += tableRange(dx, dy, local, offsets[row * wide + c0], offsets[row * wide + c1 + 1],
                          g);
    }
    return sum;
}

void main() {
    vec2 pixel = 2.0 * floor(gl_FragCoord.xy) + u_pixelOrigin;  // as render.frag's quads
    vec2 step = vec2(u_cellStep.x, -u_cellStep.y);
    fragColor = tableNoise4(u_frac + pixel * u_cellStep, step, gaborUniformParams());
}
