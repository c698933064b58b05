// Marble from Gabor noise, Shadertoy style: `gabor preview --shader examples/marble.frag`.
// Veins run where a sine of the noise crosses zero; anisotropic noise (try the presets
// report-aniso-1 or paper with a low F0) stretches them along one direction, the isotropic
// mode curls them. The noise follows the window's sliders, pan and zoom.
#include "gabor.glsl"

const vec3 VEIN = vec3(0.20, 0.19, 0.24);
const vec3 CLOUD = vec3(0.78, 0.74, 0.70);
const vec3 STONE = vec3(0.95, 0.94, 0.91);

void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    float n = gaborNormalizedAt(fragCoord);           // noise / sigma: about N(0, 1)
    float vein = abs(sin(1.6 * n));                   // 0 on the veins
    vec3 colour = mix(VEIN, CLOUD, smoothstep(0.0, 0.35, vein));
    colour = mix(colour, STONE, smoothstep(0.5, 1.0, vein));
    fragColor = vec4(colour, 1.0);
}
