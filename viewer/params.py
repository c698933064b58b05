"""Gabor noise parameters, their valid ranges, and every quantity derived from them.

This module is the one source of truth for the derived quantities of SPEC §2 (kernel radius,
impulse density, variance) and for the image → noise-space mapping of SPEC §1. Everything is
float64. It imports nothing of the project.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

MODES = ("anisotropic", "isotropic")
VIEWS = ("noise", "kernel", "kernel-spectrum", "noise-spectrum", "periodogram", "panels")
SPECTRAL_VIEWS = ("kernel-spectrum", "noise-spectrum", "periodogram")
PANEL_LAYOUT = (("kernel", "noise"), ("kernel-spectrum", "noise-spectrum"))  # the report's figure
ENVELOPE_CUTOFF = 0.05  # the kernel is truncated where its envelope has fallen to 5 %
SEED_MAX = 2**32 - 1
SIZE_MAX = 65536
SPECTRUM_SCALES = ("linear", "log")
WINDOW_MAX = 16  # spectral sums over at most 33×33 cells
CELL_PERIOD = 65536  # cell coordinates enter the seed modulo 2**16 (SPEC §2 step 2)


class ParamError(ValueError):
    """A parameter outside its valid range; `flag` names the command-line flag."""

    def __init__(self, flag: str, message: str):
        super().__init__(f"--{flag}: {message}")
        self.flag = flag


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
        ``"anisotropic"`` (every kernel uses omega0) or ``"isotropic"``.
    seed : int
        Global offset added to every cell seed, 0 … 2**32 − 1.
    """

    K: float = 1.0
    a: float = 0.05
    F0: float = 0.0625
    omega0: float = math.pi / 4
    impulses: float = 64.0
    mode: str = "anisotropic"
    seed: int = 0

    def __post_init__(self):
        checked = {
            "K": _in_range("K", self.K, 0.0, math.inf, open_low=True),
            "a": _in_range("a", self.a, 0.001, 1.0),
            "F0": _in_range("F0", self.F0, 0.0, 1.0),
            "omega0": _number("omega0", self.omega0),
            "impulses": _in_range("impulses", self.impulses, 0.0, 1024.0, open_low=True),
            "mode": _choice("mode", self.mode, MODES),
            "seed": _integer("seed", self.seed, 0, SEED_MAX),
        }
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

        E[w²] = 1/3 for weights uniform on [−1, 1] (SPEC §2).
        """
        envelope_energy = self.K**2 / (4.0 * self.a**2)
        carrier = 1.0 + math.exp(-2.0 * math.pi * self.F0**2 / self.a**2)
        return self.density * (1.0 / 3.0) * envelope_energy * carrier

    @property
    def sigma(self) -> float:
        """Standard deviation σ of the noise."""
        return math.sqrt(self.variance)

    @property
    def isotropic(self) -> bool:
        return self.mode == "isotropic"

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, values: dict, base: GaborParams | None = None) -> GaborParams:
        """Parameters from `values` (keys as the attributes), missing ones taken from `base`."""
        unknown = set(values) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise ParamError(sorted(unknown)[0], "unknown parameter")
        return dataclasses.replace(base or cls(), **values)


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
    the integer cell ``cell`` (kept modulo 2**16, all the seed uses).
    """

    cell: tuple[int, int]
    frac: tuple[float, float]
    cells_per_pixel: float


@dataclass(frozen=True)
class Scene:
    """What to render: noise parameters plus the frame of SPEC §1 and the view of SPEC §4."""

    params: GaborParams = GaborParams()
    width: int = 512
    height: int = 512
    center: tuple[float, float] = (0.0, 0.0)
    zoom: float = 1.0
    view: str = "noise"
    fmax: float = 0.5
    spectrum_window: int = 1
    spectrum_scale: str = "linear"

    def __post_init__(self):
        if not isinstance(self.params, GaborParams):
            raise TypeError("Scene.params must be a GaborParams")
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

    @property
    def size(self) -> tuple[int, int]:
        return (self.width, self.height)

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
        r = self.params.radius
        cells = [c / r for c in self.center]
        whole = [math.floor(c) for c in cells]
        frac = tuple(c - w for c, w in zip(cells, whole))
        cell = tuple(w % CELL_PERIOD for w in whole)
        return CellAnchor(cell=cell, frac=frac, cells_per_pixel=1.0 / (self.zoom * r))

    def to_dict(self) -> dict:
        return {"params": self.params.to_dict(), "width": self.width, "height": self.height,
                "center": list(self.center), "zoom": self.zoom, "view": self.view,
                "fmax": self.fmax, "spectrum_window": self.spectrum_window,
                "spectrum_scale": self.spectrum_scale}

    @classmethod
    def from_dict(cls, values: dict) -> Scene:
        values = dict(values)
        params = GaborParams.from_dict(values.pop("params", {}))
        unknown = set(values) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise ParamError(sorted(unknown)[0], "unknown setting")
        if "center" in values:
            values["center"] = tuple(values["center"])
        return cls(params=params, **values)
