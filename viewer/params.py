"""Gabor noise parameters, their valid ranges, and every quantity derived from them.

This module is the one source of truth for the derived quantities of SPEC §2 (kernel radius,
impulse density, variance) and for the image → noise-space mapping of SPEC §1. Everything is
float64. It imports nothing of the project.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

MODES = ("anisotropic", "isotropic", "band-limited")
VIEWS = ("noise", "kernel", "kernel-spectrum", "noise-spectrum", "periodogram", "panels")
SPECTRAL_VIEWS = ("kernel-spectrum", "noise-spectrum", "periodogram")
PANEL_LAYOUT = (("kernel", "noise"), ("kernel-spectrum", "noise-spectrum"))  # the report's figure
ENVELOPE_CUTOFF = 0.05  # the kernel is truncated where its envelope has fallen to 5 %
SEED_MAX = 2**32 - 1
SIZE_MAX = 65536
SPECTRUM_SCALES = ("linear", "log")
WINDOW_MAX = 16  # spectral sums over at most 33×33 cells
CELL_PERIOD = 65536  # cell coordinates enter the seed modulo 2**16 (SPEC §2 step 2)
PERIOD_MAX = 65536  # tileable noise: at most this many cells per side
LAYERS_MAX = 16  # a layered design sums at most this many noises
WEIGHT_MAX = 1e6
COLORMAPS = ("grey", "viridis", "magma", "inferno", "plasma", "cividis")  # data: viewer/colormap.py
BAND_RANGES = ("F0_min", "F0_max", "omega_min", "omega_max")  # band-limited mode only
GRADIENT_STOPS_MAX = 32  # a colour map has 2 … 32 stops (the shader's uniform arrays)


class ParamError(ValueError):
    """A parameter outside its valid range; `flag` names the command-line flag."""

    def __init__(self, flag: str, message: str):
        super().__init__(f"--{flag}: {message}")
        self.flag = flag
        self.detail = message


def _number(flag: str, value, valid: str = "") -> float:
    """`value` as a finite float, or ParamError naming `flag` and the `valid` range."""
    expected = f"a finite number{' ' + valid if valid else ''}"
    if isinstance(value, bool):
        raise ParamError(flag, f"expected {expected}, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParamError(flag, f"expected {expected}, got {value!r}") from None
    if not math.isfinite(number):
        raise ParamError(flag, f"must be {expected}, got {value!r}")
    return number


def _in_range(flag: str, value, low: float, high: float, *, open_low=False) -> float:
    bracket = "(" if open_low else "["
    valid = f"> {low:g}" if math.isinf(high) else f"in {bracket}{low:g}, {high:g}]"
    number = _number(flag, value, valid)
    too_low = number <= low if open_low else number < low
    if too_low or number > high:
        raise ParamError(flag, f"must be {valid}, got {value!r}")
    return number


def _integer(flag: str, value, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ParamError(flag, f"expected an integer {low} … {high}, got {value!r}")
    try:
        number = int(value) if not isinstance(value, float) else value
    except ValueError:
        raise ParamError(flag, f"expected an integer {low} … {high}, got {value!r}") from None
    if isinstance(number, float) and not number.is_integer() or not low <= number <= high:
        raise ParamError(flag, f"expected an integer {low} … {high}, got {value!r}")
    return int(number)


def _choice(flag: str, value, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise ParamError(flag, f"must be one of {', '.join(choices)}, got {value!r}")
    return value


def mean_carrier_energy(F_min: float, F_max: float, a: float) -> float:
    """E[exp(−2π F²/a²)] for a frequency F uniform on [F_min, F_max], float64.

    The carrier's share of a kernel's energy (SPEC §2 variance). Closed form through erfc,
    which keeps its precision where both ends are far out in the tail; a range narrower
    than 1e-6 of the Gaussian's width is taken as its midpoint.
    """
    root = math.sqrt(2.0 * math.pi) / a  # exp(−2π F²/a²) = exp(−(root F)²)
    width = (F_max - F_min) * root
    if width < 1e-6:
        return math.exp(-(root * 0.5 * (F_min + F_max)) ** 2)
    return 0.5 * math.sqrt(math.pi) * (math.erfc(root * F_min) - math.erfc(root * F_max)) / width


@dataclass(frozen=True)
class CellGrid:
    """The grid of cells the impulses are scattered over (SPEC §2 steps 1–2).

    Attributes
    ----------
    size : (float, float)
        Width and height of a cell, px; each at least `radius`, so the 3×3 cells around a
        point hold every kernel that reaches it.
    radius : float
        The kernel radius r, px.
    impulses : float
        Mean number of impulses per cell (the density λ times the cell area).
    period : (int, int) or None
        Tileable noise: the cells' seeds repeat every ``period`` cells (the 2009 paper's
        eq. 16, row-major cell index modulo the period). None: the Morton seeds of SPEC §2.
    """

    size: tuple[float, float]
    radius: float
    impulses: float
    period: tuple[int, int] | None = None

    @property
    def reach(self) -> tuple[float, float]:
        """Cell size over the radius: cell units to radius units, per axis (1 for square cells)."""
        return (self.size[0] / self.radius, self.size[1] / self.radius)


@dataclass(frozen=True)
class GaborParams:
    """The seven parameters of Gabor noise (SPEC §2), validated on construction.

    Attributes
    ----------
    K : float
        Magnitude of the Gaussian envelope, > 0.
    a : float
        Width of the envelope and bandwidth, 1/px, in [0.001, 1].
    F0 : float
        Carrier frequency magnitude, cycles/px, in [0, 1].
    omega0 : float
        Carrier orientation, radians counter-clockwise from +x.
    impulses : float
        Mean number of impulses per grid cell, in (0, 1024].
    mode : str
        ``"anisotropic"`` (every kernel uses omega0), ``"isotropic"`` (each kernel its own
        random orientation) or ``"band-limited"`` (each kernel its own frequency and
        orientation, uniform on the ranges below; the 2009 paper's §3.2).
    seed : int
        Global offset added to every cell seed, 0 … 2**32 − 1.
    F0_min, F0_max : float
        Band-limited mode: the range of kernel frequencies, cycles/px, 0 ≤ F0_min ≤ F0_max ≤ 1.
    omega_min, omega_max : float
        Band-limited mode: the range of kernel orientations, rad, finite, omega_min ≤ omega_max.
    """

    K: float = 1.0
    a: float = 0.05
    F0: float = 0.0625
    omega0: float = math.pi / 4
    impulses: float = 64.0
    mode: str = "anisotropic"
    seed: int = 0
    F0_min: float = 0.05
    F0_max: float = 0.1
    omega_min: float = 0.0
    omega_max: float = math.pi

    def __post_init__(self):
        checked = {
            "K": _in_range("K", self.K, 0.0, math.inf, open_low=True),
            "a": _in_range("a", self.a, 0.001, 1.0),
            "F0": _in_range("F0", self.F0, 0.0, 1.0),
            "omega0": _number("omega0", self.omega0),
            "impulses": _in_range("impulses", self.impulses, 0.0, 1024.0, open_low=True),
            "mode": _choice("mode", self.mode, MODES),
            "seed": _integer("seed", self.seed, 0, SEED_MAX),
            "F0_min": _in_range("F0-min", self.F0_min, 0.0, 1.0),
            "F0_max": _in_range("F0-max", self.F0_max, 0.0, 1.0),
            "omega_min": _number("omega-min", self.omega_min),
            "omega_max": _number("omega-max", self.omega_max),
        }
        _ordered("F0", checked["F0_min"], checked["F0_max"], "in [0, 1]")
        _ordered("omega", checked["omega_min"], checked["omega_max"], "finite")
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    @property
    def radius(self) -> float:
        """Kernel radius and grid cell size, px: r = sqrt(−ln 0.05 / π) / a."""
        return math.sqrt(-math.log(ENVELOPE_CUTOFF) / math.pi) / self.a

    @property
    def density(self) -> float:
        """Impulse density λ = impulses / r², impulses per px²."""
        return self.impulses / self.radius**2

    @property
    def variance(self) -> float:
        """Variance of the noise, px-free: σ² = λ · E[w²] · K²/(4a²) · (1 + exp(−2π F0²/a²)).

        E[w²] = 1/3 for weights uniform on [−1, 1] (SPEC §2). Band-limited noise averages
        the carrier term over F uniform on [F0_min, F0_max]; the orientation does not enter.
        """
        envelope_energy = self.K**2 / (4.0 * self.a**2)
        if self.band_limited:
            carrier = 1.0 + mean_carrier_energy(self.F0_min, self.F0_max, self.a)
        else:
            carrier = 1.0 + math.exp(-2.0 * math.pi * self.F0**2 / self.a**2)
        return self.density * (1.0 / 3.0) * envelope_energy * carrier

    @property
    def sigma(self) -> float:
        """Standard deviation σ of the noise."""
        return math.sqrt(self.variance)

    @property
    def isotropic(self) -> bool:
        return self.mode == "isotropic"

    @property
    def band_limited(self) -> bool:
        return self.mode == "band-limited"

    @property
    def carrier(self) -> tuple[float, float]:
        """(F, ω) of the kernel the kernel views show: F0 and omega0, or in band-limited mode
        the middle of the two ranges."""
        if self.band_limited:
            return 0.5 * (self.F0_min + self.F0_max), 0.5 * (self.omega_min + self.omega_max)
        return self.F0, self.omega0

    @property
    def grid(self) -> CellGrid:
        """The grid of SPEC §2: square cells of width r, `impulses` per cell, Morton seeds."""
        r = self.radius
        return CellGrid(size=(r, r), radius=r, impulses=self.impulses)

    def periodic_grid(self, width: float, height: float) -> CellGrid:
        """The grid of tileable noise of period `width` × `height` px (the paper's eq. 16).

        P = floor(W / r) cells of width W / P ≥ r per side (likewise for H), each holding
        λ · (cell area) impulses on average, so the density and every statistic stay those of
        the non-periodic noise. ParamError (--tileable) unless 1 ≤ P ≤ PERIOD_MAX per side.
        """
        r = self.radius
        period = (math.floor(width / r), math.floor(height / r))
        if min(period) < 1:
            raise ParamError("tileable", f"the period {width:g}×{height:g} px must be at least "
                                         f"the kernel radius {r:.4g} px on each side "
                                         "(raise --size or --a, or lower --zoom)")
        if max(period) > PERIOD_MAX:
            raise ParamError("tileable", f"at most {PERIOD_MAX} cells per side, got "
                                         f"{period[0]}×{period[1]} (raise --zoom)")
        size = (width / period[0], height / period[1])
        return CellGrid(size=size, radius=r, impulses=self.density * size[0] * size[1],
                        period=period)

    def to_dict(self) -> dict:
        """The parameters as a dict; the band ranges only in the mode that uses them."""
        values = dataclasses.asdict(self)
        if not self.band_limited:
            for name in BAND_RANGES:
                del values[name]
        return values

    @classmethod
    def from_dict(cls, values: dict, base: GaborParams | None = None) -> GaborParams:
        """Parameters from `values` (keys as the attributes), missing ones taken from `base`."""
        unknown = set(values) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise ParamError(sorted(unknown)[0], "unknown parameter")
        return dataclasses.replace(base or cls(), **values)


def _ordered(name: str, low: float, high: float, valid: str):
    """ParamError naming --NAME-min unless low ≤ high."""
    if low > high:
        raise ParamError(f"{name}-min", f"must be ≤ --{name}-max ({high:g}) and {valid}, "
                                        f"got {low:g}")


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
        return tuple(_in_range("colormap", c, 0.0, 1.0) for c in value)
    raise ParamError("colormap", f"a colour must be \"#rrggbb\" or [r, g, b] in [0, 1], "
                                 f"got {value!r}")


def _gradient(stops) -> tuple:
    """User colour stops ``[{value, color}, …]`` as ``((value, (r, g, b)), …)``."""
    if not isinstance(stops, (list, tuple)) or not 2 <= len(stops) <= GRADIENT_STOPS_MAX:
        raise ParamError("colormap", f"expected a name ({', '.join(COLORMAPS)}) or a list of "
                                     f"2 … {GRADIENT_STOPS_MAX} stops {{value, color}}, "
                                     f"got {stops!r}")
    out = []
    for stop in stops:
        if isinstance(stop, dict) and set(stop) == {"value", "color"}:
            value, color = stop["value"], stop["color"]
        elif isinstance(stop, (list, tuple)) and len(stop) == 2:
            value, color = stop
        else:
            raise ParamError("colormap", f"a stop must be {{value, color}}, got {stop!r}")
        out.append((_in_range("colormap", value, 0.0, 1.0), _color(color)))
    values = [value for value, _ in out]
    if values != sorted(values):
        raise ParamError("colormap", f"stop values must not decrease, got {values}")
    return tuple(out)


def _colormap(value):
    """A colour map name of COLORMAPS, or a user gradient (see _gradient)."""
    if isinstance(value, str):
        return _choice("colormap", value, COLORMAPS)
    return _gradient(value)


def colormap_to_json(colormap):
    """A scene's colour map as the params-file form: a name, or ``[{value, color}, …]``."""
    if isinstance(colormap, str):
        return colormap
    return [{"value": value, "color": list(color)} for value, color in colormap]


@dataclass(frozen=True)
class Layer:
    """One noise of a layered design (the 2009 paper's §3.3): its parameters and weight."""

    params: GaborParams
    weight: float = 1.0

    def __post_init__(self):
        if not isinstance(self.params, GaborParams):
            raise TypeError("Layer.params must be a GaborParams")
        object.__setattr__(self, "weight",
                           _in_range("weight", self.weight, 0.0, WEIGHT_MAX, open_low=True))

    def to_dict(self) -> dict:
        return {**self.params.to_dict(), "weight": self.weight}

    @classmethod
    def from_dict(cls, values: dict, base: GaborParams | None = None) -> Layer:
        values = dict(values)
        weight = values.pop("weight", 1.0)
        return cls(params=GaborParams.from_dict(values, base), weight=weight)


PRESETS: dict[str, GaborParams] = {
    "paper": GaborParams(K=1.0, a=0.05, F0=0.0625, omega0=math.pi / 4, impulses=64 / math.pi),
    "report-aniso-1": GaborParams(K=4.0, a=0.05, F0=0.2, omega0=0.8, impulses=64),
    "report-aniso-2": GaborParams(K=3.4, a=0.044, F0=0.2619, omega0=2.36, impulses=64),
    "report-iso-1": GaborParams(K=4.0, a=0.05, F0=0.2, omega0=0.8, impulses=64, mode="isotropic"),
    "report-iso-2": GaborParams(K=4.3, a=0.049, F0=0.2365, omega0=2.36, impulses=64,
                                mode="isotropic"),
}


# The preview window's sliders: name → (low, high, logarithmic). Where SPEC §2 bounds a
# parameter the slider spans its whole valid range; K (> 0) and omega0 (finite) get a useful
# span, the window's typed entry reaches every valid value.
SLIDER_RANGES: dict[str, tuple[float, float, bool]] = {
    "K": (0.01, 100.0, True),
    "a": (0.001, 1.0, True),
    "F0": (0.0, 1.0, False),
    "omega0": (0.0, 2 * math.pi, False),
    "impulses": (0.1, 1024.0, True),
}


def preset(name: str) -> GaborParams:
    """The named preset of SPEC §5, or ParamError listing the valid names."""
    return PRESETS[_choice("preset", name, tuple(PRESETS))]


@dataclass(frozen=True)
class CellAnchor:
    """Where a pixel grid sits in cell units, split so no large float is ever formed.

    A pixel whose offset from the view centre is ``(px, py)`` output pixels (half-integers,
    y up) lies at cell-local coordinates ``frac + (px, py) · cells_per_pixel`` relative to
    the integer cell ``cell`` (kept modulo 2**16, all the seed uses; tileable noise: modulo
    its period). The rectangular cells of tileable noise have their own step in y,
    ``cells_per_pixel_y``; ``steps`` gives both.
    """

    cell: tuple[int, int]
    frac: tuple[float, float]
    cells_per_pixel: float
    cells_per_pixel_y: float | None = None

    @property
    def steps(self) -> tuple[float, float]:
        """Cells per output pixel in x and in y."""
        y = self.cells_per_pixel if self.cells_per_pixel_y is None else self.cells_per_pixel_y
        return (self.cells_per_pixel, y)


@dataclass(frozen=True)
class Scene:
    """What to render: noise parameters plus the frame of SPEC §1 and the view of SPEC §4.

    `layers` makes the image the weighted sum of several independent noises (then `params`
    is the first layer's); `tileable` makes the noise periodic over the output, W × H output
    pixels whatever the zoom and centre (``grid``); `colormap` maps display values to colours
    (``"grey"``: one grey channel, as without it).
    """

    params: GaborParams = GaborParams()
    width: int = 512
    height: int = 512
    center: tuple[float, float] = (0.0, 0.0)
    zoom: float = 1.0
    view: str = "noise"
    fmax: float = 0.5
    spectrum_window: int = 1
    spectrum_scale: str = "linear"
    layers: tuple[Layer, ...] = ()
    tileable: bool = False
    colormap: str | tuple = "grey"

    def __post_init__(self):
        layers = tuple(self.layers)
        if not all(isinstance(layer, Layer) for layer in layers):
            raise TypeError("Scene.layers must hold Layer objects")
        if len(layers) > LAYERS_MAX:
            raise ParamError("params", f"at most {LAYERS_MAX} layers, got {len(layers)}")
        object.__setattr__(self, "layers", layers)
        if layers:
            object.__setattr__(self, "params", layers[0].params)
        if not isinstance(self.params, GaborParams):
            raise TypeError("Scene.params must be a GaborParams")
        if not isinstance(self.tileable, bool):
            raise ParamError("tileable", f"expected true or false, got {self.tileable!r}")
        object.__setattr__(self, "colormap", _colormap(self.colormap))
        object.__setattr__(self, "width", _integer("size", self.width, 1, SIZE_MAX))
        object.__setattr__(self, "height", _integer("size", self.height, 1, SIZE_MAX))
        if not isinstance(self.center, (tuple, list)) or len(self.center) != 2:
            raise ParamError("center", f"expected X,Y, got {self.center!r}")
        center = tuple(_number("center", c) for c in self.center)
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "zoom", _in_range("zoom", self.zoom, 0.0, 1e6, open_low=True))
        object.__setattr__(self, "view", _choice("view", self.view, VIEWS))
        object.__setattr__(self, "fmax", _in_range("fmax", self.fmax, 0.0, 1e3, open_low=True))
        object.__setattr__(self, "spectrum_window",
                           _integer("spectrum-window", self.spectrum_window, 0, WINDOW_MAX))
        object.__setattr__(self, "spectrum_scale",
                           _choice("spectrum-scale", self.spectrum_scale, SPECTRUM_SCALES))
        for _, params in self.noises:
            self.grid(params)  # a tileable frame too small for a kernel fails here

    @property
    def size(self) -> tuple[int, int]:
        return (self.width, self.height)

    @property
    def noises(self) -> list[tuple[float, GaborParams]]:
        """(weight, parameters) of every noise the image sums: the layers, or params alone."""
        if not self.layers:
            return [(1.0, self.params)]
        return [(layer.weight, layer.params) for layer in self.layers]

    @property
    def sigma(self) -> float:
        """Standard deviation of the image's noise: sqrt(Σ weight² σᵢ²) over independent layers."""
        if not self.layers:
            return self.params.sigma
        return math.sqrt(sum(w * w * p.variance for w, p in self.noises))

    @property
    def kernel_peak(self) -> float:
        """Peak of the kernel view, Σ weight · K (K without layers): its display scale."""
        if not self.layers:
            return self.params.K
        return sum(w * p.K for w, p in self.noises)

    def grid(self, params: GaborParams | None = None) -> CellGrid:
        """The cell grid of `params` (default: the scene's) in this frame.

        Tileable: periodic over the output, W/zoom × H/zoom noise px (GaborParams.periodic_grid).
        """
        params = params or self.params
        if not self.tileable:
            return params.grid
        return params.periodic_grid(self.width / self.zoom, self.height / self.zoom)

    def pixel_offsets(self) -> tuple:
        """Offsets of pixel centres from the view centre, in output pixels (SPEC §1).

        Returns ``(px, py)``: px has shape (W,) for columns left to right, py shape (H,) for
        rows top to bottom, y up: ``px = col + 0.5 − W/2``, ``py = (H − 1 − row) + 0.5 − H/2``.
        """
        import numpy as np

        px = np.arange(self.width, dtype=np.float64) + 0.5 - self.width / 2
        py = (self.height - 1 - np.arange(self.height, dtype=np.float64)) + 0.5 - self.height / 2
        return px, py

    def frequencies(self) -> tuple:
        """The spectrum grid of SPEC §1, cycles per noise px.

        Returns ``(fx, fy)``: fx shape (W,) left to right, fy shape (H,) top to bottom:
        ``fx = (col − W/2)/W · 2 fmax``, ``fy = ((H − 1 − row) − H/2)/H · 2 fmax``; DC sits at
        column W/2, row H/2 − 1, and with fmax = 0.5 each pixel is one bin of an fftshifted FFT.
        """
        import numpy as np

        fx = (np.arange(self.width) - self.width // 2) / self.width * 2 * self.fmax
        fy = ((self.height - 1 - np.arange(self.height)) - self.height // 2) / self.height \
            * 2 * self.fmax
        return fx, fy

    def anchor(self) -> CellAnchor:
        """The view centre in cell units, split into integer cell (mod 2**16) and fraction."""
        if self.tileable:
            return self._periodic_anchor()
        r = self.params.radius
        cells = [c / r for c in self.center]
        whole = [math.floor(c) for c in cells]
        frac = tuple(c - w for c, w in zip(cells, whole))
        cell = tuple(w % CELL_PERIOD for w in whole)
        return CellAnchor(cell=cell, frac=frac, cells_per_pixel=1.0 / (self.zoom * r))

    def _periodic_anchor(self) -> CellAnchor:
        """Tileable: the centre's cell modulo the period; P cells per W output pixels exactly."""
        grid = self.grid()
        cells = [c / s for c, s in zip(self.center, grid.size)]
        whole = [math.floor(c) for c in cells]
        frac = tuple(c - w for c, w in zip(cells, whole))
        cell = tuple(w % p for w, p in zip(whole, grid.period))
        return CellAnchor(cell=cell, frac=frac, cells_per_pixel=grid.period[0] / self.width,
                          cells_per_pixel_y=grid.period[1] / self.height)

    def to_dict(self) -> dict:
        return {"params": self.params.to_dict(), "width": self.width, "height": self.height,
                "center": list(self.center), "zoom": self.zoom, "view": self.view,
                "fmax": self.fmax, "spectrum_window": self.spectrum_window,
                "spectrum_scale": self.spectrum_scale,
                "layers": [layer.to_dict() for layer in self.layers],
                "tileable": self.tileable, "colormap": colormap_to_json(self.colormap)}

    @classmethod
    def from_dict(cls, values: dict) -> Scene:
        values = dict(values)
        params = GaborParams.from_dict(values.pop("params", {}))
        unknown = set(values) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise ParamError(sorted(unknown)[0], "unknown setting")
        if "center" in values:
            values["center"] = tuple(values["center"])
        if "layers" in values:
            values["layers"] = tuple(Layer.from_dict(layer) for layer in values["layers"])
        return cls(params=params, **values)
