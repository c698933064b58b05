#include "gabor_stream.glsl"

/*
contributors: gabor-viewer authors
description: |
    The pixel filter's action on one Gabor kernel (Lagae et al. 2009 §4; docs/spec.md
    "Anti-aliasing"): a Gaussian pixel filter of covariance S turns each kernel into a Gabor
    kernel again, of another weight, frequency and envelope. The impulse loops of
    gabor_noise.glsl apply it where their `filtered` flag is set; gabor_filtered.glsl builds
    on it the filtered noise and its variance.
use:
    - <mat2> gaborFootprint(<mat2> J, <float> s)
          the footprint covariance S = s^2 J J^T (px^2) of a Gaussian pixel of s output px,
          J = d(noise px)/d(output px); non-finite J: S = 0 (the unfiltered kernel)
    - <GaborFilter> gaborFilter(<mat2> S, <GaborParams> g)
          the filter of footprint S: B^-1, S B^-1, det(B)^-1/2, its reach and cells
    - <float> gaborFilteredWeight(<float> F, <vec2> u, <mat2> M)
          the damping exp(-2 pi^2 F^2 u^T M u) of a kernel of frequency F along u
    - <float> gaborFilteredCarrier(<GaborImpulse> i, <GaborFilter> h, <GaborParams> g,
          out <vec2> direction, out <float> phase)
          an impulse's filtered kernel: its weight factor, carrier direction and phase
    - <float> gaborMaxEigen(<mat2> A)      the largest eigenvalue of a symmetric 2x2 matrix
options:
    - GABOR_FILTER_CELLS: filtered noise visits at most this many cells each side of a
          point's own cell (default 2: 5x5); a wider footprint's support is cut there
examples:
    - GaborFilter h = gaborFilter(gaborFootprint(mat2(1.0 / zoom), 0.5), g);
license: MIT
*/

#ifndef FNC_GABOR_FOOTPRINT
#define FNC_GABOR_FOOTPRINT

#ifndef GABOR_FILTER_CELLS
#define GABOR_FILTER_CELLS 2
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
    mat2 Binv = mat2(vec2(B[1][1], -B[0][1]), vec2(-B[1][0], B[0][0])) / det;  // columns: Godot has no mat2 of 4 floats
    float reach = sqrt(gaborMaxEigen(B));
    int cells = min(int(ceil(reach)), GABOR_FILTER_CELLS);
    mat2 M = S * Binv;
    float weight0 = inversesqrt(det) * gaborFilteredWeight(g.F0, g.direction, M);
    return GaborFilter(S, Binv, M, inversesqrt(det), reach, cells, weight0, Binv * g.direction);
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

#endif
