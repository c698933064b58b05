// After a user shader run by `gabor preview --shader`: the helpers of user_prelude.glsl.

// the noise panel's parameters: with band limits and the tileable grid where set (as
// render.frag's sceneParams)
GaborParams gaborUniformParams() {
    GaborParams g = gaborParams(u_K, u_a, u_F0, u_omega0, u_impulses, u_mode, u_offset);
    return gaborPeriodic(gaborBandLimits(g, u_F0min, u_F0max, u_omegaMin, u_omegaMax),
                         u_period, u_cellSize);
}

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
