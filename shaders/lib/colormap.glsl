/*
contributors: gabor-viewer authors
description: |
    Piecewise-linear colour map through up to COLORMAP_STOPS_MAX stops (value, colour):
    below the first stop its colour, from the last stop on the last colour, in between the
    segment k with value_k <= v < value_{k+1}, c_k + (c_{k+1} - c_k) t. Equal values make
    a hard edge. Interpolate in linear light: decode sRGB stop colours once with
    colormapToLinear, look up, and encode the result with colormapToSrgb for display.
    The numpy twin is viewer/core/image/colormap.py (apply).
use:
    - <vec3> colormapToLinear(<vec3> srgb)  sRGB's decoding (IEC 61966-2-1)
    - <vec3> colormapToSrgb(<vec3> linear)  sRGB's encoding, its inverse
    - <vec3> colormapStops(<float> v, <float[]> values, <vec3[]> colors, <int> count)
          values non-decreasing, 2 <= count <= COLORMAP_STOPS_MAX
    - <vec3> colormapBlurred(<float> v, <float[]> values, <vec3[]> colors, <int> count,
          <float> width)
          E[map(v + e)], e ~ N(0, width^2), width > 0: the map blurred in closed form (each
          segment's ramp x Phi(x/w) + w phi(x/w), each hard edge's jump Phi(x/w)); filtered
          noise looked up with the variance its pixel lost (numpy: apply_blurred)
options:
    - COLORMAP_STOPS_MAX: size of the stop arrays (default 32)
examples:
    - vec3 rgb = colormapToSrgb(colormapStops(v, values, linearColors, count));
license: MIT
*/

#ifndef FNC_COLORMAP
#define FNC_COLORMAP

#ifndef COLORMAP_STOPS_MAX
#define COLORMAP_STOPS_MAX 32
#endif

vec3 colormapToLinear(vec3 c) {
    vec3 high = pow((max(c, vec3(0.04045)) + 0.055) / 1.055, vec3(2.4));
    return mix(c / 12.92, high, greaterThan(c, vec3(0.04045)));
}

vec3 colormapToSrgb(vec3 x) {
    vec3 high = 1.055 * pow(max(x, vec3(0.0031308)), vec3(1.0 / 2.4)) - 0.055;
    return mix(12.92 * x, high, greaterThan(x, vec3(0.0031308)));
}

vec3 colormapStops(float v, float values[COLORMAP_STOPS_MAX], vec3 colors[COLORMAP_STOPS_MAX],
                   int count) {
    if (v >= values[count - 1]) return colors[count - 1];
    if (v < values[0]) return colors[0];
    int low = 0;
    for (int k = 1; k < count - 1; k++)
        if (v >= values[k]) low = k;
    float t = (v - values[low]) / (values[low + 1] - values[low]);
    return colors[low] + (colors[low + 1] - colors[low]) * t;
}

// Phi(x), Abramowitz & Stegun 7.1.26 (absolute error < 1e-7)
float colormapNormalCdf(float x) {
    float z = abs(x) * 0.7071067811865476;
    float t = 1.0 / (1.0 + 0.3275911 * z);
    float erfc = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027
               + t * 1.061405429)))) * exp(-z * z);
    return x >= 0.0 ? 1.0 - 0.5 * erfc : 0.5 * erfc;
}

// E[relu(x + e)], e ~ N(0, w^2)
float colormapRamp(float x, float w) {
    return x * colormapNormalCdf(x / w) + w * exp(-0.5 * (x / w) * (x / w)) * 0.3989422804014327;
}

vec3 colormapBlurred(float v, float values[COLORMAP_STOPS_MAX], vec3 colors[COLORMAP_STOPS_MAX],
                     int count, float width) {
    vec3 out_ = colors[0];
    for (int k = 0; k < count - 1; k++) {
        float a = values[k], b = values[k + 1];
        vec3 jump = colors[k + 1] - colors[k];
        if (b > a) out_ += jump / (b - a) * (colormapRamp(v - a, width) - colormapRamp(v - b, width));
        else out_ += jump * colormapNormalCdf((v - a) / width);
    }
    return out_;
}

#endif
