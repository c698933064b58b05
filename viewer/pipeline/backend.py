"""The interface every backend has: a scene's raw values, whole or in bands, and the colours
of display values. The composite views are built on a backend's draws the same way for all
(viewer.pipeline.composite); an implementation draws the single-noise views (``draw``,
``draw_bands``), the blender generator (``blender_bands``) and colour maps (``colourize``).
``check_draws`` refuses the views a backend cannot draw.
"""

from __future__ import annotations

from typing import Iterator

import numpy as np

from ..core.model.checks import ParamError
from ..core.model.scene import Scene
from ..core.model.views import MESH_VIEWS
from . import composite


class Backend:
    """What every backend does; subclasses draw single-noise views and colour values."""

    name = ""

    def render_scene(self, scene: Scene, tile: int | None = None, progress=None) -> np.ndarray:
        """Raw values of `scene`: float32, shape (H, W) — (2H, 2W) for ``panels``, row 0 = top."""
        return composite.whole(self, scene, tile, progress)

    def render_bands(self, scene: Scene, tile: int | None = None, progress=None,
                     rows: tuple[int, int] | None = None, cols: tuple[int, int] | None = None
                     ) -> Iterator[tuple[int, np.ndarray]]:
        """``(top, rows)`` bands of the raw values, top to bottom (rows: float32 (h, W));
        `rows` = (first, stop), first even, limits them to image rows first … stop − 1, and
        `cols` (first even) to those columns, bit-identical to the same pixels of the whole
        image (a distributed render's tiles).

        Only the views of composite.STREAMED_VIEWS come in bands; an image of any size then
        needs memory for one band. Whatever must fail before the first band (no GL context)
        fails here, at the call, not at the first ``next``.
        """
        return composite.bands(self, scene, tile, progress, rows, cols)

    def colourize(self, shown: np.ndarray, stops, blur: float = 0.0) -> np.ndarray:
        """RGB (H×W×3 float32) of display values `shown` (H×W) through a colour map; `blur`
        > 0 looks it up blurred by that standard deviation (colormap.apply_blurred), an H×W
        array each pixel by its own."""
        raise NotImplementedError

    def surface_share(self, scene: Scene) -> np.ndarray:
        """The share σ_f²/σ² of the variance each pixel of a filtered mesh view keeps (H×W)."""
        raise NotImplementedError

    def draw(self, scene: Scene, progress=None, tile: int | None = None) -> np.ndarray:
        """Raw values of a single-noise view of `scene` (float32 H×W)."""
        raise NotImplementedError

    def draw_bands(self, scene: Scene, progress=None, tile: int | None = None, rows=None,
                   cols=None):
        """``(top, rows)`` bands of a single-noise view of `scene` (of rows and columns
        (first, stop))."""
        raise NotImplementedError

    def blender_bands(self, scene: Scene, progress=None, rows=None, cols=None):
        """Bands of the blender generator's output ``scene.signal`` (docs/spec.md §11)."""
        raise NotImplementedError


def check_draws(view: str, backend: str | None):
    """ParamError (--backend) where the backend named `backend` cannot draw `view`: the mesh
    views draw with OpenGL, not numpy. The one refusal of the command, the API and the
    numpy backend."""
    if view in MESH_VIEWS and backend == "numpy":
        raise ParamError("backend", f"--view {view} draws with OpenGL: use --backend gl")
