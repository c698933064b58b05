"""One interface to the renderers: a backend renders a scene, renders it in bands, and
colours display values. Two implementations — the numpy twin (no OpenGL) and the GL renderer
— are chosen once, at the public entry points (viewer.api), and passed down as objects.

The composite views are built here, the same way for both: ``periodogram`` from the noise
rendered at zoom 2·fmax (so its FFT bins are the spectrum grid of docs/spec.md §1), ``panels`` from
the four views of the report's figure, a layered scene from its layers (viewer.core.image.layers).
Only the single-noise views reach an implementation's ``_draw`` and ``_draw_bands``.

What only some scenes need loads with the first of them (docs/spec.md §14): the numpy twins
(``twin``), the periodogram's FFT (viewer.core.l09.spectrum), the mesh
primitives and the UV bake (``GLBackend.meshes``, ``draw_mesh``), and the GL passes of
meshes, blender and colour maps.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Iterator

import numpy as np

from ..core.blender import node as blender
from ..core.image import colormap, layers, signals
from ..core.model.checks import ParamError
from ..core.model.scene import Scene
from ..core.model.views import MESH_VIEWS, PANEL_LAYOUT

BACKENDS = ("gl", "numpy")
STREAMED_VIEWS = ("noise", "kernel", "kernel-spectrum", "noise-spectrum", "plane")
NUMPY_BAND = 64  # rows per band of the numpy backend


class Backend:
    """What every backend does; subclasses draw single-noise views and colour values."""

    name = ""

    def render_scene(self, scene: Scene, tile: int | None = None, progress=None) -> np.ndarray:
        """Raw values of `scene`: float32, shape (H, W) — (2H, 2W) for ``panels``, row 0 = top."""
        if scene.generator == "blender":
            return np.vstack([rows for _, rows in self._blender_bands(scene, progress)])
        if scene.view == "periodogram":
            from ..core.l09.spectrum import periodogram

            spatial = dataclasses.replace(scene, view="noise", zoom=2.0 * scene.fmax)
            return periodogram(self.render_scene(spatial, tile, progress),
                               scene.taper).astype(np.float32)
        if scene.view == "panels":
            return np.vstack([np.hstack([self.render_scene(dataclasses.replace(scene, view=v),
                                                           tile) for v in row])
                              for row in PANEL_LAYOUT])
        if scene.layers:
            raw = layers.combine(scene, functools.partial(self._draw, tile=tile), progress)
        else:
            raw = self._draw(scene, progress, tile=tile)
        return signals.apply(raw, scene)  # the complex sum's signal (docs/spec.md §10)

    def render_bands(self, scene: Scene, tile: int | None = None,
                     progress=None) -> Iterator[tuple[int, np.ndarray]]:
        """``(top, rows)`` bands of the raw values, top to bottom (rows: float32 (h, W)).

        Only the views of STREAMED_VIEWS come in bands; an image of any size then needs
        memory for one band. Whatever must fail before the first band (no GL context) fails
        here, at the call, not at the first ``next``.
        """
        if scene.view not in STREAMED_VIEWS:
            raise ValueError(f"view {scene.view!r} needs the whole image; use render_scene")
        if scene.generator == "blender":
            return self._blender_bands(scene, progress)
        if scene.layers:
            bands = layers.combine_bands(scene, functools.partial(self._draw_bands, tile=tile),
                                         progress)
        else:
            bands = self._draw_bands(scene, progress, tile=tile)
        return ((top, signals.apply(rows, scene, top)) for top, rows in bands)

    def colourize(self, shown: np.ndarray, stops, blur: float = 0.0) -> np.ndarray:
        """RGB (H×W×3 float32) of display values `shown` (H×W) through a colour map; `blur`
        > 0 looks it up blurred by that standard deviation (colormap.apply_blurred)."""
        raise NotImplementedError

    def _draw(self, scene: Scene, progress=None, tile: int | None = None) -> np.ndarray:
        raise NotImplementedError

    def _draw_bands(self, scene: Scene, progress=None, tile: int | None = None):
        raise NotImplementedError

    def _blender_bands(self, scene: Scene, progress=None):
        """Bands of the blender generator's output ``scene.signal`` (docs/spec.md §11)."""
        raise NotImplementedError


class NumpyBackend(Backend):
    """The float64 numpy twin (viewer.core.l09.reference): no OpenGL needed."""

    name = "numpy"

    def _draw(self, scene, progress=None, tile=None):
        if scene.view in MESH_VIEWS:
            raise ParamError("backend", f"--view {scene.view} draws with OpenGL: use --backend gl")
        return twin(scene).render(scene)

    def _draw_bands(self, scene, progress=None, tile=None):
        for top in range(0, scene.height, NUMPY_BAND):
            count = min(NUMPY_BAND, scene.height - top)
            yield top, twin(scene).render(scene, rows=(top, count))
            if progress:
                progress((top + count) / scene.height)

    def _blender_bands(self, scene, progress=None):
        for top in range(0, scene.height, NUMPY_BAND):
            count = min(NUMPY_BAND, scene.height - top)
            yield top, blender.render(scene, rows=(top, count))
            if progress:
                progress((top + count) / scene.height)

    def colourize(self, shown, stops, blur=0.0):
        if blur > 0.0:
            return colormap.apply_blurred(shown, stops, blur)
        return colormap.apply(shown, stops)


def twin(scene: Scene):
    """The numpy module that renders `scene`, loaded with the first scene it renders:
    solidviews at dim 3 (docs/spec.md §12), else reference."""
    if scene.dim == 3:
        from ..core.solid import views as solidviews

        return solidviews
    from ..core.l09 import reference

    return reference


class GLBackend(Backend):
    """The OpenGL renderer of one context (a headless one, or the preview window's)."""

    name = "gl"

    def __init__(self, renderer):
        self.renderer = renderer
        self._colour_pass = None
        self._blender_pass = None
        self._mesh_pass = None

    def _draw(self, scene, progress=None, tile=None):
        if scene.view in MESH_VIEWS:
            return self.draw_mesh(scene, progress)
        return self.renderer.render(scene, **_tile(tile), progress=progress)

    @staticmethod
    def meshes(spec: str):
        """The viewer.core.surface.mesh.Mesh that --mesh names, a primitive; the faces above the gl
        layer (viewer.api, the window) set the loader of viewer.io.mesh, which reads files."""
        from ..core.surface.mesh import primitive

        return primitive(spec)

    def mesh_pass(self):
        """The mesh views' passes in this backend's context (viewer.gl.meshpass)."""
        if self._mesh_pass is None:
            from .meshpass import MeshPass

            self._mesh_pass = MeshPass(self.renderer.ctx)
        return self._mesh_pass

    def draw_mesh(self, scene, progress=None):
        """The mesh view's noise, or the UV bake's (gutter-dilated, viewer.core.surface.bake)."""
        from ..core.surface import bake

        mesh = self.meshes(scene.mesh)
        if scene.view == "mesh":
            return self.mesh_pass().render(scene, mesh, progress=progress)[0]
        if mesh.uvs is None:
            raise ParamError("mesh", f"{scene.mesh} has no texture coordinates: the UV bake "
                                     "needs them")
        values, coverage = self.mesh_pass().render(scene, mesh, uv_space=True, progress=progress)
        return bake.dilate(values, coverage)

    def shading(self, scene):
        """(shade, coverage) of the mesh view's pixels (MeshPass.shade)."""
        return self.mesh_pass().shade(scene, self.meshes(scene.mesh))

    def _draw_bands(self, scene, progress=None, tile=None):
        return self.renderer.bands(scene, **_tile(tile), progress=progress)

    def blender_rows(self, scene: Scene, first: int, stop: int) -> np.ndarray:
        """Rows first … stop − 1 of the blender generator's image (the preview window's)."""
        return np.vstack([rows for _, rows in self._blender_bands(scene, rows=(first, stop))])

    def _blender_bands(self, scene, progress=None, rows=None):
        if self._blender_pass is None:
            from .blendergl import BlenderPass

            self._blender_pass = BlenderPass(self.renderer.ctx)
        bands = self._blender_pass.bands(scene.blender, scene.size, scene.center, scene.zoom,
                                         scene.signal, rows)
        for top, rows in bands:
            yield top, rows
            if progress:
                progress((top + len(rows)) / scene.height)

    def colourize(self, shown, stops, blur=0.0):
        if self._colour_pass is None:
            from .colorpass import GLColormap

            self._colour_pass = GLColormap(self.renderer.ctx)
        return self._colour_pass.apply(shown, stops, blur)

    def release(self):
        if self._blender_pass is not None:
            self._blender_pass.release()
            self._blender_pass = None
        if self._mesh_pass is not None:
            self._mesh_pass.release()
            self._mesh_pass = None
        if self._colour_pass is not None:
            self._colour_pass.release()
            self._colour_pass = None


def _tile(tile: int | None) -> dict:
    return {"tile": tile} if tile else {}


_headless: dict[str, GLBackend] = {}


def headless(gl: str = "auto", fast_path: str = "auto") -> GLBackend:
    """The process's headless GL backend (contexts are slow to make), drawing the noise view
    by `fast_path` (``auto``, ``on``, ``off``: viewer/gl/fastpath.py) from now on.

    One context per process: ``auto`` reuses whichever backend was made first, so that two
    contexts never compete for the GL dispatch (Mesa's EGL and OSMesa share it).
    """
    if gl == "auto" and _headless:
        chosen = next(iter(_headless.values()))
    elif gl not in _headless:
        from .renderer import GLRenderer  # OpenGL only when asked for

        renderer = GLRenderer(gl)
        chosen = _headless[renderer.backend] = GLBackend(renderer)  # "auto" under what it made
    else:
        chosen = _headless[gl]
    chosen.renderer.fast_path = fast_path
    return chosen


def choose(backend="gl", gl: str = "auto", fast_path: str = "auto") -> Backend:
    """The backend an entry point names: ``"gl"`` (headless, `gl` = auto, egl or osmesa;
    `fast_path` = auto, on, off), ``"numpy"``, or a Backend object as it is."""
    if isinstance(backend, Backend):
        return backend
    if backend == "numpy":
        return NumpyBackend()
    if backend == "gl":
        return headless(gl, fast_path)
    raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
