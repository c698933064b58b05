// Marble from Gabor noise, Shadertoy style: `gabor preview --shader examples/marble.frag`.
// Veins run where a sine of the noise crosses zero; anisotropic noise (try the presets
// report-aniso-1 or paper with a low F0) stretches them along one direction, the isotropic
// mode curls them. The noise follows the window's sliders, pan and zoom.
//
// Anti-aliased: the noise is averaged over the pixel (gaborFilteredNormalizedAt), and so is
// the vein transfer: the pixel's colour is the transfer's expectation over the variance the
// filter took away, n = n_f + e, e ~ N(0, 1 - sigma_f^2/sigma^2). The transfer repeats every
// pi/1.6 in n, so 24 midpoints over at most one period, weighted by the wrapped Gaussian,
// give it to ~1e-3. Filtering n alone would turn zoomed-out marble uniformly vein-dark (the
// transfer of the mean 0 is a vein). MARBLE_ALIASED 1 shows the point-sampled original.
#include "gabor.glsl"

#ifndef MARBLE_ALIASED
#define MARBLE_ALIASED 0
#endif

const vec3 VEIN = vec3(0.20, 0.19, 0.24);
const vec3 CLOUD = vec3(0.78, 0.74, 0.70);
const vec3 STONE = vec3(0.95, 0.94, 0.91);

// the marble's colour at a unit-variance noise value
vec3 marble(float n) {
    float vein = abs(sin(1.6 * n));                   // 0 on the veins
    vec3 colour = mix(VEIN, CLOUD, smoothstep(0.0, 0.35, vein));
    return mix(colour, STONE, smoothstep(0.5, 1.0, vein));
}

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
#if MARBLE_ALIASED
    fragColor = vec4(marble(gaborNormalizedAt(fragCoord)), 1.0);
#else
    float n = gaborFilteredNormalizedAt(fragCoord);   // the pixel's mean of N / sigma
    float spread = max(sqrt(max(1.0 - gaborFilteredShare(), 0.0)), 1e-4);  // what it lost
    const float PERIOD = 3.14159265 / 1.6;
    float span = min(8.0 * spread, PERIOD);
    vec3 colour = vec3(0.0);
    float total = 0.0;
    for (int j = 0; j < 24; j++) {
        float t = ((float(j) + 0.5) / 24.0 - 0.5) * span;
        float weight = 0.0;
        for (int m = -3; m <= 3; m++) {
            float z = (t + float(m) * PERIOD) / spread;
            weight += exp(-0.5 * z * z);
        }
        colour += weight * marble(n + t);
        total += weight;
    }
    colour /= total;
    fragColor = vec4(colour, 1.0);
#endif
}
