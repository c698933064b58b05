"""The GPU-first fast path of the noise view (docs/spec.md §14): a per-frame impulse table.

The quad path (``gaborNoise4``) regenerates every impulse of the 3×3 (up to 4×4)
cells around each 2×2 block of pixels and tests each against the kernel's radius. The fast
path generates each cell's impulses once per draw, in a compute shader
(shaders/app/table_build.comp, OpenGL ≥ 4.3), into a table sorted by sub-cell (4 × 4 per cell,
row-major over the window: shaders/app/table_layout.glsl), and each quad sums, per row of
sub-cells, the one range of them within the kernel's reach (shaders/app/table_noise.frag): about
π + 1 cells of impulses instead of 9 to 16. The integer stream is the same (seeds, Poisson
counts, draws), so are each impulse's offset and kernel; only the order of the sums differs,
so the values agree to float rounding (tests: ≤ 1e-5 σ).

Which path draws is chosen by the renderer string (``choose_fast``): ``auto`` takes the table
where the context has compute shaders unless its GL_RENDERER is one of QUAD_RENDERERS, Mesa's
CPU renderers. There the table's speed depends on the CPU under the same renderer string,
faster than the quads on one machine and several times slower on another (figures:
bench/README.md), so the quads, never far behind, stay their default.
``on`` forces the table wherever it applies; ``off`` never takes it.
Imports only the core.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.model.checks import ParamError, choice
from ..core.model.scene import Scene
from . import shaders
from .quad import FullscreenPass

FAST_PATHS = ("auto", "on", "off")
# renderers that keep the quads under auto: Mesa's CPU renderers (softpipe and swrast: no
# compute shaders in the versions measured; llvmpipe: the table's speed depends on the CPU)
QUAD_RENDERERS = ("llvmpipe", "softpipe", "swrast")
COMPUTE_VERSION = 430  # compute shaders and SSBOs in every stage
TABLE_CELLS_MAX = 1 << 22  # cells of one draw's window (zoomed far out: the quad path)
TABLE_IMPULSES_MAX = 1 << 24  # impulses of one draw's table: 512 MB at 32 bytes each
MARGIN = 2  # cells beyond the draw's pixels on each side: float32 floors and the 3×3 reach
GROUP = 64  # table_build.comp's local_size_x
STRIDE_BYTES = 32  # TABLE_STRIDE vec4 per impulse
SUB = 4  # TABLE_SUB: sub-cells per cell side (table_layout.glsl)


def check_fast_path(value: str) -> str:
    """`value` if it is one of FAST_PATHS, else ParamError naming --fast-path."""
    return choice("fast-path", value, FAST_PATHS)


def keeps_quads(renderer: str) -> bool:
    """Whether a GL_RENDERER string names a renderer of QUAD_RENDERERS."""
    return any(name in renderer.lower() for name in QUAD_RENDERERS)


def choose_fast(setting: str, renderer: str, version_code: int) -> bool:
    """Whether the table draws the noise view: `setting` (FAST_PATHS) for a context with
    this GL_RENDERER string and GL version (``ctx.version_code``, e.g. 450).

    ``on`` without compute shaders is a ParamError: it cannot be honoured."""
    check_fast_path(setting)
    if setting == "on" and version_code < COMPUTE_VERSION:
        raise ParamError("fast-path", f"'on' needs OpenGL ≥ 4.3 (compute shaders), this "
                                      f"context has {version_code // 100}.{version_code % 100 // 10}")
    if setting == "auto":
        return version_code >= COMPUTE_VERSION and not keeps_quads(renderer)
    return setting == "on"


def fits(scene: Scene) -> bool:
    """Whether the whole image's table stays within the caps (one draw's is smaller)."""
    wide, high = scene.width * scene.anchor().steps[0], scene.height * scene.anchor().steps[1]
    cells = (wide + 2 * MARGIN + 1) * (high + 2 * MARGIN + 1)
    mean = scene.params.impulses * scene.grid().size[0] * scene.grid().size[1] \
        / scene.params.radius ** 2
    return cells <= TABLE_CELLS_MAX and cells * (mean + 6 * math.sqrt(mean) + 6) \
        <= TABLE_IMPULSES_MAX


def window(values: dict, viewport: tuple[int, int, int, int]) -> tuple[tuple, tuple]:
    """The table's cells for a draw: (origin relative to u_cell, (width, height)) covering the
    cells every quad of `viewport` (x, y, w, h in fragments, 2×2 pixels each) reaches, from
    the uniforms the draw is given (u_frac, u_cellStep, u_pixelOrigin)."""
    x, y, w, h = viewport
    (fx, fy), (sx, sy), (ox, oy) = values["u_frac"], values["u_cellStep"], values["u_pixelOrigin"]
    xs = (fx + (ox + 2 * x - 1) * sx, fx + (ox + 2 * (x + w - 1) + 1) * sx)
    ys = (fy + (oy + 2 * y - 1) * sy, fy + (oy + 2 * (y + h - 1) + 1) * sy)
    low = (math.floor(min(xs)) - MARGIN, math.floor(min(ys)) - MARGIN)
    high = (math.floor(max(xs)) + MARGIN, math.floor(max(ys)) + MARGIN)
    return low, (high[0] - low[0] + 1, high[1] - low[1] + 1)


def compute_program(ctx, name: str, defines: dict):
    """A compute shader from shaders/`name` with `defines`; ShaderError (file:line) on failure."""
    import moderngl

    source = shaders.with_defines(shaders.expand(shaders.shader_file(name)), defines)
    try:
        return ctx.compute_shader(source.text)
    except moderngl.Error as error:
        raise shaders.ShaderError(shaders._compile_message(
            str(error), {"compute_shader": source})) from None


class TablePass:
    """The fast path's programs behind FullscreenPass's interface (set, draw, release): each
    draw builds the table of its window of cells, then draws the noise from it."""

    def __init__(self, ctx, defines: dict):
        self.ctx = ctx
        defines = {**defines, "TABLE_SUB": SUB}
        self.count = compute_program(ctx, "table_build.comp", {**defines, "TABLE_PASS": 0})
        self.fill = compute_program(ctx, "table_build.comp", {**defines, "TABLE_PASS": 1})
        self.noise = FullscreenPass(ctx, shaders.shader_file("table_noise.frag"), defines)
        self.values: dict = {}
        self.cells = self.impulses = None
        self.last_size = 0  # impulses in the last table (gabor bench reports it) ...
        self.last_window = None  # ... and its cells (origin, size); tests read it

    def set(self, values: dict):
        self.values.update(values)
        self.noise.set(values)
        for program in (self.count, self.fill):
            for name, value in values.items():
                if program.get(name, None) is not None:
                    program[name] = value

    def _buffer(self, attribute: str, size: int):
        """The storage buffer `attribute`, at least `size` bytes (grown by doubling)."""
        buffer = getattr(self, attribute)
        if buffer is None or buffer.size < size:
            grown = max(size, 2 * buffer.size if buffer is not None else 0, 64)
            if buffer is not None:
                buffer.release()
            buffer = self.ctx.buffer(reserve=grown)
            setattr(self, attribute, buffer)
        return buffer

    def build(self, origin: tuple, size: tuple):
        """Fill the table of cells u_cell + origin … + size − 1: counts, their prefix sums
        (here, exact in uint32), then the impulses at those offsets."""
        n = size[0] * size[1]
        subs = n * SUB * SUB
        self.last_window = (origin, size)
        self.set({"u_tableOrigin": origin, "u_tableSize": size})
        groups = -(-n // GROUP)
        cells = self._buffer("cells", 4 * (subs + 1))
        cells.bind_to_storage_buffer(0)
        self.count.run(group_x=groups)
        self.ctx.memory_barrier()
        counts = np.frombuffer(cells.read(size=4 * subs), dtype=np.uint32)
        offsets = np.zeros(subs + 1, dtype=np.uint32)
        np.cumsum(counts, out=offsets[1:])
        self.last_size = int(offsets[-1])
        cells.write(offsets.tobytes())
        impulses = self._buffer("impulses", STRIDE_BYTES * max(1, self.last_size))
        impulses.bind_to_storage_buffer(1)
        self.fill.run(group_x=groups)
        self.ctx.memory_barrier()

    def draw(self, viewport: tuple[int, int, int, int], target):
        self.build(*window(self.values, viewport))
        self.cells.bind_to_storage_buffer(0)
        self.impulses.bind_to_storage_buffer(1)
        self.noise.draw(viewport, target)

    def release(self):
        self.noise.release()
        for resource in (self.count, self.fill, self.cells, self.impulses):
            if resource is not None:
                resource.release()
