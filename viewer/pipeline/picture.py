"""From raw values to what a file shows (docs/spec.md §4): the display mapping
(viewer.core.image.display), a colour map other than grey looked up by the backend (the GL
pass shaders/app/colormap.frag, or its numpy twin) with the scene's colour blur, and the mesh
view's Lambert shade; whole, or in chunks of WRITE_CHUNK rows for the views that stream.
"""

from __future__ import annotations

import numpy as np

from ..core.image import channels, colormap
from ..core.image.display import (blur_of_share, blurs_colour, colour_blur, display_value,
                                  is_pointwise, plane_blur)
from ..core.model.checks import ParamError
from ..core.model.scene import Scene
from .backend import Backend, check_draws
from .composite import STREAMED_VIEWS

WRITE_CHUNK = 128  # rows display-mapped and written at a time: bounds the temporaries


def needs_backend(scene: Scene) -> bool:
    """Whether the picture of `scene` takes a backend's pass: a colour map, the mesh's shade."""
    return not colormap.is_grey(scene.colormap) or scene.view == "mesh"


def picture(raw: np.ndarray, scene: Scene, backend: Backend | None, top: int = 0,
            left: int = 0, edges: bool = True) -> np.ndarray:
    """Display values of raw values (float32, H×W; rows `top` …, columns `left` … of the
    image), or with a colour map other than grey their colours (H×W×3), coloured and shaded
    by `backend` (None where not needs_backend); `edges` false leaves out the mesh view's edge
    pass (the window's picture while its camera moves; files always have it)."""
    if scene.coloured:  # the mesh view's albedo: its mixed colours (§7)
        shown = channels.mix(raw, scene)
        return shaded(shown, scene, backend, edges) if scene.view == "mesh" else shown
    shown = display_value(raw, scene)
    if not colormap.is_grey(scene.colormap):
        shown = backend.colourize(shown, scene.colormap,
                                  blurs(scene, backend, top, len(raw), left, raw.shape[1]))
    if scene.view == "mesh":
        shown = shaded(shown, scene, backend, edges)
    return shown


def blurs(scene: Scene, backend: Backend, top: int = 0, rows: int | None = None,
          left: int = 0, cols: int | None = None):
    """The colour map's blur of rows `top` … (`rows` of them; columns `left` …, `cols` of
    them) of `scene`'s picture: the lost
    variance's standard deviation in display units — one number for the flat views
    (display.colour_blur), each pixel its own for a filtered plane (display.plane_blur) or
    mesh view (the backend's surface_share)."""
    if not blurs_colour(scene):
        return colour_blur(scene)
    if scene.view == "plane":
        return plane_blur(scene, top, rows, left, cols)
    return blur_of_share(backend.surface_share(scene))


def shaded(shown: np.ndarray, scene: Scene, backend: Backend, edges: bool = True) -> np.ndarray:
    """The mesh view's picture: the noise's display value (or colour) as albedo, times the
    Lambert shade where ``shading`` is on, in linear light; black (0) where no mesh is. Edge
    pixels (silhouettes, occlusion edges, creases: viewer.core.surface.edges) are the mean of
    their points' light, each point's noise evaluated (unless `edges` is false: one sample)."""
    check_draws(scene.view, backend.name)
    from ..core.surface.orbit import lit  # the mesh view's light, loaded with the first mesh view

    shade, coverage = backend.shading(scene)
    out = lit(shown, shade, coverage, scene.shading)
    if not edges:
        return out
    samples = backend.edge_samples(scene)
    if len(samples["pixels"]):
        flat = out.reshape(len(shade) * shade.shape[1], *out.shape[2:])
        flat[samples["pixels"]] = edge_picture(samples, scene, backend)
    return out


def edge_picture(samples: dict, scene: Scene, backend: Backend) -> np.ndarray:
    """The picture of edge pixels (N,) or (N, 3): each point's display value (or colour,
    blurred by its own lost variance), decoded, times its shade, averaged, encoded."""
    from ..core.surface.edges import edge_light

    if scene.coloured:  # each point's channel noises (N, n·n, 3) mixed
        points = channels.mix(samples["raw"], scene)
    else:
        points = display_value(samples["raw"], scene)
    if not scene.coloured and not colormap.is_grey(scene.colormap):
        blur = colour_blur(scene) if samples["share"] is None else \
            blur_of_share(samples["share"])
        points = backend.colourize(points, scene.colormap, blur)
    light = edge_light(colormap.to_linear(points), samples["shade"], samples["covered"] > 0.5,
                       scene.shading)
    return colormap.to_srgb(light).astype(np.float32)


def check_colours(scene: Scene, raw: bool):
    """ParamError (--colormap) for raw values asked for in colour."""
    if raw and scene.coloured:
        raise ParamError("raw", "a colour design's picture is its colours: drop --raw")
    if raw and not colormap.is_grey(scene.colormap):
        raise ParamError("colormap", "raw values have no colours: drop --raw, or use grey")


def streams(scene: Scene, raw: bool) -> bool:
    """Whether `scene`'s raw values (`raw`) or picture can be made band by band (memory for
    one band, any size)."""
    return scene.view in STREAMED_VIEWS and (raw or is_pointwise(scene))


def shape(scene: Scene, raw: bool) -> tuple[int, ...]:
    """The shape of a streamed view's raw values (`raw`) or picture: (H, W), or (H, W, 3)
    in colour."""
    colours = () if raw or (colormap.is_grey(scene.colormap) and not scene.coloured) else (3,)
    return (scene.height, scene.width) + colours


def bands(scene: Scene, backend: Backend, raw: bool, tile: int | None = None, progress=None,
          rows: tuple[int, int] | None = None, cols: tuple[int, int] | None = None):
    """``(top, rows)`` chunks of WRITE_CHUNK rows, top to bottom, of a streamed view's raw
    values (`raw`) or picture (of image rows and columns (first, stop) where given); the
    backend is asked for its bands at the call."""
    drawn = backend.render_bands(scene, tile, progress, rows, cols)
    chunks = ((top + i, rows[i:i + WRITE_CHUNK])
              for top, rows in drawn
              for i in range(0, len(rows), WRITE_CHUNK))
    if raw:
        return chunks
    left = cols[0] if cols else 0
    return ((top, picture(band, scene, backend, top, left)) for top, band in chunks)
