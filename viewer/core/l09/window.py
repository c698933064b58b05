"""The smooth kernel window (docs/spec.md §2, §3): the window itself, and the radial Fourier transform of the
windowed envelope, tabulated once on the host as cubic pieces, and its lookup
(gaborEnvelopeSpectrum's numpy twin, line for line). numpy only.

The envelope exp(−π a² |x|²) W(|x|²/r²) transforms to (1/a²) T(|f|/a), where with
u = |x|/r and L = π a² r² = −ln(cutoff)

    T(x) = 2L ∫₀¹ exp(−L u²) W(u²) J0(β x u) u du,   β = 2 √(π L),

the Gaussian's exp(−π x²) where the window is 1 everywhere (and r infinite).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..model.params import ENVELOPE_CUTOFF, TAPER_START, WINDOW_SPECTRUM_SIZE as SIZE

REACH = 40.0  # the table covers x = |f|/a in [0, REACH); beyond, T is taken as 0
NODES = (160, 64)  # Gauss–Legendre nodes over u in [0, 0.8] and [0.8, 1] (W is smooth on each)
ANGLES = 80  # midpoints over θ in [0, π/2] of J0(z) = (2/π) ∫₀^(π/2) cos(z sin θ) dθ


def window(d2: np.ndarray) -> np.ndarray:
    """The smooth window at d2 = |d|² (radius units), 1 − smoothstep(TAPER_START, 1, d2)
    (params.smooth_window, gaborKernelWindow)."""
    t = np.clip((d2 - TAPER_START) / (1.0 - TAPER_START), 0.0, 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


def transform(x: np.ndarray) -> np.ndarray:
    """T(x), float64, by quadrature: Gauss–Legendre in u on the window's two smooth pieces,
    J0 by the midpoint rule in θ (exact to rounding for β x < 4 ANGLES − 30)."""
    L = -math.log(ENVELOPE_CUTOFF)
    (inner, w_inner), (taper, w_taper) = (np.polynomial.legendre.leggauss(n) for n in NODES)
    u = np.concatenate([0.4 * (inner + 1.0), 0.9 + 0.1 * taper])
    du = np.concatenate([0.4 * w_inner, 0.1 * w_taper])
    profile = 2.0 * L * np.exp(-L * u * u) * window(u * u) * u * du
    sines = np.sin(0.5 * math.pi * (np.arange(ANGLES) + 0.5) / ANGLES)
    beta = 2.0 * math.sqrt(math.pi * L)
    x = np.asarray(x, np.float64)
    out = np.empty(x.shape)
    for index, value in np.ndenumerate(x):
        out[index] = profile @ np.cos(beta * value * np.outer(u, sines)).mean(axis=1)
    return out


@functools.cache
def table() -> np.ndarray:
    """The cubic pieces, float32, shape (SIZE, 4): piece k holds c with T(x) ≈ c0 + s (c1 +
    s (c2 + s c3)), t = SIZE √(x / REACH), k = ⌊t⌋, s = t − k; each the cubic through T at
    s = 0, 1/3, 2/3, 1 (within 4e-7 of T; |T| < 5e-7 beyond REACH)."""
    t = np.arange(3 * SIZE + 1) / 3.0
    values = transform(REACH * (t / SIZE) ** 2)
    samples = np.stack([values[i:-1:3] if i < 3 else values[3::3] for i in range(4)], axis=1)
    vandermonde = np.vander(np.arange(4) / 3.0, 4, increasing=True)
    return np.linalg.solve(vandermonde, samples.T).T.astype(np.float32)


def envelope_spectrum(x2: np.ndarray) -> np.ndarray:
    """T at x² = |v|²/a² from the table (gaborEnvelopeSpectrum), float64; 0 from REACH on."""
    t = SIZE * np.sqrt(np.sqrt(np.asarray(x2, np.float64)) / REACH)
    k = np.minimum(t.astype(np.int64), SIZE - 1)
    s = t - k
    c = table().astype(np.float64)[k]
    value = ((c[..., 3] * s + c[..., 2]) * s + c[..., 1]) * s + c[..., 0]
    return np.where(t < SIZE, value, 0.0)
