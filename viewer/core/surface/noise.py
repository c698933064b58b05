"""Noise on surfaces (docs/spec.md §13): the numpy twin of shaders/lib/gabor_surface.glsl, and
the variances of both surface noises. numpy only.

A surface point x (noise px; mesh position × mesh scale) with unit normal n gets the noise of
the 3-D impulses of the cells (width r) around it: the stream of solid noise (§12,
viewer.core.solid.noise), each impulse with its weight w and frequency vector F (cycles/px). Each impulse xᵢ, d = x − xᵢ split into its
height h = n·d and its tangent part t = d − h n (coordinates in the tangent basis e1, e2),
becomes a 2-D Gabor kernel in the tangent plane:

- ``surface`` (Lagae et al. 2009, setup-free surface noise): the 2-D kernel at t, frequency
  |F| along the normalised projection of F (e1 where that is at most PARALLEL |F|), no phase,
  weighted by the height's envelope (with a fade f > 0, where the projection's share
  s = |proj F|/|F| is below f, F's direction is first blended toward the impulse's own
  isotropic direction R (z = 2u₁ − 1, φ = 2π u₂ of its 5th and 6th draws), b F̂ + (1 − b) R,
  b = smoothstep(0, f, s), then projected: no pinch where F meets the normal; every kernel
  keeps its frequency |F|, so the variance is the closed form's):
  w exp(−π a² h²) · K exp(−π a² |t|²) cos(2π F0 u·t) — so that the 3-D truncation |d| < r cuts
  every kernel where its envelope is 5 %, as in 2-D (an in-plane envelope alone would end
  the kernels of impulses far off the plane in discs of full amplitude);
- ``solid`` (Lagae & Drettakis 2011): the 3-D kernel restricted to the plane, weight
  w exp(−π a² h²), frequency the in-plane part of F, phase 2π (F·n) h — unfiltered
  this is w K exp(−π a² |d|²) cos(2π F·d), solid noise at x.

Both are filtered in the plane by the footprint S = s² J Jᵀ, J = the derivatives of x per
output pixel in (e1, e2) (viewer.core.l09.filtering), and truncated where tᵀB⁻¹t + h² = r²
(unfiltered: |d| = r, the 3-D distance). Each function mirrors the GLSL one named.
"""

from __future__ import annotations

import math

import numpy as np

from ..l09 import filtering
from ..model.grid import CELL_PERIOD
from ..model.params import ENVELOPE_CUTOFF, GaborParams
from ..solid.noise import cell_impulses3
from ..solid.params import Solid
from .params import KINDS, slab, variance  # noqa: F401  (the closed forms, re-exported)

PARALLEL = 1e-3  # a projection of F at most this share of |F| falls back to e1
LOG2_CUTOFF = math.log2(ENVELOPE_CUTOFF)  # exp(−π a² r² d²) = 2^(LOG2_CUTOFF d²)
CHUNK = 4096  # points evaluated at a time (bounds the temporaries)
FADE_NODES = (8, 32)  # filtered_share's faded lobes: midpoints in α (R·n = sin α) and R's azimuth
FADE_CHUNK = 512  # … faded points at a time


def solid_of(scene, params: GaborParams | None = None) -> Solid:
    """The 3-D noise whose impulses a mesh scene's surface noise uses: `params` (default the
    scene's) with the scene's direction (--direction) and elevations."""
    return Solid(params or scene.params, scene.direction, scene.elevation_min,
                 scene.elevation_max)


def tangent_basis(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal e1, e2 (P, 3) with e1 × e2 = n (gaborTangentBasis): e1 = (a × n)/|a × n|,
    a = x̂ where |n_x| < 0.9, else ŷ; e2 = n × e1."""
    a = np.where((np.abs(n[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    e1 = np.cross(a, n)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, np.cross(n, e1)


def jacobian(dx: np.ndarray, dy: np.ndarray, e1: np.ndarray, e2: np.ndarray) -> np.ndarray:
    """J (P, 2, 2): the position's derivatives per output px (dx, dy: (P, 3) px) in the
    tangent basis, J[:, i, j] = e_i · d_j (gaborSurfaceJacobian)."""
    J = np.empty((len(dx), 2, 2))
    for i, e in enumerate((e1, e2)):
        J[:, i, 0], J[:, i, 1] = (e * dx).sum(1), (e * dy).sum(1)
    return J


def noise(solid: Solid, x, n, dx=None, dy=None, kind: str = "surface",
          width: float = filtering.FILTER_WIDTH, fade: float = 0.0) -> np.ndarray:
    """Surface noise at points x (P, 3) noise px with unit normals n (P, 3), float64 (P,).

    `solid`: the 3-D noise whose impulses are used (its parameters, anisotropic direction);
    dx, dy (P, 3): ∂x/∂(output x), ∂x/∂(output y) in px per output px — the footprint of a
    Gaussian pixel of `width` output px; None: unfiltered. `kind`: ``surface`` or ``solid``;
    `fade`: the surface fade (module docstring; 0: none).
    """
    x, n = np.asarray(x, np.float64).reshape(-1, 3), np.asarray(n, np.float64).reshape(-1, 3)
    out = np.zeros(len(x))
    for start in range(0, len(x), CHUNK):
        part = slice(start, start + CHUNK)
        deriv = None if dx is None else (np.asarray(dx, np.float64).reshape(-1, 3)[part],
                                          np.asarray(dy, np.float64).reshape(-1, 3)[part])
        out[part] = _chunk(solid, x[part], n[part], deriv, kind, width, fade)
    return out


def own_directions(u: np.ndarray) -> np.ndarray:
    """Each impulse's own isotropic direction (gaborSurfaceOwnDirection): z = 2u₁ − 1,
    φ = 2π u₂ from its 5th and 6th draws `u` (cell_impulses3's), (..., 3)."""
    z = 2.0 * u[4].astype(np.float64) - 1.0
    phi = 2.0 * math.pi * u[5].astype(np.float64)
    ring = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    return np.stack([ring * np.cos(phi), ring * np.sin(phi), z], axis=-1)


def fade_weight(share, fade: float):
    """b = smoothstep(0, fade, share): 1 keeps F's direction, 0 takes the impulse's own."""
    t = np.clip(np.asarray(share, np.float64) / fade, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _chunk(solid, x, n, deriv, kind, width, fade=0.0) -> np.ndarray:
    """gaborSurfaceNoise over one chunk of points."""
    params = solid.params
    e1, e2 = tangent_basis(n)
    S = np.zeros((len(x), 2, 2)) if deriv is None else \
        filtering.footprint(jacobian(*deriv, e1, e2), width)
    h = filtering.Filter.of(S, params)
    bound = filtering.share_bound(h, params) if kind == "surface" else h.scale
    live = bound >= filtering.FILTER_FLOOR ** 2  # else the mean, 0
    out = np.zeros(len(x))
    if not live.any():
        return out
    q = x / params.radius  # cell (= radius) units
    own = np.floor(q).astype(np.int64)
    frac = q - own
    reach = int(h.cells[live].max())
    span = np.arange(-reach, reach + 1)
    offsets = np.stack(np.meshgrid(span, span, span, indexing="ij"), -1).reshape(-1, 3)
    cells, index = _distinct_cells(own[:, None, :] + offsets[None])
    found = cell_impulses3(solid, cells[:, 0], cells[:, 1], cells[:, 2])
    impulses = {key: found[key] for key in ("xi", "w", "F", "valid")}
    impulses["fade"] = fade if kind == "surface" else 0.0
    if impulses["fade"] > 0.0:
        impulses["R"] = own_directions(found["u"])
    for o, offset in enumerate(offsets):
        gap = np.maximum(np.maximum(offset - frac, frac - offset - 1.0), 0.0)
        visit = live & (np.abs(offset) <= h.cells[:, None]).all(1) \
            & ((gap * gap).sum(1) < h.reach ** 2)  # gaborCellDistance3
        out += _cell(params, frac - offset, n, e1, e2, h, impulses, index[:, o], visit, kind)
    return out


def _distinct_cells(cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct cells of `cells` (..., 3) mod CELL_PERIOD (the stream's period: equal
    impulses), (C, 3), and each entry's row among them, shape (...): one integer key per cell,
    which np.unique sorts far faster than rows."""
    c = cells.reshape(-1, 3) % CELL_PERIOD
    keys, index = np.unique((c[:, 0] * CELL_PERIOD + c[:, 1]) * CELL_PERIOD + c[:, 2],
                            return_inverse=True)
    distinct = np.stack([keys // CELL_PERIOD ** 2, keys // CELL_PERIOD % CELL_PERIOD,
                         keys % CELL_PERIOD], axis=1)
    return distinct, index.reshape(cells.shape[:-1])


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """u · v over the last axis (3 components), written out: a sum over an axis of length 3
    is numpy's slowest reduction (same order of additions, the same bits)."""
    return u[..., 0] * v[..., 0] + u[..., 1] * v[..., 1] + u[..., 2] * v[..., 2]


def _cell(params, f, n, e1, e2, h, imp, cells, visit, kind) -> np.ndarray:
    """Σ over one cell's impulses (gaborSurfaceCell); f = point − cell corner (cell units),
    `cells` each point's row of the impulse arrays `imp`. The kernels are evaluated only for
    the pairs (point, impulse) that exist, visit and lie inside the truncation."""
    row, col = np.nonzero(imp["valid"][cells] & visit[:, None])
    d = f[row] - imp["xi"][cells[row], col]  # x − xᵢ, radius units
    height = _dot(d, n[row])
    t = d - height[:, None] * n[row]
    t1, t2 = _dot(t, e1[row]), _dot(t, e2[row])
    b = h.binv[row]
    d2 = b[:, 0, 0] * t1 * t1 + 2.0 * b[:, 0, 1] * t1 * t2 + b[:, 1, 1] * t2 * t2
    inside = d2 + height * height < 1.0
    row, col, height, t1, t2, d2, b = (v[inside] for v in (row, col, height, t1, t2, d2, b))
    F, n, M = imp["F"][cells[row], col], n[row], h.M[row]
    p1, p2 = _dot(F, e1[row]), _dot(F, e2[row])
    w = imp["w"][cells[row], col] * np.exp2(LOG2_CUTOFF * height * height)  # height's envelope
    if kind == "surface":  # the projection, normalised, at |F|
        size = np.sqrt(_dot(F, F))
        if imp["fade"] > 0.0:  # faded toward the impulse's own direction where it is short
            keep = fade_weight(np.hypot(p1, p2) / size, imp["fade"])[:, None]
            mixed = size[:, None] * (keep * F / size[:, None]
                                     + (1.0 - keep) * imp["R"][cells[row], col])
            D = np.where(keep < 1.0, mixed, F)  # 1: F itself, bit for bit
            p1, p2 = _dot(D, e1[row]), _dot(D, e2[row])
        length = np.hypot(p1, p2)
        flat = length <= PARALLEL * size
        safe = np.where(flat, 1.0, length)
        fx = size * np.where(flat, 1.0, p1 / safe)
        fy = size * np.where(flat, 0.0, p2 / safe)
        phase = 0.0
    else:
        fx, fy = p1, p2
        phase = 2.0 * math.pi * params.radius * _dot(F, n) * height
    quad = M[:, 0, 0] * fx * fx + 2.0 * M[:, 0, 1] * fx * fy + M[:, 1, 1] * fy * fy
    weight = h.scale[row] * np.exp(-2.0 * math.pi ** 2 * quad)
    bx = b[:, 0, 0] * fx + b[:, 0, 1] * fy  # B⁻¹ f, cycles/px
    by = b[:, 1, 0] * fx + b[:, 1, 1] * fy
    g = params.K * np.exp2(LOG2_CUTOFF * d2) \
        * np.cos(2.0 * math.pi * params.radius * (bx * t1 + by * t2) + phase)
    return np.bincount(row, weights=w * weight * g, minlength=len(f))


def faded_lobes(F0: float, p1, p2, keep, M) -> np.ndarray:
    """E_R |H|² of faded ``surface`` kernels: the filter's lobe exp(−4π² F0² uᵀ M u) along
    u, the direction of b (p1, p2) + (1 − b) R_t (the projection (p1, p2) of F/|F|, b =
    `keep`; R_t the tangent part of R uniform on the sphere: |R_t| = cos α, R·n = sin α uniform,
    i.e. density cos α on [0, π/2], its azimuth uniform), by FADE_NODES midpoints in α (weights
    cos α, normalised) and the azimuth; float64 (P,), P = len(keep)."""
    nz, nphi = FADE_NODES
    alpha = 0.5 * math.pi * (np.arange(nz) + 0.5) / nz
    weights = np.repeat(np.cos(alpha) / np.cos(alpha).sum() / nphi, nphi)
    phi = 2.0 * math.pi * (np.arange(nphi) + 0.5) / nphi
    rx = (np.cos(alpha)[:, None] * np.cos(phi)[None]).ravel()
    ry = (np.cos(alpha)[:, None] * np.sin(phi)[None]).ravel()
    out = np.empty(len(keep))
    for start in range(0, len(keep), FADE_CHUNK):
        part = slice(start, start + FADE_CHUNK)
        b = keep[part, None]
        vx, vy = b * p1[part, None] + (1.0 - b) * rx, b * p2[part, None] + (1.0 - b) * ry
        length = np.maximum(np.hypot(vx, vy), 1e-300)
        lobe = filtering.filtered_weight(F0, vx / length, vy / length, M[part, None]) ** 2
        out[part] = lobe @ weights
    return out


def filtered_share(solid: Solid, n, dx, dy, kind: str = "surface",
                   width: float = filtering.FILTER_WIDTH, fade: float = 0.0) -> np.ndarray:
    """σ_f² / σ² of the surface noise at points with unit normals n (P, 3) and position
    derivatives dx, dy (P, 3) per output px, filtered by a Gaussian pixel of `width` px: the
    share of the variance a pixel keeps (the colour map's blur takes the rest). float64 (P,).

    As viewer.core.l09.filtering.variance in the tangent plane, det(B)^(−1/2) (E[lobe] + C)
    / (1 + C), lobe = exp(−4π² fᵀ M f) of the kernels' in-plane frequency f: ``surface``
    noise |F| along the projection of the direction (anisotropic; e1 where it is parallel to
    n) or any direction (isotropic: filtering's Bessel form); ``solid`` noise the projection
    of F itself (isotropic: its mean over F uniform on the sphere, QUADRATURE midpoints of
    cos θ between F and n). Exact for ``surface`` noise with the impulses' directions
    uniform about the normal; the DC term C scaled alike. With a `fade` the anisotropic
    ``surface`` lobe, where b < 1, is its mean over the impulses' own directions R of the
    blended direction's (faded_lobes).
    """
    params = solid.params
    n = np.asarray(n, np.float64).reshape(-1, 3)
    e1, e2 = tangent_basis(n)
    S = filtering.footprint(jacobian(np.asarray(dx, np.float64).reshape(-1, 3),
                                     np.asarray(dy, np.float64).reshape(-1, 3), e1, e2), width)
    h = filtering.Filter.of(S, params)
    F0 = params.F0
    m1 = filtering.max_eigen(h.M)
    m2 = h.M[:, 0, 0] + h.M[:, 1, 1] - m1

    def isotropic(F):  # the in-plane lobe of frequency F averaged over its direction
        c = 4.0 * math.pi ** 2 * F * F
        return np.exp(-c * m2) * filtering.bessel_i0e(0.5 * c * (m1 - m2))

    if params.isotropic and kind == "surface":
        lobes = isotropic(F0)
    elif params.isotropic:
        mid = (np.arange(filtering.QUADRATURE) + 0.5) / filtering.QUADRATURE
        lobes = np.mean([isotropic(F0 * math.sqrt(1.0 - (2.0 * m - 1.0) ** 2)) for m in mid],
                        axis=0)
    else:
        F = F0 * np.asarray(solid.unit, np.float64)
        p1, p2 = e1 @ F, e2 @ F
        keep = fade_weight(np.hypot(p1, p2) / F0, fade) if kind == "surface" and fade > 0 \
            else np.ones(len(p1))
        faded = np.flatnonzero(keep < 1.0)
        blended = faded_lobes(F0, p1[faded] / F0, p2[faded] / F0, keep[faded], h.M[faded])
        if kind == "surface":
            length = np.hypot(p1, p2)
            flat = length <= PARALLEL * F0
            safe = np.where(flat, 1.0, length)
            p1, p2 = F0 * np.where(flat, 1.0, p1 / safe), F0 * np.where(flat, 0.0, p2 / safe)
        size = np.hypot(p1, p2)
        safe = np.where(size > 0, size, 1.0)
        lobes = filtering.filtered_weight(size, p1 / safe, p2 / safe, h.M) ** 2
        lobes[faded] = blended
    C = params.carrier_term
    return h.scale * (lobes + C) / (1.0 + C)
