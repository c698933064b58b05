"""The numpy backend: the float64 twins (viewer.core.l09.reference, viewer.core.solid.views,
viewer.core.blender.node) in bands of NUMPY_BAND rows, colour maps by
viewer.core.image.colormap; no OpenGL. The twin of a scene loads with the first scene it
renders (docs/spec.md §14).
"""

from __future__ import annotations

import numpy as np

from ..core.blender import node as blender
from ..core.image import colormap
from ..core.model.scene import Scene
from .backend import Backend, check_draws

NUMPY_BAND = 64  # rows per band of the numpy backend


class NumpyBackend(Backend):
    """The float64 numpy twin (viewer.core.l09.reference): no OpenGL needed."""

    name = "numpy"

    def draw(self, scene, progress=None, tile=None):
        check_draws(scene.view, self.name)
        values = twin(scene).render(scene)
        if progress:
            progress(1.0)
        return values

    def draw_bands(self, scene, progress=None, tile=None, rows=None, cols=None):
        return in_bands(scene, lambda band, span: twin(scene).render(scene, band, span),
                        progress, rows, cols)

    def blender_bands(self, scene, progress=None, rows=None, cols=None):
        return in_bands(scene, lambda band, span: blender.render(scene, band, span), progress,
                        rows, cols)

    def colourize(self, shown, stops, blur=0.0):
        if np.ndim(blur) or blur > 0.0:
            return colormap.apply_blurred(shown, stops, blur)
        return colormap.apply(shown, stops)


def in_bands(scene: Scene, render, progress=None, rows=None, cols=None):
    """``(top, render((top, count), (left, width)))`` for bands of NUMPY_BAND rows, top to
    bottom, of rows and columns (first, stop) (default all), telling `progress` the fraction
    done after each."""
    first, stop = rows or (0, scene.height)
    start, end = cols or (0, scene.width)
    span = None if cols is None else (start, end - start)
    for top in range(first, stop, NUMPY_BAND):
        count = min(NUMPY_BAND, stop - top)
        yield top, render((top, count), span)
        if progress:
            progress((top + count - first) / (stop - first))


def twin(scene: Scene):
    """The numpy module that renders `scene`: its model's twin (viewer.core.l09.reference,
    viewer.core.solid.views at dim 3), loaded with the first scene it renders."""
    import importlib

    return importlib.import_module(f"viewer.core.{scene.model.twin}")
