"""Readouts of the preview window: a noise image's statistics and spectrum against the closed
forms of docs/spec.md §2 and §3. numpy only, no OpenGL."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from . import signals
from ..model.checks import ParamError
from ..model.params import GaborParams
from ..model.scene import Scene
from ..l09.spectrum import expected_on_grid, periodogram, radial_profile

HISTOGRAM_BINS = 61
HISTOGRAM_SPAN = 4.0  # the histogram covers ±4σ
PROFILE_BINS = 48


@dataclass(frozen=True)
class Histogram:
    """Value density of an image against N(0, σ²) (σ_f² for a filtered scene), both per
    unit of N.

    Attributes
    ----------
    centres, density : ndarray
        Bin centres and the measured density (integrates to the fraction inside ±4σ).
    normal : ndarray
        The normal density N(0, σ²) at the bin centres (σ_f for a filtered scene).
    """

    centres: np.ndarray
    density: np.ndarray
    normal: np.ndarray
    label: str = "N(0, σ²)"  # the reference law (``signal_law``: the signal's own)


@dataclass(frozen=True)
class Profile:
    """Radial means of the periodogram and of the closed form S(f)/Δ² on the same grid.

    Attributes
    ----------
    radius : ndarray
        Ring centres, cycles per noise px.
    measured, expected : ndarray
        Ring means of |DFT(N − mean)|²/(W·H) and of S(f)·zoom² (the sampling Δ = 1/zoom).
    """

    radius: np.ndarray
    measured: np.ndarray
    expected: np.ndarray


def normal_density(x: np.ndarray, sigma: float) -> np.ndarray:
    """The density of N(0, σ²) at x."""
    return np.exp(-0.5 * (np.asarray(x) / sigma) ** 2) / (sigma * math.sqrt(2.0 * math.pi))


def histogram(noise: np.ndarray, params: GaborParams | Scene,
              bins: int = HISTOGRAM_BINS) -> Histogram:
    """The density of the noise values over ±4σ against N(0, σ²), σ from the closed form
    (docs/spec.md §2): the parameters', or a Scene's (a layered design: σ of the weighted
    sum; a filtered scene: σ_f, Scene.filtered_sigma, of the image it filters)."""
    if isinstance(params, Scene) and params.signal != "value":
        return _signal_histogram(noise, params, bins)
    sigma = params.filtered_sigma if isinstance(params, Scene) else params.sigma
    span = HISTOGRAM_SPAN * sigma
    counts, edges = np.histogram(np.asarray(noise, np.float64), bins=bins, range=(-span, span))
    width = edges[1] - edges[0]
    centres = 0.5 * (edges[1:] + edges[:-1])
    return Histogram(centres, counts / (noise.size * width), normal_density(centres, sigma),
                     "N(0, σ_f²)" if isinstance(params, Scene) and params.filter else "N(0, σ²)")


def signal_law(scene: Scene) -> tuple:
    """(label, value range, density function, standard deviation) of the law a signal's
    values follow for a circular Gaussian sum (C ≈ 0, many kernels; docs/spec.md §10),
    unfiltered: imag N(0, σ_im²); phase uniform; phasor sine the arcsine law, sawtooth
    uniform, square two-point {0: 1 − D, 1: D} (as densities of the first and last bins);
    intensity Rayleigh with E|S|² = σ_I². A filtered flat sine phasor's arcsine law spans
    0.5 ± A/2, A = exp(−s_ψ²/2) (viewer.core.image.signals.blur)."""
    if scene.signal == "imag":
        s = scene.part_sigma("imag_sigma")
        return "N(0, σ_im²)", (-HISTOGRAM_SPAN * s, HISTOGRAM_SPAN * s), \
            lambda x: normal_density(x, max(s, 1e-300)), s
    if scene.signal == "intensity":
        s2 = scene.part_sigma("intensity_scale") ** 2 / 2.0  # Rayleigh: E r² = 2 s²
        return "Rayleigh (circular)", (0.0, 4.0 * math.sqrt(2.0 * s2)), \
            lambda r: r / s2 * np.exp(-r * r / (2.0 * s2)), math.sqrt((4.0 - math.pi) / 2.0 * s2)
    if scene.signal == "phasor" and scene.profile == "sine":  # filtered: on 0.5 ± A/2
        amplitude = math.exp(-0.5 * float(np.max(signals.blur(scene))) ** 2) \
            if scene.view == "noise" else 1.0
        return "arcsine", (0.0, 1.0), lambda y: _arcsine(y, amplitude), \
            amplitude * math.sqrt(0.125)
    if scene.signal == "phasor" and scene.profile == "square":
        duty = scene.duty
        return f"two-point, P(1) = {duty:g}", (0.0, 1.0), None, math.sqrt(duty * (1.0 - duty))
    return "uniform", (0.0, 1.0), np.ones_like, math.sqrt(1.0 / 12.0)


def _arcsine(y, amplitude: float):
    """Density of 0.5 − (A/2) cos θ, θ uniform: 1/(π sqrt(u(1 − u)))/A, u = 0.5 + (y − 0.5)/A."""
    u = 0.5 + (np.asarray(y) - 0.5) / amplitude
    inside = (u > 0.0) & (u < 1.0)
    return np.where(inside, 1.0 / (math.pi * amplitude
                                   * np.sqrt(np.clip(u * (1.0 - u), 1e-12, None))), 0.0)


def _signal_histogram(values: np.ndarray, scene: Scene, bins: int) -> Histogram:
    label, (low, high), density, _ = signal_law(scene)
    counts, edges = np.histogram(np.asarray(values, np.float64), bins=bins, range=(low, high))
    width = edges[1] - edges[0]
    centres = 0.5 * (edges[1:] + edges[:-1])
    if density is None:  # the two-point law: its masses as densities of the end bins
        expected = np.zeros(bins)
        expected[0], expected[-1] = (1.0 - scene.duty) / width, scene.duty / width
    else:
        expected = density(centres)
    return Histogram(centres, counts / (values.size * width), expected, label)


def spectrum_profile(noise: np.ndarray, scene: Scene, bins: int = PROFILE_BINS) -> Profile | None:
    """Radial profiles of a noise image of `scene` and of its closed form (docs/spec.md §3).

    The image samples noise space every 1/zoom px, so its periodogram lives on the spectrum
    grid of fmax = zoom/2 (the periodogram view's grid). None where that grid is not a valid
    scene (zoom above 2000). Another signal than the value: its periodogram, no closed form
    (``expected`` NaN).
    """
    height, width = noise.shape
    try:
        grid = dataclasses.replace(scene, view="periodogram", width=width, height=height,
                                   fmax=scene.zoom / 2.0)
    except ParamError:
        return None
    radius, measured = radial_profile(periodogram(noise), grid, bins)
    if scene.signal != "value":  # the closed form S(f) is the value's (NaN: none)
        return Profile(radius, measured, np.full(radius.shape, np.nan))
    _, expected = radial_profile(expected_on_grid(grid) * scene.zoom**2, grid, bins)
    return Profile(radius, measured, expected)
