"""The OpenGL backend: draws a scene in tiles into an RGBA32F framebuffer and reads it back.

Tiles only choose which pixels a draw covers; every pixel's value depends on its global
position alone, so the image is bit-identical whatever the (even) tile size. Each tile is
further split into horizontal strips so that no draw call runs much longer than DRAW_BUDGET.
Images come out as bands (one row of tiles at a time), so an export of any size can be
streamed to disk in bounded memory.

The noise view is drawn in quads: each fragment evaluates a 2×2 block of pixels with one
pass of the impulse generator (``gaborNoise4``); the blocks sit on a fixed grid from the
image's top-left pixel, which is why tiles have even sizes. Where the fast path is chosen
(viewer/gl/fastpath.py: by the renderer string, or forced by ``fast_path``), the noise view
is drawn in the same quads from a per-draw impulse table instead.
"""

from __future__ import annotations

import math
import os
from collections import namedtuple
from typing import Iterator

import numpy as np

from ..core.model.params import TABLE_MAX, WINDOW_SPECTRUM_SIZE
from ..core.model.scene import Scene, is_complex, work_per_pixel
from . import codes, fastpath, shaders
from .context import create_context, current, describe
from .quad import FullscreenPass, Target
from .uniforms import scene_uniforms

_LAYOUTS = codes.view_codes()  # render.frag's RENDER_VIEW codes
VIEW_CODES = {view: _LAYOUTS[view] for view in ("noise", "kernel", "kernel-spectrum",
                                                "noise-spectrum", "plane")}
QUAD_VIEW = _LAYOUTS["noise-quads"]
FILTERED_VIEW = _LAYOUTS["noise-filtered"]  # one pixel per fragment (renderers without quads)
FILTERED_QUAD_VIEW = _LAYOUTS["noise-filtered-quads"]  # the filtered noise, quads
TABLE_VIEW = _LAYOUTS["table"]  # the fast path (viewer/gl/fastpath.py): its own programs
DEFAULT_TILE = 1024
# Impulses tested per draw call: about half a second of llvmpipe on 2 cores.
DRAW_BUDGET = 250e6


class Layout(namedtuple("Layout", "block view_code complex", defaults=(False,))):
    """How a view maps fragments to pixels: `block`×`block` pixels per fragment, the view's
    RENDER_VIEW code, and whether it draws the complex sum S = (Re, Im): two channels per
    pixel."""

    __slots__ = ()

    @property
    def attachments(self) -> int:
        """Colour attachments drawn: two for the quads' complex sum (Re, Im), else one."""
        return 2 if self.complex and self.block == 2 else 1


class GLRenderer:
    """A GL context with the previewer's programs, reusable across renders.

    One program is compiled per (noise mode, view, grid), with the mode as the snippet's
    GABOR_MODE option, the view as RENDER_VIEW and the tileable grid as GABOR_PERIODIC: SIMD
    renderers (llvmpipe) execute both sides of every branch, so what is compiled in costs
    nothing elsewhere. `fragment` and `defines` select
    another fragment program with the same uniforms (the benchmark's ideal shader and kernel
    counter use them, with ``quads=False``: one pixel per fragment). `fast_path` (auto, on,
    off) chooses the noise view's path (viewer/gl/fastpath.py); `eager` compiles both paths'
    programs at once, so that a broken shader shows at construction (the window's hot reload).

    The renderer makes its context current before its GL calls (context.current), so that
    renderers of several contexts take turns in one thread; Mesa's EGL and OSMesa share one
    GL dispatch per process, so use one of them per process.
    """

    def __init__(self, gl: str = "auto", ctx=None, fragment: str | os.PathLike | None = None,
                 defines: dict | None = None, quads: bool = True, fast_path: str = "auto",
                 eager: bool = False):
        self.ctx, self.backend = (ctx, "window") if ctx is not None else create_context(gl)
        self.owns_context = ctx is None
        current(self.ctx)
        self.fragment = fragment or shaders.shader_file("render.frag")
        self.defines = dict(defines or {})
        self.quads = quads
        self.fast_path = fastpath.check_fast_path(fast_path)  # auto, on, off (may be reset)
        self.programs: dict[tuple, FullscreenPass] = {}
        self.info = describe(self.ctx)
        # compile errors show here: the noise view's program of the path chosen, or with
        # `eager` (the window: a hot reload keeps the last good renderer) of both paths
        table = self.uses_table(Scene(width=2, height=2))
        if eager or not table:
            self._compiled("anisotropic", self.layout("noise"), False)
        if table:
            self._compiled("anisotropic", Layout(block=2, view_code=TABLE_VIEW), False)

    def layout(self, view: str, filtered: bool = False, complex: bool = False,
               dim: int = 2) -> Layout:
        """How `view` is drawn: 2×2 quads for the noise (2-D, filtered or not, its value or
        its complex sum; the unfiltered value of the slice of solid noise), else one pixel
        per fragment; `complex`: the complex sum (docs/spec.md §10; quads: Re and Im in two
        colour attachments); `dim` 3: the slice (§12)."""
        if view == "noise" and filtered and dim == 3:  # render3.glsl's filtered slice
            return Layout(block=1, view_code=VIEW_CODES[view])
        quads = self.quads and (dim == 2 or not complex)
        if view == "noise" and filtered:
            return Layout(block=2, view_code=FILTERED_QUAD_VIEW, complex=complex) if quads \
                else Layout(block=1, view_code=FILTERED_VIEW, complex=complex)
        if view == "noise" and quads:
            return Layout(block=2, view_code=QUAD_VIEW, complex=complex)
        return Layout(block=1, view_code=VIEW_CODES[view], complex=complex)

    def uses_table(self, scene: Scene) -> bool:
        """Whether the fast path draws `scene` (the quads' noise view, within its caps)."""
        return (scene.dim == 2 and not is_complex(scene)
                and self.layout(scene.view, scene.filter).view_code == QUAD_VIEW
                and os.path.basename(self.fragment) == "render.frag" and not self.defines
                and fastpath.choose_fast(self.fast_path, self.info["renderer"],
                                         self.ctx.version_code)
                and fastpath.fits(scene))

    def _compiled(self, mode: str, layout: Layout, periodic: bool,
                  filtered: bool = False, dim: int = 2, smooth: bool = False) -> FullscreenPass:
        """The pass of a noise mode, view, grid, filter, dimension and kernel window, compiled
        on first use."""
        key = (mode, layout.view_code, periodic, filtered, layout.complex, dim, smooth)
        if key not in self.programs:
            defines = {"GABOR_MODE": codes.macro("GABOR_", mode),
                       "RENDER_VIEW": layout.view_code, "GABOR_PERIODIC": int(periodic),
                       "GABOR_TABLE_SIZE": TABLE_MAX if mode == "spectrum-table" else 0,
                       **({"RENDER_FILTER": 1} if filtered else {}),
                       **({"RENDER_COMPLEX": 1} if layout.complex else {}),
                       **({"RENDER_DIM": 3} if dim == 3 else {}),
                       **({"GABOR_KERNEL_WINDOW": 1, "GABOR_WINDOW_SPECTRUM_SIZE":
                           WINDOW_SPECTRUM_SIZE} if smooth else {}), **self.defines}
            self.programs[key] = fastpath.TablePass(self.ctx, defines) \
                if layout.view_code == TABLE_VIEW else FullscreenPass(self.ctx, self.fragment, defines)
        return self.programs[key]

    def render(self, scene: Scene, tile: int = DEFAULT_TILE, progress=None,
               channel: int = 0) -> np.ndarray:
        """Raw values of `scene`, float32, shape (H, W), row 0 = top; (H, W, 2) = (Re, Im)
        where the scene shows another signal than the value (viewer.core.image.signals).

        `progress`, if given, is called with the fraction done after every draw call.
        """
        out = None
        for top, rows in self.bands(scene, tile, progress, channel):
            if out is None:
                out = np.empty((scene.height, *rows.shape[1:]), dtype=np.float32)
            out[top:top + len(rows)] = rows
        return out

    def render_rows(self, scene: Scene, first: int, stop: int, tile: int = DEFAULT_TILE,
                    progress=None) -> np.ndarray:
        """Rows ``first … stop − 1`` of the image of `scene`, float32, shape (stop − first, W).

        Bit-identical to the same rows of ``render(scene)``: the rows are widened to whole
        quads, which sit on a fixed grid. The live preview refines an image this way.
        """
        if not 0 <= first < stop <= scene.height:
            raise ValueError(f"rows {first} … {stop - 1} outside 0 … {scene.height - 1}")
        start, end = first - first % 2, _even(stop)  # a last odd row: its quad's phantom twin
        out = np.vstack([rows for _, rows in self.bands(scene, tile, progress, rows=(start, end))])
        return out[first - start:stop - start]

    def bands(self, scene: Scene, tile: int = DEFAULT_TILE, progress=None, channel: int = 0,
              rows: tuple[int, int] | None = None, cols: tuple[int, int] | None = None
              ) -> Iterator[tuple[int, np.ndarray]]:
        """Yield ``(top, rows)`` per row of tiles, top to bottom; rows: float32 (h, W).

        `rows` = (first, stop) limits them to image rows first … stop − 1 (first even),
        `cols` = (first, stop) to those columns (first even; the bands are then stop − first
        wide).
        """
        if scene.view not in VIEW_CODES:
            raise NotImplementedError(f"view {scene.view!r} has no GL program")
        if tile % 2:
            raise ValueError(f"tile size must be even, got {tile}")
        width, height = scene.size
        first, stop = rows or (0, height)
        start, end = cols or (0, width)
        if first % 2 or start % 2:
            raise ValueError(f"the first row and column must be even, got {first}, {start}")
        current(self.ctx)
        layout = Layout(block=2, view_code=TABLE_VIEW) if self.uses_table(scene) \
            else self.layout(scene.view, scene.filter, is_complex(scene), scene.dim)
        compiled = self._compiled(scene.params.mode, layout, scene.tileable, scene.filter,
                                  scene.dim, scene.params.smooth)
        tile_w, tile_h = min(tile, _even(end - start)), min(tile, _even(stop - first))
        fbo_size = (tile_w // layout.block, tile_h // layout.block)
        strip = _strip_height(scene, fbo_size[0], layout.block)
        target = Target(self.ctx, fbo_size, attachments=layout.attachments)
        done, total = 0, (end - start) * (stop - first)
        try:
            for top in range(first, stop, tile_h):
                h = min(tile_h, stop - top)
                shape = (h, end - start)
                band = np.empty(shape + (2,) if layout.complex else shape, np.float32)
                for left in range(start, end, tile_w):
                    w = min(tile_w, end - left)
                    report = (lambda n, base=done: progress((base + n) / total)) if progress else None
                    block = self._draw_tile(compiled, layout, scene, target, (left, top, w, h),
                                            strip, report)
                    done += w * h
                    band[:, left - start:left - start + w] = \
                        _pixels(block, layout, channel)[:h, :w]
                yield top, band
        finally:
            current(self.ctx)
            target.release()

    def _draw_tile(self, compiled, layout, scene, target, rect, strip, drawn) -> np.ndarray:
        """Draw one tile in strips of `strip` fragment rows; its RGBA32F fragments, top first.

        `drawn`, if given, is called with the number of the tile's pixels done after each draw.
        """
        left, top, w, h = rect
        cols, rows = -(-w // layout.block), -(-h // layout.block)  # fragments, rounded up
        current(self.ctx)  # between bands, the caller may have drawn in another context
        compiled.set(scene_uniforms(scene))
        compiled.set(tile_uniforms(scene, left, top, rows * layout.block, layout.block))
        for y in range(0, rows, strip):
            compiled.draw((0, y, cols, min(strip, rows - y)), target.framebuffer)
            self.ctx.finish()  # one bounded draw at a time: Ctrl-C stays prompt
            if drawn:
                drawn(w * min(h, layout.block * min(y + strip, rows)))
        parts = [np.frombuffer(target.read((0, 0, cols, rows), attachment=index),
                               dtype=np.float32).reshape(rows, cols, 4)
                 for index in range(layout.attachments)]
        return (parts[0] if len(parts) == 1 else np.concatenate(parts, axis=2))[::-1]

    def release(self):
        current(self.ctx)
        for compiled in self.programs.values():
            compiled.release()
        if self.owns_context:
            self.ctx.release()


def _even(n: int) -> int:
    return n + n % 2


def _pixels(fragments: np.ndarray, layout: Layout, channel: int) -> np.ndarray:
    """Pixels of a tile from its fragments (rows top first): one channel, (Re, Im), or 2×2
    quads (complex: Re in channels 0–3, Im in 4–7)."""
    if layout.block == 1:
        return fragments[:, :, 0:2] if layout.complex else fragments[:, :, channel]
    if layout.complex:
        return np.stack([_quads(fragments[:, :, 0:4]), _quads(fragments[:, :, 4:8])], axis=2)
    return _quads(fragments)


def _quads(fragments: np.ndarray) -> np.ndarray:
    """The 2×2 pixels of each fragment's .rgba (top-left, top-right, bottom-left,
    bottom-right) laid out as an image (2·rows × 2·cols)."""
    rows, cols, _ = fragments.shape
    out = np.empty((2 * rows, 2 * cols), dtype=np.float32)
    out[0::2, 0::2], out[0::2, 1::2] = fragments[:, :, 0], fragments[:, :, 1]  # upper pair
    out[1::2, 0::2], out[1::2, 1::2] = fragments[:, :, 2], fragments[:, :, 3]  # lower pair
    return out


def _strip_height(scene: Scene, width: int, block: int = 1) -> int:
    """Fragment rows per draw call so that one draw tests about DRAW_BUDGET impulses.

    A fragment of a 2×2 quad tests the impulses of up to 4×4 cells (not 3×3) at four points.
    """
    per_fragment = work_per_pixel(scene) * (1 if block == 1 else 4 * 16 / 9)
    return max(1, math.floor(DRAW_BUDGET / (per_fragment * width)))


def tile_uniforms(scene: Scene, left: int, top: int, h: int, block: int) -> dict:
    """The tile-fed uniforms locating a tile of `h` pixel rows (whole blocks): the centre of
    the top-left pixel of its bottom-left block relative to the image centre, and its
    bottom-left pixel relative to the DC pixel, y up."""
    width, height = scene.size
    bottom = height - top - h
    return {"u_pixelOrigin": (left + 0.5 - width / 2, bottom + block - 0.5 - height / 2),
            "u_freqOrigin": (left - width // 2, bottom - height // 2)}
