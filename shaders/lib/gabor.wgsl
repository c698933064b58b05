/*
contributors: gabor-viewer authors
description: |
    Gabor noise by sparse convolution (gabor.glsl) in WGSL, for WebGPU: the port of
    gabor_params.glsl, gabor_stream.glsl, gabor_footprint.glsl, the sums of gabor_noise.glsl
    (unfiltered and filtered), gabor_filtered.glsl and gabor_signal.glsl, function by function
    and in the same order, so that the two read side by side. The stream (seed, LCG, Poisson count, draw order) is bit-exact with the GLSL and with
    the numpy twin viewer/core/l09/reference.py. WGSL has no preprocessor and no overloading:
    the options of the GLSL are run-time values here (the mode in g.mode, the tileable grid in
    g.period), the constants are `const` declarations, and the overloads carry their argument
    in their name (gaborNoiseAt for gaborNoise(p, g), gaborComplexAt for gaborComplex(p, g),
    gaborNoiseFilteredAt for gaborNoiseFiltered(p, g), gaborFilteredLobes for
    gaborFilteredCarrier(F, h, g), gaborFilterVariance for gaborVarianceFiltered(h, g)); out
    parameters are ptr<function, T>.
    `gabor snippet --target wgsl` appends an example entry point whose parameters are
    `override` constants (docs/snippet.md).
use:
    - fn gaborParams(K: f32, a: f32, F0: f32, omega0: f32, impulses: f32, mode: i32,
          offset: u32) -> GaborParams
    - fn gaborBandLimits(g: GaborParams, F0min: f32, F0max: f32, omegaMin: f32,
          omegaMax: f32) -> GaborParams
    - fn gaborPeriodic(g: GaborParams, period: vec2<i32>, cell: vec2<f32>) -> GaborParams
    - fn gaborNoise(q: vec2<f32>, cell: vec2<i32>, g: GaborParams) -> f32
          q in cell units (px / g.cell) relative to the integer cell `cell` (exact at any
          distance); gaborNoiseAt(p, g) takes p in px for |p| < ~1e5
    - fn gaborComplex(q: vec2<f32>, cell: vec2<i32>, g: GaborParams) -> vec2<f32>
          the complex sum S = (Re, Im) of docs/spec.md §10
    - fn gaborVariance(g: GaborParams) -> f32, gaborSignalDisplay(S, signal, profile, duty, g)
    - fn gaborNoiseFiltered(q: vec2<f32>, cell: vec2<i32>, J: mat2x2<f32>, s: f32,
          g: GaborParams) -> f32
          the noise averaged over a Gaussian pixel of s output px, J = d(noise px)/d(output
          px) (at zoom z, I / z); gaborComplexFiltered the same for S; gaborNoiseFilteredAt(p,
          g) takes J from dpdx/dpdy of p (px; fragment stage)
    - fn gaborNoiseFootprint(q, cell, S: mat2x2<f32>, g) -> f32, gaborFootprint(J, s),
          gaborVarianceFiltered(J, s, g): the same for a footprint covariance S, and its
          closed-form variance
options:
    - GABOR_CUTOFF, GABOR_POISSON_CHUNK: `const` declarations below (0.05, 64.0)
    - GABOR_KERNEL_WINDOW: a `const` below: 0 the kernels truncated at the radius, 1 their
          envelope tapered smoothly to 0 over 0.8 r ... r (gaborKernelWindow), the variances
          scaled by GABOR_WINDOW_ENERGY (`gabor snippet --kernel-window smooth` sets it to 1)
    - GABOR_FILTER_CELLS, GABOR_FILTER_WIDTH, GABOR_FILTER_FLOOR, GABOR_FILTER_QUADRATURE:
          `const` declarations (2, 0.5, 1e-3, 16), gabor_filtered.glsl's options
    - GABOR_ANISOTROPIC, GABOR_ISOTROPIC, GABOR_BAND_LIMITED: values of the mode argument (0, 1,
          2); the quad sums are GLSL only
    - GABOR_SPECTRUM_TABLE: the mode value 3, on where the block "spectrum table: none" below is
          replaced by gabor_table.wgsl (`gabor snippet --mode spectrum-table` does), whose
          includer declares the table gaborTable (the filtered sums take it too)
examples:
    - let n = gaborNoiseAt(pos.xy, gaborParams(1.0, 0.05, 0.0625, 0.785398, 64.0,
          GABOR_ANISOTROPIC, 0u));
license: MIT
*/

// ---- gabor_params.glsl ----

const GABOR_CUTOFF: f32 = 0.05;
const GABOR_KERNEL_WINDOW: i32 = 0;
// the windowed kernel's energy: viewer/core/model/params.py window_energy() where smooth
const GABOR_WINDOW_ENERGY: f32 = select(1.0, 0.98955389726, GABOR_KERNEL_WINDOW == 1);
const GABOR_POISSON_CHUNK: f32 = 64.0;
const GABOR_ANISOTROPIC: i32 = 0;
const GABOR_ISOTROPIC: i32 = 1;
const GABOR_BAND_LIMITED: i32 = 2;
const GABOR_SPECTRUM_TABLE: i32 = 3;
const GABOR_PI: f32 = 3.14159265358979;
const GABOR_TAU: f32 = 6.28318530717959;

struct GaborParams {
    K: f32,              // envelope magnitude
    a: f32,              // envelope width, 1/px
    F0: f32,             // carrier frequency, cycles/px
    omega0: f32,         // carrier orientation, rad
    impulses: f32,       // mean impulses per cell
    mode: i32,           // GABOR_ANISOTROPIC, GABOR_ISOTROPIC, GABOR_BAND_LIMITED
    offset: u32,         // global seed offset
    radius: f32,         // kernel radius = cell width, px
    direction: vec2<f32>,// (cos omega0, sin omega0)
    phase: f32,          // 2 pi F0 r: carrier phase per cell unit
    parts: f32,          // the Poisson count is drawn in c = ceil(impulses / 64) parts ...
    threshold: f32,      // ... each by Knuth's product down to exp(-impulses / c)
    F0min: f32,          // band-limited: frequency F0min + F0span u (5th draw), cycles/px
    F0span: f32,
    omegaMin: f32,       // band-limited: orientation omegaMin + omegaScale omega_i
    omegaScale: f32,
    cell: vec2<f32>,     // cell size, px: (radius, radius), or a tileable grid's
    reach: vec2<f32>,    // cell / radius: cell units to radius units
    period: vec2<i32>,   // tileable: seeds repeat every period cells (paper eq. 16); 0: Morton
}

// kernel radius: the envelope falls to GABOR_CUTOFF at r = sqrt(-ln cutoff / pi) / a
fn gaborRadius(a: f32) -> f32 {
    return sqrt(-log(GABOR_CUTOFF) / GABOR_PI) / a;
}

fn gaborParams(K: f32, a: f32, F0: f32, omega0: f32, impulses: f32, mode: i32,
               offset: u32) -> GaborParams {
    let r = gaborRadius(a);
    let c = ceil(impulses / GABOR_POISSON_CHUNK);
    return GaborParams(K, a, F0, omega0, impulses, mode, offset, r,
                       vec2<f32>(cos(omega0), sin(omega0)), GABOR_TAU * F0 * r, c,
                       exp(-(impulses / c)), F0, 0.0, omega0, 0.0, vec2<f32>(r),
                       vec2<f32>(1.0), vec2<i32>(0));
}

// the ranges of band-limited noise (other modes ignore them)
fn gaborBandLimits(g0: GaborParams, F0min: f32, F0max: f32, omegaMin: f32,
                   omegaMax: f32) -> GaborParams {
    var g = g0;
    g.F0min = F0min;
    g.F0span = F0max - F0min;
    g.omegaMin = omegaMin;
    g.omegaScale = (omegaMax - omegaMin) / GABOR_TAU;
    return g;
}

// tileable noise (paper eq. 16): period.x by period.y cells of size `cell` px, each side >=
// g.radius, whose seeds repeat with the period. A zero period leaves g as it is.
fn gaborPeriodic(g0: GaborParams, period: vec2<i32>, cell: vec2<f32>) -> GaborParams {
    if (period.x <= 0 || period.y <= 0) { return g0; }
    var g = g0;
    let mean = g.impulses * (cell.x * cell.y) / (g.radius * g.radius);
    g.parts = ceil(mean / GABOR_POISSON_CHUNK);
    g.threshold = exp(-(mean / g.parts));
    g.cell = cell;
    g.reach = cell / g.radius;
    g.period = period;
    return g;
}

fn gaborIsBandLimited(g: GaborParams) -> bool {
    return g.mode == GABOR_BAND_LIMITED;
}

fn gaborIsTable(g: GaborParams) -> bool {
    return GABOR_TABLE_SIZE > 0 && g.mode == GABOR_SPECTRUM_TABLE;
}

// ---- spectrum table: none (gabor_table.wgsl replaces this block) ----
const GABOR_TABLE_SIZE: i32 = 0;

fn gaborAtom(x: ptr<function, u32>, g: GaborParams) -> vec2<f32> {
    return vec2<f32>(0.0);
}

fn gaborTableCarrier(g: GaborParams) -> f32 {
    return 0.0;
}
// ---- end of the spectrum table ----

// erfc(x) for x >= 0, Abramowitz & Stegun 7.1.26 (absolute error < 1.5e-7)
fn gaborErfc(x: f32) -> f32 {
    let t = 1.0 / (1.0 + 0.3275911 * x);
    let poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741
             + t * (-1.453152027 + t * 1.061405429))));
    return poly * exp(-x * x);
}

// E[exp(-2 pi F^2 / a^2)] for F uniform on [F0min, F0min + F0span] (band-limited variance)
fn gaborBandCarrier(g: GaborParams) -> f32 {
    let root = sqrt(GABOR_TAU) / g.a;
    let width = g.F0span * root;
    if (width < 1e-2) {  // a narrow band: its midpoint (erfc's error would dominate)
        let mid = root * (g.F0min + 0.5 * g.F0span);
        return exp(-mid * mid);
    }
    return 0.5 * sqrt(GABOR_PI) * (gaborErfc(root * g.F0min)
         - gaborErfc(root * (g.F0min + g.F0span))) / width;
}

// sigma0^2 = lambda E[w^2] K^2/(4 a^2), E[w^2] = 1/3: the variance without its carrier term
fn gaborBaseVariance(g: GaborParams) -> f32 {
    let lambda = g.impulses / (g.radius * g.radius);
    return lambda / 3.0 * g.K * g.K / (4.0 * g.a * g.a) * GABOR_WINDOW_ENERGY;
}

// sigma^2 = sigma0^2 (1 + exp(-2 pi F0^2 / a^2)); band-limited: the exp averaged over F
fn gaborVariance(g: GaborParams) -> f32 {
    var carrier = exp(-2.0 * GABOR_PI * g.F0 * g.F0 / (g.a * g.a));
    if (gaborIsBandLimited(g)) { carrier = gaborBandCarrier(g); }
    if (gaborIsTable(g)) { carrier = gaborTableCarrier(g); }  // spectrum-table: over the atoms
    return gaborBaseVariance(g) * (1.0 + carrier);
}

// ---- gabor_stream.glsl ----

const GABOR_INV_2_32: f32 = 2.3283064365386963e-10;
const GABOR_LCG: u32 = 3039177861u;
const GABOR_LCG_2: u32 = 1362754841u;  // 3039177861^j mod 2^32: j draws in one multiply
const GABOR_LCG_3: u32 = 1767295485u;
const GABOR_LCG_4: u32 = 2170317937u;

// 16 low bits of v to the even bit positions
fn gaborSpreadBits(v0: u32) -> u32 {
    var v = v0 & 0xFFFFu;
    v = (v | (v << 8u)) & 0x00FF00FFu;
    v = (v | (v << 4u)) & 0x0F0F0F0Fu;
    v = (v | (v << 2u)) & 0x33333333u;
    v = (v | (v << 1u)) & 0x55555555u;
    return v;
}

// Morton code: bit k of i -> bit 2k, bit k of j -> bit 2k+1 (i, j mod 2^16)
fn gaborMorton(c: vec2<u32>) -> u32 {
    return gaborSpreadBits(c.x) | (gaborSpreadBits(c.y) << 1u);
}

// cell seed s = morton + offset (mod 2^32), never 0
fn gaborCellSeed(c: vec2<i32>, offset: u32) -> u32 {
    let s = gaborMorton(bitcast<vec2<u32>>(c)) + offset;
    return select(s, 1u, s == 0u);
}

// floor modulo i mod n, n > 0, with non-negative operands only
fn gaborFloorMod(i: i32, n: i32) -> i32 {
    return select(n - 1 - (-i - 1) % n, i % n, i >= 0);
}

// periodic cell seed, paper eq. 16: the row-major index of c modulo the period, plus the
// offset (mod 2^32), never 0
fn gaborPeriodicSeed(c: vec2<i32>, period: vec2<i32>, offset: u32) -> u32 {
    let index = u32(gaborFloorMod(c.y, period.y)) * u32(period.x)
              + u32(gaborFloorMod(c.x, period.x));
    let s = index + offset;
    return select(s, 1u, s == 0u);
}

// the seed of cell c under g's grid: periodic where g has a period, else Morton
fn gaborSeed(c: vec2<i32>, g: GaborParams) -> u32 {
    if (g.period.x > 0) { return gaborPeriodicSeed(c, g.period, g.offset); }
    return gaborCellSeed(c, g.offset);
}

// cell units to radius units (g.reach is 1 for the Morton grid's square cells of width r)
fn gaborToRadius(d: vec2<f32>, g: GaborParams) -> vec2<f32> {
    return d * g.reach;
}

// LCG x <- x * 3039177861 (mod 2^32); u = f32(x) / 2^32
fn gaborUniform(x: ptr<function, u32>) -> f32 {
    *x = *x * GABOR_LCG;
    return f32(*x) * GABOR_INV_2_32;
}

// Poisson count by Knuth's product, in `parts` parts; four draws per trip of the loop, then
// the count and the generator set back to where the one-draw loop would stop
fn gaborPoisson(x: ptr<function, u32>, parts: f32, g: f32) -> i32 {
    var k = 0;
    for (var part = 0.0; part < parts; part += 1.0) {
        var t = gaborUniform(x);
        while (t > g) {
            let x1 = *x * GABOR_LCG;
            let x2 = *x * GABOR_LCG_2;
            let x3 = *x * GABOR_LCG_3;
            let x4 = *x * GABOR_LCG_4;
            let t1 = t * (f32(x1) * GABOR_INV_2_32);
            let t2 = t1 * (f32(x2) * GABOR_INV_2_32);
            let t3 = t2 * (f32(x3) * GABOR_INV_2_32);
            t = t3 * (f32(x4) * GABOR_INV_2_32);
            let above = i32(t1 > g) + i32(t2 > g) + i32(t3 > g);  // products only fall
            k += above + 1;
            *x = select(select(select(x4, x3, above == 2), x2, above == 1), x1, above == 0);
        }
    }
    return k;
}

// orientation of an impulse's kernel from its isotropic angle omega = 2 pi u
fn gaborOrientation(omega: f32, g: GaborParams) -> f32 {
    if (g.mode == GABOR_ISOTROPIC) { return omega; }
    if (g.mode == GABOR_BAND_LIMITED) { return g.omegaMin + g.omegaScale * omega; }
    return g.omega0;
}

// carrier direction (cos, sin) of an impulse's kernel
fn gaborDirection(omega: f32, g: GaborParams) -> vec2<f32> {
    if (g.mode == GABOR_ANISOTROPIC) { return g.direction; }
    let angle = gaborOrientation(omega, g);
    return vec2<f32>(cos(angle), sin(angle));
}

// carrier frequency of the next impulse's kernel: F0, or in band-limited mode
// F0min + F0span u from the impulse's 5th draw (taken in that mode only)
fn gaborFrequency(x: ptr<function, u32>, g: GaborParams) -> f32 {
    if (!gaborIsBandLimited(g)) { return g.F0; }
    return g.F0min + g.F0span * gaborUniform(x);
}

// one impulse's draws, in the stream's order (docs/spec.md §2 step 5): position in the cell,
// weight, isotropic angle omega = 2 pi u, and the 5th draw of band-limited mode (frequency F,
// carrier phase per radius unit 2 pi F r; else F0 and g.phase) or spectrum-table mode (atom)
struct GaborImpulse {
    xi: vec2<f32>,
    w: f32,
    omega: f32,
    F: f32,
    phase: f32,
    atom: vec2<f32>,
}

fn gaborDraw(x: ptr<function, u32>, g: GaborParams) -> GaborImpulse {
    var i: GaborImpulse;
    i.xi.x = gaborUniform(x);
    i.xi.y = gaborUniform(x);
    i.w = -1.0 + 2.0 * gaborUniform(x);
    i.omega = GABOR_TAU * gaborUniform(x);
    i.F = gaborFrequency(x, g);                      // band-limited: the 5th draw
    i.phase = select(g.phase, GABOR_TAU * g.radius * i.F, gaborIsBandLimited(g));
    i.atom = gaborAtom(x, g);                        // spectrum-table: the 5th draw
    return i;
}

// ---- gabor_footprint.glsl ----

// filtered noise visits at most this many cells each side of a point's own cell (5x5)
const GABOR_FILTER_CELLS: i32 = 2;

// A Gaussian pixel filter of covariance S = s^2 J J^T (J: noise px per output px, s: output px)
// turns each kernel into a Gabor kernel again. With B = I + 2 pi a^2 S:
//   frequency B^-1 f, weight det(B)^-1/2 exp(-2 pi^2 f^T S B^-1 f),
//   envelope exp(-pi a^2 x^T B^-1 x), truncated where x^T B^-1 x = r^2 (as g at r).
struct GaborFilter {
    S: mat2x2<f32>,          // footprint covariance, px^2
    Binv: mat2x2<f32>,       // B^-1
    M: mat2x2<f32>,          // S B^-1 (symmetric): the weight's exponent is -2 pi^2 f^T M f
    scale: f32,              // det(B)^-1/2
    reach: f32,              // support in radius units: sqrt(largest eigenvalue of B)
    cells: i32,              // cells visited each side of the own cell: ceil(reach), capped
    weight0: f32,            // anisotropic: every kernel's filtered weight ...
    direction0: vec2<f32>,   // ... and carrier direction B^-1 (cos omega0, sin omega0)
}

// largest eigenvalue of a symmetric 2x2 matrix
fn gaborMaxEigen(A: mat2x2<f32>) -> f32 {
    let mid = 0.5 * (A[0][0] + A[1][1]);
    let dev = 0.5 * (A[0][0] - A[1][1]);
    return mid + sqrt(dev * dev + A[0][1] * A[0][1]);
}

// the footprint covariance S = s^2 J J^T; a non-finite J gives S = 0 (the unfiltered kernel)
fn gaborFootprint(J: mat2x2<f32>, s: f32) -> mat2x2<f32> {
    let S = s * s * J * transpose(J);
    let size = abs(S[0][0]) + abs(S[1][1]) + abs(S[0][1]);
    if (size == size && size < 1e30) { return S; }
    return mat2x2<f32>();
}

// the filter's damping of a kernel of frequency F along u: exp(-2 pi^2 F^2 u^T M u)
fn gaborFilteredWeight(F: f32, u: vec2<f32>, M: mat2x2<f32>) -> f32 {
    return exp(-2.0 * GABOR_PI * GABOR_PI * F * F * dot(u, M * u));
}

fn gaborFilter(S: mat2x2<f32>, g: GaborParams) -> GaborFilter {
    let B = mat2x2<f32>(1.0, 0.0, 0.0, 1.0) + GABOR_TAU * g.a * g.a * S;
    let det = B[0][0] * B[1][1] - B[0][1] * B[1][0];
    let Binv = (1.0 / det) * mat2x2<f32>(vec2<f32>(B[1][1], -B[0][1]),
                                         vec2<f32>(-B[1][0], B[0][0]));
    let reach = sqrt(gaborMaxEigen(B));
    let cells = min(i32(ceil(reach)), GABOR_FILTER_CELLS);
    let M = S * Binv;
    let weight0 = inverseSqrt(det) * gaborFilteredWeight(g.F0, g.direction, M);
    return GaborFilter(S, Binv, M, inverseSqrt(det), reach, cells, weight0, Binv * g.direction);
}

// an impulse's filtered kernel: its weight factor det(B)^-1/2 exp(-2 pi^2 f^T M f), carrier
// direction B^-1 u and phase per radius unit (anisotropic: the filter's shared ones)
fn gaborFilteredCarrier(i: GaborImpulse, h: GaborFilter, g: GaborParams,
                        direction: ptr<function, vec2<f32>>, phase: ptr<function, f32>) -> f32 {
    *phase = i.phase;
    if (g.mode == GABOR_ANISOTROPIC) {
        *direction = h.direction0;
        return h.weight0;
    }
    *direction = gaborDirection(i.omega, g);
    var F = *phase / (GABOR_TAU * g.radius);
    if (gaborIsTable(g)) {                           // the atom's frequency vector f = F u
        F = length(i.atom);
        *direction = select(vec2<f32>(1.0, 0.0), i.atom / F, F > 0.0);
        *phase = GABOR_TAU * g.radius * F;
    }
    let weight = h.scale * gaborFilteredWeight(F, *direction, h.M);
    *direction = h.Binv * *direction;
    return weight;
}

// ---- gabor_noise.glsl ----

const GABOR_LOG2_CUTOFF: f32 = -4.321928094887363;  // log2(0.05)

// Gabor kernel, report eq. 1: g(x) = K exp(-pi a^2 |x|^2) cos(2 pi F0 (x . (cos w, sin w)))
fn gaborKernel(x: vec2<f32>, K: f32, a: f32, F0: f32, omega: f32) -> f32 {
    let envelope = K * exp(-GABOR_PI * a * a * dot(x, x));
    let carrier = cos(GABOR_TAU * F0 * dot(x, vec2<f32>(cos(omega), sin(omega))));
    return envelope * carrier;
}

// the kernels' window at d2 = |d|^2 (radius units, < 1), GABOR_KERNEL_WINDOW 1:
// 1 - smoothstep(0.64, 1, d2), 1 inside 0.8 r, 0 at r with a continuous slope
fn gaborKernelWindow(d2: f32) -> f32 {
    return 1.0 - smoothstep(0.64, 1.0, d2);
}

// the kernel's envelope K exp(-pi a^2 |x|^2) at d2 = |d|^2, radius units: exp2 with
// pi a^2 r^2 = -ln(cutoff) folded in, through the window where GABOR_KERNEL_WINDOW is 1
fn gaborEnvelopeCell(d2: f32, g: GaborParams) -> f32 {
    if (GABOR_KERNEL_WINDOW == 1) {
        return g.K * exp2(GABOR_LOG2_CUTOFF * d2) * gaborKernelWindow(d2);
    }
    return g.K * exp2(GABOR_LOG2_CUTOFF * d2);
}

// the complex kernel in radius units, d = x / r with |d| < 1 (docs/spec.md §10): eq. 1 with
// pi a^2 r^2 = -ln(cutoff) folded into exp2; .x is the real kernel
fn gaborKernelCellComplex(d: vec2<f32>, d2: f32, direction: vec2<f32>, phase: f32,
                          g: GaborParams) -> vec2<f32> {
    let t = phase * dot(d, direction);
    return gaborEnvelopeCell(d2, g) * vec2<f32>(cos(t), sin(t));
}

// the kernels of one cell at d0 = point - cell corner (cell units), filtered by h where
// `filtered`, truncated where the envelope is the cutoff; summed as (Re, Im) where `imag`,
// else (Re, 0); parts = 0 skips the cell
fn gaborCellSum(d0: vec2<f32>, seed: u32, h: GaborFilter, filtered: bool, g: GaborParams,
                parts: f32, imag: bool) -> vec2<f32> {
    var x = seed;
    let n = gaborPoisson(&x, parts, g.threshold);
    var sum = vec2<f32>(0.0);
    for (var k = 0; k < n; k++) {
        let i = gaborDraw(&x, g);
        let d = gaborToRadius(d0 - i.xi, g);
        let d2 = select(dot(d, d), dot(d, h.Binv * d), filtered);
        if (d2 < 1.0) {
            var direction = gaborDirection(i.omega, g);
            var phase = i.phase;
            if (gaborIsTable(g)) {  // the atom's frequency vector, phase 2 pi r
                direction = i.atom;
                phase = GABOR_TAU * g.radius;
            }
            var weight = 1.0;
            if (filtered) { weight = gaborFilteredCarrier(i, h, g, &direction, &phase); }
            let t = phase * dot(d, direction);
            let envelope = gaborEnvelopeCell(d2, g);
            let kernel = select(vec2<f32>(envelope * cos(t), 0.0),
                                gaborKernelCellComplex(d, d2, direction, phase, g), imag);
            sum += select(i.w * kernel, i.w * weight * kernel, filtered);
        }
    }
    return sum;
}

// squared distance from f (in [0,1)^2) to the nearest point of the cell at offset o, in
// radius units
fn gaborCellDistance2(f: vec2<f32>, o: vec2<f32>, g: GaborParams) -> f32 {
    let gap = gaborToRadius(max(max(o - f, f - o - 1.0), vec2<f32>(0.0)), g);
    return dot(gap, gap);
}

// the sum at q (cell units, relative to `cell`) over the cells a kernel can reach: 3x3, or
// filtered the cells within the widened support (at most GABOR_FILTER_CELLS each side);
// (Re, Im) where `imag`, else (Re, 0)
fn gaborSum(q: vec2<f32>, cell: vec2<i32>, h: GaborFilter, filtered: bool, g: GaborParams,
            imag: bool) -> vec2<f32> {
    let own = floor(q);
    let f = q - own;
    let base = cell + vec2<i32>(own);
    let cells = select(1, h.cells, filtered);
    let reach2 = select(1.0, h.reach * h.reach, filtered);
    var sum = vec2<f32>(0.0);
    for (var dj = -cells; dj <= cells; dj++) {
        for (var di = -cells; di <= cells; di++) {
            let o = vec2<f32>(f32(di), f32(dj));
            // a cell none of whose points reaches f draws nothing (zero parts skip its loops)
            let parts = select(0.0, g.parts, gaborCellDistance2(f, o, g) < reach2);
            sum += gaborCellSum(f - o, gaborSeed(base + vec2<i32>(di, dj), g), h, filtered, g,
                                parts, imag);
        }
    }
    return sum;
}

// the unfiltered sum at q (cell units, relative to `cell`), (Re, Im) where `imag`
fn gaborNoiseSum(q: vec2<f32>, cell: vec2<i32>, g: GaborParams, imag: bool) -> vec2<f32> {
    var none: GaborFilter;                             // unread: the unfiltered sum
    return gaborSum(q, cell, none, false, g, imag);
}

fn gaborNoise(q: vec2<f32>, cell: vec2<i32>, g: GaborParams) -> f32 {
    return gaborNoiseSum(q, cell, g, false).x;
}

// the complex sum S at q (cell units) relative to `cell` (docs/spec.md §10): gaborNoise is
// its real part
fn gaborComplex(q: vec2<f32>, cell: vec2<i32>, g: GaborParams) -> vec2<f32> {
    return gaborNoiseSum(q, cell, g, true);
}

// noise and complex sum at p in px (absolute; loses precision far from the origin)
fn gaborNoiseAt(p: vec2<f32>, g: GaborParams) -> f32 {
    return gaborNoise(p / g.cell, vec2<i32>(0), g);
}

fn gaborComplexAt(p: vec2<f32>, g: GaborParams) -> vec2<f32> {
    return gaborComplex(p / g.cell, vec2<i32>(0), g);
}

// ---- gabor_filtered.glsl ----

const GABOR_FILTER_WIDTH: f32 = 0.5;      // the default pixel filter's sd, output px
const GABOR_FILTER_FLOOR: f32 = 1e-3;     // below this share of sigma: the mean 0
const GABOR_FILTER_QUADRATURE: i32 = 16;  // midpoints per axis, band-limited variance

// exp(-x) I0(x) for x >= 0, Abramowitz & Stegun 9.8.1-9.8.2 (relative error < 2e-7)
fn gaborBesselI0e(x: f32) -> f32 {
    if (x < 3.75) {
        let t = x * x / 14.0625;
        return exp(-x) * (1.0 + t * (3.5156229 + t * (3.0899424 + t * (1.2067492
               + t * (0.2659732 + t * (0.0360768 + t * 0.0045813))))));
    }
    let t = 3.75 / x;
    return inverseSqrt(x) * (0.39894228 + t * (0.01328592 + t * (0.00225319 + t * (-0.00157565
           + t * (0.00916281 + t * (-0.02057706 + t * (0.02635537 + t * (-0.01647633
           + t * 0.00392377))))))));
}

// E over the impulses' orientations of exp(-4 pi^2 F^2 u^T M u), u = (cos w, sin w): one
// orientation (anisotropic) or uniformly on the circle (isotropic: exp(-c m2) I0e(c (m1 -
// m2)/2), m1 >= m2 M's eigenvalues); gabor_filtered.glsl's gaborFilteredCarrier(F, h, g)
fn gaborFilteredLobes(F: f32, h: GaborFilter, g: GaborParams) -> f32 {
    let c = 2.0 * GABOR_TAU * GABOR_PI * F * F;
    if (g.mode == GABOR_ANISOTROPIC) { return exp(-c * dot(g.direction, h.M * g.direction)); }
    let m1 = gaborMaxEigen(h.M);
    let m2 = h.M[0][0] + h.M[1][1] - m1;
    return exp(-c * m2) * gaborBesselI0e(0.5 * c * (m1 - m2));
}

fn gaborBandFilteredCarrier(h: GaborFilter, g: GaborParams) -> f32 {
    var sum = 0.0;
    let n = f32(GABOR_FILTER_QUADRATURE);
    for (var i = 0; i < GABOR_FILTER_QUADRATURE; i++) {
        for (var j = 0; j < GABOR_FILTER_QUADRATURE; j++) {
            let F = g.F0min + g.F0span * (f32(i) + 0.5) / n;
            let w = g.omegaMin + GABOR_TAU * g.omegaScale * (f32(j) + 0.5) / n;
            let u = vec2<f32>(cos(w), sin(w));
            sum += exp(-2.0 * GABOR_TAU * GABOR_PI * F * F * dot(u, h.M * u));
        }
    }
    return sum / (n * n);
}

// variance of the filtered noise: lambda/3 K^2/(4 a^2) det(B)^-1/2 (E[exp(-4 pi^2 f^T M f)]
// + exp(-2 pi F0^2 / a^2)); exact for anisotropic and isotropic noise, band-limited by
// GABOR_FILTER_QUADRATURE^2 midpoints in (F, omega); gaborVarianceFiltered(J, s, g) in GLSL
fn gaborFilterVariance(h: GaborFilter, g: GaborParams) -> f32 {
    let band = gaborIsBandLimited(g);
    var lobes = 0.0;
    if (band) { lobes = gaborBandFilteredCarrier(h, g); } else { lobes = gaborFilteredLobes(g.F0, h, g); }
    let cross = select(exp(-2.0 * GABOR_PI * g.F0 * g.F0 / (g.a * g.a)), gaborBandCarrier(g),
                       band);
    return gaborBaseVariance(g) * h.scale * (lobes + cross);
}

fn gaborVarianceFiltered(J: mat2x2<f32>, s: f32, g: GaborParams) -> f32 {
    return gaborFilterVariance(gaborFilter(gaborFootprint(J, s), g), g);
}

// an upper bound of the filtered variance over sigma^2, one exp: every kernel's lobes are at
// least as damped as along M's smallest eigenvalue at the lowest frequency
fn gaborFilteredShare(h: GaborFilter, g: GaborParams) -> f32 {
    // table: F = 0 bounds every atom
    let F = select(select(g.F0, 0.0, gaborIsTable(g)), g.F0min, gaborIsBandLimited(g));
    let m2 = h.M[0][0] + h.M[1][1] - gaborMaxEigen(h.M);
    let cross = select(exp(-2.0 * GABOR_PI * g.F0 * g.F0 / (g.a * g.a)), gaborBandCarrier(g),
                       gaborIsBandLimited(g));
    return h.scale * (exp(-2.0 * GABOR_TAU * GABOR_PI * F * F * m2) + cross) / (1.0 + cross);
}

// the filtered sum at q (cell units, relative to `cell`) under the footprint covariance S
// (px^2): gaborSum filtered by gaborFilter(S, g); the mean 0 where the filtered sigma is below
// GABOR_FILTER_FLOOR sigma. (Re, Im) where `imag`
fn gaborFootprintSum(q: vec2<f32>, cell: vec2<i32>, S: mat2x2<f32>, g: GaborParams,
                     imag: bool) -> vec2<f32> {
    let h = gaborFilter(S, g);
    if (gaborFilteredShare(h, g) < GABOR_FILTER_FLOOR * GABOR_FILTER_FLOOR) {
        return vec2<f32>(0.0);
    }
    return gaborSum(q, cell, h, true, g, imag);
}

fn gaborNoiseFootprint(q: vec2<f32>, cell: vec2<i32>, S: mat2x2<f32>, g: GaborParams) -> f32 {
    return gaborFootprintSum(q, cell, S, g, false).x;
}

// the filtered complex sum S_f: gaborNoiseFootprint is its real part
fn gaborComplexFootprint(q: vec2<f32>, cell: vec2<i32>, S: mat2x2<f32>,
                         g: GaborParams) -> vec2<f32> {
    return gaborFootprintSum(q, cell, S, g, true);
}

fn gaborComplexFiltered(q: vec2<f32>, cell: vec2<i32>, J: mat2x2<f32>, s: f32,
                        g: GaborParams) -> vec2<f32> {
    return gaborComplexFootprint(q, cell, gaborFootprint(J, s), g);
}

// the noise averaged over a Gaussian pixel of s output px, J = d(noise px)/d(output px)
// (columns: per output x, per output y; at zoom z, J = I / z)
fn gaborNoiseFiltered(q: vec2<f32>, cell: vec2<i32>, J: mat2x2<f32>, s: f32,
                      g: GaborParams) -> f32 {
    return gaborNoiseFootprint(q, cell, gaborFootprint(J, s), g);
}

// fragment shaders: the footprint from the derivatives of the noise position p (px)
fn gaborNoiseFilteredAt(p: vec2<f32>, g: GaborParams) -> f32 {
    return gaborNoiseFiltered(p / g.cell, vec2<i32>(0), mat2x2<f32>(dpdx(p), dpdy(p)),
                              GABOR_FILTER_WIDTH, g);
}

// ---- gabor_signal.glsl ----

const GABOR_SIGNAL_VALUE: i32 = 0;
const GABOR_SIGNAL_IMAG: i32 = 1;
const GABOR_SIGNAL_PHASE: i32 = 2;
const GABOR_SIGNAL_INTENSITY: i32 = 3;
const GABOR_SIGNAL_PHASOR: i32 = 4;
const GABOR_PROFILE_SINE: i32 = 0;
const GABOR_PROFILE_SAWTOOTH: i32 = 1;
const GABOR_PROFILE_SQUARE: i32 = 2;

// the phase of S in turns, in [0, 1); 0.5 where S = 0
fn gaborSignalPhase(S: vec2<f32>) -> f32 {
    if (S.x == 0.0 && S.y == 0.0) { return 0.5; }
    return fract((atan2(S.y, S.x) + GABOR_PI) / GABOR_TAU);
}

// phasor noise's periodic profile of the phase (turns), in [0, 1]; crests where Re S/|S| = 1
fn gaborProfile(phase: f32, profile: i32, duty: f32) -> f32 {
    if (profile == GABOR_PROFILE_SAWTOOTH) { return phase; }
    if (profile == GABOR_PROFILE_SQUARE) { return select(0.0, 1.0, abs(phase - 0.5) < 0.5 * duty); }
    return 0.5 - 0.5 * cos(GABOR_TAU * phase);
}

fn gaborSignal(S: vec2<f32>, signal: i32, profile: i32, duty: f32) -> f32 {
    if (signal == GABOR_SIGNAL_IMAG) { return S.y; }
    if (signal == GABOR_SIGNAL_PHASE) { return gaborSignalPhase(S); }
    if (signal == GABOR_SIGNAL_INTENSITY) { return length(S); }
    if (signal == GABOR_SIGNAL_PHASOR) { return gaborProfile(gaborSignalPhase(S), profile, duty); }
    return S.x;
}

// sigma_im^2 = sigma0^2 (1 - C) = 2 sigma0^2 - sigma^2 (gaborVariance = sigma0^2 (1 + C))
fn gaborImagVariance(g: GaborParams) -> f32 {
    return max(2.0 * gaborBaseVariance(g) - gaborVariance(g), 0.0);
}

// sigma_I = sqrt(E|S|^2) = sqrt(2 sigma0^2), whatever C
fn gaborIntensityScale(g: GaborParams) -> f32 {
    return sqrt(2.0 * gaborBaseVariance(g));
}

fn gaborSignalDisplay(S: vec2<f32>, signal: i32, profile: i32, duty: f32, g: GaborParams) -> f32 {
    let raw = gaborSignal(S, signal, profile, duty);
    if (signal == GABOR_SIGNAL_VALUE) {
        return clamp(0.5 + 0.5 * raw / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);
    }
    if (signal == GABOR_SIGNAL_IMAG) {
        let v = gaborImagVariance(g);
        return select(0.5, clamp(0.5 + 0.5 * raw / (3.0 * sqrt(max(v, 1e-30))), 0.0, 1.0),
                      v > 0.0);
    }
    if (signal == GABOR_SIGNAL_INTENSITY) {
        return clamp(raw / (3.0 * gaborIntensityScale(g)), 0.0, 1.0);
    }
    return raw;
}
