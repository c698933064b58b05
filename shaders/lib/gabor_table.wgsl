/*
contributors: gabor-viewer authors
description: |
    The spectrum table of gabor_params.glsl and gabor_stream.glsl in WGSL: each kernel's
    frequency vector is an atom of a table, drawn by weight from the impulse's 5th draw (the
    inverse CDF by a binary search), and the variance averages the carrier term over the atoms.
    This file replaces the block "spectrum table: none" of gabor.wgsl (WGSL has no
    preprocessor); `gabor snippet --target wgsl --mode spectrum-table` does so.
use:
    - fn gaborTableIndex(u: f32) -> i32: the row a draw u in [0, 1) picks
    - fn gaborAtom(x: ptr<function, u32>, g: GaborParams) -> vec2<f32>
    - fn gaborTableCarrier(g: GaborParams) -> f32
options:
    - GABOR_TABLE_SIZE: rows of the table, a power of two up to 256 (a `const` below: 128, as
          `gabor render`'s). The includer declares `gaborTable: array<vec4<f32>,
          GABOR_TABLE_SIZE>` in any address space (a uniform or storage binding, or a private
          var): row j = (Fx, Fy, c_j, 0), F in cycles/px, c_j the cumulative probability of
          atoms 0 ... j, rising, with the last atom's and the padding's c = 2
examples:
    - @group(0) @binding(1) var<uniform> gaborTable: array<vec4<f32>, GABOR_TABLE_SIZE>;
license: MIT
*/

// ---- spectrum table: gabor_table.wgsl ----
const GABOR_TABLE_SIZE: i32 = 128;

// the row a draw u picks: the first j with u < c_j, i.e. the number of rows with c_j <= u
// (c rises), by a binary search of one step per bit
fn gaborTableIndex(u: f32) -> i32 {
    var low = 0;
    for (var s = GABOR_TABLE_SIZE / 2; s >= 1; s /= 2) {
        low += select(0, s, u >= gaborTable[low + s - 1].z);
    }
    return low;
}

// the frequency vector of the next impulse's kernel in spectrum-table mode, cycles/px: the
// atom its 5th draw picks (drawn in that mode only; other modes get (0, 0) and draw nothing)
fn gaborAtom(x: ptr<function, u32>, g: GaborParams) -> vec2<f32> {
    if (!gaborIsTable(g)) { return vec2<f32>(0.0); }
    return gaborTable[gaborTableIndex(gaborUniform(x))].xy;
}

// E[exp(-2 pi |F|^2 / a^2)] over the atoms by weight, p_j = min(c_j, 1) - min(c_(j-1), 1)
fn gaborTableCarrier(g: GaborParams) -> f32 {
    var sum = 0.0;
    var below = 0.0;
    for (var j = 0; j < GABOR_TABLE_SIZE; j++) {
        let c = min(gaborTable[j].z, 1.0);
        let F = gaborTable[j].xy;
        sum += (c - below) * exp(-2.0 * GABOR_PI * dot(F, F) / (g.a * g.a));
        below = c;
    }
    return sum;
}
// ---- end of the spectrum table ----
