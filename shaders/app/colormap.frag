#version 330 core
// The previewer's colour-map pass: display values (R32F, one texel per pixel) to RGB.
#include "colormap.glsl"

uniform sampler2D u_values;
uniform float u_stopValues[COLORMAP_STOPS_MAX];
uniform vec3 u_stopColors[COLORMAP_STOPS_MAX];
uniform int u_stopCount;
uniform float u_blur;  // > 0: the map blurred by the variance filtered noise lost (display units)

out vec4 fragColor;

void main() {
    float v = texelFetch(u_values, ivec2(gl_FragCoord.xy), 0).r;
    if (u_blur > 0.0)
        fragColor = vec4(colormapBlurred(v, u_stopValues, u_stopColors, u_stopCount, u_blur), 1.0);
    else
        fragColor = vec4(colormapStops(v, u_stopValues, u_stopColors, u_stopCount), 1.0);
}
