"""The preview window (``gabor preview``, docs/spec.md §5): Dear ImGui through imgui-bundle's
hello_imgui runner, moderngl drawing into textures that ``imgui.image`` shows.

This module holds the App — the window's state, which its parts read and write — and its
life: set-up, the frame loop (timing, hot reload, the user shader's clock, when to idle and
when to stop), the trace's ready and complete events, and running the window. The parts
draw: viewer.preview.controls (the left column's controls), viewer.preview.plots (its
readouts), viewer.preview.panels (the four panels, pan and zoom); viewer.preview.live
decides what to draw each frame, viewer.preview.watch rebuilds the shaders when their files
change, viewer.preview.trace writes the events.

Imports imgui and moderngl, as do controls, plots and panels (which only this module and
the tests import): viewer.preview loads this module lazily, when a window opens, and
live, sources, watch, trace and style must not import imgui. A face: failures at start raise
(viewer.cli prints them); compile errors while running are shown in the window, which keeps
the last good images.
"""

from __future__ import annotations

import os
import signal
import sys
import time
from collections import deque
from dataclasses import dataclass, replace
from pathlib import Path

import moderngl
from imgui_bundle import hello_imgui, imgui, immapp

from ..core.model.checks import ParamError
from ..core.model.params import Layer
from ..core.model.scene import Scene
from ..io.images import write_picture
from .controls import draw as draw_controls, export as export_current
from ..io.mesh import load_mesh
from .live import Live, frame_budget, refine_budget
from .sources import MeshSource, PlaneSource, RepeatSource, ShaderSource, ViewSource
from .panels import Textures, draw as draw_panels, noise_slot
from .plots import draw as draw_readouts
from .style import BACKGROUND, CONTROLS_WIDTH, WINDOW_SIZE
from .trace import Trace, complete_fields
from .watch import Programs
from .xprobe import wayland_socket_exists, x_server_answers

TITLE = "gabor preview"
READY_FRAME = 3  # the trace's "ready" event (with the widgets' rectangles) after this frame
COMPLETE_WAIT = 120.0  # seconds --screenshot-when complete waits past --frames at most
REFINE_ORDER = ("noise", "repeat", "plane", "mesh", "user", "noise-spectrum", "kernel", "kernel-spectrum")


@dataclass
class PreviewOptions:
    """How to run the window.

    Attributes
    ----------
    scene : Scene
        The starting parameters and frame; width × height is the size of each panel.
    shader : str or os.PathLike, optional
        A user fragment shader shown in the noise panel's place, hot-reloaded.
    frames : int, optional
        Exit after this many frames.
    screenshot : str or os.PathLike, optional
        Save the last frame's window contents here (PNG) on exit.
    panel_screenshot : str or os.PathLike, optional
        Save the noise panel's texture here (PNG) on exit: the pixels as drawn, 1:1 (the
        window shows it scaled), as ``gabor render`` writes them to an 8-bit PNG.
    screenshot_when : str
        ``complete``: after `frames`, keep drawing (at most COMPLETE_WAIT seconds, an
        animated shader held still) until every panel is at full resolution before saving;
        ``frames``: save after `frames` whatever the state.
    screenshot_wait : float
        The most seconds ``complete`` waits past `frames` (COMPLETE_WAIT by default); when
        it passes first the App's `gave_up` is set (the face exits non-zero).
    trace : str or os.PathLike, optional
        Append JSON lines of events (ready with the widgets' rectangles, reload, complete,
        exit) here: for tests and automation.
    export : Path
        The Export button's default file.
    exporter : callable, optional
        ``exporter(scene, output, backend)`` renders a scene and writes it: viewer.api.export,
        handed in by the face that opens the window (the window never imports the API above
        it). Without one the Export button says so.
    automation : callable, optional
        Called with the App at the start of every frame (benchmarks); returns False to stop.
    idling : bool
        Let hello_imgui lower the frame rate while nothing needs drawing.
    """

    scene: Scene = Scene()
    shader: str | os.PathLike | None = None
    frames: int | None = None
    screenshot: str | os.PathLike | None = None
    panel_screenshot: str | os.PathLike | None = None
    screenshot_when: str = "complete"
    screenshot_wait: float = COMPLETE_WAIT
    trace: str | os.PathLike | None = None
    export: Path = Path("gabor-preview.png")
    export_view: str = "panels"
    exporter: object = None
    window_size: tuple = WINDOW_SIZE
    automation: object = None
    idling: bool = True
    fast_path: str = "auto"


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
        self.export_mipmap, self.export_udim = False, ""  # gabor render's --mipmap, --udim
        self.background = None  # the big-texture export running (viewer.preview.background)
        self.layer = 0  # the layer the controls edit (0 without layers)
        self.repeat = False  # tileable: show one period 2×2 in the noise panel's place
        self.plane = self.scene.view == "plane"  # the perspective view in the noise's place
        self.mesh = self.scene.view in ("mesh", "mesh-uv")  # the 3-D mesh view in the noise's place
        self.file_colormap = self.scene.colormap if isinstance(self.scene.colormap, tuple) \
            else None  # a params file's gradient, kept while another map is picked
        self.seed_text = str(self.noise_params.seed)
        self.show_noise = options.shader is None
        self.frame_times, self.overheads = deque(maxlen=60), deque(maxlen=15)
        self.last_frame = None
        self.shown, self.readout_version, self.stats, self.profile = {}, None, None, None
        self.layout, self.completed_versions, self.interacting = {}, None, False
        self.holding = False  # automation (gabor bench --window) holds a control like a hand
        self.started = time.perf_counter()
        self.waiting_since = None  # past `frames`, waiting for the panels to complete
        self.gave_up = False  # the wait passed before every panel was at full resolution

    # --- set-up -----------------------------------------------------------------------

    def post_init(self):
        self.ctx = moderngl.create_context()
        self.screen = self.ctx.detect_framebuffer()
        self.programs = Programs(self.ctx, self.options.shader, fast_path=self.options.fast_path,
                                 cancelled=lambda: self.stop_requested)
        self.noise_source = ViewSource("noise", self.programs)
        self.shader_source = ShaderSource(self.programs)
        self.repeat_source = RepeatSource(self.programs)
        self.plane_source = PlaneSource(self.programs)
        self.mesh_source = MeshSource(self.programs, load_mesh)
        sources = {"noise": self.noise_source, "user": self.shader_source,
                   "repeat": self.repeat_source, "plane": self.plane_source,
                   "mesh": self.mesh_source,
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
        if self.options.panel_screenshot:
            write_picture(self.options.panel_screenshot, self.textures.read(noise_slot(self)))
        if self.background is not None:  # its temporary file goes, the old target stays
            self.background.cancel()
        self.trace("exit", frames=self.frame, fps=self.fps(), complete=self.live.complete())
        self.trace.close()
        self.textures.release()
        self.programs.release()

    # --- the frame --------------------------------------------------------------------

    def show_gui(self):
        self._tick()
        if self.options.automation and self.options.automation(self) is False:
            self.stop_requested = True
        self._poll_shaders()
        self._begin_main_window()
        imgui.begin_child("left", imgui.ImVec2(CONTROLS_WIDTH, 0))
        draw_controls(self)
        self._sync_sources()
        self.interacting = imgui.is_any_item_active() or self.holding
        self.live.step(self.scene, self.interacting, self.focus())
        self.screen.use()
        draw_readouts(self)
        imgui.end_child()
        imgui.same_line()
        imgui.begin_child("panels")
        draw_panels(self)
        imgui.end_child()
        imgui.end()
        self._after_frame(hello_imgui.get_runner_params())

    @staticmethod
    def _begin_main_window():
        """A window over the whole viewport without a background of its own: on llvmpipe,
        imgui's blended full-screen background costs more than the rest of the frame; the GL
        clear colour shows through instead."""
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
        self.live.refine_budget = refine_budget(self.overheads)

    def fps(self) -> float:
        return len(self.frame_times) / sum(self.frame_times) if self.frame_times else 0.0

    def _after_frame(self, runner):
        """The trace's ready and complete events; idle when nothing changes; stop when
        asked or after `options.frames`."""
        if self.frame == READY_FRAME:  # the layout has settled
            self.trace("ready", renderer=self.renderer_name,
                       layout=self.layout, errors=self.programs.errors)
        complete = self.live.complete()
        versions = tuple(p.version for p in self.live.panels.values())
        if complete and self.frame >= READY_FRAME and versions != self.completed_versions:
            self.trace("complete", **complete_fields(self.frame, self.shown_scene(),
                                                     self.live.panels, self.stats))
            self.completed_versions = versions
        animated = self._animated()
        runner.fps_idling.enable_idling = (self.options.idling and complete and not animated
                                           and self.background is None)
        if self.stop_requested or self._frames_done(complete):
            runner.app_shall_exit = True

    def _frames_done(self, complete: bool) -> bool:
        """Whether `options.frames` are drawn — and, for a screenshot taken when complete,
        the panels at full resolution (or COMPLETE_WAIT passed)."""
        frames = self.options.frames
        if frames is None or self.frame < frames:
            return False
        saving = self.options.screenshot or self.options.panel_screenshot
        if complete or not saving or self.options.screenshot_when != "complete":
            return True
        self.shader_source.paused = True  # an animated shader holds still to refine
        if self.waiting_since is None:
            self.waiting_since = time.perf_counter()
        self.gave_up = time.perf_counter() - self.waiting_since >= self.options.screenshot_wait
        return self.gave_up

    def _animated(self) -> bool:
        user = self.programs.user
        return bool(user and user.animated and not self.shader_source.paused
                    and not self.show_noise)

    def shown_scene(self) -> Scene:
        """The scene as the noise panel shows it: the plane view (with its camera) while
        the plane panel is on, else the window's scene."""
        if self.mesh_source.enabled:
            return replace(self.scene, view="mesh")
        return replace(self.scene, view="plane") if self.plane_source.enabled else self.scene

    def _sync_sources(self):
        """Which of noise, its repeat view, the plane view and the user shader is drawn;
        the user shader's clock."""
        shown = self.show_noise or not self.options.shader
        if self.mesh and (refused := mesh_refusal(self.scene)):  # e.g. a spectrum-table noise
            self.mesh = False
            self.say(refused, error=True)
        self.mesh_source.enabled = shown and self.mesh and not self.scene.tileable
        self.plane_source.enabled = (shown and self.plane and not self.scene.tileable
                                     and self.scene.dim == 2 and not self.mesh_source.enabled)
        self.noise_source.enabled = (shown and not self.plane_source.enabled
                                     and not self.mesh_source.enabled)
        self.repeat_source.enabled = (self.repeat and self.scene.tileable
                                      and self.noise_source.enabled)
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
            self.say(f"reloaded {names} ({reload.seconds:.2f} s after the save)")
        else:
            self.say(f"{names} changed: compile errors below", error=True)

    # --- what the parts (and automation) call -----------------------------------------

    def say(self, message: str, error: bool = False):
        """The message line under the controls."""
        self.message, self.message_is_error = message, error

    def focus(self) -> str:
        """The panel the drawing budget goes to first: the one under the pointer (by the
        rectangles of the last frame), else the one in the noise's place. Automation's hand
        holds a slider of the controls column, so its pointer is over no panel."""
        if self.holding:
            return noise_slot(self)
        x, y = imgui.get_io().mouse_pos
        for name, (x0, y0, x1, y1) in self.layout.items():
            if name in self.live.panels and x0 <= x < x1 and y0 <= y < y1:
                return name
        return noise_slot(self)

    def remember(self, name: str):
        """Record the last widget's rectangle (window pixels) for the trace's layout."""
        low, high = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        self.layout[name] = [low.x, low.y, high.x, high.y]

    @property
    def noise_params(self):
        """The parameters the controls edit: the selected layer's, or the scene's."""
        if self.scene.layers:
            return self.scene.layers[self.layer].params
        return self.scene.params

    def set_params(self, **changes):
        """Apply parameter changes to the edited noise, or show why they are invalid (the
        scene stays)."""
        try:
            params = replace(self.noise_params, **changes)
        except ParamError as error:
            self.say(str(error), error=True)
            return
        self.set_noise(params)

    def set_noise(self, params, weight: float | None = None):
        """Replace the edited noise (the selected layer, keeping or setting its weight)."""
        if self.scene.layers:
            layers = list(self.scene.layers)
            old = layers[self.layer]
            layers[self.layer] = Layer(params, old.weight if weight is None else weight)
            self.set_scene(layers=tuple(layers))
        else:
            self.set_scene(params=params)
        self.seed_text = str(self.noise_params.seed)

    def set_scene(self, **changes) -> bool:
        """Apply scene changes, or show why they are invalid (the scene stays)."""
        try:
            self.scene = replace(self.scene, **changes)
        except ParamError as error:
            self.say(str(error), error=True)
            return False
        self.layer = min(self.layer, max(0, len(self.scene.layers) - 1))
        return True

    def adopt(self, make):
        """Take the scene `make()` returns (a pan, a zoom, an orbit), or show why it is
        refused (the scene stays)."""
        try:
            self.scene = make()
        except ParamError as error:
            self.say(str(error), error=True)

    def export(self):
        """Write the current view with its metadata, as ``gabor render`` would."""
        export_current(self)

    # --- running ----------------------------------------------------------------------

    def runner_params(self):
        params = hello_imgui.RunnerParams()
        params.app_window_params.window_title = TITLE
        params.app_window_params.window_geometry.size = self.options.window_size
        params.app_window_params.restore_previous_geometry = False
        params.ini_disable = True
        params.imgui_window_params.default_imgui_window_type = (
            hello_imgui.DefaultImGuiWindowType.no_default_window)
        params.imgui_window_params.background_color = BACKGROUND
        params.fps_idling.enable_idling = self.options.idling
        params.renderer_backend_options.open_gl_options = gl_options()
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
    display, wayland = os.environ.get("DISPLAY"), os.environ.get("WAYLAND_DISPLAY")
    if not sys.platform.startswith("linux") or (wayland and wayland_socket_exists(wayland)):
        return
    if not display or not x_server_answers(display):
        named = f"DISPLAY={display[:80]}" if display else f"WAYLAND_DISPLAY={wayland[:80]}"
        raise NoDisplay(f"no {'X server' if display else 'Wayland compositor'} answers at "
                        f"{named} (start one, e.g. 'Xvfb :99 -screen 0 1600x1000x24 &' and "
                        "DISPLAY=:99)")


def run_preview(options: PreviewOptions) -> App:
    """Open the window and run it until it is closed, `options.frames` have been drawn, or
    SIGTERM/SIGINT/SIGHUP arrives (they only set a flag: nothing raises inside imgui's
    callbacks); then save the screenshot if asked. Returns the App."""
    check_display()
    app = App(options)
    previous = {sig: signal.signal(sig, app.request_stop) for sig in (signal.SIGTERM,
                                                                       signal.SIGINT,
                                                                       signal.SIGHUP)}
    try:
        immapp.run(app.runner_params(), immapp.AddOnsParams(with_implot=True))
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if options.screenshot:
        write_picture(options.screenshot, hello_imgui.final_app_window_screenshot())
    return app


def gl_options():
    """The window's OpenGL: hello_imgui's defaults, but no multisampling. ImGui smooths its
    own edges; hello_imgui's default of 8 samples per pixel makes a CPU renderer shade, blend
    and resolve every frame 8 times over, which leaves the panels little of the frame's
    budget (docs/spec.md §14)."""
    options = hello_imgui.OpenGlOptions()
    options.anti_aliasing_samples = 0
    return options


def mesh_refusal(scene: Scene) -> str | None:
    """Why the mesh view of `scene` cannot be drawn (its ParamError's line), or None: the
    window's mesh box unticks with it as a message (docs/spec.md §8), never an exit."""
    if scene.tileable:
        return None  # the box says so itself, and the flat noise stays
    try:
        replace(scene, view="mesh", mesh=scene.mesh or "sphere")
    except ParamError as error:
        return str(error)
    return None
