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

from ..image.channels import stops as normal_stops
from ..image.colormap import apply as colormap_apply
from ..model.checks import ParamError

SIZE_MIN = 32  # smaller exemplars hold too few periods of anything to estimate a spectrum
LUMA = (0.2126, 0.7152, 0.0722)  # Rec. 709 weights, on the file's values as read
STOPS_MAX = 32  # colour maps hold at most 32 stops (viewer/core/image/colormap.py)
DISTANCE_SMOOTHING = 2.0  # D: Gaussian smoothing of the periodograms, bins
DISTANCE_FLOOR = 1e-4  # D: bins above the estimate's noise floor, at least 1e-4 of its max …
FLOOR_BAND = 0.45  # … and above twice its median beyond 0.45 cycles/px (white noise, 8 bits)
TAPERS = 3  # multitaper: sine tapers per axis (TAPERS² periodograms averaged)
BAND_WIDTH = 0.05  # band_powers: radial bands 0.05 cycles/px wide, up to Nyquist (0.5)
BAND_SHARE = 0.005  # … compared where the exemplar's band holds ≥ 0.5 % of its power
BAND_RANGE = (0.8, 1.25)  # … within this ratio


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


def sine_tapers(n: int, count: int) -> np.ndarray:
    """The first `count` sine tapers of length n, orthonormal rows: √(2/(n+1)) sin(πk(i+1)/(n+1))."""
    i = np.arange(1, n + 1)
    k = np.arange(1, count + 1)[:, None]
    return math.sqrt(2.0 / (n + 1)) * np.sin(np.pi * k * i / (n + 1))


def multitaper(image: np.ndarray, tapers: int = TAPERS) -> np.ndarray:
    """The sine-multitaper estimate of the power spectral density, px², unshifted FFT grid
    (mean removed; its mean over the bins is about the variance)."""
    u = np.asarray(image, np.float64)
    u = u - u.mean()
    rows, cols = sine_tapers(u.shape[0], tapers), sine_tapers(u.shape[1], tapers)
    total = np.zeros(u.shape)
    half = np.fft.rfft(u[None, :, :] * cols[:, None, :], axis=2)  # (tapers, H, W//2+1)
    for vy in rows:
        spectra = np.fft.fft(half * vy[None, :, None], axis=1)
        power = np.sum(np.abs(spectra) ** 2, axis=0)
        total += _full(power, u.shape[1])
    return total / tapers**2


def _full(half: np.ndarray, width: int) -> np.ndarray:
    """The full FFT grid of a real image's rfft power (Hermitian symmetry)."""
    out = np.empty((half.shape[0], width))
    out[:, : half.shape[1]] = half
    rest = width - half.shape[1]
    if rest:
        mirror = half[:, 1: rest + 1][:, ::-1]
        out[:, half.shape[1]:] = np.roll(mirror[::-1], 1, axis=0)
    return out


def spectral_window(n: int, tapers: int = TAPERS) -> np.ndarray:
    """The tapers' mean spectral window on the n-bin FFT axis, summing to 1."""
    return np.mean(np.abs(np.fft.fft(sine_tapers(n, tapers), axis=1)) ** 2, axis=0) / n


def window_variance(n: int, tapers: int = TAPERS) -> float:
    """σ_W², cycles²/px²: the variance of the tapers' mean spectral window along an axis of n px."""
    fine = 16 * n
    window = np.mean(np.abs(np.fft.fft(sine_tapers(n, tapers), n=fine, axis=1)) ** 2, axis=0)
    f = np.fft.fftfreq(fine)
    return float(np.sum(f * f * window) / np.sum(window))


def random_phase_noise(image: np.ndarray, seed: int = 0) -> np.ndarray:
    """The random-phase-noise copy (Galerne et al. 2011) of a texture: the DFT modulus of its
    periodic component with the phase of white noise (so the result is real), plus the
    mean; a colour image (H×W×3): each channel's DFT times the same white noise's phase
    factor, so the channels' cross-spectra are kept. Same size, float64."""
    white = np.random.default_rng(seed).standard_normal(image.shape[:2])
    phase = np.fft.fft2(white)
    phase /= np.maximum(np.abs(phase), 1e-300)
    if image.ndim == 3:
        planes = [periodic_component(image[:, :, c]) for c in range(image.shape[2])]
        return np.stack([np.fft.ifft2(np.fft.fft2(p - p.mean()) * phase).real + p.mean()
                         for p in planes], axis=-1)
    p = periodic_component(image)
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


def _radius(shape) -> np.ndarray:
    """|f| in cycles/px of each bin of the unshifted FFT grid of `shape`."""
    return np.hypot(*np.meshgrid(np.fft.fftfreq(shape[0]), np.fft.fftfreq(shape[1]),
                                 indexing="ij"))


def noise_floor(power: np.ndarray) -> float:
    """The level below which a D spectrum is the estimate's floor, not the texture: twice
    its median beyond FLOOR_BAND cycles/px (white noise such as 8-bit rounding), at least
    DISTANCE_FLOOR of its maximum (the Hann window's leakage, float precision)."""
    radius = _radius(power.shape)
    outer = power[radius >= FLOOR_BAND]
    return max(DISTANCE_FLOOR * float(power.max()), 2.0 * float(np.median(outer)))


def spectral_distance(synthesis: np.ndarray, exemplar: np.ndarray) -> float:
    """D = mean |log10(S_synth / S_exemplar)| over the bins where the exemplar's smoothed,
    normalised spectrum is above its noise floor (docs/spec.md §7; images of one size)."""
    return _distances([synthesis], exemplar)[0]


def _distances(syntheses, exemplar: np.ndarray) -> list[float]:
    """spectral_distance of each of `syntheses` to one exemplar, its spectrum taken once."""
    for synthesis in syntheses:
        if np.shape(synthesis) != np.shape(exemplar):
            raise ValueError(f"sizes differ: {np.shape(synthesis)} and {np.shape(exemplar)}")
    e = _distance_spectrum(np.asarray(exemplar, np.float64))
    region = e > noise_floor(e)
    return [float(np.mean(np.abs(np.log10(
        _distance_spectrum(np.asarray(synthesis, np.float64))[region] / e[region]))))
        for synthesis in syntheses]


def band_powers(power: np.ndarray) -> np.ndarray:
    """Shares of a spectrum's power (unshifted grid) per radial band [k, k + 1)·BAND_WIDTH
    cycles/px below Nyquist, relative to the whole (the corners beyond ½ count in the whole)."""
    radius = _radius(power.shape)
    bands = round(0.5 / BAND_WIDTH)
    index = np.minimum((radius / BAND_WIDTH).astype(int), bands)
    return np.bincount(index.ravel(), weights=power.ravel(), minlength=bands + 1)[:bands] \
        / max(float(power.sum()), 1e-300)


def band_ratios(made: np.ndarray, exemplar: np.ndarray) -> list:
    """(band start, exemplar's share, ratio made/exemplar) of every band that holds at least
    BAND_SHARE of the exemplar's power (spectra on one grid)."""
    e, m = band_powers(exemplar), band_powers(made)
    return [(k * BAND_WIDTH, float(e[k]), float(m[k] / e[k])) for k in range(len(e))
            if e[k] >= BAND_SHARE]


def bands_kept(made: np.ndarray, exemplar: np.ndarray) -> bool:
    """Every band_ratios ratio within BAND_RANGE."""
    low, high = BAND_RANGE
    return all(low <= ratio <= high for _, _, ratio in band_ratios(made, exemplar))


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
    for z, part in zip(normal_stops(stops).tolist(), np.array_split(order, stops)):
        value = min(1.0, max(0.0, mean + contrast * z))
        colour = np.clip(rgb[part].mean(axis=0), 0.0, 1.0)
        out.append({"value": round(value, 6), "color": [round(float(c), 6) for c in colour]})
    return tuple(out)


def comparison_panels(exemplar: np.ndarray, synthesis: np.ndarray, colormap="grey") -> np.ndarray:
    """`--view panels` of a fit: exemplar | synthesis over their spectra, (2H, 2W, 3) in [0, 1].

    Top: the exemplar as it is (grey, or its colours) and the synthesis' grey levels through
    the design's colour map (clamped to [0, 1]); bottom: the two D spectra (Hann-windowed,
    smoothed, unit total) of the luminance and the synthesis, centred on DC, +fy up, on a log
    scale of three decades below the exemplar's maximum (both with the exemplar's, so they
    compare).
    """
    grey = luminance(exemplar)
    spectra = [np.fft.fftshift(_distance_spectrum(luminance(np.asarray(image, np.float64))))[::-1]
               for image in (grey, synthesis)]
    peak = spectra[0].max()
    logs = [np.clip(1.0 + np.log10(s / peak) / 3.0, 0.0, 1.0) for s in spectra]
    shown = exemplar[:, :, :3] if exemplar.ndim == 3 and exemplar.shape[2] >= 3 else \
        np.repeat(grey[:, :, None], 3, 2)
    top = np.hstack([np.clip(shown, 0.0, 1.0), synthesis_colours(synthesis, colormap)])
    bottom = np.repeat(np.hstack(logs)[:, :, None], 3, 2)
    return np.vstack([top, bottom])


def synthesis_colours(synthesis: np.ndarray, colormap="grey") -> np.ndarray:
    """A synthesis' colours (H×W×3 in [0, 1]): a colour design's RGB, or grey levels through
    the design's colour map."""
    made = np.clip(synthesis, 0.0, 1.0)
    return made if made.ndim == 3 else colormap_apply(made, colormap)


def fit_report(exemplar: np.ndarray, synthesis: np.ndarray, seed: int = 0) -> list[str]:
    """The lines `gabor fit --view panels` prints: D of the synthesis and of the exemplar's
    random-phase copy (the floor), and the synthesis/exemplar power per radial band."""
    D, floor, table = _measures(exemplar, synthesis, seed)
    return [f"D {D:.3f} over the bins above the estimate's noise floor; the random-phase "
            f"copy's {floor:.3f} ({D / max(floor, 1e-300):.2f}×)",
            f"power synthesis/exemplar per band of {BAND_WIDTH} cycles/px holding ≥ "
            f"{100 * BAND_SHARE:g} % (band start, ratio): {table}"]


def channel_report(exemplar: np.ndarray, synthesis: np.ndarray, mean, basis,
                   seed: int = 0) -> list[str]:
    """The lines `gabor fit --view panels` adds for a colour exemplar: per decorrelated
    channel k (the rows of `basis`, about `mean`), the exemplar's and the synthesis' colours
    (H×W×3) projected on its axis, (X − μ)·bₖ, measured as fit_report measures the luminance."""
    mean, lines = np.asarray(mean, np.float64), []
    for k, axis in enumerate(np.asarray(basis, np.float64)):
        own, made = ((np.asarray(x, np.float64)[..., :3] - mean) @ axis
                     for x in (exemplar, synthesis))
        D, floor, table = _measures(own, made, seed)
        lines.append(f"channel {k} (axis {', '.join(f'{c:.2f}' for c in axis)}; std "
                     f"{own.std():.3g}, synthesis {made.std():.3g}): D {D:.3f}, the random-phase "
                     f"copy's {floor:.3f} ({D / max(floor, 1e-300):.2f}×); bands: {table}")
    return lines


def _measures(exemplar: np.ndarray, synthesis: np.ndarray, seed: int) -> tuple:
    """(D, D of the exemplar's random-phase copy, the band table as text) of a grey image."""
    D, floor = _distances([synthesis, random_phase_noise(exemplar, seed + 1)], exemplar)
    bands = band_ratios(multitaper(synthesis), multitaper(exemplar))
    return D, floor, ", ".join(f"{start:.2f} {ratio:.2f}" for start, _, ratio in bands)
