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
    - <float> gaborEnvelopeSpectrum(<float> x2): the envelope's transform over its peak at
          x2 = |v|^2 / a^2: the Gaussian's exp(-pi x2), or the smooth window's table
options:
    - GABOR_WINDOW_SPECTRUM_SIZE: with GABOR_KERNEL_WINDOW 1, the pieces of the smooth window's
          spectrum table (192 in the previewer; default 0: the spectra keep the Gaussian's
          closed form). The includer then declares `vec4 GABOR_WINDOW_SPECTRUM[SIZE]`, piece k
          the cubic (c0, c1, c2, c3) in s = t - k, t = SIZE sqrt(sqrt(x2) / 40)
          (viewer/core/l09/window.py table())
    - GABOR_WINDOW_SPECTRUM: the name of that array (default gaborWindowSpectrum)
examples:
    - float P = gaborNoiseSpectrum(f, ivec2(0), 1, g);
license: MIT
*/

#ifndef FNC_GABOR_SPECTRUM
#define FNC_GABOR_SPECTRUM

#ifndef GABOR_WINDOW_SPECTRUM_SIZE
#define GABOR_WINDOW_SPECTRUM_SIZE 0
#endif
#ifndef GABOR_WINDOW_SPECTRUM
#define GABOR_WINDOW_SPECTRUM gaborWindowSpectrum
#endif
#define GABOR_WINDOWED_SPECTRA (GABOR_KERNEL_WINDOW == 1 && GABOR_WINDOW_SPECTRUM_SIZE > 0)

// the envelope's 2-D transform over its peak K/a^2 at x2 = |v|^2/a^2: exp(-pi x2), or the
// smooth window's T(sqrt(x2)) from its table, 0 from sqrt(x2) = 40 on
float gaborEnvelopeSpectrum(float x2) {
#if GABOR_WINDOWED_SPECTRA
    float t = float(GABOR_WINDOW_SPECTRUM_SIZE) * sqrt(sqrt(x2) / 40.0);
    int k = min(int(t), GABOR_WINDOW_SPECTRUM_SIZE - 1);
    float s = t - float(k);
    vec4 c = GABOR_WINDOW_SPECTRUM[k];
    float value = ((c.w * s + c.z) * s + c.y) * s + c.x;
    return t < float(GABOR_WINDOW_SPECTRUM_SIZE) ? value : 0.0;
#else
    return exp(-GABOR_PI * x2);
#endif
}

// kernel spectrum, report eq. 2: G(f) = K/(2a^2) [exp(-pi|f-F|^2/a^2) + exp(-pi|f+F|^2/a^2)]
// for the carrier's frequency vector F, cycles/px; the smooth window's (the includer's
// table): K/(2a^2) [T(|f-F|/a) + T(|f+F|/a)]
float gaborKernelSpectrum(vec2 f, float K, float a, vec2 F) {
#if GABOR_WINDOWED_SPECTRA
    float b = 1.0 / (a * a);
    return K * 0.5 * b * (gaborEnvelopeSpectrum(dot(f - F, f - F) * b)
                          + gaborEnvelopeSpectrum(dot(f + F, f + F) * b));
#else
    float s = GABOR_PI / (a * a);
    return K / (2.0 * a * a) * (exp(-s * dot(f - F, f - F)) + exp(-s * dot(f + F, f + F)));
#endif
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
