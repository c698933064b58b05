#version 330 core
// The offscreen program of --generator blender (docs/spec.md §11): Blender's Gabor Texture
// node at each pixel's Vector, .rgb = (Value, Phase, Intensity).
#include "blender_gabor.glsl"

#ifndef BLENDER_DIM
#define BLENDER_DIM 2  // set by viewer/gl/blendergl.py: 2 or 3 (the node's gabor_type)
#endif

uniform vec2 u_center;       // the view centre: Blender's Vector x, y
uniform float u_zoom;        // output px per unit of Vector
uniform vec2 u_pixelOrigin;  // the tile's bottom-left pixel centre minus the image centre, px
uniform float u_z;           // the 3-D node's slice: Vector z
uniform float u_scale, u_frequency, u_anisotropy, u_orientation;
uniform vec3 u_direction;

out vec4 fragColor;

void main() {
    vec2 pixel = floor(gl_FragCoord.xy) + u_pixelOrigin;  // offset from the view centre, exact
    vec3 vector = vec3(u_center + pixel / u_zoom, u_z);
#if BLENDER_DIM == 3
    fragColor = vec4(blenderGabor(vector, u_scale, u_frequency, u_anisotropy, u_direction), 1.0);
#else
    fragColor = vec4(blenderGabor(vector, u_scale, u_frequency, u_anisotropy, u_orientation), 1.0);
#endif
}
