"""The GL side of `--generator blender` (docs/spec.md §11): shaders/app/blender_render.frag over
the image in tiles, one node output read back. Imports only the core.

Each pixel's value depends on its own position alone (its Vector, docs/spec.md §1 with noise
space = Blender's object space), so tiles and strips never change a pixel.
"""

from __future__ import annotations

from typing import Iterator

import numpy as np

from ..core.blender.node import IMPULSES, OUTPUTS, BlenderParams
from . import shaders
from .context import current
from .quad import FullscreenPass, Target

TILE = 1024  # output px per side of a draw target
DRAW_BUDGET = 100e6  # kernel evaluations per draw call (a fraction of a second on llvmpipe)


class BlenderPass:
    """The node's programs (one per dimension) in one GL context, compiled on first use."""

    def __init__(self, ctx):
        self.ctx = ctx
        self.programs: dict[int, FullscreenPass] = {}

    def program(self, dim: int) -> FullscreenPass:
        if dim not in self.programs:
            self.programs[dim] = FullscreenPass(
                self.ctx, shaders.shader_file("blender_render.frag"), {"BLENDER_DIM": dim})
        return self.programs[dim]

    def bands(self, node: BlenderParams, size: tuple[int, int], center, zoom: float,
              output: str, rows: tuple[int, int] | None = None,
              cols: tuple[int, int] | None = None) -> Iterator[tuple[int, np.ndarray]]:
        """Yield ``(top, rows)`` bands (float32 (h, W), row 0 = top) of one output
        (``value``, ``phase``, ``intensity``) over a W×H image; `rows` = (first, stop),
        `cols` = (first, stop) (the bands then stop − first wide)."""
        width, height = size
        first, stop = rows or (0, height)
        start, end = cols or (0, width)
        channel = OUTPUTS.index(output)
        current(self.ctx)
        program = self.program(node.dim)
        program.set(node_uniforms(node, center, zoom))
        tile_w, tile_h = min(TILE, end - start), min(TILE, stop - first)
        strip = max(1, int(DRAW_BUDGET / (IMPULSES * 3 ** node.dim * tile_w)))
        target = Target(self.ctx, (tile_w, tile_h))
        try:
            for top in range(first, stop, tile_h):
                h = min(tile_h, stop - top)
                band = np.empty((h, end - start), dtype=np.float32)
                current(self.ctx)  # between bands, the caller may have drawn in another context
                for left in range(start, end, tile_w):
                    w = min(tile_w, end - left)
                    program.set({"u_pixelOrigin": (left + 0.5 - width / 2,
                                                   height - top - h + 0.5 - height / 2)})
                    for y in range(0, h, strip):
                        program.draw((0, y, w, min(strip, h - y)), target.framebuffer)
                        self.ctx.finish()  # one bounded draw at a time: Ctrl-C stays prompt
                    data = np.frombuffer(target.read((0, 0, w, h)), dtype=np.float32)
                    band[:, left - start:left - start + w] = \
                        data.reshape(h, w, 4)[::-1, :, channel]
                yield top, band
        finally:
            current(self.ctx)
            target.release()

    def release(self):
        current(self.ctx)
        for program in self.programs.values():
            program.release()
        self.programs.clear()


def node_uniforms(node: BlenderParams, center, zoom: float) -> dict:
    """The program's uniforms for the node's inputs and the frame."""
    return {"u_center": tuple(center), "u_zoom": zoom, "u_z": node.z,
            "u_scale": node.scale, "u_frequency": node.frequency,
            "u_anisotropy": node.anisotropy, "u_orientation": node.orientation,
            "u_direction": tuple(node.direction)}
