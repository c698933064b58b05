#version 330 core
// The previewer's offscreen program: one view of SPEC §4 per draw, raw values in .r.
#include "gabor.glsl"

#define VIEW_NOISE 0
#define VIEW_KERNEL 1

uniform float u_K, u_a, u_F0, u_omega0, u_impulses, u_radius;
uniform int u_mode;
uniform uint u_offset;
uniform int u_view;
uniform ivec2 u_cell;            // anchor cell of the view centre (mod 2^16)
uniform vec2 u_frac;             // view centre minus anchor cell, cell units
uniform float u_cellsPerPixel;   // 1 / (zoom * radius)
uniform float u_pxPerPixel;      // 1 / zoom
uniform vec2 u_pixelOrigin;      // tile corner minus image centre, output pixels, y up

out vec4 fragColor;

void main() {
    vec2 pixel = gl_FragCoord.xy + u_pixelOrigin;  // offset from the view centre, exact
    GaborParams g = GaborParams(u_K, u_a, u_F0, u_omega0, u_impulses, u_mode, u_offset, u_radius);
    float value = u_view == VIEW_KERNEL
        ? gaborKernel(pixel * u_pxPerPixel, u_K, u_a, u_F0, u_omega0)
        : gaborNoise(u_frac + pixel * u_cellsPerPixel, u_cell, g);
    fragColor = vec4(value, 0.0, 0.0, 1.0);
}
