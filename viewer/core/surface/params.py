"""The surface noises' kinds and variances (docs/spec.md §13), closed forms. numpy-free, so
that the scene can import it (viewer.core.surface.noise, the twin, imports the stream).
"""

from __future__ import annotations

import math

from ..model.params import ENVELOPE_CUTOFF, GaborParams
from ..model.views import SURFACE_NOISES as KINDS  # the kinds, named where the scene checks them


def slab() -> float:
    """∫ exp(−2π a² h²) (1 − exp(−2π a² (r² − h²))) dh over |h| < r, in units of r:
    erf(X) √π / X − 2 exp(−X²), X² = −2 ln(cutoff) (1.7434 at the 5 % cutoff): the
    effective thickness of the impulses' layer that reaches a surface point."""
    X = math.sqrt(-2.0 * math.log(ENVELOPE_CUTOFF))
    return math.erf(X) * math.sqrt(math.pi) / X - 2.0 * math.exp(-X * X)


def variance(params: GaborParams, kind: str) -> float:
    """σ² of the unfiltered surface noise (K² units), λ₃ = impulses / r³,
    C = exp(−2π F0²/a²):

    solid: λ₃/3 · K²/2 · (2a²)^(−3/2) · (1 + C) (solid noise's, sliced anywhere);
    surface: λ₃/3 · K²/(4a²) · (1 + C) · r · slab() — the 2-D variance of the impulses of
    the layer around the plane, each damped by its height's envelope and cut by the 3-D
    truncation (the C term scaled alike: exact where C is small).
    """
    r, a, K = params.radius, params.a, params.K
    density = params.impulses / r ** 3
    C = math.exp(-2.0 * math.pi * params.F0 ** 2 / a ** 2)
    if kind == "solid":
        return density / 3.0 * K * K / 2.0 * (2.0 * a * a) ** -1.5 * (1.0 + C)
    return density / 3.0 * K * K / (4.0 * a * a) * (1.0 + C) * r * slab()
