"""The named presets of docs/spec.md §5: the 2009 paper's example and the report's four figures."""

from __future__ import annotations

import math

from .checks import choice
from .params import GaborParams

PRESETS: dict[str, GaborParams] = {
    "paper": GaborParams(K=1.0, a=0.05, F0=0.0625, omega0=math.pi / 4, impulses=64 / math.pi),
    "report-aniso-1": GaborParams(K=4.0, a=0.05, F0=0.2, omega0=0.8, impulses=64),
    "report-aniso-2": GaborParams(K=3.4, a=0.044, F0=0.2619, omega0=2.36, impulses=64),
    "report-iso-1": GaborParams(K=4.0, a=0.05, F0=0.2, omega0=0.8, impulses=64, mode="isotropic"),
    "report-iso-2": GaborParams(K=4.3, a=0.049, F0=0.2365, omega0=2.36, impulses=64,
                                mode="isotropic"),
}



def describe(params: GaborParams) -> str:
    """One line of a preset's values: ``K 4, a 0.05, F0 0.2, omega0 0.8, impulses 64, isotropic``."""
    values = ", ".join(f"{name} {getattr(params, name):.4g}"
                       for name in ("K", "a", "F0", "omega0", "impulses"))
    return f"{values}, {params.mode}"


def table() -> str:
    """Every preset and its values, one a line (``gabor info --presets``)."""
    width = max(map(len, PRESETS))
    return "\n".join(f"{name:<{width}}  {describe(p)}" for name, p in PRESETS.items())


def preset(name: str) -> GaborParams:
    """The named preset of docs/spec.md §5, or ParamError listing the valid names."""
    return PRESETS[choice("preset", name, tuple(PRESETS))]

