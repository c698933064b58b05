// Gabor noise on a CanvasItem (ColorRect, Sprite2D, TextureRect), Godot 4 (checked: 4.6).
// Needs res://gabor.gdshaderinc: shaders/lib/gabor.glsl with its parts inlined (docs/snippet.md,
// Godot):
//   python -m viewer.gl.shaders gabor.glsl > gabor.gdshaderinc
shader_type canvas_item;

#define GABOR_QUADS 0  // Godot's shading language has no mat2x4: leave the quad sums out
#include "res://gabor.gdshaderinc"

uniform float K : hint_range(0.01, 10.0) = 1.0;          // envelope magnitude
uniform float a : hint_range(0.001, 1.0) = 0.05;          // envelope width, 1/px
uniform float F0 : hint_range(0.0, 1.0) = 0.0625;         // carrier frequency, cycles/px
uniform float omega0 : hint_range(-3.1416, 3.1416) = 0.7853982;  // orientation, rad
uniform float impulses : hint_range(1.0, 256.0) = 64.0;   // mean impulses per cell
uniform int mode : hint_enum("anisotropic", "isotropic") = 0;
uniform int seed = 0;                         // global seed offset (taken as uint)
uniform vec2 size_px = vec2(512.0, 512.0);    // noise px across the rect
uniform ivec2 center_cell = ivec2(0, 0);      // view centre: integer cell (mod 65536) and
uniform vec2 center_frac = vec2(0.0, 0.0);    // fraction, split in float64 by the script

void fragment() {
    GaborParams g = gaborParams(K, a, F0, omega0, impulses, mode, uint(seed));
    vec2 pixel = (UV - 0.5) * size_px * vec2(1.0, -1.0);  // 2-D UV has y down: flip to y up
    float N = gaborNoise(center_frac + pixel / g.radius, center_cell, g);
    float v = clamp(0.5 + 0.5 * N / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);
    COLOR = vec4(vec3(v), 1.0);
}
