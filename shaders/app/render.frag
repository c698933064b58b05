#version 330 core
// The previewer's offscreen program: one view of docs/spec.md §4 per draw, raw values in .r.

// the uniforms, generated from the table in viewer/gl/uniforms.py (docs/uniforms.md); first,
// so that the snippet reads the spectrum table u_table (GABOR_TABLE_SIZE: set by the renderer)
#include "previewer_uniforms.glsl"
#define GABOR_TABLE u_table
#define GABOR_WINDOW_SPECTRUM u_windowSpectrum  // GABOR_WINDOW_SPECTRUM_SIZE: the renderer
#include "gabor.glsl"

// RENDER_VIEW (set by the renderer, which reads these codes: viewer/gl/codes.py) compiles one
// view in: SIMD renderers such as llvmpipe would otherwise pay for the straight-line parts of
// every view in every pixel.
#define VIEW_NOISE 0
#define VIEW_KERNEL 1
#define VIEW_KERNEL_SPECTRUM 2
#define VIEW_NOISE_SPECTRUM 3
#define VIEW_NOISE_QUADS 4
#define VIEW_NOISE_FILTERED 5
#define VIEW_PLANE 6
#define VIEW_TABLE 7  // the fast path's own programs (viewer/gl/fastpath.py), not this one
#define VIEW_NOISE_FILTERED_QUADS 8
#ifndef RENDER_VIEW
#define RENDER_VIEW VIEW_NOISE
#endif
#ifndef RENDER_FILTER
#define RENDER_FILTER 0  // 1: the spectral views times the pixel filter's transfer
#endif
#ifndef RENDER_COMPLEX
#define RENDER_COMPLEX 0  // 1: the noise views write the complex sum S = (Re, Im) to .rg
#endif
#if RENDER_COMPLEX
#define RENDER_SUM vec2
#define RENDER_NOISE(q, cell, g) gaborComplex(q, cell, g)
#define RENDER_FOOTPRINT(q, cell, S, g) gaborComplexFootprint(q, cell, S, g)
#else
#define RENDER_SUM float
#define RENDER_NOISE(q, cell, g) gaborNoise(q, cell, g)
#define RENDER_FOOTPRINT(q, cell, S, g) gaborNoiseFootprint(q, cell, S, g)
#endif
#ifndef RENDER_DIM
#define RENDER_DIM 2  // 3: solid noise, the views show the slice z = const (docs/spec.md §12)
#endif
#if RENDER_DIM == 3
#include "render3.glsl"
#endif

layout(location = 0) out vec4 fragColor;
#define RENDER_QUADS (RENDER_VIEW == VIEW_NOISE_QUADS || RENDER_VIEW == VIEW_NOISE_FILTERED_QUADS)
#if RENDER_QUADS && RENDER_COMPLEX
layout(location = 1) out vec4 fragImag;  // the quads' complex sum: Im of the four pixels
#endif

#include "scene_params.glsl"

#if RENDER_VIEW == VIEW_PLANE
// the plane view (viewer/core/surface/plane.py): the pixel's ray d = forward + (u right + v up) / f
// meets z = 0 at -h d.xy / d.z from the centre; J = d(offset)/d(pixel) analytically
RENDER_SUM planeNoise(vec2 pixel, GaborParams g) {
    vec3 d = u_planeForward + (pixel.x * u_planeRight + pixel.y * u_planeUp) / u_planeFocal;
    if (d.z >= -1e-3) return RENDER_SUM(0.0);        // the sky: the mean
    vec2 offset = -u_cameraHeight * d.xy / d.z;
    vec2 q = u_frac + offset / g.cell;
#if RENDER_FILTER
    mat2 J = mat2(-u_cameraHeight * u_planeRight.xy / (u_planeFocal * d.z),
                  -u_cameraHeight * (u_planeUp.xy * d.z - d.xy * u_planeUp.z)
                      / (u_planeFocal * d.z * d.z));
    return RENDER_FOOTPRINT(q, u_cell, gaborFootprint(J, u_filterWidth), g);
#else
    return RENDER_NOISE(q, u_cell, g);
#endif
}
#endif

#if RENDER_QUADS
// the noise (filtered: under the footprint u_footprint), 2x2 pixels per fragment: the quad's
// top-left pixel is at 2 floor(gl_FragCoord.xy) + u_pixelOrigin from the view centre (y up),
// its second row one pixel below; .rgba = top-left, top-right, bottom-left, bottom-right
// (RENDER_COMPLEX: Re in fragColor, Im in fragImag)
#if RENDER_VIEW == VIEW_NOISE_FILTERED_QUADS
#define RENDER_QUAD(q, s, g) gaborFootprintSum4(q, s, u_cell, u_footprint, g, RENDER_COMPLEX == 1)
#else
#define RENDER_QUAD(q, s, g) gaborNoiseSum4(q, s, u_cell, g, RENDER_COMPLEX == 1)
#endif
void main() {
    vec2 pixel = 2.0 * floor(gl_FragCoord.xy) + u_pixelOrigin;
    vec2 step = vec2(u_cellStep.x, -u_cellStep.y);
#if RENDER_DIM == 3 && RENDER_VIEW == VIEW_NOISE_QUADS
    fragColor = gaborNoise3Quad(vec3(u_frac + pixel * u_cellStep, u_fracZ), step,
                                ivec3(u_cell, u_cellZ), gaborUniformParams3());
#else
    mat2x4 sum = RENDER_QUAD(u_frac + pixel * u_cellStep, step, gaborUniformParams());
    fragColor = sum[0];
#if RENDER_COMPLEX
    fragImag = sum[1];
#endif
#endif
}
#else
void main() {
    vec2 pixel = floor(gl_FragCoord.xy) + u_pixelOrigin;  // offset from the view centre, exact
    vec2 f = (floor(gl_FragCoord.xy) + u_freqOrigin) * u_freqPerPixel;  // docs/spec.md §1 grid
    GaborParams g = gaborUniformParams();
#if RENDER_DIM == 3
    float value = solidView(pixel, f);
#elif RENDER_VIEW == VIEW_KERNEL
    float value = gaborKernel(pixel * u_pxPerPixel, u_K, u_a, u_F0, u_omega0);
#if GABOR_KERNEL_WINDOW == 1  // the kernel the sums add: through the window, 0 from r on
    vec2 x = pixel * u_pxPerPixel / u_radius;
    value *= gaborKernelWindow(dot(x, x));
#endif
#elif RENDER_VIEW == VIEW_KERNEL_SPECTRUM
    float value = gaborKernelSpectrum(f, u_K, u_a, u_F0, u_omega0);
#elif RENDER_VIEW == VIEW_NOISE_SPECTRUM
    float value = gaborNoiseSpectrum(f, u_cell, u_window, g);
#elif RENDER_VIEW == VIEW_PLANE
    RENDER_SUM value = planeNoise(pixel, g);
#elif RENDER_VIEW == VIEW_NOISE_FILTERED
    RENDER_SUM value = RENDER_FOOTPRINT(u_frac + pixel * u_cellStep, u_cell, u_footprint, g);
#else
    RENDER_SUM value = RENDER_NOISE(u_frac + pixel * u_cellStep, u_cell, g);
#endif
#if RENDER_FILTER && (RENDER_VIEW == VIEW_KERNEL_SPECTRUM || RENDER_VIEW == VIEW_NOISE_SPECTRUM)
    // |H(f)|^2 = exp(-4 pi^2 f^T S f) for the power spectrum, H for the kernel's G
    float power = RENDER_VIEW == VIEW_NOISE_SPECTRUM ? 1.0 : 0.5;
    value *= exp(-4.0 * GABOR_PI * GABOR_PI * dot(f, u_footprint * f) * power);
#endif
#if RENDER_COMPLEX
    fragColor = vec4(value, 0.0, 1.0);                // (Re, Im)
#elif defined(GABOR_COUNT_KERNELS)
    fragColor = vec4(value, gaborKernelCount, 0.0, 1.0);  // gabor bench: kernels summed
#else
    fragColor = vec4(value, 0.0, 0.0, 1.0);
#endif
}
#endif
