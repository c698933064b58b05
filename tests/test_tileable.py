"""Tileable noise (the 2009 paper's eq. 16): periodic over the output, W × H output pixels.

P = floor(W / r) cells of width W / P ≥ r per side (likewise for H), λ · (cell area) impulses
per cell, seeds by the row-major cell index modulo the period. Tests: the grid, the seeds by
hand and in GLSL bit for bit, exact periodicity, the statistics across the seams of a 2×2
tiling, the noise's own statistics, GLSL against numpy, bad input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from conftest import gabor_here, level_ratios, run_probe
from test_cli import assert_one_error_line
from viewer.core.l09 import reference, spectrum
from viewer.core import GaborParams, Scene

SEEDS = [7727 * k + 5 for k in range(8)]
ANISO = GaborParams(K=1.0, a=0.05, F0=0.08, omega0=0.6, impulses=32)
ISO = GaborParams(mode="isotropic", F0=0.1, impulses=32)
BAND = GaborParams(mode="band-limited", F0_min=0.05, F0_max=0.12, omega_min=-0.5,
                   omega_max=0.9, impulses=24)


def tileable(params: GaborParams, seed: int = 0, **frame) -> Scene:
    return Scene(params=dataclasses.replace(params, seed=seed), tileable=True,
                 **{"width": 192, "height": 256, **frame})


# ---- the grid and the seeds ----

def test_grid_fits_whole_cells_of_at_least_the_radius():
    scene = tileable(ANISO, width=500, height=300, zoom=2.0)  # 250 × 150 noise px
    grid, r = scene.grid(), ANISO.radius
    assert grid.period == (math.floor(250 / r), math.floor(150 / r)) == (12, 7)
    assert grid.size == pytest.approx((250 / 12, 150 / 7)) and min(grid.size) >= r
    assert grid.impulses == pytest.approx(ANISO.density * grid.size[0] * grid.size[1])
    assert scene.anchor().steps == (12 / 500, 7 / 300)  # P cells per W output pixels, exactly
    assert not Scene(params=ANISO).tileable and Scene(params=ANISO).grid() == ANISO.grid


def test_periodic_seed_is_eq16_with_floor_modulo():
    period = (5, 3)
    i, j = np.array([0, 4, 5, -1, -6, 12, 2]), np.array([0, 0, 1, -1, 2, -4, 65537])
    want = [((jj % 3) * 5 + (ii % 5) + 1000) % 2**32 for ii, jj in zip(i, j)]
    assert reference.cell_seed(i, j, 1000, period).tolist() == want
    assert reference.cell_seed(np.array([0]), np.array([0]), 0, period)[0] == 1  # never 0
    assert reference.cell_seed(np.array([1]), np.array([0]), 2**32 - 1, period)[0] == 1


SEED_PROBE = """#version 330 core
#include "gabor.glsl"
uniform ivec2 u_base, u_period;
uniform uint u_offset;
out vec4 fragColor;
void main() {
    ivec2 cell = u_base + ivec2(gl_FragCoord.xy);
    fragColor = vec4(uintBitsToFloat(gaborPeriodicSeed(cell, u_period, u_offset)),
                     float(gaborFloorMod(cell.x, u_period.x)), 0.0, 1.0);
}
"""


@pytest.mark.parametrize("base, period, offset", [((-40, -33), (7, 5), 0),
                                                  ((65500, -3), (1, 4096), 2**32 - 3),
                                                  ((-100000, 90000), (65536, 3), 12345)])
def test_glsl_periodic_seeds_are_bit_exact(gl, tmp_path, base, period, offset):
    out = run_probe(gl, tmp_path, SEED_PROBE, (64, 48), u_base=base, u_period=period,
                    u_offset=offset)
    j, i = np.mgrid[0:48, 0:64]
    want = reference.cell_seed(i + base[0], j + base[1], offset, period)
    assert np.array_equal(out[..., 0].view(np.uint32), want)
    assert np.array_equal(out[..., 1], ((i + base[0]) % period[0]).astype(np.float32))


# ---- periodicity ----

def test_numpy_noise_repeats_after_w_columns_exactly():
    """W + k columns: column W + c equals column c (float64, to rounding)."""
    scene = tileable(ISO, seed=3, width=120, height=40, center=(-1e6, 33.0))
    anchor, grid = scene.anchor(), scene.grid()
    k = 20
    px = np.arange(scene.width + k) + 0.5 - scene.width / 2
    _, py = scene.pixel_offsets()
    qx, qy = np.meshgrid(anchor.frac[0] + px * anchor.steps[0], anchor.frac[1] + py * anchor.steps[1])
    wide = reference.noise(scene.params, qx, qy, anchor.cell, grid)
    assert np.abs(wide[:, scene.width:] - wide[:, :k]).max() <= 1e-9 * ISO.sigma
    assert np.abs(wide[:, :scene.width] - reference.render(scene)).max() <= 1e-6 * ISO.sigma


@pytest.mark.parametrize("params", [ANISO, BAND], ids=["aniso", "band"])
def test_glsl_noise_continues_across_the_edges(gl, params):
    """The view moved by k pixels shows, past the right (top) edge, the left (bottom) columns
    (rows) again, to float32 precision; moved by a whole period it is the same image."""
    scene = tileable(params, seed=17, center=(2.5e7, -4.0))
    image = gl.render(scene)
    k = 24
    right = gl.render(dataclasses.replace(scene, center=(scene.center[0] + k, scene.center[1])))
    assert np.abs(right[:, -k:] - image[:, :k]).max() <= 2e-5 * params.sigma
    up = gl.render(dataclasses.replace(scene, center=(scene.center[0], scene.center[1] + k)))
    assert np.abs(up[:k] - image[-k:]).max() <= 2e-5 * params.sigma  # rows: top first
    whole = gl.render(dataclasses.replace(scene, center=(scene.center[0] - 192, scene.center[1] + 512)))
    assert np.abs(whole - image).max() <= 2e-5 * params.sigma


def neighbour_steps(images: list[np.ndarray], axis: int) -> np.ndarray:
    """Differences between neighbouring pixels along `axis` (1: horizontal) of each image
    tiled 2×2, stacked over the images: the pair that crosses the seam between two copies
    sits at index n − 1 along `axis` (n = the image's size there)."""
    return np.stack([np.diff(np.tile(image.astype(np.float64), (2, 2)), axis=axis)
                     for image in images])


# Seeds far apart: offsets closer than the Px·Py cells of a period give shifted copies of one
# tile (eq. 16 adds the offset to the cell index), which are not independent samples.
SEAM_SEEDS = [104729 * k + 3 for k in range(16)]
SMOOTH = {"aniso": GaborParams(a=0.1, F0=0.15, omega0=0.6, impulses=16),
          "iso": GaborParams(mode="isotropic", a=0.1, F0=0.15, impulses=16)}


@pytest.mark.slow
@pytest.mark.parametrize("name", SMOOTH)
def test_two_by_two_tiling_shows_no_seam(gl, name):
    """Pooled over 16 seeds, 384² images tiled 2×2: the neighbour differences across a seam
    have the statistics of those inside: mean within 0.1 of the inside's spread, spread within
    5 % of it and between the 1st and 99th percentile of the 383 inside lines' (one line's
    spread varies by about ±4 % from line to line, its pixels being correlated over a
    kernel's width). Without --tileable the seam's spread is 1.4 times the inside's or more,
    beyond every inside line's."""
    params = SMOOTH[name]
    images = [gl.render(tileable(params, seed=s, width=384, height=384)) for s in SEAM_SEEDS]
    plain = [gl.render(dataclasses.replace(tileable(params, seed=s, width=384, height=384),
                                           tileable=False)) for s in (1, 2)]
    for axis in (1, 0):  # the vertical seam (left | right), then the horizontal one
        for stack, seamless in ((neighbour_steps(images, axis), True),
                                (neighbour_steps(plain, axis), False)):
            lines = np.moveaxis(stack, axis + 1, 0)[:384].reshape(384, -1)  # one copy's, + seam
            seam, inside = lines[384 - 1], lines[:384 - 1]
            spread = inside.std(axis=1)
            if seamless:
                assert abs(seam.mean()) <= 0.1 * inside.std()
                assert 0.95 <= seam.std() / inside.std() <= 1.05
                low, high = np.quantile(spread, [0.01, 0.99])
                assert low <= seam.std() <= high
            else:
                assert seam.std() > max(1.4 * inside.std(), spread.max())


# ---- the noise keeps its statistics ----

def pooled_images(gl, params: GaborParams, size: int = 256) -> list[np.ndarray]:
    return [gl.render(tileable(params, seed=s, width=size, height=size)) for s in SEEDS]


@pytest.mark.parametrize("params", [ANISO, ISO, BAND], ids=["aniso", "iso", "band"])
def test_variance_is_that_of_the_noise(gl, params):
    """Same density, same σ²: pooled over 8 seeds within 5 %."""
    ratios = [image.astype(np.float64).var() / params.variance
              for image in pooled_images(gl, params)]
    assert abs(np.mean(ratios) - 1) < 0.05


def test_periodogram_is_the_noise_spectrum_without_leakage(gl):
    """Isotropic noise pooled over 8 seeds (a ring of some thousand bins above 10 % of the
    peak, ~2 % noise per group): measured / expected in 0.9 … 1.1 in four level groups.
    Periodic over the window, the noise shows its sampled spectrum with no window leakage:
    expected_periodogram of a tileable scene leaves out the triangle taper."""
    scene = dataclasses.replace(tileable(ISO, width=256, height=256), view="periodogram")
    measured = np.mean([spectrum.periodogram(image) for image in pooled_images(gl, ISO)], axis=0)
    total, groups = level_ratios(measured, spectrum.expected_periodogram(scene))
    assert 0.9 <= total <= 1.1 and all(0.9 <= ratio <= 1.1 for ratio in groups)


# ---- GLSL = numpy ----

AGREEMENT = {
    "aniso": (ANISO, {}),
    "iso-far": (ISO, {"center": (-3e9, 1e9)}),
    "band-zoom": (BAND, {"zoom": 0.6, "width": 80, "height": 100}),
    "one-cell": (GaborParams(a=0.1, F0=0.2, seed=4), {"width": 12, "height": 19}),
    "split-poisson": (GaborParams(impulses=120, seed=8), {"width": 50, "height": 44}),
}


@pytest.mark.parametrize("name", AGREEMENT)
def test_glsl_matches_numpy(gl, name):
    params, frame = AGREEMENT[name]
    scene = tileable(params, seed=params.seed + 1, **{"width": 96, "height": 72, **frame})
    got, want = gl.render(scene), reference.render(scene)
    assert np.std(want) > 0.05 * params.sigma
    assert np.mean(np.abs(got.astype(np.float64) - want) <= 1e-3 * params.sigma) >= 0.999


def test_noise_spectrum_view_matches_numpy(gl):
    scene = dataclasses.replace(tileable(ISO, seed=2, width=64, height=48),
                                view="noise-spectrum", spectrum_window=2)
    got, want = gl.render(scene), reference.render(scene)
    assert np.mean(np.abs(got - want) <= 1e-3 * want.max()) >= 0.999


# ---- bad input ----

@pytest.mark.parametrize("args, patterns", [
    (("--size", "12"), [r"--tileable", r"kernel radius 19\.53 px", r"12×12"]),
    (("--size", "64", "--zoom", "4"), [r"--tileable", r"16×16 px"]),
    (("--size", "4096", "--zoom", "1e-3", "--a", "1"), [r"--tileable", "at most 65536 cells"]),
])
def test_too_small_or_too_large_periods_exit_2(tmp_path, args, patterns):
    out = tmp_path / "x.png"
    assert_one_error_line(gabor_here("render", "--tileable", *args, "--out", out), 2, patterns)
    assert not out.exists()
