"""Renderer properties: tiles, bands and GL backends never change a pixel; the API's shape."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import viewer
from viewer.gl import renderer
from viewer.core import GaborParams, Scene
from conftest import REPO, osmesa_available

SCENE = Scene(params=GaborParams(mode="isotropic", seed=77), width=1100, height=260,
              center=(-3.0, 5e5), zoom=0.9)


def test_tile_size_does_not_change_a_bit(gl):
    images = [gl.render(SCENE, tile=tile) for tile in (64, 256, 1024)]
    assert np.array_equal(images[0], images[1]) and np.array_equal(images[1], images[2])
    assert images[0].std() > 0


def test_strip_splitting_does_not_change_a_bit(gl, monkeypatch):
    whole = gl.render(SCENE)
    monkeypatch.setattr(renderer, "DRAW_BUDGET", 1e5)  # a few rows per draw call
    assert renderer._strip_height(SCENE, 1024) < 20
    assert np.array_equal(gl.render(SCENE), whole)


def test_strip_height_bounds_each_draw():
    heavy = Scene(params=GaborParams(impulses=1024), width=1024, height=1024)
    rows = renderer._strip_height(heavy, 1024)
    assert rows * 1024 * 9 * 1025 <= renderer.DRAW_BUDGET and rows >= 1
    assert renderer._strip_height(Scene(view="kernel"), 1024) >= 1024


OSMESA_RENDER = """
import sys, numpy as np
from viewer.pipeline.choose import headless
from viewer.core import GaborParams, Scene
renderer = headless("osmesa").renderer
assert renderer.backend == "osmesa" and "llvmpipe" in renderer.info["renderer"]
np.save(sys.argv[1], renderer.render(Scene(params=GaborParams(seed=3), width=200, height=150)))
"""


@pytest.mark.skipif(not osmesa_available(), reason="libOSMesa not installed (apt-get install libosmesa6)")
def test_egl_and_osmesa_render_identical_floats(gl, tmp_path):
    """OSMesa in its own process: Mesa's EGL and OSMesa share one GL dispatch per process."""
    subprocess.run([sys.executable, "-c", OSMESA_RENDER, str(tmp_path / "osmesa.npy")],
                   check=True, timeout=120, cwd=REPO)
    scene = Scene(params=GaborParams(seed=3), width=200, height=150)
    assert np.array_equal(np.load(tmp_path / "osmesa.npy"), gl.render(scene))


def test_api_render_returns_top_row_first_float32():
    p = GaborParams(F0=0.0, a=0.02)
    image = viewer.render(p, size=(64, 32), view="kernel", zoom=0.5)
    assert image.dtype == np.float32 and image.shape == (32, 64)
    # an isotropic envelope at the centre: symmetric left/right and top/bottom
    assert np.allclose(image, image[::-1, ::-1], atol=1e-6 * p.K)
    numpy_image = viewer.render(p, size=(64, 32), view="kernel", zoom=0.5, backend="numpy")
    assert np.abs(image - numpy_image).max() < 1e-5


def test_y_axis_points_up(gl):
    """Row 0 of a 64-row image centred at the origin samples y = +31.5 (docs/spec.md §1: y up)."""
    p = GaborParams(seed=21)
    column = gl.render(Scene(params=p, width=1, height=64))[:, 0]
    top = gl.render(Scene(params=p, width=1, height=1, center=(0.0, 31.5)))[0, 0]
    bottom = gl.render(Scene(params=p, width=1, height=1, center=(0.0, -31.5)))[0, 0]
    assert column[0] == pytest.approx(top, abs=1e-5 * p.sigma)
    assert column[-1] == pytest.approx(bottom, abs=1e-5 * p.sigma)
    assert abs(top - bottom) > 1e-2 * p.sigma
