"""The Python API (SPEC §5): render a view to an array, save an array with its metadata."""

from __future__ import annotations

import dataclasses

import numpy as np

from . import reference
from .display import display_value, is_pointwise
from .image_io import Output, write, write_bands
from .params import PANEL_LAYOUT, GaborParams, Scene
from .spectrum import periodogram

BACKENDS = ("gl", "numpy")
_renderers: dict = {}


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


def render_scene(scene: Scene, backend: str = "gl", gl="auto", tile: int | None = None,
                 progress=None) -> np.ndarray:
    """Raw values of `scene`: float32, shape (H, W) — (2H, 2W) for ``panels`` — row 0 = top.

    `gl`: a backend name or a GLRenderer (see ``renderer_for``).

    ``periodogram`` renders the noise at zoom 2·fmax, so that its FFT bins are exactly the
    spectrum grid of SPEC §1, and returns |DFT(N − mean)|²/(W·H). ``panels`` is the report's
    figure: kernel | noise over kernel spectrum | noise spectrum, each panel W×H.
    """
    if scene.view == "periodogram":
        spatial = dataclasses.replace(scene, view="noise", zoom=2.0 * scene.fmax)
        return periodogram(render_scene(spatial, backend, gl, tile, progress)).astype(np.float32)
    if scene.view == "panels":
        return np.vstack([np.hstack([render_scene(dataclasses.replace(scene, view=view),
                                                  backend, gl, tile) for view in row])
                          for row in PANEL_LAYOUT])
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


def render(params: GaborParams, size=512, center=(0.0, 0.0), zoom: float = 1.0,
           view: str = "noise", backend: str = "gl") -> np.ndarray:
    """Render one view of SPEC §4.

    Parameters
    ----------
    params : GaborParams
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

    Returns
    -------
    ndarray of float32, shape (H, W), row 0 = top: raw values (N, the kernel g, G(f), the
    spectral-sum estimate P(f) in px², or the periodogram).
    """
    width, height = (size, size) if np.isscalar(size) else size
    scene = Scene(params=params, width=width, height=height, center=tuple(center), zoom=zoom,
                  view=view)
    return render_scene(scene, backend)


def save(path, array: np.ndarray, params: GaborParams | Scene, raw: bool = False,
         bit_depth: int = 8):
    """Write a rendered array (raw values, H×W) to PNG/EXR/TIFF with its metadata.

    `params` is the scene it was rendered from, or bare GaborParams for a default-frame
    noise view of the array's size. Display values are written unless `raw`.
    """
    scene = params if isinstance(params, Scene) else Scene(
        params=params, width=array.shape[1], height=array.shape[0])
    output = Output(path, raw=raw, bit_depth=bit_depth)
    write(output, array if raw else display_value(array, scene), scene)


def export(scene: Scene, output: Output, backend: str = "gl", gl="auto",
           tile: int | None = None, progress=None) -> tuple[int, int]:
    """Render `scene` and write it to `output` atomically; returns the image's (H, W).

    The one path of ``gabor render`` and of the preview window's Export button.

    Views whose values can be written band by band (raw values, or a pointwise display
    mapping) are streamed, so exports of any size need memory for one band only.
    """
    output.check_writable()
    if scene.view in STREAMED_VIEWS and (output.raw or is_pointwise(scene)):
        chunks = ((top + i, rows[i:i + WRITE_CHUNK])
                  for top, rows in render_bands(scene, backend, gl, tile, progress)
                  for i in range(0, len(rows), WRITE_CHUNK))
        if not output.raw:
            chunks = ((top, display_value(rows, scene)) for top, rows in chunks)
        write_bands(output, scene, (scene.height, scene.width), chunks)
        return scene.height, scene.width
    values = render_scene(scene, backend, gl, tile, progress)
    write(output, values if output.raw else display_value(values, scene), scene)
    return values.shape
