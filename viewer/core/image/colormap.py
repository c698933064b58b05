"""Colour maps: display values in [0, 1] to RGB (numpy; the GL pass is viewer/colorpass.py).

A colour map is a list of stops (value, colour), linearly interpolated in the stored (sRGB)
components, as gradient editors do: below the first stop its colour, from the last stop on
the last colour. The named perceptually uniform maps are matplotlib's published viridis,
magma, inferno, plasma and cividis tables (256 entries each), reduced to the 32 stops of
their 256 that interpolate the full table best (chosen greedily, largest error first; max
error < 0.65/255 per channel). ``grey`` is the identity, written as one grey channel.
shaders/lib/colormap.glsl computes the same interpolation in float32.
"""

from __future__ import annotations

import numpy as np

from ..model.checks import ParamError, choice, in_range, quoted
from ..model.settings import COLORMAPS  # noqa: F401  (the valid names: the settings table's)

ALIASES = {"gray": "grey"}  # other spellings of a name
GRADIENT_STOPS_MAX = 32  # a colour map has 2 … 32 stops (the shader's uniform arrays)
WIDTH_MIN = 1e-6  # a per-value blur below this is computed at this (0: the plain lookup)

LUTS = {
    "grey": ((0.0, "#000000"), (1.0, "#ffffff")),
    "viridis": (
        (0.0000, "#440154"), (0.0157, "#46075a"), (0.0314, "#470d60"), (0.0588, "#481769"),
        (0.0863, "#482071"), (0.1137, "#482979"), (0.1373, "#46307e"), (0.1647, "#443983"),
        (0.1922, "#424186"), (0.2235, "#3e4a89"), (0.2824, "#375b8d"), (0.3569, "#2e6e8e"),
        (0.4392, "#26828e"), (0.5059, "#20928c"), (0.5373, "#1f998a"), (0.5608, "#1f9f88"),
        (0.5843, "#20a486"), (0.6039, "#23a983"), (0.6353, "#2ab07f"), (0.6667, "#35b779"),
        (0.7020, "#44bf70"), (0.7373, "#56c667"), (0.7765, "#6ccd5a"), (0.8157, "#84d44b"),
        (0.8588, "#a0da39"), (0.9059, "#c0df25"), (0.9216, "#cae11f"), (0.9333, "#d2e21b"),
        (0.9490, "#dde318"), (0.9647, "#e7e419"), (0.9804, "#f1e51d"), (1.0000, "#fde725"),
    ),
    "magma": (
        (0.0000, "#000004"), (0.0157, "#020109"), (0.0471, "#06051a"), (0.0784, "#0e0b2b"),
        (0.1098, "#180f3d"), (0.1451, "#241253"), (0.1686, "#2d1161"), (0.1843, "#341069"),
        (0.1961, "#390f6e"), (0.2118, "#400f74"), (0.2392, "#4c117a"), (0.2745, "#5a167e"),
        (0.3176, "#6b1d81"), (0.3686, "#802582"), (0.4196, "#942c80"), (0.4627, "#a6317d"),
        (0.5059, "#b83779"), (0.5569, "#cd4071"), (0.5961, "#dc4869"), (0.6196, "#e44f64"),
        (0.6392, "#ea5661"), (0.6627, "#f05f5e"), (0.6863, "#f4695c"), (0.7020, "#f7705c"),
        (0.7216, "#f9795d"), (0.7412, "#fb835f"), (0.7608, "#fc8c63"), (0.7843, "#fd9869"),
        (0.8118, "#fea571"), (0.8667, "#febf84"), (0.9294, "#fddc9e"), (1.0000, "#fcfdbf"),
    ),
    "inferno": (
        (0.0000, "#000004"), (0.0118, "#010108"), (0.0353, "#040314"), (0.0667, "#0c0826"),
        (0.0941, "#150b37"), (0.1137, "#1c0c43"), (0.1412, "#280b53"), (0.1647, "#320a5e"),
        (0.1882, "#3d0965"), (0.2157, "#490b6a"), (0.2471, "#550f6d"), (0.2863, "#65156e"),
        (0.3529, "#801f6c"), (0.4196, "#9b2964"), (0.4863, "#b63458"), (0.5255, "#c43c4e"),
        (0.5608, "#d04545"), (0.6196, "#e25734"), (0.6784, "#ef6e21"), (0.7176, "#f67e14"),
        (0.7529, "#f98e09"), (0.7725, "#fb9706"), (0.7882, "#fc9f07"), (0.8078, "#fca80d"),
        (0.8353, "#fbb61a"), (0.8667, "#fac62d"), (0.8941, "#f7d340"), (0.9098, "#f5db4c"),
        (0.9255, "#f3e35a"), (0.9569, "#f1f179"), (0.9765, "#f4f88e"), (1.0000, "#fcffa4"),
    ),
    "plasma": (
        (0.0000, "#0d0887"), (0.0078, "#130789"), (0.0157, "#19068c"), (0.0431, "#280592"),
        (0.0824, "#3a049a"), (0.1255, "#4c02a1"), (0.1569, "#5901a5"), (0.1882, "#6600a7"),
        (0.2196, "#7201a8"), (0.2471, "#7d03a8"), (0.2627, "#8305a7"), (0.2784, "#8808a6"),
        (0.3098, "#9410a2"), (0.3451, "#a01a9c"), (0.3882, "#ad2793"), (0.4314, "#ba3388"),
        (0.4784, "#c6417d"), (0.5255, "#d14e72"), (0.6000, "#e16462"), (0.6706, "#ed7a52"),
        (0.7333, "#f68f44"), (0.7922, "#fca338"), (0.8431, "#feb72d"), (0.8667, "#fec029"),
        (0.8902, "#fdca26"), (0.9098, "#fcd225"), (0.9255, "#fad824"), (0.9529, "#f7e425"),
        (0.9804, "#f3f027"), (0.9922, "#f1f525"), (0.9961, "#f0f724"), (1.0000, "#f0f921"),
    ),
    "cividis": (
        (0.0000, "#00224e"), (0.0275, "#002859"), (0.0745, "#00306f"), (0.0824, "#003170"),
        (0.0863, "#003171"), (0.0902, "#013271"), (0.1020, "#0c3470"), (0.1098, "#123570"),
        (0.1216, "#18376f"), (0.1333, "#1e3a6f"), (0.1490, "#243c6e"), (0.1647, "#2a3f6d"),
        (0.2039, "#36466c"), (0.2588, "#45506c"), (0.3294, "#565c6d"), (0.4078, "#686a71"),
        (0.4941, "#7b7a78"), (0.5333, "#848279"), (0.5804, "#908b78"), (0.6431, "#9f9775"),
        (0.7020, "#aea371"), (0.7529, "#bcae6c"), (0.8039, "#c9b965"), (0.8588, "#d9c55c"),
        (0.8863, "#e0cb56"), (0.9098, "#e7d150"), (0.9333, "#eed649"), (0.9490, "#f2da44"),
        (0.9647, "#f7de3e"), (0.9843, "#fde334"), (0.9882, "#fee434"), (1.0000, "#fee838"),
    ),
}
assert tuple(LUTS) == COLORMAPS and all(len(s) <= GRADIENT_STOPS_MAX for s in LUTS.values())


def _hex(color: str) -> tuple[float, float, float]:
    return tuple(int(color[k:k + 2], 16) / 255.0 for k in (1, 3, 5))


def stops(colormap) -> tuple[np.ndarray, np.ndarray]:
    """The stops of a colour map (a name of COLORMAPS, or a Scene's gradient).

    Returns ``(values, colors)``: float64 arrays of shape (n,) and (n, 3).
    """
    if isinstance(colormap, str):
        pairs = [(value, _hex(color)) for value, color in LUTS[colormap]]
    else:
        pairs = list(colormap)
    values = np.array([value for value, _ in pairs], dtype=np.float64)
    colors = np.array([color for _, color in pairs], dtype=np.float64)
    return values, colors


def apply(values: np.ndarray, colormap) -> np.ndarray:
    """RGB of display values (any shape) through `colormap`: float32, shape + (3,).

    For v between the first and last stop: the segment k is the last with value_k ≤ v
    (k ≤ n − 2), t = (v − value_k) / (value_{k+1} − value_k), colour c_k + (c_{k+1} − c_k) t.
    """
    stop_values, colors = stops(colormap)
    v = np.asarray(values, dtype=np.float64)
    low = np.searchsorted(stop_values[1:-1], v, side="right")  # last k ≤ n − 2 with value_k ≤ v
    inside = (v >= stop_values[0]) & (v < stop_values[-1])
    span = np.where(inside, stop_values[low + 1] - stop_values[low], 1.0)
    t = np.where(inside, (v - stop_values[low]) / span, 0.0)[..., None]
    mixed = colors[low] + (colors[low + 1] - colors[low]) * t
    mixed = np.where((v < stop_values[0])[..., None], colors[0], mixed)
    return np.where((v >= stop_values[-1])[..., None], colors[-1], mixed).astype(np.float32)


def normal_cdf(x: np.ndarray) -> np.ndarray:
    """Φ(x) by Abramowitz & Stegun 7.1.26 (absolute error < 1e-7), as colormap.glsl."""
    z = np.abs(x) / np.sqrt(2.0)
    t = 1.0 / (1.0 + 0.3275911 * z)
    erfc = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027
               + t * 1.061405429)))) * np.exp(-z * z)
    return np.where(x >= 0.0, 1.0 - 0.5 * erfc, 0.5 * erfc)


def apply_blurred(values: np.ndarray, colormap, width: float) -> np.ndarray:
    """E[map(v + e)], e ~ N(0, width²): the colour map looked up blurred (colormapBlurred).

    The map is c₀ plus, per segment [a, b] of slope s, s (R(v − a) − R(v − b)) with the
    blurred ramp R(x) = x Φ(x/w) + w φ(x/w), and per hard edge (a = b) its jump times
    Φ((v − a)/w). Filtered noise keeps the colours of the pixel's lost variance (Heitz et al.
    2013) instead of fading to map(0.5). `width` > 0, display units: one for all, or one per
    value (the shape of `values`; 0 there: the plain lookup). float32, shape + (3,).
    """
    if np.ndim(width):
        w = np.asarray(width, dtype=np.float64)
        blurred = _blurred(values, colormap, np.maximum(w, WIDTH_MIN)[..., None])
        return np.where((w > 0.0)[..., None], blurred, apply(values, colormap))
    return _blurred(values, colormap, width)


def _blurred(values, colormap, width) -> np.ndarray:
    """apply_blurred with `width` a number or an array of shape values.shape + (1,)."""
    stop_values, colors = stops(colormap)
    v = np.asarray(values, dtype=np.float64)[..., None]
    out = np.broadcast_to(colors[0], v.shape[:-1] + (3,)).copy()

    def ramp(x):
        return x * normal_cdf(x / width) + width * np.exp(-0.5 * (x / width) ** 2) \
            / np.sqrt(2.0 * np.pi)

    for k in range(len(stop_values) - 1):
        a, b, jump = stop_values[k], stop_values[k + 1], colors[k + 1] - colors[k]
        if b > a:
            out += jump / (b - a) * (ramp(v - a) - ramp(v - b))
        else:
            out += jump * normal_cdf((v - a) / width)
    return out.astype(np.float32)


def is_grey(colormap) -> bool:
    """Whether `colormap` leaves the image one grey channel (the default ``grey``)."""
    return isinstance(colormap, str) and colormap == "grey"


def _color(value) -> tuple[float, float, float]:
    """An RGB colour from ``"#rrggbb"`` or three numbers in [0, 1]."""
    if isinstance(value, str):
        text = value.strip()
        if len(text) == 7 and text[0] == "#":
            try:
                return tuple(int(text[k:k + 2], 16) / 255.0 for k in (1, 3, 5))
            except ValueError:
                pass
    elif isinstance(value, (list, tuple)) and len(value) == 3:
        return tuple(in_range("colormap", c, 0.0, 1.0) for c in value)
    raise ParamError("colormap", f"a colour must be \"#rrggbb\" or [r, g, b] in [0, 1], "
                                 f"got {quoted(value)}")


def _gradient(stops) -> tuple:
    """User colour stops ``[{value, color}, …]`` as ``((value, (r, g, b)), …)``."""
    if not isinstance(stops, (list, tuple)) or not 2 <= len(stops) <= GRADIENT_STOPS_MAX:
        raise ParamError("colormap", f"expected a name ({', '.join(COLORMAPS)}) or a list of "
                                     f"2 … {GRADIENT_STOPS_MAX} stops {{value, color}}, "
                                     f"got {quoted(stops)}")
    out = []
    for stop in stops:
        if isinstance(stop, dict) and set(stop) == {"value", "color"}:
            value, color = stop["value"], stop["color"]
        elif isinstance(stop, (list, tuple)) and len(stop) == 2:
            value, color = stop
        else:
            raise ParamError("colormap", f"a stop must be {{value, color}}, got {quoted(stop)}")
        out.append((in_range("colormap", value, 0.0, 1.0), _color(color)))
    values = [value for value, _ in out]
    if values != sorted(values):
        raise ParamError("colormap", f"stop values must not decrease, got {values}")
    return tuple(out)


def parse_colormap(value):
    """A colour map name of COLORMAPS (or an alias: gray), or a user gradient (see _gradient)."""
    if isinstance(value, str):
        return choice("colormap", ALIASES.get(value, value), COLORMAPS)
    return _gradient(value)


def colormap_to_json(colormap):
    """A scene's colour map as the params-file form: a name, or ``[{value, color}, …]``."""
    if isinstance(colormap, str):
        return colormap
    return [{"value": value, "color": list(color)} for value, color in colormap]

