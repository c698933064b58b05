"""The Python API (SPEC §5): render a view to an array, save an array with its metadata."""

from __future__ import annotations

import dataclasses

import numpy as np

from . import reference
from .display import display_value
from .image_io import Output, write
from .params import PANEL_LAYOUT, GaborParams, Scene
from .spectrum import periodogram

BACKENDS = ("gl", "numpy")
_renderers: dict = {}


def gl_renderer(gl: str = "auto"):
    """The cached GLRenderer of the given GL backend (contexts are slow to make)."""
    if gl not in _renderers:
        from .renderer import GLRenderer  # OpenGL only when asked for
        _renderers[gl] = GLRenderer(gl)
    return _renderers[gl]


def render_scene(scene: Scene, backend: str = "gl", gl="auto", tile: int | None = None,
                 progress=None) -> np.ndarray:
    """Raw values of `scene`: float32, shape (H, W) — (2H, 2W) for ``panels`` — row 0 = top.

    `gl` names a headless GL backend (``auto``, ``egl``, ``osmesa``) or is a GLRenderer to
    draw with (the preview window passes the one in its own context).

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
    renderer = gl_renderer(gl) if isinstance(gl, str) else gl
    return renderer.render(scene, **({"tile": tile} if tile else {}), progress=progress)


def export(output: Output, scene: Scene, backend: str = "gl", gl="auto",
           tile: int | None = None) -> np.ndarray:
    """Render `scene` and write it to `output`: the path of ``gabor render`` and of the
    preview window's Export button. Returns the raw values.

    The file holds display values (SPEC §2, §3) unless ``output.raw``, and the scene as
    metadata. Checks the target folder before rendering.
    """
    output.check_writable()
    values = render_scene(scene, backend, gl, tile)
    write(output, values if output.raw else display_value(values, scene), scene)
    return values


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
