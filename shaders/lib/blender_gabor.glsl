/*
contributors: gabor-viewer authors
description: |
    Blender's Gabor Texture node (Blender 4.3 and later), reimplemented from its documentation
    and the published algorithm: Gabor noise (Lagae et al. 2009) on unit cells with 8
    stratified impulses per cell and Bernoulli weights (Tavernier et al. 2019), a
    Hann-windowed Gaussian kernel of radius 1, and the phase and intensity of the complex sum
    (Tricard et al. 2019). The random numbers come from Jenkins' lookup3 hash of the float
    bits of the cell and the impulse index, so the noise equals the node's wherever the
    Vector input is the same (docs/spec.md §11). Mirrors viewer/core/blender/node.py line for line.
use:
    - <vec3> blenderGabor(<vec3> vector, <float> scale, <float> frequency,
          <float> anisotropy, <float> orientation)
          the 2-D node at vector.xy: (Value, Phase, Intensity)
    - <vec3> blenderGabor(<vec3> vector, <float> scale, <float> frequency,
          <float> anisotropy, <vec3> direction)
          the 3-D node (direction: Orientation 3D, normalised here)
    - <vec2> blenderGaborNoise(<int> dim, <vec3> p, <float> frequency, <float> isotropy,
          <vec3> orientation)  either node (dim 2: p.z = 0, the orientation in .x)
    - <vec2> blenderGaborNoise2(<vec2> p, <float> frequency, <float> isotropy,
          <float> orientation)
    - <vec2> blenderGaborNoise3(<vec3> p, <float> frequency, <float> isotropy,
          <vec3> direction)
          the complex sum (Re, Im) at p = Vector * Scale; isotropy = 1 - Anisotropy
    - <uint> blenderHash3(<uvec3> k), blenderHash4(<uvec4> k), <float> blenderUnit(<uint> h)
options:
    - BLENDER_GABOR_IMPULSES: impulses per cell (default 8, the node's)
examples:
    - float value = blenderGabor(vec3(uv, 0.0), 5.0, 2.0, 1.0, 0.785398).x;
license: MIT
*/

#ifndef BLENDER_GABOR_IMPULSES
#define BLENDER_GABOR_IMPULSES 8
#endif
#define BLENDER_GABOR_PI 3.14159265358979
#define BLENDER_GABOR_INIT 0xDEADBEEFu
#define BLENDER_GABOR_SIGMA2 1.0        // sqrt(8 * 1/2 * 1/4)
#define BLENDER_GABOR_SIGMA3 0.8408964  // sqrt(8 * 1/2 / (4 sqrt 2))

#ifndef FNC_BLENDER_GABOR
#define FNC_BLENDER_GABOR

uint blenderRot(uint x, int k) { return (x << k) | (x >> (32 - k)); }

uvec3 blenderMix(uvec3 v) {
    uint a = v.x, b = v.y, c = v.z;
    a -= c; a ^= blenderRot(c, 4); c += b;
    b -= a; b ^= blenderRot(a, 6); a += c;
    c -= b; c ^= blenderRot(b, 8); b += a;
    a -= c; a ^= blenderRot(c, 16); c += b;
    b -= a; b ^= blenderRot(a, 19); a += c;
    c -= b; c ^= blenderRot(b, 4); b += a;
    return uvec3(a, b, c);
}

uint blenderFinal(uvec3 v) {
    uint a = v.x, b = v.y, c = v.z;
    c = (c ^ b) - blenderRot(b, 14);
    a = (a ^ c) - blenderRot(c, 11);
    b = (b ^ a) - blenderRot(a, 25);
    c = (c ^ b) - blenderRot(b, 16);
    a = (a ^ c) - blenderRot(c, 4);
    b = (b ^ a) - blenderRot(a, 14);
    c = (c ^ b) - blenderRot(b, 24);
    return c;
}

// lookup3 of three / four 32-bit keys (the float bits of cell and impulse index)
uint blenderHash3(uvec3 k) {
    return blenderFinal(uvec3(BLENDER_GABOR_INIT + 25u) + k);
}

uint blenderHash4(uvec4 k) {
    uvec3 v = blenderMix(uvec3(BLENDER_GABOR_INIT + 29u) + k.xyz);
    return blenderFinal(uvec3(v.x + k.w, v.y, v.z));
}

// a hash as a float in [0, 1]: float(h) * 2^-32 (1.0 can occur)
float blenderUnit(uint h) { return float(h) * 2.3283064365386963e-10; }
float blenderUnit3(vec3 k) { return blenderUnit(blenderHash3(floatBitsToUint(k))); }
float blenderUnit4(vec4 k) { return blenderUnit(blenderHash4(floatBitsToUint(k))); }

// one impulse's term, d2 = |d|^2 and projection = d.omega for the offset d from it:
// +-(1/2 + 1/2 cos(pi d2)) exp(-pi d2) e^(2 pi i F projection) inside d2 < 1 (- where
// weightU < 1/2), 0 outside: (real, imaginary)
vec2 blenderImpulse(float d2, float projection, float weightU, float frequency) {
    float phase = 2.0 * BLENDER_GABOR_PI * frequency * projection;
    float envelope = (0.5 + 0.5 * cos(BLENDER_GABOR_PI * d2)) * exp(-BLENDER_GABOR_PI * d2);
    float inside = d2 < 1.0 ? (weightU < 0.5 ? -1.0 : 1.0) : 0.0;
    return inside * envelope * vec2(cos(phase), sin(phase));
}

// the 3-D kernel's orientation: the direction, or its spherical angles jittered by u * pi * isotropy
vec3 blenderOrientation3(vec3 direction, float isotropy, vec3 c, float seed) {
    if (isotropy == 0.0) return direction;
    // acos(z) and sign(y) acos(x / |xy|), as atan: the same angles (azimuth +-pi alike),
    // without acos's coarse approximation on some GPUs (llvmpipe: ~1e-4)
    float inclination = atan(length(direction.xy), direction.z);
    float azimuth = atan(direction.y, direction.x);
    inclination += blenderUnit4(vec4(c, seed)) * BLENDER_GABOR_PI * isotropy;
    azimuth += blenderUnit4(vec4(c.z, c.x, seed, c.y)) * BLENDER_GABOR_PI * isotropy;
    return vec3(sin(inclination) * cos(azimuth), sin(inclination) * sin(azimuth), cos(inclination));
}

// impulse `seed` / 3 of cell c at `here` = point - cell corner: its orientation, centre and
// weight from the hashes of the dimension's node (2-D: hash3 of c.xy, the orientation in
// orientation.x; 3-D: hash4 of c, orientation the direction)
vec2 blenderTerm(int dim, vec3 here, vec3 c, float seed, float frequency, float isotropy,
                 vec3 orientation) {
    float s1 = seed + 1.0;
    if (dim == 2) {
        float omega = orientation.x + (blenderUnit3(vec3(c.xy, seed)) - 0.5) * BLENDER_GABOR_PI * isotropy;
        vec2 centre = vec2(blenderUnit3(vec3(c.xy, s1)), blenderUnit3(vec3(s1, c.xy)));
        vec2 d = here.xy - centre;
        return blenderImpulse(dot(d, d), dot(d, vec2(cos(omega), sin(omega))),
                              blenderUnit3(vec3(c.xy, seed + 2.0)), frequency);
    }
    vec3 omega = blenderOrientation3(orientation, isotropy, c, seed);
    vec3 centre = vec3(blenderUnit4(vec4(c, s1)), blenderUnit4(vec4(c.z, c.x, s1, c.y)),
                       blenderUnit4(vec4(s1, c.z, c.y, c.x)));
    vec3 d = here - centre;
    return blenderImpulse(dot(d, d), dot(d, omega), blenderUnit4(vec4(c, seed + 2.0)), frequency);
}

// the complex sum over the 3^dim cells around p (dim 2: p.z = 0), BLENDER_GABOR_IMPULSES each
vec2 blenderGaborNoise(int dim, vec3 p, float frequency, float isotropy, vec3 orientation) {
    vec3 base = floor(p);
    vec3 local = p - base;
    frequency = max(0.001, frequency);
    int layers = dim == 3 ? 1 : 0;
    vec2 sum = vec2(0.0);
    for (int dk = -layers; dk <= layers; dk++) {
        for (int dj = -1; dj <= 1; dj++) {
            for (int di = -1; di <= 1; di++) {
                vec3 offset = vec3(di, dj, dk);
                vec3 c = base + offset;
                vec3 here = local - offset;
                for (int k = 0; k < BLENDER_GABOR_IMPULSES; k++) {
                    sum += blenderTerm(dim, here, c, float(3 * k), frequency, isotropy, orientation);
                }
            }
        }
    }
    return sum;
}

vec2 blenderGaborNoise2(vec2 p, float frequency, float isotropy, float orientation) {
    return blenderGaborNoise(2, vec3(p, 0.0), frequency, isotropy, vec3(orientation, 0.0, 0.0));
}

vec2 blenderGaborNoise3(vec3 p, float frequency, float isotropy, vec3 direction) {
    return blenderGaborNoise(3, p, frequency, isotropy, direction);
}

// the node's outputs of the complex sum s: (Value, Phase, Intensity)
vec3 blenderOutputs(vec2 s, float sigma) {
    float scale = 6.0 * sigma;
    return vec3(0.5 + 0.5 * s.y / scale,
                (atan(s.y, s.x) + BLENDER_GABOR_PI) / (2.0 * BLENDER_GABOR_PI),
                length(s) / scale);
}

vec3 blenderGabor(vec3 vector, float scale, float frequency, float anisotropy, float orientation) {
    vec2 s = blenderGaborNoise2(vector.xy * scale, frequency, 1.0 - clamp(anisotropy, 0.0, 1.0),
                                orientation);
    return blenderOutputs(s, BLENDER_GABOR_SIGMA2);
}

vec3 blenderGabor(vec3 vector, float scale, float frequency, float anisotropy, vec3 direction) {
    vec2 s = blenderGaborNoise3(vector * scale, frequency, 1.0 - clamp(anisotropy, 0.0, 1.0),
                                normalize(direction));
    return blenderOutputs(s, BLENDER_GABOR_SIGMA3);
}

#endif
