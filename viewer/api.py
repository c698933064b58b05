"""The Python API (SPEC §5): render a view to an array, save an array with its metadata."""

from __future__ import annotations

import dataclasses

import numpy as np

from . import colormap, layers, reference
from .display import display_value, is_pointwise
from .image_io import Output, write, write_bands
from .params import PANEL_LAYOUT, GaborParams, Layer, ParamError, Scene
from .spectrum import periodogram

BACKENDS = ("gl", "numpy")
_renderers: dict = {}
_colormaps: dict = {}


def gl_renderer(gl: str = "auto"):
    """The process's GLRenderer of the given GL backend (contexts are slow to make).

    One context per process: ``auto`` reuses whichever backend was made first, so that two
    contexts never compete for the GL dispatch (Mesa's EGL and OSMesa share it).
    """
    if gl == "auto" and _renderers:
        return next(iter(_renderers.values()))
    if gl not in _renderers:
        from .renderer import GLRenderer  # OpenGL only when asked for
        renderer = GLRenderer(gl)
        _renderers[renderer.backend] = renderer  # "auto" is filed under what it made
        return renderer
    return _renderers[gl]


def renderer_for(gl):
    """`gl` names a headless GL backend (``auto``, ``egl``, ``osmesa``) or is a GLRenderer to
    draw with (the preview window passes the one in its own context)."""
    return gl_renderer(gl) if isinstance(gl, str) else gl


def gl_colormap(gl="auto"):
    """The colour-map pass in the context of `gl`'s renderer (a backend name or a GLRenderer)."""
    renderer = renderer_for(gl)
    if id(renderer) not in _colormaps:
        from .colorpass import GLColormap
        _colormaps[id(renderer)] = GLColormap(renderer.ctx)
    return _colormaps[id(renderer)]


def render_scene(scene: Scene, backend: str = "gl", gl="auto", tile: int | None = None,
                 progress=None) -> np.ndarray:
    """Raw values of `scene`: float32, shape (H, W) — (2H, 2W) for ``panels`` — row 0 = top.

    `gl`: a backend name or a GLRenderer (see ``renderer_for``).

    ``periodogram`` renders the noise at zoom 2·fmax, so that its FFT bins are exactly the
    spectrum grid of SPEC §1, and returns |DFT(N − mean)|²/(W·H). ``panels`` is the report's
    figure: kernel | noise over kernel spectrum | noise spectrum, each panel W×H. A layered
    scene sums its layers' views (viewer.layers).
    """
    if scene.view == "periodogram":
        spatial = dataclasses.replace(scene, view="noise", zoom=2.0 * scene.fmax)
        return periodogram(render_scene(spatial, backend, gl, tile, progress)).astype(np.float32)
    if scene.view == "panels":
        return np.vstack([np.hstack([render_scene(dataclasses.replace(scene, view=view),
                                                  backend, gl, tile) for view in row])
                          for row in PANEL_LAYOUT])
    if scene.layers:
        return layers.combine(scene, lambda part, report: render_scene(part, backend, gl, tile,
                                                                       report), progress)
    if backend == "numpy":
        return reference.render(scene)
    if backend != "gl":
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    return renderer_for(gl).render(scene, **({"tile": tile} if tile else {}), progress=progress)


STREAMED_VIEWS = ("noise", "kernel", "kernel-spectrum", "noise-spectrum")
NUMPY_BAND = 64  # rows per band of the numpy backend
WRITE_CHUNK = 128  # rows display-mapped and written at a time: bounds the temporaries


def render_bands(scene: Scene, backend: str = "gl", gl="auto", tile: int | None = None,
                 progress=None):
    """Yield ``(top, rows)`` bands of the raw values, top to bottom (rows: float32 (h, W)).

    Only the views of STREAMED_VIEWS come in bands; an image of any size then needs memory
    for one band, not for the whole image.
    """
    if scene.view not in STREAMED_VIEWS:
        raise ValueError(f"view {scene.view!r} needs the whole image; use render_scene")
    if scene.layers:
        return layers.combine_bands(scene, lambda part, report: render_bands(part, backend, gl,
                                                                             tile, report),
                                    progress)
    if backend == "gl":  # the context is made here, before anything is written
        return renderer_for(gl).bands(scene, **({"tile": tile} if tile else {}), progress=progress)
    if backend != "numpy":
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    return _numpy_bands(scene, progress)


def _numpy_bands(scene: Scene, progress):
    for top in range(0, scene.height, NUMPY_BAND):
        count = min(NUMPY_BAND, scene.height - top)
        yield top, reference.render(scene, rows=(top, count))
        if progress:
            progress((top + count) / scene.height)


def render(params: GaborParams | list[Layer], size=512, center=(0.0, 0.0), zoom: float = 1.0,
           view: str = "noise", backend: str = "gl", tileable: bool = False) -> np.ndarray:
    """Render one view of SPEC §4.

    Parameters
    ----------
    params : GaborParams, or a list of Layer
        One noise, or the layers of a layered design (their weighted sum).
    size : int or (int, int)
        N for N×N, or (W, H), pixels.
    center : (float, float)
        View centre in noise space, px at zoom 1, y up.
    zoom : float
        Output pixels per noise-space unit.
    view : str
        One of SPEC §4: ``noise``, ``kernel``, ``kernel-spectrum``, ``noise-spectrum``,
        ``periodogram``, ``panels`` (2H×2W).
    backend : str
        ``gl`` (OpenGL, headless) or ``numpy`` (float64 reference, no OpenGL).
    tileable : bool
        Periodic over the output (W × H output pixels): the image tiles without a seam.

    Returns
    -------
    ndarray of float32, shape (H, W), row 0 = top: raw values (N, the kernel g, G(f), the
    spectral-sum estimate P(f) in px², or the periodogram).
    """
    width, height = (size, size) if np.isscalar(size) else size
    noise = {"params": params} if isinstance(params, GaborParams) else {"layers": tuple(params)}
    scene = Scene(**noise, width=width, height=height, center=tuple(center), zoom=zoom,
                  view=view, tileable=tileable)
    return render_scene(scene, backend)


def picture(raw: np.ndarray, scene: Scene, backend: str = "gl", gl="auto") -> np.ndarray:
    """What a file shows of raw values: display values (float32, H×W), or with a colour map
    other than grey their colours (H×W×3), looked up after the display mapping by the GL
    pass (shaders/colormap.frag) or, for the numpy backend, its twin colormap.apply."""
    shown = display_value(raw, scene)
    if colormap.is_grey(scene.colormap):
        return shown
    if backend == "gl":
        return gl_colormap(gl).apply(shown, scene.colormap)
    return colormap.apply(shown, scene.colormap)


def _check_colours(scene: Scene, output: Output):
    if output.raw and not colormap.is_grey(scene.colormap):
        raise ParamError("colormap", "raw values have no colours: drop --raw, or use grey")


def save(path, array: np.ndarray, params: GaborParams | Scene, raw: bool = False,
         bit_depth: int = 8):
    """Write a rendered array (raw values, H×W) to PNG/EXR/TIFF with its metadata.

    `params` is the scene it was rendered from, or bare GaborParams for a default-frame
    noise view of the array's size. Display values are written unless `raw`; a scene's
    colour map makes them RGB (looked up on the host, colormap.apply).
    """
    scene = params if isinstance(params, Scene) else Scene(
        params=params, width=array.shape[1], height=array.shape[0])
    output = Output(path, raw=raw, bit_depth=bit_depth)
    _check_colours(scene, output)
    write(output, array if raw else picture(array, scene, "numpy"), scene)


def export(scene: Scene, output: Output, backend: str = "gl", gl="auto",
           tile: int | None = None, progress=None) -> tuple[int, int]:
    """Render `scene` and write it to `output` atomically; returns the image's (H, W).

    The one path of ``gabor render`` and of the preview window's Export button.

    Views whose values can be written band by band (raw values, or a pointwise display
    mapping) are streamed, so exports of any size need memory for one band only.
    """
    output.check_writable()
    _check_colours(scene, output)
    if scene.view in STREAMED_VIEWS and (output.raw or is_pointwise(scene)):
        chunks = ((top + i, rows[i:i + WRITE_CHUNK])
                  for top, rows in render_bands(scene, backend, gl, tile, progress)
                  for i in range(0, len(rows), WRITE_CHUNK))
        shape = (scene.height, scene.width)
        if not output.raw:
            chunks = ((top, picture(rows, scene, backend, gl)) for top, rows in chunks)
            shape += () if colormap.is_grey(scene.colormap) else (3,)
        write_bands(output, scene, shape, chunks)
        return scene.height, scene.width
    values = render_scene(scene, backend, gl, tile, progress)
    write(output, values if output.raw else picture(values, scene, backend, gl), scene)
    return values.shape
