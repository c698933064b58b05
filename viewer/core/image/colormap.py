"""Colour maps: display values in [0, 1] to RGB (numpy; the GL pass is viewer/colorpass.py).

A colour map is a list of stops (value, colour), the colours sRGB-encoded as gradient editors
store them, interpolated in linear light: the stops are decoded (sRGB's transfer function,
IEC 61966-2-1), interpolated linearly (below the first stop its colour, from the last stop on
the last colour) and the result encoded again for display, so a colour midway between two
stops is the encoding of their linear mean. The named perceptually uniform maps are
matplotlib's published viridis, magma, inferno, plasma and cividis tables (256 sRGB entries
each), reduced to the 32 stops of their 256 that interpolate the full table best in linear
light (chosen greedily, largest error first, then each stop moved while the largest error
falls; max error 1.01/255 per channel, inferno; the others < 0.6/255). ``grey`` is the
identity on display values, written as one grey channel. shaders/lib/colormap.glsl computes
the same in float32.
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
        (0.0000, "#440154"), (0.0275, "#460b5e"), (0.0510, "#481467"), (0.0902, "#482173"),
        (0.1333, "#472f7d"), (0.1686, "#443a83"), (0.2078, "#404688"), (0.2471, "#3b518b"),
        (0.2941, "#355e8d"), (0.3725, "#2c718e"), (0.4588, "#24868e"), (0.5176, "#1f948c"),
        (0.5529, "#1e9d89"), (0.5843, "#20a486"), (0.6157, "#25ac82"), (0.6510, "#2fb47c"),
        (0.6824, "#3bbb75"), (0.7098, "#48c16e"), (0.7255, "#50c46a"), (0.7373, "#56c667"),
        (0.7569, "#60ca60"), (0.7843, "#70cf57"), (0.8039, "#7cd250"), (0.8353, "#90d743"),
        (0.8627, "#a2da37"), (0.8902, "#b5de2b"), (0.9137, "#c5e021"), (0.9373, "#d5e21a"),
        (0.9490, "#dde318"), (0.9647, "#e7e419"), (0.9843, "#f4e61e"), (1.0000, "#fde725"),
    ),
    "magma": (
        (0.0000, "#000004"), (0.0157, "#020109"), (0.0275, "#03030f"), (0.0471, "#06051a"),
        (0.0667, "#0b0924"), (0.0863, "#110c2f"), (0.0980, "#140e36"), (0.1137, "#19103f"),
        (0.1412, "#221150"), (0.1686, "#2d1161"), (0.2000, "#3b0f70"), (0.2275, "#471078"),
        (0.2588, "#54137d"), (0.3020, "#651a80"), (0.3529, "#792282"), (0.4000, "#8c2981"),
        (0.4431, "#9e2f7f"), (0.5059, "#b83779"), (0.5490, "#ca3e72"), (0.5922, "#db476a"),
        (0.6235, "#e55064"), (0.6510, "#ed5a5f"), (0.6784, "#f3655c"), (0.7137, "#f8765c"),
        (0.7569, "#fc8a62"), (0.8000, "#fe9f6d"), (0.8353, "#feb078"), (0.8627, "#febd82"),
        (0.8980, "#fecd90"), (0.9373, "#fde0a1"), (0.9725, "#fcf0b2"), (1.0000, "#fcfdbf"),
    ),
    "inferno": (
        (0.0000, "#000004"), (0.0157, "#02010a"), (0.0353, "#040314"), (0.0627, "#0b0724"),
        (0.0863, "#120a32"), (0.1137, "#1c0c43"), (0.1451, "#290b55"), (0.1725, "#360961"),
        (0.2078, "#450a69"), (0.2510, "#57106e"), (0.3059, "#6d186e"), (0.3529, "#801f6c"),
        (0.4118, "#982766"), (0.4667, "#ae305c"), (0.5216, "#c33b4f"), (0.5686, "#d34743"),
        (0.6078, "#df5337"), (0.6627, "#ec6726"), (0.7059, "#f47918"), (0.7412, "#f8890c"),
        (0.7608, "#fa9207"), (0.7804, "#fb9b06"), (0.8000, "#fca50a"), (0.8196, "#fcae12"),
        (0.8353, "#fbb61a"), (0.8627, "#fac42a"), (0.8863, "#f8cf3a"), (0.9098, "#f5db4c"),
        (0.9294, "#f3e55d"), (0.9490, "#f1ed71"), (0.9725, "#f3f68a"), (1.0000, "#fcffa4"),
    ),
    "plasma": (
        (0.0000, "#0d0887"), (0.0039, "#100788"), (0.0235, "#1d068e"), (0.0588, "#2f0596"),
        (0.0824, "#3a049a"), (0.1176, "#4903a0"), (0.1569, "#5901a5"), (0.1961, "#6900a8"),
        (0.2275, "#7501a8"), (0.2510, "#7e03a8"), (0.2745, "#8707a6"), (0.2941, "#8e0ca4"),
        (0.3098, "#9410a2"), (0.3412, "#9e199d"), (0.3686, "#a72197"), (0.4078, "#b32c8e"),
        (0.4706, "#c43e7f"), (0.5216, "#d04d73"), (0.5569, "#d8576b"), (0.6078, "#e26660"),
        (0.6627, "#ec7754"), (0.7294, "#f68d45"), (0.7804, "#fb9f3a"), (0.8235, "#fdaf31"),
        (0.8588, "#febd2a"), (0.8824, "#fdc627"), (0.9176, "#fbd524"), (0.9373, "#f9dd25"),
        (0.9843, "#f2f227"), (0.9922, "#f1f525"), (0.9961, "#f0f724"), (1.0000, "#f0f921"),
    ),
    "cividis": (
        (0.0000, "#00224e"), (0.0196, "#002656"), (0.0471, "#002b62"), (0.0745, "#00306f"),
        (0.0863, "#003171"), (0.0902, "#013271"), (0.1255, "#1a386f"), (0.1804, "#2f426d"),
        (0.2196, "#3b496c"), (0.2667, "#47516c"), (0.3333, "#575d6d"), (0.3725, "#60646f"),
        (0.4118, "#696b71"), (0.4549, "#727374"), (0.4941, "#7b7a78"), (0.5137, "#7f7e78"),
        (0.5333, "#848279"), (0.5686, "#8d8878"), (0.6118, "#979177"), (0.6196, "#999277"),
        (0.6941, "#aca172"), (0.7647, "#bfb06b"), (0.7922, "#c6b667"), (0.8196, "#cebc63"),
        (0.8471, "#d5c25e"), (0.8863, "#e0cb56"), (0.9451, "#f1d945"), (0.9686, "#f8df3c"),
        (0.9843, "#fde334"), (0.9882, "#fee434"), (0.9922, "#fee535"), (1.0000, "#fee838"),
    ),
}
assert tuple(LUTS) == COLORMAPS and all(len(s) <= GRADIENT_STOPS_MAX for s in LUTS.values())


def _hex(color: str) -> tuple[float, float, float]:
    return tuple(int(color[k:k + 2], 16) / 255.0 for k in (1, 3, 5))


def to_linear(encoded):
    """sRGB's decoding (IEC 61966-2-1): encoded components in [0, 1] to linear light
    (colormapToLinear)."""
    c = np.asarray(encoded, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((np.maximum(c, 0.04045) + 0.055) / 1.055) ** 2.4)


def to_srgb(linear):
    """sRGB's encoding (IEC 61966-2-1), the inverse of to_linear (colormapToSrgb)."""
    x = np.asarray(linear, dtype=np.float64)
    return np.where(x <= 0.0031308, 12.92 * x,
                    1.055 * np.maximum(x, 0.0031308) ** (1.0 / 2.4) - 0.055)


def stops(colormap) -> tuple[np.ndarray, np.ndarray]:
    """The stops of a colour map (a name of COLORMAPS, or a Scene's gradient), as stored.

    Returns ``(values, colors)``: float64 arrays of shape (n,) and (n, 3), colours
    sRGB-encoded.
    """
    if isinstance(colormap, str):
        pairs = [(value, _hex(color)) for value, color in LUTS[colormap]]
    else:
        pairs = list(colormap)
    values = np.array([value for value, _ in pairs], dtype=np.float64)
    colors = np.array([color for _, color in pairs], dtype=np.float64)
    return values, colors


def linear_light(colormap) -> bool:
    """Whether `colormap` is interpolated in linear light: every map but ``grey``, the
    identity on display values."""
    return not is_grey(colormap)


def _interpolated(colormap) -> tuple[np.ndarray, np.ndarray]:
    """The stops in the space the map interpolates: linear light (``grey``: as stored)."""
    values, colors = stops(colormap)
    return values, to_linear(colors) if linear_light(colormap) else colors


def _shown(mixed: np.ndarray, colormap) -> np.ndarray:
    """Interpolated colours for display: sRGB-encoded (``grey``: as they are), float32."""
    return (to_srgb(mixed) if linear_light(colormap) else mixed).astype(np.float32)


def apply(values: np.ndarray, colormap) -> np.ndarray:
    """RGB of display values (any shape) through `colormap`: float32, shape + (3,).

    For v between the first and last stop: the segment k is the last with value_k ≤ v
    (k ≤ n − 2), t = (v − value_k) / (value_{k+1} − value_k), colour c_k + (c_{k+1} − c_k) t
    of the linear stops, encoded.
    """
    stop_values, colors = _interpolated(colormap)
    v = np.asarray(values, dtype=np.float64)
    low = np.searchsorted(stop_values[1:-1], v, side="right")  # last k ≤ n − 2 with value_k ≤ v
    inside = (v >= stop_values[0]) & (v < stop_values[-1])
    span = np.where(inside, stop_values[low + 1] - stop_values[low], 1.0)
    t = np.where(inside, (v - stop_values[low]) / span, 0.0)[..., None]
    mixed = colors[low] + (colors[low + 1] - colors[low]) * t
    mixed = np.where((v < stop_values[0])[..., None], colors[0], mixed)
    return _shown(np.where((v >= stop_values[-1])[..., None], colors[-1], mixed), colormap)


def normal_cdf(x: np.ndarray) -> np.ndarray:
    """Φ(x) by Abramowitz & Stegun 7.1.26 (absolute error < 1e-7), as colormap.glsl."""
    z = np.abs(x) / np.sqrt(2.0)
    t = 1.0 / (1.0 + 0.3275911 * z)
    erfc = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027
               + t * 1.061405429)))) * np.exp(-z * z)
    return np.where(x >= 0.0, 1.0 - 0.5 * erfc, 0.5 * erfc)


def apply_blurred(values: np.ndarray, colormap, width: float) -> np.ndarray:
    """E[map(v + e)], e ~ N(0, width²), taken in linear light and encoded: the colour map
    looked up blurred (colormapBlurred).

    The linear map is c₀ plus, per segment [a, b] of slope s, s (R(v − a) − R(v − b)) with
    the blurred ramp R(x) = x Φ(x/w) + w φ(x/w), and per hard edge (a = b) its jump times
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
    stop_values, colors = _interpolated(colormap)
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
    return _shown(out, colormap)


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

