/*
contributors: gabor-viewer authors
description: |
    Gabor noise on surfaces (docs/spec.md §13), mirrored line for line by
    viewer/core/surface/noise.py; the impulses are solid noise's (gabor3.glsl, docs/spec.md
    §12). Positions are absolute float32 noise px: meshes within ~1e5 px of the origin.
use:
    - <float> gaborSurfaceNoise(<vec3> x, <vec3> n, <mat2> S, <int> kind, <GaborParams> g,
          <Gabor3Params> g3)
          x: the point, noise px; n: its unit normal; S: the footprint covariance in the
          tangent basis (gaborSurfaceFootprint; mat2(0.0): unfiltered); kind: GABOR_SURFACE
          or GABOR_SOLID; g: the 2-D parameters (the filter's), g3: the same noise in 3-D
    - <float> gaborSurfaceNoiseFaded(<vec3> x, <vec3> n, <mat2> S, <int> kind, <float> fade,
          <GaborParams> g, <Gabor3Params> g3)
          the same with GABOR_SURFACE kernels faded toward each impulse's own isotropic
          direction where the projection of F is short: F's direction blended as
          b F/|F| + (1 - b) R, b = smoothstep(0, fade, |proj F|/|F|), projected, at |F|
          (R: z = 2 u1 - 1, phi = 2 pi u2 of the impulse's 5th and 6th draws); no pinch
          where F meets the normal; fade 0 is gaborSurfaceNoise bit for bit
    - <mat2> gaborSurfaceFootprint(<vec3> n, <vec3> dx, <vec3> dy, <float> s)
          the footprint S = s^2 J J^T of a Gaussian pixel of s output px, in the tangent
          basis of n, from the position's derivatives dx, dy per output px
options:
    - GABOR_SURFACE_PARALLEL: a projection of F at most this share of |F| falls back to e1
          (default 1e-3)
examples:
    - float v = gaborSurfaceNoise(x, normal, mat2(0.0), GABOR_SURFACE, g, g3);
license: MIT
*/

#ifndef FNC_GABOR_SURFACE
#define FNC_GABOR_SURFACE

#define GABOR_SURFACE 0
#define GABOR_SOLID 1
#ifndef GABOR_SURFACE_PARALLEL
#define GABOR_SURFACE_PARALLEL 1e-3
#endif

#include "gabor3.glsl"

// ---- the tangent plane ----
// e1 = (a x n)/|a x n|, a = x where |n.x| < 0.9, else y; e2 = n x e1
void gaborTangentBasis(vec3 n, out vec3 e1, out vec3 e2) {
    vec3 a = abs(n.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
    e1 = normalize(cross(a, n));
    e2 = cross(n, e1);
}

// J[i][j] (GLSL: column j, row i) = e_i . d_j: the position's derivatives per output px
mat2 gaborSurfaceJacobian(vec3 dx, vec3 dy, vec3 e1, vec3 e2) {
    return mat2(dot(e1, dx), dot(e2, dx), dot(e1, dy), dot(e2, dy));
}

// the footprint S = s^2 J J^T of a Gaussian pixel of s output px, in the tangent basis of n
mat2 gaborSurfaceFootprint(vec3 n, vec3 dx, vec3 dy, float s) {
    vec3 e1, e2;
    gaborTangentBasis(n, e1, e2);
    return gaborFootprint(gaborSurfaceJacobian(dx, dy, e1, e2), s);
}

// squared distance (radius units) from f (in [0,1)^3) to the cell at offset o
float gaborCellDistance3(vec3 f, vec3 o) {
    vec3 gap = max(max(o - f, f - o - 1.0), 0.0);
    return dot(gap, gap);
}

// the isotropic direction of the impulse whose draws start after state x: z = 2 u1 - 1,
// phi = 2 pi u2 of its 5th and 6th draws (numpy: own_directions)
vec3 gaborSurfaceOwnDirection(uint x) {
    for (int k = 0; k < 4; k++) gaborUniform(x);
    float z = 2.0 * gaborUniform(x) - 1.0;
    float phi = GABOR_TAU * gaborUniform(x);
    float ring = sqrt(max(0.0, 1.0 - z * z));
    return vec3(ring * cos(phi), ring * sin(phi), z);
}

// the kernels of one cell at f = point - cell corner (cell units)
float gaborSurfaceCell(vec3 f, vec3 n, vec3 e1, vec3 e2, uint seed, GaborFilter h,
                       int kind, float fade, GaborParams g, Gabor3Params g3, float parts) {
    uint x = seed;
    int count = gaborPoisson(x, parts, g3.threshold);
    float sum = 0.0;
    for (int k = 0; k < count; k++) {
        vec3 xi, F; float w;
        uint before = x;
        gabor3Impulse(x, g3, xi, w, F);
        vec3 d = f - xi;                              // x - x_i, radius units
        float height = dot(d, n);
        vec3 t = d - height * n;
        vec2 tp = vec2(dot(t, e1), dot(t, e2));
        float d2 = dot(tp, h.Binv * tp);
        if (d2 + height * height < 1.0) {            // truncated where t B^-1 t + h^2 = r^2
            vec2 p = vec2(dot(F, e1), dot(F, e2));
            vec2 fr;
            float phase = 0.0;
            w *= exp2(GABOR_LOG2_CUTOFF * height * height);  // the height's envelope
            if (kind == GABOR_SURFACE) {             // the projection, normalised, at |F|
                float size = length(F);
                if (fade > 0.0) {                    // faded toward the impulse's own direction
                    float keep = smoothstep(0.0, fade, length(p) / size);
                    vec3 D = size * (keep * F / size + (1.0 - keep) * gaborSurfaceOwnDirection(before));
                    if (keep < 1.0) p = vec2(dot(D, e1), dot(D, e2));
                }
                float len = length(p);
                fr = size * (len <= GABOR_SURFACE_PARALLEL * size ? vec2(1.0, 0.0) : p / len);
            } else {                                 // the 3-D kernel restricted to the plane
                fr = p;
                phase = GABOR_TAU * g.radius * dot(F, n) * height;
            }
            float weight = h.scale * exp(-2.0 * GABOR_PI * GABOR_PI * dot(fr, h.M * fr));
            vec2 bf = h.Binv * fr;                   // B^-1 f, cycles/px
            sum += w * weight * g.K * exp2(GABOR_LOG2_CUTOFF * d2)
                   * cos(GABOR_TAU * g.radius * dot(bf, tp) + phase);
        }
    }
    return sum;
}

float gaborSurfaceNoiseFaded(vec3 x, vec3 n, mat2 S, int kind, float fade, GaborParams g,
                             Gabor3Params g3) {
    vec3 e1, e2;
    gaborTangentBasis(n, e1, e2);
    GaborFilter h = gaborFilter(S, g);
    float bound = kind == GABOR_SURFACE ? gaborFilteredShare(h, g) : h.scale;
    if (bound < GABOR_FILTER_FLOOR * GABOR_FILTER_FLOOR) return 0.0;
    vec3 q = x / g.radius;
    vec3 own = floor(q);
    vec3 f = q - own;
    ivec3 base = ivec3(own);
    float reach2 = h.reach * h.reach;
    float sum = 0.0;
    for (int dk = -h.cells; dk <= h.cells; dk++)
    for (int dj = -h.cells; dj <= h.cells; dj++)
    for (int di = -h.cells; di <= h.cells; di++) {
        vec3 o = vec3(float(di), float(dj), float(dk));
        float parts = gaborCellDistance3(f, o) < reach2 ? g3.parts : 0.0;
        sum += gaborSurfaceCell(f - o, n, e1, e2, gabor3Seed(base + ivec3(di, dj, dk), g3.offset),
                                h, kind, fade, g, g3, parts);
    }
    return sum;
}

float gaborSurfaceNoise(vec3 x, vec3 n, mat2 S, int kind, GaborParams g, Gabor3Params g3) {
    return gaborSurfaceNoiseFaded(x, n, S, kind, 0.0, g, g3);
}

#endif
