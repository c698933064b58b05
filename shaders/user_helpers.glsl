// After a user shader run by `gabor preview --shader`: the helpers of user_prelude.glsl.

GaborParams gaborUniformParams() {
    return gaborParams(u_K, u_a, u_F0, u_omega0, u_impulses, u_mode, u_offset);
}

float gaborNoiseAt(vec2 fragCoord) {
    vec2 pixel = fragCoord - 0.5 * u_resolution;  // offset from the view centre, y up
    return gaborNoise(u_frac + pixel * u_cellsPerPixel, u_cell, gaborUniformParams());
}

float gaborNormalizedAt(vec2 fragCoord) {
    return gaborNoiseAt(fragCoord) / u_sigma;
}

float gaborValueAt(vec2 fragCoord) {
    return clamp(0.5 + gaborNormalizedAt(fragCoord) / 6.0, 0.0, 1.0);
}
