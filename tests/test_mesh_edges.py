"""Anti-aliased mesh silhouettes (docs/spec.md §13): each pixel's picture times the share of
it the mesh covers (4 × 4 points per pixel), against a 6 × 6 supersampled, box-averaged
render and the sphere's projected disc; interior pixels unchanged."""

from __future__ import annotations

import math

import numpy as np
import pytest

from viewer import api
from viewer.core import Scene
from viewer.core.surface import orbit

BASE = {"view": "mesh", "mesh": "sphere", "filter": True, "mesh_scale": 150.0,
        "params": {"mode": "isotropic", "impulses": 32}}


def picture(scene):
    return api.picture(api.render_scene(scene, "gl"), scene, "gl")


@pytest.mark.parametrize("colormap", ["grey", pytest.param("magma", marks=pytest.mark.slow)])
def test_silhouette_is_the_supersampled_one(gl, colormap):
    """Edge pixels within 0.035 RMS of the render at 6× the size (its filter 6× wider: each
    sample filtered as the pixel), box-averaged in linear light; interior pixels as they were
    without the coverage."""
    from test_colormap import decoded, encoded
    from viewer.pipeline.choose import headless

    scene = Scene.from_dict({**BASE, "width": 96, "height": 96, "colormap": colormap})
    got = picture(scene)
    big = Scene.from_dict({**BASE, "width": 576, "height": 576, "filter_width": 3.0,
                           "colormap": colormap})
    truth = picture(big)
    truth = encoded(decoded(truth).reshape(96, 6, 96, 6, *truth.shape[2:]).mean(axis=(1, 3)))
    backend = headless("egl")
    shade, coverage, share = backend.shading(scene)
    edge = (share > 0.0) & (share < 1.0)
    assert edge.sum() > 100
    rms = math.sqrt(np.mean((got - truth)[edge] ** 2))
    assert rms < 0.035, rms
    from viewer.core.image.display import display_value
    from viewer.pipeline.picture import blurs

    albedo = display_value(api.render_scene(scene, "gl"), scene)
    if colormap != "grey":
        albedo = backend.colourize(albedo, colormap, blurs(scene, backend))
    plain = orbit.lit(albedo, shade, coverage, True)  # one sample per pixel
    inside = share == 1.0
    assert np.array_equal(got[inside], plain[inside])
    assert np.array_equal(got[share == 0.0], np.zeros_like(got[share == 0.0]))


def test_coverage_is_the_projected_disc(gl):
    """Σ share = the area of the sphere's outline, π (f tan asin(R/D))² px² (the primitive
    sphere's tessellation within 1 %)."""
    from viewer.pipeline.choose import headless

    scene = Scene.from_dict({**BASE, "width": 128, "height": 128, "distance": 4.0})
    backend = headless("egl")
    mesh = backend.meshes("sphere")
    share = backend.mesh_pass().coverage(scene, mesh)
    camera = orbit.orbit(scene, mesh.bounds)
    centre, radius = np.asarray(mesh.bounds[0]), mesh.bounds[1]
    distance = np.linalg.norm(camera["eye"] - centre)
    disc = math.pi * (camera["focal"] * math.tan(math.asin(radius / distance))) ** 2
    assert share.sum() == pytest.approx(disc, rel=0.01)
    assert set(np.unique(share * 16)) <= set(range(17))  # k/16 of each pixel
