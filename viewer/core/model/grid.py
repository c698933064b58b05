"""The grid of cells the impulses are scattered over, and where a view sits on it (docs/spec.md §2
steps 1–2, Precision). Imports nothing of the project.

Both are plain records, computed from checked parameters: named tuples, the cheapest records to
define at start-up (docs/spec.md §14).
"""

from __future__ import annotations

from collections import namedtuple

CELL_PERIOD = 65536  # cell coordinates enter the seed modulo 2**16 (docs/spec.md §2 step 2)
PERIOD_MAX = 65536  # tileable noise: at most this many cells per side


class CellGrid(namedtuple("CellGrid", "size radius impulses period", defaults=(None,))):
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

    __slots__ = ()

    @property
    def reach(self) -> tuple[float, float]:
        """Cell size over the radius: cell units to radius units, per axis (1 for square cells)."""
        return (self.size[0] / self.radius, self.size[1] / self.radius)


class CellAnchor(namedtuple("CellAnchor", "cell frac cells_per_pixel cells_per_pixel_y",
                            defaults=(None,))):
    """Where a pixel grid sits in cell units, split so no large float is ever formed.

    A pixel whose offset from the view centre is ``(px, py)`` output pixels (half-integers,
    y up) lies at cell-local coordinates ``frac + (px, py) · cells_per_pixel`` relative to
    the integer cell ``cell`` (kept modulo 2**16, all the seed uses; tileable noise: modulo
    its period). The rectangular cells of tileable noise have their own step in y,
    ``cells_per_pixel_y``; ``steps`` gives both.

    Attributes
    ----------
    cell : (int, int)
        The integer cell, modulo 2**16 (tileable noise: modulo its period).
    frac : (float, float)
        Cell-local coordinates of the view centre in that cell.
    cells_per_pixel : float
        Cells per output pixel in x (and in y, unless `cells_per_pixel_y` is given).
    cells_per_pixel_y : float or None
        Cells per output pixel in y, where it differs (the rectangular cells of tileable noise).
    """

    __slots__ = ()

    @property
    def steps(self) -> tuple[float, float]:
        """Cells per output pixel in x and in y."""
        y = self.cells_per_pixel if self.cells_per_pixel_y is None else self.cells_per_pixel_y
        return (self.cells_per_pixel, y)

