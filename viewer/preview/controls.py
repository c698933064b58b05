"""The preview window's controls, the top of its left column: the presets, the design
(layers, mode, colour map, tileable: viewer.preview.design), sliders with typed entry for K,
a, F0 and omega0 (band-limited: the F0 and omega ranges) and impulses, the seed with
Generate, the signal (viewer.preview.signalcontrols), the view controls (linear/log
spectra, noise or user shader, centre and zoom), Export, and the message line.

Each function reads and writes the App (viewer.preview.app) it is given: its scene, its
text fields, its message. Imported by viewer.preview.app only, when a window opens: it
imports imgui; it must not import viewer.preview.app (the App comes as an argument).
"""

from __future__ import annotations

import dataclasses
import secrets
import time
from pathlib import Path

from imgui_bundle import imgui

from ..core.model.checks import ParamError
from ..core.surface.mesh import PRIMITIVES
from ..core.model.params import SEED_MAX
from ..core.model.presets import PRESETS
from ..core.model.scene import VIEWS
from ..core.model.settings import BY_KEY
from ..io.images import Output
from .blenderpanel import draw_blender, draw_generator
from .design import draw as draw_design
from .panels import PITCH_MIN
from .signalcontrols import draw as draw_signal
from .solidcontrols import direction_sliders, draw as draw_solid
from .style import CONTROLS_WIDTH, DIM_COLOUR, ERROR_COLOUR
from .widgets import combo, labelled_slider, slider_row

PARAMETERS = ("K", "a", "F0", "omega0", "impulses")
BAND_PARAMETERS = ("K", "a", "F0_min", "F0_max", "omega_min", "omega_max", "impulses")
TABLE_PARAMETERS = ("K", "a", "impulses")  # spectrum-table: the atoms hold F0 and omega0
# The sliders: name → (low, high, logarithmic). Where docs/spec.md §2 bounds a
# parameter the slider spans its whole valid range; K (> 0) and omega0 (finite) get a useful
# span, the window's typed entry reaches every valid value.
SLIDER_RANGES: dict[str, tuple[float, float, bool]] = {
    key: BY_KEY[key].slider for key in (*PARAMETERS, *BAND_PARAMETERS)}
# The plane view's camera sliders: name → (label, low, high, logarithmic); typed --flags
# reach the rest of docs/spec.md §5's ranges.
CAMERA_SLIDERS = {
    "camera_height": ("height px", *BY_KEY["camera_height"].slider),
    "pitch": ("pitch °", PITCH_MIN, 90.0, False),
    "fov": ("fov °", *BY_KEY["fov"].slider),
    "yaw": ("yaw °", *BY_KEY["yaw"].slider),
}


PANEL_SIZES = (128, 256, 512, 1024)  # the panel-size combo's squares (--size takes any)

# Short sliders beside the spectra's and the filter's boxes: (label, low, high), logarithmic;
# --fmax and --filter-width reach the rest of their ranges (docs/spec.md §5)
FMAX_SLIDER = ("fmax", *BY_KEY["fmax"].slider[:2])
FILTER_WIDTH_SLIDER = ("width px", *BY_KEY["filter_width"].slider[:2])

# The mesh view's sliders: name → (label, low, high, logarithmic)
MESH_SLIDERS = {"mesh_scale": ("mesh scale px/unit", *BY_KEY["mesh_scale"].slider),
                "distance": ("distance (radii)", *BY_KEY["distance"].slider),
                "surface_fade": ("fade at singular points", *BY_KEY["surface_fade"].slider)}
# The mesh camera's sliders: layout key → (Scene field, label, low, high, logarithmic); the
# plane box has its own fov, and the orbit's pitch is an elevation, −90 … 90 (§13)
MESH_CAMERA_SLIDERS = {"mesh-fov": ("fov", "fov °", *BY_KEY["fov"].slider),
                       "mesh-yaw": ("yaw", "yaw °", *BY_KEY["yaw"].slider),
                       "mesh-pitch": ("pitch", "pitch °", -90.0, 90.0, False)}


def random_seed() -> int:
    """A new global offset for Generate, as the report's button draws."""
    return secrets.randbelow(SEED_MAX + 1)


def draw(app):
    """The controls, top to bottom; changes go into `app.scene` (or `app.message`)."""
    imgui.text("Gabor noise")
    imgui.same_line()
    imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), app.renderer_name)
    draw_generator(app)
    if app.scene.model.node:
        draw_blender(app)
    else:
        _presets(app)
        draw_design(app)
        for name in parameter_names(app.noise_params):
            _parameter(app, name)
        if app.noise_params.spectrum_table:
            imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), f"F0, ω0: the fitted table's "
                               f"{len(app.noise_params.atoms)} atoms")
        _seed(app)
        draw_signal(app)
        draw_solid(app)
    _view_controls(app)
    _export_row(app)
    _message(app)


def parameter_names(params) -> tuple[str, ...]:
    """The sliders the edited noise uses: band-limited the ranges, a spectrum table neither
    F0 nor ω0 (its atoms hold the frequencies)."""
    if params.band_limited:
        return BAND_PARAMETERS
    return TABLE_PARAMETERS if params.spectrum_table else PARAMETERS


def _presets(app):
    """A preset replaces the edited noise (the selected layer's parameters)."""
    current = next((name for name, p in PRESETS.items() if p == app.noise_params),
                   "(custom)")
    picked = combo(app, "preset", current, PRESETS, 200, "preset")
    if picked is not None:
        app.set_noise(PRESETS[picked])


def _parameter(app, name: str):
    """A slider and, beside it, typed entry (applied on Enter) for one parameter."""
    value = slider_row(app, name, name, getattr(app.noise_params, name), SLIDER_RANGES[name],
                       f"{name}-typed")
    if value is not None:
        app.set_params(**range_changes(app.noise_params, name, value))


def range_changes(params, name: str, value: float) -> dict:
    """The change of one parameter; a band-limited range's end moved past the other end
    pushes that end along (the range stays ordered)."""
    pairs = {"F0_min": "F0_max", "omega_min": "omega_max"}
    pairs.update({high: low for low, high in list(pairs.items())})
    other = pairs.get(name)
    if other is None:
        return {name: value}
    lower = name.endswith("_min")
    crossed = value > getattr(params, other) if lower else value < getattr(params, other)
    return {name: value, **({other: value} if crossed else {})}


def _seed(app):
    imgui.set_next_item_width(230)
    flags = imgui.InputTextFlags_.chars_decimal | imgui.InputTextFlags_.enter_returns_true
    entered, app.seed_text = imgui.input_text("##seed", app.seed_text, flags)
    if entered:
        _apply_seed(app, app.seed_text)
    imgui.same_line()
    if imgui.button("Generate"):
        app.set_params(seed=random_seed())
    app.remember("generate")
    imgui.same_line()
    imgui.text("seed")


def _apply_seed(app, text: str):
    if not text.strip().isdigit():
        app.say(f"--seed: expected an integer 0 … {SEED_MAX}, got {text!r}", error=True)
        return
    app.set_params(seed=int(text))


def _view_controls(app):
    if not app.scene.model.node:  # the node: no spectra, no filter, no plane view
        log = app.scene.spectrum_scale == "log"
        changed, log = imgui.checkbox("log spectra (3 decades)", log)
        app.remember("log")
        if changed:
            app.set_scene(spectrum_scale="log" if log else "linear")
        _beside(app, "fmax", *FMAX_SLIDER)
        _spectrum_controls(app)
        changed, filtered = imgui.checkbox("filter (anti-aliased pixels)", app.scene.filter)
        app.remember("filter")
        if changed:  # a spectrum-table design has no filtered form yet: said, not applied
            app.set_scene(filter=filtered)
        if app.scene.filter:
            _beside(app, "filter_width", *FILTER_WIDTH_SLIDER)
        _kernel_window_control(app)
    if app.options.shader:
        _shader_toggles(app)
    if not app.scene.model.node:
        _plane_controls(app)
        _mesh_controls(app)
    _size_control(app)
    cx, cy = app.scene.center
    imgui.text(f"centre {cx:.6g}, {cy:.6g} px   zoom {app.scene.zoom:.4g}")
    imgui.same_line()
    if imgui.small_button("reset view"):  # blender: its unit square over the panel's height
        node = app.scene.model.node
        app.set_scene(center=(0.5, 0.5) if node else (0.0, 0.0),
                      zoom=float(app.scene.height) if node else 1.0)
    imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), "drag the noise to pan, wheel to zoom")


def _kernel_window_control(app):
    """The kernels' window (--kernel-window: the paper's truncation, or the smooth taper)
    where the scene uses it (the l09 generator's 2-D noise)."""
    if BY_KEY["kernel_window"].unused(app.scene) is not None:
        return
    current = app.noise_params.kernel_window
    picked = combo(app, "kernel window##kernel_window", current,
                   BY_KEY["kernel_window"].choices, 110, "kernel_window")
    if picked not in (None, current):
        app.set_params(kernel_window=picked)


def _spectrum_controls(app):
    """The spectral sums' reach (--spectrum-window M: (2M + 1)² cells around the centre's)
    and the periodogram's data window (--taper: an exported periodogram view)."""
    imgui.set_next_item_width(120)
    moved, window = imgui.slider_int("sums M##spectrum_window", app.scene.spectrum_window,
                                     0, BY_KEY["spectrum_window"].high)
    app.remember("spectrum_window")
    if moved:
        app.set_scene(spectrum_window=window)
    imgui.same_line()
    picked = combo(app, "taper##taper", app.scene.taper, BY_KEY["taper"].choices, 80, "taper")
    if picked not in (None, app.scene.taper):
        app.set_scene(taper=picked)


def _size_control(app):
    """Each panel's size (--size, also the Export's): squares of PANEL_SIZES, and the size
    the window started with."""
    current = f"{app.scene.width}×{app.scene.height}"
    start = f"{app.options.scene.width}×{app.options.scene.height}"
    names = list(dict.fromkeys([*(f"{n}×{n}" for n in PANEL_SIZES), start, current]))
    picked = combo(app, "panel size##size", current, names, 120, "size")
    if picked not in (None, current):
        width, height = (int(n) for n in picked.split("×"))
        app.set_scene(width=width, height=height)


def _beside(app, name: str, label: str, low: float, high: float):
    """A short logarithmic slider on the line of the box before it (--fmax, --filter-width)."""
    imgui.same_line()
    value = labelled_slider(app, name, label, getattr(app.scene, name), (low, high, True),
                            width=70)
    if value is not None:
        app.set_scene(**{name: value})


def _plane_controls(app):
    """The plane box (the perspective view in the noise panel's place; not for tileable
    noise) and, while it is ticked, the camera's sliders."""
    label = "plane (perspective)" + (" — not tileable" if app.scene.tileable else "")
    _, app.plane = imgui.checkbox(label, app.plane)
    app.remember("plane-box")
    if not app.plane:
        return
    _scene_sliders(app, CAMERA_SLIDERS)
    imgui.text_colored(imgui.ImVec4(*DIM_COLOUR),
                       "drag the plane to turn the camera, wheel to lift it")


def _scene_sliders(app, sliders: dict):
    """One labelled slider per Scene field of `sliders` (name → (label, low, high, log))."""
    for name, (text, *span) in sliders.items():
        value = labelled_slider(app, name, text, getattr(app.scene, name), span)
        if value is not None:
            app.set_scene(**{name: value})


def mesh_choices(scene) -> list[str]:
    """The mesh chooser's entries: the built-ins, and the file the window started with."""
    return [*PRIMITIVES, *([scene.mesh] if scene.mesh and scene.mesh not in PRIMITIVES else [])]


def _mesh_controls(app):
    """The mesh box (the mesh view of docs/spec.md §13 in the noise panel's place) and,
    while it is ticked: the mesh chooser, surface/solid, mesh scale, distance, shading."""
    changed, app.mesh = imgui.checkbox("mesh (3-D)" + (" — not tileable" if app.scene.tileable
                                                        else ""), app.mesh)
    app.remember("mesh-box")
    if changed and app.mesh and not app.scene.mesh:
        app.set_scene(mesh="sphere")
    if not app.mesh:
        return
    mesh = combo(app, "mesh##meshchooser", app.scene.mesh, mesh_choices(app.options.scene), 230,
                 "mesh-chooser", shown=app.scene.mesh or "sphere")
    if mesh is not None:
        app.set_scene(mesh=mesh)
    for kind in ("surface", "solid"):
        if imgui.radio_button(f"{kind} noise", app.scene.surface_noise == kind):
            app.set_scene(surface_noise=kind)
        app.remember(f"kind-{kind}")
        imgui.same_line()
    _, shading = imgui.checkbox("shading", app.scene.shading)
    if shading != app.scene.shading:
        app.set_scene(shading=shading)
    _scene_sliders(app, MESH_SLIDERS)
    for key, (name, text, *span) in MESH_CAMERA_SLIDERS.items():  # the orbit, also dragged
        value = labelled_slider(app, key, text, getattr(app.scene, name), span)
        if value is not None:
            app.set_scene(**{name: value})
    if app.scene.dim != 3 and app.scene.params.mode == "anisotropic":  # dim 3: the solid box's
        direction_sliders(app)
    imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), "drag the mesh to orbit, wheel to approach")


def _shader_toggles(app):
    """With a user shader: show the noise in its place; pause an animated one."""
    _, app.show_noise = imgui.checkbox("show the noise instead of the shader", app.show_noise)
    if app.programs.user and app.programs.user.animated:
        imgui.same_line()
        _, app.shader_source.paused = imgui.checkbox("pause", app.shader_source.paused)


SHADER_EXPORT = "shader"  # the export combo's entry for the user shader's pixels


def export_views(app) -> tuple[str, ...]:
    """The views Export offers: those the scene can draw (a blender scene: noise only), and
    with a user shader its pixels first. Worked out once per scene."""
    cached = getattr(app, "_export_views", None)
    if cached is not None and cached[0] is app.scene and cached[1] == bool(app.options.shader):
        return cached[2]
    views = []
    for view in VIEWS:
        try:
            dataclasses.replace(app.scene, view=view)
        except ParamError:
            continue
        views.append(view)
    offered = ((SHADER_EXPORT,) if app.options.shader else ()) + tuple(views)
    app._export_views = (app.scene, bool(app.options.shader), offered)
    return offered


def _export_row(app):
    imgui.set_next_item_width(170)
    _, app.export_path = imgui.input_text("##export", app.export_path)
    app.remember("export_path")
    imgui.same_line()
    offered = export_views(app)
    if app.export_view not in offered:  # e.g. panels, which a blender scene cannot draw
        app.export_view = "noise" if "noise" in offered else offered[0]
    app.export_view = combo(app, "##exportview", app.export_view, offered, 110) or app.export_view
    imgui.same_line()
    _, app.export_raw = imgui.checkbox("raw", app.export_raw)
    imgui.same_line()
    if app.background is not None:
        if imgui.button("Cancel"):
            app.background.cancel()
        app.remember("cancel")
    elif imgui.button("Export"):
        export(app)
    app.remember("export")
    _, app.export_mipmap = imgui.checkbox("mipmap", app.export_mipmap)
    app.remember("mipmap")
    imgui.same_line()
    imgui.set_next_item_width(90)
    _, app.export_udim = imgui.input_text_with_hint("UDIM set##udim", "COLSxROWS",
                                                    app.export_udim)
    app.remember("udim")
    _poll_background(app)


def export(app):
    """Write the current view with its metadata, as ``gabor render`` would."""
    if app.options.exporter is None:
        app.say("export: this window was opened without an exporter", error=True)
        return
    start = time.perf_counter()
    try:  # every refusal (a view the scene cannot draw, a bad path) is a message, never an exit
        if app.export_mipmap or app.export_udim.strip():
            _start_background(app)
            return
        if app.export_view == SHADER_EXPORT:
            height, width, what = _export_shader(app)
            path = str(Path(app.export_path).expanduser())
        else:
            scene = dataclasses.replace(app.scene, view=app.export_view)
            output = Output(Path(app.export_path).expanduser(), raw=app.export_raw)
            height, width = app.options.exporter(scene, output, app.programs.backend)
            path, what = output.path, scene.view
    except (ParamError, OSError, ValueError) as error:
        app.say(f"export: {error}", error=True)
        app.trace("export-refused", message=str(error))
        return
    finally:
        app.screen.use()
    app.say(f"wrote {path} ({width}×{height} {what}, {time.perf_counter() - start:.2f} s)")
    app.trace("export", path=str(Path(path).resolve()), view=app.export_view)


def _start_background(app):
    """A MIP-mapped file or a UDIM set (``gabor render --mipmap``, ``--udim``): its checks
    here, at once; the render in a child process (viewer.preview.background)."""
    from ..io.texture import check_mipmap, parse_udim
    from .background import BackgroundExport

    if app.export_view == SHADER_EXPORT:
        raise ParamError("mipmap" if app.export_mipmap else "udim",
                         "a shader's pixels are one 8-bit picture: export a noise view")
    scene = dataclasses.replace(app.scene, view=app.export_view)
    output = Output(Path(app.export_path).expanduser(), raw=app.export_raw)
    udim = parse_udim(app.export_udim.strip()) if app.export_udim.strip() else None
    if app.export_mipmap:
        check_mipmap(output)
    output.check_writable()
    app.background = BackgroundExport(app.options.exporter, scene, output, app.export_mipmap,
                                      udim, app.options.fast_path)
    app.say(f"exporting {_written(output.path, udim)} in the background")


def _written(path, udim) -> str:
    from ..io.texture import udim_pattern

    return udim_pattern(path) if udim else str(path)


def _poll_background(app):
    """The running big-texture export's tiles in the message line; its end: the file
    written, or why not."""
    running = app.background
    if running is None:
        return
    outcome = running.poll()
    what = _written(running.output.path, running.udim)
    if outcome is None:
        done = f": {running.tiles[0]}/{running.tiles[1]} tiles" if running.tiles else ""
        app.say(f"exporting {what}{done} ({running.seconds:.0f} s; Cancel stops it)")
        return
    app.background = None
    if "done" in outcome:
        height, width = outcome["done"]
        kind = " MIP-mapped" if running.mipmap else ""
        app.say(f"wrote {what} ({width}×{height}{kind} {app.export_view}, "
                f"{running.seconds:.2f} s)")
        app.trace("export", path=str(Path(running.output.path).resolve()),
                  view=app.export_view, mipmap=running.mipmap,
                  udim=list(running.udim) if running.udim else None)
    elif "cancelled" in outcome:
        app.say(f"export cancelled: {what} not written (the old file stays)")
        app.trace("export-cancelled", path=str(Path(running.output.path).resolve()))
    else:
        app.say(f"export: {outcome['error']}", error=True)
        app.trace("export-refused", message=outcome["error"])


def _export_shader(app) -> tuple[int, int, str]:
    """The user shader's pixels at the scene's size, as its panel shows them (8-bit RGB PNG,
    no scene metadata: the shader is not a scene)."""
    from ..io.images import write_picture

    if app.programs.user is None:
        raise ParamError("shader", "the shader did not compile: nothing to write")
    if app.export_raw:
        raise ParamError("raw", "a shader's pixels are 8-bit RGB: untick raw")
    scene = app.shader_source.frame(app.scene)
    pixels = app.shader_source.draw(scene, 0, scene.height)
    write_picture(Path(app.export_path).expanduser(), pixels, flag="export")
    return scene.height, scene.width, f"pixels of the shader {Path(app.options.shader).name}"


def _message(app):
    """The last message: a reload, an export, an invalid value (in the error colour)."""
    if app.message:
        colour = ERROR_COLOUR if app.message_is_error else DIM_COLOUR
        imgui.push_text_wrap_pos(CONTROLS_WIDTH - 10)
        imgui.text_colored(imgui.ImVec4(*colour), app.message)
        imgui.pop_text_wrap_pos()
