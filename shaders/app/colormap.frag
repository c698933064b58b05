#version 330 core
// The previewer's colour-map pass: display values (R32F, one texel per pixel) to RGB.
#include "colormap.glsl"
#define COLORMAP_WIDTH_MIN 1e-6  // colormap.WIDTH_MIN

uniform sampler2D u_values;
uniform sampler2D u_blurs;  // u_blurMap 1: each pixel's own blur (R32F; 0: the plain lookup)
uniform float u_stopValues[COLORMAP_STOPS_MAX];
uniform vec3 u_stopColors[COLORMAP_STOPS_MAX];
uniform int u_stopCount;
uniform int u_linearLight;  // 1: sRGB stops interpolated in linear light (every map but grey)
uniform float u_blur;  // > 0: the map blurred by the variance filtered noise lost (display units)
uniform int u_blurMap;

out vec4 fragColor;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    float v = texelFetch(u_values, pixel, 0).r;
    float blur = u_blurMap == 1 ? texelFetch(u_blurs, pixel, 0).r : u_blur;
    if (u_blurMap == 1 && blur > 0.0) blur = max(blur, COLORMAP_WIDTH_MIN);
    vec3 colors[COLORMAP_STOPS_MAX] = u_stopColors;
    if (u_linearLight == 1)
        for (int k = 0; k < u_stopCount; k++) colors[k] = colormapToLinear(colors[k]);
    vec3 mixed = blur > 0.0 ? colormapBlurred(v, u_stopValues, colors, u_stopCount, blur)
                            : colormapStops(v, u_stopValues, colors, u_stopCount);
    fragColor = vec4(u_linearLight == 1 ? colormapToSrgb(mixed) : mixed, 1.0);
}
