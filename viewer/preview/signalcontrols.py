"""The preview window's signal controls (docs/spec.md §8, §10): what the noise panel shows of
the complex sum — value, imag, phase, intensity or phasor noise — and phasor noise's profile
and duty. Drawn by viewer.preview.controls; reads and writes the App it is given (imgui).
"""

from __future__ import annotations

from imgui_bundle import imgui

from ..core.model.scene import PROFILES, SIGNALS
from .style import DIM_COLOUR
from .widgets import combo


def draw(app):
    """A signal selector; for phasor noise its profile, and the square profile's duty."""
    scene = app.scene
    _combo(app, "signal", scene.signal, SIGNALS)
    if app.mesh and scene.signal != "value":  # docs/spec.md §13: the value only, for now
        imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), "the mesh view draws the value: untick "
                                                      "'mesh (3-D)' to see the signal")
    if scene.signal != "phasor":
        return
    imgui.same_line()
    _combo(app, "profile", scene.profile, PROFILES)
    if scene.profile == "square":
        imgui.set_next_item_width(230)
        moved, duty = imgui.slider_float("duty", scene.duty, 0.01, 0.99, "%.3f")
        app.remember("duty")
        if moved:
            app.set_scene(duty=duty)


def _combo(app, name: str, current: str, choices: tuple[str, ...]):
    """One of `choices` for the scene field `name` (a refused one leaves a message)."""
    choice = combo(app, name, current, choices, 120, name)
    if choice not in (None, current):
        app.set_scene(**{name: choice})
