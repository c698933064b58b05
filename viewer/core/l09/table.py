"""The spectrum table of spectrum-table noise (docs/spec.md §2): atoms and their draw.

A table holds up to TABLE_MAX atoms (Fx, Fy, weight): frequency vectors in cycles/px and
positive weights. Each impulse of a spectrum-table layer draws one atom by weight, by the
inverse CDF of one more uniform of its stream. The GPU gets the table as TABLE_MAX rows
(Fx, Fy, c, 0) with c the cumulative probability in float32, the last atom's and the padding's
set to 2 (above every u ≤ 1), so the draw is a search for the first row with u < c; the
numpy twin searches the very same float32 rows. numpy only.
"""

from __future__ import annotations

import numpy as np

# TABLE_MAX (128, in params): 128 vec4 uniforms plus the previewer's ~35 other vectors stay
# under the 224 fragment uniform vectors WebGL2 guarantees.
from ..model.params import TABLE_MAX

TABLE_BITS = TABLE_MAX.bit_length() - 1  # log2(TABLE_MAX): steps of the binary search
ABOVE = 2.0  # the cumulative value of the last atom and of the padding: above every u


def table_rows(atoms) -> np.ndarray:
    """The table as the shader gets it: float32 (TABLE_MAX, 4) rows (Fx, Fy, c, 0).

    c_j = Σ_{k ≤ j} w_k / Σ w (float64, then float32); the last atom's c and the padding's
    are ABOVE; padding rows have F = 0.
    """
    atoms = np.asarray(atoms, dtype=np.float64).reshape(-1, 3)
    rows = np.zeros((TABLE_MAX, 4), dtype=np.float32)
    rows[:, 2] = ABOVE
    count = len(atoms)
    if count:  # no atoms (another mode): all padding
        rows[:count, :2] = atoms[:, :2]
        rows[:count - 1, 2] = (np.cumsum(atoms[:, 2]) / np.sum(atoms[:, 2]))[:-1]
    return rows


def pick(rows: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Index of the atom a uniform `u` (float32) draws: the first row with u < c, i.e. the
    number of rows with c ≤ u. The shader's unrolled binary search (gaborTableIndex): one
    step per bit, low += s where u ≥ c[low + s − 1]. Vectorised, int64.
    """
    low = np.zeros(np.shape(u), dtype=np.int64)
    cdf = rows[:, 2]
    u = np.asarray(u, dtype=np.float32)
    for bit in reversed(range(TABLE_BITS)):
        step = 1 << bit
        low += np.where(u >= cdf[low + step - 1], step, 0)
    return low


def probabilities(atoms) -> np.ndarray:
    """The atoms' draw probabilities p_j = w_j / Σ w, float64 (n,)."""
    weights = np.asarray(atoms, dtype=np.float64).reshape(-1, 3)[:, 2]
    return weights / weights.sum()
