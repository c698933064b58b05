// Before a user shader run by `gabor preview --shader FILE.frag`. The previewer declares its
// uniforms first — Shadertoy's, glslViewer's and the window's Gabor parameters and view, as
// listed in docs/uniforms.md (generated from the table in viewer/gl/uniforms.py) — each unless
// the shader declares it itself. The helpers are defined after the shader
// (user_helpers.glsl), where every uniform is declared.
#include "gabor.glsl"

// the Gabor parameters set by the window's sliders
GaborParams gaborUniformParams();
// the noise N at a fragment coordinate (pixels, origin bottom left), following the window's
// pan and zoom exactly as the noise panel does (cell-local, exact at any distance)
float gaborNoiseAt(vec2 fragCoord);
// N / sigma: unit standard deviation (sigma from the closed form)
float gaborNormalizedAt(vec2 fragCoord);
// the previewer's grey level v = clamp(0.5 + 0.5 N / (3 sigma), 0, 1)
float gaborValueAt(vec2 fragCoord);
// anti-aliased: the same, averaged over the view's Gaussian pixel (docs/spec.md §2)
float gaborFilteredAt(vec2 fragCoord);
float gaborFilteredNormalizedAt(vec2 fragCoord);  // over the unfiltered sigma
float gaborFilteredValueAt(vec2 fragCoord);
// sigma_f^2 / sigma^2 of the view's pixel filter: 1 - this is the variance the pixel lost
float gaborFilteredShare();
