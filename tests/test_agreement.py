"""GLSL and numpy backends agree (docs/spec.md §2): |gl − numpy| ≤ 1e-3·σ on ≥ 99.9 % of pixels."""

from __future__ import annotations

import numpy as np
import pytest

from viewer.core.l09 import reference
from viewer.core.model.presets import PRESETS
from viewer.core import GaborParams, Scene

CASES = {
    "default": (GaborParams(), {}),
    "isotropic": (GaborParams(mode="isotropic", seed=99), {}),
    **{name: (p, {}) for name, p in PRESETS.items()},
    "split-poisson": (GaborParams(impulses=300, seed=5), {"width": 64, "height": 48}),
    "sparse": (GaborParams(impulses=0.7, a=0.02, seed=2**32 - 1), {}),
    "far-away": (GaborParams(seed=31337), {"center": (1e9, -1e9)}),
    "far-away-iso": (PRESETS["report-iso-2"], {"center": (-7.5e8, 3.25e9)}),
    "zoom-out": (GaborParams(F0=0.2, omega0=-2.0), {"zoom": 0.25, "width": 96, "height": 96}),
    "zoom-in": (GaborParams(seed=11), {"zoom": 3.0, "center": (-40.0, 17.5)}),
    "dc": (GaborParams(F0=0.0, a=0.1), {"width": 80, "height": 120}),
    "wide-kernel": (GaborParams(a=0.001, F0=0.01), {}),
    "tiny-kernel": (GaborParams(a=1.0, F0=1.0, impulses=4), {"width": 24, "height": 24}),
}


def agreement(gl_image: np.ndarray, np_image: np.ndarray, sigma: float) -> float:
    """Fraction of pixels where the backends agree to 1e-3·σ."""
    return float(np.mean(np.abs(gl_image.astype(np.float64) - np_image) <= 1e-3 * sigma))


@pytest.mark.parametrize("name", CASES)
def test_glsl_matches_numpy(gl, name):
    params, frame = CASES[name]
    scene = Scene(params=params, **{"width": 128, "height": 128, **frame})
    got, want = gl.render(scene), reference.render(scene)
    assert got.shape == want.shape == (scene.height, scene.width)
    assert np.std(want) > 0.05 * params.sigma  # a real noise image, not a constant
    assert agreement(got, want, params.sigma) >= 0.999


def test_kernel_view_matches_numpy(gl):
    scene = Scene(params=PRESETS["report-aniso-2"], width=101, height=77, zoom=1.5,
                  view="kernel", center=(3e8, 2.0))
    got, want = gl.render(scene), reference.render(scene)
    assert np.abs(got - want).max() <= 1e-5 * scene.params.K
    row, col = np.unravel_index(np.argmax(want), want.shape)
    assert (row, col) == (38, 50) and want[row, col] == pytest.approx(3.4, rel=1e-3)


def test_far_away_centre_is_as_accurate_as_origin(gl):
    """The noise repeats every 65536 cells: 800 periods (1e9 px) away it is the same image."""
    p = GaborParams(seed=4242)
    period = 65536 * p.radius
    near = Scene(params=p, width=128, height=128, center=(10.0, 20.0))
    far = Scene(params=p, width=128, height=128,
                center=(10.0 + 800 * period, 20.0 - 800 * period))
    assert abs(far.center[0]) > 1e9
    diff = np.abs(gl.render(far).astype(np.float64) - gl.render(near))
    assert np.mean(diff <= 1e-4 * p.sigma) >= 0.999
    assert np.abs(reference.render(far) - reference.render(near)).max() <= 1e-4 * p.sigma


def test_numpy_twin_agrees_with_absolute_coordinates():
    """Cell-local evaluation equals evaluation from absolute px positions (float64)."""
    p = GaborParams(mode="isotropic", seed=8)
    scene = Scene(params=p, width=40, height=30, center=(1234.5, -987.25), zoom=0.7)
    px, py = scene.pixel_offsets()
    x, y = np.meshgrid(scene.center[0] + px / scene.zoom, scene.center[1] + py / scene.zoom)
    absolute = reference.noise(p, x / p.radius, y / p.radius)
    assert np.abs(absolute - reference.render(scene)).max() <= 1e-5 * p.sigma
