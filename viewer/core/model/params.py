"""Gabor noise parameters, their valid ranges, and every quantity derived from them.

This module is the one source of truth for the derived quantities of docs/spec.md §2 (kernel radius,
impulse density, variance, the cell grid). Everything is float64. numpy-free.
"""

from __future__ import annotations

import dataclasses
import functools
import math

from .checks import ParamError, in_range, integer, ordered, quoted
from .frozen import Frozen, frozen
from .grid import PERIOD_MAX, CellGrid
from .settings import BY_KEY, MODES

ENVELOPE_CUTOFF = 0.05  # the kernel is truncated where its envelope has fallen to 5 %
TAPER_START = 0.64  # the smooth window tapers over (0.8 r)² … r² (in |d|², radius units)
WINDOW_SPECTRUM_SIZE = 192  # cubic pieces of the smooth window's spectrum table (l09/window.py)
SEED_MAX = 2**32 - 1
LAYER_SEED_STEP = 0x9E3779B9  # default layer seeds: seed + index · step (mod 2**32), far apart
WEIGHT_MAX = 1e6
K_RANGE = (BY_KEY["K"].low, BY_KEY["K"].high)  # K² of the spectra stays inside float32
CHECKED_BY_TABLE = ("K", "a", "F0", "omega0", "impulses", "mode", "F0_min", "F0_max",
                    "omega_min", "omega_max", "kernel_window")  # their ranges: viewer.core.model.settings
TWO_PI = 2.0 * math.pi
BAND_RANGES = ("F0_min", "F0_max", "omega_min", "omega_max")  # band-limited mode only
TABLE_MAX = 128  # atoms per spectrum table (viewer/core/l09/table.py says why)


def smooth_window(s: float) -> float:
    """The smooth window at s = |d|² (radius units): 1 − smoothstep(TAPER_START, 1, s), 1
    inside 0.8 r, 0 from r on; value and slope continuous everywhere (gaborKernelWindow)."""
    t = min(max((s - TAPER_START) / (1.0 - TAPER_START), 0.0), 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


@functools.cache
def window_energy(steps: int = 512) -> float:
    """∫ g² of the smoothly windowed kernel over the untruncated Gaussian's, η = ∫₀¹ c e^(−cs)
    W(s)² ds, c = −2 ln(cutoff), s = |d|² (the carrier averages out): 1 − e^(−c·0.64) plus
    the taper by Simpson's rule over `steps` intervals (0.98955; GABOR_WINDOW_ENERGY)."""
    c = -2.0 * math.log(ENVELOPE_CUTOFF)
    h = (1.0 - TAPER_START) / steps
    f = [c * math.exp(-c * (TAPER_START + k * h)) * smooth_window(TAPER_START + k * h) ** 2
         for k in range(steps + 1)]
    taper = h / 3.0 * (f[0] + f[-1] + 4.0 * sum(f[1:-1:2]) + 2.0 * sum(f[2:-1:2]))
    return 1.0 - math.exp(-c * TAPER_START) + taper


def reduced_angle(omega: float) -> float:
    """An angle the GPU can take in float32: ω itself where |ω| ≤ 2π, else fmod(ω, 2π) in
    float64 (the renderers' orientation; the stored value stays the one given)."""
    return omega if abs(omega) <= TWO_PI else math.fmod(omega, TWO_PI)


def mean_carrier_energy(F_min: float, F_max: float, a: float) -> float:
    """E[exp(−2π F²/a²)] for a frequency F uniform on [F_min, F_max], float64.

    The carrier's share of a kernel's energy (docs/spec.md §2 variance). Closed form through erfc,
    which keeps its precision where both ends are far out in the tail; a range narrower
    than 1e-6 of the Gaussian's width is taken as its midpoint.
    """
    root = math.sqrt(2.0 * math.pi) / a  # exp(−2π F²/a²) = exp(−(root F)²)
    width = (F_max - F_min) * root
    if width < 1e-6:
        return math.exp(-(root * 0.5 * (F_min + F_max)) ** 2)
    return 0.5 * math.sqrt(math.pi) * (math.erfc(root * F_min) - math.erfc(root * F_max)) / width


def check_atoms(atoms, required: bool) -> tuple:
    """The atoms as a tuple of float triples (Fx, Fy, weight), or ParamError (--atoms).

    `required` (spectrum-table mode): 1 … TABLE_MAX atoms; else any valid table (also none).
    """
    valid = f"1 … {TABLE_MAX} atoms [Fx, Fy, weight], |F| ≤ 1 cycles/px, weight > 0"
    try:
        rows = tuple(tuple(float(v) for v in atom) for atom in atoms)
    except (TypeError, ValueError):
        raise ParamError("atoms", f"expected {valid}, got {quoted(atoms)}") from None
    if (required and not rows) or len(rows) > TABLE_MAX:
        raise ParamError("atoms", f"expected {valid}, got {len(rows)} atoms")
    for fx, fy, w, *rest in (row + (math.nan,) * (3 - len(row)) for row in rows):
        if rest or not all(math.isfinite(v) for v in (fx, fy, w)) or w <= 0 \
                or math.hypot(fx, fy) > 1.0:
            raise ParamError("atoms", f"expected {valid}, got {quoted([fx, fy, w, *rest])}")
    return rows


@frozen
class GaborParams(Frozen):
    """The seven parameters of Gabor noise (docs/spec.md §2), validated on construction.

    Attributes
    ----------
    K : float
        Magnitude of the Gaussian envelope, in [1e-10, 1e10].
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
    atoms : tuple of (Fx, Fy, weight)
        Spectrum-table mode: 1 … TABLE_MAX atoms, frequency vectors in cycles/px with
        |F| ≤ 1 and weights > 0; each kernel draws its frequency vector from them by weight
        (F0 and omega0 are then unused).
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
    atoms: tuple = ()
    kernel_window: str = "truncated"

    def __post_init__(self):
        checked = {key: BY_KEY[key].check(getattr(self, key)) for key in CHECKED_BY_TABLE}
        checked["seed"] = integer("seed", self.seed, 0, SEED_MAX)
        ordered("F0", checked["F0_min"], checked["F0_max"], "in [0, 1]")
        ordered("omega", checked["omega_min"], checked["omega_max"], "finite")
        if checked["omega_max"] - checked["omega_min"] > TWO_PI:
            raise ParamError("omega-max", f"must be ≤ --omega-min + 2π (a full turn holds every "
                                          f"orientation), got a range of "
                                          f"{checked['omega_max'] - checked['omega_min']:.6g} rad")
        checked["atoms"] = check_atoms(self.atoms, self.mode == "spectrum-table")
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

        E[w²] = 1/3 for weights uniform on [−1, 1] (docs/spec.md §2). Band-limited noise averages
        the carrier term over F uniform on [F0_min, F0_max]; the orientation does not enter.
        Spectrum-table noise averages it over the atoms by weight: Σ p_j exp(−2π|F_j|²/a²).
        """
        return self.sigma**2

    @property
    def sigma(self) -> float:
        """Standard deviation σ = K · sqrt(λ/3 · (1 + C)/(4a²)), C = ``carrier_term``: K is a
        pure scale, never squared."""
        return self._part_sigma(1.0 + self.carrier_term)

    @property
    def carrier_term(self) -> float:
        """C = E[exp(−2π |F|²/a²)] over the kernels' frequencies (docs/spec.md §2): F0's, the
        band's (closed form), or the atoms' by weight. Also the complex sum's non-circularity
        E[S²]/E|S|² (docs/spec.md §10)."""
        if self.band_limited:
            return mean_carrier_energy(self.F0_min, self.F0_max, self.a)
        if self.spectrum_table:
            total = sum(w for _, _, w in self.atoms)
            return sum(w * math.exp(-2.0 * math.pi * (fx * fx + fy * fy) / self.a**2)
                       for fx, fy, w in self.atoms) / total
        return math.exp(-2.0 * math.pi * self.F0**2 / self.a**2)

    @property
    def imag_sigma(self) -> float:
        """σ of the complex sum's imaginary part, K · sqrt(λ/3 · (1 − C)/(4a²)) (docs/spec.md §10);
        0 where C = 1 (F0 = 0: Im ≡ 0)."""
        return self._part_sigma(max(1.0 - self.carrier_term, 0.0))

    @property
    def intensity_scale(self) -> float:
        """σ_I = sqrt(E|S|²) = K · sqrt(λ/3 · 2/(4a²)) of the complex sum, whatever C (the
        intensity's display scale, docs/spec.md §10)."""
        return self._part_sigma(2.0)

    def _part_sigma(self, carrier: float) -> float:
        return self.K * math.sqrt(self.density / 3.0 * carrier * self.window_energy
                                  / (4.0 * self.a**2))

    @property
    def smooth(self) -> bool:
        """Whether the kernels are windowed smoothly (``kernel_window`` smooth), not truncated."""
        return self.kernel_window == "smooth"

    @property
    def window_energy(self) -> float:
        """∫ g² of the windowed kernel over the untruncated Gaussian's: 1 for the paper's
        truncation (its σ² ignores the 0.25 % beyond r), window_energy() for the smooth one."""
        return window_energy() if self.smooth else 1.0

    @property
    def angles(self) -> tuple[float, float, float]:
        """(ω0, ω_min, ω_max) as the renderers use them: ω0 and ω_min reduced_angle, ω_max =
        reduced ω_min + (ω_max − ω_min), the span kept."""
        low = reduced_angle(self.omega_min)
        return reduced_angle(self.omega0), low, low + (self.omega_max - self.omega_min)

    @property
    def isotropic(self) -> bool:
        return self.mode == "isotropic"

    @property
    def band_limited(self) -> bool:
        return self.mode == "band-limited"

    @property
    def spectrum_table(self) -> bool:
        return self.mode == "spectrum-table"

    @property
    def carrier(self) -> tuple[float, float]:
        """(F, ω) of the kernel the kernel views show: F0 and omega0, in band-limited mode
        the middle of the two ranges, in spectrum-table mode the heaviest atom."""
        omega0, low, high = self.angles
        if self.spectrum_table:
            fx, fy, _ = max(self.atoms, key=lambda atom: atom[2])
            return math.hypot(fx, fy), math.atan2(fy, fx)
        if self.band_limited:
            return 0.5 * (self.F0_min + self.F0_max), 0.5 * (low + high)
        return self.F0, omega0

    @property
    def grid(self) -> CellGrid:
        """The grid of docs/spec.md §2: square cells of width r, `impulses` per cell, Morton seeds."""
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
        """The parameters as a dict; the band ranges and the atoms only in the modes that use
        them (atoms as lists [Fx, Fy, weight])."""
        values = dataclasses.asdict(self)
        if not self.band_limited:
            for name in BAND_RANGES:
                del values[name]
        values["atoms"] = [list(atom) for atom in self.atoms]
        if not self.spectrum_table:
            del values["atoms"]
        if not self.smooth:  # files of the default truncation stay as they were
            del values["kernel_window"]
        return values

    @classmethod
    def from_dict(cls, values: dict, base: GaborParams | None = None) -> GaborParams:
        """Parameters from `values` (keys as the attributes), missing ones taken from `base`."""
        unknown = set(values) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise ParamError(sorted(unknown)[0], "unknown parameter")
        return dataclasses.replace(base or cls(), **values)



@frozen
class Layer(Frozen):
    """One noise of a layered design (the 2009 paper's §3.3): its parameters and weight."""

    params: GaborParams
    weight: float = 1.0

    def __post_init__(self):
        if not isinstance(self.params, GaborParams):
            raise TypeError("Layer.params must be a GaborParams")
        object.__setattr__(self, "weight",
                           in_range("weight", self.weight, 0.0, WEIGHT_MAX, open_low=True))

    def to_dict(self) -> dict:
        return {**self.params.to_dict(), "weight": self.weight}

    @classmethod
    def from_dict(cls, values: dict, base: GaborParams | None = None) -> Layer:
        values = dict(values)
        weight = values.pop("weight", 1.0)
        return cls(params=GaborParams.from_dict(values, base), weight=weight)


def layer_seed(seed: int, index: int) -> int:
    """The seed of layer `index` of a design seeded `seed`: far apart, mod 2**32."""
    return (seed + index * LAYER_SEED_STEP) % (SEED_MAX + 1)


def seeded(layers, seed: int, first: int = 0) -> tuple:
    """`layers` seeded ``layer_seed(seed, first + index)``, as ``--seed`` does."""
    return tuple(Layer(dataclasses.replace(layer.params, seed=layer_seed(seed, first + i)),
                       layer.weight) for i, layer in enumerate(layers))
