"""The OpenGL backend: draws a scene in tiles into an RGBA32F framebuffer and reads it back.

Tiles only choose which pixels a draw covers; every pixel's value depends on its global
position alone, so the image is bit-identical whatever the tile size. Each tile is further
split into horizontal bands so that no draw call runs much longer than DRAW_BUDGET.
"""

from __future__ import annotations

import math

import numpy as np

from .glcontext import create_context, describe
from .params import Scene
from .shaders import program, shader_dir

VIEW_CODES = {"noise": 0, "kernel": 1, "kernel-spectrum": 2, "noise-spectrum": 3}
MODE_CODES = {"anisotropic": 0, "isotropic": 1}
DEFAULT_TILE = 1024
# Kernel evaluations per draw call: about half a second of llvmpipe on 2 cores (measured ~480e6/s).
DRAW_BUDGET = 250e6


class GLRenderer:
    """A GL context with the previewer's program, reusable across renders."""

    def __init__(self, gl: str = "auto", ctx=None):
        """A headless context of backend `gl`, or the caller's moderngl context `ctx`."""
        self.ctx, self.backend = (ctx, "window") if ctx is not None else create_context(gl)
        self.owns_context = ctx is None
        shaders = shader_dir()
        self.program = program(self.ctx, shaders / "fullscreen.vert", shaders / "render.frag")
        self.vao = self.ctx.vertex_array(self.program, [])
        self.info = describe(self.ctx)

    def render(self, scene: Scene, tile: int = DEFAULT_TILE, progress=None) -> np.ndarray:
        """Raw values of `scene` (N or g), float32, shape (H, W), row 0 = top.

        `progress`, if given, is called with the fraction done after every draw.
        """
        return self.render_rows(scene, 0, scene.height, tile, progress)

    def render_rows(self, scene: Scene, first: int, stop: int, tile: int = DEFAULT_TILE,
                    progress=None) -> np.ndarray:
        """Rows ``first … stop − 1`` of the image of `scene`, float32, shape (stop − first, W).

        Bit-identical to the same rows of ``render(scene)``: every pixel depends on its global
        position alone. The live preview refines an image this way, a few rows per frame.
        """
        if scene.view not in VIEW_CODES:
            raise NotImplementedError(f"view {scene.view!r} is not yet supported")
        if not 0 <= first < stop <= scene.height:
            raise ValueError(f"rows {first} … {stop - 1} outside 0 … {scene.height - 1}")
        self._set_uniforms(scene)
        width, height = scene.size
        tile_w, tile_h = min(tile, width), min(tile, stop - first)
        out = np.empty((stop - first, width), dtype=np.float32)
        texture = self.ctx.texture((tile_w, tile_h), 4, dtype="f4")
        fbo = self.ctx.framebuffer(color_attachments=[texture])
        try:
            fbo.use()
            band = _band_height(scene, tile_w)
            done = 0
            for top in range(first, stop, tile_h):
                for left in range(0, width, tile_w):
                    w, h = min(tile_w, width - left), min(tile_h, stop - top)
                    # tile corner minus image centre, in output pixels, y up
                    self.program["u_pixelOrigin"] = (left - width / 2, height - top - h - height / 2)
                    self.program["u_freqOrigin"] = (left - width // 2, height - top - h - height // 2)
                    for y in range(0, h, band):
                        fbo.viewport = (0, y, w, min(band, h - y))
                        self.vao.render(vertices=3)
                        self.ctx.finish()
                        done += w * min(band, h - y)
                        if progress:
                            progress(done / (width * (stop - first)))
                    block = np.frombuffer(fbo.read((0, 0, w, h), components=4, dtype="f4"),
                                          dtype=np.float32).reshape(h, w, 4)
                    out[top - first:top - first + h, left:left + w] = block[::-1, :, 0]
        finally:
            fbo.release()
            texture.release()
        return out

    def _set_uniforms(self, scene: Scene):
        set_uniforms(self.program, {**scene_uniforms(scene), "u_view": VIEW_CODES[scene.view]})

    def release(self):
        self.vao.release()
        self.program.release()
        if self.owns_context:
            self.ctx.release()


def scene_uniforms(scene: Scene) -> dict:
    """The uniforms of render.frag that describe `scene` (parameters and frame, not the view).

    User shaders in the preview window get the same ones.
    """
    p, anchor = scene.params, scene.anchor()
    return {
        "u_K": p.K, "u_a": p.a, "u_F0": p.F0, "u_omega0": p.omega0,
        "u_impulses": p.impulses, "u_radius": p.radius, "u_mode": MODE_CODES[p.mode],
        "u_offset": p.seed, "u_cell": anchor.cell,
        "u_frac": anchor.frac, "u_cellsPerPixel": anchor.cells_per_pixel,
        "u_pxPerPixel": 1.0 / scene.zoom, "u_window": scene.spectrum_window,
        "u_freqPerPixel": (2 * scene.fmax / scene.width, 2 * scene.fmax / scene.height),
    }


def set_uniforms(program, values: dict):
    """Set those of `values` that `program` uses (the driver drops unused uniforms)."""
    for name, value in values.items():
        if name in program:
            program[name] = value


def work_per_pixel(scene: Scene) -> float:
    """Kernel candidates a pixel of the scene's view evaluates (1 for the closed-form views)."""
    cells = {"noise": 9, "noise-spectrum": (2 * scene.spectrum_window + 1) ** 2}
    return cells[scene.view] * (scene.params.impulses + 1) if scene.view in cells else 1


def _band_height(scene: Scene, width: int) -> int:
    """Rows per draw so that one draw evaluates about DRAW_BUDGET kernel candidates."""
    return max(1, math.floor(DRAW_BUDGET / (work_per_pixel(scene) * width)))
