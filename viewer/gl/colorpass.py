"""The colour-map pass on the GPU: display values in, RGB out (shaders/app/colormap.frag).

The display mapping happens first (viewer/core/image/display.py, on the host: spectra need their
maximum); this pass then looks every pixel up in the colour map's stops, in linear light (the
stops decoded, the result sRGB-encoded), the shader twin of
``viewer.core.image.colormap.apply``. Images are processed in blocks of at most BLOCK × BLOCK pixels, so any
width fits the renderer's texture limits.
"""

from __future__ import annotations

import numpy as np

from ..core.image import colormap as colormaps
from ..core.image.colormap import GRADIENT_STOPS_MAX
from . import shaders
from .quad import FullscreenPass, Target

BLOCK = 2048


class GLColormap:
    """The colour-map program in a GL context (e.g. a GLRenderer's), reusable."""

    def __init__(self, ctx):
        self.ctx = ctx
        self.quad = FullscreenPass(ctx, shaders.shader_file("colormap.frag"))
        self.program = self.quad.program

    def apply(self, values: np.ndarray, colormap, blur: float = 0.0) -> np.ndarray:
        """RGB of display values (H×W) through `colormap`, blurred by `blur` (display units;
        0: the plain lookup; an H×W array: each pixel its own): float32, H×W×3."""
        values = np.ascontiguousarray(values, dtype=np.float32)
        out = np.empty(values.shape + (3,), dtype=np.float32)
        self._set_stops(colormap)
        per_pixel = np.ndim(blur) > 0
        blurs = np.ascontiguousarray(np.broadcast_to(blur, values.shape), np.float32) \
            if per_pixel else None
        self._set({"u_blur": 0.0 if per_pixel else float(blur), "u_blurMap": int(per_pixel),
                   "u_blurs": 1})
        for top in range(0, values.shape[0], BLOCK):
            for left in range(0, values.shape[1], BLOCK):
                block = (slice(top, top + BLOCK), slice(left, left + BLOCK))
                drawn = self._draw(values[block], None if blurs is None else blurs[block])
                out[top:top + drawn.shape[0], left:left + drawn.shape[1]] = drawn
        return out

    def _set(self, values: dict):
        for name, value in values.items():
            if name in self.program:
                self.program[name] = value

    def _set_stops(self, colormap):
        stop_values, colors = colormaps.stops(colormap)
        padded_values = np.zeros(GRADIENT_STOPS_MAX, dtype=np.float32)
        padded_colors = np.zeros((GRADIENT_STOPS_MAX, 3), dtype=np.float32)
        padded_values[:len(stop_values)], padded_colors[:len(colors)] = stop_values, colors
        self.program["u_stopValues"].write(padded_values.tobytes())
        self.program["u_stopColors"].write(padded_colors.tobytes())
        self.program["u_stopCount"] = len(stop_values)
        self.program["u_linearLight"] = int(colormaps.linear_light(colormap))
        self.program["u_values"] = 0

    def _draw(self, block: np.ndarray, blurs: np.ndarray | None = None) -> np.ndarray:
        """One block (and its blurs, per pixel): rows stay in order (texel row y is
        framebuffer row y)."""
        height, width = block.shape
        textures = [self.ctx.texture((width, height), 1, np.ascontiguousarray(a).tobytes(),
                                     dtype="f4") for a in (block, blurs) if a is not None]
        target = Target(self.ctx, (width, height))
        try:
            for unit, texture in enumerate(textures):
                texture.use(unit)
            self.quad.draw((0, 0, width, height), target.framebuffer)
            data = target.read((0, 0, width, height))
        finally:
            target.release()
            for texture in textures:
                texture.release()
        return np.frombuffer(data, dtype=np.float32).reshape(height, width, 4)[:, :, :3]

    def release(self):
        self.quad.release()
