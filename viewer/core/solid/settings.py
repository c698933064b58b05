"""A scene's 3-D settings (docs/spec.md §12): the direction's and the elevations' parsing
(used by viewer.core.model.records.Dimension) and what a 3-D scene refuses. numpy-free and
light, as every Scene is checked here; the 3-D noise itself (viewer.core.solid.params.Solid)
loads with the first scene of dim 3.
"""

from __future__ import annotations

import math

from ..model.checks import ParamError, finite, ordered, quoted
from ..model.settings import BY_KEY

HALF_PI = math.pi / 2
ELEVATION_RANGE = (BY_KEY["elevation_min"].low, BY_KEY["elevation_max"].high)  # rad, default: all


def parse_direction(value) -> tuple | None:
    """`--direction X,Y,Z`: None, or three finite numbers not all 0 (text "x,y,z" or a
    sequence) as a tuple of floats, as given (Solid.unit normalises); else ParamError
    (--direction)."""
    if value is None:
        return None
    parts = value.split(",") if isinstance(value, str) else value
    valid = "three finite numbers X,Y,Z, not all 0"
    try:
        parts = list(parts)
    except TypeError:
        raise ParamError("direction", f"expected {valid}, got {quoted(value)}") from None
    if len(parts) != 3:
        raise ParamError("direction", f"expected {valid}, got {quoted(value)}")
    xyz = [finite("direction", p, "(X,Y,Z, not all 0)") for p in parts]
    if not any(xyz):
        raise ParamError("direction", f"expected {valid}, got {quoted(value)}")
    return tuple(xyz)


def normalised(xyz) -> tuple[float, float, float]:
    """`xyz` (finite, not all 0) scaled to length 1, by its largest component first: neither
    1e308 nor 1e-320 over- or underflows the length."""
    largest = max(abs(c) for c in xyz)
    scaled = [c / largest for c in xyz]
    length = math.sqrt(sum(c * c for c in scaled))
    return tuple(c / length for c in scaled)


def check_elevations(low, high) -> tuple[float, float]:
    """The band-limited elevations (rad): −π/2 ≤ low ≤ high ≤ π/2, else ParamError naming
    --elevation-min or --elevation-max."""
    low = BY_KEY["elevation_min"].check(low)
    high = BY_KEY["elevation_max"].check(high)
    ordered("elevation", low, high, "in [-π/2, π/2]")
    return low, high


def check_solid(scene):
    """What a 3-D scene refuses (docs/spec.md §12; its dimension record checks its own values:
    viewer.core.model.records.Dimension): at dim 3 the mode has a 3-D form
    (viewer.core.solid.params.Solid, loaded only then) and there are no layers, tiles, plane
    view."""
    if scene.dim != 3:
        return
    _ = scene.solid  # the mode must have a 3-D form (ParamError --dim)
    refused = {"layers": bool(scene.layers), "--tileable": scene.tileable,
               "the plane view": scene.view == "plane",
               f"--signal {scene.signal}": scene.signal != "value" and scene.generator == "l09"}
    for what, present in refused.items():
        if present:
            raise ParamError("dim", f"3-D noise does not support {what} yet (use --dim 2)")

