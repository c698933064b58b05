"""Anti-aliased mesh edges (docs/spec.md §13): the edge pixels (silhouettes, occlusion edges,
creases; viewer.core.surface.edges) are the mean of their 4 × 4 points' light, each point's
noise evaluated, against a 6 × 6 supersampled render box-averaged in linear light and the
sphere's projected disc; the other pixels unchanged."""

from __future__ import annotations

import math

import numpy as np
import pytest

from viewer import api
from viewer.core import Scene
from viewer.core.surface import edges, orbit

BASE = {"view": "mesh", "mesh": "sphere", "filter": True, "mesh_scale": 150.0,
        "params": {"mode": "isotropic", "impulses": 32}}


def picture(scene):
    return api.picture(api.render_scene(scene, "gl"), scene, "gl")


def supersampled(base: dict, size: int) -> np.ndarray:
    """The truth: the render at 6× the size, one point per pixel (its filter 6× wider: each
    sample filtered as the pixel), box-averaged in linear light."""
    from test_colormap import decoded, encoded
    from viewer.pipeline.choose import headless

    big = Scene.from_dict({**base, "width": 6 * size, "height": 6 * size, "filter_width": 3.0})
    truth = one_sample(big, headless("egl"))
    return encoded(decoded(truth).reshape(size, 6, size, 6, *truth.shape[2:]).mean(axis=(1, 3)))


def one_sample(scene, backend) -> np.ndarray:
    """The picture with one point per pixel (no edge pixels)."""
    from viewer.core.image.display import display_value
    from viewer.pipeline.picture import blurs

    albedo = display_value(api.render_scene(scene, "gl"), scene)
    if scene.colormap != "grey":
        albedo = backend.colourize(albedo, scene.colormap, blurs(scene, backend))
    return orbit.lit(albedo, *backend.shading(scene), scene.shading)


def flagged(scene, backend):
    """(edge pixels (H, W) bool, the share of each pixel the mesh covers)."""
    samples = backend.edge_samples(scene)
    coverage = backend.shading(scene)[1]
    edge = np.zeros(coverage.size, bool)
    edge[samples["pixels"]] = True
    return edge.reshape(coverage.shape), edges.pixel_share(coverage, samples["pixels"],
                                                          samples["covered"])


def rms(a, b, where) -> float:
    return math.sqrt(np.mean((a - b)[where] ** 2))


@pytest.mark.parametrize("colormap", ["grey", pytest.param("magma", marks=pytest.mark.slow)])
def test_silhouette_is_the_supersampled_one(gl, colormap):
    """Silhouette pixels within 0.035 RMS of the truth (measured 0.014 … 0.015; one sample
    per pixel 0.13); the pixels that are not edge pixels as one sample per pixel makes them,
    bit for bit, black off the mesh."""
    from viewer.pipeline.choose import headless

    base = {**BASE, "colormap": colormap}
    scene = Scene.from_dict({**base, "width": 96, "height": 96})
    got, truth = picture(scene), supersampled(base, 96)
    backend = headless("egl")
    edge, share = flagged(scene, backend)
    silhouette = (share > 0.0) & (share < 1.0)
    assert silhouette.sum() > 100 and not (silhouette & ~edge).any()
    plain = one_sample(scene, backend)
    assert rms(got, truth, silhouette) < 0.035, rms(got, truth, silhouette)
    assert rms(plain, truth, silhouette) > 0.1
    assert np.array_equal(got[~edge], plain[~edge])
    assert np.array_equal(got[share == 0.0], np.zeros_like(got[share == 0.0]))


TORUS = {**BASE, "mesh": "torus", "pitch": 22.0}  # its inner rim in front of the far side


def test_torus_inner_rim_is_the_supersampled_one(gl):
    """The occlusion edge inside the outline: the pixels whose 6 × 6 truth samples all lie on
    the mesh but spread over two surfaces (more than 15 noise px apart) within 0.035 RMS of the
    truth (measured 0.008; one sample 0.025), those found as edge pixels 3× closer than one
    sample per pixel (measured 0.0065 vs 0.040, magma)."""
    from viewer.pipeline.choose import headless

    base = {**TORUS, "colormap": "magma"}
    scene = Scene.from_dict({**base, "width": 96, "height": 96})
    got, truth = picture(scene), supersampled(base, 96)
    backend = headless("egl")
    big = Scene.from_dict({**base, "width": 576, "height": 576})
    points = backend.mesh_pass().gbuffer(big, backend.meshes("torus"))["position"]
    points = np.moveaxis(points.reshape(96, 6, 96, 6, 4), 2, 1).reshape(96, 96, 36, 4)
    spread = np.linalg.norm(points[..., :3] - points[..., :3].mean(-2, keepdims=True), axis=-1)
    rim = (points[..., 3] > 0.5).all(-1) & (spread.max(-1) > 15.0)
    edge, share = flagged(scene, backend)
    found = rim & edge
    assert rim.sum() > 40 and found.sum() > 20 and (share[found] == 1.0).all()
    plain = one_sample(scene, backend)
    assert rms(got, truth, rim) < 0.035, rms(got, truth, rim)
    assert rms(got, truth, found) < rms(plain, truth, found) / 3.0
    assert np.array_equal(got[~edge], plain[~edge])


def test_edge_pixels_are_the_discontinuities():
    """The detector on a synthetic G-buffer (4 × 4 points per pixel): a plane tilted in x is no
    edge anywhere; a step in depth inside a pixel, a crease, or the mesh ending makes that pixel
    an edge pixel and no other; a step on a pixel boundary makes none."""
    n, rows, width = 4, 3, 5
    y, x = np.mgrid[0:rows * n, 0:width * n].astype(np.float32)
    position = np.stack([x, -y, 0.3 * x, np.ones_like(x)], -1)
    normal = np.broadcast_to(np.array([0.0, 0.0, 1.0, 1.0], np.float32), position.shape).copy()
    dx = np.broadcast_to(np.array([1.0, 0.0, 0.3, 0.0], np.float32), position.shape).copy()
    dy = np.broadcast_to(np.array([0.0, 1.0, 0.0, 0.0], np.float32), position.shape).copy()
    assert not edges.edge_pixels(position, normal, dx, dy, n).any()
    cases = {"depth": lambda p, m: p[..., 2].__setitem__(m, p[..., 2][m] + 50.0),
             "crease": None, "coverage": lambda p, m: p[..., 3].__setitem__(m, 0.0)}
    for name, change in cases.items():
        p, q = position.copy(), normal.copy()
        inside = np.zeros(x.shape, bool)
        inside[4:8, 6:] = True  # from the pixel (1, 1)'s third point column on
        inside[4:8, 8:] = False
        if name == "crease":
            q[inside] = (0.0, 0.6, 0.8, 1.0)
        else:
            change(p, inside)
        want = np.zeros((rows, width), bool)
        want[1, 1] = True
        assert np.array_equal(edges.edge_pixels(p, q, dx, dy, n), want), name
    p = position.copy()
    p[4:8, 8:, 2] += 50.0  # from pixel column 2 on: between two pixels' points
    assert not edges.edge_pixels(p, normal, dx, dy, n)[1].any()


def test_coverage_is_the_projected_disc(gl):
    """Σ share = the area of the sphere's outline, π (f tan asin(R/D))² px² (the primitive
    sphere's tessellation within 1 %)."""
    from viewer.pipeline.choose import headless

    scene = Scene.from_dict({**BASE, "width": 128, "height": 128, "distance": 4.0})
    backend = headless("egl")
    mesh = backend.meshes("sphere")
    share = flagged(scene, backend)[1]
    camera = orbit.orbit(scene, mesh.bounds)
    centre, radius = np.asarray(mesh.bounds[0]), mesh.bounds[1]
    distance = np.linalg.norm(camera["eye"] - centre)
    disc = math.pi * (camera["focal"] * math.tan(math.asin(radius / distance))) ** 2
    assert share.sum() == pytest.approx(disc, rel=0.01)
    assert set(np.unique(share * 16)) <= set(range(17))  # k/16 of each pixel
