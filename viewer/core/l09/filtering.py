"""Analytic filtering of Gabor noise (docs/spec.md "Anti-aliasing"): the closed forms, numpy.

A Gabor kernel convolved with a Gaussian pixel filter of covariance S (noise px²) is again a
Gabor kernel (Lagae et al. 2009 §4). With B = I + 2π a² S its frequency is B⁻¹ f, its weight
det(B)^(−1/2) exp(−2π² fᵀ S B⁻¹ f) and its envelope exp(−π a² xᵀ B⁻¹ x). The footprint of an
output pixel is S = s² J Jᵀ, J = ∂(noise px)/∂(output px), s the filter's standard deviation in
output px. Each function mirrors the one of shaders/lib/gabor.glsl named in its docstring.

Symmetric 2×2 matrices are carried as arrays of shape (..., 2, 2), any leading shape.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from ..model.params import GaborParams

FILTER_WIDTH = 0.5  # default s, output px (GABOR_FILTER_WIDTH)
FILTER_CELLS = 2  # cells visited each side of a point's own cell, at most (GABOR_FILTER_CELLS)
FILTER_FLOOR = 1e-3  # below this fraction of σ the filtered noise is its mean (GABOR_FILTER_FLOOR)
QUADRATURE = 16  # midpoints per axis of the band-limited variance (GABOR_FILTER_QUADRATURE)


def max_eigen(A: np.ndarray) -> np.ndarray:
    """Largest eigenvalue of symmetric 2×2 matrices A (..., 2, 2) (gaborMaxEigen)."""
    mid = 0.5 * (A[..., 0, 0] + A[..., 1, 1])
    dev = 0.5 * (A[..., 0, 0] - A[..., 1, 1])
    return mid + np.sqrt(dev * dev + A[..., 0, 1] * A[..., 0, 1])


def footprint(J, s: float = FILTER_WIDTH) -> np.ndarray:
    """S = s² J Jᵀ, px², shape of J (..., 2, 2); a non-finite J gives S = 0 (gaborFootprint).

    J[..., i, j] = ∂(noise coordinate i)/∂(output coordinate j); at zoom z, I / z.
    """
    J = np.asarray(J, dtype=np.float64)
    with np.errstate(invalid="ignore", over="ignore"):
        S = s * s * (J @ np.swapaxes(J, -1, -2))
    size = np.abs(S[..., 0, 0]) + np.abs(S[..., 1, 1]) + np.abs(S[..., 0, 1])
    with np.errstate(invalid="ignore"):
        good = np.isfinite(size) & (size < 1e30)
    return np.where(good[..., None, None], np.nan_to_num(S), 0.0)


class Filter(namedtuple("Filter", "binv M scale reach cells")):
    """What the filtered kernels need of a footprint S (GaborFilter), arrays of S's shape.

    binv: B⁻¹ (..., 2, 2); M = S B⁻¹ (..., 2, 2), symmetric; scale = det(B)^(−1/2); reach =
    sqrt(λmax(B)), the support in radius units; cells = min(ceil(reach), FILTER_CELLS).
    """

    __slots__ = ()

    @classmethod
    def of(cls, S: np.ndarray, params: GaborParams) -> Filter:
        B = np.eye(2) + 2.0 * math.pi * params.a**2 * np.asarray(S, dtype=np.float64)
        det = B[..., 0, 0] * B[..., 1, 1] - B[..., 0, 1] * B[..., 1, 0]
        adj = np.stack([np.stack([B[..., 1, 1], -B[..., 0, 1]], -1),
                        np.stack([-B[..., 1, 0], B[..., 0, 0]], -1)], -2)
        binv = adj / det[..., None, None]
        reach = np.sqrt(max_eigen(B))
        cells = np.minimum(np.ceil(reach), FILTER_CELLS).astype(np.int64)
        return cls(binv, S @ binv, 1.0 / np.sqrt(det), reach, cells)


def filtered_weight(F, ux, uy, M: np.ndarray) -> np.ndarray:
    """exp(−2π² F² uᵀ M u): the filter's damping of a kernel of frequency F along u
    (gaborFilteredWeight); F, ux, uy broadcast against M's leading shape."""
    quad = M[..., 0, 0] * ux * ux + 2.0 * M[..., 0, 1] * ux * uy + M[..., 1, 1] * uy * uy
    return np.exp(-2.0 * math.pi**2 * F * F * quad)


def bessel_i0e(x: np.ndarray) -> np.ndarray:
    """exp(−x) I0(x), x ≥ 0, Abramowitz & Stegun 9.8.1–9.8.2 (gaborBesselI0e)."""
    x = np.asarray(x, dtype=np.float64)
    t = x * x / 14.0625
    small = np.exp(-x) * (1.0 + t * (3.5156229 + t * (3.0899424 + t * (1.2067492
                          + t * (0.2659732 + t * (0.0360768 + t * 0.0045813))))))
    t = 3.75 / np.maximum(x, 3.75)
    large = (0.39894228 + t * (0.01328592 + t * (0.00225319 + t * (-0.00157565
             + t * (0.00916281 + t * (-0.02057706 + t * (0.02635537 + t * (-0.01647633
             + t * 0.00392377)))))))) / np.sqrt(np.maximum(x, 3.75))
    return np.where(x < 3.75, small, large)


def _lobes(h: Filter, params: GaborParams) -> np.ndarray:
    """E over the kernels of exp(−4π² fᵀ M f) (gaborFilteredCarrier, gaborBandFilteredCarrier).

    Anisotropic: the one f; isotropic: exp(−c m₂) I0e(c (m₁ − m₂)/2), c = 4π² F0², m₁ ≥ m₂
    the eigenvalues of M; band-limited: QUADRATURE² midpoints over (F, ω).
    """
    if params.spectrum_table:  # by weight over the atoms, each its own frequency vector
        fx, fy, p = (np.array(column, dtype=np.float64) for column in zip(*params.atoms))
        F = np.hypot(fx, fy)
        safe = np.where(F > 0, F, 1.0)
        ux, uy = np.where(F > 0, fx / safe, 1.0), fy / safe  # an atom at DC: any direction
        lobes = filtered_weight(F, ux, uy, h.M[..., None, :, :]) ** 2
        return np.sum(lobes * p / p.sum(), axis=-1)
    if params.band_limited:
        n = QUADRATURE
        mid = (np.arange(n) + 0.5) / n
        F = params.F0_min + (params.F0_max - params.F0_min) * mid
        w = params.omega_min + (params.omega_max - params.omega_min) * mid
        F, w = np.meshgrid(F, w, indexing="ij")
        M = h.M[..., None, None, :, :]
        return np.mean(filtered_weight(F, np.cos(w), np.sin(w), M) ** 2, axis=(-2, -1))
    if params.mode == "anisotropic":
        return filtered_weight(params.F0, math.cos(params.omega0), math.sin(params.omega0),
                               h.M) ** 2
    c = 4.0 * math.pi**2 * params.F0**2
    m1 = max_eigen(h.M)
    m2 = h.M[..., 0, 0] + h.M[..., 1, 1] - m1
    return np.exp(-c * m2) * bessel_i0e(0.5 * c * (m1 - m2))


def _cross(params: GaborParams) -> float:
    """The kernels' DC term exp(−2π F0²/a²), averaged over their frequencies
    (GaborParams.carrier_term, the one place it is computed)."""
    return params.carrier_term


def variance(params: GaborParams, S) -> np.ndarray:
    """Variance of the filtered noise, closed form (gaborVarianceFiltered), shape of S[..., 0, 0].

    σ_f² = λ/3 · K²/(4a²) · det(B)^(−1/2) · (E[exp(−4π² fᵀ S B⁻¹ f)] + exp(−2π F0²/a²)):
    ∫ |G(f)|² |H(f)|² df with |H(f)|² = exp(−4π² fᵀ S f). S = 0 gives params.variance.
    """
    h = Filter.of(np.asarray(S, dtype=np.float64), params)
    envelope = params.density / 3.0 * params.K**2 / (4.0 * params.a**2) * params.window_energy
    return envelope * h.scale * (_lobes(h, params) + _cross(params))


def share_bound(h: Filter, params: GaborParams) -> np.ndarray:
    """An upper bound of σ_f² / σ² (gaborFilteredShare): the lobes damped as along M's
    smallest eigenvalue at the lowest frequency. Below FILTER_FLOOR² the noise is its mean."""
    F = params.F0_min if params.band_limited else 0.0 if params.spectrum_table else params.F0
    m2 = h.M[..., 0, 0] + h.M[..., 1, 1] - max_eigen(h.M)
    cross = _cross(params)
    return h.scale * (np.exp(-4.0 * math.pi**2 * F * F * m2) + cross) / (1.0 + cross)


def transfer(fx, fy, S) -> np.ndarray:
    """|H(f)|² = exp(−4π² fᵀ S f) of the pixel filter (fx, fy cycles/px; S (2, 2) px²)."""
    S = np.asarray(S, dtype=np.float64)
    return np.exp(-4.0 * math.pi**2 * (S[0, 0] * fx * fx + 2.0 * S[0, 1] * fx * fy
                                         + S[1, 1] * fy * fy))


def zoom_jacobian(zoom: float) -> np.ndarray:
    """J of a view at `zoom` output px per noise px, unrotated: I / zoom."""
    return np.eye(2) / zoom
