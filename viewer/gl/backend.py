"""One interface to the renderers: a backend renders a scene, renders it in bands, and
colours display values. Two implementations — the numpy twin (no OpenGL) and the GL renderer
— are chosen once, at the public entry points (viewer.api), and passed down as objects.

The composite views are built here, the same way for both: ``periodogram`` from the noise
rendered at zoom 2·fmax (so its FFT bins are the spectrum grid of docs/spec.md §1), ``panels`` from
the four views of the report's figure, a layered scene from its layers (viewer.core.layers).
Only the single-noise views reach an implementation's ``_draw`` and ``_draw_bands``.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Iterator

import numpy as np

from ..core import colormap, layers, reference
from ..core.scene import PANEL_LAYOUT, Scene
from ..core.spectrum import periodogram

BACKENDS = ("gl", "numpy")
STREAMED_VIEWS = ("noise", "kernel", "kernel-spectrum", "noise-spectrum", "plane")
NUMPY_BAND = 64  # rows per band of the numpy backend


class Backend:
    """What every backend does; subclasses draw single-noise views and colour values."""

    name = ""

    def render_scene(self, scene: Scene, tile: int | None = None, progress=None) -> np.ndarray:
        """Raw values of `scene`: float32, shape (H, W) — (2H, 2W) for ``panels``, row 0 = top."""
        if scene.view == "periodogram":
            spatial = dataclasses.replace(scene, view="noise", zoom=2.0 * scene.fmax)
            return periodogram(self.render_scene(spatial, tile, progress),
                               scene.taper).astype(np.float32)
        if scene.view == "panels":
            return np.vstack([np.hstack([self.render_scene(dataclasses.replace(scene, view=v),
                                                           tile) for v in row])
                              for row in PANEL_LAYOUT])
        if scene.layers:
            return layers.combine(scene, functools.partial(self._draw, tile=tile), progress)
        return self._draw(scene, progress, tile=tile)

    def render_bands(self, scene: Scene, tile: int | None = None,
                     progress=None) -> Iterator[tuple[int, np.ndarray]]:
        """``(top, rows)`` bands of the raw values, top to bottom (rows: float32 (h, W)).

        Only the views of STREAMED_VIEWS come in bands; an image of any size then needs
        memory for one band. Whatever must fail before the first band (no GL context) fails
        here, at the call, not at the first ``next``.
        """
        if scene.view not in STREAMED_VIEWS:
            raise ValueError(f"view {scene.view!r} needs the whole image; use render_scene")
        if scene.layers:
            return layers.combine_bands(scene, functools.partial(self._draw_bands, tile=tile),
                                        progress)
        return self._draw_bands(scene, progress, tile=tile)

    def colourize(self, shown: np.ndarray, stops, blur: float = 0.0) -> np.ndarray:
        """RGB (H×W×3 float32) of display values `shown` (H×W) through a colour map; `blur`
        > 0 looks it up blurred by that standard deviation (colormap.apply_blurred)."""
        raise NotImplementedError

    def _draw(self, scene: Scene, progress=None, tile: int | None = None) -> np.ndarray:
        raise NotImplementedError

    def _draw_bands(self, scene: Scene, progress=None, tile: int | None = None):
        raise NotImplementedError


class NumpyBackend(Backend):
    """The float64 numpy twin (viewer.core.reference): no OpenGL needed."""

    name = "numpy"

    def _draw(self, scene, progress=None, tile=None):
        return reference.render(scene)

    def _draw_bands(self, scene, progress=None, tile=None):
        for top in range(0, scene.height, NUMPY_BAND):
            count = min(NUMPY_BAND, scene.height - top)
            yield top, reference.render(scene, rows=(top, count))
            if progress:
                progress((top + count) / scene.height)

    def colourize(self, shown, stops, blur=0.0):
        if blur > 0.0:
            return colormap.apply_blurred(shown, stops, blur)
        return colormap.apply(shown, stops)


class GLBackend(Backend):
    """The OpenGL renderer of one context (a headless one, or the preview window's)."""

    name = "gl"

    def __init__(self, renderer):
        self.renderer = renderer
        self._colour_pass = None

    def _draw(self, scene, progress=None, tile=None):
        return self.renderer.render(scene, **_tile(tile), progress=progress)

    def _draw_bands(self, scene, progress=None, tile=None):
        return self.renderer.bands(scene, **_tile(tile), progress=progress)

    def colourize(self, shown, stops, blur=0.0):
        if self._colour_pass is None:
            from .colorpass import GLColormap

            self._colour_pass = GLColormap(self.renderer.ctx)
        return self._colour_pass.apply(shown, stops, blur)

    def release(self):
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
