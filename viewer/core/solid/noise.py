"""Solid (3-D) Gabor noise: the 3-D impulse stream and its noise, the numpy twin of
shaders/lib/gabor3.glsl (docs/spec.md §12).

Each function mirrors the GLSL function named in its docstring; the integer parts (Morton
code, mixer, seed, LCG, Poisson count, draw order) are bit-identical to the shader, the kernel
sums run in float64. The LCG and the Poisson draw are the 2-D stream's (viewer.core.l09.reference);
the parameters are viewer.core.solid.params'. numpy only.
"""

from __future__ import annotations

import math

import numpy as np

from ..l09 import filtering
from ..model.grid import CELL_PERIOD
from ..l09.reference import Lcg, poisson
from .params import Solid

LOW_BITS = 10  # the Morton code takes the low 10 bits of each coordinate ...
HIGH_MASK = 0x3F  # ... the mixer the 6 above them: the period is 2**16 cells per axis
DRAWS = 6  # ξx, ξy, ξz, w, u1, u2; band-limited adds uF


def spread_bits3(v) -> np.ndarray:
    """gabor3SpreadBits: the 10 low bits of `v` to every third position (bit b → 3b), uint32."""
    v = np.asarray(v, dtype=np.uint32) & np.uint32(0x3FF)
    v = (v | (v << np.uint32(16))) & np.uint32(0x030000FF)
    v = (v | (v << np.uint32(8))) & np.uint32(0x0300F00F)
    v = (v | (v << np.uint32(4))) & np.uint32(0x030C30C3)
    v = (v | (v << np.uint32(2))) & np.uint32(0x09249249)
    return v


def morton3(i, j, k) -> np.ndarray:
    """gabor3Morton: bit b of i → 3b, of j → 3b + 1, of k → 3b + 2 (low 10 bits), uint32."""
    return spread_bits3(i) | (spread_bits3(j) << np.uint32(1)) | (spread_bits3(k) << np.uint32(2))


def mix(x) -> np.ndarray:
    """gabor3Mix: x ^= x >> 16; x *= 0x7feb352d; x ^= x >> 15; x *= 0x846ca68b; x ^= x >> 16
    (mod 2**32), uint32; a bijection with mix(0) = 0."""
    x = np.asarray(x, dtype=np.uint64) & np.uint64(0xFFFFFFFF)
    x ^= x >> np.uint64(16)
    x = (x * np.uint64(0x7FEB352D)) & np.uint64(0xFFFFFFFF)
    x ^= x >> np.uint64(15)
    x = (x * np.uint64(0x846CA68B)) & np.uint64(0xFFFFFFFF)
    x ^= x >> np.uint64(16)
    return x.astype(np.uint32)


def cell_seed3(i, j, k, offset: int) -> np.ndarray:
    """gabor3Seed: (morton3(low bits) XOR mix(high bits)) + offset (mod 2**32), 0 → 1, of
    cells (i, j, k) taken mod 2**16 (docs/spec.md §12 step 2). uint32."""
    u = [np.asarray(c, dtype=np.int64) % CELL_PERIOD for c in (i, j, k)]
    high = [(c >> LOW_BITS) & HIGH_MASK for c in u]
    packed = high[0] | (high[1] << 6) | (high[2] << 12)
    code = (morton3(*u) ^ mix(packed)).astype(np.uint64)
    s = (code + np.uint64(offset)) & np.uint64(0xFFFFFFFF)
    return np.where(s == 0, np.uint64(1), s).astype(np.uint32)


def directions(solid: Solid, u1: np.ndarray, u2: np.ndarray) -> np.ndarray:
    """gabor3Direction: unit vectors (..., 3) from the 5th and 6th draws (float32 u, float64
    maths): anisotropic the direction; isotropic z = 2u1 − 1, φ = 2π u2; band-limited z and
    φ mapped onto their ranges."""
    p = solid.params
    if p.mode == "anisotropic":
        return np.broadcast_to(np.array(solid.unit), u1.shape + (3,)).copy()
    u1, u2 = u1.astype(np.float64), u2.astype(np.float64)
    if p.band_limited:
        z_min, z_span = solid.z_range
        _, low, high = p.angles
        z, phi = z_min + z_span * u1, low + (high - low) * u2
    else:
        z, phi = 2.0 * u1 - 1.0, 2.0 * math.pi * u2
    s = np.sqrt(np.maximum(1.0 - z * z, 0.0))
    return np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=-1)


def cell_impulses3(solid: Solid, i, j, k) -> dict:
    """The impulses of cells (i, j, k), shape (C,), as padded arrays of shape (C, n_max):
    ``xi`` (C, n, 3) positions in the cell (cell units), ``w`` weights, ``F`` (C, n, 3)
    frequency vectors F d (cycles/px), ``valid`` the real impulses (gabor3Count,
    gabor3Impulse: draws ξx, ξy, ξz, w, u1, u2 and band-limited uF)."""
    p = solid.params
    lcg = Lcg(cell_seed3(i, j, k, p.seed))
    count = poisson(lcg, p.impulses)
    n_max = int(count.max(initial=0))
    draws = np.zeros((DRAWS + int(p.band_limited), len(count), n_max), dtype=np.float32)
    for n in range(n_max):
        active = n < count
        for d in range(len(draws)):
            draws[d, :, n] = lcg.uniform(active)
    frequency = p.F0_min + (p.F0_max - p.F0_min) * draws[DRAWS].astype(np.float64) \
        if p.band_limited else np.full(draws[0].shape, p.F0)
    F = frequency[..., None] * directions(solid, draws[4], draws[5])
    return {"xi": np.stack(draws[:3].astype(np.float64), axis=-1),
            "w": -1.0 + 2.0 * draws[3].astype(np.float64), "F": F,
            "valid": np.arange(n_max) < count[:, None], "u": draws}


AROUND = np.array([(di, dj, dk) for dk in (-1, 0, 1) for dj in (-1, 0, 1) for di in (-1, 0, 1)])


def noise3(solid: Solid, qx, qy, qz, cell=(0, 0, 0)) -> np.ndarray:
    """gaborNoise3: solid noise at cell-local points, float64, shape of the broadcast q.

    q = (qx, qy, qz) in cell units (px / r) relative to the integer cell `cell` (only its
    value mod 2**16 matters); the sum over the 3×3×3 cells around each point of w g(δ r)
    for the impulses with |δ|² < 1.
    """
    q = np.stack([a.ravel() for a in np.broadcast_arrays(
        *(np.asarray(c, np.float64) for c in (qx, qy, qz)))], axis=1)
    shape = np.broadcast_shapes(*(np.shape(c) for c in (qx, qy, qz)))
    own = np.floor(q).astype(np.int64)
    cells, owner = np.unique(own, axis=0, return_inverse=True)
    owner = owner.ravel()
    needed = np.unique((cells[:, None, :] + AROUND[None]).reshape(-1, 3), axis=0)
    imp = cell_impulses3(solid, *(needed[:, a] + cell[a] for a in range(3)))
    index = {tuple(c): n for n, c in enumerate(needed)}
    out = np.zeros(len(q))
    order = np.argsort(owner, kind="stable")
    bounds = np.searchsorted(owner[order], np.arange(len(cells) + 1))
    for c, base in enumerate(cells):
        members = order[bounds[c]:bounds[c + 1]]
        rows = [index[tuple(base + o)] for o in AROUND]
        out[members] = _sum_cells3(solid, q[members], needed[rows], imp, rows)
    return out.reshape(shape)


def _sum_cells3(solid: Solid, q, cells, imp, rows) -> np.ndarray:
    """Σ w g(δ r) over the impulses of `cells` (rows of `imp`) at points q (P, 3)."""
    keep = imp["valid"][rows].ravel()
    centres = (cells[:, None, :] + imp["xi"][rows]).reshape(-1, 3)[keep]  # cell units
    w, F = imp["w"][rows].ravel()[keep], imp["F"][rows].reshape(-1, 3)[keep]
    delta = q[:, None, :] - centres[None]  # (P, I, 3), radius units
    d2 = np.einsum("pic,pic->pi", delta, delta)
    point, impulse = np.nonzero(d2 < 1.0)  # truncated at the radius
    p, r = solid.params, solid.radius
    x = delta[point, impulse] * r  # px
    g = p.K * np.exp(-np.pi * p.a**2 * r * r * d2[point, impulse]) \
        * np.cos(2.0 * np.pi * np.einsum("nc,nc->n", x, F[impulse]))
    return np.bincount(point, weights=w[impulse] * g, minlength=len(q))


FILTER_CHUNK = 1024  # points per batch of the filtered sums (memory: batch × impulses)


def noise3_filtered(solid: Solid, qx, qy, qz, S, cell=(0, 0, 0)) -> np.ndarray:
    """gaborNoise3Footprint: the slice through q averaged over an in-plane Gaussian
    footprint S (px², (2, 2) or q's shape + (2, 2)), float64, shape of q.

    Each kernel's slice at height offset δz is a 2-D Gabor kernel of weight e^(−π a² δz²),
    frequency F_xy and phase 2π F_z δz; filtered as viewer.core.l09.filtering's, truncated where
    d_xyᵀ B⁻¹ d_xy + δz² = 1 (radius units). A point visits the cells up to ``Filter.cells``
    each side in x, y and one in z, with |gap_xy|²/reach² + gap_z² < 1; where det(B)^(−1/2)
    < FILTER_FLOOR² the value is the mean, 0.
    """
    q = np.stack([a.ravel() for a in np.broadcast_arrays(
        *(np.asarray(c, np.float64) for c in (qx, qy, qz)))], axis=1)
    shape = np.broadcast_shapes(*(np.shape(c) for c in (qx, qy, qz)))
    S = np.broadcast_to(np.asarray(S, np.float64), shape + (2, 2)).reshape(-1, 2, 2)
    h = filtering.Filter.of(S, solid.params)
    live = h.scale >= filtering.FILTER_FLOOR ** 2
    out = np.zeros(len(q))
    if not live.any():
        return out.reshape(shape)
    span = range(-int(h.cells[live].max()), int(h.cells[live].max()) + 1)
    around = np.array([(di, dj, dk) for dk in (-1, 0, 1) for dj in span for di in span])
    own = np.floor(q).astype(np.int64)
    points = np.flatnonzero(live)
    cells, owner = np.unique(own[live], axis=0, return_inverse=True)
    owner = owner.ravel()
    needed = np.unique((cells[:, None, :] + around[None]).reshape(-1, 3), axis=0)
    imp = cell_impulses3(solid, *(needed[:, a] + cell[a] for a in range(3)))
    index = {tuple(c): n for n, c in enumerate(needed)}
    order = np.argsort(owner, kind="stable")
    bounds = np.searchsorted(owner[order], np.arange(len(cells) + 1))
    for c, base in enumerate(cells):
        rows = [index[tuple(base + o)] for o in around]
        members = points[order[bounds[c]:bounds[c + 1]]]
        for start in range(0, len(members), FILTER_CHUNK):
            batch = members[start:start + FILTER_CHUNK]
            visit = _visited3(q[batch] - base, around, h, batch)
            out[batch] = _sum_filtered3(solid, q[batch], needed[rows], imp, rows, visit, h, batch)
    return out.reshape(shape)


def _visited3(f, around, h, members) -> np.ndarray:
    """(points, cells) mask: within ``cells`` each side in x, y and nearer than the support
    (|gap_xy|²/reach² + gap_z² < 1, radius units)."""
    gap = np.maximum(np.maximum(around[None] - f[:, None], f[:, None] - around[None] - 1.0), 0.0)
    limit = h.cells[members][:, None]
    inside = (np.abs(around[None, :, 0]) <= limit) & (np.abs(around[None, :, 1]) <= limit)
    reach2 = h.reach[members][:, None] ** 2
    return inside & ((gap[..., 0] ** 2 + gap[..., 1] ** 2) / reach2 + gap[..., 2] ** 2 < 1.0)


def _sum_filtered3(solid: Solid, q, cells, imp, rows, visit, h, members) -> np.ndarray:
    """Σ w · (filtered slice kernel) over the impulses of the visited `cells` at points q."""
    n = imp["valid"].shape[1]
    keep = imp["valid"][rows].ravel()
    visit = np.repeat(visit, n, axis=1)[:, keep]  # cells → their impulses
    centres = (cells[:, None, :] + imp["xi"][rows]).reshape(-1, 3)[keep]
    w, F = imp["w"][rows].ravel()[keep], imp["F"][rows].reshape(-1, 3)[keep]
    d = q[:, None, :] - centres[None]  # radius units
    binv, M = h.binv[members], h.M[members]
    b00, b01, b11 = binv[:, 0, 0, None], binv[:, 0, 1, None], binv[:, 1, 1, None]
    d2 = b00 * d[..., 0] ** 2 + 2.0 * b01 * d[..., 0] * d[..., 1] + b11 * d[..., 1] ** 2 \
        + d[..., 2] ** 2
    point, impulse = np.nonzero(visit & (d2 < 1.0))
    Fi = F[impulse]
    inplane = np.hypot(Fi[:, 0], Fi[:, 1])
    safe = np.where(inplane > 0, inplane, 1.0)
    ux, uy = np.where(inplane > 0, Fi[:, 0] / safe, 1.0), Fi[:, 1] / safe
    weight = h.scale[members][point] * filtering.filtered_weight(inplane, ux, uy, M[point])
    fx = binv[point, 0, 0] * Fi[:, 0] + binv[point, 0, 1] * Fi[:, 1]  # B⁻¹ F_xy, cycles/px
    fy = binv[point, 1, 0] * Fi[:, 0] + binv[point, 1, 1] * Fi[:, 1]
    x = d[point, impulse] * solid.radius  # px
    p = solid.params
    g = p.K * np.exp(-np.pi * p.a**2 * solid.radius**2 * d2[point, impulse]) \
        * np.cos(2.0 * np.pi * (fx * x[:, 0] + fy * x[:, 1] + Fi[:, 2] * x[:, 2]))
    return np.bincount(point, weights=w[impulse] * weight * g, minlength=len(q))
