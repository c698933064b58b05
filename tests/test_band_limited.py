"""Band-limited noise (the 2009 paper's §3.2): each kernel its own frequency and orientation,
uniform on ranges. The stream takes a 5th draw in this mode only; variance and power
spectrum against numerical averages over the ranges; GLSL against numpy."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from conftest import gabor_here, level_ratios, run_probe
from test_cli import assert_one_error_line
from test_stream import python_poisson, python_uniforms
from viewer.core.l09 import reference, spectrum
from viewer.api import render_scene
from viewer.core import GaborParams, Scene

BAND = GaborParams(mode="band-limited", K=1.0, a=0.04, F0_min=0.08, F0_max=0.16,
                   omega_min=0.3, omega_max=1.6, impulses=32)
SEEDS = [104729 * k + 11 for k in range(8)]


def seeded(scene: Scene, seed: int) -> Scene:
    return dataclasses.replace(scene, params=dataclasses.replace(scene.params, seed=seed))


def pooled(scene: Scene) -> np.ndarray:
    return np.mean([render_scene(seeded(scene, s), "gl", "egl") for s in SEEDS], axis=0)


def midpoint_mean(function, low: float, high: float, n: int = 100_000) -> float:
    x = low + (high - low) * (np.arange(n) + 0.5) / n
    return float(np.mean(function(x)))


# ---- the stream: five draws per impulse in this mode, four in the others ----

def test_band_limited_impulses_take_five_draws_by_hand():
    p = dataclasses.replace(BAND, seed=2024, impulses=5.5)
    i, j = np.array([3, -7]), np.array([11, 65535])
    got = reference.cell_impulses(p, i, j)
    for c, seed in enumerate(reference.cell_seed(i, j, p.seed)):
        n = python_poisson(int(seed), p.impulses)
        draws = python_uniforms(int(seed), 200)
        skipped = _poisson_draws(int(seed), p.impulses)
        impulses = np.array(draws[skipped:skipped + 5 * n]).reshape(n, 5)
        assert got["valid"][c].sum() == n >= 2
        assert np.allclose(got["x"][c, :n], impulses[:, 0], rtol=0, atol=0)
        assert np.allclose(got["w"][c, :n], -1 + 2 * impulses[:, 2], rtol=0, atol=1e-15)
        assert np.allclose(got["omega"][c, :n], 0.3 + 1.3 * impulses[:, 3], atol=1e-12)
        assert np.allclose(got["F"][c, :n], 0.08 + 0.08 * impulses[:, 4], atol=1e-12)


def _poisson_draws(seed: int, mean: float) -> int:
    """How many draws Knuth's product takes for the count (the generator's position after)."""
    count = python_poisson(seed, mean)
    return count + math.ceil(mean / 64.0)


@pytest.mark.parametrize("mode", ["anisotropic", "isotropic"])
def test_other_modes_take_no_fifth_draw(mode):
    p = GaborParams(mode=mode, seed=77, impulses=6)
    got = reference.cell_impulses(p, np.array([5]), np.array([9]))
    seed = int(reference.cell_seed(np.array([5]), np.array([9]), 77)[0])
    n, skipped = python_poisson(seed, 6), _poisson_draws(seed, 6)
    draws = np.array(python_uniforms(seed, skipped + 4 * n)[skipped:]).reshape(n, 4)
    assert np.array_equal(got["x"][0, :n], draws[:, 0]) and np.array_equal(got["y"][0, :n], draws[:, 1])
    assert np.all(got["F"][0, :n] == p.F0)


# ---- variance and spectrum: closed form / numerical averages ----

@pytest.mark.parametrize("low, high, a", [(0.08, 0.16, 0.04), (0.0, 0.03, 0.05),
                                          (0.2, 0.2, 0.05), (0.0, 1.0, 0.3), (0.01, 0.0101, 0.01)])
def test_variance_is_the_average_over_the_frequency_range(low, high, a):
    p = GaborParams(mode="band-limited", a=a, F0_min=low, F0_max=high)
    carrier = midpoint_mean(lambda F: 1 + np.exp(-2 * np.pi * F**2 / a**2), low, high)
    assert p.variance == pytest.approx(p.density / 3 * p.K**2 / (4 * a**2) * carrier, rel=1e-9)


def test_degenerate_ranges_give_the_other_modes_spectra():
    """F fixed, ω over the whole circle: the isotropic closed form (Bessel I0); F and ω fixed:
    the anisotropic one. The numerical average of |G|² meets both."""
    scene = Scene(width=256, height=256)
    fx, fy = np.meshgrid(*scene.frequencies())
    pairs = [(GaborParams(mode="isotropic", F0=0.15),
              GaborParams(mode="band-limited", F0_min=0.15, F0_max=0.15, omega_max=2 * np.pi)),
             (GaborParams(F0=0.15, omega0=0.7),
              GaborParams(mode="band-limited", F0_min=0.15, F0_max=0.15, omega_min=0.7,
                          omega_max=0.7))]
    for closed, band in pairs:
        want, got = spectrum.expected_spectrum(closed, fx, fy), spectrum.expected_spectrum(band, fx, fy)
        assert band.variance == pytest.approx(closed.variance, rel=1e-12)
        assert np.allclose(got, want, rtol=1e-9, atol=1e-12 * want.max())


def test_band_spectrum_integrates_to_the_variance():
    scene = Scene(params=BAND, width=1024, height=1024)
    total = spectrum.expected_on_grid(scene).sum() / (1024 * 1024)
    assert total == pytest.approx(BAND.variance, rel=1e-3)


def test_band_spectrum_sits_on_the_band():
    """Power is where the kernels' frequencies are: |f| within [F0_min, F0_max] (± a few a),
    angle within [omega_min, omega_max] modulo π."""
    scene = Scene(params=BAND, width=256, height=256)
    expected = spectrum.expected_on_grid(scene)
    rho, theta = spectrum.polar_grid(scene)
    in_ring = (rho > BAND.F0_min - 1.5 * BAND.a) & (rho < BAND.F0_max + 1.5 * BAND.a)
    angle = theta % np.pi
    in_sector = (angle > BAND.omega_min - 0.4) & (angle < BAND.omega_max + 0.4)
    assert expected[in_ring & in_sector].sum() / expected.sum() > 0.97


def test_pooled_variance_matches(gl):
    ratios = [gl.render(Scene(params=dataclasses.replace(BAND, seed=s), width=256,
                              height=256)).astype(np.float64).var() / BAND.variance for s in SEEDS]
    assert abs(np.mean(ratios) - 1) < 0.05


@pytest.mark.slow
@pytest.mark.parametrize("view", ["periodogram", "noise-spectrum"])
def test_levels_match_the_numerical_spectrum(view):
    """Pooled over 8 seeds, over the region above 10 % of the peak: measured / expected in
    0.9 … 1.1, in total and in four groups of equal bin count ordered by level (the band's
    edges last). The periodogram's groups compare with ``expected_periodogram`` (truncated
    kernels, finite window), which the numerical average feeds sample by sample."""
    scene = Scene(params=BAND, width=256, height=256, view=view)
    measured = pooled(scene)
    closed = spectrum.expected_on_grid(scene)
    levels = spectrum.expected_periodogram(scene) if view == "periodogram" else closed
    total, groups = level_ratios(measured, levels, closed)
    assert 0.9 <= total <= 1.1 and all(0.9 <= ratio <= 1.1 for ratio in groups)


# ---- GLSL = numpy ----

AGREEMENT = {
    "default-ranges": (GaborParams(mode="band-limited", seed=1), {}),
    "test-band": (dataclasses.replace(BAND, seed=5), {"center": (3e8, -1e9)}),
    "negative-angles": (GaborParams(mode="band-limited", F0_min=0.0, F0_max=0.3,
                                    omega_min=-4.0, omega_max=-1.0, impulses=8, seed=2**32 - 1),
                        {"zoom": 0.5}),
    "split-poisson": (GaborParams(mode="band-limited", impulses=200, seed=9),
                      {"width": 48, "height": 40}),
}


@pytest.mark.parametrize("name", AGREEMENT)
def test_glsl_matches_numpy(gl, name):
    params, frame = AGREEMENT[name]
    scene = Scene(params=params, **{"width": 96, "height": 96, **frame})
    got, want = gl.render(scene), reference.render(scene)
    assert np.std(want) > 0.05 * params.sigma
    assert np.mean(np.abs(got.astype(np.float64) - want) <= 1e-3 * params.sigma) >= 0.999


@pytest.mark.parametrize("view", ["kernel", "kernel-spectrum", "noise-spectrum"])
def test_other_views_match_numpy_and_show_the_middle_kernel(gl, view):
    scene = Scene(params=dataclasses.replace(BAND, seed=3), width=64, height=64, view=view,
                  fmax=0.3)
    got, want = gl.render(scene), reference.render(scene)
    assert np.mean(np.abs(got - want) <= 1e-3 * np.abs(want).max()) >= 0.999
    if view == "kernel-spectrum":  # the peak at F = 0.12 (cos 0.95, sin 0.95), ±
        fx, fy = scene.frequencies()
        row, col = np.unravel_index(np.argmax(want), want.shape)
        F = 0.12 * np.array([np.cos(0.95), np.sin(0.95)])
        assert min(np.hypot(*(np.array([fx[col], fy[row]]) - s * F)) for s in (1, -1)) < 0.01


GLSL_VARIANCE = """#version 330 core
#include "gabor.glsl"
uniform float u_a, u_low, u_high;
out vec4 fragColor;
void main() {
    GaborParams g = gaborParams(2.0, u_a, 0.0, 0.0, 40.0, GABOR_BAND_LIMITED, 0u);
    g = gaborBandLimits(g, u_low, u_high, 0.0, 1.0);
    fragColor = vec4(gaborVariance(g), 0.0, 0.0, 1.0);
}
"""


@pytest.mark.parametrize("low, high, a", [(0.08, 0.16, 0.04), (0.0, 0.03, 0.05),
                                          (0.2, 0.2, 0.05), (0.0, 1.0, 0.3), (0.05, 0.0501, 0.05)])
def test_snippet_variance_matches_params(gl, tmp_path, low, high, a):
    out = run_probe(gl, tmp_path, GLSL_VARIANCE, (1, 1), u_a=a, u_low=low, u_high=high)
    p = GaborParams(mode="band-limited", K=2.0, a=a, impulses=40, F0_min=low, F0_max=high)
    assert out[0, 0, 0] == pytest.approx(p.variance, rel=2e-5)


# ---- bad input ----

@pytest.mark.parametrize("args, patterns", [
    (("--F0-min", "0.5", "--F0-max", "0.2"), [r"--F0-min", r"≤ --F0-max \(0\.2\)", r"\[0, 1\]"]),
    (("--F0-max", "1.5"), [r"--F0-max", r"\[0, 1\]", "1.5"]),
    (("--F0-min", "-0.1"), [r"--F0-min", r"\[0, 1\]"]),
    (("--omega-min", "2", "--omega-max", "1"), [r"--omega-min", r"≤ --omega-max \(1\)"]),
    (("--omega-max", "nan"), [r"--omega-max", "finite"]),
    (("--mode", "banded"), [r"--mode", "band-limited"]),
])
def test_bad_ranges_exit_2_naming_the_flag(tmp_path, args, patterns):
    out = tmp_path / "x.png"
    proc = gabor_here("render", "--mode", "band-limited", *args, "--size", "8", "--out", out)
    assert_one_error_line(proc, 2, patterns)
    assert not out.exists()


def test_snippet_entry_point_passes_the_band_ranges():
    """Band-limited parameters reach gaborBandLimits (drawn by value: tests/test_targets.py)."""
    from viewer.engines import glsl as snippet

    text = snippet.generate("glsl330", BAND)
    assert "g = gaborBandLimits(g, GABOR_F0_MIN, GABOR_F0_MAX, GABOR_OMEGA_MIN" in text
    for name, value in (("F0_MIN", BAND.F0_min), ("F0_MAX", BAND.F0_max),
                        ("OMEGA_MIN", BAND.omega_min), ("OMEGA_MAX", BAND.omega_max)):
        assert f"#define GABOR_{name} {snippet.literal('float', value)}\n" in text
    assert "#define GABOR_NOISE_MODE GABOR_BAND_LIMITED" in text
