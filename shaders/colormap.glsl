/*
contributors: gabor-viewer authors
description: |
    Piecewise-linear colour map through up to COLORMAP_STOPS_MAX stops (value, colour):
    below the first stop its colour, from the last stop on the last colour, in between the
    segment k with value_k <= v < value_{k+1}, c_k + (c_{k+1} - c_k) t. Equal values make
    a hard edge. The numpy twin is viewer/core/colormap.py (apply).
use:
    - <vec3> colormapStops(<float> v, <float[]> values, <vec3[]> colors, <int> count)
          values non-decreasing, 2 <= count <= COLORMAP_STOPS_MAX
options:
    - COLORMAP_STOPS_MAX: size of the stop arrays (default 32)
license: MIT
*/

#ifndef FNC_COLORMAPSTOPS
#define FNC_COLORMAPSTOPS

#ifndef COLORMAP_STOPS_MAX
#define COLORMAP_STOPS_MAX 32
#endif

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

#endif
