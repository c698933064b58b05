#include "gabor_params.glsl"

/*
contributors: gabor-viewer authors
description: |
    The impulse stream of Gabor noise (gabor.glsl): each cell's impulses are regenerated from
    its seed (Morton code plus a global offset, or the row-major index of a tileable grid), by
    an LCG: a Poisson count, then per impulse its position, weight, isotropic angle and, in
    band-limited or spectrum-table mode, a 5th draw. Bit-exact with the numpy twin
    viewer/core/l09/reference.py and with the 2009 paper's example code.
use:
    - <uint> gaborSeed(<ivec2> c, <GaborParams> g)      the seed of cell c under g's grid
    - <int> gaborPoisson(inout <uint> x, <float> parts, <float> threshold)
          the cell's impulse count, advancing the generator x
    - <GaborImpulse> gaborDraw(inout <uint> x, <GaborParams> g)    the next impulse's draws
    - gaborCarrier(<GaborImpulse> i, <GaborParams> g, out <vec2> direction, out <float> phase)
          its kernel's carrier: direction and phase per radius unit
    - <float> gaborUniform(inout <uint> x)     the next draw u, in [0, 1)
examples:
    - uint x = gaborSeed(cell, g); int n = gaborPoisson(x, g.parts, g.threshold);
license: MIT
*/

#ifndef FNC_GABOR_STREAM
#define FNC_GABOR_STREAM

#define GABOR_INV_2_32 2.3283064365386963e-10
#define GABOR_LCG 3039177861u
#define GABOR_LCG_2 1362754841u          // 3039177861^j mod 2^32: j draws in one multiply
#define GABOR_LCG_3 1767295485u
#define GABOR_LCG_4 2170317937u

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

#endif
