// The scene's GaborParams from the previewer's uniforms (previewer_uniforms.glsl, included
// first): the sliders' parameters with band limits and the tileable grid where set. The one
// definition, shared by render.frag, the fast path's programs (table_build.comp,
// table_noise.frag) and user shaders (user_helpers.glsl; declared in user_prelude.glsl).
GaborParams gaborUniformParams() {
    GaborParams g = gaborParams(u_K, u_a, u_F0, u_omega0, u_impulses, u_mode, u_offset);
    return gaborPeriodic(gaborBandLimits(g, u_F0min, u_F0max, u_omegaMin, u_omegaMax),
                         u_period, u_cellSize);
}
