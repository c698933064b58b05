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
    viewer/core/l09/reference.py and with the 2009 paper's example code.
    This file gathers the parts, each with its functions and options in its own header:
    gabor_params.glsl (GaborParams, the options, the variance), gabor_stream.glsl (seeds, the
    LCG, the Poisson count, the impulses' draws), gabor_footprint.glsl (the pixel filter's
    action on one kernel), gabor_noise.glsl (the kernels; the impulse loops, filtered or not;
    gaborNoise, gaborComplex, gaborNoise4), gabor_filtered.glsl (the filtered noise and its
    variance), gabor_spectrum.glsl (kernel and noise spectra). `gabor snippet` inlines them
    into one self-contained file, as does `python -m viewer.gl.shaders gabor.glsl`
    (docs/snippet.md).
use:
    - including this file gives every function of the parts; the main ones:
          gaborParams, gaborNoise, gaborNoiseFiltered, gaborComplex, gaborVariance,
          gaborKernelSpectrum, gaborNoiseSpectrum
examples:
    - float n = gaborNoise(fragCoord.xy, gaborParams(1.0, 0.05, 0.0625, 0.785398, 64.0,
          GABOR_ANISOTROPIC, 0u));
license: MIT
*/

#ifndef FNC_GABOR
#define FNC_GABOR

#include "gabor_params.glsl"
#include "gabor_stream.glsl"
#include "gabor_footprint.glsl"
#include "gabor_noise.glsl"
#include "gabor_filtered.glsl"
#include "gabor_spectrum.glsl"

#endif
