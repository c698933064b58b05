"""The preview window's panel sources (docs/spec.md §8, §14): what each panel of
viewer.preview.live draws — a view of the scene with the programs' GLRenderer, the 2×2 repeat
of a tileable scene, the plane and the mesh views, the user shader — the key of what its
image depends on (scenes with equal keys give equal images) and its work per pixel for the
cost model. No UI and no GL context of its own: sources draw through the programs.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..core.blender import node as blender
from ..core.image import layers, signals
from ..core.blender.node import IMPULSES, OUTPUTS
from ..core.model.scene import CAMERA_KEYS, MESH_KEYS, SIGNAL_VIEWS, Scene, work_per_pixel
from ..gl.uniforms import Inputs
from ..pipeline.picture import picture


def blender_shown(scene: Scene, view: str) -> str | None:
    """What panel `view` shows of a --generator blender scene (docs/spec.md §11): the noise
    panel the chosen output, the kernel panel the node's kernel, the spectrum panels the two
    other outputs — each output once; None for another view or an l09 scene."""
    if not scene.model.node:
        return None
    others = [name for name in OUTPUTS if name != scene.signal]
    return {"noise": scene.signal, "kernel": "kernel", "kernel-spectrum": others[0],
            "noise-spectrum": others[1]}.get(view)


def view_key(scene: Scene, view: str) -> tuple:
    """What the image of `view` depends on: scenes with equal keys give equal images.

    Every noise of the scene counts (a layered scene: each layer and its weight). The kernel
    ignores the seed, mode, impulses and centre but not the carrier it shows (band-limited:
    the middle of the ranges); the kernel spectrum also ignores the zoom; the noise spectrum
    sums the impulses of the cells around each layer's centre cell, so panning within a cell
    leaves it alone; the grid (tileable, its period) changes the noise views;
    spectrum_scale and the colour map only change the display. The plane view also depends
    on the camera (viewer.core.model.scene.CAMERA_KEYS), not on the zoom.
    A filtered scene's images also depend on the filter and, through its footprint, on
    the zoom; the noise and plane views on the signal (docs/spec.md §10).
    """
    if scene.model.node:
        shown = blender_shown(scene, view) or scene.signal  # an output, or the kernel
        return ("blender", view, scene.size, scene.blender, shown, scene.center, scene.zoom)
    signal = (scene.signal, scene.profile, scene.duty) if view in SIGNAL_VIEWS else ()
    return (*_view_key(scene, view), *((scene.filter_width, scene.zoom) if scene.filter else ()),
            *signal, *solid_key(scene))


def solid_key(scene: Scene) -> tuple:
    """What a dim-3 scene's images also depend on (docs/spec.md §12): the slice, the
    direction and the elevations; nothing at dim 2."""
    if scene.dim != 3:
        return ()
    return (scene.z, scene.direction, scene.elevation_min, scene.elevation_max)


def _view_key(scene: Scene, view: str) -> tuple:
    kernels = tuple((w, p.K, p.a, *p.carrier) for w, p in scene.noises)
    if view == "kernel":
        return (view, scene.size, kernels, scene.zoom)
    if view == "kernel-spectrum":
        return (view, scene.size, kernels, scene.fmax)
    noises = tuple((w, dataclasses.astuple(p)) for w, p in scene.noises)
    grid = (scene.tileable, scene.tile_period if scene.tileable else None)
    if view == "noise-spectrum":
        cells = tuple(part.anchor().cell for _, part in layers.components(scene))
        return (view, scene.size, noises, grid, cells, scene.spectrum_window, scene.fmax)
    if view == "plane":
        return (view, scene.size, noises, scene.center, camera_of(scene), scene.colour)
    if view == "mesh":  # its pixels are the shaded colours (MeshSource)
        return (view, scene.size, noises, tuple(getattr(scene, k) for k in MESH_KEYS),
                scene.yaw, scene.pitch, scene.fov, scene.direction, scene.colormap, scene.colour)
    return (view, scene.size, noises, grid, scene.center, scene.zoom, scene.colour)


def camera_of(scene: Scene) -> tuple:
    """The plane view's camera: height (noise px), pitch, fov and yaw (degrees)."""
    return tuple(getattr(scene, key) for key in CAMERA_KEYS)


def scene_work(scene: Scene) -> float:
    """Impulses a pixel of the scene's view tests, summed over its layers."""
    if scene.model.node:
        return IMPULSES * 3 ** scene.blender.dim
    return sum(work_per_pixel(part) for _, part in layers.components(scene))


class ViewSource:
    """A panel drawing one view of docs/spec.md §4 with the programs' current GLRenderer:
    the whole design (every layer, summed as viewer.core.image.layers does for ``gabor render``).

    `enabled` false takes it off the schedule (the window hides the noise behind a shader).
    """

    finishing = False  # True: its previews leave out a final pass that refinement adds (draw's final)

    def __init__(self, view: str, programs):
        self.name, self.view, self.programs = view, view, programs
        self.enabled = True

    def available(self) -> bool:
        return self.enabled

    def frame(self, scene: Scene) -> Scene:
        shown = blender_shown(scene, self.view)
        if shown == "kernel":  # a blender scene draws the noise view only: the kernel is drawn
            return scene       # from it (draw)
        if shown is not None:
            return dataclasses.replace(scene, view="noise", signal=shown)
        return dataclasses.replace(scene, view=self.view)

    def key(self, scene: Scene) -> tuple:
        return (self.programs.generations["previewer"], *view_key(scene, self.view))

    def work(self, scene: Scene) -> float:
        return scene_work(scene)

    def draw(self, scene: Scene, first: int, stop: int) -> np.ndarray:
        if blender_shown(scene, self.view) == "kernel":
            return blender.kernel(scene, rows=(first, stop - first))
        if scene.model.node:
            return self.programs.backend.blender_rows(scene, first, stop)
        renderer = self.programs.renderer
        if scene.coloured:  # a colour design: its channels' noises, rows × W × 3 (§7)
            return np.stack([layers.combine(part, lambda one, _: renderer.render_rows(
                one, first, stop)) for part in scene.channels], axis=-1)
        raw = layers.combine(scene, lambda part, _: renderer.render_rows(part, first, stop))
        return signals.apply(raw, scene, first)  # the scene's signal (docs/spec.md §10)


def repeat_scene(scene: Scene) -> Scene:
    """One period of a tileable scene at half the panel's size, to be shown 2×2: W/2 × H/2
    output pixels spanning the period (zoom (W/2) / period), so copies meet at the seams."""
    px, py = scene.tile_period
    width, height = max(1, scene.width // 2), max(1, scene.height // 2)
    return dataclasses.replace(scene, view="noise", width=width, height=height,
                               zoom=width / px, period=(px, py))


class RepeatSource(ViewSource):
    """The noise panel's 2×2 repeat view of a tileable scene: one period, drawn once (the
    panel shows it tiled). The window enables it while the repeat box is ticked."""

    def __init__(self, programs):
        super().__init__("noise", programs)
        self.name, self.enabled = "repeat", False

    def frame(self, scene: Scene) -> Scene:
        return repeat_scene(scene)

    def key(self, scene: Scene) -> tuple:
        return (self.programs.generations["previewer"], *view_key(repeat_scene(scene), "noise"))


class PlaneSource(ViewSource):
    """The noise panel's perspective view (the ``plane`` view of docs/spec.md §4, the
    scene's camera). The window enables it while its plane box is ticked; the plane is
    not tileable, so a tileable scene keeps the flat noise."""

    def __init__(self, programs):
        super().__init__("plane", programs)
        self.enabled = False


class MeshSource(ViewSource):
    """The noise panel's 3-D view (the ``mesh`` view of docs/spec.md §13: the scene's mesh
    through its orbit camera): uint8 pixels as ``gabor render`` writes them to an 8-bit PNG,
    shaded and colour-mapped. Drawn whole once per key (the mesh passes draw whole images)
    and cut into the rows the scheduler asks for. `meshes` reads what --mesh names
    (viewer.io.mesh.load_mesh). The window enables it while its mesh box is ticked."""

    finishing = True  # previews leave out the edge pass; refinement draws it once still

    def __init__(self, programs, meshes):
        super().__init__("mesh", programs)
        self.enabled, self.meshes, self._drawn = False, meshes, (None, None)
        self._raw = (None, None)  # (key, raw values) of the latest render: the edge pass's too

    def work(self, scene: Scene) -> float:
        return scene_work(self.frame(scene))

    def draw(self, scene: Scene, first: int, stop: int, final: bool = True) -> np.ndarray:
        """Rows of the picture; `final` false (a preview): without the edge pass. A full-size
        preview's raw values are kept for the final picture, which adds the edge pass alone."""
        key = self.key(scene)
        if self._drawn[0] != (key, final):
            backend = self.programs.backend
            if self._raw[0] != key:
                self._raw = (key, mesh_raw(backend, scene, self.meshes))
            self._drawn = ((key, final), quantised(picture(self._raw[1], scene, backend,
                                                           edges=final)))
        return self._drawn[1][first:stop]


def mesh_raw(backend, scene: Scene, meshes) -> np.ndarray:
    """The mesh view's raw values of `scene`, by `backend` (GL) with the window's meshes."""
    backend.meshes = meshes
    return backend.render_scene(scene)


def quantised(shown: np.ndarray) -> np.ndarray:
    """A picture as 8-bit pixels, quantised as the PNG writer does."""
    return np.rint(np.clip(shown, 0.0, 1.0) * 255.0).astype(np.uint8)


def mesh_pixels(backend, scene: Scene, meshes, edges: bool = True) -> np.ndarray:
    """The mesh view of `scene` as 8-bit pixels (H×W grey or H×W×3), by `backend` (GL): its
    file's picture (viewer.pipeline.picture), quantised as the PNG writer does; `edges`
    false: without the edge pass."""
    return quantised(picture(mesh_raw(backend, scene, meshes), scene, backend, edges=edges))


class ShaderSource:
    """A panel drawing the user shader over the noise's frame (RGB rows).

    The window sets `time`, `delta`, `frame` and `pointer` (Shadertoy's iMouse as fractions
    of the panel, origin bottom left) before each step; a shader that reads no time uniform
    is not redrawn when only the time moves, and `paused` stops the clock's effect.
    """

    name = "user"

    def __init__(self, programs):
        self.programs = programs
        self.time, self.delta, self.frame_number = 0.0, 0.0, 0
        self.pointer = (0.0, 0.0, 0.0, 0.0)
        self.paused, self.enabled = False, True

    def available(self) -> bool:
        return self.enabled and self.programs.user is not None

    def frame(self, scene: Scene) -> Scene:
        return dataclasses.replace(scene, view="noise")

    def key(self, scene: Scene) -> tuple:
        moving = self.programs.user.animated and not self.paused
        clock = (self.time, self.frame_number) if moving else ()
        return (self.programs.generations["user"], *view_key(scene, "noise"), self.pointer,
                *clock)

    def work(self, scene: Scene) -> float:
        return work_per_pixel(scene)

    def draw(self, scene: Scene, first: int, stop: int) -> np.ndarray:
        u, v, cu, cv = self.pointer
        mouse = (u * scene.width, v * scene.height, cu * scene.width, cv * scene.height)
        inputs = Inputs(time=self.time, delta=self.delta, frame=self.frame_number, mouse=mouse)
        return self.programs.user.render_rows(scene, first, stop, inputs)
