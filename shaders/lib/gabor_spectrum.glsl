#include "gabor_stream.glsl"

/*
contributors: gabor-viewer authors
description: |
    Spectra of Gabor noise (gabor.glsl): the kernel's power spectrum (report eq. 2) and the
    noise's, estimated by spectral Gabor sums over the impulses of the cells around a cell.
use:
    - <float> gaborKernelSpectrum(<vec2> f, <float> K, <float> a, <float> F0, <float> omega)
          f in cycles/px
    - <float> gaborNoiseSpectrum(<vec2> f, <ivec2> cell, <int> M, <GaborParams> g)
          power spectrum estimate from the impulses of the (2M+1)^2 cells around `cell`
examples:
    - float P = gaborNoiseSpectrum(f, ivec2(0), 1, g);
license: MIT
*/

#ifndef FNC_GABOR_SPECTRUM
#define FNC_GABOR_SPECTRUM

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
