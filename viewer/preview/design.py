"""The preview window's design controls, under the presets: the layer list (a selector, add
and remove, each layer's weight), the noise mode, the colour map (the named maps and a params
file's gradient) and tileable noise with its 2×2 repeat view.

What they set is the window's scene, so the panels show, and Export writes, the whole design
that ``gabor render`` draws for the same flags or params file (docs/spec.md §8). Each function
reads and writes the App (viewer.preview.app) it is given. Imported by viewer.preview.controls
only, when a window opens: it imports imgui.
"""

from __future__ import annotations

import dataclasses

from imgui_bundle import imgui

from ..core.image.colormap import COLORMAPS
from ..core.model.params import MODES, SEED_MAX, Layer
from ..core.model.scene import LAYERS_MAX
from ..io.paramsfile import LAYER_SEED_STEP
from .widgets import combo

FILE_GRADIENT = "(params file)"  # the combo's name for a gradient read from a file
WEIGHT_RANGE = (0.01, 10.0)


def draw(app):
    """The design controls, top to bottom."""
    _layers(app)
    _mode(app)
    _colormap(app)
    _tileable(app)


def _layers(app):
    """Which layer the parameter controls edit, its weight; add a copy, remove one."""
    layers = app.scene.layers
    names = [f"layer {i + 1} of {len(layers)}" for i in range(len(layers))] or ["one noise"]
    picked = combo(app, "##layer", names[app.layer], names, 150, "layer")
    if picked is not None:
        app.layer = names.index(picked)
        app.seed_text = str(app.noise_params.seed)
    imgui.same_line()
    if imgui.small_button("+ layer") and len(layers) < LAYERS_MAX:
        _add_layer(app)
    app.remember("add-layer")
    if layers:
        imgui.same_line()
        if imgui.small_button("- layer"):
            _remove_layer(app)
        app.remember("remove-layer")
        _weight(app)


def _add_layer(app):
    """A copy of the edited noise as a new layer, its seed LAYER_SEED_STEP further on (an
    independent noise, as a params file's layers get); a single noise becomes two layers."""
    layers = list(app.scene.layers) or [Layer(app.scene.params)]
    base = layers[app.layer]
    seed = (base.params.seed + len(layers) * LAYER_SEED_STEP) % (SEED_MAX + 1)
    layers.append(Layer(dataclasses.replace(base.params, seed=seed), base.weight))
    if app.set_scene(layers=tuple(layers)):
        app.layer = len(layers) - 1
        app.seed_text = str(app.noise_params.seed)


def _remove_layer(app):
    """Remove the edited layer; the last one left becomes the scene's single noise."""
    layers = [layer for i, layer in enumerate(app.scene.layers) if i != app.layer]
    if len(layers) == 1 and layers[0].weight == 1.0:
        app.set_scene(layers=(), params=layers[0].params)
    else:
        app.set_scene(layers=tuple(layers))
    app.layer = max(0, min(app.layer, len(layers) - 1))
    app.seed_text = str(app.noise_params.seed)


def _weight(app):
    layer = app.scene.layers[app.layer]
    imgui.set_next_item_width(230)
    moved, weight = imgui.slider_float("weight", layer.weight, *WEIGHT_RANGE, "%.4g",
                                       imgui.SliderFlags_.logarithmic)
    app.remember("weight")
    if moved:
        app.set_noise(layer.params, weight=weight)


def _mode(app):
    mode = combo(app, "mode", app.noise_params.mode, MODES, 150, "mode")
    if mode not in (None, app.noise_params.mode):
        app.set_params(mode=mode)


def colormap_names(app) -> list[str]:
    """The maps the selector offers: the named ones, and a params file's gradient."""
    return [*COLORMAPS, *([FILE_GRADIENT] if app.file_colormap else [])]


def _colormap(app):
    current = FILE_GRADIENT if isinstance(app.scene.colormap, tuple) else app.scene.colormap
    name = combo(app, "colour map", current, colormap_names(app), 150, "colormap")
    if name is not None:
        app.set_scene(colormap=app.file_colormap if name == FILE_GRADIENT else name)


def _tileable(app):
    """Tileable noise: the period is pinned from the frame when ticked (W/zoom × H/zoom
    noise px, the export's), so panning and zooming move over one periodic pattern."""
    changed, tileable = imgui.checkbox("tileable", app.scene.tileable)
    app.remember("tileable")
    if changed:
        app.set_scene(tileable=tileable, period=None)
    if app.scene.tileable:
        imgui.same_line()
        _, app.repeat = imgui.checkbox("2×2 repeat", app.repeat)
        app.remember("repeat")
        px, py = app.scene.tile_period
        imgui.same_line()
        imgui.text(f"period {px:.5g}×{py:.5g} px")
