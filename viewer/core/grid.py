"""The grid of cells the impulses are scattered over, and where a view sits on it (docs/spec.md §2
steps 1–2, Precision). Imports nothing of the project.

Both are plain records, computed from checked parameters: NamedTuples, which cost a tenth of
a frozen dataclass to define (docs/spec.md §14).
"""

from __future__ import annotations

from typing import NamedTuple

CELL_PERIOD = 65536  # cell coordinates enter the seed modulo 2**16 (docs/spec.md §2 step 2)
PERIOD_MAX = 65536  # tileable noise: at most this many cells per side


class CellGrid(NamedTuple):
    """The grid of cells the impulses are scattered over (docs/spec.md §2 steps 1–2).

    Attributes
    ----------
    size : (float, float)
        Width and height of a cell, px; each at least `radius`, so the 3×3 cells around a
        point hold every kernel that reaches it.
    radius : float
        The kernel radius r, px.
    impulses : float
        Mean number of impulses per cell (the density λ times the cell area).
    period : (int, int) or None
        Tileable noise: the cells' seeds repeat every ``period`` cells (the 2009 paper's
        eq. 16, row-major cell index modulo the period). None: the Morton seeds of docs/spec.md §2.
    """

    size: tuple[float, float]
    radius: float
    impulses: float
    period: tuple[int, int] | None = None

    @property
    def reach(self) -> tuple[float, float]:
        """Cell size over the radius: cell units to radius units, per axis (1 for square cells)."""
        return (self.size[0] / self.radius, self.size[1] / self.radius)


class CellAnchor(NamedTuple):
    """Where a pixel grid sits in cell units, split so no large float is ever formed.

    A pixel whose offset from the view centre is ``(px, py)`` output pixels (half-integers,
    y up) lies at cell-local coordinates ``frac + (px, py) · cells_per_pixel`` relative to
    the integer cell ``cell`` (kept modulo 2**16, all the seed uses; tileable noise: modulo
    its period). The rectangular cells of tileable noise have their own step in y,
    ``cells_per_pixel_y``; ``steps`` gives both.
    """

    cell: tuple[int, int]
    frac: tuple[float, float]
    cells_per_pixel: float
    cells_per_pixel_y: float | None = None

    @property
    def steps(self) -> tuple[float, float]:
        """Cells per output pixel in x and in y."""
        y = self.cells_per_pixel if self.cells_per_pixel_y is None else self.cells_per_pixel_y
        return (self.cells_per_pixel, y)

