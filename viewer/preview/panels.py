"""The preview window's right side: the four panels of the report's figure (a user shader
takes the noise's place), each labelled with its resolution, shown from moderngl textures;
drag the noise panel to pan, turn the wheel over it to zoom; the user shader's pointer
(iMouse) follows the mouse over it.

The drawing functions read and write the App (viewer.preview.app) they are given: its
scene, its textures, its live panels. Imported by viewer.preview.app, when a window opens,
and by the tests for ``pixels_of``, ``zoom_about`` and ``pan``: it imports imgui; it must
not import viewer.preview.app (the App comes as an argument).
"""

from __future__ import annotations

import dataclasses
import os

import numpy as np
from imgui_bundle import imgui

from ..core.image import channels, colormap
from ..core.image.display import colour_blur, display_value
from ..core.model.scene import PANEL_LAYOUT, Scene
from ..pipeline.picture import blurs
from .live import pinned_period
from .sources import blender_shown

ZOOM_STEP = 1.15  # zoom factor per wheel notch
LABELS = {"kernel": "kernel", "noise": "noise", "kernel-spectrum": "kernel spectrum",
          "noise-spectrum": "noise spectrum (spectral sums)",
          "repeat": "noise, one period 2×2", "plane": "plane (perspective)",
          "mesh": "mesh (3-D)"}
MOVABLE = ("noise", "user", "repeat")  # the panels that pan and zoom
ORBIT_STEP = 0.25  # degrees of yaw or pitch per display pixel dragged on the plane panel
PITCH_MIN = 0.5  # degrees below the horizon the drag and the slider go down to
DISTANCE_RANGE = (1.05, 1e4)  # the mesh panel's wheel keeps the camera's distance here (radii)


def pixels_of(values: np.ndarray, scene: Scene, colourize=None, blur=None) -> np.ndarray:
    """uint8 pixels of a panel, as ``gabor render`` writes them to an 8-bit PNG: display
    values of raw data (docs/spec.md §2–4), through the scene's colour map by
    ``colourize(shown, stops, blur)`` (a backend's) unless grey, blurred as a file's
    (`blur`: viewer.pipeline.picture.blurs; None: display.colour_blur); a user shader's RGB
    as it is.

    Quantised as the PNG writer does: round(clip(v) · 255).
    """
    if values.dtype == np.uint8:
        return values
    if scene.coloured:  # a colour design's channel noises, mixed as its file's (§7)
        return np.rint(channels.mix(values, scene) * 255.0).astype(np.uint8)
    shown = display_value(values, scene)
    if colourize is not None and not colormap.is_grey(scene.colormap):
        shown = colourize(shown, scene.colormap, colour_blur(scene) if blur is None else blur)
    return np.rint(np.clip(shown, 0.0, 1.0) * 255.0).astype(np.uint8)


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

    def read(self, name: str) -> np.ndarray:
        """A texture's pixels as written: uint8, H×W×C, row 0 = top."""
        texture = self.textures[name]
        width, height = texture.size
        data = np.frombuffer(texture.read(alignment=1), dtype=np.uint8)
        return data.reshape(height, width, texture.components)

    def ref(self, name: str):
        return imgui.ImTextureRef(self.textures[name].glo)

    def release(self):
        for texture in self.textures.values():
            texture.release()
        self.textures.clear()


def zoom_about(scene: Scene, offset: tuple[float, float], notches: float) -> Scene:
    """`scene` zoomed by ZOOM_STEP per wheel notch, keeping the point at `offset` in place.

    `offset` is the pointer's position from the panel centre in output pixels, y up.
    A tileable scene keeps its period (pinned): zooming moves over one periodic pattern.
    """
    zoom = min(1e6, max(1e-6, scene.zoom * ZOOM_STEP**notches))
    point = [c + o / scene.zoom for c, o in zip(scene.center, offset)]
    return dataclasses.replace(scene, zoom=zoom, period=pinned_period(scene),
                               center=tuple(p - o / zoom for p, o in zip(point, offset)))


def pan(scene: Scene, drag: tuple[float, float]) -> Scene:
    """`scene` moved so that its image follows a drag of (dx, dy) output pixels, y down."""
    cx, cy = scene.center
    return dataclasses.replace(scene, center=(cx - drag[0] / scene.zoom,
                                              cy + drag[1] / scene.zoom))


def orbit(scene: Scene, drag: tuple[float, float]) -> Scene:
    """The plane view's camera turned by a drag of (dx, dy) display pixels, y down:
    ORBIT_STEP degrees of yaw per pixel right (the view turns with the pointer, yaw within
    [−180, 180)) and of pitch per pixel down (pitch within [PITCH_MIN, 90])."""
    yaw = (scene.yaw - ORBIT_STEP * drag[0] + 180.0) % 360.0 - 180.0
    pitch = min(90.0, max(PITCH_MIN, scene.pitch + ORBIT_STEP * drag[1]))
    return dataclasses.replace(scene, yaw=yaw, pitch=pitch)


def lift(scene: Scene, notches: float) -> Scene:
    """The plane view's camera lowered by ZOOM_STEP per wheel notch up (closer to the
    ground, the pattern looks larger), raised per notch down, within [1e-3, 1e6] px (at
    most 100 notches at once)."""
    factor = ZOOM_STEP ** min(100.0, max(-100.0, -notches))
    height = min(1e6, max(1e-3, scene.camera_height * factor))
    return dataclasses.replace(scene, camera_height=height)


def turn(scene: Scene, drag: tuple[float, float]) -> Scene:
    """The mesh view's orbit camera turned by a drag of (dx, dy) display pixels, y down:
    ORBIT_STEP degrees of azimuth per pixel (yaw within [−180, 180); dragging right turns
    the mesh right) and of elevation per pixel down (pitch within [−90, 90])."""
    yaw = (scene.yaw - ORBIT_STEP * drag[0] + 180.0) % 360.0 - 180.0
    pitch = min(90.0, max(-90.0, scene.pitch + ORBIT_STEP * drag[1]))
    return dataclasses.replace(scene, yaw=yaw, pitch=pitch)


def approach(scene: Scene, notches: float) -> Scene:
    """The mesh view's camera ZOOM_STEP times closer per wheel notch up, farther per notch
    down, within DISTANCE_RANGE bounding radii."""
    factor = ZOOM_STEP ** min(100.0, max(-100.0, -notches))
    low, high = DISTANCE_RANGE
    return dataclasses.replace(scene, distance=min(high, max(low, scene.distance * factor)))


def draw(app):
    """The panels in two rows, as large as the space left of the controls allows."""
    avail = imgui.get_content_region_avail()
    spacing = imgui.get_style().item_spacing
    label = imgui.get_text_line_height_with_spacing()
    width, height = app.scene.size
    scale = min((avail.x - spacing.x) / (2 * width),
                (avail.y - 2 * (label + spacing.y)) / (2 * height))
    size = imgui.ImVec2(max(1.0, width * scale), max(1.0, height * scale))
    for row in _slots(app):
        imgui.begin_group()
        for column, name in enumerate(row):
            if column:
                imgui.same_line()
            imgui.begin_group()
            _panel(app, name, size, scale)
            imgui.end_group()
        imgui.end_group()


def noise_slot(app) -> str:
    """The panel in the noise's place: the noise, its 2×2 repeat view, the plane view or
    the user shader."""
    if not app.show_noise:
        return "user"
    if app.plane_source.enabled:
        return "plane"
    if app.mesh_source.enabled:
        return "mesh"
    return "repeat" if app.repeat_source.enabled else "noise"


def _slots(app) -> list[list[str]]:
    top_right = noise_slot(app)
    return [[top_right if view == "noise" else view for view in row] for row in PANEL_LAYOUT]


def _panel(app, name: str, size, scale: float):
    panel = app.live.panels.get(name)
    imgui.text(fitted(_label(app, name, panel) + f"   (shown ×{scale:.2f})", size.x))
    _refresh_texture(app, name, panel)
    corner = imgui.get_cursor_screen_pos()
    if name in app.textures.textures:
        imgui.image(app.textures.ref(name), size)
    else:
        imgui.dummy(size)
    app.remember(name)
    if name in MOVABLE or name in ("plane", "mesh"):
        imgui.set_cursor_screen_pos(corner)
        imgui.invisible_button(f"##drag-{name}", size)
        handler = {"plane": _orbit, "mesh": _orbit_mesh}.get(name, _pan_and_zoom)
        handler(app, corner, size)


def fitted(text: str, width: float) -> str:
    """`text` cut (with …) to `width` pixels, so a long label never pushes the next panel."""
    if imgui.calc_text_size(text).x <= width:
        return text
    while len(text) > 1 and imgui.calc_text_size(text + "…").x > width:
        text = text[:-1]
    return text + "…"


def kernel_note(scene: Scene) -> str:
    """What the kernel panel shows of noises whose kernels vary: one of them; at dim 3 the
    3-D kernel through its centre (docs/spec.md §12)."""
    if scene.dim == 3:
        return " (the 3-D kernel's slice through its centre, at the direction)" \
            if scene.params.mode != "band-limited" else " (its slice; mid-range direction)"
    if len(scene.noises) > 1:  # the kernel view sums the layers' kernels as the noise does
        return f" (the {len(scene.noises)} layers' kernels, summed by weight)"
    return MODE_KERNEL_NOTES[scene.params.mode]


MODE_KERNEL_NOTES = {  # what the kernel panel of one noise shows (GaborParams.carrier)
    "anisotropic": "",
    "isotropic": " (one kernel at ω0; each impulse turns its own)",
    "band-limited": " (one kernel at the ranges' middle; each impulse draws its own)",
    "spectrum-table": " (the heaviest atom's kernel; each impulse draws an atom)",
}


def blender_kernel_note(scene: Scene) -> str:
    """What the blender generator's kernel panel shows (docs/spec.md §11): the kernel at the
    Orientation (3-D: its slice through its centre, at the direction); below Anisotropy 1
    each impulse turns its own."""
    where = " (slice z = 0 of the 3-D kernel, at the direction" if scene.blender.dim == 3 \
        else " (at Orientation"
    return where + ("; each impulse turns its own)" if scene.blender.anisotropy < 1.0 else ")")


def _label(app, name: str, panel) -> str:
    text = LABELS.get(name) or f"shader: {os.path.basename(app.options.shader)}"
    shown = blender_shown(app.scene, name)
    if shown == "kernel":
        text = f"Blender node: kernel{blender_kernel_note(app.scene)}"
    elif shown is not None:
        text = f"Blender node: {shown.capitalize()}{' (output)' if name == 'noise' else ''}"
    elif name == "kernel":
        text += kernel_note(app.scene)
    if app.scene.colour is not None and name in ("kernel", "kernel-spectrum", "noise-spectrum"):
        text += ": channel 0's, grey"  # a colour design's (docs/spec.md §7)
    if panel is None or panel.scene is None:
        return text
    if panel.complete:
        return f"{text} — {panel.scene.width}×{panel.scene.height}"
    if panel.rows:
        return f"{text} — refining {100 * panel.rows // panel.scene.height} %"
    return f"{text} — preview 1/{panel.factor}"


def _refresh_texture(app, name: str, panel):
    """Rewrite the panel's texture when its image, the spectrum scale or the colour map has
    changed; the repeat view shows its period 2×2."""
    if panel is None or panel.current() is None:
        return
    key = (panel.version, app.scene.spectrum_scale, app.scene.colormap)
    if app.shown.get(name) == key:
        return
    values, scene = panel.current()
    if name == "repeat":
        values = np.tile(values, (2, 2))
    shown = dataclasses.replace(scene, spectrum_scale=app.scene.spectrum_scale,
                                colormap=app.scene.colormap)
    blur = blurs(shown, app.programs.backend) if shown.view == "plane" else None
    app.textures.update(name, pixels_of(values, shown, app.programs.backend.colourize, blur))
    app.screen.use()  # the colour pass drew into a framebuffer of its own
    app.shown[name] = key


def _pan_and_zoom(app, corner, size):
    """Drag pans, the wheel zooms about the pointer; iMouse follows the pointer."""
    io = imgui.get_io()
    per_display = app.scene.width / size.x  # output pixels per display pixel
    dragging = imgui.is_item_active() and not imgui.is_item_activated()  # not the jump in
    if dragging and (io.mouse_delta.x or io.mouse_delta.y):
        app.adopt(lambda: pan(app.scene, (io.mouse_delta.x * per_display,
                                          io.mouse_delta.y * per_display)))
    u = (io.mouse_pos.x - corner.x) / size.x
    v = 1.0 - (io.mouse_pos.y - corner.y) / size.y
    if imgui.is_item_hovered() and io.mouse_wheel:
        offset = ((u - 0.5) * app.scene.width, (v - 0.5) * app.scene.height)
        app.adopt(lambda: zoom_about(app.scene, offset, io.mouse_wheel))
    _pointer(app, u, v)


def _orbit(app, corner, size):
    """On the plane panel drag turns the camera (yaw, pitch), the wheel lifts it."""
    _camera_input(app, orbit, lift)


def _orbit_mesh(app, corner, size):
    """On the mesh panel drag orbits the camera (yaw, pitch), the wheel moves it closer."""
    _camera_input(app, turn, approach)


def _camera_input(app, drag, wheel):
    """The panel's mouse: a drag of the item → drag(scene, (dx, dy)), the wheel over it →
    wheel(scene, notches)."""
    io = imgui.get_io()
    dragging = imgui.is_item_active() and not imgui.is_item_activated()
    if dragging and (io.mouse_delta.x or io.mouse_delta.y):
        app.adopt(lambda: drag(app.scene, (io.mouse_delta.x, io.mouse_delta.y)))
    if imgui.is_item_hovered() and io.mouse_wheel:
        app.adopt(lambda: wheel(app.scene, io.mouse_wheel))


def _pointer(app, u: float, v: float):
    """The user shader's iMouse (panel units): where the button is held, and where it went
    down, positive while held and negated once released."""
    source = app.shader_source if app.options.shader else None
    if source is None:
        return
    _, _, cu, cv = source.pointer
    if imgui.is_item_activated():
        cu, cv = u, v
    if imgui.is_item_active():
        source.pointer = (u, v, abs(cu), abs(cv))
    elif cu > 0:
        source.pointer = (*source.pointer[:2], -abs(cu), -abs(cv))
