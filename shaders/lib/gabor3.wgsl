/*
contributors: gabor-viewer authors
description: |
    Solid (3-D) Gabor noise by sparse convolution (gabor3.glsl, docs/spec.md §12) in WGSL, for
    WebGPU: its parameters, the cell seed (a 3-D Morton code of the low 10 bits of the cell's
    coordinates mixed with a hash of the high 6 bits, plus the offset), the impulses and the
    sums over the 3x3x3 cells around a point (filtered: by an in-plane footprint), function by
    function and in the same order as the GLSL. The stream is bit-exact with the GLSL and with
    the numpy twin viewer/core/solid/noise.py. Needs gabor.wgsl before it in the module (WGSL
    has no #include: `gabor snippet --target wgsl --dim 3` writes both). No preprocessor and no
    overloading: the mode is g.mode at run time, gabor3Impulse returns a Gabor3Impulse (the
    GLSL's out parameters), the generator is a ptr<function, u32>, and the px form of
    gaborNoise3(p, g) is gaborNoise3At.
use:
    - fn gabor3Params(K: f32, a: f32, F0: f32, direction: vec3<f32>, impulses: f32, mode: i32,
          offset: u32) -> Gabor3Params
          direction: the anisotropic kernels' unit vector
    - fn gabor3BandLimits(g: Gabor3Params, F0min: f32, F0max: f32, azimuthMin: f32,
          azimuthMax: f32, elevationMin: f32, elevationMax: f32) -> Gabor3Params
    - fn gaborNoise3(q: vec3<f32>, cell: vec3<i32>, g: Gabor3Params) -> f32
          q in cell units (px / r) relative to the integer cell `cell` (keep q small);
          gaborNoise3At(p, g) takes p in px for |p| < ~1e5
    - fn gaborNoise3Footprint(q: vec3<f32>, cell: vec3<i32>, S: mat2x2<f32>,
          g: Gabor3Params) -> f32
          the slice z = const through q averaged over an in-plane Gaussian footprint of
          covariance S (px^2, gabor.wgsl's gaborFootprint(J, s)); the host computes its variance
    - fn gabor3Variance(g: Gabor3Params) -> f32    closed form, docs/spec.md §12
    - fn gabor3Seed(c: vec3<i32>, offset: u32) -> u32, gabor3Count(x, g),
          gabor3Impulse(x, g) -> Gabor3Impulse: one cell's impulses, for callers that weigh
          each kernel themselves
options:
    - GABOR_ANISOTROPIC, GABOR_ISOTROPIC, GABOR_BAND_LIMITED (gabor.wgsl): values of the mode
          argument; the 2x2 quad sum gaborNoise3Quad, the kernel slice gabor3KernelSlice and
          the slice spectrum gaborNoiseSpectrum3 are GLSL only
examples:
    - let n = gaborNoise3At(vec3<f32>(pos.xy, z), gabor3Params(1.0, 0.05, 0.0625,
          vec3<f32>(0.0, 0.0, 1.0), 64.0, GABOR_ISOTROPIC, 0u));
license: MIT
*/

struct Gabor3Params {
    K: f32,               // envelope magnitude
    a: f32,               // envelope width, 1/px
    F0: f32,              // carrier frequency, cycles/px
    impulses: f32,        // mean impulses per cell
    mode: i32,            // GABOR_ANISOTROPIC, GABOR_ISOTROPIC, GABOR_BAND_LIMITED
    offset: u32,          // global seed offset
    radius: f32,          // kernel radius = cell width, px
    direction: vec3<f32>, // anisotropic: the unit vector d
    parts: f32,           // the Poisson count in c = ceil(impulses / 64) parts ...
    threshold: f32,       // ... each by Knuth's product down to exp(-impulses / c)
    F0min: f32,           // band-limited: F = F0min + F0span uF (7th draw), cycles/px
    F0span: f32,
    azimuthMin: f32,      // band-limited: phi = azimuthMin + azimuthSpan u2
    azimuthSpan: f32,
    zMin: f32,            // band-limited: d.z = zMin + zSpan u1 (sine of the elevation)
    zSpan: f32,
}

fn gabor3Params(K: f32, a: f32, F0: f32, direction: vec3<f32>, impulses: f32, mode: i32,
                offset: u32) -> Gabor3Params {
    let c = ceil(impulses / GABOR_POISSON_CHUNK);
    return Gabor3Params(K, a, F0, impulses, mode, offset, gaborRadius(a), direction, c,
                        exp(-(impulses / c)), F0, 0.0, 0.0, GABOR_PI, -1.0, 2.0);
}

// band-limited ranges: F on [F0min, F0max], azimuth on [azimuthMin, azimuthMax], elevation
// area-uniform on [elevationMin, elevationMax] (rad, within [-pi/2, pi/2])
fn gabor3BandLimits(g0: Gabor3Params, F0min: f32, F0max: f32, azimuthMin: f32,
                    azimuthMax: f32, elevationMin: f32, elevationMax: f32) -> Gabor3Params {
    var g = g0;
    g.F0min = F0min;
    g.F0span = F0max - F0min;
    g.azimuthMin = azimuthMin;
    g.azimuthSpan = azimuthMax - azimuthMin;
    g.zMin = sin(elevationMin);
    g.zSpan = sin(elevationMax) - g.zMin;
    return g;
}

// variance, docs/spec.md §12: lambda/3 K^2/2 (2a^2)^(-3/2) (1 + C), lambda = impulses / r^3
fn gabor3Variance(g: Gabor3Params) -> f32 {
    let lambda = g.impulses / (g.radius * g.radius * g.radius);
    var carrier = exp(-2.0 * GABOR_PI * g.F0 * g.F0 / (g.a * g.a));
    if (g.mode == GABOR_BAND_LIMITED) {
        let h = gaborParams(g.K, g.a, g.F0, 0.0, g.impulses, GABOR_BAND_LIMITED, 0u);
        carrier = gaborBandCarrier(gaborBandLimits(h, g.F0min, g.F0min + g.F0span, 0.0, 0.0));
    }
    let a2 = 2.0 * g.a * g.a;
    return lambda / 3.0 * g.K * g.K / 2.0 / (a2 * sqrt(a2)) * (1.0 + carrier);
}

// 10 low bits of v to every third bit position (bit b -> bit 3b)
fn gabor3SpreadBits(v0: u32) -> u32 {
    var v = v0 & 0x3FFu;
    v = (v | (v << 16u)) & 0x030000FFu;
    v = (v | (v << 8u)) & 0x0300F00Fu;
    v = (v | (v << 4u)) & 0x030C30C3u;
    v = (v | (v << 2u)) & 0x09249249u;
    return v;
}

// 3-D Morton code of the low 10 bits: bit b of x -> 3b, of y -> 3b + 1, of z -> 3b + 2
fn gabor3Morton(c: vec3<u32>) -> u32 {
    return gabor3SpreadBits(c.x) | (gabor3SpreadBits(c.y) << 1u) | (gabor3SpreadBits(c.z) << 2u);
}

// a 32-bit mixer (xor-shift-multiply; a bijection with mix(0) = 0)
fn gabor3Mix(x0: u32) -> u32 {
    var x = x0;
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}

// cell seed, docs/spec.md §12 step 2: (morton3(low 10 bits) XOR mix(high 6 bits)) + offset,
// coordinates mod 2^16 (period 65536 cells per axis), never 0
fn gabor3Seed(c: vec3<i32>, offset: u32) -> u32 {
    let u = bitcast<vec3<u32>>(c) & vec3<u32>(0xFFFFu);
    let high = u >> vec3<u32>(10u);
    let s = (gabor3Morton(u) ^ gabor3Mix(high.x | (high.y << 6u) | (high.z << 12u))) + offset;
    return select(s, 1u, s == 0u);
}

// the cell's impulse count (Poisson, gabor.wgsl's draw), advancing the generator x
fn gabor3Count(x: ptr<function, u32>, g: Gabor3Params) -> i32 {
    return gaborPoisson(x, g.parts, g.threshold);
}

// the unit vector of an impulse's kernel from its 5th and 6th draws u1, u2
fn gabor3Direction(u1: f32, u2: f32, g: Gabor3Params) -> vec3<f32> {
    if (g.mode == GABOR_ANISOTROPIC) { return g.direction; }
    let band = g.mode == GABOR_BAND_LIMITED;
    let z = select(2.0 * u1 - 1.0, g.zMin + g.zSpan * u1, band);
    let phi = select(GABOR_TAU * u2, g.azimuthMin + g.azimuthSpan * u2, band);
    let s = sqrt(max(1.0 - z * z, 0.0));
    return vec3<f32>(s * cos(phi), s * sin(phi), z);
}

// the next impulse, in the stream's order: position xi in the cell (cell units), weight w,
// then its frequency vector F d (cycles/px); band-limited: F from a 7th draw
struct Gabor3Impulse {
    xi: vec3<f32>,
    w: f32,
    F: vec3<f32>,
}

fn gabor3Impulse(x: ptr<function, u32>, g: Gabor3Params) -> Gabor3Impulse {
    var i: Gabor3Impulse;
    i.xi.x = gaborUniform(x);
    i.xi.y = gaborUniform(x);
    i.xi.z = gaborUniform(x);
    i.w = -1.0 + 2.0 * gaborUniform(x);
    let u1 = gaborUniform(x);
    let u2 = gaborUniform(x);
    var frequency = g.F0;
    if (g.mode == GABOR_BAND_LIMITED) { frequency = g.F0min + g.F0span * gaborUniform(x); }
    i.F = frequency * gabor3Direction(u1, u2, g);
    return i;
}

// the kernel in radius units, d = x / r with |d|^2 = d2 < 1; F in cycles/px
fn gabor3Kernel(d: vec3<f32>, d2: f32, F: vec3<f32>, g: Gabor3Params) -> f32 {
    return g.K * exp2(GABOR_LOG2_CUTOFF * d2) * cos(GABOR_TAU * g.radius * dot(d, F));
}

// w times the slice kernel filtered by gabor.wgsl's GaborFilter h of the in-plane footprint
// S (px^2), docs/spec.md §12: at d = point - impulse (radius units),
// d2 = d.xy^T B^-1 d.xy + d.z^2 < 1
fn gabor3KernelFiltered(w: f32, d: vec3<f32>, d2: f32, F: vec3<f32>, h: GaborFilter,
                        g: Gabor3Params) -> f32 {
    let inplane = length(F.xy);
    let u = select(vec2<f32>(1.0, 0.0), F.xy / inplane, inplane > 0.0);
    let weight = h.scale * gaborFilteredWeight(inplane, u, h.M);
    let phase = GABOR_TAU * g.radius * (dot(h.Binv * F.xy, d.xy) + F.z * d.z);
    return w * weight * g.K * exp2(GABOR_LOG2_CUTOFF * d2) * cos(phase);
}

// one cell's kernels at d0 = point - cell corner (cell units), filtered by h where
// `filtered`, truncated where the envelope is the cutoff; parts = 0 skips the cell
fn gabor3CellSum(d0: vec3<f32>, seed: u32, h: GaborFilter, filtered: bool, g: Gabor3Params,
                 parts: f32) -> f32 {
    var x = seed;
    let n = gaborPoisson(&x, parts, g.threshold);
    var sum = 0.0;
    for (var k = 0; k < n; k++) {
        let i = gabor3Impulse(&x, g);
        let d = d0 - i.xi;                             // radius units
        let d2 = select(dot(d, d), dot(d.xy, h.Binv * d.xy) + d.z * d.z, filtered);
        if (d2 < 1.0) {
            if (filtered) { sum += gabor3KernelFiltered(i.w, d, d2, i.F, h, g); }
            else { sum += i.w * gabor3Kernel(d, d2, i.F, g); }
        }
    }
    return sum;
}

// the sum at q (cell units, relative to `cell`) over the cells a kernel can reach: 3x3x3, or
// filtered the widened support (at most GABOR_FILTER_CELLS each side in x, y; one layer each
// side in z, the slice's kernels unwidened in z)
fn gabor3Sum(q: vec3<f32>, cell: vec3<i32>, h: GaborFilter, filtered: bool,
             g: Gabor3Params) -> f32 {
    let own = floor(q);
    let f = q - own;
    let base = cell + vec3<i32>(own);
    let cells = select(1, h.cells, filtered);
    var sum = 0.0;
    for (var dk = -1; dk <= 1; dk++) {
        for (var dj = -cells; dj <= cells; dj++) {
            for (var di = -cells; di <= cells; di++) {
                let o = vec3<f32>(f32(di), f32(dj), f32(dk));
                let gap = max(max(o - f, f - o - 1.0), vec3<f32>(0.0));  // to the nearest point
                let reach2 = select(dot(gap, gap),
                                    dot(gap.xy, gap.xy) / (h.reach * h.reach) + gap.z * gap.z,
                                    filtered);
                let parts = select(0.0, g.parts, reach2 < 1.0);
                sum += gabor3CellSum(f - o, gabor3Seed(base + vec3<i32>(di, dj, dk), g.offset),
                                     h, filtered, g, parts);
            }
        }
    }
    return sum;
}

// noise at q (cell units) relative to the integer cell `cell`: the 3x3x3 cells around q
fn gaborNoise3(q: vec3<f32>, cell: vec3<i32>, g: Gabor3Params) -> f32 {
    var none: GaborFilter;                             // unread: the unfiltered sum
    return gabor3Sum(q, cell, none, false, g);
}

// noise at p in px (absolute; loses precision far from the origin)
fn gaborNoise3At(p: vec3<f32>, g: Gabor3Params) -> f32 {
    return gaborNoise3(p / g.radius, vec3<i32>(0), g);
}

// the slice through q (cell units, relative to `cell`) averaged over an in-plane Gaussian
// footprint of covariance S (px^2); the mean 0 where det(B)^-1/2, a bound of the filtered
// variance over sigma^2, is below GABOR_FILTER_FLOOR^2
fn gaborNoise3Footprint(q: vec3<f32>, cell: vec3<i32>, S: mat2x2<f32>, g: Gabor3Params) -> f32 {
    let plane = gaborParams(g.K, g.a, g.F0, 0.0, g.impulses, g.mode, g.offset);
    let h = gaborFilter(S, plane);
    if (h.scale < GABOR_FILTER_FLOOR * GABOR_FILTER_FLOOR) { return 0.0; }
    return gabor3Sum(q, cell, h, true, g);
}
