/*
contributors: gabor-viewer authors
description: |
    Gabor noise by sparse convolution (Lagae, Lefebvre, Drettakis, Dutré 2009). Random
    impulses are scattered over a grid of cells of width r (the kernel radius); each carries a
    Gabor kernel, a Gaussian envelope times a cosine carrier. The power spectrum is set by
    K (magnitude), a (width, 1/px), F0 (frequency, cycles/px) and omega0 (orientation, rad).
    Each cell's impulses are regenerated from its Morton code plus a global offset, so the
    noise needs no storage; it repeats after 65536 cells in each direction.
    The stream (seed, LCG, Poisson count, draw order) is bit-exact with the numpy twin
    viewer/reference.py and with the 2009 paper's example code.
use:
    - GaborParams gaborParams(<float> K, <float> a, <float> F0, <float> omega0,
          <float> impulses, <int> mode, <uint> offset)
    - <float> gaborNoise(<vec2> p, <GaborParams> g)           p in px, for |p| < ~1e5
    - <float> gaborNoise(<vec2> q, <ivec2> cell, <GaborParams> g)
          q in cell units (px / g.radius) relative to the integer cell `cell`: keep q small
          and carry the large part of a world position in `cell` (exact at any distance)
    - <vec4> gaborNoise4(<vec2> q, <vec2> s, <ivec2> cell, <GaborParams> g)
          the same at q, q + (s.x, 0), q + (0, s.y), q + s: a 2x2 pixel quad in one pass
    - <float> gaborKernel(<vec2> x, <float> K, <float> a, <float> F0, <float> omega)
    - <float> gaborKernelSpectrum(<vec2> f, <float> K, <float> a, <float> F0, <float> omega)
          f in cycles/px
    - <float> gaborNoiseSpectrum(<vec2> f, <ivec2> cell, <int> M, <GaborParams> g)
          power spectrum estimate from the impulses of the (2M+1)^2 cells around `cell`
    - <float> gaborRadius(<float> a), gaborVariance(<GaborParams> g)
options:
    - GABOR_CUTOFF: envelope value at the truncation radius (default 0.05)
    - GABOR_POISSON_CHUNK: Poisson means above this are split into equal parts (default 64.0)
    - GABOR_ANISOTROPIC, GABOR_ISOTROPIC: values of the mode argument (0, 1)
    - GABOR_MODE: one of those two to compile the mode in (g.mode is then ignored); default -1
          reads g.mode at run time. Compiled in, anisotropic noise skips a sin and a cos per
          impulse on hardware that evaluates both sides of a select (llvmpipe does)
license: MIT
*/

#ifndef FNC_GABORNOISE
#define FNC_GABORNOISE

#ifndef GABOR_CUTOFF
#define GABOR_CUTOFF 0.05
#endif
#ifndef GABOR_POISSON_CHUNK
#define GABOR_POISSON_CHUNK 64.0
#endif
#define GABOR_ANISOTROPIC 0
#define GABOR_ISOTROPIC 1
#ifndef GABOR_MODE
#define GABOR_MODE -1
#endif
#define GABOR_PI 3.14159265358979
#define GABOR_TAU 6.28318530717959
#define GABOR_INV_2_32 2.3283064365386963e-10
#define GABOR_LCG 3039177861u
#define GABOR_LCG_2 1362754841u          // 3039177861^j mod 2^32: j draws in one multiply
#define GABOR_LCG_3 1767295485u
#define GABOR_LCG_4 2170317937u
#define GABOR_LOG2_CUTOFF -4.321928094887363  // log2(0.05): pi a^2 r^2 |d|^2 = -ln(0.05) |d|^2

struct GaborParams {
    float K;         // envelope magnitude
    float a;         // envelope width, 1/px
    float F0;        // carrier frequency, cycles/px
    float omega0;    // carrier orientation, rad
    float impulses;  // mean impulses per cell
    int mode;        // GABOR_ANISOTROPIC or GABOR_ISOTROPIC
    uint offset;     // global seed offset
    float radius;    // kernel radius = cell width, px
    vec2 direction;  // (cos omega0, sin omega0)
    float phase;     // 2 pi F0 r: carrier phase per cell unit
    float parts;     // the Poisson count is drawn in c = ceil(impulses / 64) parts ...
    float threshold; // ... each by Knuth's product down to exp(-impulses / c)
};

// kernel radius: the envelope falls to GABOR_CUTOFF at r = sqrt(-ln cutoff / pi) / a
float gaborRadius(float a) {
    return sqrt(-log(GABOR_CUTOFF) / GABOR_PI) / a;
}

GaborParams gaborParams(float K, float a, float F0, float omega0, float impulses, int mode,
                        uint offset) {
    float r = gaborRadius(a);
    float c = ceil(impulses / GABOR_POISSON_CHUNK);
    return GaborParams(K, a, F0, omega0, impulses, mode, offset, r,
                       vec2(cos(omega0), sin(omega0)), GABOR_TAU * F0 * r, c, exp(-(impulses / c)));
}

// sigma^2 = lambda * E[w^2] * K^2/(4a^2) * (1 + exp(-2 pi F0^2 / a^2)), E[w^2] = 1/3
float gaborVariance(GaborParams g) {
    float lambda = g.impulses / (g.radius * g.radius);
    return lambda / 3.0 * g.K * g.K / (4.0 * g.a * g.a)
         * (1.0 + exp(-2.0 * GABOR_PI * g.F0 * g.F0 / (g.a * g.a)));
}

// 16 low bits of v to the even bit positions
uint gaborSpreadBits(uint v) {
    v &= 0xFFFFu;
    v = (v | (v << 8u)) & 0x00FF00FFu;
    v = (v | (v << 4u)) & 0x0F0F0F0Fu;
    v = (v | (v << 2u)) & 0x33333333u;
    v = (v | (v << 1u)) & 0x55555555u;
    return v;
}

// Morton code: bit k of i -> bit 2k, bit k of j -> bit 2k+1 (i, j mod 2^16)
uint gaborMorton(uvec2 c) {
    return gaborSpreadBits(c.x) | (gaborSpreadBits(c.y) << 1u);
}

// cell seed s = morton + offset (mod 2^32), never 0
uint gaborCellSeed(ivec2 c, uint offset) {
    uint s = gaborMorton(uvec2(c)) + offset;
    return s == 0u ? 1u : s;
}

// LCG x <- x * 3039177861 (mod 2^32); u = float(x) / 2^32
float gaborUniform(inout uint x) {
    x *= GABOR_LCG;
    return float(x) * GABOR_INV_2_32;
}

// Poisson count by Knuth's product, in `parts` parts: t = u(); while (t > g) { k++; t *= u(); }
// (g = exp(-m/c) for mean m in c parts, see gaborParams). Four draws per trip of the loop,
// then the count and the generator are set back to where the one-draw loop would stop.
int gaborPoisson(inout uint x, float parts, float g) {
    int k = 0;
    for (float part = 0.0; part < parts; part += 1.0) {
        float t = gaborUniform(x);
        while (t > g) {
            uint x1 = x * GABOR_LCG, x2 = x * GABOR_LCG_2, x3 = x * GABOR_LCG_3, x4 = x * GABOR_LCG_4;
            float t1 = t * (float(x1) * GABOR_INV_2_32);
            float t2 = t1 * (float(x2) * GABOR_INV_2_32);
            float t3 = t2 * (float(x3) * GABOR_INV_2_32);
            t = t3 * (float(x4) * GABOR_INV_2_32);
            int above = int(t1 > g) + int(t2 > g) + int(t3 > g);  // products only fall
            k += above + 1;
            x = above == 0 ? x1 : above == 1 ? x2 : above == 2 ? x3 : x4;
        }
    }
    return k;
}

// Gabor kernel, report eq. 1: g(x) = K exp(-pi a^2 |x|^2) cos(2 pi F0 (x . (cos w, sin w)))
float gaborKernel(vec2 x, float K, float a, float F0, float omega) {
    float envelope = K * exp(-GABOR_PI * a * a * dot(x, x));
    float carrier = cos(GABOR_TAU * F0 * dot(x, vec2(cos(omega), sin(omega))));
    return envelope * carrier;
}

// one impulse, in the stream's order: position (x, y) in the cell, weight w, orientation
void gaborImpulse(inout uint x, out vec2 xi, out float w, out float omega) {
    xi.x = gaborUniform(x);
    xi.y = gaborUniform(x);
    w = -1.0 + 2.0 * gaborUniform(x);
    omega = GABOR_TAU * gaborUniform(x);
}

// orientation of an impulse's kernel: its own in isotropic mode, else omega0
float gaborOrientation(float omega, GaborParams g) {
    return g.mode == GABOR_ISOTROPIC ? omega : g.omega0;
}

// carrier direction (cos, sin) of an impulse's kernel; GABOR_MODE compiles the mode in, so
// that anisotropic noise computes no per-impulse sin/cos even where both sides of a select run
vec2 gaborDirection(float omega, GaborParams g) {
#if GABOR_MODE == GABOR_ANISOTROPIC
    return g.direction;
#elif GABOR_MODE == GABOR_ISOTROPIC
    return vec2(cos(omega), sin(omega));
#else
    return g.mode == GABOR_ISOTROPIC ? vec2(cos(omega), sin(omega)) : g.direction;
#endif
}

// the kernel in cell units, d = x / r with |d| < 1: eq. 1 with pi a^2 r^2 = -ln(cutoff) folded
// into exp2, and the carrier's 2 pi F0 r into g.phase
float gaborKernelCell(vec2 d, float d2, vec2 direction, GaborParams g) {
    return g.K * exp2(GABOR_LOG2_CUTOFF * d2) * cos(g.phase * dot(d, direction));
}

#ifdef GABOR_COUNT_KERNELS
float gaborKernelCount = 0.0;  // benchmarks: kernels evaluated by this fragment
#endif

// sum of the kernels of one cell at d0 = point - cell corner (cell units); parts = 0 skips it
float gaborCell(vec2 d0, uint seed, GaborParams g, float parts) {
    uint x = seed;
    int n = gaborPoisson(x, parts, g.threshold);
    float sum = 0.0;
    for (int k = 0; k < n; k++) {
        vec2 xi; float w, omega;
        gaborImpulse(x, xi, w, omega);
        vec2 d = d0 - xi;
        float d2 = dot(d, d);
        if (d2 < 1.0) {                              // truncated at the radius
            sum += w * gaborKernelCell(d, d2, gaborDirection(omega, g), g);
#ifdef GABOR_COUNT_KERNELS
            gaborKernelCount += 1.0;
#endif
        }
    }
    return sum;
}

// squared distance from f (in [0,1)^2) to the nearest point of the cell at offset o
float gaborCellDistance2(vec2 f, vec2 o) {
    vec2 gap = max(max(o - f, f - o - 1.0), 0.0);
    return dot(gap, gap);
}

// noise at q (cell units) relative to integer cell `cell`: sum over the 3x3 cells around q
float gaborNoise(vec2 q, ivec2 cell, GaborParams g) {
    vec2 own = floor(q);
    vec2 f = q - own;
    ivec2 base = cell + ivec2(own);
    float sum = 0.0;
    for (int dj = -1; dj <= 1; dj++)
    for (int di = -1; di <= 1; di++) {
        vec2 o = vec2(float(di), float(dj));
        // a cell none of whose points reaches f draws nothing (zero parts skip its loops)
        float parts = gaborCellDistance2(f, o) < 1.0 ? g.parts : 0.0;
        sum += gaborCell(f - o, gaborCellSeed(base + ivec2(di, dj), g.offset), g, parts);
    }
    return sum;
}

// gaborCell at four points at once: dx, dy = points - cell corner (cell units); one pass of
// the generator serves all four
vec4 gaborCell4(vec4 dx, vec4 dy, uint seed, GaborParams g, float parts) {
    uint x = seed;
    int n = gaborPoisson(x, parts, g.threshold);
    vec4 sum = vec4(0.0);
    for (int k = 0; k < n; k++) {
        vec2 xi; float w, omega;
        gaborImpulse(x, xi, w, omega);
        vec2 direction = gaborDirection(omega, g);
        for (int i = 0; i < 4; i++) {
            vec2 d = vec2(dx[i], dy[i]) - xi;
            float d2 = dot(d, d);
            if (d2 < 1.0) sum[i] += w * gaborKernelCell(d, d2, direction, g);  // truncated
        }
    }
    return sum;
}

// noise at the four corners q, q + (s.x, 0), q + (0, s.y), q + s of a pixel quad (cell units,
// relative to `cell`). Regenerating each cell's impulses once for four points instead of
// four times makes a 2x2 block of pixels about twice as fast as four gaborNoise calls.
vec4 gaborNoise4(vec2 q, vec2 s, ivec2 cell, GaborParams g) {
    vec2 low = min(q, q + s);
    vec2 own = floor(low);
    vec4 dx = vec4(q.x, q.x + s.x, q.x, q.x + s.x) - own.x;
    vec4 dy = vec4(q.y, q.y, q.y + s.y, q.y + s.y) - own.y;
    ivec2 reach = ivec2(floor(max(q, q + s) - own)) + 1;   // the quad may span several cells
    ivec2 base = cell + ivec2(own);
    vec2 lo = vec2(min(dx.x, dx.y), min(dy.x, dy.z));      // the quad's bounding box
    vec2 hi = vec2(max(dx.x, dx.y), max(dy.x, dy.z));
    vec4 sum = vec4(0.0);
    for (int dj = -1; dj <= reach.y; dj++)
    for (int di = -1; di <= reach.x; di++) {
        vec2 o = vec2(float(di), float(dj));
        vec2 gap = max(max(o - hi, lo - o - 1.0), 0.0);   // box to cell distance
        float parts = dot(gap, gap) < 1.0 ? g.parts : 0.0;
        sum += gaborCell4(dx - o.x, dy - o.y, gaborCellSeed(base + ivec2(di, dj), g.offset), g,
                          parts);
    }
    return sum;
}

// noise at p in px (absolute; loses precision far from the origin, see the cell-local form)
float gaborNoise(vec2 p, GaborParams g) {
    return gaborNoise(p / g.radius, ivec2(0), g);
}

// kernel spectrum, report eq. 2: G(f) = K/(2a^2) [exp(-pi|f-F|^2/a^2) + exp(-pi|f+F|^2/a^2)]
float gaborKernelSpectrum(vec2 f, float K, float a, float F0, float omega) {
    vec2 F = F0 * vec2(cos(omega), sin(omega));
    float s = GABOR_PI / (a * a);
    return K / (2.0 * a * a) * (exp(-s * dot(f - F, f - F)) + exp(-s * dot(f + F, f + F)));
}

// spectral Gabor sum of one cell: sum of w^2 |G(f; omega_i)|^2 over its impulses
float gaborCellSpectrum(vec2 f, uint seed, GaborParams g) {
    uint x = seed;
    int n = gaborPoisson(x, g.parts, g.threshold);
    float sum = 0.0;
    for (int k = 0; k < n; k++) {
        vec2 xi; float w, omega;
        gaborImpulse(x, xi, w, omega);
        float G = gaborKernelSpectrum(f, g.K, g.a, g.F0, gaborOrientation(omega, g));
        sum += w * w * G * G;
    }
    return sum;
}

// noise power spectrum by spectral Gabor sums over the (2M+1)^2 cells around `cell`:
// P(f) = 1/A sum_i w_i^2 |G(f; omega_i)|^2, A = (2M+1)^2 r^2; E[P] = lambda E[w^2] E|G|^2
float gaborNoiseSpectrum(vec2 f, ivec2 cell, int M, GaborParams g) {
    float sum = 0.0;
    for (int dj = -M; dj <= M; dj++)
    for (int di = -M; di <= M; di++)
        sum += gaborCellSpectrum(f, gaborCellSeed(cell + ivec2(di, dj), g.offset), g);
    float side = float(2 * M + 1) * g.radius;
    return sum / (side * side);
}


#endif
