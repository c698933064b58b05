/*
contributors: gabor-viewer authors
description: |
    The parameters of Gabor noise (gabor.glsl): the GaborParams a caller builds once per
    fragment from K (magnitude), a (width, 1/px), F0 (frequency, cycles/px), omega0
    (orientation, rad), the impulse density and the mode, with what is derived from them (the
    kernel radius r = the cell width, the Poisson draw's parts and threshold); the ranges of
    band-limited noise, the grid of tileable noise, and the closed-form variance.
use:
    - GaborParams gaborParams(<float> K, <float> a, <float> F0, <float> omega0,
          <float> impulses, <int> mode, <uint> offset)
    - GaborParams gaborBandLimits(<GaborParams> g, <float> F0min, <float> F0max,
          <float> omegaMin, <float> omegaMax)
          the ranges band-limited noise draws each kernel's frequency and orientation from
    - GaborParams gaborPeriodic(<GaborParams> g, <ivec2> period, <vec2> cell)
          tileable noise: period.x by period.y cells of cell.x by cell.y px (each >= radius),
          repeating every period * cell px; q is then in these cells' units
    - <float> gaborRadius(<float> a), gaborVariance(<GaborParams> g)
options:
    - GABOR_CUTOFF: envelope value at the truncation radius (default 0.05)
    - GABOR_KERNEL_WINDOW: 0 (default) the kernels truncated at the radius (the paper's cut);
          1 their envelope tapered smoothly to 0 over 0.8 r ... r (gaborKernelWindow), the
          variances scaled by the windowed kernel's energy GABOR_WINDOW_ENERGY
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
examples:
    - GaborParams g = gaborParams(1.0, 0.05, 0.0625, 0.785398, 64.0, GABOR_ISOTROPIC, 0u);
license: MIT
*/

#ifndef FNC_GABOR_PARAMS
#define FNC_GABOR_PARAMS

#ifndef GABOR_CUTOFF
#define GABOR_CUTOFF 0.05
#endif
#ifndef GABOR_KERNEL_WINDOW
#define GABOR_KERNEL_WINDOW 0
#endif
#if GABOR_KERNEL_WINDOW == 1
#define GABOR_WINDOW_ENERGY 0.98955389726  // viewer/core/model/params.py window_energy()
#else
#define GABOR_WINDOW_ENERGY 1.0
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
#define GABOR_PI 3.14159265358979
#define GABOR_TAU 6.28318530717959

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
    return lambda / 3.0 * g.K * g.K / (4.0 * g.a * g.a) * GABOR_WINDOW_ENERGY;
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

#endif
