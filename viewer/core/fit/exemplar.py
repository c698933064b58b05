"""Exemplar textures for noise by example (docs/spec.md §7): checks, luminance, Moisan's
periodic + smooth decomposition, the spectrum estimate, the random-phase-noise baseline, the
spectral distance D and the colour map by luminance quantile. numpy only.

Images are H×W float64 arrays, row 0 = top (colour: H×W×3), in the file's own units (8-bit
files in [0, 1]). Spectra are on the unshifted FFT grid (DC at [0, 0]); bin (k, l) is the
frequency (l/W, k/H) cycles/px folded into [−½, ½).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.checks import ParamError

SIZE_MIN = 32  # smaller exemplars hold too few periods of anything to estimate a spectrum
LUMA = (0.2126, 0.7152, 0.0722)  # Rec. 709 weights, on the file's values as read
STOPS_MAX = 32  # colour maps hold at most 32 stops (viewer/core/image/colormap.py)
DISTANCE_SMOOTHING = 2.0  # D: Gaussian smoothing of the periodograms, bins
DISTANCE_FLOOR = 0.01  # D: bins where the exemplar's smoothed spectrum exceeds 1 % of its max


def check_exemplar(pixels: np.ndarray, flag: str = "exemplar") -> np.ndarray:
    """`pixels` (H×W or H×W×C) as float64, or ParamError: < 32², NaN/inf, or constant."""
    pixels = np.asarray(pixels, dtype=np.float64)
    if pixels.ndim == 3 and pixels.shape[2] == 1:
        pixels = pixels[:, :, 0]
    if pixels.ndim not in (2, 3) or min(pixels.shape[:2]) < SIZE_MIN:
        raise ParamError(flag, f"expected an image of at least {SIZE_MIN}×{SIZE_MIN} pixels, "
                               f"got {'×'.join(map(str, pixels.shape[1::-1]))}")
    if not np.all(np.isfinite(pixels)):
        raise ParamError(flag, "expected finite pixel values, got NaN or inf")
    if np.ptp(luminance(pixels)) <= 1e-9 * max(1.0, np.abs(pixels).max()):
        raise ParamError(flag, "expected a texture, got a constant image")
    return pixels


def luminance(pixels: np.ndarray) -> np.ndarray:
    """Grey images as they are; RGB(A) as Rec. 709 luminance Σ wᵢ cᵢ of the first three."""
    if pixels.ndim == 2:
        return pixels
    if pixels.shape[2] < 3:
        return pixels[:, :, 0]
    return pixels[:, :, :3] @ np.array(LUMA)


def periodic_component(image: np.ndarray) -> np.ndarray:
    """Moisan's periodic + smooth decomposition u = p + s: p, whose periodogram has no cross.

    s solves Δs = v, v the jumps across the image's borders (periodic discrete Laplacian),
    in Fourier: ŝ = v̂ / (2 cos(2πq/H) + 2 cos(2πr/W) − 4), ŝ(0, 0) = 0.
    """
    u = np.asarray(image, dtype=np.float64)
    v = np.zeros_like(u)
    v[0, :] += u[-1, :] - u[0, :]
    v[-1, :] -= u[-1, :] - u[0, :]
    v[:, 0] += u[:, -1] - u[:, 0]
    v[:, -1] -= u[:, -1] - u[:, 0]
    q = np.cos(2 * np.pi * np.fft.fftfreq(u.shape[0]))[:, None]
    r = np.cos(2 * np.pi * np.fft.fftfreq(u.shape[1]))[None, :]
    denominator = 2 * q + 2 * r - 4
    denominator[0, 0] = 1.0
    s_hat = np.fft.fft2(v) / denominator
    s_hat[0, 0] = 0.0
    return u - np.fft.ifft2(s_hat).real


def gaussian_smooth(power: np.ndarray, sigma: float) -> np.ndarray:
    """Circular Gaussian smoothing (std `sigma` bins) of a spectrum on the unshifted grid."""
    if sigma <= 0:
        return power
    ky = np.fft.fftfreq(power.shape[0])[:, None]
    kx = np.fft.fftfreq(power.shape[1])[None, :]
    transfer = np.exp(-2 * np.pi**2 * sigma**2 * (kx * kx + ky * ky))
    return np.fft.ifft2(np.fft.fft2(power) * transfer).real


def spectrum_estimate(image: np.ndarray, smoothing: float) -> np.ndarray:
    """The power spectral density of a texture, px², on its unshifted FFT grid.

    The periodogram |DFT(p − mean p)|²/(W·H) of the periodic component p (no cross of
    border discontinuities), averaged over neighbouring frequencies by a Gaussian of std
    `smoothing` bins (a smoothed periodogram: about 4π·smoothing² bins per estimate). Its
    mean over the bins is the variance of p.
    """
    p = periodic_component(image)
    power = np.abs(np.fft.fft2(p - p.mean())) ** 2 / p.size
    return np.maximum(gaussian_smooth(power, smoothing), 0.0)


def random_phase_noise(image: np.ndarray, seed: int = 0) -> np.ndarray:
    """The random-phase-noise copy (Galerne et al. 2011) of a grey texture: the DFT modulus
    of its periodic component with the phase of white noise (so the result is real), plus
    the mean. Same size, float64."""
    p = periodic_component(image)
    white = np.random.default_rng(seed).standard_normal(p.shape)
    phase = np.fft.fft2(white)
    phase /= np.maximum(np.abs(phase), 1e-300)
    spectrum = np.fft.fft2(p - p.mean())
    return np.fft.ifft2(np.abs(spectrum) * phase).real + p.mean()


def _distance_spectrum(image: np.ndarray) -> np.ndarray:
    """Hann-windowed periodogram (mean removed), smoothed by 2 bins, unit total power."""
    h, w = image.shape
    window = np.outer(np.hanning(h), np.hanning(w))
    values = (image - image.mean()) * window
    power = gaussian_smooth(np.abs(np.fft.fft2(values)) ** 2, DISTANCE_SMOOTHING)
    power = np.maximum(power, 1e-300)
    return power / power.sum()


def spectral_distance(synthesis: np.ndarray, exemplar: np.ndarray) -> float:
    """D = mean |log10(S_synth / S_exemplar)| over the bins where the exemplar's smoothed,
    normalised spectrum exceeds 1 % of its maximum (docs/spec.md §7; images of one size)."""
    if np.shape(synthesis) != np.shape(exemplar):
        raise ValueError(f"sizes differ: {np.shape(synthesis)} and {np.shape(exemplar)}")
    s = _distance_spectrum(np.asarray(synthesis, np.float64))
    e = _distance_spectrum(np.asarray(exemplar, np.float64))
    region = e > DISTANCE_FLOOR * e.max()
    return float(np.mean(np.abs(np.log10(s[region] / e[region]))))


def quantile_colormap(pixels: np.ndarray, mean: float, contrast: float,
                      stops: int = STOPS_MAX) -> tuple:
    """A colour map that turns a Gaussian grey of this mean and contrast into the exemplar's
    colours: stop k sits at the display value mean + contrast · z_k, z_k the standard normal
    quantile of q_k = (k + ½)/stops, with the mean colour of the exemplar's pixels whose
    luminance falls in the k-th quantile bin (a histogram match, on the luminance ranks).

    Returns the stops as ``({"value": v, "color": [r, g, b]}, …)``, values rising in [0, 1].
    """
    rgb = pixels[:, :, :3].reshape(-1, 3)
    order = np.argsort(luminance(pixels).ravel(), kind="stable")
    out = []
    for k, part in enumerate(np.array_split(order, stops)):
        z = math.sqrt(2.0) * _erfinv(2.0 * (k + 0.5) / stops - 1.0)
        value = min(1.0, max(0.0, mean + contrast * z))
        colour = np.clip(rgb[part].mean(axis=0), 0.0, 1.0)
        out.append({"value": round(value, 6), "color": [round(float(c), 6) for c in colour]})
    return tuple(out)


def _erfinv(y: float) -> float:
    """erf⁻¹(y), |y| < 1, by Newton's method on math.erf (exact to float64)."""
    x = 0.0
    for _ in range(60):
        step = (math.erf(x) - y) / (2.0 / math.sqrt(math.pi) * math.exp(-x * x))
        x -= step
        if abs(step) < 1e-15:
            break
    return x


def comparison_panels(exemplar: np.ndarray, synthesis: np.ndarray) -> np.ndarray:
    """`--view panels` of a fit: exemplar | synthesis over their spectra, (2H, 2W) in [0, 1].

    Top: the two images as grey levels (clamped to [0, 1]); bottom: their D spectra
    (Hann-windowed, smoothed, unit total) centred on DC, +fy up, on a log scale of three
    decades below the exemplar's maximum (both with the exemplar's, so they compare).
    """
    spectra = [np.fft.fftshift(_distance_spectrum(np.asarray(image, np.float64)))[::-1]
               for image in (exemplar, synthesis)]
    peak = spectra[0].max()
    logs = [np.clip(1.0 + np.log10(s / peak) / 3.0, 0.0, 1.0) for s in spectra]
    top = np.hstack([np.clip(exemplar, 0.0, 1.0), np.clip(synthesis, 0.0, 1.0)])
    return np.vstack([top, np.hstack(logs)])
