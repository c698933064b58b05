"""Analytically filtered noise (docs/spec.md "Anti-aliasing") against independent truths.

The truth is the unfiltered noise rendered S × S per output pixel (S odd, so output pixel
centres are fine pixel centres), convolved with the same Gaussian (s·S fine px) and sampled at
the output pixel centres. The closed-form variance is checked against numerical integration
of |G(f)|² |H(f)|².
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import pairwise
from viewer.core.l09 import filtering, reference
from viewer.core.model.params import GaborParams

SUPERSAMPLE = 7
FILTER = 0.5
CENTER = (13.0, -7.0)
TRUTH_RMS = 0.03  # RMS(filtered − truth) / σ, the bound


def blur(image: np.ndarray, sd: float) -> np.ndarray:
    """Separable Gaussian of `sd` fine px (truncated at 4 sd, normalised), 'same' size."""
    radius = int(math.ceil(4 * sd))
    taps = np.exp(-0.5 * (np.arange(-radius, radius + 1) / sd) ** 2)
    taps /= taps.sum()
    rows = np.apply_along_axis(np.convolve, 1, image, taps, "same")
    return np.apply_along_axis(np.convolve, 0, rows, taps, "same")


def supersampled_truth(p: GaborParams, points, jacobian, size: int) -> np.ndarray:
    """The Gaussian-filtered noise around output pixels: `points(u, v)` maps output px offsets
    (arrays) to noise px; the fine grid has SUPERSAMPLE samples per output px and 3 px of
    margin. Returns (size, size) samples at the output pixel centres."""
    margin = 3
    k = np.arange(-margin * SUPERSAMPLE, (size + margin) * SUPERSAMPLE)
    fine = (k - SUPERSAMPLE // 2) / SUPERSAMPLE + 0.5 - size / 2  # output px offsets
    x, y = points(*np.meshgrid(fine, fine))
    values = blur(reference.noise(p, x / p.radius, y / p.radius), FILTER * SUPERSAMPLE)
    centres = margin * SUPERSAMPLE + SUPERSAMPLE // 2 + np.arange(size) * SUPERSAMPLE
    return values[np.ix_(centres, centres)]


def zoomed(zoom: float):
    return lambda u, v: (CENTER[0] + u / zoom, CENTER[1] + v / zoom)


def at_centres(p: GaborParams, points, jacobian, size: int):
    """(filtered, unfiltered) noise at the output pixel centres."""
    offsets = np.arange(size) + 0.5 - size / 2
    x, y = points(*np.meshgrid(offsets, offsets))
    S = filtering.footprint(jacobian, FILTER)
    return (reference.noise_filtered(p, x / p.radius, y / p.radius, S),
            reference.noise(p, x / p.radius, y / p.radius))


MODES = ("anisotropic", "isotropic", "band-limited")


def case(mode: str, F0: float) -> GaborParams:
    """a = 0.05 at F0; band-limited: the range 0.05–0.2 at F0 = 0.05, 0.15–0.25 at 0.2."""
    band = {"F0_min": 0.05, "F0_max": 0.2} if F0 < 0.1 else {"F0_min": 0.15, "F0_max": 0.25}
    return GaborParams(a=0.05, F0=F0, seed=3, mode=mode,
                       **(band if mode == "band-limited" else {}))


@pytest.mark.slow
@pytest.mark.parametrize("mode, F0, zoom", pairwise(MODES, [1.0, 0.5, 0.25, 0.125], [0.05, 0.2]))
def test_filtered_noise_is_the_pixel_average(mode, F0, zoom):
    """Every mode at every zoom, each at both F0s, and each F0 at every zoom (the pairs of
    the mode × F0 × zoom grid)."""
    p = case(mode, F0)
    size = 20
    truth = supersampled_truth(p, zoomed(zoom), None, size)
    filtered, unfiltered = at_centres(p, zoomed(zoom), filtering.zoom_jacobian(zoom), size)
    rms = np.sqrt(np.mean((filtered - truth) ** 2)) / p.sigma
    aliased = np.sqrt(np.mean((unfiltered - truth) ** 2)) / p.sigma
    assert rms <= TRUTH_RMS, f"filtered {rms:.4f} σ from the truth (unfiltered {aliased:.4f} σ)"
    assert rms < aliased  # filtering brings it closer than the point samples


def integrated_variance(p: GaborParams, S: np.ndarray) -> float:
    """λ E[w²] ∫ E|G(f)|² |H(f)|² df on a fine frequency grid (midpoints over the kernels'
    orientations and frequencies), independent of the closed form."""
    # a/10: |G|²|H|² is Gaussian of std ≥ 0.014 cycles/px here, ≥ 1.8 steps, where the
    # midpoint sum's error is ~exp(−2π² 1.8²) ≈ 1e-28, so a finer grid only costs time
    step = p.a / 10.0
    grid = np.arange(-0.6, 0.6, step) + step / 2
    fx, fy = np.meshgrid(grid, grid)
    H2 = filtering.transfer(fx, fy, S)
    if p.mode == "anisotropic":
        kernels = [(p.F0, p.omega0)]
    elif p.mode == "isotropic":
        kernels = [(p.F0, w) for w in (np.arange(64) + 0.5) / 64 * 2 * np.pi]
    else:
        mid = (np.arange(48) + 0.5) / 48
        kernels = [(p.F0_min + (p.F0_max - p.F0_min) * u, p.omega_min + (p.omega_max - p.omega_min) * v)
                   for u in mid for v in mid[::2]]
    G2 = np.mean([reference.kernel_spectrum(p, fx, fy, w, F) ** 2 for F, w in kernels], axis=0)
    return p.density / 3.0 * float(np.sum(G2 * H2)) * step * step


@pytest.mark.parametrize("mode, extra", [("anisotropic", {}), ("isotropic", {}),
                                         ("band-limited", {"F0_min": 0.02, "F0_max": 0.08})])
@pytest.mark.parametrize("S", [[[4.0, 0.0], [0.0, 4.0]], [[30.0, 12.0], [12.0, 6.0]],
                               [[0.0, 0.0], [0.0, 0.0]]])
def test_filtered_variance_closed_form(mode, extra, S):
    p = GaborParams(a=0.08, F0=0.06, omega0=0.4, mode=mode, **extra)
    S = np.array(S)
    closed = float(filtering.variance(p, S))
    assert closed == pytest.approx(integrated_variance(p, S), rel=2e-3)
    if not S.any():
        assert closed == pytest.approx(p.variance, rel=1e-12)


def test_bessel_i0e_matches_numpy():
    x = np.linspace(0.0, 60.0, 2001)
    assert np.allclose(filtering.bessel_i0e(x), np.exp(-x) * np.i0(x), rtol=5e-7, atol=0)


def test_non_finite_footprint_is_the_unfiltered_noise():
    p = GaborParams(seed=5)
    q = np.linspace(-2, 2, 50)
    for J in (np.full((2, 2), np.nan), np.array([[np.inf, 0.0], [0.0, 1.0]])):
        assert not filtering.footprint(J).any()
        got = reference.noise_filtered(p, q, 0.3 * q, filtering.footprint(J))
        assert np.allclose(got, reference.noise(p, q, 0.3 * q), atol=1e-12 * p.sigma)


def test_a_footprint_below_the_floor_is_the_mean():
    """F0 = 0.2 at zoom 1/32: σ_f ≪ 1e-3 σ, and the value is exactly 0 (no cells visited)."""
    p = GaborParams(F0=0.2)
    S = filtering.footprint(filtering.zoom_jacobian(1 / 32))
    assert math.sqrt(filtering.variance(p, S)) < 1e-3 * p.sigma
    q = np.linspace(-5, 5, 40)
    assert not reference.noise_filtered(p, q, q, S).any()


def test_low_frequency_noise_keeps_its_dc_share():
    """F0 = 0: σ_f = σ / √b, b = 1 + 2π a² s²/zoom², and stays far above the floor."""
    p = GaborParams(F0=0.0, a=0.05)
    zoom = 1 / 32
    b = 1 + 2 * math.pi * p.a**2 * FILTER**2 / zoom**2
    S = filtering.footprint(filtering.zoom_jacobian(zoom))
    assert math.sqrt(filtering.variance(p, S)) == pytest.approx(p.sigma / math.sqrt(b), rel=1e-9)


def plane_band(scene, rows, cols, margin: int = 3, supersample: int = 11):
    """Filtered, unfiltered and supersampled-truth values of the plane view over the output
    pixels rows × cols (ranges): the truth projects every fine pixel (supersample² per output
    pixel) to the ground and blurs in output px, so it includes the perspective's curvature
    that the per-pixel Jacobian leaves out. Near the horizon 7 samples per pixel alias
    themselves (the truth keeps a std of its own where the filtered noise is ~0): 11 do not."""
    from viewer.core.surface import plane

    p, anchor, r = scene.params, scene.anchor(), scene.params.radius

    def at(u, v, filtered):
        hit, ox, oy, J = plane.ground(scene, u, v)
        assert hit.all()  # the band sees only the ground
        qx, qy = anchor.frac[0] + ox / r, anchor.frac[1] + oy / r
        if filtered:
            return reference.noise_filtered(p, qx, qy, filtering.footprint(J, FILTER),
                                            anchor.cell)
        return reference.noise(p, qx, qy, anchor.cell)

    u0 = np.arange(cols.start, cols.stop) + 0.5 - scene.width / 2
    v0 = (scene.height - 1 - np.arange(rows.start, rows.stop)) + 0.5 - scene.height / 2
    u, v = np.meshgrid(u0, v0)
    fine = (np.arange(-margin * supersample, (len(u0) + margin) * supersample)
            - supersample // 2) / supersample
    fine_v = (np.arange(-margin * supersample, (len(v0) + margin) * supersample)
              - supersample // 2) / supersample
    fu, fv = np.meshgrid(u0[0] + fine, v0[0] - fine_v)
    values = blur(at(fu, fv, False), FILTER * supersample)
    cu = margin * supersample + supersample // 2 + np.arange(len(u0)) * supersample
    cv = margin * supersample + supersample // 2 + np.arange(len(v0)) * supersample
    return at(u, v, True), at(u, v, False), values[np.ix_(cv, cu)]


@pytest.mark.parametrize("band", ["horizon", "camera"])
def test_plane_view_is_the_pixel_average(band):
    """Rows 5–9 px below the horizon (each pixel's footprint spans many cells) and at the
    bottom of the image (near the camera): RMS(filtered − truth) ≤ 0.03 σ."""
    from viewer.core import Scene

    scene = Scene(params=GaborParams(F0=0.1, seed=2), width=96, height=64, view="plane",
                  pitch=15.0, camera_height=60.0)
    rows = range(22, 27) if band == "horizon" else range(56, 61)
    filtered, unfiltered, truth = plane_band(scene, rows, range(36, 60))
    sigma = scene.params.sigma
    rms = np.sqrt(np.mean((filtered - truth) ** 2)) / sigma
    aliased = np.sqrt(np.mean((unfiltered - truth) ** 2)) / sigma
    assert rms <= TRUTH_RMS, f"filtered {rms:.4f} σ from the truth (unfiltered {aliased:.4f} σ)"
    assert rms < aliased
