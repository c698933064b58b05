"""Readouts of the preview window: a noise image's statistics and spectrum against the closed
forms of docs/spec.md §2 and §3. numpy only, no OpenGL."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .checks import ParamError
from .params import GaborParams
from .scene import Scene
from .spectrum import expected_on_grid, periodogram, radial_profile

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
    sigma = params.filtered_sigma if isinstance(params, Scene) else params.sigma
    span = HISTOGRAM_SPAN * sigma
    counts, edges = np.histogram(np.asarray(noise, np.float64), bins=bins, range=(-span, span))
    width = edges[1] - edges[0]
    centres = 0.5 * (edges[1:] + edges[:-1])
    return Histogram(centres, counts / (noise.size * width), normal_density(centres, sigma))


def spectrum_profile(noise: np.ndarray, scene: Scene, bins: int = PROFILE_BINS) -> Profile | None:
    """Radial profiles of a noise image of `scene` and of its closed form (docs/spec.md §3).

    The image samples noise space every 1/zoom px, so its periodogram lives on the spectrum
    grid of fmax = zoom/2 (the periodogram view's grid). None where that grid is not a valid
    scene (zoom above 2000).
    """
    height, width = noise.shape
    try:
        grid = dataclasses.replace(scene, view="periodogram", width=width, height=height,
                                   fmax=scene.zoom / 2.0)
    except ParamError:
        return None
    radius, measured = radial_profile(periodogram(noise), grid, bins)
    _, expected = radial_profile(expected_on_grid(grid) * scene.zoom**2, grid, bins)
    return Profile(radius, measured, expected)
