"""The fast path (docs/spec.md §14): the per-frame impulse table holds exactly the numpy
twin's impulses, and the noise drawn from it is the quad path's to the rounding of its sums
(the same impulses and kernel values, summed by rows of sub-cells instead of cells), in every
mode, tileable, off-centre; tiles and strips change no pixel; the choice by renderer string."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from conftest import gabor_here
from viewer.core import GaborParams, Scene
from viewer.core.l09 import reference
from viewer.core.model.checks import ParamError
from viewer.gl import fastpath
from viewer.gl.renderer import TABLE_VIEW

ATOMS = ((0.05, 0.02, 1.0), (-0.03, 0.08, 0.5), (0.1, -0.1, 0.25))
CASES = {
    "anisotropic": (GaborParams(seed=7), {}),
    "isotropic 8": (GaborParams(mode="isotropic", impulses=8, seed=3), {}),
    "band-limited": (GaborParams(mode="band-limited", F0_min=0.02, F0_max=0.12, omega_min=0.3,
                                 omega_max=2.0, impulses=20), {}),
    "spectrum-table": (GaborParams(mode="spectrum-table", atoms=ATOMS, impulses=16), {}),
    "split poisson": (GaborParams(impulses=300, seed=5), {"width": 64, "height": 48}),
    "far away, zoomed": (GaborParams(seed=31337), {"center": (1e9, -1e9), "zoom": 0.5}),
    "tileable": (GaborParams(a=0.08, seed=4), {"tileable": True, "width": 96, "height": 80}),
}


def both(gl, scene: Scene, tile: int = 1024) -> tuple[np.ndarray, np.ndarray]:
    """The scene by the quads and by the table (the renderer's setting restored)."""
    saved = gl.fast_path
    try:
        gl.fast_path = "off"
        quads = gl.render(scene, tile=tile)
        gl.fast_path = "on"
        assert gl.uses_table(scene)
        table = gl.render(scene, tile=tile)
    finally:
        gl.fast_path = saved
    return quads, table


@pytest.mark.parametrize("name", CASES)
def test_the_table_draws_the_quads_noise(gl, name):
    params, frame = CASES[name]
    scene = Scene(params=params, **{"width": 128, "height": 96, **frame})
    quads, table = both(gl, scene)
    assert np.std(quads) > 0.05 * scene.sigma  # a real noise image
    # the same impulses pass |d| < 1 with the same values: a dropped or extra kernel would
    # differ by up to 0.05 K |w| (the envelope at the radius), far above float rounding
    assert np.abs(table.astype(np.float64) - quads).max() <= 1e-5 * scene.sigma


def test_tiles_and_strips_do_not_change_the_table_noise(gl):
    scene = Scene(params=GaborParams(impulses=20, seed=9), width=150, height=110)
    _, whole = both(gl, scene)
    _, tiled = both(gl, scene, tile=32)  # each tile's draws build their own windows
    np.testing.assert_array_equal(whole, tiled)


def test_the_table_holds_the_numpy_twins_impulses(gl):
    """Counts per cell and positions of the last draw's window, against an independent
    truth: viewer.core.l09.reference's float32 stream (bit for bit); each impulse in the sub-cell
    its position names, the table sorted by sub-cell."""
    params = GaborParams(mode="band-limited", impulses=12, seed=2**32 - 5)
    scene = Scene(params=params, width=64, height=64, center=(-3e5, 7e4))
    both(gl, scene)
    table = gl.programs[(params.mode, TABLE_VIEW, False, False, False, 2, False)]
    (ox, oy), (w, h) = table.last_window
    cx, cy = scene.anchor().cell
    j, i = np.divmod(np.arange(w * h), w)
    truth = reference.cell_impulses(params, cx + ox + i, cy + oy + j)
    subs = w * h * fastpath.SUB ** 2
    offsets = np.frombuffer(table.cells.read(size=4 * (subs + 1)), dtype=np.uint32)
    rows = np.frombuffer(table.impulses.read(size=32 * int(offsets[-1])), dtype=np.float32)
    rows = rows.reshape(-1, 2, 4)
    cell = rows[:, 1, 3].astype(int) * w + rows[:, 1, 2].astype(int)
    np.testing.assert_array_equal(np.bincount(cell, minlength=w * h),
                                  truth["valid"].sum(axis=1))
    valid = truth["valid"]
    got = np.stack([cell, rows[:, 0, 0], rows[:, 0, 1], rows[:, 0, 2]], axis=1)
    want = np.stack([np.repeat(np.arange(w * h), valid.sum(axis=1)),
                     truth["x"][valid].astype(np.float32), truth["y"][valid].astype(np.float32),
                     truth["w"][valid].astype(np.float32)], axis=1)
    order = lambda a: a[np.lexsort(a.T[::-1])]  # noqa: E731
    np.testing.assert_allclose(order(got), order(want), rtol=0, atol=1e-6)  # w: float32 2u-1
    s = fastpath.SUB
    sub = ((rows[:, 1, 3].astype(int) * s + np.minimum((rows[:, 0, 1] * s).astype(int), s - 1))
           * w * s + rows[:, 1, 2].astype(int) * s
           + np.minimum((rows[:, 0, 0] * s).astype(int), s - 1))
    assert np.all(np.diff(sub) >= 0)  # sorted by sub-cell, row-major over the window
    np.testing.assert_array_equal(np.searchsorted(sub, np.arange(subs + 1)), offsets)


@pytest.mark.parametrize("setting, renderer, version, chosen", [
    ("auto", "llvmpipe (LLVM 15.0.6, 256 bits)", 450, False),
    ("auto", "softpipe", 330, False),
    ("auto", "softpipe (a future one with compute)", 450, False),
    ("auto", "NVIDIA H100 80GB HBM3/PCIe/SSE2", 460, True),
    ("auto", "AMD Radeon (old driver)", 330, False),
    ("on", "llvmpipe (LLVM 15.0.6, 256 bits)", 450, True),
    ("off", "NVIDIA H100 80GB HBM3/PCIe/SSE2", 460, False),
])
def test_the_renderer_string_chooses(setting, renderer, version, chosen):
    assert fastpath.choose_fast(setting, renderer, version) is chosen


def test_on_without_compute_shaders_and_unknown_settings_are_refused():
    with pytest.raises(ParamError, match="fast-path.*4.3"):
        fastpath.choose_fast("on", "Mesa Intel", 330)
    with pytest.raises(ParamError, match="fast-path"):
        fastpath.choose_fast("fast", "Mesa Intel", 450)


def test_views_beyond_the_noise_keep_their_programs(gl):
    saved, gl.fast_path = gl.fast_path, "on"
    try:
        base = Scene(width=32, height=32)
        assert not gl.uses_table(dataclasses.replace(base, view="kernel"))
        assert not gl.uses_table(dataclasses.replace(base, filter=True))
        assert not gl.uses_table(dataclasses.replace(base, zoom=1e-4))  # beyond the caps
    finally:
        gl.fast_path = saved


def test_the_flag_from_the_command_line(tmp_path):
    outs = {}
    for setting in ("on", "off"):
        outs[setting] = tmp_path / f"{setting}.exr"
        proc = gabor_here("render", "--size", "48", "--raw", "--fast-path", setting, "--quiet",
                          "--out", str(outs[setting]))
        assert proc.returncode == 0, proc.stderr
    from viewer.io.images import read

    on, off = (read(outs[s])[0] for s in ("on", "off"))
    assert np.std(on) > 0.05 * GaborParams().sigma
    assert np.abs(on - off).max() <= 1e-5 * GaborParams().sigma
    bad = gabor_here("render", "--fast-path", "sometimes", "--out", str(tmp_path / "x.png"))
    assert bad.returncode == 2 and bad.stderr.strip().startswith("gabor: error: --fast-path:")
    assert "auto, on, off" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
