"""Exports stream band by band: the same pixels as a whole render, in bounded memory."""

from __future__ import annotations

import tracemalloc

import numpy as np

from viewer.api import export, render_bands, render_scene
from viewer.core.image.display import display_value
from viewer.io.images import Output, read
from viewer.core import GaborParams, Scene


def test_streamed_png_equals_whole_render(gl, tmp_path):
    scene = Scene(params=GaborParams(seed=12, mode="isotropic"), width=333, height=257)
    shape = export(scene, Output(tmp_path / "a.png", bit_depth=16), "gl", "egl", tile=64)
    pixels, record = read(tmp_path / "a.png")
    want = np.round(display_value(render_scene(scene, "gl", "egl"), scene) * 65535) / 65535
    assert shape == (257, 333) and record["scene"]["width"] == 333
    assert np.abs(pixels[:, :, 0] - want).max() < 1e-6


def test_numpy_bands_match_numpy_whole(tmp_path):
    scene = Scene(params=GaborParams(seed=4), width=50, height=150, view="noise-spectrum")
    whole = render_scene(scene, "numpy")
    bands = list(render_bands(scene, "numpy"))
    assert [top for top, _ in bands] == [0, 64, 128]
    assert np.array_equal(np.vstack([rows for _, rows in bands]), whole)


def test_export_memory_is_one_band_not_the_image(gl, tmp_path):
    """A 2048² raw EXR in 256-row bands: numpy's peak stays far below the image's 16 MB."""
    scene = Scene(params=GaborParams(impulses=4), width=2048, height=2048)
    tracemalloc.start()
    export(scene, Output(tmp_path / "big.exr", raw=True), "gl", "egl", tile=256)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 8 * 2**20  # one band of float32 rows is 2 MB; the whole image 16 MB
    pixels, _ = read(tmp_path / "big.exr")
    assert pixels.shape == (2048, 2048, 1) and np.std(pixels[-256:]) > 0.1 * scene.params.sigma


def test_progress_reaches_one(gl):
    seen = []
    scene = Scene(params=GaborParams(impulses=2), width=300, height=200)
    for _ in render_bands(scene, "gl", "egl", tile=128, progress=seen.append):
        pass
    assert seen == sorted(seen) and seen[-1] == 1.0 and len(seen) >= 6
