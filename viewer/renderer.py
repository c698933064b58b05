"""The OpenGL backend: draws a scene in tiles into an RGBA32F framebuffer and reads it back.

Tiles only choose which pixels a draw covers; every pixel's value depends on its global
position alone, so the image is bit-identical whatever the tile size. Each tile is further
split into horizontal strips so that no draw call runs much longer than DRAW_BUDGET. Images
come out as bands (one row of tiles at a time), so an export of any size can be streamed to
disk in bounded memory.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Iterator

import numpy as np

from .glcontext import create_context, describe
from .params import Scene
from .shaders import program, shader_dir

VIEW_CODES = {"noise": 0, "kernel": 1, "kernel-spectrum": 2, "noise-spectrum": 3}
MODE_CODES = {"anisotropic": 0, "isotropic": 1, "band-limited": 2}
DEFAULT_TILE = 1024
# Kernel candidates (impulses tested) per draw call: about half a second of llvmpipe on 2 cores.
DRAW_BUDGET = 250e6


class GLRenderer:
    """A GL context with the previewer's program, reusable across renders.

    One program is compiled per noise mode, with the mode as the snippet's GABOR_MODE option:
    SIMD renderers (llvmpipe) execute both sides of a run-time select, so a compiled-in
    anisotropic mode saves a sin and a cos per impulse. Tileable scenes get programs of their
    own (GABOR_PERIODIC 1), so that the others pay nothing for the periodic grid. `fragment` and `defines` select another
    fragment program with the same uniforms (the benchmark's ideal shader and kernel counter).
    """

    def __init__(self, gl: str = "auto", ctx=None, fragment: Path | None = None,
                 defines: dict | None = None):
        self.ctx, self.backend = (ctx, "window") if ctx is not None else create_context(gl)
        self.owns_context = ctx is None
        self.fragment = fragment or shader_dir() / "render.frag"
        self.defines = dict(defines or {})
        self.programs: dict[tuple, tuple] = {}
        self._compiled("anisotropic")  # compile errors surface here
        with self.ctx:
            self.info = describe(self.ctx)

    def _compiled(self, mode: str, periodic: bool = False) -> tuple:
        """The (program, vertex array) of a noise mode and grid, compiled on first use."""
        key = (mode, periodic)
        if key not in self.programs:
            defines = {"GABOR_MODE": f"GABOR_{mode.upper().replace('-', '_')}",
                       "GABOR_PERIODIC": int(periodic), **self.defines}
            with self.ctx:  # another context (OSMesa, a window) may be current
                prog = program(self.ctx, shader_dir() / "fullscreen.vert", self.fragment, defines)
                self.programs[key] = (prog, self.ctx.vertex_array(prog, []))
        return self.programs[key]

    def render(self, scene: Scene, tile: int = DEFAULT_TILE, progress=None,
               channel: int = 0) -> np.ndarray:
        """Raw values of `scene`, float32, shape (H, W), row 0 = top.

        `progress`, if given, is called with the fraction done after every draw call.
        """
        out = np.empty((scene.height, scene.width), dtype=np.float32)
        for top, rows in self.bands(scene, tile, progress, channel):
            out[top:top + len(rows)] = rows
        return out

    def bands(self, scene: Scene, tile: int = DEFAULT_TILE, progress=None,
              channel: int = 0) -> Iterator[tuple[int, np.ndarray]]:
        """Yield ``(top, rows)`` per row of tiles, top to bottom; rows: float32 (h, W)."""
        if scene.view not in VIEW_CODES:
            raise NotImplementedError(f"view {scene.view!r} has no GL program")
        compiled = self._compiled(scene.params.mode, scene.tileable)
        width, height = scene.size
        tile_w, tile_h = min(tile, width), min(tile, height)
        strip = _strip_height(scene, tile_w)
        with self.ctx:
            texture = self.ctx.texture((tile_w, tile_h), 4, dtype="f4")
            fbo = self.ctx.framebuffer(color_attachments=[texture])
        done = 0
        try:
            for top in range(0, height, tile_h):
                h = min(tile_h, height - top)
                rows = np.empty((h, width), dtype=np.float32)
                for left in range(0, width, tile_w):
                    w = min(tile_w, width - left)
                    with self.ctx:  # current again at every tile: the caller may switch between
                        block = self._draw_tile(compiled, scene, fbo, (left, top, w, h), strip,
                                                progress, done)
                    done += w * h
                    rows[:, left:left + w] = block[::-1, :, channel]
                yield top, rows
        finally:
            with self.ctx:
                fbo.release()
                texture.release()

    def _draw_tile(self, compiled, scene, fbo, rect, strip, progress, done) -> np.ndarray:
        """Draw one tile in strips of `strip` rows; its RGBA32F pixels, bottom row first."""
        prog, vao = compiled
        left, top, w, h = rect
        fbo.use()
        _set_uniforms(prog, scene)
        _set_tile(prog, scene, left, top, h)
        for y in range(0, h, strip):
            fbo.viewport = (0, y, w, min(strip, h - y))
            vao.render(vertices=3)
            self.ctx.finish()  # one bounded draw at a time: Ctrl-C stays prompt
            if progress:
                progress((done + w * min(y + strip, h)) / (scene.width * scene.height))
        data = fbo.read((0, 0, w, h), components=4, dtype="f4")
        return np.frombuffer(data, dtype=np.float32).reshape(h, w, 4)

    def release(self):
        with self.ctx:
            for prog, vao in self.programs.values():
                vao.release()
                prog.release()
        if self.owns_context:
            self.ctx.release()


def _strip_height(scene: Scene, width: int) -> int:
    """Rows per draw call so that one draw tests about DRAW_BUDGET impulses."""
    cells = {"noise": 9, "noise-spectrum": (2 * scene.spectrum_window + 1) ** 2}
    per_pixel = cells[scene.view] * (scene.grid().impulses + 1) if scene.view in cells else 1
    return max(1, math.floor(DRAW_BUDGET / (per_pixel * width)))


def _set_tile(prog, scene: Scene, left: int, top: int, h: int):
    """Uniforms locating the tile: its corner relative to the image centre and DC, y up."""
    width, height = scene.size
    bottom = height - top - h
    _set(prog, "u_pixelOrigin", (left - width / 2, bottom - height / 2))
    _set(prog, "u_freqOrigin", (left - width // 2, bottom - height // 2))


def _set_uniforms(prog, scene: Scene):
    p, anchor, grid = scene.params, scene.anchor(), scene.grid()
    F0, omega0 = p.carrier  # band-limited: the kernel views show the ranges' middle
    values = {
        "u_K": p.K, "u_a": p.a, "u_F0": F0, "u_omega0": omega0,
        "u_impulses": p.impulses, "u_mode": MODE_CODES[p.mode], "u_offset": p.seed,
        "u_view": VIEW_CODES[scene.view], "u_cell": anchor.cell, "u_frac": anchor.frac,
        "u_cellsPerPixel": anchor.cells_per_pixel, "u_pxPerPixel": 1.0 / scene.zoom,
        "u_window": scene.spectrum_window,
        "u_freqPerPixel": (2 * scene.fmax / scene.width, 2 * scene.fmax / scene.height),
        "u_F0min": p.F0_min, "u_F0max": p.F0_max, "u_omegaMin": p.omega_min,
        "u_omegaMax": p.omega_max, "u_period": grid.period or (0, 0), "u_cellSize": grid.size,
        "u_cellStep": anchor.steps,
    }
    for name, value in values.items():
        _set(prog, name, value)


def _set(prog, name: str, value):
    if name in prog:  # the compiler drops uniforms a program does not use
        prog[name] = value

