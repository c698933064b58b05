"""The Python API (docs/spec.md §5): render a view to an array, save an array with its metadata,
export a scene to a file. The entry points resolve the backend once (viewer.pipeline.choose)
and call the render pipeline (viewer.pipeline) with the object.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import time

import numpy as np

from .core.image import colormap, layers
from .core.model.checks import ParamError, quoted
from .core.image.display import POINTWISE_VIEWS, display_value
from .core.model.params import GaborParams, Layer
from .core.model.scene import Scene
from .core.model.views import work_per_pixel
from .io.atomic import Reservation, check_target
from .io.images import Output, write, write_bands
from .io.paramsfile import parse_center, size_of
from .io.texture import check_mipmap, udim_path, write_mipmap
from .pipeline import bigtex, picture as pictures
from .pipeline.choose import choose
from .pipeline.composite import STREAMED_VIEWS

CALIBRATION = 128  # px per side of the draw that times a long render
ESTIMATE_WORK = 5e8  # kernel evaluations above which a render is timed beforehand


def render_scene(scene: Scene, backend="gl", gl: str = "auto", tile: int | None = None,
                 progress=None, fast_path: str = "auto") -> np.ndarray:
    """Raw values of `scene`: float32, shape (H, W) — (2H, 2W) for ``panels`` — row 0 = top.

    `backend`: ``"gl"`` (headless; `gl` picks ``auto``, ``egl`` or ``osmesa``), ``"numpy"``
    or a viewer.pipeline.backend.Backend (the preview window passes the one of its own context).
    `fast_path`: how GL draws the noise view, ``auto`` (by the renderer), ``on``, ``off``
    (docs/spec.md §14).

    ``periodogram`` renders the noise at zoom 2·fmax, so that its FFT bins are exactly the
    spectrum grid of docs/spec.md §1, and returns |DFT(N − mean)|²/(W·H). ``panels`` is the report's
    figure: kernel | noise over kernel spectrum | noise spectrum, each panel W×H. A layered
    scene sums its layers' views (viewer.core.image.layers).
    """
    return choose(backend, gl, fast_path).render_scene(scene, tile, progress)


def render_bands(scene: Scene, backend="gl", gl: str = "auto", tile: int | None = None,
                 progress=None):
    """Yield ``(top, rows)`` bands of the raw values, top to bottom (rows: float32 (h, W)).

    Only the views of STREAMED_VIEWS come in bands; an image of any size then needs memory
    for one band, not for the whole image.
    """
    return choose(backend, gl).render_bands(scene, tile, progress)


def render(params: GaborParams | list[Layer], size=512, center=(0.0, 0.0), zoom: float = 1.0,
           view: str = "noise", backend: str = "gl", tileable: bool = False,
           filter: bool = False, filter_width: float = 0.5, signal: str = "value",
           profile: str = "sine", duty: float = 0.5) -> np.ndarray:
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
    filter : bool
        Anti-aliased: each pixel the noise's average over a Gaussian pixel of `filter_width`
        output px (docs/spec.md §2, Anti-aliasing); spectra times the filter's transfer.
    signal, profile, duty : str, str, float
        What the noise view shows of the complex sum (docs/spec.md §10): ``value`` (N),
        ``imag``, ``phase``, ``intensity`` or ``phasor`` (the `profile` ``sine``,
        ``sawtooth`` or ``square`` of the phase, the square's `duty` in (0, 1)).

    Returns
    -------
    ndarray of float32, shape (H, W), row 0 = top: raw values (N or the signal, the kernel
    g, G(f), the spectral-sum estimate P(f) in px², or the periodogram).
    """
    width, height = size_of(size)
    scene = Scene(**_noise(params), width=width, height=height, center=parse_center(center),
                  zoom=zoom, view=view, tileable=tileable, filter=filter,
                  filter_width=filter_width, signal=signal, profile=profile, duty=duty)
    return render_scene(scene, backend)


def _noise(params) -> dict:
    """Scene keywords of render()'s `params`, or ParamError (--params)."""
    if isinstance(params, GaborParams):
        return {"params": params}
    if isinstance(params, (list, tuple)) and params and all(isinstance(p, Layer) for p in params):
        return {"layers": tuple(params)}
    raise ParamError("params", "expected GaborParams or a non-empty list of Layer, got "
                               f"{quoted(params)}")


def picture(raw: np.ndarray, scene: Scene, backend="gl", gl: str = "auto") -> np.ndarray:
    """What a file shows of raw values: display values (float32, H×W), or with a colour map
    other than grey their colours (H×W×3), looked up after the display mapping by the
    backend (the GL pass shaders/app/colormap.frag, or its numpy twin; viewer.pipeline.picture),
    which is resolved only where the picture needs it."""
    chosen = choose(backend, gl) if pictures.needs_backend(scene) else None
    return pictures.picture(raw, scene, chosen)


def expected_shape(scene: Scene) -> tuple[int, int]:
    """The (H, W) of the raw values of `scene`: (2H, 2W) for ``panels``."""
    factor = 2 if scene.view == "panels" else 1
    return factor * scene.height, factor * scene.width


def save(path, array: np.ndarray, scene: Scene, raw: bool = False, bit_depth: int = 8):
    """Write a rendered array (raw values, H×W) to PNG/EXR/TIFF with its metadata.

    `scene` is the Scene the array was rendered from (``render_scene(scene)``): the file's
    metadata is that scene, so ``gabor render --params-from`` the file reproduces the array.
    Display values are written unless `raw`; a scene's colour map makes them RGB (looked up
    on the host, viewer.core.image.colormap.apply); the mesh view's shade is drawn by GL.

    Raises ParamError (``--array``) for an array that is not raw values of the scene's shape,
    TypeError for anything but a Scene (bare parameters cannot say the frame the array shows).
    """
    coloured = isinstance(scene, Scene) and scene.coloured  # a colour design: H×W×3
    if np.ndim(array) != 2 + coloured:
        raise ParamError("array", f"expected raw values of shape (H, W{', 3' * coloured}), "
                                  f"got shape {np.shape(array)}")
    if not isinstance(scene, Scene):
        raise TypeError("save needs the Scene the array was rendered from, got "
                        f"{type(scene).__name__}: scene = viewer.Scene(params=p, width=W, "
                        "height=H, center=…, zoom=…); N = viewer.render_scene(scene); "
                        "viewer.save(path, N, scene)")
    shape = np.shape(array)[:2]
    if shape != expected_shape(scene):
        raise ParamError("array", f"the array's shape {shape} is not the scene's "
                                  f"{expected_shape(scene)} ({scene.view}, {scene.width}×"
                                  f"{scene.height}): the metadata would not describe the image")
    output = Output(path, raw=raw, bit_depth=bit_depth)
    pictures.check_colours(scene, output.raw)
    output.check_writable()
    # colours on the host; the mesh view's Lambert shade needs its normals: GL rasterises them
    host = choose("gl" if scene.view == "mesh" else "numpy")
    write(output, array if raw else pictures.picture(array, scene, host), scene)


def export(scene: Scene, output: Output, backend="gl", gl: str = "auto",
           tile: int | None = None, progress=None, fast_path: str = "auto", *,
           mipmap: bool = False, udim: tuple[int, int] | None = None,
           workers: int | None = None, scheduler: str | None = None,
           tell=None) -> tuple[int, int]:
    """Render `scene` and write it to `output` atomically; returns the image's (H, W).

    The one path of ``gabor render`` and of the preview window's Export button. The target
    is checked once, here, before anything is rendered.

    Views whose values can be written band by band (raw values, or a pointwise display
    mapping) are streamed, so exports of any size need memory for one band only.

    Big textures (docs/spec.md §4): `mipmap` writes a tiled, MIP-mapped EXR or TIFF, each
    level rendered at its own size and zoom with the analytic filter; `udim` = (COLS, ROWS)
    writes the UDIM set NAME.1001.EXT … of `output`'s NAME.EXT, each tile `scene`'s size;
    `workers` renders on an embedded Dask cluster of that many processes, `scheduler` on
    the Dask cluster at that address (viewer.pipeline.cluster), in square tiles of `tile`
    px (default 512; whole 64-px tiles of the file); ``backend="auto"`` renders there with GL
    where every worker has it, else with the numpy twin (`tell` hears one line saying so).
    The files are bit-identical whatever the workers and the tile size. `progress` hears the
    fraction done and, for tiled renders, its ``tiles(done, total)`` where it has one.
    """
    pictures.check_colours(scene, output.raw)
    distributed = bool(workers or scheduler)
    if mipmap:
        check_mipmap(output)
        bigtex.mip_levels(scene)  # the checks, before the target is touched
        _check_strips(scene, output, "mipmap")
    if distributed:
        _check_strips(scene, output, "workers")
        if not isinstance(backend, str):
            raise ParamError("workers", "a worker makes its own backend: name it (gl, numpy)")
    elif backend == "auto":
        backend = "gl"  # in process: the headless context, as always
    if udim:
        return _export_udim(scene, output, backend, gl, tile, progress, fast_path, mipmap,
                            udim, workers, scheduler, tell)
    if mipmap or distributed:
        with Reservation(output.path) as reservation:
            with cluster_client(workers, scheduler) as connected:
                _export_tiles(scene, output, backend, gl, tile, progress, fast_path, mipmap,
                              connected, reservation, tell)
        return scene.height, scene.width
    check_memory(scene, output)
    check_target(output.path)  # before the context is made: a bad target costs nothing
    chosen = choose(backend, gl, fast_path)  # the GL context is made here, before anything is written
    with Reservation(output.path) as reservation:  # the temporary file exists before rendering
        output = dataclasses.replace(output, backend=chosen.name)  # recorded in the metadata
        if pictures.streams(scene, output.raw):
            write_bands(output, scene, pictures.shape(scene, output.raw),
                        pictures.bands(scene, chosen, output.raw, tile, progress), reservation)
            return scene.height, scene.width
        values = chosen.render_scene(scene, tile, progress)
        shown = values if output.raw else pictures.picture(values, scene, chosen)
        write_bands(output, scene, shown.shape, [(0, shown)], reservation)
    return values.shape[:2]


def _check_strips(scene: Scene, output: Output, flag: str):
    """ParamError (naming `flag`) unless the export can be cut into independent strips."""
    bigtex.check_streamed(scene, flag)
    if not pictures.streams(scene, output.raw):
        raise ParamError(flag, f"--view {scene.view}'s display mapping needs the whole image: "
                               "write --raw values")


@contextlib.contextmanager
def cluster_client(workers: int | None, scheduler: str | None):
    """A Dask client (viewer.pipeline.cluster.client), or None for an in-process render."""
    if not (workers or scheduler):
        yield None
        return
    from .pipeline import cluster

    with cluster.client(workers, scheduler) as connected:
        yield connected


def _export_tiles(scene, output, backend, gl, tile, progress, fast_path, mipmap, connected,
                  reservation, tell=None):
    """Write `scene` (its MIP levels with `mipmap`) into `reservation` in square tiles
    (viewer.pipeline.bigtex.tiles), rendered in process or on the cluster of `connected`, a
    row of tiles at a time."""
    levels = bigtex.mip_levels(scene) if mipmap else [scene]
    raw = output.raw
    parts = [(level, rect)
             for level in levels for rect in bigtex.tiles(level.width, level.height, tile)]
    from .pipeline import cluster

    if connected is None:
        chosen = choose(backend, gl, fast_path)
        name = chosen.name
        stream = cluster.here(cluster.render_tile,
                              [(level, chosen, gl, fast_path, raw, tile, rect)
                               for level, rect in parts], progress)
    else:
        name = cluster.resolve(connected, backend, gl, tell)
        stream = cluster.ordered(connected, cluster.render_tile,
                                 [(level, name, gl, fast_path, raw, tile, rect)
                                  for level, rect in parts], progress)

    def level_bands(level):
        return bigtex.rows_of_tiles(level.width, level.height, tile, pictures.shape(level, raw),
                                    stream)
    output = dataclasses.replace(output, backend=name)
    if mipmap:
        write_mipmap(output, ((level, pictures.shape(level, raw), level_bands(level))
                              for level in levels), reservation, periodic=scene.tileable)
    else:
        write_bands(output, scene, pictures.shape(scene, raw), level_bands(scene), reservation)


def _export_udim(scene, output, backend, gl, tile, progress, fast_path, mipmap, udim,
                 workers, scheduler, tell=None):
    """Write the UDIM set of `output`'s name, each tile's file atomically; on a cluster each
    worker writes the tiles it renders (remote workers need the folder shared)."""
    from .pipeline import cluster

    columns, rows = udim
    parts = []
    for u, v, part in bigtex.udim_tiles(scene, columns, rows):
        tile_output = dataclasses.replace(output, path=udim_path(output.path, u, v),
                                          udim=bigtex.udim_label(u, v, columns, rows))
        tile_output.check_writable()
        parts.append((part, tile_output))
    with cluster_client(workers, scheduler) as connected:
        if connected is None:
            done = cluster.here(export_tile, [(part, tile_output, backend, gl, tile, fast_path,
                                               mipmap) for part, tile_output in parts], progress)
        else:
            name = cluster.resolve(connected, backend, gl, tell)
            jobs = [(part, tile_output, name, gl, tile, fast_path, mipmap)
                    for part, tile_output in parts]
            done = cluster.ordered(connected, export_tile, jobs, progress)
        for _ in done:
            pass
    return scene.height, scene.width


def export_tile(scene, output, backend, gl, tile, fast_path, mipmap, progress=None):
    """One file of a UDIM set (a cluster's task: the worker writes it)."""
    from .pipeline.cluster import naming_worker

    with naming_worker():
        return export(scene, output, backend, gl, tile, progress, fast_path, mipmap=mipmap)


def memory_needed(scene: Scene, output: Output) -> int:
    """Bytes an export of a view that is not streamed needs at its peak (0 when streamed).

    Per output pixel: the raw values (4), their display mapping (a spectrum's: three float64
    temporaries and the float32 result, 28), a colour map's RGB (12), and for
    ``periodogram`` the FFT's working set (viewer.core.l09.spectrum.PERIODOGRAM_BYTES);
    ``panels`` has 4 W·H output pixels.
    """
    if pictures.streams(scene, output.raw):
        return 0
    per_pixel = 4 + (0 if output.raw else 28)
    per_pixel += 0 if output.raw or colormap.is_grey(scene.colormap) else 12
    if scene.view == "periodogram":  # the FFT's module loads with the first periodogram
        from .core.l09.spectrum import PERIODOGRAM_BYTES

        per_pixel += PERIODOGRAM_BYTES
    height, width = expected_shape(scene)
    return per_pixel * height * width


def available_memory() -> int | None:
    """Bytes of memory available now (Linux MemAvailable), or None where unknown."""
    try:
        with open("/proc/meminfo") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def check_memory(scene: Scene, output: Output, available: int | None = None):
    """ParamError (--size) with the estimate when a whole-image view cannot fit in memory,
    before anything is rendered."""
    needed = memory_needed(scene, output)
    available = available_memory() if available is None else available
    if needed and available is not None and needed > available:
        if scene.view in STREAMED_VIEWS:  # its raw values stream, its display mapping not
            way = "write its raw values (--raw, .exr or .tif), which stream"
        else:
            way = (f"use a view whose picture streams ({', '.join(POINTWISE_VIEWS)}; the "
                   "spectra stream their --raw values)")
        raise ParamError("size", f"--view {scene.view} at {scene.width}×{scene.height} is not "
                                 f"streamed and needs about {needed / 2**30:.1f} GiB, "
                                 f"{available / 2**30:.1f} GiB available: lower --size, or "
                                 f"{way}")


def estimated_seconds(scene: Scene, backend="gl", gl: str = "auto") -> float:
    """Seconds a render of `scene` should take: a CALIBRATION² draw of the same design and
    view (after a 2×2 draw that compiles its programs), timed and scaled by the pixel count.
    The calibration frame is not tileable (its period would be too small for a kernel);
    the cost per pixel is the same."""
    chosen = choose(backend, gl)
    small = dataclasses.replace(scene, tileable=False, period=None, width=2, height=2)
    chosen.render_scene(small)
    side = (min(scene.width, CALIBRATION), min(scene.height, CALIBRATION))
    start = time.perf_counter()
    chosen.render_scene(dataclasses.replace(small, width=side[0], height=side[1]))
    return (time.perf_counter() - start) * scene.width * scene.height / (side[0] * side[1])


def worth_estimating(scene: Scene) -> bool:
    """Whether a render may take long enough to announce (over ESTIMATE_WORK kernel
    evaluations): smaller ones skip the calibration draw."""
    work = sum(work_per_pixel(part) for _, part in layers.components(scene))
    panels = 4 if scene.view == "panels" else 1
    return scene.width * scene.height * panels * work > ESTIMATE_WORK


def fit_exemplar(exemplar, options=None):
    """Fit a spectrum-table design to an exemplar (a path of any image OpenImageIO reads, or
    an H×W / H×W×3 array in the file's units): a viewer.core.fit.decompose.Fit (docs/spec.md §7)."""
    from .core.fit.decompose import FitOptions, fit
    from .io.images import read_exemplar

    pixels = read_exemplar(exemplar) if isinstance(exemplar, (str, os.PathLike)) else exemplar
    with blas_threads():
        return fit(pixels, options or FitOptions())


def free_cores() -> int:
    """The cores this process may use (its CPU affinity) less the ones the load average says
    are busy, at least 1."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    busy = os.getloadavg()[0] if hasattr(os, "getloadavg") else 0.0
    return max(1, min(cores, cores - math.floor(busy + 0.5)))


def blas_threads(limit: int | None = None):
    """A context in which BLAS uses at most `limit` threads (default: free_cores): the fit's
    matrix products are small, and oversubscribed threads on a busy machine cost 3–8×."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=limit or free_cores(), user_api="blas")


def synthesis(scene: Scene, seed: int | None = None, backend="gl", gl: str = "auto") -> np.ndarray:
    """The grey levels of a design's noise view (its display key applied), float32 H×W, or
    a colour design's colours (H×W×3); with `seed`, every layer re-seeded as ``--seed`` does
    (docs/spec.md §5)."""
    if seed is not None:
        from .io.paramsfile import reseeded

        scene = reseeded(scene, seed)
    noise = dataclasses.replace(scene, view="noise", colormap="grey")
    if noise.coloured:
        return pictures.picture(render_scene(noise, backend, gl), noise, None)
    return display_value(render_scene(noise, backend, gl), noise)
