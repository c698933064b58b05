#version 430 core
// The fast path's first pass (docs/spec.md §14): the per-frame impulse table of a window of
// cells, sorted by sub-cell (table_layout.glsl). One invocation per cell, two runs:
//   TABLE_PASS 0 — counts[j] for the TABLE_SUB² sub-cells j of the cell;
//   TABLE_PASS 1 — with counts replaced by their exclusive prefix sums (the host's), each
//                  impulse at its sub-cell's offset plus its rank there (stream order).
// Cell i of the window is u_cell + u_tableOrigin + (i mod W, i div W); its seed, count and
// draws are gaborCellSum4's, so the table holds exactly the impulses the quad path regenerates.
layout(local_size_x = 64) in;

#include "previewer_uniforms.glsl"
#define GABOR_TABLE u_table
#define GABOR_DERIVATIVES 0  // no dFdx in a compute shader
#include "gabor.glsl"
#include "scene_params.glsl"
#include "table_layout.glsl"

#ifndef TABLE_PASS
#define TABLE_PASS 0
#endif
#define TABLE_SUBS (TABLE_SUB * TABLE_SUB)

layout(std430, binding = 0) buffer Cells { uint cells[]; };        // counts, then offsets
layout(std430, binding = 1) writeonly buffer Impulses { vec4 impulses[]; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= uint(u_tableSize.x * u_tableSize.y)) return;
    GaborParams g = gaborUniformParams();
    ivec2 local = ivec2(int(i) % u_tableSize.x, int(i) / u_tableSize.x);
    uint x = gaborSeed(u_cell + u_tableOrigin + local, g);
    int n = gaborPoisson(x, g.parts, g.threshold);
    uint rank[TABLE_SUBS];                           // impulses so far per sub-cell
    for (int j = 0; j < TABLE_SUBS; j++) rank[j] = 0u;
    for (int k = 0; k < n; k++) {
        GaborImpulse impulse = gaborDraw(x, g);      // the stream's draws, in order
        vec2 direction; float phase;
        gaborCarrier(impulse, g, direction, phase);
        vec2 xi = impulse.xi; float w = impulse.w;
        ivec2 s = min(ivec2(xi * float(TABLE_SUB)), ivec2(TABLE_SUB - 1));
        uint sub = tableSubCell(local, xi);
#if TABLE_PASS == 1
        uint at = cells[sub] + rank[s.y * TABLE_SUB + s.x];
        impulses[TABLE_STRIDE * at] = vec4(xi, w, phase);
        impulses[TABLE_STRIDE * at + 1u] = vec4(direction, vec2(local));
#endif
        rank[s.y * TABLE_SUB + s.x] += 1u;
    }
#if TABLE_PASS == 0
    for (int j = 0; j < TABLE_SUBS; j++)
        cells[tableSubCell(local, (vec2(j % TABLE_SUB, j / TABLE_SUB) + 0.5) / float(TABLE_SUB))]
            = rank[j];
#endif
}
