// The previewer's solid-noise views (RENDER_DIM 3, docs/spec.md §12), included by render.frag
// after the uniforms and gabor.glsl: the slice z = const through every 2-D view. The numpy
// twin is viewer/core/solid/views.py.
#include "gabor3.glsl"

// the 3-D parameters of the sliders: the direction, band limits with the elevations
Gabor3Params gaborUniformParams3() {
    Gabor3Params g = gabor3Params(u_K, u_a, u_F0, u_direction, u_impulses, u_mode, u_offset);
    return gabor3BandLimits(g, u_F0min, u_F0max, u_omegaMin, u_omegaMax, u_elevation.x,
                            u_elevation.y);
}

// one view's raw value at the pixel's offset from the view centre (output px, y up) and at
// frequency f (cycles/px)
float solidView(vec2 pixel, vec2 f) {
    Gabor3Params g = gaborUniformParams3();
#if RENDER_VIEW == VIEW_KERNEL
    return gabor3KernelSlice(pixel * u_pxPerPixel, 0.0, u_carrier3, g);
#elif RENDER_VIEW == VIEW_KERNEL_SPECTRUM
    return gaborKernelSpectrum(f, u_K, u_a, u_carrier3.xy);
#elif RENDER_VIEW == VIEW_NOISE_SPECTRUM
    return gaborNoiseSpectrum3(f, ivec3(u_cell, u_cellZ), u_fracZ, u_window, g);
#elif RENDER_FILTER
    return gaborNoise3Footprint(vec3(u_frac + pixel * u_cellStep, u_fracZ),
                                ivec3(u_cell, u_cellZ), u_footprint, g);
#else
    return gaborNoise3(vec3(u_frac + pixel * u_cellStep, u_fracZ), ivec3(u_cell, u_cellZ), g);
#endif
}
