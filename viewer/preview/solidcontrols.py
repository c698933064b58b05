"""The preview window's solid-noise controls (docs/spec.md §12, §8): the *solid (3-D)* box
(the scene's dim), the slice's height z, the anisotropic direction as azimuth and elevation,
and band-limited noise's elevation range. Each reads and writes the App it is given (as
viewer.preview.controls does); imported by viewer.preview.controls only: it imports imgui.
"""

from __future__ import annotations

import math

from imgui_bundle import imgui

from ..core.solid.params import HALF_PI
from ..core.surface.noise import solid_of
from .style import DIM_COLOUR
from .widgets import slider_row

Z_SLIDER = (-1000.0, 1000.0, False)  # the slice's slider, noise px, linear (typed: any finite z)


def draw(app):
    """The box and, at dim 3, the slice's and the orientation's sliders."""
    if not dim_box(app, "solid (3-D): the slice z", "dim"):
        return
    _z(app)
    if app.scene.params.mode == "anisotropic":
        direction_sliders(app)
    elif app.scene.params.band_limited:
        for name in ("elevation_min", "elevation_max"):
            imgui.set_next_item_width(230)
            moved, value = imgui.slider_float(f"{name.replace('_', ' ')}##{name}",
                                              getattr(app.scene, name), -HALF_PI, HALF_PI)
            app.remember(name)
            if moved:
                app.set_scene(**_elevations(app.scene, name, value))


def dim_box(app, label: str, name: str) -> bool:
    """The box of the scene's dim (ticked: 3), remembered as `name`; whether it is 3 now."""
    changed, solid = imgui.checkbox(label, app.scene.dim == 3)
    app.remember(name)
    if changed:
        app.set_scene(dim=3 if solid else 2)
    return app.scene.dim == 3


def _z(app):
    """The slice's height: a slider over Z_SLIDER and typed entry (on Enter)."""
    z = slider_row(app, "z", "z px", app.scene.z, Z_SLIDER, "z-typed")
    if z is not None:
        app.set_scene(z=z)


def direction_sliders(app):
    """The anisotropic direction as azimuth (from +x, rad) and elevation (from the plane);
    also the mesh box's at dim 2 (the surface noise's 3-D direction)."""
    x, y, z = solid_of(app.scene).unit  # the slice's, or the mesh's surface noise's
    azimuth, elevation = math.atan2(y, x), math.asin(max(-1.0, min(1.0, z)))
    imgui.set_next_item_width(230)
    turned, azimuth = imgui.slider_float("azimuth##direction", azimuth, -math.pi, math.pi)
    app.remember("azimuth")
    imgui.set_next_item_width(230)
    tilted, elevation = imgui.slider_float("elevation##direction", elevation, -HALF_PI, HALF_PI)
    app.remember("elevation")
    if turned or tilted:
        app.set_scene(direction=direction_of(azimuth, elevation))
    imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), "the kernels' direction d (--direction)")


def direction_of(azimuth: float, elevation: float) -> tuple[float, float, float]:
    """The unit vector at `azimuth` from +x and `elevation` above the plane z = 0 (rad)."""
    return (math.cos(elevation) * math.cos(azimuth), math.cos(elevation) * math.sin(azimuth),
            math.sin(elevation))


def _elevations(scene, name: str, value: float) -> dict:
    """One end of the elevation range moved; past the other end it pushes that end along."""
    other = "elevation_max" if name == "elevation_min" else "elevation_min"
    crossed = value > getattr(scene, other) if name == "elevation_min" \
        else value < getattr(scene, other)
    return {name: value, **({other: value} if crossed else {})}
