// Wood from Gabor noise, glslViewer style (declares its own uniforms, writes its own output):
// `gabor preview --shader examples/wood.frag`. The noise is magnified, far more along y than
// along x, so its contour bands become long growth rings; a second, finer look-up adds the
// fibres. Click or drag on the panel to darken the wood around that point (u_mouse, pixels
// of the panel, where the button last went down or moved). The noise follows the window's
// sliders, pan and zoom.
#version 330 core
#include "gabor.glsl"

uniform vec2 u_resolution;
uniform vec2 u_mouse;
out vec4 colour;

const vec3 EARLYWOOD = vec3(0.83, 0.62, 0.39);
const vec3 LATEWOOD = vec3(0.50, 0.29, 0.15);
const vec2 GRAIN = vec2(0.2, 0.025);  // magnification 5× across, 40× along the grain

// the noise / sigma magnified about the panel centre by 1 / scale
float stretched(vec2 fragCoord, vec2 scale) {
    vec2 centre = 0.5 * u_resolution;
    return gaborNormalizedAt(centre + (fragCoord - centre) * scale);
}

void main() {
    vec2 p = gl_FragCoord.xy;
    float ring = fract(1.2 * stretched(p, GRAIN));          // one ring per 0.8 sigma
    float late = smoothstep(0.6, 0.92, ring) * (1.0 - smoothstep(0.92, 1.0, ring));
    float fibre = 0.07 * stretched(p, vec2(1.0, 0.1));
    vec3 wood = mix(EARLYWOOD, LATEWOOD, late) * (1.0 + fibre);
    float near = exp(-dot(p - u_mouse, p - u_mouse) / (0.01 * dot(u_resolution, u_resolution)));
    colour = vec4(wood * (1.0 - 0.3 * near * step(1.0, u_mouse.x)), 1.0);
}
