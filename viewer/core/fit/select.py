"""Model selection for noise by example (docs/spec.md §7): is the exemplar one Gabor noise?
numpy only.

The exemplar's spectrum is estimated by sine multitapers (Riedel & Sidorenko 1995): TAPERS²
products of the first TAPERS sine tapers per axis, their periodograms averaged, so every bin
is a mean of TAPERS² nearly independent χ²₂ values (relative std 1/TAPERS) at a resolution
of about TAPERS bins. Three closed-form noises are fitted to it — anisotropic (F⃗, a),
isotropic (F0, a), band-limited (F range, ω range, a) — by Nelder–Mead on the least-squares
misfit with the amplitude profiled out. The multitapers' spectral window widens every
Gaussian by its variance σ_W² per axis, which the fitted bandwidth gives back:
a² = a_fit² − 4π σ_W² (a Gaussian exp(−2π d²/a²) has variance a²/4π).

A candidate explains the spectrum when its goodness q, the mean over the bins that hold
either spectrum (≥ 1 % of the estimate's maximum) of TAPERS² · ((Ŝ − S)/S)², is at most
Q_MAX: q ≈ 1 for the right model (the estimator's own scatter), and a texture that is not
one Gabor noise leaves bins its candidate misses by factors. The candidates' q carry a
preference for fewer parameters: the simplest candidate whose q is within Q_SIMPLER of the
best wins (a band-limited range of width zero is an anisotropic noise; one of 2π, isotropic).
It must also keep the fine detail: its power per radial band within exemplar.BAND_RANGE of
the estimate's in every band holding ≥ exemplar.BAND_SHARE (a real texture's tail of fine
detail is what a single noise misses first). Each search is restarted once from its end.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..l09.spectrum import expected_spectrum
from .exemplar import (TAPERS, bands_kept, gaussian_smooth, multitaper, spectral_window,
                       window_variance)
from ..model.checks import ParamError
from ..model.params import GaborParams

REGION = 0.01  # q counts the bins where either spectrum holds ≥ 1 % of the estimate's maximum
FIT_REGION = 0.01  # the likelihood: bins where the estimate (smoothed by 2 bins) ≥ 1 % of its maximum
FIT_BINS = 12000  # at most this many bins in the misfit (a regular subsample)
FLOOR = 1e-4  # the likelihood's model: c·shape + 1e-4 of the estimate's maximum
Q_MAX = 3.5  # the goodness a single noise must reach to be chosen
Q_SIMPLER = 2.0  # a simpler candidate wins when its q is within 2× of the best q
A_RANGE = (0.004, 0.6)
SEARCH_SAMPLES = 1024  # the search's band-limited spectra: at most this many carrier samples


@dataclass(frozen=True)
class Candidate:
    """A closed-form noise fitted to the spectrum: its parameters (K 1, impulses as given),
    its goodness q and the number of shape parameters."""

    params: GaborParams
    q: float
    parameters: int
    bands: bool = True  # its power per radial band within exemplar.BAND_RANGE of the estimate's
    estimate: np.ndarray | None = None
    model: np.ndarray | None = None


def grid(shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Noise-space frequencies of the unshifted grid (fy up: rows run down)."""
    fy, fx = np.meshgrid(-np.fft.fftfreq(shape[0]), np.fft.fftfreq(shape[1]), indexing="ij")
    return fx, fy


def goodness(estimate: np.ndarray, model: np.ndarray, tapers: int = TAPERS) -> float:
    """q: TAPERS² · mean ((Ŝ − S)/S)² over the bins where either holds ≥ REGION of max Ŝ."""
    top = estimate.max()
    region = (estimate > REGION * top) | (model > REGION * top)
    ratio = (estimate[region] - model[region]) / np.maximum(model[region], 1e-12 * top)
    return float(tapers**2 * np.mean(ratio * ratio))


def nelder_mead(f, x0: np.ndarray, step: np.ndarray, iterations: int = 160,
                tolerance: float = 1e-7) -> np.ndarray:
    """The minimum of f near x0 (the textbook simplex: reflect, expand, contract, shrink)."""
    simplex = [np.asarray(x0, float)] + [x0 + np.eye(len(x0))[i] * step[i]
                                          for i in range(len(x0))]
    values = [f(x) for x in simplex]
    for _ in range(iterations):
        order = np.argsort(values)
        simplex, values = [simplex[i] for i in order], [values[i] for i in order]
        if abs(values[-1] - values[0]) <= tolerance * max(abs(values[0]), 1e-300):
            break
        centre = np.mean(simplex[:-1], axis=0)
        reflected = centre + (centre - simplex[-1])
        fr = f(reflected)
        if fr < values[0]:
            expanded = centre + 2.0 * (centre - simplex[-1])
            fe = f(expanded)
            simplex[-1], values[-1] = (expanded, fe) if fe < fr else (reflected, fr)
        elif fr < values[-2]:
            simplex[-1], values[-1] = reflected, fr
        else:
            inside = centre + 0.5 * (simplex[-1] - centre)
            fc = f(inside)
            if fc < values[-1]:
                simplex[-1], values[-1] = inside, fc
            else:
                simplex = [simplex[0] + 0.5 * (x - simplex[0]) for x in simplex]
                values = [values[0]] + [f(x) for x in simplex[1:]]
    return simplex[int(np.argmin(values))]


class Spectrum:
    """The estimate with its grid, the misfit's bins and the window's variance."""

    def __init__(self, image: np.ndarray, impulses: float):
        self.estimate = multitaper(image)
        self.fx, self.fy = grid(self.estimate.shape)
        self.impulses = impulses
        self.widening = 4.0 * math.pi * 0.5 * sum(window_variance(n) for n in image.shape)
        h, w = image.shape
        self.window = np.fft.rfft2(np.outer(spectral_window(h), spectral_window(w)))
        top = self.estimate.max()
        self.floor = FLOOR * top
        index = np.flatnonzero(gaussian_smooth(self.estimate, 2.0) > FIT_REGION * top)
        index = index[:: max(1, math.ceil(len(index) / FIT_BINS))]
        self.index = index
        self.target = self.estimate.ravel()[index]
        self.bx, self.by = self.fx.ravel()[index], self.fy.ravel()[index]
        self.scale = float(np.mean(self.target))  # c is fitted relative to this

    def start_c(self, shape: GaborParams | None) -> float:
        """log c of the shape's mean matching the estimate's on the misfit's bins."""
        if shape is None:
            return 0.0
        g = expected_spectrum(self._widened(shape), self.bx, self.by, SEARCH_SAMPLES)
        return math.log(max(self.scale, 1e-300) / max(float(np.mean(g)) * self.scale, 1e-300))

    def params(self, mode: str, a_fit: float, **values) -> GaborParams | None:
        """Noise parameters with the window's widening given back (None: narrower than it, or
        outside the parameters' ranges, as a search may step there)."""
        a2 = a_fit * a_fit - self.widening
        if not A_RANGE[0] ** 2 <= a2 <= A_RANGE[1] ** 2:
            return None
        try:
            return GaborParams(mode=mode, a=math.sqrt(a2), K=1.0, impulses=self.impulses,
                               **values)
        except ParamError:
            return None

    def misfit(self, shape: GaborParams | None, log_c: float) -> float:
        """The Whittle negative log-likelihood per bin, mean of log S + Ŝ/S over the misfit's
        bins, S = c·shape + the floor (inf for no shape)."""
        if shape is None:
            return math.inf
        g = expected_spectrum(self._widened(shape), self.bx, self.by, SEARCH_SAMPLES)
        model = math.exp(log_c) * g * self.scale + self.floor
        if not np.all(np.isfinite(model)):
            return math.inf
        return float(np.mean(np.log(model) + self.target / model))

    def model(self, params: GaborParams) -> np.ndarray:
        """The expected estimate of a noise, full grid: its spectrum convolved with the
        tapers' spectral window (exactly, circularly), scaled to the estimate's power."""
        g = expected_spectrum(params, self.fx, self.fy)
        g = np.fft.irfft2(np.fft.rfft2(g) * self.window, s=g.shape)
        g = np.maximum(g, 0.0)
        return g * float(np.sum(self.estimate)) / max(float(np.sum(g)), 1e-300)

    def _widened(self, params: GaborParams) -> GaborParams:
        return dataclasses.replace(params, a=math.sqrt(params.a**2 + self.widening))


def _fold(fx: float, fy: float) -> tuple[float, float]:
    return (-fx, -fy) if fy < 0 or (fy == 0 and fx < 0) else (fx, fy)


def moments(s: Spectrum) -> dict:
    """Starting points: the peak, and the power-weighted moments of the half plane."""
    e = s.estimate
    peak = int(np.argmax(e))
    px, py = _fold(float(s.fx.ravel()[peak]), float(s.fy.ravel()[peak]))
    w = np.where(e > 0.05 * e.max(), e, 0.0).ravel()
    fx, fy = s.fx.ravel(), s.fy.ravel()
    sign = np.where(fx * px + fy * py >= 0, 1.0, -1.0)
    ax, ay = fx * sign, fy * sign
    radius = np.hypot(fx, fy)
    angle = np.arctan2(ay, ax)
    total = w.sum()
    r_mean = float(np.sum(w * radius) / total)
    r_std = math.sqrt(max(float(np.sum(w * (radius - r_mean) ** 2) / total), 1e-12))
    t_mean = float(np.sum(w * angle) / total)
    t_std = math.sqrt(max(float(np.sum(w * (angle - t_mean) ** 2) / total), 1e-12))
    spread = math.sqrt(float(np.sum(w * ((ax - px) ** 2 + (ay - py) ** 2)) / total) / 2.0)
    return {"peak": (px, py), "radius": (r_mean, r_std), "angle": (t_mean, t_std),
            "a": max(2.0 * math.sqrt(math.pi) * spread, 2.0 * math.sqrt(s.widening))}


def _search(s: Spectrum, shape, x0, step, iterations: int = 200) -> np.ndarray:
    """Nelder–Mead over the shape's parameters and log c (started where the means match)."""
    x0 = np.append(np.asarray(x0, float), s.start_c(shape(x0)))
    step = np.append(np.asarray(step, float), 0.3)
    x = nelder_mead(lambda x: s.misfit(shape(x), x[-1]), x0, step, iterations)
    return nelder_mead(lambda x: s.misfit(shape(x), x[-1]), x, 0.3 * step, iterations // 2)[:-1]


def fit_anisotropic(s: Spectrum, start: dict) -> GaborParams | None:
    def shape(x):
        return s.params("anisotropic", math.exp(x[2]), F0=math.hypot(x[0], x[1]),
                        omega0=math.atan2(x[1], x[0]))

    px, py = start["peak"]
    a0 = start["a"]
    x = _search(s, shape, [px, py, math.log(a0)], [0.1 * a0, 0.1 * a0, 0.3])
    return shape(x)


def fit_isotropic(s: Spectrum, start: dict) -> GaborParams | None:
    def shape(x):
        return s.params("isotropic", math.exp(x[1]), F0=abs(x[0]))

    r, _ = start["radius"]
    a0 = start["a"]
    x = _search(s, shape, [r, math.log(a0)], [0.1 * a0, 0.3])
    return shape(x)


def fit_band_limited(s: Spectrum, start: dict) -> GaborParams | None:
    def shape(x):
        f_lo, f_hi = sorted((abs(x[0]), abs(x[1])))
        w_lo, w_hi = sorted((x[2], x[3]))
        if f_hi - f_lo < 1e-4 or w_hi - w_lo < 1e-3 or w_hi - w_lo > math.pi:
            return None
        return s.params("band-limited", math.exp(x[4]), F0_min=f_lo, F0_max=f_hi,
                        omega_min=w_lo, omega_max=w_hi, F0=0.5 * (f_lo + f_hi),
                        omega0=0.5 * (w_lo + w_hi))

    (r, r_std), (t, t_std) = start["radius"], start["angle"]
    half_r, half_t = math.sqrt(3.0) * r_std, min(math.sqrt(3.0) * t_std, math.pi / 2)
    a0 = max(start["a"] / 2.0, 2.0 * math.sqrt(s.widening))
    x0 = np.array([r - half_r, r + half_r, t - half_t, t + half_t, math.log(a0)])
    x = _search(s, shape, x0, [0.2 * half_r, 0.2 * half_r, 0.2 * half_t, 0.2 * half_t, 0.3],
                iterations=300)
    return shape(x)


def candidates(image: np.ndarray, impulses: float) -> list[Candidate]:
    """The three single-noise candidates of a grey exemplar, simplest first."""
    s = Spectrum(image, impulses)
    start = moments(s)
    out = []
    for fitter, count in ((fit_anisotropic, 3), (fit_isotropic, 2), (fit_band_limited, 5)):
        params = fitter(s, start)
        if params is not None:
            model = s.model(params)
            out.append(Candidate(params, goodness(s.estimate, model), count,
                                 bands_kept(model, s.estimate), s.estimate, model))
    return sorted(out, key=lambda c: c.parameters)


def single_noise(image: np.ndarray, impulses: float) -> Candidate | None:
    """The simplest single Gabor noise that explains the exemplar's spectrum, or None."""
    found = candidates(image, impulses)
    if not found:
        return None
    best = min(c.q for c in found)
    chosen = next(c for c in found if c.q <= Q_SIMPLER * best)
    return chosen if chosen.q <= Q_MAX and chosen.bands else None
