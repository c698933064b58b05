"""The spectral domain (docs/spec.md §3): peaks, rings and levels against the closed forms, pooled
over seeds; GLSL and numpy agree on every spectral view."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from viewer.core.l09 import reference, spectrum
from viewer.api import render_scene
from viewer.core.model.presets import PRESETS
from viewer.core import GaborParams, Scene

SEEDS = [7919 * k + 3 for k in range(8)]


def seeded(scene: Scene, seed: int) -> Scene:
    return dataclasses.replace(scene, params=dataclasses.replace(scene.params, seed=seed))


def pooled(scene: Scene, seeds=SEEDS) -> np.ndarray:
    """The view of `scene` averaged over seeds (GL backend)."""
    return np.mean([render_scene(seeded(scene, s), "gl", "egl") for s in seeds], axis=0)


def centroid_near(values: np.ndarray, scene: Scene, F: np.ndarray) -> np.ndarray:
    """Power-weighted mean frequency over the half plane f · F > 0."""
    fx, fy = np.meshgrid(*scene.frequencies())
    half = fx * F[0] + fy * F[1] > 0
    return np.array([np.sum(fx * values * half), np.sum(fy * values * half)]) / np.sum(values * half)


def distance_to_centre(scene: Scene) -> np.ndarray:
    """|f| for isotropic noise, distance to the nearer of ±F for anisotropic noise, H×W."""
    fx, fy = np.meshgrid(*scene.frequencies())
    p = scene.params
    if p.isotropic:
        return np.hypot(fx, fy)
    Fx, Fy = p.F0 * np.cos(p.omega0), p.F0 * np.sin(p.omega0)
    return np.minimum(np.hypot(fx - Fx, fy - Fy), np.hypot(fx + Fx, fy + Fy))


def peak_frequency(values: np.ndarray, scene: Scene) -> np.ndarray:
    fx, fy = scene.frequencies()
    row, col = np.unravel_index(np.argmax(values), values.shape)
    return np.array([fx[col], fy[row]])


ANISO = Scene(params=PRESETS["report-aniso-1"], width=256, height=256)  # F0 0.2, ω0 0.8
ISO = Scene(params=PRESETS["report-iso-1"], width=512, height=512)
BIN = 1.0 / 256


def test_spectrum_grid_puts_dc_where_spec_says():
    fx, fy = Scene(width=8, height=6).frequencies()
    assert fx[4] == 0 and fy[2] == 0 and fy[0] > 0 > fy[-1]  # DC: column W/2, row H/2 − 1
    assert np.allclose(np.diff(fx), 1 / 8) and np.allclose(np.diff(fy), -1 / 6)


@pytest.mark.slow
@pytest.mark.parametrize("view", ["noise-spectrum", "periodogram"])
def test_anisotropic_peak_at_plus_minus_F_not_mirrored(view):
    scene = dataclasses.replace(ANISO, view=view)
    values = pooled(scene)
    p = scene.params
    F = p.F0 * np.array([np.cos(p.omega0), np.sin(p.omega0)])
    assert np.linalg.norm(centroid_near(values, scene, F) - F) <= BIN
    peak = peak_frequency(values, scene)  # the single brightest bin: noisy for a periodogram
    assert min(np.linalg.norm(peak - F), np.linalg.norm(peak + F)) <= 4 * BIN
    mirrored = np.array([F[0], -F[1]])
    assert min(np.linalg.norm(peak - mirrored), np.linalg.norm(peak + mirrored)) > 0.1
    assert np.linalg.norm(centroid_near(values, scene, mirrored) - mirrored) > 0.1


def test_kernel_spectrum_view_is_eq2_to_float32():
    scene = dataclasses.replace(ANISO, view="kernel-spectrum", fmax=0.3, width=200, height=150)
    fx, fy = np.meshgrid(*scene.frequencies())
    p = scene.params
    F = p.F0 * np.array([np.cos(p.omega0), np.sin(p.omega0)])
    eq2 = p.K / (2 * p.a**2) * (np.exp(-np.pi * ((fx - F[0])**2 + (fy - F[1])**2) / p.a**2)
                                + np.exp(-np.pi * ((fx + F[0])**2 + (fy + F[1])**2) / p.a**2))
    got = render_scene(scene, "gl", "egl")
    assert np.abs(got - eq2).max() <= 2e-6 * eq2.max()
    assert peak_frequency(got, scene) == pytest.approx(peak_frequency(eq2, scene))


@pytest.mark.slow
def test_isotropic_ring_radius_and_sector_spread():
    scene = dataclasses.replace(ISO, view="periodogram")
    measured = pooled(scene)
    expected = spectrum.expected_on_grid(scene)
    radius, closed = spectrum.mean_radius(measured, scene), spectrum.mean_radius(expected, scene)
    assert abs(radius / closed - 1) < 0.03
    assert abs(closed - scene.params.F0) < 0.01  # the ring sits at ≈ F0
    sectors = spectrum.sector_energy(measured, scene)
    assert (sectors.max() - sectors.min()) / sectors.mean() < 0.10


@pytest.mark.slow
@pytest.mark.parametrize("base", [ANISO, dataclasses.replace(ISO, width=256, height=256)],
                         ids=["aniso", "iso"])
@pytest.mark.parametrize("view", ["periodogram", "noise-spectrum"])
def test_levels_match_closed_form(base, view):
    """Pooled over 8 seeds: estimate / closed form over the region above 10 % of the peak.

    A single periodogram bin has a standard deviation equal to its mean, so 8 seeds cannot
    bound bins one by one; the ratio is taken over the region, and over 4 rings of it
    around the spectrum's centre (±F, or the ring's mean radius), of equal bin counts. Per ring the periodogram is compared with its exact expectation
    (``expected_periodogram``: truncated kernels, finite window): against the untruncated
    closed form it reads up to 1.3 at the region's edge (measured, see the issue note).
    """
    scene = dataclasses.replace(base, view=view)
    measured = pooled(scene)
    closed = spectrum.expected_on_grid(scene)
    region = closed > 0.1 * closed.max()
    assert 0.9 <= measured[region].sum() / closed[region].sum() <= 1.1
    reference_levels = spectrum.expected_periodogram(scene) if view == "periodogram" else closed
    distance = distance_to_centre(scene)
    if scene.params.isotropic:
        distance = np.abs(distance - distance[region].mean())
    edges = np.quantile(distance[region], [0.25, 0.5, 0.75])  # rings of equal bin count
    rings = np.digitize(distance, edges)
    for ring in range(4):
        inside = region & (rings == ring)
        assert inside.sum() >= 80
        assert 0.9 <= measured[inside].sum() / reference_levels[inside].sum() <= 1.1


def test_expected_periodogram_keeps_the_variance():
    """Truncation removes exp(−2πa²r²) = 0.25 % of the energy; the window keeps C(0)."""
    scene = dataclasses.replace(ANISO, view="periodogram")
    expected = spectrum.expected_periodogram(scene)
    assert expected.mean() == pytest.approx(scene.params.variance * (1 - 0.0025), rel=2e-3)


def test_parseval_periodogram_mean_is_sample_variance():
    noise = render_scene(dataclasses.replace(ANISO, width=200, height=120), "gl", "egl")
    power = spectrum.periodogram(noise)
    assert power.dtype == np.float32  # float32 throughout: rounding ~1e-7 of the variance
    assert power.mean(dtype=np.float64) == pytest.approx(noise.astype(np.float64).var(),
                                                         rel=1e-6)
    assert power[120 - 1 - 60, 100] == pytest.approx(0.0, abs=1e-9)  # DC of N − mean


@pytest.mark.parametrize("shape", [(8, 8), (7, 9), (6, 5), (33, 64)])
def test_periodogram_is_the_complex_fft_of_the_whole_image(shape):
    """The real FFT and Hermitian symmetry give every bin of |fft2|² (float64, independent)."""
    image = np.random.default_rng(sum(shape)).normal(size=shape).astype(np.float32)
    values = image[::-1].astype(np.float64)
    truth = np.fft.fftshift(np.abs(np.fft.fft2(values - values.mean())) ** 2 / values.size)[::-1]
    assert np.abs(spectrum.periodogram(image) - truth).max() <= 1e-6 * truth.max()


def test_closed_forms_integrate_to_the_variance():
    for params in (PRESETS["report-aniso-2"], PRESETS["report-iso-2"], GaborParams(F0=0.01, a=0.1)):
        scene = Scene(params=params, width=1024, height=1024)
        total = spectrum.expected_on_grid(scene).sum() / (1024 * 1024)  # ∫S df, bin area 1/N
        assert total == pytest.approx(params.variance, rel=1e-3)


def test_log_i0_matches_numpy_and_stays_finite():
    z = np.array([0.0, 1.0, 50.0, 699.0, 700.0, 701.0, 1e4, 1e6])
    got = spectrum.log_i0(z)
    assert np.all(np.isfinite(got))
    assert got[:4] == pytest.approx(np.log(np.i0(z[:4])), rel=1e-12)
    assert got[5] - got[4] == pytest.approx(1 - 0.5 * np.log(701 / 700), rel=1e-6)


@pytest.mark.parametrize("view", ["kernel-spectrum", "noise-spectrum", "periodogram", "panels"])
@pytest.mark.parametrize("name", ["report-aniso-2", "report-iso-2"])
def test_glsl_matches_numpy_on_spectral_views(view, name):
    scene = Scene(params=PRESETS[name], width=64, height=48, view=view, fmax=0.4,
                  center=(-2e7, 55.5), spectrum_window=1 if view != "noise-spectrum" else 2)
    got, want = render_scene(scene, "gl", "egl"), render_scene(scene, "numpy")
    assert got.shape == want.shape
    if view == "panels":
        h, w = scene.height, scene.width
        panels = [(slice(r * h, (r + 1) * h), slice(c * w, (c + 1) * w)) for r in (0, 1) for c in (0, 1)]
    else:
        panels = [(slice(None), slice(None))]
    for panel in panels:
        scale = np.abs(want[panel]).max()
        close = np.abs(got[panel] - want[panel]) <= 1e-3 * scale
        assert close.mean() >= 0.999


def test_spectral_sum_uses_the_window_cells():
    """M = 0 sums one cell; a bigger window pools more impulses around the same cell."""
    params = GaborParams(mode="isotropic", seed=5, impulses=10)
    f = np.array([[0.06]]), np.array([[0.0]])
    one = reference.noise_spectrum(params, *f, cell=(40, 2), window=0)
    imp = reference.cell_impulses(params, np.array([40]), np.array([2]))
    w, om = imp["w"][imp["valid"]], imp["omega"][imp["valid"]]
    direct = np.sum(w**2 * reference.kernel_spectrum(params, *f, om[:, None, None])[:, 0, 0] ** 2)
    assert one[0, 0] == pytest.approx(direct / params.radius**2, rel=1e-12)
    three = reference.noise_spectrum(params, *f, cell=(40, 2), window=1)
    assert three[0, 0] != pytest.approx(one[0, 0])


def test_hann_taper_removes_the_edge_leakage_and_keeps_the_variance():
    """The '+' through DC (the image's edges: excess power on the fy = 0 row, 1/f²) falls
    with the Hann taper, pooled over seeds; the mean power still estimates the variance."""
    excess, means = {"none": [], "hann": []}, []
    for seed in (0, 1, 2):
        scene = Scene(params=GaborParams(impulses=16, seed=seed), width=256, height=256,
                      view="periodogram")
        noise = render_scene(dataclasses.replace(scene, view="noise", zoom=2 * scene.fmax), "gl")
        fx, fy = scene.frequencies()
        # 0.12 < |fx| < 0.2: far from the carrier (F0 = 0.0625, a = 0.05)
        row, band, off = int(np.argmin(np.abs(fy))), (np.abs(fx) > 0.12) & (np.abs(fx) < 0.2), \
            np.abs(fy) > 0.3
        for taper in excess:
            power = spectrum.periodogram(noise, taper)
            excess[taper].append(power[row, band].mean() / power[np.ix_(off, band)].mean() - 1)
        means.append((power.mean(dtype=np.float64), noise.astype(np.float64).var()))
        if seed == 0:
            assert np.array_equal(render_scene(dataclasses.replace(scene, taper="hann"), "gl"),
                                  power)
    assert np.mean(excess["hann"]) < 0.5 * np.mean(excess["none"])
    assert all(m == pytest.approx(v, rel=0.2) for m, v in means)
