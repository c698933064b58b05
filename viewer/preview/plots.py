"""The preview window's readouts, the bottom of its left column: σ from the closed form
next to the measured standard deviation, the frame time, the resolution status, the value
histogram against N(0, σ²) (filtered: N(0, σ_f²)), the periodogram's radial profile against the closed form, and
the shaders' compile errors.

The functions read the App (viewer.preview.app) they are given and keep its readouts
(``stats``, ``profile``) up to date with the noise panel. Imported by viewer.preview.app
only, when a window opens: it imports imgui and implot; it must not import
viewer.preview.app (the App comes as an argument).
"""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui, implot

from ..core.image.readouts import histogram, signal_law, spectrum_profile
from .live import TARGET_FRAME
from .style import CONTROLS_WIDTH, DIM_COLOUR, ERROR_COLOUR

ERROR_LINES = 12  # compile errors shown in the window (the rest cascade from them)
PLOT_HEIGHT = 210
LEGEND = (implot.Location_.north, implot.LegendFlags_.outside | implot.LegendFlags_.horizontal)


def draw(app):
    """The readouts, below a separator, measured from the noise panel's latest image."""
    imgui.separator()
    if app.scene.model.node:  # σ, the Gaussian and the spectrum are the paper's
        imgui.push_text_wrap_pos(CONTROLS_WIDTH - 10)  # wrapped within the column
        imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), "Blender's node: its outputs are in "
                           "[0, 1] (docs/spec.md §11); the l09 readouts do not apply")
        imgui.pop_text_wrap_pos()
        _frame_line(app)
        imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), resolution_status(app.live))
        _errors(app)
        return
    update(app)
    _sigma_line(app)
    _frame_line(app)
    imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), resolution_status(app.live))
    width = (imgui.get_content_region_avail().x - imgui.get_style().item_spacing.x) / 2
    if _histogram_plot(app, width):  # side by side: both above the fold at 1400×1000
        imgui.same_line()
    _profile_plot(app, width)
    _errors(app)


def update(app):
    """Measure the noise panel's image once per new version, when whole at some divisor:
    the std, the size measured and the histogram; the radial profile at full resolution."""
    panel = app.live.panels["noise"]
    if not app.noise_source.enabled or panel.version == app.readout_version:
        return
    if not (panel.complete or panel.rows == 0) or panel.current() is None:
        return
    app.readout_version = panel.version
    values, scene = panel.current()
    image = panel.image
    stds = float(values.std())
    if values.ndim == 3:  # a colour design: σ per channel, histogram and profile channel 0's
        stds = tuple(float(values[..., k].std()) for k in range(values.shape[-1]))
        values, image = values[..., 0], image[..., 0] if image is not None else None
    app.stats = (stds, f"{scene.width}×{scene.height}", histogram(values, scene))
    app.profile = spectrum_profile(image, panel.scene) if panel.complete else None


def _sigma_line(app):
    if app.scene.signal != "value":
        _signal_line(app)
        return
    if app.scene.colour is not None:
        _channel_lines(app)
        return
    sigma = app.scene.sigma  # layered designs: of the sum
    measured = "—" if app.plane_source.enabled or app.mesh_source.enabled else \
        "…" if app.stats is None else f"{app.stats[0]:.5g} ({app.stats[1]})"
    filtered = f"   filtered σ_f {app.scene.filtered_sigma:.5g}" if app.scene.filter else ""
    imgui.text_wrapped(f"σ closed form {sigma:.5g}{filtered}   measured std {measured}")
    if app.mesh_source.enabled:
        imgui.text_colored(imgui.ImVec4(*DIM_COLOUR),
                           "the mesh view replaces the noise: untick 'mesh (3-D)'\n"
                           "for the flat noise's measured readouts")
    elif app.plane_source.enabled:
        imgui.text_colored(imgui.ImVec4(*DIM_COLOUR),
                           "the plane view replaces the noise: untick 'plane'\n"
                           "for the flat noise's measured readouts")
    elif not app.noise_source.enabled:
        imgui.text_colored(imgui.ImVec4(*DIM_COLOUR),
                           "the noise is hidden behind the shader: tick 'show the noise'\n"
                           "for its measured readouts")


def _channel_lines(app):
    """A colour design's σ per decorrelated channel, closed form and measured (docs/spec.md
    §7); the histogram and the profile are channel 0's."""
    stats = app.stats[0] if app.stats is not None and isinstance(app.stats[0], tuple) else None
    for k, part in enumerate(app.scene.channels):
        measured = "—" if app.plane_source.enabled or app.mesh_source.enabled else \
            "…" if stats is None else f"{stats[k]:.5g}"
        imgui.text(f"channel {k}: σ closed form {part.sigma:.5g}   measured std {measured}")
    imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), "a colour design: the histogram and the "
                       "profile are channel 0's")


def _signal_line(app):
    """A signal's std against its law's (docs/spec.md §10), unfiltered and circular."""
    label, _, _, std = signal_law(app.scene)
    measured = "…" if app.stats is None or app.plane_source.enabled else f"{app.stats[0]:.4g}"
    imgui.text(f"{app.scene.signal}: std {measured}, expected {std:.4g} ({label})")


def _frame_line(app):
    fps = app.fps()
    frame_ms = 1e3 / fps if fps else 0.0
    imgui.text(f"frame {frame_ms:.1f} ms ({fps:.1f} fps)")
    imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), budget_words(app.live))


def budget_words(live) -> str:
    """What the latest frame's drawing was for and what it was allowed, in words."""
    drew = live.drawing * 1e3
    if live.action == "refine":
        return (f"refining: drew {drew:.0f} ms of its {live.refine_budget * 1e3:.0f} ms "
                "(most of each frame while nothing changes)")
    if live.action == "preview":
        return (f"previewing: drew {drew:.0f} ms of its {live.preview_budget * 1e3:.0f} ms "
                f"(what a {TARGET_FRAME * 1e3:.0f} ms frame leaves after the UI)")
    if live.action == "hold":
        return "holding: the control still moves, refinement waits"
    return "idle: nothing to draw"


def resolution_status(live) -> str:
    if live.complete():
        return "full resolution"
    if live.progress() == 0.0:
        return f"preview at 1/{live.factor} resolution"
    return f"refining: {100 * live.progress():.0f} %"


def _histogram_plot(app, width: float) -> bool:
    if app.stats is None or not app.noise_source.enabled:
        return False
    hist = app.stats[2]
    reference = hist.label
    if implot.begin_plot(f"values, {reference}###histogram", imgui.ImVec2(width, PLOT_HEIGHT)):
        axis = "N" if app.scene.signal == "value" else app.scene.signal
        implot.setup_axes(axis, "density", implot.AxisFlags_.auto_fit,
                          implot.AxisFlags_.auto_fit)
        implot.setup_legend(*LEGEND)
        width = float(hist.centres[1] - hist.centres[0])
        implot.plot_bars("measured", hist.centres, hist.density, width)
        implot.plot_line(reference, hist.centres, hist.normal)
        implot.end_plot()
    return True


def _profile_plot(app, width: float):
    if not app.noise_source.enabled:
        return
    if implot.begin_plot("periodogram, radial", imgui.ImVec2(width, PLOT_HEIGHT)):
        implot.setup_axes("cycles/px", "power", implot.AxisFlags_.auto_fit,
                          implot.AxisFlags_.auto_fit)
        implot.setup_legend(*LEGEND)
        if app.scene.spectrum_scale == "log":
            implot.setup_axis_scale(implot.ImAxis_.y1, implot.Scale_.log10)
        if app.profile is not None:
            keep = np.isfinite(app.profile.measured) & (app.profile.measured > 0)
            r = app.profile.radius[keep]
            implot.plot_line("measured", r, app.profile.measured[keep],
                             implot.Spec(marker=implot.Marker_.circle, marker_size=2.5))
            if np.isfinite(app.profile.expected).any():
                implot.plot_line("closed form", r, app.profile.expected[keep])
        implot.end_plot()


def _errors(app):
    """Each shader that does not compile: its first ERROR_LINES lines of errors."""
    for name, error in app.programs.errors.items():
        kept = "the last good image stays" if name != "user" or app.programs.user \
            else "nothing to show yet"
        lines = error.splitlines()
        shown = "\n".join(lines[:ERROR_LINES] + ["…"] * (len(lines) > ERROR_LINES))
        imgui.push_text_wrap_pos(CONTROLS_WIDTH - 10)
        imgui.text_colored(imgui.ImVec4(*ERROR_COLOUR),
                           f"{name} shader does not compile ({kept}):\n{shown}")
        imgui.pop_text_wrap_pos()
