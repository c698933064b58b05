"""Signals of the complex sum (docs/spec.md §10): value, imag, phase, intensity and phasor
noise (Tricard et al. 2019) from S = (Re, Im), their display scales and phasor noise's
profiles, blurred by the pixel filter. numpy only; the GLSL twin is shaders/lib/gabor_signal.glsl.

A renderer draws S of a view that shows a signal as two channels (H×W×2, Re and Im); a
layered scene adds its layers' S; ``apply`` turns the sum into the signal's raw values (H×W).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.scene import Scene, is_complex

ERF_P = 0.3275911  # Abramowitz & Stegun 7.1.26: erf(x) to 1.5e-7 (gaborErfc in gabor.glsl)
ERF_A = (0.254829592, -0.284496736, 1.421413741, -1.453152027, 1.061405429)
BLUR_FLAT = 8.0  # a profile blurred by s_ψ ≥ this (harmonic 1 × e⁻³²) is its mean
TAU = 2.0 * math.pi


def apply(raw: np.ndarray, scene: Scene, top: int = 0, left: int = 0) -> np.ndarray:
    """The signal's raw values (float32 H×W) of rendered raw values: S = raw[..., 0] + i
    raw[..., 1] where the scene needs the complex sum (`top`, `left`: the band's first image
    row and column, for the plane view's per-pixel footprint), else `raw` as it is."""
    if not is_complex(scene) or raw.ndim == 2:
        return raw
    re, im = raw[..., 0].astype(np.float64), raw[..., 1].astype(np.float64)
    if scene.signal == "imag":
        values = im
    elif scene.signal == "intensity":
        values = np.hypot(re, im)
    else:
        values = phase(re, im)
        if scene.signal == "phasor":
            values = profile(values, scene.profile, scene.duty,
                             blur(scene, top, raw.shape[0], left, raw.shape[1]))
    return values.astype(np.float32)


def phase(re: np.ndarray, im: np.ndarray) -> np.ndarray:
    """φ = fract((atan2(Im, Re) + π)/2π) ∈ [0, 1) (gaborSignalPhase); 0.5 where S = 0."""
    turns = (np.arctan2(im, re) + math.pi) / TAU
    return turns - np.floor(turns)


def profile(phi: np.ndarray, name: str, duty: float, blur=0.0) -> np.ndarray:
    """Phasor noise y(φ) ∈ [0, 1] (gaborProfile), blurred in ψ = 2πφ by a Gaussian of
    standard deviation `blur` radians (scalar or per pixel; 0: the profile itself).

    sine ``0.5 − 0.5 cos ψ``; sawtooth ``φ``; square 1 where |φ − 0.5| < D/2. Blurred, each
    harmonic k is multiplied by exp(−k² s²/2): sine in closed form, the others as sums of
    Gaussian integrals over the profile's jumps (``_blurred``).
    """
    phi = np.asarray(phi, dtype=np.float64)
    s = np.broadcast_to(np.asarray(blur, dtype=np.float64), phi.shape)
    if name == "sine":
        return 0.5 - 0.5 * np.exp(-0.5 * s * s) * np.cos(TAU * phi)
    if not np.any(s > 0.0):
        if name == "sawtooth":
            return phi
        return (np.abs(phi - 0.5) < 0.5 * duty).astype(np.float64)
    return _blurred(phi, name, duty, s)


def _blurred(phi, name: str, duty: float, s) -> np.ndarray:
    """The sawtooth or square profile convolved with a Gaussian of s radians in ψ; the mean
    (1/2, D) where s ≥ BLUR_FLAT, the sharp profile where s = 0."""
    flat, sharp = s >= BLUR_FLAT, s <= 0.0
    safe = np.where(flat | sharp, 1.0, s)
    images = int(math.ceil(BLUR_FLAT * 6.0 / TAU)) + 1  # ±6 s reaches this many periods
    if name == "sawtooth":
        out, mean, unblurred = _blurred_sawtooth(phi, safe, images), 0.5, phi
    else:
        out, mean = _blurred_square(phi, duty, safe, images), duty
        unblurred = (np.abs(phi - 0.5) < 0.5 * duty).astype(np.float64)
    out = np.where(sharp, unblurred, out)
    return np.clip(np.where(flat, mean, out), 0.0, 1.0)


def _blurred_sawtooth(phi, s, images: int) -> np.ndarray:
    """φ − Σₙ≥₁ Φ((ψ − 2πn)/s) + Σₙ≤₀ Φ((2πn − ψ)/s), ψ = 2πφ: the blurred floor of ψ/2π
    taken from the ramp."""
    psi, out = TAU * phi, phi.copy()
    for n in range(-images + 1, 1):
        out += _gauss_cdf((TAU * n - psi) / s)
    for n in range(1, images + 1):
        out -= _gauss_cdf((psi - TAU * n) / s)
    return out


def _blurred_square(phi, duty: float, s, images: int) -> np.ndarray:
    """Σₙ [Φ((ψ − ψ₀ + 2πn)/s) − Φ((ψ − ψ₁ + 2πn)/s)], ψ₀,₁ = π ∓ πD: the pulses' images."""
    psi = TAU * phi
    low, high = math.pi * (1.0 - duty), math.pi * (1.0 + duty)
    out = np.zeros_like(phi)
    for n in range(-images, images + 1):
        out += _gauss_cdf((psi - low + TAU * n) / s) - _gauss_cdf((psi - high + TAU * n) / s)
    return out


def _gauss_cdf(x: np.ndarray) -> np.ndarray:
    """Φ(x) = (1 + erf(x/√2))/2 with erf by Abramowitz & Stegun 7.1.26 (vectorised)."""
    z = np.abs(x) / math.sqrt(2.0)
    t = 1.0 / (1.0 + ERF_P * z)
    poly = t * (ERF_A[0] + t * (ERF_A[1] + t * (ERF_A[2] + t * (ERF_A[3] + t * ERF_A[4]))))
    erf = 1.0 - poly * np.exp(-z * z)
    return 0.5 + 0.5 * np.sign(x) * erf


def blur(scene: Scene, top: int = 0, rows: int | None = None, left: int = 0,
         cols: int | None = None):
    """s_ψ = 2π sqrt(f₀ᵀ S f₀) of the filtered phasor (radians; 0 unfiltered), f₀ = F0 ω0
    (anisotropic: Scene refuses the filtered phasor otherwise); the flat views' S is one
    matrix, the plane view's each pixel's (rows `top` …, columns `left` … of the image)."""
    if not scene.filter:
        return 0.0
    omega0 = scene.params.angles[0]
    f = scene.params.F0 * np.array([math.cos(omega0), math.sin(omega0)])
    S = scene.footprint  # (viewer.core.l09.filtering, loaded with the first filtered scene)
    if scene.view == "plane":
        from ..l09 import filtering
        from ..surface import plane

        px, py = scene.pixel_offsets()
        rows = scene.height - top if rows is None else rows
        px = px[left:] if cols is None else px[left:left + cols]
        _, _, _, J = plane.ground(scene, *np.meshgrid(px, py[top:top + rows]))
        S = filtering.footprint(J, scene.filter_width)
    q = np.einsum("i,...ij,j->...", f, S, f)
    return TAU * np.sqrt(np.maximum(q, 0.0))


def display(values: np.ndarray, scene: Scene) -> np.ndarray:
    """Display value (float64, unclamped) of a signal's raw values (§10): imag
    0.5 + 0.5 Im/(3σ_im) (0.5 where σ_im = 0), intensity |S|/(3σ_I), phase and phasor as
    they are; value is not handled here (viewer.core.image.display)."""
    if scene.signal == "imag":
        sigma = scene.part_sigma("imag_sigma")
        return 0.5 + (0.5 * values / (3.0 * sigma) if sigma > 0.0 else 0.0 * values)
    if scene.signal == "intensity":
        return values / (3.0 * scene.part_sigma("intensity_scale"))
    return values
