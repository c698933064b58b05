"""--filter through the renderer, the command line and the API (docs/spec.md §2, Anti-aliasing):
GLSL = numpy, tiles bit-identical, spectra times |H|², the measured filtered variance, the
metadata, bad input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from conftest import gabor_here
from viewer import api
from viewer.core import GaborParams, Scene
from viewer.core.l09 import filtering, reference

TABLE_ATOMS = ((0.08, 0.02, 1.0), (-0.03, 0.1, 0.5), (0.0, 0.0, 0.2), (0.15, -0.05, 2.0))
CASES = {
    "anisotropic-quarter": (GaborParams(F0=0.2, omega0=-2.0), {"zoom": 0.25}),
    "anisotropic-one": (GaborParams(seed=7), {"zoom": 1.0, "center": (1e9, -3e8)}),
    "isotropic-half": (GaborParams(F0=0.05, mode="isotropic", seed=4), {"zoom": 0.5}),
    "band-limited-eighth": (GaborParams(mode="band-limited", F0_min=0.05, F0_max=0.2, seed=9),
                            {"zoom": 0.125}),
    "tileable-half": (GaborParams(F0=0.1), {"zoom": 0.5, "tileable": True}),
    "dc-far-out": (GaborParams(F0=0.0, seed=1), {"zoom": 1 / 32, "width": 64, "height": 64}),
    "wide-filter": (GaborParams(F0=0.1, seed=2), {"zoom": 1.0, "filter_width": 3.0}),
    "spectrum-table-quarter": (GaborParams(mode="spectrum-table", atoms=TABLE_ATOMS, a=0.04,
                                           impulses=32, seed=5), {"zoom": 0.25}),
}


@pytest.mark.parametrize("name", CASES)
def test_filtered_glsl_matches_numpy(gl, name):
    params, frame = CASES[name]
    scene = Scene(params=params, filter=True, **{"width": 96, "height": 96, **frame})
    got, want = gl.render(scene), reference.render(scene)
    assert np.std(want) > 0.01 * params.sigma  # not the mean
    # far out each pixel sums ~1600 widened kernels: float32 positions put a few more of them
    # on the other side of the truncation boundary (measured 99.85 % at 1/32)
    share = 0.998 if name == "dc-far-out" else 0.999
    assert np.mean(np.abs(got.astype(np.float64) - want) <= 1e-3 * params.sigma) >= share


@pytest.fixture(scope="module")
def one_pixel_per_fragment(gl):
    """A renderer on the same context that draws the filtered noise one pixel per fragment."""
    from viewer.gl.renderer import GLRenderer

    renderer = GLRenderer(ctx=gl.ctx, quads=False)
    yield renderer
    renderer.release()


@pytest.mark.parametrize("name", CASES)
def test_filtered_quads_equal_one_pixel_per_fragment(gl, one_pixel_per_fragment, name):
    """The quads (gaborNoiseFootprint4: one generator pass for 2×2 pixels, the cells of the
    quad's box, each point capped at GABOR_FILTER_CELLS of its own cell; anisotropic: the
    carriers by the angle sum) give gaborNoiseFootprint's values to float rounding."""
    params, frame = CASES[name]
    scene = Scene(params=params, filter=True, **{"width": 90, "height": 71, **frame})
    assert gl.layout("noise", True).block == 2
    assert one_pixel_per_fragment.layout("noise", True).block == 1
    quads, single = gl.render(scene), one_pixel_per_fragment.render(scene)
    assert np.std(single) > 0.01 * params.sigma
    assert np.abs(quads.astype(np.float64) - single).max() <= 1e-5 * params.sigma


@pytest.mark.parametrize("view", ["kernel-spectrum", "noise-spectrum"])
def test_spectra_are_multiplied_by_the_transfer(gl, view):
    """P(f)·|H(f)|² (G(f)·H(f) for the kernel's), H(f) = exp(−2π² fᵀ S f), GLSL = numpy."""
    base = Scene(params=GaborParams(F0=0.1), width=64, height=64, zoom=0.25, view=view)
    scene = dataclasses.replace(base, filter=True)
    fx, fy = np.meshgrid(*scene.frequencies())
    transfer = filtering.transfer(fx, fy, scene.footprint) ** (1.0 if view == "noise-spectrum"
                                                               else 0.5)
    want = reference.render(scene)
    assert np.allclose(want, reference.render(base) * transfer, rtol=1e-6, atol=1e-9 * want.max())
    got = gl.render(scene)
    assert np.mean(np.abs(got - want) <= 1e-3 * np.abs(want).max()) >= 0.999


def test_filtered_tiles_and_rows_are_bit_identical(gl):
    scene = Scene(params=GaborParams(F0=0.15, mode="isotropic"), width=150, height=94,
                  zoom=0.3, filter=True)
    whole = gl.render(scene, tile=1024)
    for tile in (16, 64):
        assert np.array_equal(gl.render(scene, tile=tile), whole)
    assert np.array_equal(gl.render_rows(scene, 31, 77, tile=32), whole[31:77])


@pytest.mark.slow
@pytest.mark.parametrize("zoom", [0.5, 0.25])
@pytest.mark.parametrize("mode", ["anisotropic", "isotropic"])
def test_measured_filtered_variance_matches_the_closed_form(gl, mode, zoom):
    p = GaborParams(a=0.05, F0=0.05, mode=mode)
    values = []
    for seed in range(4):
        scene = Scene(params=dataclasses.replace(p, seed=seed * 7919), width=512, height=512,
                      zoom=zoom, filter=True, center=(seed * 1e5, 0.0))
        values.append(gl.render(scene).astype(np.float64).ravel())
    measured = np.mean(np.concatenate(values) ** 2)  # the mean is 0
    assert measured == pytest.approx(scene.filtered_sigma**2, rel=0.05)
    assert scene.filtered_sigma < 0.95 * p.sigma  # the filter took something away


@pytest.mark.slow
@pytest.mark.parametrize("zoom", [0.5, 0.25])
def test_filtered_spectrum_table_variance_matches_the_closed_form(gl, zoom):
    """A fitted design's kernels filter with their atoms' frequency vectors: measured
    variance against σ_f² averaged over the atoms by weight."""
    p = GaborParams(mode="spectrum-table", atoms=TABLE_ATOMS, a=0.04, impulses=32)
    values = []
    for seed in range(4):
        scene = Scene(params=dataclasses.replace(p, seed=seed * 7919), width=512, height=512,
                      zoom=zoom, filter=True, center=(seed * 1e5, 0.0))
        values.append(gl.render(scene).astype(np.float64).ravel())
    assert np.mean(np.concatenate(values) ** 2) == pytest.approx(scene.filtered_sigma**2,
                                                                 rel=0.05)
    assert scene.filtered_sigma < 0.9 * p.sigma


def test_unfiltered_scene_keeps_its_metadata_and_pixels(gl):
    """Without --filter nothing changes: no new metadata keys, the quad program as before."""
    scene = Scene(params=GaborParams(seed=3), width=64, height=64, zoom=0.5)
    assert "filter" not in scene.to_dict() and not scene.footprint.any()
    assert scene.filtered_sigma == pytest.approx(scene.sigma, rel=1e-12)
    assert np.array_equal(gl.render(scene), gl.render(dataclasses.replace(scene,
                                                                          filter_width=2.0)))


def test_metadata_round_trip(tmp_path):
    out, again = tmp_path / "f.exr", tmp_path / "g.exr"
    common = ("--size", "48", "--zoom", "0.25", "--F0", "0.2", "--quiet")
    assert gabor_here("render", *common, "--filter", "--filter-width", "0.8", "--raw",
                      "--out", out).returncode == 0
    assert gabor_here("render", "--params-from", out, "--quiet", "--out", again).returncode == 0
    assert again.read_bytes() == out.read_bytes()
    from viewer.io.images import read_metadata

    scene, _ = read_metadata(str(out))
    assert scene.filter and scene.filter_width == 0.8


def test_api_render_filters():
    p = GaborParams(F0=0.2)
    filtered = api.render(p, size=32, zoom=0.25, backend="numpy", filter=True)
    plain = api.render(p, size=32, zoom=0.25, backend="numpy")
    assert np.std(filtered) < 0.2 * np.std(plain)


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf", "-inf", "abc"])
def test_bad_filter_width_exits_2(tmp_path, value):
    proc = gabor_here("render", "--filter", "--filter-width", value, "--size", "16",
                      "--out", tmp_path / "x.png")
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gabor: error: --filter-width:")
    assert "(0, 1000]" in lines[0] or "number" in lines[0]
    assert not list(tmp_path.iterdir())


def test_filtered_sigma_of_layers_adds_variances():
    a, b = GaborParams(F0=0.05), GaborParams(F0=0.2, seed=5)
    from viewer.core import Layer

    scene = Scene(layers=(Layer(a, 2.0), Layer(b, 1.0)), zoom=0.25, filter=True)
    parts = [Scene(params=p, zoom=0.25, filter=True).filtered_sigma for p in (a, b)]
    assert scene.filtered_sigma == pytest.approx(math.hypot(2 * parts[0], parts[1]), rel=1e-12)


@pytest.mark.slow
def test_periodogram_of_filtered_noise_follows_the_filtered_spectrum():
    """The filtered noise's periodogram, pooled over the region, against S(f)·|H(f)|²
    (expected_on_grid of the filtered scene), sampled at zoom 2·fmax = 0.5."""
    from viewer.core.l09.spectrum import expected_on_grid, periodogram

    p = GaborParams(a=0.05, F0=0.1)
    grid = Scene(params=p, width=128, height=128, fmax=0.25, zoom=0.5, filter=True,
                 view="periodogram")
    spatial = dataclasses.replace(grid, view="noise")
    measured = np.mean([periodogram(reference.render(dataclasses.replace(
        spatial, params=dataclasses.replace(p, seed=s), center=(s * 9e3, 0.0))))
        for s in range(3)], axis=0)
    expected = expected_on_grid(grid) * grid.zoom**2  # per Δ² = (1/zoom)²
    plain = expected_on_grid(dataclasses.replace(grid, filter=False)) * grid.zoom**2
    region = expected > 0.1 * expected.max()
    ratio = measured[region].sum() / expected[region].sum()
    assert 0.75 < ratio < 1.25  # truncation and window effects are ~10–30 % (§3)
    assert plain[region].sum() / expected[region].sum() > 1.3  # |H|² ≈ 0.67 at F0: real


@pytest.mark.parametrize("filtered", [True, False])
def test_plane_view_glsl_matches_numpy(gl, filtered):
    """Filtered: every row; unfiltered: the rows more than 8 px below the horizon (nearer it
    float32 positions far from the camera legitimately differ, and the image is moiré)."""
    scene = Scene(params=GaborParams(F0=0.1, seed=2), width=96, height=64, view="plane",
                  pitch=15.0, camera_height=60.0, yaw=30.0, filter=filtered)
    got, want = gl.render(scene).astype(np.float64), reference.render(scene)
    rows = slice(None) if filtered else slice(26, None)
    close = np.abs(got - want)[rows] <= 1e-3 * scene.params.sigma
    assert np.mean(close) >= 0.999
    assert not want[:10].any()  # the sky is the mean
    assert np.std(want[40:]) > 0.3 * scene.params.sigma


def test_plane_jacobian_is_the_derivative_of_the_projection():
    from viewer.core.surface import plane

    scene = Scene(view="plane", pitch=25.0, yaw=-40.0, camera_height=30.0, width=80, height=60)
    u, v = np.array([3.5, -20.5, 11.0]), np.array([-10.5, -25.5, -2.0])
    _, ox, oy, J = plane.ground(scene, u, v)
    h = 1e-5
    for column, (du, dv) in enumerate(((h, 0.0), (0.0, h))):
        _, px, py, _ = plane.ground(scene, u + du, v + dv)
        _, mx, my, _ = plane.ground(scene, u - du, v - dv)
        numeric = np.stack([(px - mx) / (2 * h), (py - my) / (2 * h)], axis=-1)
        assert np.allclose(J[:, :, column], numeric, rtol=1e-6)


@pytest.mark.parametrize("flag, value", [("--pitch", "0"), ("--pitch", "91"), ("--fov", "0.5"),
                                         ("--fov", "nan"), ("--camera-height", "-1"),
                                         ("--yaw", "inf")])
def test_bad_camera_exits_2(tmp_path, flag, value):
    proc = gabor_here("render", "--view", "plane", flag, value, "--size", "16",
                      "--out", tmp_path / "x.png")
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1
    assert lines[0].startswith(f"gabor: error: {flag}:")
    assert not list(tmp_path.iterdir())


def test_user_shader_filtered_helpers_match_the_filtered_noise(gl, tmp_path):
    """gaborFilteredValueAt = the --filter noise panel's grey levels; gaborFilteredShare =
    σ_f²/σ² of the closed form (the user pipeline renders 8-bit colour)."""
    from viewer.core.image.display import display_value
    from viewer.gl.usershader import Inputs, UserShader

    shader = tmp_path / "filtered.frag"
    shader.write_text('#include "gabor.glsl"\nvoid mainImage(out vec4 c, in vec2 p) {\n'
                      "    c = vec4(gaborFilteredValueAt(p), gaborFilteredShare(), 0.0, 1.0); }\n")
    scene = Scene(params=GaborParams(F0=0.1, seed=3), width=96, height=80, zoom=0.25)
    user = UserShader(gl.ctx, shader)
    try:
        rgb = user.render_rows(scene, 0, scene.height, Inputs()).astype(int)
    finally:
        user.release()
    filtered = dataclasses.replace(scene, filter=True)
    grey = np.round(display_value(reference.render(filtered), filtered) * 255)
    assert np.mean(np.abs(rgb[..., 0] - grey) <= 1) > 0.995
    share = (filtered.filtered_sigma / scene.sigma) ** 2
    assert np.abs(rgb[..., 1] - share * 255).max() <= 1
    assert 0.05 < share < 0.95  # a real fade at zoom 1/4


GRADIENT = ((0.0, (0.0, 0.0, 0.0)), (0.3, (1.0, 0.2, 0.0)), (0.3, (0.0, 0.5, 1.0)),
            (0.8, (1.0, 1.0, 1.0)))  # with a hard edge at 0.3


@pytest.mark.parametrize("cmap", ["magma", GRADIENT])
def test_blurred_colour_map_is_the_expected_colour(cmap):
    """apply_blurred = ∫ map(v + e) N(e; 0, w²) de in linear light, by fine quadrature of the
    plain lookup decoded, encoded again."""
    from test_colormap import decoded, encoded
    from viewer.core.image import colormap

    v = np.linspace(-0.1, 1.1, 61)
    for width in (0.01, 0.08, 0.3):
        e = np.linspace(-6 * width, 6 * width, 4001)
        weights = np.exp(-0.5 * (e / width) ** 2)
        weights /= weights.sum()
        want = encoded(np.einsum("k,ikc->ic", weights,
                                 decoded(colormap.apply(v[:, None] + e[None], cmap))))
        got = colormap.apply_blurred(v, cmap, width)
        assert np.abs(got - want).max() < 2e-3


@pytest.mark.parametrize("cmap", ["viridis", GRADIENT])
def test_blurred_colour_pass_glsl_matches_numpy(gl, cmap):
    from viewer.core.image import colormap
    from viewer.pipeline.choose import headless

    values = np.linspace(-0.2, 1.2, 64 * 48, dtype=np.float32).reshape(48, 64)
    got = headless("egl").colourize(values, cmap, 0.05)
    assert np.abs(got - colormap.apply_blurred(values, cmap, 0.05)).max() <= 1e-5
    assert np.array_equal(headless("egl").colourize(values, cmap, 0.0),
                          headless("egl").colourize(values, cmap))


def test_filtered_colour_map_keeps_the_average_colour():
    """Zoomed out at F0 = 0.2 the filtered noise is nearly its mean; with the blurred lookup
    its colour is the unfiltered image's average colour (in linear light), not map(0.5)."""
    from test_colormap import decoded, encoded
    from viewer.core.image import colormap

    scene = Scene(params=GaborParams(F0=0.2, a=0.05), width=64, height=64, zoom=0.125,
                  colormap="magma")
    plain = api.picture(api.render_scene(scene, "numpy"), scene, "numpy")
    filtered = dataclasses.replace(scene, filter=True)
    shown = api.picture(api.render_scene(filtered, "numpy"), filtered, "numpy")
    average = encoded(decoded(plain.reshape(-1, 3)).mean(axis=0))
    assert np.abs(shown.reshape(-1, 3).mean(axis=0) - average).max() < 0.015  # measured 0.007
    assert np.abs(colormap.apply(np.array([0.5]), "magma")[0] - average).max() > 0.035  # 0.043
    assert shown.reshape(-1, 3).std(axis=0).max() < 0.01  # and no moiré
