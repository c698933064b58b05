#version 330 core
// The previewer's offscreen program: one view of SPEC §4 per draw, raw values in .r.
#include "gabor.glsl"

#define VIEW_NOISE 0
#define VIEW_KERNEL 1
#define VIEW_KERNEL_SPECTRUM 2
#define VIEW_NOISE_SPECTRUM 3

uniform float u_K, u_a, u_F0, u_omega0, u_impulses;
uniform int u_mode;
uniform uint u_offset;
uniform int u_view;
uniform ivec2 u_cell;            // anchor cell of the view centre (mod 2^16)
uniform vec2 u_frac;             // view centre minus anchor cell, cell units
uniform float u_cellsPerPixel;   // 1 / (zoom * radius)
uniform float u_pxPerPixel;      // 1 / zoom
uniform vec2 u_pixelOrigin;      // tile corner minus image centre, output pixels, y up
uniform vec2 u_freqOrigin;       // tile corner minus the DC pixel, whole pixels, y up
uniform vec2 u_freqPerPixel;     // 2 fmax / (W, H), cycles/px per pixel
uniform int u_window;            // spectral sums over (2M+1)^2 cells
uniform float u_F0min, u_F0max, u_omegaMin, u_omegaMax;  // band-limited ranges
uniform ivec2 u_period;          // tileable: period in cells; (0, 0) otherwise
uniform vec2 u_cellSize;         // tileable: cell size, px
uniform vec2 u_cellStep;         // cells per output pixel in x and y (1 / (zoom * cell size))

out vec4 fragColor;

void main() {
    vec2 pixel = gl_FragCoord.xy + u_pixelOrigin;  // offset from the view centre, exact
    GaborParams g = gaborParams(u_K, u_a, u_F0, u_omega0, u_impulses, u_mode, u_offset);
    g = gaborPeriodic(gaborBandLimits(g, u_F0min, u_F0max, u_omegaMin, u_omegaMax), u_period,
                      u_cellSize);
    vec2 f = (floor(gl_FragCoord.xy) + u_freqOrigin) * u_freqPerPixel;  // SPEC §1 grid
    float value;
    if (u_view == VIEW_KERNEL) value = gaborKernel(pixel * u_pxPerPixel, u_K, u_a, u_F0, u_omega0);
    else if (u_view == VIEW_KERNEL_SPECTRUM) value = gaborKernelSpectrum(f, u_K, u_a, u_F0, u_omega0);
    else if (u_view == VIEW_NOISE_SPECTRUM) value = gaborNoiseSpectrum(f, u_cell, u_window, g);
    else value = gaborNoise(u_frac + pixel * u_cellStep, u_cell, g);
#ifdef GABOR_COUNT_KERNELS
    fragColor = vec4(value, gaborKernelCount, 0.0, 1.0);  // gabor bench: kernels summed
#else
    fragColor = vec4(value, 0.0, 0.0, 1.0);
#endif
}
