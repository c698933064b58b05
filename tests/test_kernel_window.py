"""The smooth kernel window (--kernel-window smooth, docs/spec.md §2): the window's value and
slope continuous at 0.8 r and r, its energy against the kernel integrated on a grid, GLSL =
numpy, no disc edges in sparse noise, σ and the filtered σ as measured, the window's spectrum
table against the FFT of the sampled envelope, the spectral views GLSL = numpy and against the
periodogram, the default's files unchanged, the flag's errors."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from conftest import gabor_here
from viewer.core import GaborParams, Scene
from viewer.api import render_scene
from viewer.core.l09 import filtering, reference, spectrum
from viewer.core.l09 import window as window_spectrum
from viewer.core.model.params import smooth_window, window_energy

SMOOTH = GaborParams(kernel_window="smooth")


def test_window_is_continuous_with_its_slope():
    """1 inside 0.8 r, 0 from r on, and at both ends the one-sided slopes (in |d|) vanish
    (O(h) by differences of step h; the taper's steepest slope is 7.5)."""
    h = 1e-6
    for rho, value in ((0.8, 1.0), (1.0, 0.0)):
        at = smooth_window(rho * rho)
        left = (at - smooth_window((rho - h) ** 2)) / h
        right = (smooth_window((rho + h) ** 2) - at) / h
        assert at == value and abs(left) < 1e-3 and abs(right) < 1e-3
    assert smooth_window(0.3) == 1.0 and smooth_window(1.5) == 0.0
    assert 0.0 < smooth_window(0.81) < 1.0


def test_window_energy_is_the_kernels_on_a_grid():
    """η = ∫ g_w² / ∫ g² of the windowed and the untruncated kernel, summed on a fine 2-D
    grid: the envelope's within 1e-5; with the carrier (F0 = 0.0625, a = 0.05) within 1e-3,
    the window's leakage to 2 F0 that σ² leaves out, as it does the truncation's."""
    p = GaborParams(F0=0.0625, a=0.05)
    r = p.radius
    x = np.linspace(-1.6 * r, 1.6 * r, 601)
    X, Y = np.meshgrid(x, x)
    d2 = (X * X + Y * Y) / r**2
    window = np.where(d2 < 1.0, reference.window(d2), 0.0)
    for g, tolerance in ((np.exp(-math.pi * p.a**2 * r * r * d2), 1e-5),
                         (reference.kernel(p, X, Y, p.omega0), 1e-3)):
        assert abs(((g * window) ** 2).sum() / (g**2).sum() - window_energy()) < tolerance
    assert abs(window_energy() - 0.98955) < 1e-5
    assert SMOOTH.sigma == pytest.approx(GaborParams().sigma * math.sqrt(window_energy()))


CASES = {"anisotropic": ({}, False), "isotropic-filtered": ({"mode": "isotropic"}, True),
         "band-limited": ({"mode": "band-limited"}, False)}


@pytest.mark.parametrize("name", CASES)
def test_smooth_glsl_matches_numpy(gl, name):
    extra, filtered = CASES[name]
    params = GaborParams(kernel_window="smooth", impulses=8, seed=3, **extra)
    scene = Scene(params=params, width=48, height=48, zoom=0.5, filter=filtered)
    got, want = gl.render(scene), reference.render(scene)
    assert np.abs(got - want).max() < 1e-4 * params.sigma
    truncated = reference.render(dataclasses.replace(
        scene, params=dataclasses.replace(params, kernel_window="truncated")))
    assert np.abs(truncated - want).max() > 0.05 * params.sigma  # the window changes the noise


def test_window_spectrum_table_is_the_fft_of_the_sampled_envelope():
    """The table's T(|f|/a) against h² · DFT of the windowed envelope sampled every h = 1/(100 a)
    on 512² points (aliasing from beyond 50 a below 1e-7): within 1.5e-6 of the Gaussian's
    peak out to 45 a; the Gaussian's closed form is 0.09 off."""
    a, n = 1.0, 512
    h = 1.0 / (100.0 * a)
    r = GaborParams(a=a).radius
    x = (np.arange(n) - n // 2) * h
    d2 = (x[None] ** 2 + x[:, None] ** 2) / r**2
    envelope = np.where(d2 < 1.0, np.exp(-math.pi * a * a * r * r * d2) * reference.window(d2), 0.0)
    fft = h * h * np.fft.fftshift(np.fft.fft2(np.fft.ifftshift(envelope))).real * a * a
    f = (np.arange(n) - n // 2) / (n * h)
    x2 = (f[None] ** 2 + f[:, None] ** 2) / a**2
    near = x2 < 45.0**2
    assert np.abs(window_spectrum.envelope_spectrum(x2) - fft)[near].max() < 1.5e-6
    assert np.abs(np.exp(-math.pi * x2) - fft)[near].max() > 0.08


@pytest.mark.parametrize("mode", ["anisotropic", "isotropic"])
def test_smooth_closed_forms_integrate_to_the_windowed_variance(mode):
    """∫ S df over a 256² grid (bin area 1/256²) is σ² with the window's η (Simpson's rule
    in params) within 2e-4 (measured 3e-5, 6e-5); the peak 0.83 (isotropic 0.92) of the
    Gaussian's; the isotropic form is the mean of |G|² over 4096 orientations within 1e-6
    of its peak."""
    params = GaborParams(mode=mode, kernel_window="smooth", F0=0.1, a=0.04)
    scene = Scene(params=params, width=256, height=256)
    expected = spectrum.expected_on_grid(scene)
    assert expected.sum() / 256**2 == pytest.approx(params.variance, rel=2e-4)
    gaussian = spectrum.expected_on_grid(dataclasses.replace(
        scene, params=dataclasses.replace(params, kernel_window="truncated")))
    assert 0.8 < expected.max() / gaussian.max() < 0.95
    fx, fy = np.array([0.0, 0.05, 0.1, 0.13, 0.2]), np.zeros(5)
    turns = (np.arange(4096) + 0.5) * 2.0 * np.pi / 4096
    direct = np.mean([reference.kernel_spectrum(params, fx, fy, w) ** 2 for w in turns], axis=0)
    if mode == "isotropic":
        got = spectrum.expected_spectrum(params, fx, fy)
        assert np.abs(got - params.density / 3.0 * direct).max() < 1e-6 * got.max()


SPECTRAL = {"anisotropic-kernel": ({}, "kernel-spectrum", False),
            "isotropic-noise-filtered": ({"mode": "isotropic"}, "noise-spectrum", True),
            "band-limited-noise": ({"mode": "band-limited"}, "noise-spectrum", False)}


@pytest.mark.parametrize("name", SPECTRAL)
def test_smooth_spectral_views_glsl_match_numpy(gl, name):
    """The spectrum views through the window's table: GLSL = numpy within 2e-6 of the peak
    (measured ≤ 5.3e-7); the Gaussian's closed form differs by > 5 %."""
    extra, view, filtered = SPECTRAL[name]
    params = GaborParams(kernel_window="smooth", impulses=8, seed=3, **extra)
    scene = Scene(params=params, width=32, height=32, view=view, filter=filtered, fmax=0.25)
    got, want = gl.render(scene), reference.render(scene)
    assert np.abs(got - want).max() < 2e-6 * want.max()
    truncated = reference.render(dataclasses.replace(
        scene, params=dataclasses.replace(params, kernel_window="truncated")))
    assert np.abs(truncated - want).max() > 0.05 * want.max()


def test_smooth_noise_spectrum_is_the_periodograms():
    """Tileable smooth noise (no window effect), 16 seeds of 128² periodograms pooled: the share
    of the power in the noise spectrum's region above 10 % of its peak is the noise-spectrum
    view's within 0.005 (measured 0.9196 vs 0.9213, seeds' σ 0.0016); the Gaussian's is
    0.9326."""
    params = GaborParams(kernel_window="smooth", F0=0.2, omega0=0.8, a=0.1, impulses=64)
    scene = Scene(params=params, width=128, height=128, view="periodogram", tileable=True)
    pooled = np.mean([render_scene(dataclasses.replace(
        scene, params=dataclasses.replace(params, seed=7919 * k + 3)), "gl", "egl")
        for k in range(16)], axis=0)
    sums = render_scene(dataclasses.replace(scene, view="noise-spectrum"), "gl", "egl")
    region = sums > 0.1 * sums.max()
    gaussian = spectrum.expected_on_grid(dataclasses.replace(
        scene, params=dataclasses.replace(params, kernel_window="truncated")))
    share = {name: values[region].sum() / values.sum()
             for name, values in (("periodogram", pooled), ("sums", sums), ("gaussian", gaussian))}
    assert abs(share["periodogram"] - share["sums"]) < 0.005
    assert abs(share["gaussian"] - share["sums"]) > 0.01


def second_difference(values: np.ndarray) -> float:
    return max(np.abs(np.diff(values, 2, axis=0)).max(), np.abs(np.diff(values, 2, axis=1)).max())


@pytest.mark.parametrize("window, low, high", [("smooth", 0.0, 0.1), ("truncated", 0.3, 2.0)])
def test_sparse_noise_has_no_disc_edges(gl, window, low, high):
    """At 1 impulse per cell the largest second difference of the raw values at zoom 8 over
    that at zoom 1 (the same 256 × 256 noise px): a smooth field's shrinks with the step², a
    jump's does not (measured: smooth 0.017, truncated 0.51)."""
    params = GaborParams(impulses=1.0, kernel_window=window)
    one = gl.render(Scene(params=params, width=256, height=256))
    eight = max(second_difference(gl.render(Scene(params=params, width=256, height=256,
                                                  zoom=8.0, center=(32.0 * i, 32.0 * j))))
                for i in range(-4, 4) for j in range(-4, 4))
    assert low <= eight / second_difference(one) < high


@pytest.mark.parametrize("filtered", [False, True])
def test_smooth_variance_is_the_measured_one(gl, filtered):
    """var(smooth) / var(truncated) of the same impulses (256² pixels, zoom 1/8, filtered 1/2)
    against the closed forms' η / (1 − cutoff²), the truncation's own energy: within 0.15 %
    (measured 0.9927 and 0.9916 for 0.9920); the scene's σ and filtered σ carry η."""
    from viewer.core.model.params import ENVELOPE_CUTOFF

    scenes = {window: Scene(params=GaborParams(kernel_window=window, F0=0.05, seed=11),
                            width=256, height=256, zoom=0.5 if filtered else 0.125,
                            filter=filtered) for window in ("smooth", "truncated")}
    variances = {window: gl.render(scene).astype(np.float64).var()
                 for window, scene in scenes.items()}
    want = window_energy() / (1.0 - ENVELOPE_CUTOFF**2)
    assert variances["smooth"] / variances["truncated"] == pytest.approx(want, rel=1.5e-3)
    smooth, plain = scenes["smooth"], scenes["truncated"]
    assert (smooth.filtered_sigma / plain.filtered_sigma) ** 2 == pytest.approx(window_energy())
    assert (smooth.sigma / plain.sigma) ** 2 == pytest.approx(window_energy())


def test_default_files_are_unchanged_and_smooth_ones_say_so(tmp_path):
    assert "kernel_window" not in GaborParams().to_dict()
    assert SMOOTH.to_dict()["kernel_window"] == "smooth"
    assert GaborParams.from_dict(SMOOTH.to_dict()) == SMOOTH
    out = tmp_path / "smooth.exr"
    result = gabor_here("render", "--quiet", "--size", "32", "--kernel-window", "smooth",
                        "--out", str(out))
    assert result.returncode == 0, result.stderr
    again = tmp_path / "again.exr"
    assert gabor_here("render", "--quiet", "--params-from", str(out), "--out",
                      str(again)).returncode == 0
    assert out.read_bytes() == again.read_bytes()


@pytest.mark.parametrize("args, message", [
    (["--kernel-window", "hann"], "must be one of truncated, smooth"),
    (["--kernel-window", "smooth", "--dim", "3"], "applies to the l09 generator's 2-D noise")])
def test_bad_window_names_the_flag(args, message):
    result = gabor_here("render", "--quiet", "--size", "16", *args, "--out", "/nonexistent/x.png")
    assert result.returncode == 2
    assert result.stderr.startswith("gabor: error: --kernel-window:") and message in result.stderr


def test_smooth_kernel_view_is_the_kernel_the_noise_sums(gl):
    """A lone impulse (cell (−15, −21) at 0.1 impulses per cell: its 5 × 5 cells hold no other)
    rendered as noise centred on it is w times the kernel view, GLSL and numpy (within 2e-6 K,
    0 from r on); the kernel views GLSL = numpy; the truncated view stays the untruncated
    kernel (0.05 K at r), so the lone impulse's noise differs from it there."""
    params = GaborParams(impulses=0.1, kernel_window="smooth")
    impulse = reference.cell_impulses(params, np.array([-15]), np.array([-21]))
    r, w = params.radius, impulse["w"][0, 0]
    centre = ((-15 + impulse["x"][0, 0]) * r, (-21 + impulse["y"][0, 0]) * r)
    scene = Scene(params=params, width=56, height=56, center=centre)
    kernel_view = dataclasses.replace(scene, view="kernel")
    for renderer in (gl.render, reference.render):
        lone, view = renderer(scene), renderer(kernel_view)
        assert np.abs(lone - w * view).max() < 2e-6 * params.K
        assert np.abs(renderer(kernel_view)).max() == pytest.approx(params.K, rel=1e-2)
    px, py = scene.pixel_offsets()
    outside = np.hypot(*np.meshgrid(px, py)) >= r
    assert outside.any() and not gl.render(kernel_view)[outside].any()
    assert np.abs(gl.render(kernel_view) - reference.render(kernel_view)).max() < 1e-6
    plain = dataclasses.replace(params, kernel_window="truncated")
    truncated = dataclasses.replace(kernel_view, params=plain)
    x, y = np.meshgrid(px, py)
    assert np.array_equal(reference.render(truncated),
                          reference.kernel(plain, x, y, plain.omega0).astype(np.float32))
    assert np.abs(gl.render(truncated) - reference.render(truncated)).max() < 1e-6
    assert np.abs(gl.render(dataclasses.replace(scene, params=plain))
                  - w * gl.render(truncated)).max() > 0.01 * params.K


def test_smooth_band_limited_closed_form_is_the_periodograms():
    """The band-limited closed form through the window's table (a = 0.1, F0 0.15 … 0.25, ω
    0.3 … 1.2, tileable: no window effect) against the expected periodogram (|DFT of the
    sampled windowed kernel|², averaged over its own ≤ 1024 carriers): within 1e-3 of the peak
    (measured 3.6e-4; the Gaussian's 0.046 off); 16 seeds of 128² periodograms pooled: the
    power share above 10 % of the closed form's peak 0.9422 against its 0.9437 (seeds' σ of the
    mean 0.0011; the Gaussian's 0.9516)."""
    params = GaborParams(mode="band-limited", kernel_window="smooth", a=0.1, F0_min=0.15,
                         F0_max=0.25, omega_min=0.3, omega_max=1.2, impulses=64)
    scene = Scene(params=params, width=128, height=128, view="periodogram", tileable=True)
    closed = spectrum.expected_on_grid(scene)
    gaussian = spectrum.expected_on_grid(dataclasses.replace(
        scene, params=dataclasses.replace(params, kernel_window="truncated")))
    sampled = spectrum.expected_periodogram(scene)
    assert np.abs(sampled - closed).max() < 1e-3 * closed.max()
    assert np.abs(sampled - gaussian).max() > 0.02 * closed.max()
    pooled = np.mean([render_scene(dataclasses.replace(
        scene, params=dataclasses.replace(params, seed=7919 * k + 3)), "gl", "egl")
        for k in range(16)], axis=0)
    region = closed > 0.1 * closed.max()
    share = {name: values[region].sum() / values.sum()
             for name, values in (("pooled", pooled), ("closed", closed), ("gaussian", gaussian))}
    assert abs(share["pooled"] - share["closed"]) < 0.004
    assert abs(share["gaussian"] - share["closed"]) > 0.006
