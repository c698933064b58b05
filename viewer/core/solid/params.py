"""Solid (3-D) noise's parameters (docs/spec.md §12): the direction, the band-limited
elevations, and the quantities derived from them (density λ₃, variance, the kernel views'
carrier). One source of truth for them, as viewer.core.model.params is for 2-D. numpy-free;
imports no renderer. The settings' checks are viewer.core.solid.settings' (HALF_PI,
ELEVATION_RANGE, parse_direction, check_elevations re-exported).
"""

from __future__ import annotations

import math

from ..model.checks import ParamError, quoted
from ..model.frozen import Frozen, frozen
from ..model.params import GaborParams, mean_carrier_energy
from .settings import ELEVATION_RANGE, HALF_PI, check_elevations, normalised, parse_direction  # noqa: F401

SOLID_MODES = ("anisotropic", "isotropic", "band-limited")


@frozen
class Solid(Frozen):
    """Solid noise: the 2-D parameters (K, a, F0, ω0, impulses, mode, seed, the F and
    azimuth ranges) plus the 3-D ones of docs/spec.md §12.

    Attributes
    ----------
    params : GaborParams
        anisotropic, isotropic or band-limited (spectrum-table has no 3-D form).
    direction : (x, y, z) or None
        The anisotropic kernels' direction (normalised by ``unit``); None: (cos ω0, sin ω0, 0).
    elevation_min, elevation_max : float
        Band-limited: elevations (rad, −π/2 ≤ min ≤ max ≤ π/2), area-uniform.
    """

    params: GaborParams = GaborParams()
    direction: tuple | None = None
    elevation_min: float = ELEVATION_RANGE[0]
    elevation_max: float = ELEVATION_RANGE[1]

    def __post_init__(self):
        if self.params.mode not in SOLID_MODES:
            raise ParamError("dim", f"3-D noise needs --mode {', '.join(SOLID_MODES)}, got "
                                    f"{quoted(self.params.mode)}")
        object.__setattr__(self, "direction", parse_direction(self.direction))
        low, high = check_elevations(self.elevation_min, self.elevation_max)
        object.__setattr__(self, "elevation_min", low)
        object.__setattr__(self, "elevation_max", high)

    @property
    def unit(self) -> tuple[float, float, float]:
        """The anisotropic direction d: `direction` normalised, or (cos ω0, sin ω0, 0)."""
        if self.direction is not None:
            return normalised(self.direction)
        omega0 = self.params.angles[0]
        return (math.cos(omega0), math.sin(omega0), 0.0)

    @property
    def radius(self) -> float:
        return self.params.radius

    @property
    def density(self) -> float:
        """λ₃ = impulses / r³, impulses per px³."""
        return self.params.impulses / self.radius**3

    @property
    def carrier_energy(self) -> float:
        """C: exp(−2π F0²/a²), band-limited its mean over F (docs/spec.md §2)."""
        p = self.params
        if p.band_limited:
            return mean_carrier_energy(p.F0_min, p.F0_max, p.a)
        return math.exp(-2.0 * math.pi * p.F0**2 / p.a**2)

    @property
    def variance(self) -> float:
        """σ² = λ₃/3 · K²/2 · (2a²)^(−3/2) · (1 + C) (docs/spec.md §12)."""
        p = self.params
        return self.density / 3.0 * p.K**2 / 2.0 * (2.0 * p.a**2) ** -1.5 \
            * (1.0 + self.carrier_energy)

    @property
    def sigma(self) -> float:
        return math.sqrt(self.variance)

    @property
    def z_range(self) -> tuple[float, float]:
        """Band-limited: (sin θmin, sin θmax − sin θmin), the range of d_z (gabor3BandLimits)."""
        low = math.sin(self.elevation_min)
        return low, math.sin(self.elevation_max) - low

    @property
    def carrier(self) -> tuple[float, float, float]:
        """The kernel views' frequency vector F d, cycles/px: F0 times the direction;
        band-limited: the middle F, azimuth and elevation of the ranges; isotropic: as
        anisotropic (one kernel at the direction)."""
        p = self.params
        if not p.band_limited:
            return tuple(p.F0 * c for c in self.unit)
        F = 0.5 * (p.F0_min + p.F0_max)
        _, low, high = p.angles
        phi, theta = 0.5 * (low + high), 0.5 * (self.elevation_min + self.elevation_max)
        return (F * math.cos(theta) * math.cos(phi), F * math.cos(theta) * math.sin(phi),
                F * math.sin(theta))
