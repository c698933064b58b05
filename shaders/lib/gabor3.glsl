/*
contributors: gabor-viewer authors
description: |
    Solid (3-D) Gabor noise by sparse convolution (Lagae et al. 2009, docs/spec.md §12).
    Impulses are scattered over cubic cells of width r; each carries a 3-D Gabor kernel
    K exp(-pi a^2 |x|^2) cos(2 pi F d.x). A cell's impulses are regenerated from a seed made
    of a 3-D Morton code of the low 10 bits of its coordinates mixed with a hash of the high
    6 bits, plus a global offset: the noise repeats after 65536 cells along each axis.
    The LCG and the Poisson draw are gabor.glsl's; the stream (seed, count, draw order) is
    bit-exact with the numpy twin viewer/core/solid/noise.py.
use:
    - Gabor3Params gabor3Params(<float> K, <float> a, <float> F0, <vec3> direction,
          <float> impulses, <int> mode, <uint> offset)
          direction: the anisotropic kernels' unit vector
    - Gabor3Params gabor3BandLimits(<Gabor3Params> g, <float> F0min, <float> F0max,
          <float> azimuthMin, <float> azimuthMax, <float> elevationMin, <float> elevationMax)
    - <float> gaborNoise3(<vec3> q, <ivec3> cell, <Gabor3Params> g)
          q in cell units (px / r) relative to the integer cell `cell` (keep q small)
    - <float> gaborNoise3(<vec3> p, <Gabor3Params> g)           p in px, for |p| < ~1e5
    - <vec4> gaborNoise3Quad(<vec3> q, <vec2> s, <ivec3> cell, <Gabor3Params> g)
          the same at q, q + (s.x, 0, 0), q + (0, s.y, 0), q + (s, 0): a 2x2 pixel quad of a
          slice z = const in one pass of each cell's generator
    - <float> gaborNoise3Footprint(<vec3> q, <ivec3> cell, <mat2> S, <Gabor3Params> g)
          the slice z = const through q averaged over an in-plane Gaussian footprint of
          covariance S (px^2, gaborFootprint(J, s)); the host computes its variance
    - one cell's impulses, for callers that weigh each kernel themselves (surfaces):
          uint x = gabor3Seed(cell, g.offset);
          int n = gabor3Count(x, g);
          for (int k = 0; k < n; k++) {
              vec3 xi; float w; vec3 F;
              gabor3Impulse(x, g, xi, w, F);  // position in the cell (cell units), weight,
              ...                             // frequency vector F d (cycles/px)
          }
    - <float> gabor3Variance(<Gabor3Params> g)    closed form, docs/spec.md §12
    - <float> gabor3KernelSlice(<vec2> x, <float> dz, <vec3> F, <Gabor3Params> g)
          the kernel at (x, dz) px of frequency vector F: on a plane at height offset dz a
          2-D Gabor kernel of weight exp(-pi a^2 dz^2), frequency F.xy, phase 2 pi F.z dz
    - <float> gaborNoiseSpectrum3(<vec2> f, <ivec3> cell, <float> fz, <int> M, <Gabor3Params> g)
          power spectrum of the slice at height fz (cell units in [0, 1)) of cell layer
          cell.z, by spectral sums over the (2M+1)^2 x 3 cells around `cell`; f in cycles/px
options:
    - gabor.glsl's GABOR_MODE (GABOR_ANISOTROPIC, GABOR_ISOTROPIC, GABOR_BAND_LIMITED)
          compiles the mode in; -1 reads g.mode
examples:
    - float n = gaborNoise3(vec3(p, z), gabor3Params(1.0, 0.05, 0.0625, vec3(0.0, 0.0, 1.0),
          64.0, GABOR_ISOTROPIC, 0u));
license: MIT
*/

#ifndef FNC_GABOR3
#define FNC_GABOR3

#include "gabor.glsl"

struct Gabor3Params {
    float K;          // envelope magnitude
    float a;          // envelope width, 1/px
    float F0;         // carrier frequency, cycles/px
    float impulses;   // mean impulses per cell
    int mode;         // GABOR_ANISOTROPIC, GABOR_ISOTROPIC, GABOR_BAND_LIMITED
    uint offset;      // global seed offset
    float radius;     // kernel radius = cell width, px
    vec3 direction;   // anisotropic: the unit vector d
    float parts;      // the Poisson count in c = ceil(impulses / 64) parts ...
    float threshold;  // ... each by Knuth's product down to exp(-impulses / c)
    float F0min;      // band-limited: F = F0min + F0span uF (7th draw), cycles/px
    float F0span;
    float azimuthMin; // band-limited: phi = azimuthMin + azimuthSpan u2
    float azimuthSpan;
    float zMin;       // band-limited: d.z = zMin + zSpan u1 (sine of the elevation)
    float zSpan;
};

Gabor3Params gabor3Params(float K, float a, float F0, vec3 direction, float impulses, int mode,
                          uint offset) {
    float c = ceil(impulses / GABOR_POISSON_CHUNK);
    return Gabor3Params(K, a, F0, impulses, mode, offset, gaborRadius(a), direction, c,
                        exp(-(impulses / c)), F0, 0.0, 0.0, GABOR_PI, -1.0, 2.0);
}

// band-limited ranges: F on [F0min, F0max], azimuth on [azimuthMin, azimuthMax], elevation
// area-uniform on [elevationMin, elevationMax] (rad, within [-pi/2, pi/2])
Gabor3Params gabor3BandLimits(Gabor3Params g, float F0min, float F0max, float azimuthMin,
                              float azimuthMax, float elevationMin, float elevationMax) {
    g.F0min = F0min;
    g.F0span = F0max - F0min;
    g.azimuthMin = azimuthMin;
    g.azimuthSpan = azimuthMax - azimuthMin;
    g.zMin = sin(elevationMin);
    g.zSpan = sin(elevationMax) - g.zMin;
    return g;
}

int gabor3ModeOf(Gabor3Params g) {
    return GABOR_MODE == -1 ? g.mode : GABOR_MODE;
}

// variance, docs/spec.md §12: lambda/3 K^2/2 (2a^2)^(-3/2) (1 + C), lambda = impulses / r^3
float gabor3Variance(Gabor3Params g) {
    float lambda = g.impulses / (g.radius * g.radius * g.radius);
    float carrier = exp(-2.0 * GABOR_PI * g.F0 * g.F0 / (g.a * g.a));
    if (gabor3ModeOf(g) == GABOR_BAND_LIMITED) {
        GaborParams h = gaborParams(g.K, g.a, g.F0, 0.0, g.impulses, GABOR_BAND_LIMITED, 0u);
        carrier = gaborBandCarrier(gaborBandLimits(h, g.F0min, g.F0min + g.F0span, 0.0, 0.0));
    }
    float a2 = 2.0 * g.a * g.a;
    return lambda / 3.0 * g.K * g.K / 2.0 / (a2 * sqrt(a2)) * (1.0 + carrier);
}

// 10 low bits of v to every third bit position (bit b -> bit 3b)
uint gabor3SpreadBits(uint v) {
    v &= 0x3FFu;
    v = (v | (v << 16u)) & 0x030000FFu;
    v = (v | (v << 8u)) & 0x0300F00Fu;
    v = (v | (v << 4u)) & 0x030C30C3u;
    v = (v | (v << 2u)) & 0x09249249u;
    return v;
}

// 3-D Morton code of the low 10 bits: bit b of x -> 3b, of y -> 3b + 1, of z -> 3b + 2
uint gabor3Morton(uvec3 c) {
    return gabor3SpreadBits(c.x) | (gabor3SpreadBits(c.y) << 1u) | (gabor3SpreadBits(c.z) << 2u);
}

// a 32-bit mixer (xor-shift-multiply; a bijection with mix(0) = 0)
uint gabor3Mix(uint x) {
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}

// cell seed, docs/spec.md §12 step 2: (morton3(low 10 bits) XOR mix(high 6 bits)) + offset,
// coordinates mod 2^16 (period 65536 cells per axis), never 0
uint gabor3Seed(ivec3 c, uint offset) {
    uvec3 u = uvec3(c) & 0xFFFFu;
    uvec3 high = u >> 10u;
    uint s = (gabor3Morton(u) ^ gabor3Mix(high.x | (high.y << 6u) | (high.z << 12u))) + offset;
    return s == 0u ? 1u : s;
}

// the cell's impulse count (Poisson, gabor.glsl's draw), advancing the generator x
int gabor3Count(inout uint x, Gabor3Params g) {
    return gaborPoisson(x, g.parts, g.threshold);
}

// the unit vector of an impulse's kernel from its 5th and 6th draws u1, u2
vec3 gabor3Direction(float u1, float u2, Gabor3Params g) {
    int mode = gabor3ModeOf(g);
    if (mode == GABOR_ANISOTROPIC) return g.direction;
    float z = mode == GABOR_BAND_LIMITED ? g.zMin + g.zSpan * u1 : 2.0 * u1 - 1.0;
    float phi = mode == GABOR_BAND_LIMITED ? g.azimuthMin + g.azimuthSpan * u2 : GABOR_TAU * u2;
    float s = sqrt(max(1.0 - z * z, 0.0));
    return vec3(s * cos(phi), s * sin(phi), z);
}

// the next impulse, in the stream's order: position xi in the cell (cell units), weight w,
// then its frequency vector F d (cycles/px); band-limited: F from a 7th draw
void gabor3Impulse(inout uint x, Gabor3Params g, out vec3 xi, out float w, out vec3 F) {
    xi.x = gaborUniform(x);
    xi.y = gaborUniform(x);
    xi.z = gaborUniform(x);
    w = -1.0 + 2.0 * gaborUniform(x);
    float u1 = gaborUniform(x);
    float u2 = gaborUniform(x);
    float frequency = g.F0;
    if (gabor3ModeOf(g) == GABOR_BAND_LIMITED) frequency = g.F0min + g.F0span * gaborUniform(x);
    F = frequency * gabor3Direction(u1, u2, g);
}

// the kernel in radius units, d = x / r with |d|^2 = d2 < 1; F in cycles/px
float gabor3Kernel(vec3 d, float d2, vec3 F, Gabor3Params g) {
    return g.K * exp2(GABOR_LOG2_CUTOFF * d2) * cos(GABOR_TAU * g.radius * dot(d, F));
}

// the 3-D kernel at (x, dz) px, frequency vector F (cycles/px), untruncated: the slice of a
// kernel at height offset dz is a 2-D Gabor kernel of weight exp(-pi a^2 dz^2), frequency
// F.xy and phase 2 pi F.z dz
float gabor3KernelSlice(vec2 x, float dz, vec3 F, Gabor3Params g) {
    float envelope = g.K * exp(-GABOR_PI * g.a * g.a * (dot(x, x) + dz * dz));
    return envelope * cos(GABOR_TAU * (dot(F.xy, x) + F.z * dz));
}

// w times the slice kernel (as gabor3KernelSlice) filtered by gabor.glsl's GaborFilter h of
// the in-plane footprint S (px^2), docs/spec.md §12: at d = point - impulse (radius units),
// d2 = d.xy^T B^-1 d.xy + d.z^2 < 1
float gabor3KernelFiltered(float w, vec3 d, float d2, vec3 F, GaborFilter h, Gabor3Params g) {
    float inplane = length(F.xy);
    vec2 u = inplane > 0.0 ? F.xy / inplane : vec2(1.0, 0.0);
    float weight = h.scale * gaborFilteredWeight(inplane, u, h.M);
    float phase = GABOR_TAU * g.radius * (dot(h.Binv * F.xy, d.xy) + F.z * d.z);
    return w * weight * g.K * exp2(GABOR_LOG2_CUTOFF * d2) * cos(phase);
}

// one cell's kernels at d0 = point - cell corner (cell units), filtered by h where `filtered`
// (a constant: the unfiltered sum compiles without the filter), truncated where the envelope
// is the cutoff; parts = 0 skips the cell
float gabor3CellSum(vec3 d0, uint seed, GaborFilter h, bool filtered, Gabor3Params g,
                    float parts) {
    uint x = seed;
    int n = gaborPoisson(x, parts, g.threshold);
    float sum = 0.0;
    for (int k = 0; k < n; k++) {
        vec3 xi; float w; vec3 F;
        gabor3Impulse(x, g, xi, w, F);
        vec3 d = d0 - xi;                              // radius units
        float d2 = filtered ? dot(d.xy, h.Binv * d.xy) + d.z * d.z : dot(d, d);
        if (d2 < 1.0) sum += filtered ? gabor3KernelFiltered(w, d, d2, F, h, g)
                                      : w * gabor3Kernel(d, d2, F, g);
    }
    return sum;
}

// the sum at q (cell units, relative to `cell`) over the cells a kernel can reach: 3x3x3, or
// filtered the widened support (at most GABOR_FILTER_CELLS each side in x, y; one layer each
// side in z, the slice's kernels unwidened in z)
float gabor3Sum(vec3 q, ivec3 cell, GaborFilter h, bool filtered, Gabor3Params g) {
    vec3 own = floor(q);
    vec3 f = q - own;
    ivec3 base = cell + ivec3(own);
    int cells = filtered ? h.cells : 1;
    float sum = 0.0;
    for (int dk = -1; dk <= 1; dk++)
    for (int dj = -cells; dj <= cells; dj++)
    for (int di = -cells; di <= cells; di++) {
        vec3 o = vec3(float(di), float(dj), float(dk));
        vec3 gap = max(max(o - f, f - o - 1.0), 0.0);  // to the cell's nearest point
        float reach2 = filtered ? dot(gap.xy, gap.xy) / (h.reach * h.reach) + gap.z * gap.z
                                : dot(gap, gap);
        float parts = reach2 < 1.0 ? g.parts : 0.0;
        sum += gabor3CellSum(f - o, gabor3Seed(base + ivec3(di, dj, dk), g.offset), h, filtered,
                             g, parts);
    }
    return sum;
}

// noise at q (cell units) relative to the integer cell `cell`: the 3x3x3 cells around q
float gaborNoise3(vec3 q, ivec3 cell, Gabor3Params g) {
    GaborFilter none;                                  // unread: the unfiltered sum
    return gabor3Sum(q, cell, none, false, g);
}

// gabor3CellSum at four points of one height at once: dx, dy, dz = points - cell corner (cell
// units); one pass of the generator serves all four
vec4 gabor3Cell4(vec4 dx, vec4 dy, float dz, uint seed, Gabor3Params g, float parts) {
    uint x = seed;
    int n = gaborPoisson(x, parts, g.threshold);
    vec4 sum = vec4(0.0);
    for (int k = 0; k < n; k++) {
        vec3 xi; float w; vec3 F;
        gabor3Impulse(x, g, xi, w, F);
        for (int i = 0; i < 4; i++) {
            vec3 d = vec3(dx[i], dy[i], dz) - xi;
            float d2 = dot(d, d);
            if (d2 < 1.0) sum[i] += w * gabor3Kernel(d, d2, F, g);  // truncated at the radius
        }
    }
    return sum;
}

// the slice's noise at the four corners q, q + (s.x, 0, 0), q + (0, s.y, 0), q + (s, 0) of a
// pixel quad (cell units, relative to `cell`): each cell's impulses regenerated once for four
// points, as gabor.glsl's gaborNoise4
vec4 gaborNoise3Quad(vec3 q, vec2 s, ivec3 cell, Gabor3Params g) {
    vec3 low = vec3(min(q.xy, q.xy + s), q.z);
    vec3 own = floor(low);
    vec4 dx = vec4(q.x, q.x + s.x, q.x, q.x + s.x) - own.x;
    vec4 dy = vec4(q.y, q.y, q.y + s.y, q.y + s.y) - own.y;
    float dz = q.z - own.z;
    ivec2 reach = ivec2(floor(max(q.xy, q.xy + s) - own.xy)) + 1;  // the quad may span cells
    ivec3 base = cell + ivec3(own);
    vec2 lo = vec2(min(dx.x, dx.y), min(dy.x, dy.z));               // the quad's bounding box
    vec2 hi = vec2(max(dx.x, dx.y), max(dy.x, dy.z));
    vec4 sum = vec4(0.0);
    for (int dk = -1; dk <= 1; dk++)
    for (int dj = -1; dj <= reach.y; dj++)
    for (int di = -1; di <= reach.x; di++) {
        vec3 o = vec3(float(di), float(dj), float(dk));
        vec2 gap = max(max(o.xy - hi, lo - o.xy - 1.0), 0.0);       // box to cell
        float gz = max(max(o.z - dz, dz - o.z - 1.0), 0.0);
        float parts = dot(gap, gap) + gz * gz < 1.0 ? g.parts : 0.0;
        sum += gabor3Cell4(dx - o.x, dy - o.y, dz - o.z,
                           gabor3Seed(base + ivec3(di, dj, dk), g.offset), g, parts);
    }
    return sum;
}

// noise at p in px (absolute; loses precision far from the origin)
float gaborNoise3(vec3 p, Gabor3Params g) {
    return gaborNoise3(p / g.radius, ivec3(0), g);
}

// the slice through q (cell units, relative to `cell`) averaged over an in-plane Gaussian
// footprint of covariance S (px^2); the mean 0 where det(B)^-1/2, a bound of the filtered
// variance over sigma^2, is below GABOR_FILTER_FLOOR^2
float gaborNoise3Footprint(vec3 q, ivec3 cell, mat2 S, Gabor3Params g) {
    GaborParams plane = gaborParams(g.K, g.a, g.F0, 0.0, g.impulses, g.mode, g.offset);
    GaborFilter h = gaborFilter(S, plane);
    if (h.scale < GABOR_FILTER_FLOOR * GABOR_FILTER_FLOOR) return 0.0;
    return gabor3Sum(q, cell, h, true, g);
}

// power spectrum of the slice of one kernel at height offset dz (px), docs/spec.md §12:
// K^2/(4a^4) exp(-2 pi a^2 dz^2) [e^2(f - Fxy) + e^2(f + Fxy) + 2 cos(4 pi Fz dz) e(f - Fxy) e(f + Fxy)]
float gabor3SlicePower(vec2 f, vec3 F, float dz, Gabor3Params g) {
    float s = GABOR_PI / (g.a * g.a);
    vec2 minus = f - F.xy, plus = f + F.xy;
    float em = exp(-s * dot(minus, minus)), ep = exp(-s * dot(plus, plus));
    float scale = g.K / (2.0 * g.a * g.a);
    return scale * scale * exp(-2.0 * GABOR_PI * g.a * g.a * dz * dz)
         * (em * em + ep * ep + 2.0 * cos(2.0 * GABOR_TAU * F.z * dz) * em * ep);
}

// spectral sums of the slice at height fz (cell units, in [0, 1)) of cell layer cell.z:
// (1/A) sum |G_i(f)|^2 over the (2M+1)^2 x 3 cells around `cell`, A = (2M+1)^2 r^2
float gaborNoiseSpectrum3(vec2 f, ivec3 cell, float fz, int M, Gabor3Params g) {
    float sum = 0.0;
    for (int dk = -1; dk <= 1; dk++)
    for (int dj = -M; dj <= M; dj++)
    for (int di = -M; di <= M; di++) {
        uint x = gabor3Seed(cell + ivec3(di, dj, dk), g.offset);
        int n = gabor3Count(x, g);
        for (int k = 0; k < n; k++) {
            vec3 xi; float w; vec3 F;
            gabor3Impulse(x, g, xi, w, F);
            float dz = fz - float(dk) - xi.z;       // cell units = radius units
            if (dz * dz < 1.0) sum += w * w * gabor3SlicePower(f, F, dz * g.radius, g);
        }
    }
    float side = float(2 * M + 1) * g.radius;
    return sum / (side * side);
}

#endif
