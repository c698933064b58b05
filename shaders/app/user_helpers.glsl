// After a user shader run by `gabor preview --shader`: the helpers of user_prelude.glsl.

// gaborUniformParams: the noise panel's parameters, as render.frag's
#include "scene_params.glsl"

float gaborNoiseAt(vec2 fragCoord) {
    vec2 pixel = fragCoord - 0.5 * u_resolution;  // offset from the view centre, y up
    return gaborNoise(u_frac + pixel * u_cellStep, u_cell, gaborUniformParams());
}

float gaborNormalizedAt(vec2 fragCoord) {
    return gaborNoiseAt(fragCoord) / u_sigma;
}

float gaborValueAt(vec2 fragCoord) {
    return clamp(0.5 + gaborNormalizedAt(fragCoord) / 6.0, 0.0, 1.0);
}

// the noise averaged over the view's Gaussian pixel (s = u_filterWidth output px, the
// footprint J = mat2(u_pxPerPixel) of the noise panel), whatever the window's filter box
float gaborFilteredAt(vec2 fragCoord) {
    vec2 pixel = fragCoord - 0.5 * u_resolution;
    return gaborNoiseFiltered(u_frac + pixel * u_cellsPerPixel, u_cell, mat2(u_pxPerPixel),
                              u_filterWidth, gaborUniformParams());
}

float gaborFilteredNormalizedAt(vec2 fragCoord) {
    return gaborFilteredAt(fragCoord) / u_sigma;
}

float gaborFilteredValueAt(vec2 fragCoord) {
    return clamp(0.5 + gaborFilteredNormalizedAt(fragCoord) / 6.0, 0.0, 1.0);
}

// the share of the variance the view's pixel filter keeps, sigma_f^2 / sigma^2
float gaborFilteredShare() {
    GaborParams g = gaborUniformParams();
    return gaborVarianceFiltered(mat2(u_pxPerPixel), u_filterWidth, g) / gaborVariance(g);
}
