"""Closed forms of solid noise's slices (docs/spec.md §12): the power spectrum of the slice
z = const (the 3-D spectrum integrated along the normal) and the variance of the filtered
slice. numpy only; imports neither the renderers nor viewer.core.l09.spectrum (which uses it).

A mode's kernels are described by carrier samples: frequency vectors F d (cycles/px) with
probabilities. One sample for anisotropic noise; isotropic noise uses its own Bessel form over
64 midpoints of the polar angle; band-limited noise 8 × 16 × 8 midpoints of (F, azimuth, d_z).
"""

from __future__ import annotations

import math

import numpy as np

from ..l09.filtering import Filter, bessel_i0e, filtered_weight, max_eigen
from .params import Solid

Z_MIDPOINTS = 64  # isotropic: midpoints of the polar angle on [0, π/2]
BAND_SAMPLES = (8, 16, 8)  # band-limited: midpoints of F, azimuth, d_z


def _midpoints(n: int) -> np.ndarray:
    return (np.arange(n) + 0.5) / n


def carrier_samples(solid: Solid) -> tuple[np.ndarray, np.ndarray]:
    """(F (n, 3) cycles/px, p (n,)): the kernels' frequency vectors and their probabilities
    (anisotropic: one; band-limited: the midpoints of BAND_SAMPLES; isotropic: d_z = cos α
    at Z_MIDPOINTS midpoints α of [0, π/2], weighted sin α (d_z uniform on [0, 1], sampled
    evenly in the in-plane magnitude F0 sin α, which the slice's disk needs near its centre),
    at azimuth 0, for the Bessel form that averages the azimuth)."""
    p = solid.params
    if p.mode == "anisotropic":
        return np.array([[p.F0 * c for c in solid.unit]]), np.ones(1)
    if p.isotropic:  # z = cos α, α midpoints on [0, π/2] weighted sin α: even in F√(1 − z²)
        alpha = 0.5 * math.pi * _midpoints(Z_MIDPOINTS)
        F = p.F0 * np.stack([np.sin(alpha), np.zeros_like(alpha), np.cos(alpha)], axis=1)
        return F, np.sin(alpha) / np.sin(alpha).sum()
    nF, nphi, nz = BAND_SAMPLES
    _, low, high = p.angles
    z_min, z_span = solid.z_range
    F = p.F0_min + (p.F0_max - p.F0_min) * _midpoints(nF)
    phi = low + (high - low) * _midpoints(nphi)
    z = z_min + z_span * _midpoints(nz)
    F, phi, z = (a.ravel() for a in np.meshgrid(F, phi, z, indexing="ij"))
    s = np.sqrt(np.maximum(1.0 - z * z, 0.0))
    vectors = F[:, None] * np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=1)
    return vectors, np.full(len(F), 1.0 / len(F))


def slice_density(solid: Solid) -> float:
    """The slice's 2-D equivalent density λ₃ / (√2 a): its spectra are §3's at this λ."""
    return solid.density / (math.sqrt(2.0) * solid.params.a)


def slice_spectrum(solid: Solid, fx, fy) -> np.ndarray:
    """Power spectrum of the slice, px², shape of fx·fy (docs/spec.md §12):
    λ₃/3 · K²/(4√2 a⁵) · E[ε(f − F d_xy) + ε(f + F d_xy) + 2 exp(−2π(|f|² + F²)/a²)],
    ε(v) = exp(−2π|v|²/a²); isotropic through the azimuth's Bessel form. The DC term
    factors as 2 exp(−2π|f|²/a²) E[exp(−2π F²/a²)]."""
    p = solid.params
    fx, fy = np.broadcast_arrays(np.asarray(fx, np.float64), np.asarray(fy, np.float64))
    scale = slice_density(solid) / 3.0 * p.K**2 / (4.0 * p.a**4)
    s = 2.0 * math.pi / p.a**2
    rho2 = fx * fx + fy * fy
    F, prob = carrier_samples(solid)
    dc = float(np.sum(prob * np.exp(-s * np.sum(F * F, axis=1))))
    lobes = _ring_lobes(s, F, prob, rho2) if p.isotropic else _lobe_pairs(s, F, prob, fx, fy)
    return scale * (lobes + 2.0 * dc * np.exp(-s * rho2))


def _ring_lobes(s: float, F: np.ndarray, prob: np.ndarray, rho2: np.ndarray) -> np.ndarray:
    """E over the samples of the azimuth's mean of the two lobes, 2 exp(−s(ρ − F_xy)²)
    I0e(2s F_xy ρ), ρ² = rho2 (cycles/px)²; evaluated once per distinct ρ² (a centred grid
    holds each about eight times), shape of rho2."""
    unique, where = np.unique(rho2.ravel(), return_inverse=True)
    rho = np.sqrt(unique)
    total = np.zeros(rho.shape)
    for (Fx, Fy, _), weight in zip(F, prob):
        inplane = math.sqrt(Fx * Fx + Fy * Fy)
        total += weight * 2.0 * np.exp(-s * (rho - inplane) ** 2) \
            * bessel_i0e(2.0 * s * inplane * rho)
    return total[where].reshape(rho2.shape)


def _lobe_pairs(s: float, F: np.ndarray, prob: np.ndarray, fx: np.ndarray,
                fy: np.ndarray) -> np.ndarray:
    """E over the samples of ε(f − F_xy) + ε(f + F_xy), shape of fx. On a grid (fx constant
    down its columns, fy along its rows, as np.meshgrid gives) each Gaussian factors as
    exp(−s(fx − Fx)²) exp(−s(fy − Fy)²), and the sum over the 2n lobes is one matrix product
    (H, 2n) @ (2n, W)."""
    Fx, Fy = np.concatenate([F[:, 0], -F[:, 0]]), np.concatenate([F[:, 1], -F[:, 1]])
    weight = np.concatenate([prob, prob])
    if fx.ndim == 2 and fx.size and (fx == fx[:1]).all() and (fy == fy[:, :1]).all():
        along_x = np.exp(-s * (fx[0][None, :] - Fx[:, None]) ** 2)
        along_y = np.exp(-s * (fy[:, 0][:, None] - Fy[None, :]) ** 2)
        return (along_y * weight) @ along_x
    total = np.zeros(fx.shape)
    for x, y, w in zip(Fx, Fy, weight):
        total += w * np.exp(-s * ((fx - x) ** 2 + (fy - y) ** 2))
    return total


def filtered_variance(solid: Solid, S) -> np.ndarray:
    """Variance of the slice filtered by a Gaussian footprint S (px², (..., 2, 2)):
    λ₃/(√2 a)/3 · K²/(4a²) · det(B)^(−1/2) · (E exp(−4π² f_xyᵀ S B⁻¹ f_xy) + C) — §2's
    filtered variance at the slice's density, C the full-|F| DC term; S = 0 gives σ²."""
    p = solid.params
    h = Filter.of(np.asarray(S, dtype=np.float64), p)
    F, prob = carrier_samples(solid)
    lobes = np.zeros(np.shape(h.scale))
    for (Fx, Fy, _), weight in zip(F, prob):
        inplane = math.hypot(Fx, Fy)
        if p.isotropic:  # the azimuth's mean, as the 2-D isotropic form
            c = 4.0 * math.pi**2 * inplane**2
            m1 = max_eigen(h.M)
            m2 = h.M[..., 0, 0] + h.M[..., 1, 1] - m1
            lobes = lobes + weight * np.exp(-c * m2) * bessel_i0e(0.5 * c * (m1 - m2))
        else:
            u = (Fx / inplane, Fy / inplane) if inplane > 0 else (1.0, 0.0)
            lobes = lobes + weight * filtered_weight(inplane, *u, h.M) ** 2
    envelope = slice_density(solid) / 3.0 * p.K**2 / (4.0 * p.a**2)
    return envelope * h.scale * (lobes + solid.carrier_energy)


def expected_periodogram3(scene, heights: int = 32) -> np.ndarray:
    """The exact expectation of the dim-3 ``periodogram`` view, H×W on the spectrum grid:
    like viewer.core.l09.spectrum.expected_periodogram, with the slice's kernels truncated in 3-D
    (a kernel at height offset dz is cut at |x|² + dz² = r²: 2-D disks of radius
    √(r² − dz²)), averaged over `heights` midpoints of dz on (−r, r) and over
    ``direction_samples``, times λ₃ E[w²] dz-spacing; then the window's triangle."""
    solid = scene.solid
    r, width, height = solid.radius, scene.width, scene.height
    step = 1.0 / (2.0 * scene.fmax)
    x = (np.arange(width) - width // 2) * step
    y = (np.arange(height) - height // 2) * step
    X, Y = np.meshgrid(x, y)
    vectors = carrier_samples(solid)[0]
    dz = r * (2.0 * _midpoints(heights) - 1.0)
    power = np.zeros((height, width))
    for F in vectors:
        for h in dz:
            inside = X * X + Y * Y + h * h < r * r
            p, K = solid.params, solid.params.K
            kernel = K * np.exp(-np.pi * p.a**2 * (X * X + Y * Y + h * h)) \
                * np.cos(2.0 * np.pi * (F[0] * X + F[1] * Y + F[2] * h))
            sampled = np.where(inside, kernel, 0.0)
            power += np.abs(np.fft.fft2(np.fft.ifftshift(sampled))) ** 2
    power *= solid.density / 3.0 * (2.0 * r / heights) * step**2 / len(vectors)
    autocovariance = np.fft.ifft2(power).real
    lag_x, lag_y = np.fft.fftfreq(width) * width, np.fft.fftfreq(height) * height
    triangle = np.outer(1 - np.abs(lag_y) / height, 1 - np.abs(lag_x) / width)
    return np.fft.fftshift(np.fft.fft2(autocovariance * triangle).real)[::-1]
