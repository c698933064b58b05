"""The Python API (docs/spec.md §5): render a view to an array, save an array with its metadata,
export a scene to a file. The entry points resolve the backend once (viewer.gl.backend) and
pass the object down.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from .core import colormap
from .core.checks import ParamError
from .core.display import display_value, is_pointwise
from .core.params import GaborParams, Layer
from .core.scene import Scene
from .gl.backend import STREAMED_VIEWS, Backend, NumpyBackend, choose
from .io.images import Output, write, write_bands

WRITE_CHUNK = 128  # rows display-mapped and written at a time: bounds the temporaries


def render_scene(scene: Scene, backend="gl", gl: str = "auto", tile: int | None = None,
                 progress=None) -> np.ndarray:
    """Raw values of `scene`: float32, shape (H, W) — (2H, 2W) for ``panels`` — row 0 = top.

    `backend`: ``"gl"`` (headless; `gl` picks ``auto``, ``egl`` or ``osmesa``), ``"numpy"``
    or a viewer.gl.backend.Backend (the preview window passes the one of its own context).

    ``periodogram`` renders the noise at zoom 2·fmax, so that its FFT bins are exactly the
    spectrum grid of docs/spec.md §1, and returns |DFT(N − mean)|²/(W·H). ``panels`` is the report's
    figure: kernel | noise over kernel spectrum | noise spectrum, each panel W×H. A layered
    scene sums its layers' views (viewer.core.layers).
    """
    return choose(backend, gl).render_scene(scene, tile, progress)


def render_bands(scene: Scene, backend="gl", gl: str = "auto", tile: int | None = None,
                 progress=None):
    """Yield ``(top, rows)`` bands of the raw values, top to bottom (rows: float32 (h, W)).

    Only the views of STREAMED_VIEWS come in bands; an image of any size then needs memory
    for one band, not for the whole image.
    """
    return choose(backend, gl).render_bands(scene, tile, progress)


def render(params: GaborParams | list[Layer], size=512, center=(0.0, 0.0), zoom: float = 1.0,
           view: str = "noise", backend: str = "gl", tileable: bool = False) -> np.ndarray:
    """Render one view of docs/spec.md §4.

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
        One of docs/spec.md §4: ``noise``, ``kernel``, ``kernel-spectrum``, ``noise-spectrum``,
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


def picture(raw: np.ndarray, scene: Scene, backend="gl", gl: str = "auto") -> np.ndarray:
    """What a file shows of raw values: display values (float32, H×W), or with a colour map
    other than grey their colours (H×W×3), looked up after the display mapping by the
    backend (the GL pass shaders/colormap.frag, or its numpy twin)."""
    shown = display_value(raw, scene)
    if colormap.is_grey(scene.colormap):
        return shown
    return choose(backend, gl).colourize(shown, scene.colormap)


def _check_colours(scene: Scene, output: Output):
    if output.raw and not colormap.is_grey(scene.colormap):
        raise ParamError("colormap", "raw values have no colours: drop --raw, or use grey")


def save(path, array: np.ndarray, params: GaborParams | Scene, raw: bool = False,
         bit_depth: int = 8):
    """Write a rendered array (raw values, H×W) to PNG/EXR/TIFF with its metadata.

    `params` is the scene it was rendered from, or bare GaborParams for a default-frame
    noise view of the array's size. Display values are written unless `raw`; a scene's
    colour map makes them RGB (looked up on the host, viewer.core.colormap.apply).
    """
    scene = params if isinstance(params, Scene) else Scene(
        params=params, width=array.shape[1], height=array.shape[0])
    output = Output(path, raw=raw, bit_depth=bit_depth)
    _check_colours(scene, output)
    output.check_writable()
    write(output, array if raw else picture(array, scene, NumpyBackend()), scene)


def export(scene: Scene, output: Output, backend="gl", gl: str = "auto",
           tile: int | None = None, progress=None) -> tuple[int, int]:
    """Render `scene` and write it to `output` atomically; returns the image's (H, W).

    The one path of ``gabor render`` and of the preview window's Export button. The target
    is checked once, here, before anything is rendered.

    Views whose values can be written band by band (raw values, or a pointwise display
    mapping) are streamed, so exports of any size need memory for one band only.
    """
    output.check_writable()
    _check_colours(scene, output)
    chosen = choose(backend, gl)  # the GL context is made here, before anything is written
    if scene.view in STREAMED_VIEWS and (output.raw or is_pointwise(scene)):
        _export_bands(scene, output, chosen, tile, progress)
        return scene.height, scene.width
    values = chosen.render_scene(scene, tile, progress)
    write(output, values if output.raw else picture(values, scene, chosen), scene)
    return values.shape


def _export_bands(scene: Scene, output: Output, backend: Backend, tile, progress):
    chunks = ((top + i, rows[i:i + WRITE_CHUNK])
              for top, rows in backend.render_bands(scene, tile, progress)
              for i in range(0, len(rows), WRITE_CHUNK))
    shape = (scene.height, scene.width)
    if not output.raw:
        chunks = ((top, picture(rows, scene, backend)) for top, rows in chunks)
        shape += () if colormap.is_grey(scene.colormap) else (3,)
    write_bands(output, scene, shape, chunks)


def fit_exemplar(exemplar, options=None):
    """Fit a spectrum-table design to an exemplar (a path of any image OpenImageIO reads, or
    an H×W / H×W×3 array in the file's units): a viewer.core.fit.Fit (docs/spec.md §7)."""
    from .core.fit import FitOptions, fit
    from .io.images import read_exemplar

    pixels = read_exemplar(exemplar) if isinstance(exemplar, (str, Path)) else exemplar
    return fit(pixels, options or FitOptions())


def synthesis(scene: Scene, seed: int | None = None, backend="gl", gl: str = "auto") -> np.ndarray:
    """The grey levels of a design's noise view (its display key applied), float32 H×W; with
    `seed`, every layer re-seeded as ``--seed`` does (docs/spec.md §5)."""
    if seed is not None:
        from .io.paramsfile import reseeded

        scene = reseeded(scene, seed)
    noise = dataclasses.replace(scene, view="noise", colormap="grey")
    return display_value(render_scene(noise, backend, gl), noise)
