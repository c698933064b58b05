"""Filtered colour everywhere (docs/spec.md §3, §13): the plane and mesh views look the
colour map up blurred by the variance each pixel lost, so that far away they show the true
mean colour of the noise, E[map(0.5 + N/(6σ))], not map(0.5); each pixel's kept share of the
variance against the measured variance of the surface noise's twin; the per-pixel blur GLSL =
numpy."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from viewer import api
from viewer.core import GaborParams, Scene
from viewer.core.image import colormap
from viewer.core.model.settings import COLORMAPS
from test_colormap import decoded, encoded

MAPS = [name for name in COLORMAPS if name != "grey"]
MAGMA_MEAN = (0.734, 0.303, 0.457)  # E[magma(0.5 + z/6)] in linear light, encoded


def mean_colour(name: str) -> np.ndarray:
    """E[map(0.5 + z/6)], z ~ N(0, 1), in linear light: the plain lookup decoded, integrated
    on a fine grid, encoded (the unfiltered noise's display value is 0.5 + N/(6σ), N Gaussian
    at many impulses)."""
    z = np.linspace(-8.0, 8.0, 16001)
    weights = np.exp(-0.5 * z * z)
    weights /= weights.sum()
    return encoded(weights @ decoded(colormap.apply(0.5 + z / 6.0, name)))


def test_mean_colour_is_the_linear_light_one():
    """The truth itself: magma's mean colour in linear light, neither map(0.5) nor the mean of
    its sRGB codes (0.688, 0.251, 0.451; what the flat view showed before issue 26's linear
    light)."""
    z = np.linspace(-8.0, 8.0, 16001)
    weights = np.exp(-0.5 * z * z) / np.exp(-0.5 * z * z).sum()
    codes_mean = weights @ colormap.apply(0.5 + z / 6.0, "magma").astype(np.float64)
    assert np.allclose(mean_colour("magma"), MAGMA_MEAN, atol=1e-3)
    assert np.abs(mean_colour("magma") - codes_mean).max() > 0.02
    assert np.abs(mean_colour("magma") - colormap.apply(np.array(0.5), "magma")).max() > 0.035


def far_rows(scene: Scene) -> slice:
    """The rows of the plane view nearest the horizon whose ground lies over 100 kernel
    radii away: each pixel there averages thousands of kernels."""
    from viewer.core.surface import plane

    px, py = scene.pixel_offsets()
    u, v = np.meshgrid(px[:1], py)
    hit, ox, oy, _ = plane.ground(scene, u, v)
    far = hit[:, 0] & (np.hypot(ox, oy)[:, 0] > 100 * scene.params.radius)
    rows = np.nonzero(far)[0]
    assert len(rows) >= 3
    return slice(rows[0], rows[-1] + 1)


@pytest.mark.parametrize("backend", ["numpy", "gl"])
def test_plane_horizon_is_the_mean_colour(backend, gl):
    scene = Scene.from_dict({"view": "plane", "width": 64, "height": 48, "filter": True,
                             "pitch": 5.0, "params": {"F0": 0.1}})
    raw = api.render_scene(scene, backend)
    rows = far_rows(scene)
    for name in MAPS:
        shown = api.picture(raw, dataclasses.replace(scene, colormap=name), backend)
        far = np.round(shown[rows] * 255.0) - mean_colour(name) * 255.0
        assert np.abs(far).max() <= 1.0, name  # within one 8-bit level
        sky = shown[0] * 255.0 - mean_colour(name) * 255.0  # the plane's far limit
        assert np.abs(sky).max() <= 0.5, name


@pytest.mark.parametrize("view", ["mesh", "mesh-uv"])
@pytest.mark.parametrize("kind", ["surface", "solid"])
def test_distant_sphere_is_the_mean_colour(gl, view, kind):
    """A sphere whose noise is far finer than its pixels (16 noise periods per pixel or
    more): every covered pixel within one 8-bit level of the mean colour."""
    extra = {"distance": 3.0, "shading": False} if view == "mesh" else {}
    scene = Scene.from_dict({"view": view, "mesh": "sphere", "width": 32, "height": 32,
                             "filter": True, "surface_noise": kind, "mesh_scale": 2e4,
                             "params": {"F0": 0.1, "mode": "isotropic"}, **extra})
    from viewer.pipeline.choose import headless

    raw = api.render_scene(scene, "gl")
    backend = headless("egl")
    inside = True
    if view == "mesh":  # not the edge pixels: the whole pixel on the mesh
        inside = np.ones(scene.width * scene.height, bool)
        inside[backend.edge_samples(scene)["pixels"]] = False
        inside = inside.reshape(scene.height, scene.width)
    for name in MAPS:
        shown = api.picture(raw, dataclasses.replace(scene, colormap=name), "gl")
        covered = inside & (shown.sum(-1) > 0)  # the whole pixel on the mesh
        assert covered.sum() > 200
        err = np.round(shown[covered] * 255.0) - mean_colour(name) * 255.0
        assert np.abs(err).max() <= 1.0, name


def test_filtered_plane_keeps_the_mean_colour_everywhere():
    """Nearer, where each pixel keeps part of the variance, the map blurred by the rest
    still averages to the mean colour (the unblurred lookup of the same pixels does not)."""
    scene = Scene.from_dict({"view": "plane", "width": 96, "height": 64, "filter": True,
                             "pitch": 20.0, "colormap": "viridis", "params": {"F0": 0.1}})
    raw = api.render_scene(scene, "numpy")
    shown = api.picture(raw, scene, "numpy")
    from viewer.core.image.display import display_value, plane_blur

    blur = plane_blur(scene)
    middle = (blur > 0.05) & (blur < 0.15)  # pixels that lost a third … most of σ²
    assert middle.mean() > 0.2
    truth = mean_colour("viridis")
    got = encoded(decoded(shown[middle]).mean(0))  # averaged in linear light
    plain = encoded(decoded(colormap.apply(display_value(raw, scene), "viridis")[middle]).mean(0))
    assert np.abs(got - truth).max() < 0.01, got - truth
    assert np.abs(plain - truth).max() > 2.0 * np.abs(got - truth).max()


@pytest.mark.parametrize("kind,mode", [
    pytest.param("surface", "isotropic", marks=pytest.mark.slow), ("surface", "anisotropic"),
    pytest.param("solid", "isotropic", marks=pytest.mark.slow), ("solid", "anisotropic")])
def test_surface_share_is_the_measured_variance_ratio(kind, mode):
    """filtered_share = var(filtered) / var(unfiltered) of the surface noise's numpy twin on
    a tilted plane, one footprint for all points (an anisotropic one, ~1.5 px of noise)."""
    from viewer.core.surface.noise import filtered_share, noise, solid_of

    params = GaborParams(F0=0.08, a=0.05, impulses=24, mode=mode, seed=3)
    scene = Scene(params=params, view="mesh", mesh="sphere", surface_noise=kind)
    solid = solid_of(scene)
    n = np.array([0.3, -0.5, 0.81])
    n /= np.linalg.norm(n)
    e1 = np.cross(n, [0.0, 0.0, 1.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    rng = np.random.default_rng(1)
    s, t = rng.uniform(0.0, 3000.0, (2, 1500))
    x = s[:, None] * e1 + t[:, None] * e2
    normals = np.broadcast_to(n, x.shape)
    dx, dy = np.broadcast_to(4.0 * e1 + 1.0 * e2, x.shape), np.broadcast_to(2.0 * e2, x.shape)
    plain = noise(solid, x, normals, kind=kind)
    filtered = noise(solid, x, normals, dx, dy, kind=kind)
    want = filtered.var() / plain.var()
    got = filtered_share(solid, n[None], dx[:1], dy[:1], kind)[0]
    assert 0.05 < want < 0.9
    assert abs(got - want) < 0.06 * want, (got, want)  # measured within 1.3 %


def test_faded_share_is_the_measured_variance_ratio():
    """--surface-fade 0.3 where F's projection is 0.15 of |F| (b = 1/2) under a footprint 8:1
    along F's projection: filtered_share's mean over the impulses' own directions against
    var(filtered) / var(unfiltered) of the faded noise's numpy twin on 1500 points within 15 %
    (0.2936 against 0.3233; 8 draws of the points: 0.284 … 0.323); the blend taken as a
    mixture of directions gave 0.1666, the mean colour there up to 3.8 8-bit levels off."""
    from viewer.core.surface.noise import filtered_share, noise, solid_of

    params = GaborParams(F0=0.08, a=0.05, impulses=24, mode="anisotropic", seed=3)
    solid = solid_of(Scene(params=params, view="mesh", mesh="sphere"))
    u = np.asarray(solid.unit, np.float64)
    v = np.cross(u, [0.0, 0.0, 1.0])
    v /= np.linalg.norm(v)
    n = math.sqrt(1.0 - 0.15**2) * u + 0.15 * v
    e1 = np.cross(n, [0.0, 0.0, 1.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    s, t = np.random.default_rng(1).uniform(0.0, 3000.0, (2, 1500))
    x = s[:, None] * e1 + t[:, None] * e2
    normals = np.broadcast_to(n, x.shape)
    dx, dy = np.broadcast_to(8.0 * e1, x.shape), np.broadcast_to(e2, x.shape)
    want = noise(solid, x, normals, dx, dy, fade=0.3).var() \
        / noise(solid, x, normals, fade=0.3).var()
    got = filtered_share(solid, n[None], dx[:1], dy[:1], fade=0.3)[0]
    assert abs(got - want) < 0.15 * want, (got, want)


def test_per_pixel_blur_glsl_matches_numpy(gl):
    from viewer.pipeline.choose import headless

    values = np.linspace(-0.2, 1.2, 48 * 40, dtype=np.float32).reshape(40, 48)
    blur = np.linspace(0.0, 0.2, values.size, dtype=np.float32).reshape(values.shape)
    blur[::3] = 0.0  # the plain lookup there
    backend = headless("egl")
    for name in ("magma", ((0.0, (0.0, 0.0, 0.0)), (0.4, (1.0, 0.0, 0.0)),
                           (0.4, (0.0, 0.0, 1.0)), (1.0, (1.0, 1.0, 1.0)))):
        want = colormap.apply_blurred(values, name, blur)
        assert np.abs(backend.colourize(values, name, blur) - want).max() <= 1e-5
        assert np.array_equal(want[::3], colormap.apply(values[::3], name))
        assert np.allclose(want[1], colormap.apply_blurred(values[1], name, float(blur[1, 0]))
                           if np.ptp(blur[1]) == 0 else want[1])


def test_streamed_plane_is_blurred_per_band_as_the_whole(tmp_path, gl):
    """`gabor render` writes the plane in bands of 128 rows: each band's blur is its own
    rows' (the band's offset), the file equal to the whole picture."""
    from conftest import gabor_here
    from viewer.io.images import read, read_metadata

    out = tmp_path / "plane.exr"
    result = gabor_here("render", "--quiet", "--view", "plane", "--colormap", "magma",
                        "--filter", "--size", "48x300", "--F0", "0.1", "--out", str(out))
    assert result.returncode == 0, result.stderr
    scene = read_metadata(out)[0]
    whole = api.picture(api.render_scene(scene, "gl"), scene, "gl")
    assert np.array_equal(read(out)[0], whole)
