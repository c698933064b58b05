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
    viewer/core/reference.py and with the 2009 paper's example code.
use:
    - GaborParams gaborParams(<float> K, <float> a, <float> F0, <float> omega0,
          <float> impulses, <int> mode, <uint> offset)
    - GaborParams gaborBandLimits(<GaborParams> g, <float> F0min, <float> F0max,
          <float> omegaMin, <float> omegaMax)
          the ranges band-limited noise draws each kernel's frequency and orientation from
    - GaborParams gaborPeriodic(<GaborParams> g, <ivec2> period, <vec2> cell)
          tileable noise: period.x by period.y cells of cell.x by cell.y px (each >= radius),
          repeating every period * cell px; q is then in these cells' units
    - <float> gaborNoise(<vec2> p, <GaborParams> g)           p in px, for |p| < ~1e5
    - <float> gaborNoise(<vec2> q, <ivec2> cell, <GaborParams> g)
          q in cell units (px / g.cell) relative to the integer cell `cell`: keep q small
          and carry the large part of a world position in `cell` (exact at any distance)
    - <vec4> gaborNoise4(<vec2> q, <vec2> s, <ivec2> cell, <GaborParams> g)
          the same at q, q + (s.x, 0), q + (0, s.y), q + s: a 2x2 pixel quad in one pass
    - <float> gaborKernel(<vec2> x, <float> K, <float> a, <float> F0, <float> omega)
    - <float> gaborKernelSpectrum(<vec2> f, <float> K, <float> a, <float> F0, <float> omega)
          f in cycles/px
    - <float> gaborNoiseSpectrum(<vec2> f, <ivec2> cell, <int> M, <GaborParams> g)
          power spectrum estimate from the impulses of the (2M+1)^2 cells around `cell`
    - <float> gaborRadius(<float> a), gaborVariance(<GaborParams> g)
    - <float> gaborNoiseFiltered(<vec2> q, <ivec2> cell, <mat2> J, [<float> s,] <GaborParams> g)
          the noise averaged over a Gaussian pixel filter of s output px (default
          GABOR_FILTER_WIDTH), J = d(noise px)/d(output px) (columns: per output x, per
          output y; at zoom z, mat2(1/z)); non-finite J: the unfiltered noise
    - <float> gaborNoiseFiltered(<vec2> p, <GaborParams> g)
          fragment shaders: the same with J = mat2(dFdx(p), dFdy(p)), p in px
    - <float> gaborNoiseFootprint(<vec2> q, <ivec2> cell, <mat2> S, <GaborParams> g)
          the same for a footprint covariance S = s^2 J J^T (px^2, gaborFootprint(J, s))
    - <vec2> gaborComplex(<vec2> q, <ivec2> cell, <GaborParams> g), gaborComplex(<vec2> p, g)
          the complex sum S = (Re, Im), cos and sin of each carrier (docs/spec.md §10):
          Re is gaborNoise; gabor_signal.glsl turns S into phase, intensity, phasor noise
    - <vec2> gaborComplexFootprint(<vec2> q, <ivec2> cell, <mat2> S, <GaborParams> g),
      <vec2> gaborComplexFiltered(<vec2> q, <ivec2> cell, <mat2> J, <float> s, <GaborParams> g)
          the same filtered (the filtered kernel is complex too)
    - <float> gaborVarianceFiltered(<mat2> J, [<float> s,] <GaborParams> g)
          variance of the filtered noise, closed form: exact for anisotropic noise and for
          isotropic noise under any J (a Bessel I0 term over the orientations); band-limited
          by GABOR_FILTER_QUADRATURE^2 midpoints over frequency and orientation
options:
    - GABOR_CUTOFF: envelope value at the truncation radius (default 0.05)
    - GABOR_POISSON_CHUNK: Poisson means above this are split into equal parts (default 64.0)
    - GABOR_ANISOTROPIC, GABOR_ISOTROPIC, GABOR_BAND_LIMITED: values of the mode argument
          (0, 1, 2). Band-limited kernels (the 2009 paper's section 3.2) draw their orientation
          uniformly on [omegaMin, omegaMax] from the 4th draw and their frequency uniformly on
          [F0min, F0max] from a 5th, drawn in that mode only
    - GABOR_SPECTRUM_TABLE: the mode value 3. Each kernel's frequency vector is an atom of a
          table, drawn by weight from a 5th draw (inverse CDF, a binary search); needs the table
    - GABOR_TABLE_SIZE: rows of the table, a power of two up to 256 (default 0: no table,
          mode 3 off).
          The includer declares `vec4 GABOR_TABLE[GABOR_TABLE_SIZE]` (as a block member, say)
          before the #include: row j = (Fx, Fy, c_j, 0), F in cycles/px, c_j the cumulative
          probability of atoms 0 … j, rising, with the last atom's and the padding's c = 2
    - GABOR_TABLE: the name of that array (default gaborTable)
    - GABOR_MODE: one of those to compile the mode in (g.mode is then ignored); default -1
          reads g.mode at run time. Compiled in, anisotropic noise skips a sin and a cos per
          impulse on hardware that evaluates both sides of a select (llvmpipe does)
    - GABOR_PERIODIC: 0 compiles the Morton grid of square cells in (gaborPeriodic then
          returns g unchanged), 1 the periodic grid; default -1 follows g.period at run time.
          Compiled in, non-periodic noise pays nothing for the tileable option
    - GABOR_FILTER_WIDTH: the default pixel filter's standard deviation, output px (0.5)
    - GABOR_FILTER_CELLS: filtered noise visits at most this many cells each side of a
          point's own cell (default 2: 5x5); a wider footprint's support is cut there
    - GABOR_FILTER_FLOOR: filtered noise whose sigma is certainly below this fraction of the
          unfiltered sigma is returned as its mean 0, visiting no cells (default 1e-3)
    - GABOR_FILTER_QUADRATURE: midpoints per axis of the band-limited filtered variance (16)
    - GABOR_DERIVATIVES: 0 leaves out the dFdx/dFdy form (shader stages without them)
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
#define GABOR_BAND_LIMITED 2
#define GABOR_SPECTRUM_TABLE 3
#ifndef GABOR_TABLE_SIZE
#define GABOR_TABLE_SIZE 0
#endif
#ifndef GABOR_TABLE
#define GABOR_TABLE gaborTable
#endif
#ifndef GABOR_MODE
#define GABOR_MODE -1
#endif
#ifndef GABOR_PERIODIC
#define GABOR_PERIODIC -1
#endif
#ifndef GABOR_FILTER_WIDTH
#define GABOR_FILTER_WIDTH 0.5
#endif
#ifndef GABOR_FILTER_CELLS
#define GABOR_FILTER_CELLS 2
#endif
#ifndef GABOR_FILTER_FLOOR
#define GABOR_FILTER_FLOOR 1e-3
#endif
#ifndef GABOR_FILTER_QUADRATURE
#define GABOR_FILTER_QUADRATURE 16
#endif
#ifndef GABOR_DERIVATIVES
#define GABOR_DERIVATIVES 1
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
    int mode;        // GABOR_ANISOTROPIC, GABOR_ISOTROPIC, GABOR_BAND_LIMITED, GABOR_SPECTRUM_TABLE
    uint offset;     // global seed offset
    float radius;    // kernel radius = cell width, px
    vec2 direction;  // (cos omega0, sin omega0)
    float phase;     // 2 pi F0 r: carrier phase per cell unit
    float parts;     // the Poisson count is drawn in c = ceil(impulses / 64) parts ...
    float threshold; // ... each by Knuth's product down to exp(-impulses / c)
    float F0min;     // band-limited: frequency F0min + F0span u (5th draw), cycles/px
    float F0span;
    float omegaMin;  // band-limited: orientation omegaMin + omegaScale omega_i, where
    float omegaScale;//   omega_i = 2 pi u is the isotropic angle: omegaScale = span / 2 pi
    vec2 cell;       // cell size, px: (radius, radius), or a tileable grid's
    vec2 reach;      // cell / radius: cell units to radius units
    ivec2 period;    // tileable: seeds repeat every period cells (paper eq. 16); 0: Morton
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
                       vec2(cos(omega0), sin(omega0)), GABOR_TAU * F0 * r, c, exp(-(impulses / c)),
                       F0, 0.0, omega0, 0.0, vec2(r), vec2(1.0), ivec2(0));
}

// the ranges of band-limited noise (other modes ignore them): F uniformly on [F0min, F0max],
// the orientation uniformly on [omegaMin, omegaMax]
GaborParams gaborBandLimits(GaborParams g, float F0min, float F0max, float omegaMin,
                            float omegaMax) {
    g.F0min = F0min;
    g.F0span = F0max - F0min;
    g.omegaMin = omegaMin;
    g.omegaScale = (omegaMax - omegaMin) / GABOR_TAU;
    return g;
}

// tileable noise (paper eq. 16): a grid of period.x by period.y cells of size `cell` px, each
// side >= g.radius, whose seeds repeat with the period; each cell holds lambda * area
// impulses on average, so the noise keeps its density. A zero period leaves g as it is.
GaborParams gaborPeriodic(GaborParams g, ivec2 period, vec2 cell) {
#if GABOR_PERIODIC == 0
    return g;
#endif
    if (period.x <= 0 || period.y <= 0) return g;
    float mean = g.impulses * (cell.x * cell.y) / (g.radius * g.radius);
    g.parts = ceil(mean / GABOR_POISSON_CHUNK);
    g.threshold = exp(-(mean / g.parts));
    g.cell = cell;
    g.reach = cell / g.radius;
    g.period = period;
    return g;
}

// the noise mode: GABOR_MODE where compiled in, else g.mode
int gaborModeOf(GaborParams g) {
    return GABOR_MODE == -1 ? g.mode : GABOR_MODE;
}

bool gaborIsBandLimited(GaborParams g) {
    return gaborModeOf(g) == GABOR_BAND_LIMITED;
}

bool gaborIsTable(GaborParams g) {
    return GABOR_TABLE_SIZE > 0 && gaborModeOf(g) == GABOR_SPECTRUM_TABLE;
}

#if GABOR_TABLE_SIZE > 0
// the row a draw u picks: the first j with u < c_j, i.e. the number of rows with c_j <= u
// (c rises), by a binary search unrolled into one step per bit: no loop, so that llvmpipe's
// cap on a loop's iterations never cuts a spectral sum over many impulses short
#define GABOR_TABLE_STEP(s) if (GABOR_TABLE_SIZE >= 2 * s) low += u >= GABOR_TABLE[low + s - 1].z ? s : 0
int gaborTableIndex(float u) {
    int low = 0;
    GABOR_TABLE_STEP(128); GABOR_TABLE_STEP(64); GABOR_TABLE_STEP(32); GABOR_TABLE_STEP(16);
    GABOR_TABLE_STEP(8); GABOR_TABLE_STEP(4); GABOR_TABLE_STEP(2); GABOR_TABLE_STEP(1);
    return low;
}

// E[exp(-2 pi |F|^2 / a^2)] over the atoms by weight, p_j = min(c_j, 1) - min(c_(j-1), 1)
float gaborTableCarrier(GaborParams g) {
    float sum = 0.0, below = 0.0;
    for (int j = 0; j < GABOR_TABLE_SIZE; j++) {
        float c = min(GABOR_TABLE[j].z, 1.0);
        vec2 F = GABOR_TABLE[j].xy;
        sum += (c - below) * exp(-2.0 * GABOR_PI * dot(F, F) / (g.a * g.a));
        below = c;
    }
    return sum;
}
#endif


// erfc(x) for x >= 0, Abramowitz & Stegun 7.1.26 (absolute error < 1.5e-7)
float gaborErfc(float x) {
    float t = 1.0 / (1.0 + 0.3275911 * x);
    float poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741
               + t * (-1.453152027 + t * 1.061405429))));
    return poly * exp(-x * x);
}

// E[exp(-2 pi F^2 / a^2)] for F uniformly distributed on [F0min, F0min + F0span] (band-limited variance)
float gaborBandCarrier(GaborParams g) {
    float root = sqrt(GABOR_TAU) / g.a;
    float width = g.F0span * root;
    if (width < 1e-2) {  // a narrow band: its midpoint (erfc's error would dominate)
        float mid = root * (g.F0min + 0.5 * g.F0span);
        return exp(-mid * mid);
    }
    return 0.5 * sqrt(GABOR_PI) * (gaborErfc(root * g.F0min) - gaborErfc(root * (g.F0min + g.F0span)))
         / width;
}

// sigma0^2 = lambda E[w^2] K^2/(4 a^2), E[w^2] = 1/3: the variance without its carrier term
float gaborBaseVariance(GaborParams g) {
    float lambda = g.impulses / (g.radius * g.radius);
    return lambda / 3.0 * g.K * g.K / (4.0 * g.a * g.a);
}

// sigma^2 = sigma0^2 (1 + exp(-2 pi F0^2 / a^2)); band-limited: the exp averaged over F;
// spectrum-table: over the atoms
float gaborVariance(GaborParams g) {
    float carrier = gaborIsBandLimited(g) ? gaborBandCarrier(g)
                                          : exp(-2.0 * GABOR_PI * g.F0 * g.F0 / (g.a * g.a));
#if GABOR_TABLE_SIZE > 0
    if (gaborIsTable(g)) carrier = gaborTableCarrier(g);  // spectrum-table: over the atoms
#endif
    return gaborBaseVariance(g) * (1.0 + carrier);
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

// floor modulo i mod n, n > 0, with non-negative operands only (GLSL leaves % of negatives
// undefined)
int gaborFloorMod(int i, int n) {
    return i >= 0 ? i % n : n - 1 - (-i - 1) % n;
}

// periodic cell seed, paper eq. 16: the row-major index of c modulo the period, plus the
// offset (mod 2^32), never 0
uint gaborPeriodicSeed(ivec2 c, ivec2 period, uint offset) {
    uint index = uint(gaborFloorMod(c.y, period.y)) * uint(period.x)
               + uint(gaborFloorMod(c.x, period.x));
    uint s = index + offset;
    return s == 0u ? 1u : s;
}

// the seed of cell c under g's grid: periodic where g has a period, else Morton
uint gaborSeed(ivec2 c, GaborParams g) {
#if GABOR_PERIODIC == 0
    return gaborCellSeed(c, g.offset);
#elif GABOR_PERIODIC == 1
    return gaborPeriodicSeed(c, g.period, g.offset);
#else
    return g.period.x > 0 ? gaborPeriodicSeed(c, g.period, g.offset) : gaborCellSeed(c, g.offset);
#endif
}

// cell units to radius units: the identity for the Morton grid's square cells of width r
vec2 gaborToRadius(vec2 d, GaborParams g) {
#if GABOR_PERIODIC == 0
    return d;
#else
    return d * g.reach;
#endif
}

// LCG x <- x * 3039177861 (mod 2^32); u = float(x) / 2^32
float gaborUniform(inout uint x) {
    x *= GABOR_LCG;
    return float(x) * GABOR_INV_2_32;
}

// the frequency vector of the next impulse's kernel in spectrum-table mode, cycles/px: the
// atom its 5th draw picks (drawn in that mode only; other modes get (0, 0) and draw nothing)
vec2 gaborAtom(inout uint x, GaborParams g) {
#if GABOR_TABLE_SIZE > 0
    if (gaborIsTable(g)) return GABOR_TABLE[gaborTableIndex(gaborUniform(x))].xy;
#endif
    return vec2(0.0);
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

// orientation of an impulse's kernel from its isotropic angle omega = 2 pi u: omega itself
// (isotropic), omegaMin + omegaScale omega (band-limited), else omega0
float gaborOrientation(float omega, GaborParams g) {
    int mode = gaborModeOf(g);
    return mode == GABOR_ISOTROPIC ? omega
         : mode == GABOR_BAND_LIMITED ? g.omegaMin + g.omegaScale * omega : g.omega0;
}

// carrier direction (cos, sin) of an impulse's kernel; GABOR_MODE compiles the mode in, so
// that anisotropic noise computes no per-impulse sin/cos even where both sides of a select run
vec2 gaborDirection(float omega, GaborParams g) {
#if GABOR_MODE == GABOR_ANISOTROPIC
    return g.direction;
#elif GABOR_MODE == GABOR_ISOTROPIC
    return vec2(cos(omega), sin(omega));
#elif GABOR_MODE == GABOR_BAND_LIMITED
    float angle = gaborOrientation(omega, g);
    return vec2(cos(angle), sin(angle));
#elif GABOR_MODE == GABOR_SPECTRUM_TABLE
    return g.direction;                              // unused: the atom gives the direction
#else
    float angle = gaborOrientation(omega, g);
    return g.mode == GABOR_ANISOTROPIC ? g.direction : vec2(cos(angle), sin(angle));
#endif
}

// carrier frequency of the next impulse's kernel: F0, or in band-limited mode
// F0min + F0span u from the impulse's 5th draw (taken in that mode only)
float gaborFrequency(inout uint x, GaborParams g) {
    if (!gaborIsBandLimited(g)) return g.F0;
    return g.F0min + g.F0span * gaborUniform(x);
}

// one impulse's draws, in the stream's order (docs/spec.md §2 step 5): position in the cell,
// weight, isotropic angle omega = 2 pi u, and the 5th draw of band-limited mode (frequency F,
// carrier phase per radius unit 2 pi F r; else F0 and g.phase) or spectrum-table mode (atom)
struct GaborImpulse {
    vec2 xi;
    float w;
    float omega;
    float F;
    float phase;
    vec2 atom;
};

GaborImpulse gaborDraw(inout uint x, GaborParams g) {
    GaborImpulse i;
    gaborImpulse(x, i.xi, i.w, i.omega);
    i.F = gaborFrequency(x, g);                      // band-limited: the 5th draw
    i.phase = gaborIsBandLimited(g) ? GABOR_TAU * g.radius * i.F : g.phase;
    i.atom = gaborAtom(x, g);                        // spectrum-table: the 5th draw
    return i;
}

// the carrier of an impulse's kernel: its direction (the atom's frequency vector in
// spectrum-table mode, with phase 2 pi r) and its phase per radius unit
void gaborCarrier(GaborImpulse i, GaborParams g, out vec2 direction, out float phase) {
    direction = gaborDirection(i.omega, g);
    phase = i.phase;
    if (gaborIsTable(g)) {
        direction = i.atom;
        phase = GABOR_TAU * g.radius;
    }
}

// the kernel in radius units, d = x / r with |d| < 1: eq. 1 with pi a^2 r^2 = -ln(cutoff)
// folded into exp2, and the carrier's 2 pi F r into `phase`
float gaborKernelCell(vec2 d, float d2, vec2 direction, float phase, GaborParams g) {
    return g.K * exp2(GABOR_LOG2_CUTOFF * d2) * cos(phase * dot(d, direction));
}

float gaborKernelCell(vec2 d, float d2, vec2 direction, GaborParams g) {
    return gaborKernelCell(d, d2, direction, g.phase, g);
}

// the complex kernel in radius units (docs/spec.md §10): gaborKernelCell's envelope times
// (cos, sin) of its carrier; .x is gaborKernelCell
vec2 gaborKernelCellComplex(vec2 d, float d2, vec2 direction, float phase, GaborParams g) {
    float t = phase * dot(d, direction);
    return g.K * exp2(GABOR_LOG2_CUTOFF * d2) * vec2(cos(t), sin(t));
}

#ifdef GABOR_COUNT_KERNELS
float gaborKernelCount = 0.0;  // benchmarks: kernels evaluated by this fragment
#endif

// the kernels of one cell at d0 = point - cell corner (cell units), summed as (Re, Im) where
// `imag` (a constant: the real sum compiles without the sines), else (Re, 0); parts = 0 skips it
vec2 gaborCellSum(vec2 d0, uint seed, GaborParams g, float parts, bool imag) {
    uint x = seed;
    int n = gaborPoisson(x, parts, g.threshold);
    vec2 sum = vec2(0.0);
    for (int k = 0; k < n; k++) {
        GaborImpulse i = gaborDraw(x, g);
        vec2 d = gaborToRadius(d0 - i.xi, g);
        float d2 = dot(d, d);
        if (d2 < 1.0) {                              // truncated at the radius
            vec2 direction; float phase;
            gaborCarrier(i, g, direction, phase);
            sum += i.w * (imag ? gaborKernelCellComplex(d, d2, direction, phase, g)
                               : vec2(gaborKernelCell(d, d2, direction, phase, g), 0.0));
#ifdef GABOR_COUNT_KERNELS
            gaborKernelCount += 1.0;
#endif
        }
    }
    return sum;
}

float gaborCell(vec2 d0, uint seed, GaborParams g, float parts) {
    return gaborCellSum(d0, seed, g, parts, false).x;
}

// squared distance from f (in [0,1)^2) to the nearest point of the cell at offset o, in
// radius units
float gaborCellDistance2(vec2 f, vec2 o, GaborParams g) {
    vec2 gap = gaborToRadius(max(max(o - f, f - o - 1.0), 0.0), g);
    return dot(gap, gap);
}

// noise at q (cell units) relative to integer cell `cell`: sum over the 3x3 cells around q,
// (Re, Im) where `imag`, else (Re, 0)
vec2 gaborNoiseSum(vec2 q, ivec2 cell, GaborParams g, bool imag) {
    vec2 own = floor(q);
    vec2 f = q - own;
    ivec2 base = cell + ivec2(own);
    vec2 sum = vec2(0.0);
    for (int dj = -1; dj <= 1; dj++)
    for (int di = -1; di <= 1; di++) {
        vec2 o = vec2(float(di), float(dj));
        // a cell none of whose points reaches f draws nothing (zero parts skip its loops)
        float parts = gaborCellDistance2(f, o, g) < 1.0 ? g.parts : 0.0;
        sum += gaborCellSum(f - o, gaborSeed(base + ivec2(di, dj), g), g, parts, imag);
    }
    return sum;
}

float gaborNoise(vec2 q, ivec2 cell, GaborParams g) {
    return gaborNoiseSum(q, cell, g, false).x;
}

// the complex sum S at q (cell units) relative to `cell` (docs/spec.md §10): gaborNoise is
// its real part
vec2 gaborComplex(vec2 q, ivec2 cell, GaborParams g) {
    return gaborNoiseSum(q, cell, g, true);
}

vec2 gaborComplex(vec2 p, GaborParams g) {
    return gaborComplex(p / g.cell, ivec2(0), g);
}

// gaborCell at four points at once: dx, dy = points - cell corner (cell units); one pass of
// the generator serves all four
vec4 gaborCell4(vec4 dx, vec4 dy, uint seed, GaborParams g, float parts) {
    uint x = seed;
    int n = gaborPoisson(x, parts, g.threshold);
    vec4 sum = vec4(0.0);
    for (int k = 0; k < n; k++) {
        GaborImpulse i = gaborDraw(x, g);
        vec2 direction; float phase;
        gaborCarrier(i, g, direction, phase);
        for (int p = 0; p < 4; p++) {
            vec2 d = gaborToRadius(vec2(dx[p], dy[p]) - i.xi, g);
            float d2 = dot(d, d);
            if (d2 < 1.0) sum[p] += i.w * gaborKernelCell(d, d2, direction, phase, g);  // truncated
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
        vec2 gap = gaborToRadius(max(max(o - hi, lo - o - 1.0), 0.0), g);  // box to cell
        float parts = dot(gap, gap) < 1.0 ? g.parts : 0.0;
        sum += gaborCell4(dx - o.x, dy - o.y, gaborSeed(base + ivec2(di, dj), g), g, parts);
    }
    return sum;
}

// noise at p in px (absolute; loses precision far from the origin, see the cell-local form)
float gaborNoise(vec2 p, GaborParams g) {
    return gaborNoise(p / g.cell, ivec2(0), g);
}

// ---- analytically filtered noise (Lagae et al. 2009 §4; docs/spec.md "Anti-aliasing") ----
// A Gaussian pixel filter of covariance S = s^2 J J^T (J: noise px per output px, s: output px)
// turns each kernel into a Gabor kernel again. With B = I + 2 pi a^2 S:
//   frequency B^-1 f, weight det(B)^-1/2 exp(-2 pi^2 f^T S B^-1 f),
//   envelope exp(-pi a^2 x^T B^-1 x), truncated where x^T B^-1 x = r^2 (as g at r).
struct GaborFilter {
    mat2 S;          // footprint covariance, px^2
    mat2 Binv;       // B^-1
    mat2 M;          // S B^-1 (symmetric): the weight's exponent is -2 pi^2 f^T M f
    float scale;     // det(B)^-1/2
    float reach;     // support in radius units: sqrt(largest eigenvalue of B)
    int cells;       // cells visited each side of the own cell: ceil(reach), capped
    float weight0;   // anisotropic: every kernel's filtered weight ...
    vec2 direction0; // ... and carrier direction B^-1 (cos omega0, sin omega0)
};

// largest eigenvalue of a symmetric 2x2 matrix
float gaborMaxEigen(mat2 A) {
    float mid = 0.5 * (A[0][0] + A[1][1]);
    float dev = 0.5 * (A[0][0] - A[1][1]);
    return mid + sqrt(dev * dev + A[0][1] * A[0][1]);
}

// the footprint covariance S = s^2 J J^T; a non-finite J gives S = 0 (the unfiltered kernel)
mat2 gaborFootprint(mat2 J, float s) {
    mat2 S = s * s * J * transpose(J);
    float size = abs(S[0][0]) + abs(S[1][1]) + abs(S[0][1]);
    return (size == size && size < 1e30) ? S : mat2(0.0);
}

// the filter's damping of a kernel of frequency F along u: exp(-2 pi^2 F^2 u^T M u)
float gaborFilteredWeight(float F, vec2 u, mat2 M) {
    return exp(-2.0 * GABOR_PI * GABOR_PI * F * F * dot(u, M * u));
}

GaborFilter gaborFilter(mat2 S, GaborParams g) {
    mat2 B = mat2(1.0) + GABOR_TAU * g.a * g.a * S;
    float det = B[0][0] * B[1][1] - B[0][1] * B[1][0];
    mat2 Binv = mat2(B[1][1], -B[0][1], -B[1][0], B[0][0]) / det;
    float reach = sqrt(gaborMaxEigen(B));
    int cells = min(int(ceil(reach)), GABOR_FILTER_CELLS);
    mat2 M = S * Binv;
    float weight0 = inversesqrt(det) * gaborFilteredWeight(g.F0, g.direction, M);
    return GaborFilter(S, Binv, M, inversesqrt(det), reach, cells, weight0, Binv * g.direction);
}

// exp(-x) I0(x) for x >= 0, Abramowitz & Stegun 9.8.1-9.8.2 (relative error < 2e-7)
float gaborBesselI0e(float x) {
    if (x < 3.75) {
        float t = x * x / 14.0625;
        return exp(-x) * (1.0 + t * (3.5156229 + t * (3.0899424 + t * (1.2067492
               + t * (0.2659732 + t * (0.0360768 + t * 0.0045813))))));
    }
    float t = 3.75 / x;
    return inversesqrt(x) * (0.39894228 + t * (0.01328592 + t * (0.00225319 + t * (-0.00157565
           + t * (0.00916281 + t * (-0.02057706 + t * (0.02635537 + t * (-0.01647633
           + t * 0.00392377))))))));
}

// E over the impulses' orientations of exp(-4 pi^2 F^2 u^T M u), u = (cos w, sin w): one
// orientation (anisotropic), uniformly on the circle (isotropic: exp(-c m2) I0e(c (m1 - m2)/2),
// m1 >= m2 M's eigenvalues), or quadrature over band-limited orientations and frequencies
float gaborFilteredCarrier(float F, GaborFilter h, GaborParams g) {
    float c = 2.0 * GABOR_TAU * GABOR_PI * F * F;
    if (gaborModeOf(g) == GABOR_ANISOTROPIC) return exp(-c * dot(g.direction, h.M * g.direction));
    float m1 = gaborMaxEigen(h.M);
    float m2 = h.M[0][0] + h.M[1][1] - m1;
    return exp(-c * m2) * gaborBesselI0e(0.5 * c * (m1 - m2));
}

float gaborBandFilteredCarrier(GaborFilter h, GaborParams g) {
    float sum = 0.0;
    for (int i = 0; i < GABOR_FILTER_QUADRATURE; i++)
    for (int j = 0; j < GABOR_FILTER_QUADRATURE; j++) {
        float n = float(GABOR_FILTER_QUADRATURE);
        float F = g.F0min + g.F0span * (float(i) + 0.5) / n;
        float w = g.omegaMin + GABOR_TAU * g.omegaScale * (float(j) + 0.5) / n;
        vec2 u = vec2(cos(w), sin(w));
        sum += exp(-2.0 * GABOR_TAU * GABOR_PI * F * F * dot(u, h.M * u));
    }
    return sum / float(GABOR_FILTER_QUADRATURE * GABOR_FILTER_QUADRATURE);
}

// variance of the filtered noise: lambda/3 K^2/(4 a^2) det(B)^-1/2 (E[exp(-4 pi^2 f^T M f)]
// + exp(-2 pi F0^2 / a^2)); exact for anisotropic and isotropic noise, band-limited by
// GABOR_FILTER_QUADRATURE^2 midpoints in (F, omega)
float gaborVarianceFiltered(GaborFilter h, GaborParams g) {
    float lambda = g.impulses / (g.radius * g.radius);
    bool band = gaborIsBandLimited(g);
    float lobes = band ? gaborBandFilteredCarrier(h, g) : gaborFilteredCarrier(g.F0, h, g);
    float cross = band ? gaborBandCarrier(g) : exp(-2.0 * GABOR_PI * g.F0 * g.F0 / (g.a * g.a));
    return lambda / 3.0 * g.K * g.K / (4.0 * g.a * g.a) * h.scale * (lobes + cross);
}

float gaborVarianceFiltered(mat2 J, float s, GaborParams g) {
    return gaborVarianceFiltered(gaborFilter(gaborFootprint(J, s), g), g);
}

float gaborVarianceFiltered(mat2 J, GaborParams g) {
    return gaborVarianceFiltered(J, GABOR_FILTER_WIDTH, g);
}

// an upper bound of the filtered variance over sigma^2, one exp: every kernel's lobes are at
// least as damped as along M's smallest eigenvalue at the lowest frequency
float gaborFilteredShare(GaborFilter h, GaborParams g) {
    float F = gaborIsBandLimited(g) ? g.F0min : gaborIsTable(g) ? 0.0 : g.F0;  // table: F = 0 bounds every atom
    float m2 = h.M[0][0] + h.M[1][1] - gaborMaxEigen(h.M);
    float cross = gaborIsBandLimited(g) ? gaborBandCarrier(g)
                                        : exp(-2.0 * GABOR_PI * g.F0 * g.F0 / (g.a * g.a));
    return h.scale * (exp(-2.0 * GABOR_TAU * GABOR_PI * F * F * m2) + cross) / (1.0 + cross);
}

// an impulse's filtered kernel: its weight factor det(B)^-1/2 exp(-2 pi^2 f^T M f), carrier
// direction B^-1 u and phase per radius unit (anisotropic: the filter's shared ones)
float gaborFilteredCarrier(GaborImpulse i, GaborFilter h, GaborParams g, out vec2 direction,
                           out float phase) {
    phase = i.phase;
    if (gaborModeOf(g) == GABOR_ANISOTROPIC) {
        direction = h.direction0;
        return h.weight0;
    }
    direction = gaborDirection(i.omega, g);
    float F = phase / (GABOR_TAU * g.radius);
    if (gaborIsTable(g)) {                           // the atom's frequency vector f = F u
        F = length(i.atom);
        direction = F > 0.0 ? i.atom / F : vec2(1.0, 0.0);
        phase = GABOR_TAU * g.radius * F;
    }
    float weight = h.scale * gaborFilteredWeight(F, direction, h.M);
    direction = h.Binv * direction;
    return weight;
}

// the filtered kernels of one cell at d0 = point - cell corner (cell units): (Re, Im) where
// `imag` (the filtered kernel is complex too), else (Re, 0)
vec2 gaborCellFilteredSum(vec2 d0, uint seed, GaborFilter h, GaborParams g, float parts,
                          bool imag) {
    uint x = seed;
    int n = gaborPoisson(x, parts, g.threshold);
    vec2 sum = vec2(0.0);
    for (int k = 0; k < n; k++) {
        GaborImpulse i = gaborDraw(x, g);
        vec2 d = gaborToRadius(d0 - i.xi, g);
        float d2 = dot(d, h.Binv * d);
        if (d2 < 1.0) {                              // truncated where the envelope is cutoff
            vec2 direction; float phase;
            float weight = gaborFilteredCarrier(i, h, g, direction, phase);
            sum += i.w * weight * (imag ? gaborKernelCellComplex(d, d2, direction, phase, g)
                                        : vec2(gaborKernelCell(d, d2, direction, phase, g), 0.0));
        }
    }
    return sum;
}

// the filtered sum at q (cell units, relative to `cell`) under the footprint covariance S
// (px^2): the cells within the widened support, at most GABOR_FILTER_CELLS each side; the
// mean 0 where the filtered sigma is below GABOR_FILTER_FLOOR sigma. (Re, Im) where `imag`
vec2 gaborFootprintSum(vec2 q, ivec2 cell, mat2 S, GaborParams g, bool imag) {
    GaborFilter h = gaborFilter(S, g);
    if (gaborFilteredShare(h, g) < GABOR_FILTER_FLOOR * GABOR_FILTER_FLOOR) return vec2(0.0);
    vec2 own = floor(q);
    vec2 f = q - own;
    ivec2 base = cell + ivec2(own);
    float reach2 = h.reach * h.reach;
    vec2 sum = vec2(0.0);
    for (int dj = -h.cells; dj <= h.cells; dj++)
    for (int di = -h.cells; di <= h.cells; di++) {
        vec2 o = vec2(float(di), float(dj));
        float parts = gaborCellDistance2(f, o, g) < reach2 ? g.parts : 0.0;
        uint seed = gaborSeed(base + ivec2(di, dj), g);
        sum += gaborCellFilteredSum(f - o, seed, h, g, parts, imag);
    }
    return sum;
}

float gaborNoiseFootprint(vec2 q, ivec2 cell, mat2 S, GaborParams g) {
    return gaborFootprintSum(q, cell, S, g, false).x;
}

// the filtered complex sum S_f: gaborNoiseFootprint is its real part
vec2 gaborComplexFootprint(vec2 q, ivec2 cell, mat2 S, GaborParams g) {
    return gaborFootprintSum(q, cell, S, g, true);
}

vec2 gaborComplexFiltered(vec2 q, ivec2 cell, mat2 J, float s, GaborParams g) {
    return gaborComplexFootprint(q, cell, gaborFootprint(J, s), g);
}

// the noise averaged over a Gaussian pixel of s output px, J = d(noise px)/d(output px)
float gaborNoiseFiltered(vec2 q, ivec2 cell, mat2 J, float s, GaborParams g) {
    return gaborNoiseFootprint(q, cell, gaborFootprint(J, s), g);
}

float gaborNoiseFiltered(vec2 q, ivec2 cell, mat2 J, GaborParams g) {
    return gaborNoiseFiltered(q, cell, J, GABOR_FILTER_WIDTH, g);
}

#if GABOR_DERIVATIVES
// fragment shaders: the footprint from the derivatives of the noise position p (px)
float gaborNoiseFiltered(vec2 p, GaborParams g) {
    return gaborNoiseFiltered(p / g.cell, ivec2(0), mat2(dFdx(p), dFdy(p)), g);
}
#endif

// kernel spectrum, report eq. 2: G(f) = K/(2a^2) [exp(-pi|f-F|^2/a^2) + exp(-pi|f+F|^2/a^2)]
// for the carrier's frequency vector F, cycles/px
float gaborKernelSpectrum(vec2 f, float K, float a, vec2 F) {
    float s = GABOR_PI / (a * a);
    return K / (2.0 * a * a) * (exp(-s * dot(f - F, f - F)) + exp(-s * dot(f + F, f + F)));
}

float gaborKernelSpectrum(vec2 f, float K, float a, float F0, float omega) {
    return gaborKernelSpectrum(f, K, a, F0 * vec2(cos(omega), sin(omega)));
}

// spectral Gabor sum of one cell: sum of w^2 |G(f; omega_i)|^2 over its impulses
float gaborCellSpectrum(vec2 f, uint seed, GaborParams g) {
    uint x = seed;
    int n = gaborPoisson(x, g.parts, g.threshold);
    float sum = 0.0;
    for (int k = 0; k < n; k++) {  // gaborDraw's stream; drawn through gaborDraw, llvmpipe
        vec2 xi; float w, omega;     // rounds the sum differently (1 ulp on ~4 % of pixels)
        gaborImpulse(x, xi, w, omega);
        float F = gaborFrequency(x, g);              // band-limited: the 5th draw
        vec2 atom = gaborAtom(x, g);                 // spectrum-table: the 5th draw
        float G = gaborIsTable(g) ? gaborKernelSpectrum(f, g.K, g.a, atom)
                                  : gaborKernelSpectrum(f, g.K, g.a, F, gaborOrientation(omega, g));
        sum += w * w * G * G;
    }
    return sum;
}

// noise power spectrum by spectral Gabor sums over the (2M+1)^2 cells around `cell`:
// P(f) = 1/A sum_i w_i^2 |G(f; omega_i)|^2, A = (2M+1)^2 cell area; E[P] = lambda E[w^2] E|G|^2
float gaborNoiseSpectrum(vec2 f, ivec2 cell, int M, GaborParams g) {
    float sum = 0.0;
    for (int dj = -M; dj <= M; dj++)
    for (int di = -M; di <= M; di++)
        sum += gaborCellSpectrum(f, gaborSeed(cell + ivec2(di, dj), g), g);
    vec2 side = float(2 * M + 1) * g.cell;
    return sum / (side.x * side.y);
}


#endif
