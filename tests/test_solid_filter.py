"""Filtered slices of solid noise (docs/spec.md §12): against the supersampled truth, their
variance against the closed form (numerically and measured), GLSL = numpy."""

from __future__ import annotations

import numpy as np
import pytest

from viewer.api import render_scene
from viewer.core import GaborParams, Scene
from viewer.core.l09 import filtering
from viewer.core.solid.noise import noise3, noise3_filtered
from viewer.core.solid.spectrum import filtered_variance, slice_spectrum

from conftest import pairwise
from test_filter import FILTER, SUPERSAMPLE, TRUTH_RMS, blur

SOLIDS = {"aniso": dict(direction=(1.0, 0.5, 0.7)), "iso": {},
          "band": dict(elevation_min=-0.3, elevation_max=0.9)}
SLICE_RMS = 0.04  # zoomed out: the slices' truncation (test_filtered_slice_is_the_pixel_average)
MODES = {"aniso": "anisotropic", "iso": "isotropic", "band": "band-limited"}


def scene_of(name: str, F0: float, **frame) -> Scene:
    params = GaborParams(F0=F0, mode=MODES[name], impulses=16, seed=4, F0_min=0.5 * F0,
                         F0_max=F0, omega_min=0.2, omega_max=2.0)
    return Scene(params=params, dim=3, **SOLIDS[name], **frame)


@pytest.mark.slow
@pytest.mark.parametrize("name, F0, zoom", pairwise(sorted(SOLIDS), [1.0, 0.25], [0.05, 0.2]))
def test_filtered_slice_is_the_pixel_average(name, F0, zoom):
    """Every solid at both zooms, each at both F0s, each F0 at both zooms (the pairs of the
    solid × F0 × zoom grid). RMS(filtered − truth) ≤ 0.03 σ at zoom 1, ≤ 0.04 σ at zoom 1/4; the truth: the unfiltered slice 7×7 per output pixel, blurred by the
    same Gaussian (3.5 fine px), sampled at the output pixel centres. The excess over 2-D's
    0.03 is the 3-D truncation: a kernel whose centre is nearly r from the slice leaves a
    small disk at nearly the cutoff level, which the pixel blurs beyond the analytic
    kernel's (widened) support."""
    scene = scene_of(name, F0, zoom=zoom, z=11.0)
    solid, r, size, margin = scene.solid, scene.params.radius, 20, 3
    k = np.arange(-margin * SUPERSAMPLE, (size + margin) * SUPERSAMPLE)
    fine = ((k - SUPERSAMPLE // 2) / SUPERSAMPLE + 0.5 - size / 2) / zoom
    x, y = np.meshgrid(fine, fine)
    values = blur(noise3(solid, x / r, y / r, np.full(x.shape, scene.z / r)),
                  FILTER * SUPERSAMPLE)
    centres = margin * SUPERSAMPLE + SUPERSAMPLE // 2 + np.arange(size) * SUPERSAMPLE
    truth = values[np.ix_(centres, centres)]
    offsets = (np.arange(size) + 0.5 - size / 2) / zoom
    X, Y = np.meshgrid(offsets, offsets)
    S = filtering.footprint(filtering.zoom_jacobian(zoom), FILTER)
    filtered = noise3_filtered(solid, X / r, Y / r, np.full(X.shape, scene.z / r), S)
    rms = np.sqrt(np.mean((filtered - truth) ** 2)) / scene.sigma
    assert rms <= (TRUTH_RMS if zoom == 1.0 else SLICE_RMS), (rms, np.std(truth) / scene.sigma)


@pytest.mark.parametrize("name", sorted(SOLIDS))
@pytest.mark.parametrize("zoom", [1.0, 0.25, 1 / 16])
def test_filtered_variance_is_the_filtered_spectrum_integral(name, zoom):
    """σ_f² = ∫ S_slice(f) |H(f)|² df, numerically on a fine grid."""
    scene = scene_of(name, 0.2, zoom=zoom, filter=True)
    S = filtering.footprint(filtering.zoom_jacobian(zoom), FILTER)
    f = np.linspace(-0.5, 0.5, 1001)
    fx, fy = np.meshgrid(f, f)
    numeric = np.sum(slice_spectrum(scene.solid, fx, fy) * filtering.transfer(fx, fy, S)) \
        * (f[1] - f[0]) ** 2
    assert float(filtered_variance(scene.solid, S)) == pytest.approx(numeric, rel=3e-3)
    assert scene.filtered_sigma ** 2 == pytest.approx(numeric, rel=3e-3)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["aniso", "iso"])
def test_measured_filtered_variance_matches(name):
    """Pooled over 4 seeds of 256² at zoom 1/4 (GL): within 5 % of σ_f²."""
    scene = scene_of(name, 0.05, zoom=0.25, filter=True, width=256, height=256)
    ratios = []
    for seed in (1, 2, 3, 4):
        seeded = Scene.from_dict({**scene.to_dict(), "params": {**scene.params.to_dict(),
                                                                "seed": seed}})
        ratios.append(render_scene(seeded, "gl", "egl").astype(np.float64).var())
    assert np.mean(ratios) / scene.filtered_sigma ** 2 == pytest.approx(1.0, abs=0.05)


@pytest.mark.parametrize("name", sorted(SOLIDS))
@pytest.mark.parametrize("zoom", [1.0, 0.25, 1 / 16])
def test_filtered_glsl_matches_numpy(name, zoom):
    scene = scene_of(name, 0.1, zoom=zoom, filter=True, width=48, height=40,
                     center=(3.1e7, -2.2e7), z=5.5e7)
    got, want = render_scene(scene, "gl", "egl"), render_scene(scene, "numpy")
    assert np.mean(np.abs(got - want) <= 1e-3 * scene.sigma) >= 0.999


def test_far_zoomed_out_slice_is_its_mean():
    """det(B)^(−1/2) below 1e-6: the mean 0, no cell visited."""
    scene = scene_of("iso", 0.1, zoom=1e-5, filter=True, width=8, height=8)
    assert not render_scene(scene, "gl", "egl").any()
    assert not render_scene(scene, "numpy").any()
