/*
contributors: gabor-viewer authors
description: |
    Signals of Gabor noise's complex sum S = (Re, Im) (gaborComplex in gabor.glsl; docs/spec.md
    §10): its imaginary part, phase, intensity and phasor noise (Tricard et al. 2019), a
    periodic profile of the phase with the contrast of the profile itself, whatever the
    impulse density. The numpy twin is viewer/core/image/signals.py. Include after gabor.glsl.
use:
    - <float> gaborSignalPhase(<vec2> S)      phase = fract((atan(Im, Re) + pi) / 2 pi) in [0, 1)
    - <float> gaborProfile(<float> phase, <int> profile, <float> duty)
          phasor noise in [0, 1]: GABOR_PROFILE_SINE 0.5 - 0.5 cos(2 pi phase),
          GABOR_PROFILE_SAWTOOTH the phase, GABOR_PROFILE_SQUARE 1 where |phase - 0.5| < duty/2
    - <float> gaborSignal(<vec2> S, <int> signal, <int> profile, <float> duty)
          the raw value of a signal: GABOR_SIGNAL_VALUE Re, _IMAG Im, _PHASE the phase,
          _INTENSITY |S|, _PHASOR the profile of the phase
    - <float> gaborSignalDisplay(<vec2> S, <int> signal, <int> profile, <float> duty,
          <GaborParams> g)  the display value in [0, 1] (docs/spec.md §10): value
          0.5 + 0.5 Re/(3 sigma), imag 0.5 + 0.5 Im/(3 sigma_im), intensity |S|/(3 sigma_I)
    - <float> gaborImagVariance(<GaborParams> g), gaborIntensityScale(<GaborParams> g)
          sigma_im^2 = sigma0^2 (1 - C) and sigma_I = sqrt(E|S|^2) = sqrt(2) sigma0
examples:
    - float v = gaborSignal(gaborComplex(p, g), GABOR_SIGNAL_PHASOR, GABOR_PROFILE_SINE, 0.5);
license: MIT
*/

#ifndef FNC_GABOR_SIGNAL
#define FNC_GABOR_SIGNAL

#define GABOR_SIGNAL_VALUE 0
#define GABOR_SIGNAL_IMAG 1
#define GABOR_SIGNAL_PHASE 2
#define GABOR_SIGNAL_INTENSITY 3
#define GABOR_SIGNAL_PHASOR 4
#define GABOR_PROFILE_SINE 0
#define GABOR_PROFILE_SAWTOOTH 1
#define GABOR_PROFILE_SQUARE 2

// the phase of S in turns, in [0, 1); 0.5 where S = 0 (atan(0, 0) is undefined in GLSL)
float gaborSignalPhase(vec2 S) {
    if (S.x == 0.0 && S.y == 0.0) return 0.5;
    return fract((atan(S.y, S.x) + GABOR_PI) / GABOR_TAU);
}

// phasor noise's periodic profile of the phase (turns), in [0, 1]; crests where Re S/|S| = 1
float gaborProfile(float phase, int profile, float duty) {
    if (profile == GABOR_PROFILE_SAWTOOTH) return phase;
    if (profile == GABOR_PROFILE_SQUARE) return abs(phase - 0.5) < 0.5 * duty ? 1.0 : 0.0;
    return 0.5 - 0.5 * cos(GABOR_TAU * phase);
}

float gaborSignal(vec2 S, int signal, int profile, float duty) {
    if (signal == GABOR_SIGNAL_IMAG) return S.y;
    if (signal == GABOR_SIGNAL_PHASE) return gaborSignalPhase(S);
    if (signal == GABOR_SIGNAL_INTENSITY) return length(S);
    if (signal == GABOR_SIGNAL_PHASOR) return gaborProfile(gaborSignalPhase(S), profile, duty);
    return S.x;
}

// sigma_im^2 = sigma0^2 (1 - C) = 2 sigma0^2 - sigma^2 (gaborVariance = sigma0^2 (1 + C))
float gaborImagVariance(GaborParams g) {
    return max(2.0 * gaborBaseVariance(g) - gaborVariance(g), 0.0);
}

// sigma_I = sqrt(E|S|^2) = sqrt(2 sigma0^2), whatever C
float gaborIntensityScale(GaborParams g) {
    return sqrt(2.0 * gaborBaseVariance(g));
}

float gaborSignalDisplay(vec2 S, int signal, int profile, float duty, GaborParams g) {
    float raw = gaborSignal(S, signal, profile, duty);
    if (signal == GABOR_SIGNAL_VALUE)
        return clamp(0.5 + 0.5 * raw / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);
    if (signal == GABOR_SIGNAL_IMAG) {
        float var = gaborImagVariance(g);
        return var > 0.0 ? clamp(0.5 + 0.5 * raw / (3.0 * sqrt(var)), 0.0, 1.0) : 0.5;
    }
    if (signal == GABOR_SIGNAL_INTENSITY)
        return clamp(raw / (3.0 * gaborIntensityScale(g)), 0.0, 1.0);
    return raw;
}

#endif
