"""Big textures (docs/spec.md §4, Big textures): the scenes of a MIP pyramid's levels and of a
UDIM set's tiles, and the square task tiles (whole tiles of the file) that are the units of
a distributed render (viewer.pipeline.cluster), joined again a row of tiles at a time.

Level k of a W × H scene at zoom z is the scene at ⌈W/2^k⌉ × ⌈H/2^k⌉ and zoom z/2^k, drawn
with the analytic filter: its filter width is the same in output pixels, so it is matched to
the level's pixel. Tile (u, v) of a COLS × ROWS UDIM set is the scene moved by u widths and v
heights (y up, as UV space), so the set is one noise; tileable, every tile is periodic over
the whole set (a pinned period of COLS·W/z × ROWS·H/z noise px).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..core.model.checks import ParamError
from ..core.model.scene import Scene
from ..io.texture import TEXTURE_TILE, mip_sizes, udim_number
from .composite import STREAMED_VIEWS

TASK_TILE = 512  # pixels a side of a distributed render's tasks, unless --tile says otherwise


def check_streamed(scene: Scene, flag: str):
    """ParamError (naming `flag`) unless the view streams (its rows are independent)."""
    if scene.view not in STREAMED_VIEWS:
        raise ParamError(flag, f"renders streamed views ({', '.join(STREAMED_VIEWS)}), not "
                               f"--view {scene.view}")


def mip_levels(scene: Scene) -> list[Scene]:
    """The scenes of every MIP level of `scene`, the base first, down to 1×1; ParamError
    (--mipmap) unless the scene is filtered (a level is its own filtered render)."""
    check_streamed(scene, "mipmap")
    if not scene.filter:
        raise ParamError("mipmap", "each MIP level is the noise filtered at its own pixel "
                                   "size: add --filter")
    return [dataclasses.replace(scene, width=w, height=h, zoom=scene.zoom / 2**k)
            for k, (w, h) in enumerate(mip_sizes(scene.width, scene.height))]


def udim_tiles(scene: Scene, columns: int, rows: int) -> list[tuple[int, int, Scene]]:
    """(u, v, scene) of every tile of a COLS × ROWS UDIM set, 1001 first."""
    check_streamed(scene, "udim")
    step = (scene.width / scene.zoom, scene.height / scene.zoom)  # one tile, noise px
    period = (columns * step[0], rows * step[1]) if scene.tileable else None
    if scene.tileable and scene.period is not None:
        raise ParamError("udim", "a tileable UDIM set is periodic over the whole set: drop "
                                 "the pinned period")
    tiles = []
    for v in range(rows):
        for u in range(columns):
            center = (scene.center[0] + (u - (columns - 1) / 2) * step[0],
                      scene.center[1] + (v - (rows - 1) / 2) * step[1])
            tiles.append((u, v, dataclasses.replace(scene, center=center, period=period)))
    return tiles


def udim_label(u: int, v: int, columns: int, rows: int) -> str:
    """A tile's place in its set, as its metadata says it: ``"1002 of 2x2 (u 1, v 0)"``."""
    return f"{udim_number(u, v)} of {columns}x{rows} (u {u}, v {v})"


def task_side(tile: int | None = None) -> int:
    """The side of a distributed render's square tasks: TASK_TILE pixels, or `tile`, rounded
    up to whole texture tiles (TEXTURE_TILE) so that a task covers whole tiles of the file."""
    return -(-(tile or TASK_TILE) // TEXTURE_TILE) * TEXTURE_TILE


def tiles(width: int, height: int, tile: int | None = None) -> list[tuple[int, int, int, int]]:
    """(top, stop, left, end) of the square task tiles of a W × H image, row by row from the
    top, `task_side(tile)` pixels a side (the last row and column shorter)."""
    side = task_side(tile)
    return [(top, min(top + side, height), left, min(left + side, width))
            for top in range(0, height, side) for left in range(0, width, side)]


def rows_of_tiles(width: int, height: int, tile: int | None, shape: tuple, pixels):
    """``(top, rows)`` bands, one per row of task tiles, of the tiles' `pixels` (arrays in
    the order of `tiles`): the writer's memory is one row of tiles, tile height × W."""
    side = task_side(tile)
    for top in range(0, height, side):
        band = np.empty((min(side, height - top), width) + tuple(shape[2:]), np.float32)
        for left in range(0, width, side):
            band[:, left:left + side] = next(pixels)
        yield top, band
