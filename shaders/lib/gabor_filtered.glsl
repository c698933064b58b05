#include "gabor_noise.glsl"

/*
contributors: gabor-viewer authors
description: |
    Analytically filtered Gabor noise (Lagae et al. 2009 §4; docs/spec.md "Anti-aliasing"):
    a Gaussian pixel filter turns each kernel into a Gabor kernel again, so the noise averaged
    over a pixel is a sum of the filtered kernels, and its variance has a closed form.
use:
    - <float> gaborNoiseFiltered(<vec2> q, <ivec2> cell, <mat2> J, [<float> s,] <GaborParams> g)
          the noise averaged over a Gaussian pixel filter of s output px (default
          GABOR_FILTER_WIDTH), J = d(noise px)/d(output px) (columns: per output x, per
          output y; at zoom z, mat2(1/z)); non-finite J: the unfiltered noise
    - <float> gaborNoiseFiltered(<vec2> p, <GaborParams> g)
          fragment shaders: the same with J = mat2(dFdx(p), dFdy(p)), p in px
    - <float> gaborNoiseFootprint(<vec2> q, <ivec2> cell, <mat2> S, <GaborParams> g)
          the same for a footprint covariance S = s^2 J J^T (px^2, gaborFootprint(J, s))
    - <vec4> gaborNoiseFootprint4(<vec2> q, <vec2> s, <ivec2> cell, <mat2> S, <GaborParams> g)
          the same at q, q + (s.x, 0), q + (0, s.y), q + s: a 2x2 pixel quad in one pass
    - <mat2x4> gaborComplexFootprint4(<vec2> q, <vec2> s, <ivec2> cell, <mat2> S, <GaborParams> g)
          the filtered complex sum of the quad: Re and Im in the columns
    - <vec2> gaborComplexFootprint(<vec2> q, <ivec2> cell, <mat2> S, <GaborParams> g),
      <vec2> gaborComplexFiltered(<vec2> q, <ivec2> cell, <mat2> J, <float> s, <GaborParams> g)
          the same filtered (the filtered kernel is complex too)
    - <float> gaborVarianceFiltered(<mat2> J, [<float> s,] <GaborParams> g)
          variance of the filtered noise, closed form: exact for anisotropic noise and for
          isotropic noise under any J (a Bessel I0 term over the orientations); band-limited
          by GABOR_FILTER_QUADRATURE^2 midpoints over frequency and orientation
options:
    - GABOR_FILTER_WIDTH: the default pixel filter's standard deviation, output px (0.5)
    - GABOR_FILTER_CELLS: filtered noise visits at most this many cells each side of a
          point's own cell (default 2: 5x5); a wider footprint's support is cut there
    - GABOR_FILTER_FLOOR: filtered noise whose sigma is certainly below this fraction of the
          unfiltered sigma is returned as its mean 0, visiting no cells (default 1e-3)
    - GABOR_FILTER_QUADRATURE: midpoints per axis of the band-limited filtered variance (16)
    - GABOR_DERIVATIVES: 0 leaves out the dFdx/dFdy form (shader stages without them)
examples:
    - float n = gaborNoiseFiltered(p, g);  // a fragment shader's pixel average, p in px
license: MIT
*/

#ifndef FNC_GABOR_FILTERED
#define FNC_GABOR_FILTERED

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

// gaborCellFilteredSum at a quad's four points at once, (Re, Im) in the columns (Im 0 unless
// `imag`): dx, dy = points - cell corner (cell units); `near`: the points within
// GABOR_FILTER_CELLS cells of this one, as gaborFootprintSum visits; `steps`:
// gaborCarrierSteps along the filter's direction
mat2x4 gaborCellFilteredSum4(vec4 dx, vec4 dy, uint seed, GaborFilter h, GaborParams g,
                             float parts, bvec4 near, mat2x4 steps, bool imag) {
    uint x = seed;
    int n = gaborPoisson(x, parts, g.threshold);
    mat2x4 sum = mat2x4(0.0);
    for (int k = 0; k < n; k++) {
        GaborImpulse i = gaborDraw(x, g);
        vec2 direction; float phase;
        float weight = gaborFilteredCarrier(i, h, g, direction, phase);
        mat2x4 carrier = gaborCarrier4(dx, dy, i.xi, direction, phase, steps, imag, g);
        for (int p = 0; p < 4; p++) {
            vec2 d = gaborToRadius(vec2(dx[p], dy[p]) - i.xi, g);
            float d2 = dot(d, h.Binv * d);
            if (near[p] && d2 < 1.0) {               // truncated where the envelope is cutoff
                sum[0][p] += i.w * weight * gaborKernelCarried(d2, carrier[0][p], g);
                if (imag) sum[1][p] += i.w * weight * gaborKernelCarried(d2, carrier[1][p], g);
            }
        }
    }
    return sum;
}

// the filtered sum at the four corners q, q + (s.x, 0), q + (0, s.y), q + s of a pixel quad
// (cell units, relative to `cell`) with one pass of each cell's generator, as gaborNoise4:
// the cells within the filter's reach of the quad's box, each point counting those within
// GABOR_FILTER_CELLS of its own cell; (Re, Im) in the columns where `imag`, else (Re, 0)
mat2x4 gaborFootprintSum4(vec2 q, vec2 s, ivec2 cell, mat2 S, GaborParams g, bool imag) {
    GaborFilter h = gaborFilter(S, g);
    if (gaborFilteredShare(h, g) < GABOR_FILTER_FLOOR * GABOR_FILTER_FLOOR) return mat2x4(0.0);
    GaborQuad quad = gaborQuad(q, s, cell);
    vec4 ownX = floor(quad.dx), ownY = floor(quad.dy);  // each point's own cell
    mat2x4 steps = gaborCarrierSteps(quad.dx, quad.dy, h.direction0, g);
    float reach2 = h.reach * h.reach;
    mat2x4 sum = mat2x4(0.0);
    for (int dj = -h.cells; dj <= quad.span.y + h.cells; dj++)
    for (int di = -h.cells; di <= quad.span.x + h.cells; di++) {
        vec2 o = vec2(float(di), float(dj));
        float parts = gaborQuadGap2(quad, o, g) < reach2 ? g.parts : 0.0;
        bvec4 near = lessThanEqual(max(abs(o.x - ownX), abs(o.y - ownY)), vec4(float(h.cells)));
        sum += gaborCellFilteredSum4(quad.dx - o.x, quad.dy - o.y,
                                     gaborSeed(quad.base + ivec2(di, dj), g), h, g, parts,
                                     near, steps, imag);
    }
    return sum;
}

vec4 gaborNoiseFootprint4(vec2 q, vec2 s, ivec2 cell, mat2 S, GaborParams g) {
    return gaborFootprintSum4(q, s, cell, S, g, false)[0];
}

// the filtered complex sum at a quad's four points: Re (gaborNoiseFootprint4), Im in the columns
mat2x4 gaborComplexFootprint4(vec2 q, vec2 s, ivec2 cell, mat2 S, GaborParams g) {
    return gaborFootprintSum4(q, s, cell, S, g, true);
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

#endif
