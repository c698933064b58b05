"""The preview window's generator chooser and, for ``blender`` (docs/spec.md §11), the
node's sliders (Scale, Frequency, Anisotropy, Orientation) and its output (``--signal``):
Value, Phase or Intensity in the noise panel; the kernel panel shows the node's kernel and
the spectrum panels the two other outputs (viewer.preview.sources.blender_shown).

Reads and writes the App it is given (its scene, its message); imported by
viewer.preview.controls only. Switching to ``blender`` keeps the l09 scene to switch back to.
"""

from __future__ import annotations

import dataclasses
import math

from imgui_bundle import imgui

from ..core.blender.node import BLENDER_SIGNALS
from ..core.model.checks import ParamError
from ..core.model.params import GaborParams
from ..core.model.scene import GENERATORS
from .solidcontrols import dim_box
from .widgets import combo, slider_row

SLIDERS = {  # BlenderParams attribute → (label, low, high, logarithmic)
    "scale": ("Scale", 0.1, 100.0, True),
    "frequency": ("Frequency", 0.01, 20.0, True),
    "anisotropy": ("Anisotropy", 0.0, 1.0, False),
    "orientation": ("Orientation", 0.0, 2 * math.pi, False),  # radians
}


def draw_generator(app):
    """The generator combo: l09 (the 2009 paper's noise) or blender (Blender's Gabor node)."""
    picked = combo(app, "generator", app.scene.generator, GENERATORS, 200, "generator")
    if picked not in (None, app.scene.generator):
        switch(app, picked)


def switch(app, generator: str):
    """Change the generator: blender drops what the node cannot do (layers, the l09
    parameters, tileable, filter, the plane view) and remembers the l09 scene."""
    scene = app.scene
    if generator == "blender":
        app.l09_scene = scene
        app.plane = app.repeat = False
        signal = scene.signal if scene.signal in BLENDER_SIGNALS else "value"
        changes = dict(generator="blender", params=GaborParams(), layers=(), tileable=False,
                       period=None, filter=False, display=None, view="noise", signal=signal,
                       profile="sine", duty=0.5, center=(0.5, 0.5), zoom=float(scene.height))
        app.export_view = "noise"  # its unit square over the panel's height, as gabor render
    else:
        saved = getattr(app, "l09_scene", None) or dataclasses.replace(scene, generator="l09")
        changes = {f.name: getattr(saved, f.name) for f in dataclasses.fields(saved)}
        changes["generator"] = "l09"
    app.layer = 0
    app.set_scene(**changes)


def draw_blender(app):
    """The node's inputs as sliders with typed entry, and the output the noise panel shows."""
    node = app.scene.blender
    for name, (label, *span) in SLIDERS.items():
        if name == "orientation" and node.dim == 3:  # the 3-D node: the direction below
            continue
        value = slider_row(app, f"blender-{name}", label, getattr(node, name), span)
        if value is not None:
            set_node(app, **{name: value})
    _solid(app)
    signal = combo(app, "output", app.scene.signal, BLENDER_SIGNALS, 200, "blender-output")
    if signal is not None:
        app.set_scene(signal=signal)


def _solid(app):
    """The 3-D node: its box, and the slice z and Orientation 3D (the scene's z, direction)."""
    if not dim_box(app, "3-D node (slice z)", "blender-3d"):
        return
    imgui.set_next_item_width(230)
    moved, z = imgui.slider_float("z##blender-z", app.scene.z, -2.0, 2.0, "%.4g")
    app.remember("blender-z")
    if moved:
        app.set_scene(z=z)
    imgui.set_next_item_width(230)
    direction = list(app.scene.blender.direction)
    typed, direction = imgui.input_float3("direction##blender", direction, "%.4g",
                                          imgui.InputTextFlags_.enter_returns_true)
    if typed:
        app.set_scene(direction=tuple(direction))


def set_node(app, **changes):
    """Apply node input changes, or show why they are invalid (the scene stays)."""
    try:
        node = dataclasses.replace(app.scene.blender, **changes)
    except ParamError as error:
        app.say(str(error), error=True)
        return
    app.set_scene(blender=node)
