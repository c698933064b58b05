"""The 3-D impulse stream the surface noises read (docs/spec.md §13), numpy; its GLSL twin is
the stream part of shaders/gabor_surface.glsl. numpy only.

Interim: this stands in for the solid-noise stream of §12 until that lands, and is then
replaced by it. Cells of width r in 3-D; the seed of cell (i, j, k) is
``(i·0x8DA6B343) xor (j·0xD8163841) xor (k·0xCB1AB31F) + o (mod 2³²)``, 0 → 1; the LCG and
the Poisson count are those of §2; each impulse draws ξx, ξy, ξz, w = −1 + 2u, then two
uniforms u1, u2 for its direction: isotropic z = 2u1 − 1, φ = 2π u2 (area-uniform on the
sphere), anisotropic the scene's one direction (the draws are taken all the same).
"""

from __future__ import annotations

import math

import numpy as np

from .params import GaborParams
from .reference import UINT32_MASK, Lcg, poisson

HASH = (0x8DA6B343, 0xD8163841, 0xCB1AB31F)  # the cell hash's multipliers


def cell_seed3(cells: np.ndarray, offset: int) -> np.ndarray:
    """Seeds of cells (C, 3) int64 (gaborSeed3), uint32; negative indices wrap as uint32."""
    c = np.asarray(cells, dtype=np.int64) & int(UINT32_MASK)
    mixed = np.zeros(len(c), dtype=np.uint64)
    for axis, m in enumerate(HASH):
        mixed ^= (c[:, axis].astype(np.uint64) * np.uint64(m)) & UINT32_MASK
    s = (mixed + np.uint64(offset)) & UINT32_MASK
    return np.where(s == 0, np.uint64(1), s).astype(np.uint32)


def default_direction(params: GaborParams) -> tuple[float, float, float]:
    """The anisotropic kernels' 3-D direction: (cos ω0, sin ω0, 0)."""
    omega = params.angles[0]
    return (math.cos(omega), math.sin(omega), 0.0)


def cell_impulses3(params: GaborParams, cells: np.ndarray, direction=None) -> dict:
    """The impulses of cells (C, 3), padded to (C, n_max): ``pos`` (C, n, 3) inside the cell
    (cell units), ``w``, ``dir`` (C, n, 3) unit kernel directions, ``valid``."""
    lcg = Lcg(cell_seed3(cells, params.seed))
    count = poisson(lcg, params.impulses)
    n_max = int(count.max(initial=0))
    draws = np.zeros((6, len(count), n_max), dtype=np.float32)
    for k in range(n_max):
        active = k < count
        for d in range(6):
            draws[d, :, k] = lcg.uniform(active)
    draws = draws.astype(np.float64)
    if params.isotropic:
        z = 2.0 * draws[4] - 1.0
        phi = 2.0 * math.pi * draws[5]
        rho = np.sqrt(np.maximum(1.0 - z * z, 0.0))
        dirs = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], -1)
    else:
        unit = np.asarray(direction or default_direction(params), dtype=np.float64)
        dirs = np.broadcast_to(unit / np.linalg.norm(unit), draws[0].shape + (3,))
    return {"pos": np.stack(draws[:3], -1), "w": -1.0 + 2.0 * draws[3], "dir": dirs,
            "valid": np.arange(n_max) < count[:, None]}
