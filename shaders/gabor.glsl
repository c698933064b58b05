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
#define GABOR_PI 3.14159265358979
#define GABOR_TAU 6.28318530717959
#define GABOR_INV_2_32 2.3283064365386963e-10

struct GaborParams {
    float K;         // envelope magnitude
    float a;         // envelope width, 1/px
    float F0;        // carrier frequency, cycles/px
    float omega0;    // carrier orientation, rad
    float impulses;  // mean impulses per cell
    int mode;        // GABOR_ANISOTROPIC or GABOR_ISOTROPIC
    uint offset;     // global seed offset
    float radius;    // kernel radius = cell width, px
};

// kernel radius: the envelope falls to GABOR_CUTOFF at r = sqrt(-ln cutoff / pi) / a
float gaborRadius(float a) {
    return sqrt(-log(GABOR_CUTOFF) / GABOR_PI) / a;
}

GaborParams gaborParams(float K, float a, float F0, float omega0, float impulses, int mode,
                        uint offset) {
    return GaborParams(K, a, F0, omega0, impulses, mode, offset, gaborRadius(a));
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
    x *= 3039177861u;
    return float(x) * GABOR_INV_2_32;
}

// Poisson count of mean m by Knuth's product, split in ceil(m/64) parts of mean m/c
int gaborPoisson(inout uint x, float m) {
    float c = ceil(m / GABOR_POISSON_CHUNK);
    float g = exp(-(m / c));
    int k = 0;
    for (float part = 0.0; part < c; part += 1.0) {
        float t = gaborUniform(x);
        while (t > g) { k++; t *= gaborUniform(x); }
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

// sum of the kernels of one cell at d0 = point - cell corner (cell units)
float gaborCell(vec2 d0, uint seed, GaborParams g) {
    uint x = seed;
    int n = gaborPoisson(x, g.impulses);
    float sum = 0.0;
    for (int k = 0; k < n; k++) {
        vec2 xi; float w, omega;
        gaborImpulse(x, xi, w, omega);
        vec2 d = d0 - xi;
        if (dot(d, d) < 1.0)                         // truncated at the radius
            sum += w * gaborKernel(d * g.radius, g.K, g.a, g.F0, gaborOrientation(omega, g));
    }
    return sum;
}

// noise at q (cell units) relative to integer cell `cell`: sum over the 3x3 cells around q
float gaborNoise(vec2 q, ivec2 cell, GaborParams g) {
    vec2 own = floor(q);
    vec2 f = q - own;
    ivec2 base = cell + ivec2(own);
    float sum = 0.0;
    for (int dj = -1; dj <= 1; dj++)
    for (int di = -1; di <= 1; di++) {
        ivec2 c = base + ivec2(di, dj);
        sum += gaborCell(f - vec2(di, dj), gaborCellSeed(c, g.offset), g);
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
    int n = gaborPoisson(x, g.impulses);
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
