"""Noise on surfaces (docs/spec.md §13): the numpy twin of shaders/gabor_surface.glsl, and
the variances of both surface noises. numpy only.

A surface point x (noise px; mesh position × mesh scale) with unit normal n gets the noise of
the 3-D impulses of the cells (width r) around it. Each impulse xᵢ, d = x − xᵢ split into its
height h = n·d and its tangent part t = d − h n (coordinates in the tangent basis e1, e2),
becomes a 2-D Gabor kernel in the tangent plane:

- ``surface`` (Lagae et al. 2009, setup-free surface noise): the 2-D kernel at t, frequency
  F0 along the normalised projection of the impulse's 3-D direction (e1 where that is
  shorter than PARALLEL), no phase, weighted by the height's envelope:
  w exp(−π a² h²) · K exp(−π a² |t|²) cos(2π F0 u·t) — so that the 3-D truncation |d| < r cuts
  every kernel where its envelope is 5 %, as in 2-D (an in-plane envelope alone would end
  the kernels of impulses far off the plane in discs of full amplitude);
- ``solid`` (Lagae & Drettakis 2011): the 3-D kernel restricted to the plane, weight
  w exp(−π a² h²), frequency the in-plane part of F0·dir, phase 2π F0 (dir·n) h — unfiltered
  this is w K exp(−π a² |d|²) cos(2π F0 dir·d), solid noise at x.

Both are filtered in the plane by the footprint S = s² J Jᵀ, J = the derivatives of x per
output pixel in (e1, e2) (viewer.core.filtering), and truncated where tᵀB⁻¹t + h² = r²
(unfiltered: |d| = r, the 3-D distance). Each function mirrors the GLSL one named.
"""

from __future__ import annotations

import math

import numpy as np

from . import filtering
from .params import ENVELOPE_CUTOFF, GaborParams
from .surface_stream import cell_impulses3

KINDS = ("surface", "solid")
PARALLEL = 1e-3  # a projected direction shorter than this falls back to e1 (gaborSurfaceDirection)
LOG2_CUTOFF = math.log2(ENVELOPE_CUTOFF)  # exp(−π a² r² d²) = 2^(LOG2_CUTOFF d²)
CHUNK = 4096  # points evaluated at a time (bounds the temporaries)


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


def noise(params: GaborParams, x, n, dx=None, dy=None, kind: str = "surface",
          direction=None, width: float = filtering.FILTER_WIDTH) -> np.ndarray:
    """Surface noise at points x (P, 3) noise px with unit normals n (P, 3), float64 (P,).

    dx, dy (P, 3): ∂x/∂(output x), ∂x/∂(output y) in px per output px — the footprint of a
    Gaussian pixel of `width` output px; None: unfiltered. `kind`: ``surface`` or ``solid``;
    `direction`: the anisotropic kernels' 3-D direction (default (cos ω0, sin ω0, 0)).
    """
    x, n = np.asarray(x, np.float64).reshape(-1, 3), np.asarray(n, np.float64).reshape(-1, 3)
    out = np.zeros(len(x))
    for start in range(0, len(x), CHUNK):
        part = slice(start, start + CHUNK)
        deriv = None if dx is None else (np.asarray(dx, np.float64).reshape(-1, 3)[part],
                                          np.asarray(dy, np.float64).reshape(-1, 3)[part])
        out[part] = _chunk(params, x[part], n[part], deriv, kind, direction, width)
    return out


def _chunk(params, x, n, deriv, kind, direction, width) -> np.ndarray:
    """gaborSurfaceNoise over one chunk of points."""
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
    cells, index = np.unique((own[:, None, :] + offsets[None]).reshape(-1, 3), axis=0,
                             return_inverse=True)
    index = index.reshape(len(x), len(offsets))
    impulses = cell_impulses3(params, cells, direction)
    for o, offset in enumerate(offsets):
        gap = np.maximum(np.maximum(offset - frac, frac - offset - 1.0), 0.0)
        visit = live & (np.abs(offset) <= h.cells[:, None]).all(1) \
            & ((gap * gap).sum(1) < h.reach ** 2)  # gaborCellDistance3
        rows = index[:, o]
        out += _cell(params, frac - offset, n, e1, e2, h, {k: v[rows] for k, v in
                                                           impulses.items()}, visit, kind)
    return out


def _cell(params, f, n, e1, e2, h, imp, visit, kind) -> np.ndarray:
    """Σ over one cell's impulses (gaborSurfaceCell); f = point − cell corner (cell units)."""
    d = f[:, None, :] - imp["pos"]  # x − xᵢ, radius units
    height = (d * n[:, None, :]).sum(-1)
    t = d - height[..., None] * n[:, None, :]
    t1, t2 = (t * e1[:, None, :]).sum(-1), (t * e2[:, None, :]).sum(-1)
    b = h.binv
    d2 = b[:, 0, 0, None] * t1 * t1 + 2.0 * b[:, 0, 1, None] * t1 * t2 + b[:, 1, 1, None] * t2 * t2
    keep = imp["valid"] & visit[:, None] & (d2 + height * height < 1.0)
    de1, de2 = (imp["dir"] * e1[:, None, :]).sum(-1), (imp["dir"] * e2[:, None, :]).sum(-1)
    w = imp["w"] * np.exp2(LOG2_CUTOFF * height * height)  # the height's envelope
    if kind == "surface":  # gaborSurfaceDirection: the projection, normalised
        length = np.hypot(de1, de2)
        flat = length < PARALLEL
        safe = np.where(flat, 1.0, length)
        u1, u2 = np.where(flat, 1.0, de1 / safe), np.where(flat, 0.0, de2 / safe)
        fx, fy, phase = params.F0 * u1, params.F0 * u2, 0.0
    else:
        dn = (imp["dir"] * n[:, None, :]).sum(-1)
        fx, fy = params.F0 * de1, params.F0 * de2
        phase = 2.0 * math.pi * params.F0 * params.radius * dn * height
    M = h.M
    quad = M[:, 0, 0, None] * fx * fx + 2.0 * M[:, 0, 1, None] * fx * fy + M[:, 1, 1, None] * fy * fy
    weight = h.scale[:, None] * np.exp(-2.0 * math.pi ** 2 * quad)
    bx = b[:, 0, 0, None] * fx + b[:, 0, 1, None] * fy  # B⁻¹ f, cycles/px
    by = b[:, 1, 0, None] * fx + b[:, 1, 1, None] * fy
    g = params.K * np.exp2(LOG2_CUTOFF * d2) \
        * np.cos(2.0 * math.pi * params.radius * (bx * t1 + by * t2) + phase)
    return np.where(keep, w * weight * g, 0.0).sum(1)


def slab() -> float:
    """∫ exp(−2π a² h²) (1 − exp(−2π a² (r² − h²))) dh over |h| < r, in units of r:
    erf(X) √π / X − 2 exp(−X²), X² = −2 ln(cutoff) (1.7434 at the 5 % cutoff): the
    effective thickness of the impulses' layer that reaches a surface point."""
    X = math.sqrt(-2.0 * math.log(ENVELOPE_CUTOFF))
    return math.erf(X) * math.sqrt(math.pi) / X - 2.0 * math.exp(-X * X)


def variance(params: GaborParams, kind: str) -> float:
    """σ² of the unfiltered surface noise (K² units), λ₃ = impulses / r³,
    C = exp(−2π F0²/a²):

    solid: λ₃/3 · K²/2 · (2a²)^(−3/2) · (1 + C) (solid noise's, sliced anywhere);
    surface: λ₃/3 · K²/(4a²) · (1 + C) · r · slab() — the 2-D variance of the impulses of
    the layer around the plane, each damped by its height's envelope and cut by the 3-D
    truncation (the C term scaled alike: exact where C is small).
    """
    r, a, K = params.radius, params.a, params.K
    density = params.impulses / r ** 3
    C = math.exp(-2.0 * math.pi * params.F0 ** 2 / a ** 2)
    if kind == "solid":
        return density / 3.0 * K * K / 2.0 * (2.0 * a * a) ** -1.5 * (1.0 + C)
    return density / 3.0 * K * K / (4.0 * a * a) * (1.0 + C) * r * slab()
