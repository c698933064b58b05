"""Texture files: tiled, MIP-mapped EXR and TIFF that OpenImageIO's TextureSystem reads
(the ``.tx`` layout of ``maketx``: ``textureformat`` "Plain Texture", ``wrapmodes``, tiles of
TEXTURE_TILE pixels), streamed level by level, strip by strip; and the file names of a UDIM
set (docs/spec.md §4, Big textures).

A MIP-mapped file's level k is ⌈W/2^k⌉ × ⌈H/2^k⌉ down to 1×1 (OpenEXR's ROUND_UP levels);
each level's pixels arrive as ``(top, rows)`` bands in order and are written a row of tiles
at a time, so the writer holds one row of tiles, whatever the size.
"""

from __future__ import annotations

import os

import numpy as np

from ..core.model.checks import ParamError, quoted
from .atomic import Reservation, write_into
from .images import Output, _failure, _spec, extension, openimageio, quiet_stderr, _check_room

TEXTURE_TILE = 64  # pixels per side of a texture file's tiles (maketx's default)
MIPMAP_FORMATS = (".exr", ".tif", ".tiff")
UDIM_FIRST = 1001  # the UDIM number of tile (0, 0): 1001 + u + 10 v
UDIM_COLUMNS = 10  # tiles per row of UDIM numbers


def mip_sizes(width: int, height: int) -> list[tuple[int, int]]:
    """(W, H) of every MIP level, ⌈W/2^k⌉ × ⌈H/2^k⌉, from the base down to 1×1."""
    sizes, k = [], 0
    while True:
        size = (-(-width // 2**k), -(-height // 2**k))
        sizes.append(size)
        if size == (1, 1):
            return sizes
        k += 1


def check_mipmap(output: Output):
    """ParamError (--mipmap) unless the output is a format that holds MIP levels."""
    if output.suffix not in MIPMAP_FORMATS:
        raise ParamError("mipmap", f"needs a tiled float format, .exr, .tif or .tiff, "
                                   f"not {quoted(extension(output.path))}")


def texture_spec(output: Output, scene, width: int, height: int, channels: int, level: int,
                 periodic: bool, aspect: float):
    """The ImageSpec of MIP level `level` (the scene's record, the texture attributes, those
    maketx writes but its pixels' SHA-1 and average: a streamed file's header is written
    before its pixels exist)."""
    spec = _spec(output, scene, width, height, channels)
    spec.tile_width = spec.tile_height = TEXTURE_TILE
    spec.attribute("textureformat", "Plain Texture")
    spec.attribute("fovcot", aspect)  # as maketx: the base level's W / H, on every level
    spec.attribute("wrapmodes", "periodic,periodic" if periodic else "black,black")
    spec.attribute("gabor:miplevel", level)
    if output.suffix == ".exr":
        spec.attribute("openexr:roundingmode", 1)  # ROUND_UP: level sizes ⌈W/2^k⌉
    return spec


def write_mipmap(output: Output, levels, reservation: Reservation, periodic: bool):
    """Write a MIP-mapped texture into `reservation` and commit it.

    `levels` yields, per level from the base down, ``(scene, shape, bands)``: the level's
    scene (its metadata), its picture's shape (H, W) or (H, W, 3) and its ``(top, rows)``
    bands in order from the top.
    """
    write_into(reservation, lambda temporary: _write_levels(temporary, output, levels, periodic))


def _write_levels(path: str, output: Output, levels, periodic: bool):
    oiio = openimageio()
    mode = "Create"
    with quiet_stderr():
        image = oiio.ImageOutput.create(path)
        if image is None:
            raise _failure(path, oiio.geterror())
        append = "AppendMIPLevel" if image.supports("mipmap") else "AppendSubimage"  # TIFF
        try:
            for level, (scene, shape, bands) in enumerate(levels):
                height, width = shape[:2]
                channels = shape[2] if len(shape) == 3 else 1
                if level == 0:
                    aspect = width / height
                spec = texture_spec(output, scene, width, height, channels, level, periodic,
                                    aspect)
                if not image.open(path, spec, mode):
                    raise _failure(path, image.geterror() or oiio.geterror())
                mode = append
                for top, rows in tile_rows(bands, TEXTURE_TILE):
                    pixels = np.ascontiguousarray(rows if rows.ndim == 3 else rows[:, :, None])
                    if not image.write_tiles(0, width, top, top + len(rows), 0, 1, pixels):
                        raise _failure(path, image.geterror())
        finally:
            closed = image.close()
        if not closed:
            raise _failure(path, image.geterror())
    _check_room(path)


def tile_rows(bands, rows_per_tile: int):
    """Bands regrouped into whole rows of tiles (`rows_per_tile` rows; the last may be
    short): ``(top, rows)`` in order, holding at most one row of tiles and one band."""
    held, start = [], 0
    count = 0
    for top, rows in bands:
        if top != start + count:
            raise ValueError(f"bands out of order: row {top} after {start + count}")
        held.append(rows)
        count += len(rows)
        while count >= rows_per_tile:
            joined = np.concatenate(held) if len(held) > 1 else held[0]
            yield start, joined[:rows_per_tile]
            rest = joined[rows_per_tile:]
            held, start, count = ([rest] if len(rest) else []), start + rows_per_tile, len(rest)
    if count:
        yield start, np.concatenate(held)


def parse_udim(text) -> tuple[int, int]:
    """COLS × ROWS of ``--udim COLSxROWS``: 1 … 10 columns, 1 … 100 rows."""
    parts = str(text).lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise ParamError("udim", f"expected COLSxROWS (e.g. 2x2), got {quoted(text)}")
    columns, rows = (int(p) for p in parts)
    if not 1 <= columns <= UDIM_COLUMNS or not 1 <= rows <= 100:
        raise ParamError("udim", f"columns 1 … {UDIM_COLUMNS} and rows 1 … 100, got "
                                 f"{columns}x{rows}")
    return columns, rows


def udim_number(u: int, v: int) -> int:
    return UDIM_FIRST + u + UDIM_COLUMNS * v


def udim_path(path, u: int, v: int) -> str:
    """``NAME.1001.exr`` of tile (u, v) of the set named by `path` (``NAME.exr``)."""
    stem, suffix = os.path.splitext(os.fspath(path))
    return f"{stem}.{udim_number(u, v)}{suffix}"


def udim_pattern(path) -> str:
    """The set's name as texture systems spell it: ``NAME.<UDIM>.exr``."""
    stem, suffix = os.path.splitext(os.fspath(path))
    return f"{stem}.<UDIM>{suffix}"

