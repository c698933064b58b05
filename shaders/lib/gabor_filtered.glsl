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
#ifndef GABOR_FILTER_FLOOR
#define GABOR_FILTER_FLOOR 1e-3
#endif
#ifndef GABOR_FILTER_QUADRATURE
#define GABOR_FILTER_QUADRATURE 16
#endif
#ifndef GABOR_DERIVATIVES
#define GABOR_DERIVATIVES 1
#endif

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
    return lambda / 3.0 * g.K * g.K / (4.0 * g.a * g.a) * GABOR_WINDOW_ENERGY * h.scale
           * (lobes + cross);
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

#if GABOR_QUADS  // the quad sums (gabor_noise.glsl)
// the filtered sum at the four corners q, q + (s.x, 0), q + (0, s.y), q + s of a pixel quad
// (cell units, relative to `cell`) under the footprint covariance S (px^2), with one pass of
// each cell's generator (gaborSum4 filtered by gaborFilter(S, g)); the mean 0 where the
// filtered sigma is below GABOR_FILTER_FLOOR sigma. (Re, Im) in the columns where `imag`
mat2x4 gaborFootprintSum4(vec2 q, vec2 s, ivec2 cell, mat2 S, GaborParams g, bool imag) {
    GaborFilter h = gaborFilter(S, g);
    if (gaborFilteredShare(h, g) < GABOR_FILTER_FLOOR * GABOR_FILTER_FLOOR) return mat2x4(0.0);
    return gaborSum4(q, s, cell, h, true, g, imag);
}

vec4 gaborNoiseFootprint4(vec2 q, vec2 s, ivec2 cell, mat2 S, GaborParams g) {
    return gaborFootprintSum4(q, s, cell, S, g, false)[0];
}

// the filtered complex sum at a quad's four points: Re (gaborNoiseFootprint4), Im in the columns
mat2x4 gaborComplexFootprint4(vec2 q, vec2 s, ivec2 cell, mat2 S, GaborParams g) {
    return gaborFootprintSum4(q, s, cell, S, g, true);
}
#endif

// the filtered sum at q (cell units, relative to `cell`) under the footprint covariance S
// (px^2): gaborSum filtered by gaborFilter(S, g); the mean 0 where the filtered sigma is below
// GABOR_FILTER_FLOOR sigma. (Re, Im) where `imag`
vec2 gaborFootprintSum(vec2 q, ivec2 cell, mat2 S, GaborParams g, bool imag) {
    GaborFilter h = gaborFilter(S, g);
    if (gaborFilteredShare(h, g) < GABOR_FILTER_FLOOR * GABOR_FILTER_FLOOR) return vec2(0.0);
    return gaborSum(q, cell, h, true, g, imag);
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
