#version 330 core
// The arithmetic floor of Gabor noise on a renderer (gabor bench): per pixel exactly the
// expected number of in-radius kernel evaluations, pi * impulses (lambda * pi r^2), each an
// exp2, a cos and the multiply-adds of gaborKernelCell, on values the compiler cannot fold.
// No generator, no loop over cells, no truncation test. Isotropic noise adds the sin and
// cos of each kernel's own orientation. Same uniforms as render.frag.
#include "gabor.glsl"

#include "previewer_uniforms.glsl"
out vec4 fragColor;

void main() {
    GaborParams g = gaborParams(u_K, u_a, u_F0, u_omega0, u_impulses, u_mode, u_offset);
    int evaluations = int(round(GABOR_PI * u_impulses));
    vec2 d = fract((gl_FragCoord.xy + u_pixelOrigin) * 0.0371) - 0.5;  // varies per pixel
    float w = 0.5, omega = d.x, sum = 0.0;
    for (int k = 0; k < evaluations; k++) {
        d = fract(d + vec2(0.6180339, 0.4142135)) - 0.5;   // the next impulse's offset
        float d2 = dot(d, d);
        sum += w * gaborKernelCell(d, d2, gaborDirection(omega, g), g);
        omega += 0.7548776;
        w = -w;
    }
    fragColor = vec4(sum, 0.0, 0.0, 1.0);
}
