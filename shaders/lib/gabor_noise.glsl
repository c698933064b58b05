#include "gabor_footprint.glsl"

/*
contributors: gabor-viewer authors
description: |
    Gabor noise by sparse convolution (gabor.glsl): the Gabor kernel, a Gaussian envelope
    times a cosine carrier, and its sums over the impulses of the cells around a point (3x3;
    filtered by a pixel's footprint, the cells of its widened support);
    the complex sum S = (Re, Im) of docs/spec.md §10 (gabor_signal.glsl turns it into phase,
    intensity, phasor noise), and the 2x2 pixel quad in one pass of each cell's generator.
use:
    - <float> gaborNoise(<vec2> p, <GaborParams> g)           p in px, for |p| < ~1e5
    - <float> gaborNoise(<vec2> q, <ivec2> cell, <GaborParams> g)
          q in cell units (px / g.cell) relative to the integer cell `cell`: keep q small
          and carry the large part of a world position in `cell` (exact at any distance)
    - <vec4> gaborNoise4(<vec2> q, <vec2> s, <ivec2> cell, <GaborParams> g)
          the same at q, q + (s.x, 0), q + (0, s.y), q + s: a 2x2 pixel quad in one pass
    - <mat2x4> gaborComplex4(<vec2> q, <vec2> s, <ivec2> cell, <GaborParams> g)
          the complex sum at a quad's four points: Re (gaborNoise4) and Im in the columns
    - <vec2> gaborComplex(<vec2> q, <ivec2> cell, <GaborParams> g), gaborComplex(<vec2> p, g)
          the complex sum S = (Re, Im), cos and sin of each carrier (docs/spec.md §10):
          Re is gaborNoise
    - <float> gaborKernel(<vec2> x, <float> K, <float> a, <float> F0, <float> omega)
    - <vec2> gaborSum(<vec2> q, <ivec2> cell, <GaborFilter> h, <bool> filtered, <GaborParams> g,
          <bool> imag), <mat2x4> gaborSum4(<vec2> q, <vec2> s, <ivec2> cell, <GaborFilter> h,
          <bool> filtered, <GaborParams> g, <bool> imag)
          the impulse loops every sum above is made of: filtered by h (gabor_footprint.glsl)
          where `filtered`, (Re, Im) where `imag`; both flags constants, so that a program
          compiles only the arithmetic it uses
options:
    - GABOR_COUNT_KERNELS: defined, the sums count the kernels they evaluate in the global
          gaborKernelCount (benchmarks)
    - GABOR_QUADS: 0 leaves the 2x2 quad sums (gaborNoise4, gaborComplex4, gaborSum4 …) out,
          for shading languages without mat2x4 (Godot's); default 1
examples:
    - float v = 0.5 + 0.5 * gaborNoise(p, g) / (3.0 * sqrt(gaborVariance(g)));
license: MIT
*/

#ifndef FNC_GABOR_NOISE
#define FNC_GABOR_NOISE

#ifndef GABOR_QUADS
#define GABOR_QUADS 1
#endif
#define GABOR_LOG2_CUTOFF -4.321928094887363  // log2(0.05): pi a^2 r^2 |d|^2 = -ln(0.05) |d|^2

// Gabor kernel, report eq. 1: g(x) = K exp(-pi a^2 |x|^2) cos(2 pi F0 (x . (cos w, sin w)))
float gaborKernel(vec2 x, float K, float a, float F0, float omega) {
    float envelope = K * exp(-GABOR_PI * a * a * dot(x, x));
    float carrier = cos(GABOR_TAU * F0 * dot(x, vec2(cos(omega), sin(omega))));
    return envelope * carrier;
}

// the kernels' window at d2 = |d|^2 (radius units, < 1), GABOR_KERNEL_WINDOW 1:
// 1 - smoothstep(0.64, 1, d2), 1 inside 0.8 r, 0 at r with a continuous slope
float gaborKernelWindow(float d2) {
    return 1.0 - smoothstep(0.64, 1.0, d2);
}

// the kernel's envelope K exp(-pi a^2 |x|^2) at d2 = |d|^2, radius units: exp2 with
// pi a^2 r^2 = -ln(cutoff) folded in, through the window where GABOR_KERNEL_WINDOW is 1
float gaborEnvelopeCell(float d2, GaborParams g) {
#if GABOR_KERNEL_WINDOW == 1
    return g.K * exp2(GABOR_LOG2_CUTOFF * d2) * gaborKernelWindow(d2);
#else
    return g.K * exp2(GABOR_LOG2_CUTOFF * d2);
#endif
}

// the kernel in radius units from its carrier's value c = cos(phase d . direction), |d| < 1:
// eq. 1 with pi a^2 r^2 = -ln(cutoff) folded into exp2
float gaborKernelCarried(float d2, float carrier, GaborParams g) {
    return gaborEnvelopeCell(d2, g) * carrier;
}

// the kernel in radius units, d = x / r with |d| < 1: eq. 1 with pi a^2 r^2 = -ln(cutoff)
// folded into exp2, and the carrier's 2 pi F r into `phase`
float gaborKernelCell(vec2 d, float d2, vec2 direction, float phase, GaborParams g) {
    return gaborKernelCarried(d2, cos(phase * dot(d, direction)), g);
}

float gaborKernelCell(vec2 d, float d2, vec2 direction, GaborParams g) {
    return gaborKernelCell(d, d2, direction, g.phase, g);
}

// the complex kernel in radius units (docs/spec.md §10): gaborKernelCell's envelope times
// (cos, sin) of its carrier; .x is gaborKernelCell
vec2 gaborKernelCellComplex(vec2 d, float d2, vec2 direction, float phase, GaborParams g) {
    float t = phase * dot(d, direction);
    return gaborEnvelopeCell(d2, g) * vec2(cos(t), sin(t));
}

#ifdef GABOR_COUNT_KERNELS
float gaborKernelCount = 0.0;  // benchmarks: kernels evaluated by this fragment
#endif

// the kernels of one cell at d0 = point - cell corner (cell units), filtered by h where
// `filtered` (a constant: the unfiltered sum compiles without the filter), truncated where the
// envelope is the cutoff; summed as (Re, Im) where `imag` (a constant: the real sum compiles
// without the sines), else (Re, 0); parts = 0 skips the cell
vec2 gaborCellSum(vec2 d0, uint seed, GaborFilter h, bool filtered, GaborParams g, float parts,
                  bool imag) {
    uint x = seed;
    int n = gaborPoisson(x, parts, g.threshold);
    vec2 sum = vec2(0.0);
    for (int k = 0; k < n; k++) {
        GaborImpulse i = gaborDraw(x, g);
        vec2 d = gaborToRadius(d0 - i.xi, g);
        float d2 = filtered ? dot(d, h.Binv * d) : dot(d, d);
        if (d2 < 1.0) {
            vec2 direction; float phase, weight = 1.0;
            if (filtered) weight = gaborFilteredCarrier(i, h, g, direction, phase);
            else gaborCarrier(i, g, direction, phase);
            vec2 kernel = imag ? gaborKernelCellComplex(d, d2, direction, phase, g)
                               : vec2(gaborKernelCell(d, d2, direction, phase, g), 0.0);
            sum += filtered ? i.w * weight * kernel : i.w * kernel;
#ifdef GABOR_COUNT_KERNELS
            gaborKernelCount += 1.0;
#endif
        }
    }
    return sum;
}

// squared distance from f (in [0,1)^2) to the nearest point of the cell at offset o, in
// radius units
float gaborCellDistance2(vec2 f, vec2 o, GaborParams g) {
    vec2 gap = gaborToRadius(max(max(o - f, f - o - 1.0), 0.0), g);
    return dot(gap, gap);
}

// the sum at q (cell units, relative to `cell`) over the cells a kernel can reach: 3x3, or
// filtered the cells within the widened support (at most GABOR_FILTER_CELLS each side);
// (Re, Im) where `imag`, else (Re, 0)
vec2 gaborSum(vec2 q, ivec2 cell, GaborFilter h, bool filtered, GaborParams g, bool imag) {
    vec2 own = floor(q);
    vec2 f = q - own;
    ivec2 base = cell + ivec2(own);
    int cells = filtered ? h.cells : 1;
    float reach2 = filtered ? h.reach * h.reach : 1.0;
    vec2 sum = vec2(0.0);
    for (int dj = -cells; dj <= cells; dj++)
    for (int di = -cells; di <= cells; di++) {
        vec2 o = vec2(float(di), float(dj));
        // a cell none of whose points reaches f draws nothing (zero parts skip its loops)
        float parts = gaborCellDistance2(f, o, g) < reach2 ? g.parts : 0.0;
        sum += gaborCellSum(f - o, gaborSeed(base + ivec2(di, dj), g), h, filtered, g, parts,
                            imag);
    }
    return sum;
}

// the unfiltered sum at q (cell units, relative to `cell`), (Re, Im) where `imag`
vec2 gaborNoiseSum(vec2 q, ivec2 cell, GaborParams g, bool imag) {
    GaborFilter none;                                  // unread: the unfiltered sum
    return gaborSum(q, cell, none, false, g, imag);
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

#if GABOR_QUADS  // the 2x2 quad sums (mat2x4: not in every engine's GLSL)
// the carrier steps of a quad's points from its first, as (cos, sin) of delta_p = 2 pi F0 r
// (points_p - points_0) / r . direction: one direction for every impulse of anisotropic
// noise (g.direction; filtered, the filter's), so gaborCarrier4 takes the four carriers from
// one cos and one sin
mat2x4 gaborCarrierSteps(vec4 dx, vec4 dy, vec2 direction, GaborParams g) {
    vec2 toRadius = gaborToRadius(vec2(1.0), g);
    vec4 delta = g.phase * (toRadius.x * (dx - dx.x) * direction.x
                          + toRadius.y * (dy - dy.x) * direction.y);
    return mat2x4(cos(delta), sin(delta));
}

// an impulse's carrier at the quad's four points d_p: cos(phase d_p . direction) in column 0
// and, where `imag` (a constant: the real sum compiles without the sines), its sine in column
// 1 (docs/spec.md §10). Anisotropic noise (GABOR_MODE compiled in) by the angle sums
// cos(t0 + delta) = cos t0 cos delta - sin t0 sin delta, sin(t0 + delta) = sin t0 cos delta +
// cos t0 sin delta with `steps` (gaborCarrierSteps): two trigonometric calls, not four or eight
mat2x4 gaborCarrier4(vec4 dx, vec4 dy, vec2 xi, vec2 direction, float phase, mat2x4 steps,
                     bool imag, GaborParams g) {
#if GABOR_MODE == GABOR_ANISOTROPIC
    float t0 = phase * dot(gaborToRadius(vec2(dx.x, dy.x) - xi, g), direction);
    float c = cos(t0), s = sin(t0);
    return mat2x4(c * steps[0] - s * steps[1], imag ? s * steps[0] + c * steps[1] : vec4(0.0));
#else
    mat2x4 carrier = mat2x4(0.0);
    for (int p = 0; p < 4; p++) {
        float t = phase * dot(gaborToRadius(vec2(dx[p], dy[p]) - xi, g), direction);
        carrier[0][p] = cos(t);
        if (imag) carrier[1][p] = sin(t);
    }
    return carrier;
#endif
}

// gaborCellSum at four points at once, (Re, Im) in the columns (Im 0 unless `imag`): dx, dy =
// points - cell corner (cell units); one pass of the generator serves all four (`steps`:
// gaborCarrierSteps of the points). Filtered, only the points `near` count the cell (those
// within GABOR_FILTER_CELLS cells of it, as gaborSum visits)
mat2x4 gaborCellSum4(vec4 dx, vec4 dy, uint seed, GaborFilter h, bool filtered, GaborParams g,
                     float parts, bvec4 near, mat2x4 steps, bool imag) {
    uint x = seed;
    int n = gaborPoisson(x, parts, g.threshold);
    mat2x4 sum = mat2x4(0.0);
    for (int k = 0; k < n; k++) {
        GaborImpulse i = gaborDraw(x, g);
        vec2 direction; float phase, weight = 1.0;
        if (filtered) weight = gaborFilteredCarrier(i, h, g, direction, phase);
        else gaborCarrier(i, g, direction, phase);
        mat2x4 carrier = gaborCarrier4(dx, dy, i.xi, direction, phase, steps, imag, g);
        float w = filtered ? i.w * weight : i.w;
        for (int p = 0; p < 4; p++) {
            vec2 d = gaborToRadius(vec2(dx[p], dy[p]) - i.xi, g);
            float d2 = filtered ? dot(d, h.Binv * d) : dot(d, d);
            if (near[p] && d2 < 1.0) {               // truncated where the envelope is cutoff
                sum[0][p] += w * gaborKernelCarried(d2, carrier[0][p], g);
                if (imag) sum[1][p] += w * gaborKernelCarried(d2, carrier[1][p], g);
            }
        }
    }
    return sum;
}

// a pixel quad: its four corners q, q + (s.x, 0), q + (0, s.y), q + s (cell units, relative
// to `cell`) as offsets dx, dy from the corner of the cell `base` that holds its lowest
// corner, the cells it spans beyond that one, and its bounding box lo … hi (same units)
struct GaborQuad {
    vec4 dx, dy;
    ivec2 base, span;
    vec2 lo, hi;
};

GaborQuad gaborQuad(vec2 q, vec2 s, ivec2 cell) {
    GaborQuad quad;
    vec2 own = floor(min(q, q + s));
    quad.dx = vec4(q.x, q.x + s.x, q.x, q.x + s.x) - own.x;
    quad.dy = vec4(q.y, q.y, q.y + s.y, q.y + s.y) - own.y;
    quad.base = cell + ivec2(own);
    quad.span = ivec2(floor(max(q, q + s) - own));   // the quad may span several cells
    quad.lo = vec2(min(quad.dx.x, quad.dx.y), min(quad.dy.x, quad.dy.z));
    quad.hi = vec2(max(quad.dx.x, quad.dx.y), max(quad.dy.x, quad.dy.z));
    return quad;
}

// squared distance from the quad's box to the cell at offset o from `base`, radius units
float gaborQuadGap2(GaborQuad quad, vec2 o, GaborParams g) {
    vec2 gap = gaborToRadius(max(max(o - quad.hi, quad.lo - o - 1.0), 0.0), g);
    return dot(gap, gap);
}

// the sum at the four corners q, q + (s.x, 0), q + (0, s.y), q + s of a pixel quad (cell
// units, relative to `cell`), (Re, Im) in the columns where `imag`, else (Re, 0): the cells
// within a kernel's reach (filtered by h: the filter's) of the quad's box, each cell's
// impulses regenerated once for four points instead of four times, which makes a 2x2 block
// of pixels about twice as fast as four gaborNoise calls; filtered, each point counts the
// cells within GABOR_FILTER_CELLS of its own
mat2x4 gaborSum4(vec2 q, vec2 s, ivec2 cell, GaborFilter h, bool filtered, GaborParams g,
                 bool imag) {
    GaborQuad quad = gaborQuad(q, s, cell);
    vec4 ownX = floor(quad.dx), ownY = floor(quad.dy);  // each point's own cell
    mat2x4 steps = gaborCarrierSteps(quad.dx, quad.dy, filtered ? h.direction0 : g.direction, g);
    int cells = filtered ? h.cells : 1;
    float reach2 = filtered ? h.reach * h.reach : 1.0;
    mat2x4 sum = mat2x4(0.0);
    for (int dj = -cells; dj <= quad.span.y + cells; dj++)
    for (int di = -cells; di <= quad.span.x + cells; di++) {
        vec2 o = vec2(float(di), float(dj));
        float parts = gaborQuadGap2(quad, o, g) < reach2 ? g.parts : 0.0;
        bvec4 near = filtered ? lessThanEqual(max(abs(o.x - ownX), abs(o.y - ownY)),
                                              vec4(float(cells)))
                              : bvec4(true);
        sum += gaborCellSum4(quad.dx - o.x, quad.dy - o.y,
                             gaborSeed(quad.base + ivec2(di, dj), g), h, filtered, g, parts,
                             near, steps, imag);
    }
    return sum;
}

// the unfiltered quad, (Re, Im) in the columns where `imag`
mat2x4 gaborNoiseSum4(vec2 q, vec2 s, ivec2 cell, GaborParams g, bool imag) {
    GaborFilter none;                                  // unread: the unfiltered sum
    return gaborSum4(q, s, cell, none, false, g, imag);
}

vec4 gaborNoise4(vec2 q, vec2 s, ivec2 cell, GaborParams g) {
    return gaborNoiseSum4(q, s, cell, g, false)[0];
}

// the complex sum S = (Re, Im) at a quad's four points (docs/spec.md §10): Re in column 0
// (gaborNoise4), Im in column 1
mat2x4 gaborComplex4(vec2 q, vec2 s, ivec2 cell, GaborParams g) {
    return gaborNoiseSum4(q, s, cell, g, true);
}
#endif

// noise at p in px (absolute; loses precision far from the origin, see the cell-local form)
float gaborNoise(vec2 p, GaborParams g) {
    return gaborNoise(p / g.cell, ivec2(0), g);
}

#endif
