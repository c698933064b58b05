#version 330 core
// The mesh view's noise pass (docs/spec.md §13): the surface noise of each G-buffer pixel,
// raw value in .r (0 where no mesh is), coverage in .g. MESH_FILTER 1 filters with the pixel's footprint.
#include "previewer_uniforms.glsl"
#include "gabor.glsl"
#include "gabor_surface.glsl"
#ifndef MESH_FILTER
#define MESH_FILTER 0
#endif
uniform sampler2D u_gPosition;
uniform sampler2D u_gNormal;
uniform sampler2D u_gDx;
uniform sampler2D u_gDy;
uniform int u_surfaceKind;   // GABOR_SURFACE or GABOR_SOLID (u_direction: the table's, set from the mesh scene)
uniform float u_surfaceFade; // --surface-fade (GABOR_SURFACE only; 0: none)
out vec4 fragColor;
void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec4 position = texelFetch(u_gPosition, pixel, 0);
    if (position.w < 0.5) { fragColor = vec4(0.0); return; }
    vec3 n = texelFetch(u_gNormal, pixel, 0).xyz;
    GaborParams g = gaborParams(u_K, u_a, u_F0, u_omega0, u_impulses, u_mode, u_offset);
#if MESH_FILTER
    mat2 S = gaborSurfaceFootprint(n, texelFetch(u_gDx, pixel, 0).xyz,
                                   texelFetch(u_gDy, pixel, 0).xyz, u_filterWidth);
#else
    mat2 S = mat2(0.0);
#endif
    Gabor3Params g3 = gabor3Params(u_K, u_a, u_F0, u_direction, u_impulses, u_mode, u_offset);
    fragColor = vec4(gaborSurfaceNoiseFaded(position.xyz, n, S, u_surfaceKind, u_surfaceFade, g, g3),
                     1.0, 0.0, 1.0);
}
