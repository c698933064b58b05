"""Gabor noise by example (docs/spec.md §7, issues 16 and 27): this project's own renders come
back as the one noise they are, with their parameters; a layered render as its blobs; real
textures match their spectra about as well as the random-phase-noise copy (D ≤ 1.3 D(RPN)),
much better than the best single Gabor noise, band by band (the fine detail), with the
exemplar's contrast; the solver's gap; the building blocks against independent truths."""

from __future__ import annotations

import dataclasses
import math
import os

import numpy as np
import pytest

from viewer.api import fit_exemplar, render_scene
from viewer.core import GaborParams, Layer, ParamError, Scene
from viewer.core.l09 import spectrum
from viewer.core.fit.exemplar import (
    band_ratios, check_exemplar, multitaper, periodic_component, random_phase_noise,
    sine_tapers, spectral_distance, _distance_spectrum)
from viewer.core.fit.decompose import FitOptions
from viewer.io.paramsfile import reseeded

SIZE = 512
KNOWN = {
    "layered": Scene(layers=(Layer(GaborParams(a=0.025, F0=0.125, omega0=0.0, seed=11)),
                             Layer(GaborParams(a=0.025, F0=0.125, omega0=1.5707963, seed=22))),
                     width=SIZE, height=SIZE),
}
_FITS = {}


def exemplar_of(name: str) -> np.ndarray:
    """A known-parameter exemplar in [0, 1] units: grey 0.5, contrast 0.12."""
    scene = KNOWN[name]
    raw = render_scene(scene, "gl", "egl").astype(np.float64)
    return 0.5 + 0.12 * raw / scene.sigma


def fitted(name: str):
    """(exemplar, fit) of a known scene or a scikit-image texture, computed once."""
    if name not in _FITS:
        if name in KNOWN:
            pixels = exemplar_of(name)
        else:
            data = pytest.importorskip("skimage.data", reason="scikit-image ships the textures")
            pixels = getattr(data, name)().astype(np.float64) / 255.0
        _FITS[name] = (pixels, fit_exemplar(pixels))
    return _FITS[name]


def synthesis(fit, seed: int = 12345) -> np.ndarray:
    """A --raw render of the fitted design at another seed, shifted by the display mean."""
    return render_scene(reseeded(fit.scene, seed), "gl", "egl").astype(np.float64) + fit.mean


def atom_powers(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """Every atom's frequency vector (n, 2) and its share of the design's variance."""
    F, power = [], []
    for layer in scene.layers:
        p = layer.params
        for fx, fy, w in p.atoms:
            carrier = 1.0 + math.exp(-2 * math.pi * (fx * fx + fy * fy) / p.a**2)
            F.append((fx, fy))
            power.append(layer.weight**2 * p.density / 3 * w * carrier / (4 * p.a**2))
    return np.array(F), np.array(power)


def blob_centroid(F, power, omega: float, reach: float) -> tuple[float, float]:
    """The power-weighted centroid of the atoms within `reach` of the blob at angle omega
    (either sign: F and −F are one atom), as (|F|, angle mod π)."""
    d = np.array([math.cos(omega), math.sin(omega)])
    aligned = F * np.sign(F @ d + 1e-12)[:, None]
    centre = np.sum(power[:, None] * aligned, axis=0) / power.sum()
    near = np.hypot(*(aligned - centre).T) < reach
    centre = np.sum(power[near, None] * aligned[near], axis=0) / power[near].sum()
    return float(np.hypot(*centre)), float(math.atan2(centre[1], centre[0]) % math.pi)


def angle_error(a: float, b: float) -> float:
    """|a − b| modulo π, rad."""
    return abs((a - b + math.pi / 2) % math.pi - math.pi / 2)


RECOVERED = {  # 256², the project's own renders: the ground truth
    "anisotropic": GaborParams(a=0.05, F0=0.0625, omega0=math.pi / 4, impulses=32, seed=3),
    "anisotropic, narrow": GaborParams(a=0.02, F0=0.15, omega0=2.0, impulses=32, seed=6),
    "anisotropic, wide": GaborParams(a=0.08, F0=0.25, omega0=-0.5, impulses=16, seed=7),
    "isotropic": GaborParams(a=0.05, F0=0.2, mode="isotropic", impulses=32, seed=4),
    "isotropic, sparse": GaborParams(a=0.03, F0=0.1, mode="isotropic", impulses=8, seed=8),
    "band-limited": GaborParams(mode="band-limited", a=0.03, F0_min=0.08, F0_max=0.16,
                                omega_min=0.3, omega_max=1.6, impulses=32, seed=5),
}


def dominant(p: GaborParams) -> tuple[float, float]:
    """The dominant frequency and orientation: F0 and ω0, the band's centres."""
    if p.band_limited:
        return 0.5 * (p.F0_min + p.F0_max), 0.5 * (p.omega_min + p.omega_max)
    return p.F0, p.omega0


@pytest.mark.slow
@pytest.mark.parametrize("name", RECOVERED)
def test_a_gabor_noise_comes_back_as_one(name):
    """Issue 27: one layer of the exemplar's mode, dominant frequency within 3 %,
    orientation within 2°, a within 15 %, the band edges within 3 % of the upper edge, and
    the synthesis' D within 1.1× the random-phase floor."""
    truth = RECOVERED[name]
    scene = Scene(params=truth, width=256, height=256)
    pixels = 0.5 + 0.12 * render_scene(scene, "gl", "egl").astype(np.float64) / scene.sigma
    fit = fit_exemplar(pixels)
    assert fit.single is not None and len(fit.scene.layers) == 1
    got = fit.scene.layers[0].params
    assert got.mode == truth.mode
    (F, omega), (F_true, omega_true) = dominant(got), dominant(truth)
    assert F == pytest.approx(F_true, rel=0.03)
    if not truth.isotropic:
        assert angle_error(omega, omega_true) <= math.radians(2)
    assert got.a == pytest.approx(truth.a, rel=0.15)
    if truth.band_limited:
        for edge in ("F0_min", "F0_max"):
            assert getattr(got, edge) == pytest.approx(getattr(truth, edge), abs=0.03 * truth.F0_max)
        for edge in ("omega_min", "omega_max"):
            assert angle_error(getattr(got, edge), getattr(truth, edge)) <= math.radians(2)
    other = render_scene(reseeded(scene, 99), "gl", "egl").astype(np.float64)
    floor = spectral_distance(random_phase_noise(pixels, 1), pixels)
    D = spectral_distance(synthesis(fit), pixels)
    print(f"{name}: {got.mode} a {got.a:.4f} F {F:.4f} ω {omega:.3f} q {fit.single.q:.2f}, "
          f"D {D:.3f}, D(RPN) {floor:.3f} ({D / floor:.2f}×), the truth at another seed "
          f"{spectral_distance(other, pixels):.3f}")
    assert D <= 1.1 * floor


@pytest.mark.slow
def test_layered_exemplar_recovers_both_blobs():
    pixels, fit = fitted("layered")
    F, power = atom_powers(fit.scene)
    blobs = np.abs(F[:, 1]) > np.abs(F[:, 0])  # near the fy axis: the weft's
    for omega, mask in ((0.0, ~blobs), (math.pi / 2, blobs)):
        F0, angle = blob_centroid(F[mask], power[mask], omega, 0.05)
        assert F0 == pytest.approx(0.125, rel=0.03)
        assert angle_error(angle, omega) <= math.radians(2)
    assert spectral_distance(synthesis(fit), pixels) <= 1.3 * spectral_distance(
        random_phase_noise(pixels, 1), pixels)


def best_single_gabor(pixels: np.ndarray) -> tuple[float, GaborParams]:
    """The single Gabor noise closest to the exemplar in D, searched on closed-form spectra
    (a, F0, ω0, anisotropic or isotropic; K does not enter D), then rendered and measured."""
    target = _distance_spectrum(pixels)[::4, ::4]
    region = target > 0.01 * target.max()
    f = np.fft.fftfreq(pixels.shape[0])[::4]
    fx, fy = np.meshgrid(f, -f)  # rows run down: fy up is −f_row
    best = (math.inf, None)
    for a in np.geomspace(0.006, 0.3, 14):
        for F0 in np.linspace(0.0, 0.3, 25):
            candidates = [GaborParams(a=a, F0=F0, mode="isotropic")]
            candidates += [GaborParams(a=a, F0=F0, omega0=w) for w in np.linspace(0, np.pi, 24,
                                                                                 endpoint=False)]
            for p in candidates:
                S = spectrum.expected_spectrum(p, fx, fy) + 1e-300
                D = np.mean(np.abs(np.log10(S[region] / S.sum() / (target[region] / target.sum()))))
                best = min(best, (D, p), key=lambda item: item[0])
    scene = Scene(params=dataclasses.replace(best[1], seed=7), width=pixels.shape[1],
                  height=pixels.shape[0])
    return spectral_distance(render_scene(scene, "gl", "egl"), pixels), best[1]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["brick", "grass", "gravel"])
def test_real_textures_match_their_spectra(name):
    pixels, fit = fitted(name)
    made = synthesis(fit)
    D, D_rpn = spectral_distance(made, pixels), spectral_distance(random_phase_noise(pixels, 1),
                                                                  pixels)
    D_single, single = best_single_gabor(pixels)
    print(f"{name}: D {D:.3f}, D(RPN) {D_rpn:.3f}, best single Gabor noise {D_single:.3f} "
          f"({single.mode}, a {single.a:.4f}, F0 {single.F0:.4f}, omega0 {single.omega0:.3f}), "
          f"contrast {made.std() / pixels.std():.3f}")
    bands = band_ratios(multitaper(made), multitaper(pixels))
    print(f"{name}: power synthesis/exemplar per band: "
          + ", ".join(f"{start:.2f} {ratio:.2f}" for start, _, ratio in bands))
    assert fit.single is None  # not one Gabor noise
    assert all(0.8 <= ratio <= 1.25 for _, _, ratio in bands)  # the fine detail kept
    assert max(math.hypot(fx, fy) for layer in fit.scene.layers
               for fx, fy, _ in layer.params.atoms) <= 0.5  # no atom beyond Nyquist
    assert D <= 1.3 * D_rpn
    assert D <= 0.7 * D_single
    assert made.std() == pytest.approx(pixels.std(), rel=0.05)
    assert fit.scene.sigma == pytest.approx(pixels.std(), rel=1e-9)  # by construction
    assert fit.gap <= FitOptions().gap or fit.iterations == FitOptions().iterations


def test_design_caps_atoms_and_layers():
    _, fit = fitted("brick")
    assert all(1 <= len(layer.params.atoms) <= 128 for layer in fit.scene.layers)
    a = sorted(layer.params.a for layer in fit.scene.layers)
    assert all(b / c == pytest.approx(2.0) for b, c in zip(a[1:], a))  # octaves
    few = fit_exemplar(fitted("brick")[0], FitOptions(max_atoms=5, bandwidths=(0.02, 0.08)))
    assert [len(layer.params.atoms) for layer in few.scene.layers] == [5, 5]


def test_periodic_component_has_no_border_jump():
    """Moisan: p + s = u with s smooth (its Laplacian is zero inside) and p's periodogram
    free of the cross of a ramp's discontinuity."""
    y, x = np.mgrid[0:64, 0:80]
    u = 0.01 * x + 0.3 * np.sin(2 * np.pi * x / 8.0)
    p = periodic_component(u)
    s = u - p
    laplacian = (np.roll(s, 1, 0) + np.roll(s, -1, 0) + np.roll(s, 1, 1) + np.roll(s, -1, 1)
                 - 4 * s)
    assert np.abs(laplacian[1:-1, 1:-1]).max() < 1e-9
    share = [(P[0, 10] + P[0, 70]) / P.sum() for P in
             (np.abs(np.fft.fft2(v - v.mean())) ** 2 for v in (p, u))]
    assert share[0] > 0.9 and share[1] < 0.45  # the sine's share: the cross is gone


def test_multitaper_is_the_mean_of_the_taper_periodograms():
    rng = np.random.default_rng(0)
    image = rng.standard_normal((40, 52))
    rows, cols = sine_tapers(40, 3), sine_tapers(52, 3)
    assert np.allclose(rows @ rows.T, np.eye(3))  # orthonormal
    truth = np.mean([np.abs(np.fft.fft2((image - image.mean()) * np.outer(u, v))) ** 2
                     for u in rows for v in cols], axis=0)
    assert np.allclose(multitaper(image), truth)
    white = multitaper(rng.standard_normal((256, 256)))
    assert white.mean() == pytest.approx(1.0, rel=0.02)  # the variance, px² per bin
    assert white.std() == pytest.approx(1.0 / 3, rel=0.15)  # 9 tapers: std 1/3 of the mean


def test_band_ratios_sees_the_fine_detail():
    """A sine at 0.42 cycles/px holding 10 % of the power: its band is seen, and a copy
    without it misses that band by its share."""
    y, x = np.mgrid[0:128, 0:128]
    coarse = np.sin(2 * np.pi * x * 10 / 128)
    fine = coarse + math.sqrt(0.1 / 0.9) * np.sin(2 * np.pi * (x * 38 + y * 38) / 128)
    P = lambda u: np.abs(np.fft.fft2(u)) ** 2
    assert band_ratios(P(fine), P(fine)) == [(0.05, pytest.approx(0.9), 1.0),
                                             (0.4, pytest.approx(0.1), 1.0)]
    (_, _, low), (_, _, high) = band_ratios(P(coarse), P(fine))
    assert low == pytest.approx(1 / 0.9) and high == pytest.approx(0.0, abs=1e-20)


def test_spectral_distance_basics():
    rng = np.random.default_rng(0)
    image = rng.standard_normal((64, 64))
    assert spectral_distance(image, image) == 0.0
    assert spectral_distance(3 * image + 5, image) == pytest.approx(0.0, abs=1e-12)
    assert spectral_distance(random_phase_noise(image, 2), image) < 0.3


@pytest.mark.parametrize("pixels, why", [
    (np.zeros((31, 64)), "at least 32×32"), (np.full((64, 64), 0.5), "constant"),
    (np.where(np.eye(64) > 0, np.nan, 0.5), "NaN or inf"),
    (np.where(np.eye(64) > 0, np.inf, 0.5), "NaN or inf")])
def test_bad_exemplars_are_refused(pixels, why):
    with pytest.raises(ParamError, match="--exemplar") as error:
        check_exemplar(pixels)
    assert why in str(error.value)


def test_the_fit_caps_blas_threads_to_the_free_cores(monkeypatch):
    """Issue 25: BLAS threads capped to the cores the fit can use (threadpoolctl)."""
    from threadpoolctl import threadpool_info

    from viewer.api import blas_threads, free_cores

    cores = len(os.sched_getaffinity(0))
    monkeypatch.setattr(os, "getloadavg", lambda: (0.0, 0.0, 0.0))
    assert free_cores() == cores
    monkeypatch.setattr(os, "getloadavg", lambda: (cores + 3.0, 0.0, 0.0))
    assert free_cores() == 1  # a busy machine: one thread
    np.ones((2, 2)) @ np.ones((2, 2))  # BLAS loaded
    with blas_threads(1):
        pools = [pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"]
        assert pools and set(pools) == {1}


def test_white_noise_is_fitted_though_a_search_steps_past_the_frequency_range():
    """A search may step past F0's range (white noise: power up to Nyquist and beyond the
    band-limited search's edge); such a step is no candidate, never a ParamError naming a flag
    the user did not give (seed 2 raised --F0-max before)."""
    from viewer.core.fit.decompose import FitOptions, fit_grey

    pixels = np.random.default_rng(2).random((64, 64))
    fit = fit_grey(pixels, FitOptions())
    assert abs(fit.contrast - pixels.std()) < 1e-9 and np.isfinite(fit.model).all()
    assert fit.scene.layers or fit.scene.params.mode != "spectrum-table"
