"""The preview window (``gabor preview``, docs/spec.md §5): Dear ImGui through imgui-bundle's
hello_imgui runner, moderngl drawing into textures that ``imgui.image`` shows.

Left, the report's controls — the mode checkbox, sliders with typed entry for K, a, F0,
omega0 and impulses, the seed with Generate, the presets, linear/log spectra, Export — and
the readouts: σ from the closed form next to the measured standard deviation, the value
histogram against N(0, σ²), the periodogram's radial profile against the closed form, the
frame time. Right, the four panels of the report's figure (a user shader takes the noise's
place); drag the noise panel to pan, turn the wheel over it to zoom. viewer.live decides what
to draw each frame, viewer.watch rebuilds the shaders when their files change.

A face: failures at start raise (viewer.cli prints them); compile errors while running are
shown in the window, which keeps the last good images.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import secrets
import signal
import sys
import time
import zlib
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.checks import ParamError
from ..core.display import display_value
from ..core.params import SEED_MAX
from ..core.presets import PRESETS
from ..core.readouts import histogram, spectrum_profile
from ..core.scene import PANEL_LAYOUT, VIEWS, Scene
from .live import REFINE_SHARE, REFINE_TARGET, Live, ShaderSource, ViewSource, frame_budget

TITLE = "gabor preview"
WINDOW_SIZE = (1400, 1000)  # two 512² panels side by side fit at ~470 px
CONTROLS_WIDTH = 410
ZOOM_STEP = 1.15  # zoom factor per wheel notch
ERROR_COLOUR = (1.0, 0.42, 0.36, 1.0)
DIM_COLOUR = (0.62, 0.64, 0.68, 1.0)
BACKGROUND = (0.11, 0.12, 0.13, 1.0)  # hello_imgui's dark window background
READY_FRAME = 3  # the trace's "ready" event (with the widgets' rectangles) after this frame
ERROR_LINES = 12  # compile errors shown in the window (the rest cascade from them)
PARAMETERS = ("K", "a", "F0", "omega0", "impulses")
LABELS = {"kernel": "kernel", "noise": "noise", "kernel-spectrum": "kernel spectrum",
          "noise-spectrum": "noise spectrum (spectral sums)"}
REFINE_ORDER = ("noise", "user", "noise-spectrum", "kernel", "kernel-spectrum")
# The sliders: name → (low, high, logarithmic). Where docs/spec.md §2 bounds a
# parameter the slider spans its whole valid range; K (> 0) and omega0 (finite) get a useful
# span, the window's typed entry reaches every valid value.
SLIDER_RANGES: dict[str, tuple[float, float, bool]] = {
    "K": (0.01, 100.0, True),
    "a": (0.001, 1.0, True),
    "F0": (0.0, 1.0, False),
    "omega0": (0.0, 2 * math.pi, False),
    "impulses": (0.1, 1024.0, True),
}


@dataclass
class PreviewOptions:
    """How to run the window.

    Attributes
    ----------
    scene : Scene
        The starting parameters and frame; width × height is the size of each panel.
    shader : Path, optional
        A user fragment shader shown in the noise panel's place, hot-reloaded.
    frames : int, optional
        Exit after this many frames.
    screenshot : Path, optional
        Save the last frame's window contents here (PNG) on exit.
    trace : Path, optional
        Append JSON lines of events (ready with the widgets' rectangles, reload, complete,
        exit) here: for tests and automation.
    export : Path
        The Export button's default file.
    automation : callable, optional
        Called with the App at the start of every frame (benchmarks); returns False to stop.
    idling : bool
        Let hello_imgui lower the frame rate while nothing needs drawing.
    """

    scene: Scene = Scene()
    shader: Path | None = None
    frames: int | None = None
    screenshot: Path | None = None
    trace: Path | None = None
    export: Path = Path("gabor-preview.png")
    export_view: str = "panels"
    window_size: tuple = WINDOW_SIZE
    automation: object = None
    idling: bool = True


class Trace:
    """JSON lines of events, appended to a file (nothing without one)."""

    def __init__(self, path: Path | None):
        self.file = open(path, "a", buffering=1) if path else None

    def __call__(self, event: str, **fields):
        if self.file:
            self.file.write(json.dumps({"event": event, "time": time.time(), **fields}) + "\n")

    def close(self):
        if self.file:
            self.file.close()


def pixels_of(values: np.ndarray, scene: Scene) -> np.ndarray:
    """uint8 pixels of a panel: display values of raw data (docs/spec.md §2–4), RGB as it is."""
    if values.dtype == np.uint8:
        return values
    return (display_value(values, scene) * 255.0 + 0.5).astype(np.uint8)


class Textures:
    """One moderngl texture per panel, rewritten from uint8 pixels (row 0 = top)."""

    def __init__(self, ctx):
        self.ctx, self.textures = ctx, {}

    def update(self, name: str, pixels: np.ndarray):
        height, width = pixels.shape[:2]
        channels = 1 if pixels.ndim == 2 else pixels.shape[2]
        texture = self.textures.get(name)
        if texture is None or texture.size != (width, height) or texture.components != channels:
            if texture is not None:
                texture.release()
            texture = self.ctx.texture((width, height), channels, alignment=1)
            texture.swizzle = "RRR1" if channels == 1 else "RGB1"
            self.textures[name] = texture
        texture.write(np.ascontiguousarray(pixels).tobytes())

    def ref(self, name: str):
        from imgui_bundle import imgui
        return imgui.ImTextureRef(self.textures[name].glo)

    def release(self):
        for texture in self.textures.values():
            texture.release()
        self.textures.clear()


def random_seed() -> int:
    """A new global offset for Generate, as the report's button draws."""
    return secrets.randbelow(SEED_MAX + 1)


def zoom_about(scene: Scene, offset: tuple[float, float], notches: float) -> Scene:
    """`scene` zoomed by ZOOM_STEP per wheel notch, keeping the point at `offset` in place.

    `offset` is the pointer's position from the panel centre in output pixels, y up.
    """
    zoom = min(1e6, max(1e-6, scene.zoom * ZOOM_STEP**notches))
    point = [c + o / scene.zoom for c, o in zip(scene.center, offset)]
    return dataclasses.replace(scene, zoom=zoom,
                               center=tuple(p - o / zoom for p, o in zip(point, offset)))


def pan(scene: Scene, drag: tuple[float, float]) -> Scene:
    """`scene` moved so that its image follows a drag of (dx, dy) output pixels, y down."""
    cx, cy = scene.center
    return dataclasses.replace(scene, center=(cx - drag[0] / scene.zoom,
                                              cy + drag[1] / scene.zoom))


class App:
    """The window's state and its per-frame callbacks (hello_imgui's post_init, show_gui)."""

    def __init__(self, options: PreviewOptions):
        self.options = options
        self.scene = options.scene
        self.trace = Trace(options.trace)
        self.frame = 0
        self.stop_requested = False
        self.message, self.message_is_error = "", False
        self.export_path, self.export_view, self.export_raw = (
            str(options.export), options.export_view, False)
        self.seed_text = str(self.scene.params.seed)
        self.show_noise = options.shader is None
        self.frame_times, self.overheads = deque(maxlen=60), deque(maxlen=15)
        self.last_frame = None
        self.shown, self.readout_version, self.stats, self.profile = {}, None, None, None
        self.layout, self.completed_versions, self.interacting = {}, None, False
        self.started = time.perf_counter()

    # --- set-up -----------------------------------------------------------------------

    def post_init(self):
        import moderngl

        from .watch import Programs

        self.ctx = moderngl.create_context()
        self.screen = self.ctx.detect_framebuffer()
        self.programs = Programs(self.ctx, self.options.shader)
        self.noise_source = ViewSource("noise", self.programs)
        self.shader_source = ShaderSource(self.programs)
        sources = {"noise": self.noise_source, "user": self.shader_source,
                   **{v: ViewSource(v, self.programs)
                      for v in ("kernel", "kernel-spectrum", "noise-spectrum")}}
        if not self.options.shader:
            del sources["user"]
        self.live = Live([sources[name] for name in REFINE_ORDER if name in sources])
        self.textures = Textures(self.ctx)
        self._sync_sources()

    @property
    def renderer_name(self) -> str:
        return self.programs.renderer.info["renderer"]

    def before_exit(self):
        self.trace("exit", frames=self.frame, fps=self.fps())
        self.trace.close()
        self.textures.release()
        self.programs.release()

    # --- the frame --------------------------------------------------------------------

    def show_gui(self):
        from imgui_bundle import hello_imgui, imgui

        self._tick()
        if self.options.automation and self.options.automation(self) is False:
            self.stop_requested = True
        self._poll_shaders()
        self._begin_main_window()
        imgui.begin_child("left", imgui.ImVec2(CONTROLS_WIDTH, 0))
        self._controls()
        self._sync_sources()
        self.interacting = imgui.is_any_item_active()
        self.live.step(self.scene, self.interacting)
        self.screen.use()
        self._readouts()
        imgui.end_child()
        imgui.same_line()
        imgui.begin_child("panels")
        self._panels()
        imgui.end_child()
        imgui.end()
        self._after_frame(hello_imgui.get_runner_params())

    @staticmethod
    def _begin_main_window():
        """A window over the whole viewport without a background of its own: on llvmpipe,
        imgui's blended full-screen background costs more than the rest of the frame
        (20 ms at 1600×1000); the GL clear colour shows through instead."""
        from imgui_bundle import imgui

        viewport = imgui.get_main_viewport()
        imgui.set_next_window_pos(viewport.pos)
        imgui.set_next_window_size(viewport.size)
        flags = (imgui.WindowFlags_.no_background | imgui.WindowFlags_.no_decoration
                 | imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_saved_settings
                 | imgui.WindowFlags_.no_bring_to_front_on_focus)
        imgui.begin("gabor preview", None, flags)

    def _tick(self):
        """Frame timing; the next drawing budget is what the frame target leaves."""
        now = time.perf_counter()
        if self.last_frame is not None:
            self.frame_times.append(now - self.last_frame)
            self.overheads.append(now - self.last_frame - self.live.drawing)
        self.last_frame = now
        self.frame += 1
        self.live.preview_budget = frame_budget(self.overheads)
        self.live.refine_budget = frame_budget(self.overheads, REFINE_TARGET, REFINE_SHARE)

    def fps(self) -> float:
        return len(self.frame_times) / sum(self.frame_times) if self.frame_times else 0.0

    def _after_frame(self, runner):
        if self.frame == READY_FRAME:  # the layout has settled
            self.trace("ready", renderer=self.renderer_name,
                       layout=self.layout, errors=self.programs.errors)
        complete = self.live.complete()
        versions = tuple(p.version for p in self.live.panels.values())
        if complete and self.frame >= READY_FRAME and versions != self.completed_versions:
            self._trace_complete()
            self.completed_versions = versions
        animated = self._animated()
        runner.fps_idling.enable_idling = self.options.idling and complete and not animated
        frames = self.options.frames
        if self.stop_requested or (frames is not None and self.frame >= frames):
            runner.app_shall_exit = True

    def _trace_complete(self):
        panels = {}
        for name, panel in self.live.panels.items():
            if panel.complete:
                image = panel.image
                panels[name] = {"mean": float(image.mean()), "std": float(image.std()),
                                "crc32": zlib.crc32(np.ascontiguousarray(image).tobytes())}
        self.trace("complete", frame=self.frame, scene=self.scene.to_dict(), panels=panels,
                   sigma=self.scene.params.sigma,
                   std=self.stats[0] if self.stats else None)

    def _animated(self) -> bool:
        user = self.programs.user
        return bool(user and user.animated and not self.shader_source.paused
                    and not self.show_noise)

    def _sync_sources(self):
        """Which of noise and user shader is drawn; the user shader's clock."""
        self.noise_source.enabled = self.show_noise or not self.options.shader
        if self.options.shader:
            self.shader_source.enabled = not self.show_noise
            source = self.shader_source
            if not source.paused:
                now = time.perf_counter() - self.started
                source.delta, source.time = now - source.time, now
                source.frame_number = self.frame

    def _poll_shaders(self):
        reload = self.programs.poll()
        if reload is None:
            return
        self.trace("reload", ok=reload.ok, rebuilt=reload.rebuilt, errors=reload.errors,
                   seconds=reload.seconds, changed=[p.name for p in reload.changed])
        names = ", ".join(p.name for p in reload.changed)
        if reload.ok:
            self._say(f"reloaded {names} ({reload.seconds:.2f} s after the save)")
        else:
            self._say(f"{names} changed: compile errors below", error=True)

    def _say(self, message: str, error: bool = False):
        self.message, self.message_is_error = message, error

    # --- controls ---------------------------------------------------------------------

    def set_params(self, **changes):
        """Apply parameter changes, or show why they are invalid (the scene stays)."""
        try:
            params = dataclasses.replace(self.scene.params, **changes)
        except ParamError as error:
            self._say(str(error), error=True)
            return
        self.scene = dataclasses.replace(self.scene, params=params)
        self.seed_text = str(params.seed)

    def _controls(self):
        from imgui_bundle import imgui

        imgui.text("Gabor noise")
        imgui.same_line()
        imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), self.renderer_name)
        self._presets()
        isotropic = self.scene.params.isotropic
        changed, isotropic = imgui.checkbox("isotropic (each kernel its own orientation)",
                                            isotropic)
        self._remember("isotropic")
        if changed:
            self.set_params(mode="isotropic" if isotropic else "anisotropic")
        for name in PARAMETERS:
            self._parameter(name)
        self._seed()
        self._view_controls()
        self._export()
        if self.message:
            colour = ERROR_COLOUR if self.message_is_error else DIM_COLOUR
            imgui.push_text_wrap_pos(CONTROLS_WIDTH - 10)
            imgui.text_colored(imgui.ImVec4(*colour), self.message)
            imgui.pop_text_wrap_pos()

    def _remember(self, name: str):
        """Record the last widget's rectangle (window pixels) for the trace's layout."""
        from imgui_bundle import imgui

        low, high = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        self.layout[name] = [low.x, low.y, high.x, high.y]

    def _presets(self):
        from imgui_bundle import imgui

        current = next((name for name, p in PRESETS.items() if p == self.scene.params),
                       "(custom)")
        imgui.set_next_item_width(200)
        if imgui.begin_combo("preset", current):
            for name, params in PRESETS.items():
                if imgui.selectable(name, name == current)[0]:
                    self.scene = dataclasses.replace(self.scene, params=params)
                    self.seed_text = str(params.seed)
            imgui.end_combo()
        self._remember("preset")

    def _parameter(self, name: str):
        from imgui_bundle import imgui

        low, high, logarithmic = SLIDER_RANGES[name]
        value = getattr(self.scene.params, name)
        flags = imgui.SliderFlags_.logarithmic if logarithmic else 0
        imgui.set_next_item_width(230)
        moved, slid = imgui.slider_float(f"##{name}", value, low, high, "%.4g", flags)
        self._remember(name)
        imgui.same_line()
        imgui.set_next_item_width(90)
        typed, entered = imgui.input_double(f"{name}##typed", value, 0.0, 0.0, "%.6g",
                                           imgui.InputTextFlags_.enter_returns_true)
        self._remember(f"{name}-typed")
        if moved:
            self.set_params(**{name: slid})
        elif typed:
            self.set_params(**{name: entered})

    def _seed(self):
        from imgui_bundle import imgui

        imgui.set_next_item_width(230)
        flags = imgui.InputTextFlags_.chars_decimal | imgui.InputTextFlags_.enter_returns_true
        entered, self.seed_text = imgui.input_text("##seed", self.seed_text, flags)
        if entered:
            self._apply_seed(self.seed_text)
        imgui.same_line()
        if imgui.button("Generate"):
            self.set_params(seed=random_seed())
        self._remember("generate")
        imgui.same_line()
        imgui.text("seed")

    def _apply_seed(self, text: str):
        if not text.strip().isdigit():
            self._say(f"--seed: expected an integer 0 … {SEED_MAX}, got {text!r}", error=True)
            return
        self.set_params(seed=int(text))

    def _view_controls(self):
        from imgui_bundle import imgui

        log = self.scene.spectrum_scale == "log"
        changed, log = imgui.checkbox("log spectra (3 decades)", log)
        self._remember("log")
        if changed:
            self.scene = dataclasses.replace(self.scene, spectrum_scale="log" if log else "linear")
        if self.options.shader:
            _, self.show_noise = imgui.checkbox("show the noise instead of the shader",
                                                self.show_noise)
            if self.programs.user and self.programs.user.animated:
                imgui.same_line()
                _, self.shader_source.paused = imgui.checkbox("pause",
                                                              self.shader_source.paused)
        cx, cy = self.scene.center
        imgui.text(f"centre {cx:.6g}, {cy:.6g} px   zoom {self.scene.zoom:.4g}")
        imgui.same_line()
        if imgui.small_button("reset view"):
            self.scene = dataclasses.replace(self.scene, center=(0.0, 0.0), zoom=1.0)
        imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), "drag the noise to pan, wheel to zoom")

    def _export(self):
        from imgui_bundle import imgui

        imgui.set_next_item_width(170)
        _, self.export_path = imgui.input_text("##export", self.export_path)
        imgui.same_line()
        imgui.set_next_item_width(110)
        if imgui.begin_combo("##exportview", self.export_view):
            for view in VIEWS:
                if imgui.selectable(view, view == self.export_view)[0]:
                    self.export_view = view
            imgui.end_combo()
        imgui.same_line()
        _, self.export_raw = imgui.checkbox("raw", self.export_raw)
        imgui.same_line()
        if imgui.button("Export"):
            self.export()
        self._remember("export")

    def export(self):
        """Write the current view with its metadata, as ``gabor render`` would."""
        from ..api import export
        from ..io.images import Output

        start = time.perf_counter()
        scene = dataclasses.replace(self.scene, view=self.export_view)
        try:
            output = Output(Path(self.export_path).expanduser(), raw=self.export_raw)
            height, width = export(scene, output, self.programs.backend)
        except (ParamError, OSError) as error:
            self._say(f"export: {error}", error=True)
            return
        finally:
            self.screen.use()
        self._say(f"wrote {output.path} ({width}×{height} {scene.view}, "
                  f"{time.perf_counter() - start:.2f} s)")
        self.trace("export", path=str(output.path.resolve()), view=scene.view)

    # --- readouts ---------------------------------------------------------------------

    def _readouts(self):
        from imgui_bundle import imgui

        imgui.separator()
        self._update_readouts()
        sigma = self.scene.params.sigma
        measured = "…" if self.stats is None else f"{self.stats[0]:.5g} ({self.stats[1]})"
        imgui.text(f"σ closed form {sigma:.5g}   measured std {measured}")
        if not self.noise_source.enabled:
            imgui.text_colored(imgui.ImVec4(*DIM_COLOUR),
                               "the noise is hidden behind the shader: tick 'show the noise'\n"
                               "for its measured readouts")
        frame_ms = 1e3 / self.fps() if self.fps() else 0.0
        imgui.text(f"frame {frame_ms:.1f} ms ({self.fps():.1f} fps)   drawing "
                   f"{self.live.drawing * 1e3:.1f} of {self.live.preview_budget * 1e3:.0f} ms")
        imgui.text_colored(imgui.ImVec4(*DIM_COLOUR), self._resolution_status())
        self._histogram_plot()
        self._profile_plot()
        self._errors()

    def _resolution_status(self) -> str:
        if self.live.complete():
            return "full resolution"
        if self.live.progress() == 0.0:
            return f"preview at 1/{self.live.factor} resolution"
        return f"refining: {100 * self.live.progress():.0f} %"

    def _update_readouts(self):
        panel = self.live.panels["noise"]
        if not self.noise_source.enabled or panel.version == self.readout_version:
            return
        if not (panel.complete or panel.rows == 0) or panel.current() is None:
            return
        self.readout_version = panel.version
        values, scene = panel.current()
        self.stats = (float(values.std()), f"{scene.width}×{scene.height}",
                      histogram(values, scene.params))
        self.profile = spectrum_profile(panel.image, panel.scene) if panel.complete else None

    def _histogram_plot(self):
        from imgui_bundle import imgui, implot

        if self.stats is None or not self.noise_source.enabled:
            return
        hist = self.stats[2]
        if implot.begin_plot("values against N(0, σ²)", imgui.ImVec2(-1, 210)):
            implot.setup_axes("N", "density", implot.AxisFlags_.auto_fit,
                              implot.AxisFlags_.auto_fit)
            width = float(hist.centres[1] - hist.centres[0])
            implot.plot_bars("measured", hist.centres, hist.density, width)
            implot.plot_line("N(0, σ²)", hist.centres, hist.normal)
            implot.end_plot()

    def _profile_plot(self):
        from imgui_bundle import imgui, implot

        if not self.noise_source.enabled:
            return
        if implot.begin_plot("radial profile of the periodogram", imgui.ImVec2(-1, 210)):
            implot.setup_axes("cycles/px", "power", implot.AxisFlags_.auto_fit,
                              implot.AxisFlags_.auto_fit)
            if self.scene.spectrum_scale == "log":
                implot.setup_axis_scale(implot.ImAxis_.y1, implot.Scale_.log10)
            if self.profile is not None:
                keep = np.isfinite(self.profile.measured) & (self.profile.measured > 0)
                r = self.profile.radius[keep]
                implot.plot_line("periodogram", r, self.profile.measured[keep],
                                 implot.Spec(marker=implot.Marker_.circle, marker_size=2.5))
                implot.plot_line("closed form", r, self.profile.expected[keep])
            implot.end_plot()

    def _errors(self):
        from imgui_bundle import imgui

        for name, error in self.programs.errors.items():
            kept = "the last good image stays" if name != "user" or self.programs.user \
                else "nothing to show yet"
            lines = error.splitlines()
            shown = "\n".join(lines[:ERROR_LINES] + ["…"] * (len(lines) > ERROR_LINES))
            imgui.push_text_wrap_pos(CONTROLS_WIDTH - 10)
            imgui.text_colored(imgui.ImVec4(*ERROR_COLOUR),
                               f"{name} shader does not compile ({kept}):\n{shown}")
            imgui.pop_text_wrap_pos()

    # --- panels -----------------------------------------------------------------------

    def _slots(self) -> list[list[str]]:
        top_right = "noise" if self.show_noise else "user"
        return [[top_right if view == "noise" else view for view in row] for row in PANEL_LAYOUT]

    def _panels(self):
        from imgui_bundle import imgui

        avail = imgui.get_content_region_avail()
        spacing = imgui.get_style().item_spacing
        label = imgui.get_text_line_height_with_spacing()
        width, height = self.scene.size
        scale = min((avail.x - spacing.x) / (2 * width),
                    (avail.y - 2 * (label + spacing.y)) / (2 * height))
        size = imgui.ImVec2(max(1.0, width * scale), max(1.0, height * scale))
        for row in self._slots():
            imgui.begin_group()
            for column, name in enumerate(row):
                if column:
                    imgui.same_line()
                imgui.begin_group()
                self._panel(name, size)
                imgui.end_group()
            imgui.end_group()

    def _panel(self, name: str, size):
        from imgui_bundle import imgui

        panel = self.live.panels.get(name)
        imgui.text(self._label(name, panel))
        self._refresh_texture(name, panel)
        corner = imgui.get_cursor_screen_pos()
        if name in self.textures.textures:
            imgui.image(self.textures.ref(name), size)
        else:
            imgui.dummy(size)
        self._remember(name)
        if name in ("noise", "user"):
            imgui.set_cursor_screen_pos(corner)
            imgui.invisible_button(f"##drag-{name}", size)
            self._pan_and_zoom(corner, size)

    def _label(self, name: str, panel) -> str:
        text = LABELS.get(name) or f"shader: {self.options.shader.name}"
        if panel is None or panel.scene is None:
            return text
        if panel.complete:
            return f"{text} — {panel.scene.width}×{panel.scene.height}"
        if panel.rows:
            return f"{text} — refining {100 * panel.rows // panel.scene.height} %"
        return f"{text} — preview 1/{panel.factor}"

    def _refresh_texture(self, name: str, panel):
        if panel is None or panel.current() is None:
            return
        key = (panel.version, self.scene.spectrum_scale)
        if self.shown.get(name) == key:
            return
        values, scene = panel.current()
        self.textures.update(name, pixels_of(values, dataclasses.replace(
            scene, spectrum_scale=self.scene.spectrum_scale)))
        self.shown[name] = key

    def _pan_and_zoom(self, corner, size):
        """Drag pans, the wheel zooms about the pointer; iMouse follows the pointer."""
        from imgui_bundle import imgui

        io = imgui.get_io()
        per_display = self.scene.width / size.x  # output pixels per display pixel
        dragging = imgui.is_item_active() and not imgui.is_item_activated()  # not the jump in
        if dragging and (io.mouse_delta.x or io.mouse_delta.y):
            self.scene = pan(self.scene, (io.mouse_delta.x * per_display,
                                          io.mouse_delta.y * per_display))
        u = (io.mouse_pos.x - corner.x) / size.x
        v = 1.0 - (io.mouse_pos.y - corner.y) / size.y
        if imgui.is_item_hovered() and io.mouse_wheel:
            offset = ((u - 0.5) * self.scene.width, (v - 0.5) * self.scene.height)
            self.scene = zoom_about(self.scene, offset, io.mouse_wheel)
        self._pointer(u, v)

    def _pointer(self, u: float, v: float):
        from imgui_bundle import imgui

        source = self.shader_source if self.options.shader else None
        if source is None:
            return
        _, _, cu, cv = source.pointer
        if imgui.is_item_activated():
            cu, cv = u, v
        if imgui.is_item_active():
            source.pointer = (u, v, abs(cu), abs(cv))
        elif cu > 0:
            source.pointer = (*source.pointer[:2], -abs(cu), -abs(cv))

    # --- running ----------------------------------------------------------------------

    def runner_params(self):
        from imgui_bundle import hello_imgui

        params = hello_imgui.RunnerParams()
        params.app_window_params.window_title = TITLE
        params.app_window_params.window_geometry.size = self.options.window_size
        params.app_window_params.restore_previous_geometry = False
        params.ini_disable = True
        params.imgui_window_params.default_imgui_window_type = (
            hello_imgui.DefaultImGuiWindowType.no_default_window)
        params.imgui_window_params.background_color = BACKGROUND
        params.fps_idling.enable_idling = self.options.idling
        params.callbacks.post_init = self.post_init
        params.callbacks.show_gui = self.show_gui
        params.callbacks.before_exit = self.before_exit
        return params

    def request_stop(self, *_):
        self.stop_requested = True


class NoDisplay(RuntimeError):
    """There is no display to open the window on."""


def check_display():
    """NoDisplay on Linux without DISPLAY or WAYLAND_DISPLAY (GLFW would only assert)."""
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                 or os.environ.get("WAYLAND_DISPLAY")):
        raise NoDisplay("the preview window needs a display and DISPLAY is not set (headless: "
                        "'Xvfb :99 -screen 0 1600x1000x24 &' and DISPLAY=:99)")


def run_preview(options: PreviewOptions) -> App:
    """Open the window and run it until it is closed, `options.frames` have been drawn, or
    SIGTERM/SIGINT arrives; then save the screenshot if asked. Returns the App."""
    from imgui_bundle import hello_imgui, immapp

    check_display()
    app = App(options)
    previous = {sig: signal.signal(sig, app.request_stop) for sig in (signal.SIGTERM,
                                                                       signal.SIGINT)}
    try:
        immapp.run(app.runner_params(), immapp.AddOnsParams(with_implot=True))
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if options.screenshot:
        from ..io.images import write_picture

        write_picture(options.screenshot, hello_imgui.final_app_window_screenshot())
    return app
