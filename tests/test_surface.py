"""Surface noise, numpy twin (docs/spec.md §13): statistics on a plane against the stated
variances, solid = solid noise unfiltered, the tangent basis, meshes and their checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from viewer.core.surface import noise as surface
from viewer.core.model.checks import ParamError
from viewer.core.surface.mesh import checked, primitive, smooth_normals
from viewer.core.model.params import GaborParams
from viewer.core.model.scene import Scene
from viewer.core.solid.noise import noise3
from viewer.core.solid.params import Solid


def plane_points(normal, spacing=7.0, side=90, height=37.0):
    """A grid of points on the plane through height·n with normal n (tilted: a general case)."""
    n = np.asarray(normal, np.float64) / np.linalg.norm(normal)
    e1, e2 = surface.tangent_basis(n[None])
    u, v = np.meshgrid(np.arange(side) * spacing, np.arange(side) * spacing)
    x = u.ravel()[:, None] * e1 + v.ravel()[:, None] * e2 + height * n
    return x, np.broadcast_to(n, x.shape)


@pytest.mark.slow
@pytest.mark.parametrize("kind", surface.KINDS)
@pytest.mark.parametrize("mode", ["anisotropic", "isotropic"])
def test_plane_variance_is_the_stated_one(kind, mode):
    x, n = plane_points((1.0, 2.0, 3.0))
    values = np.concatenate([surface.noise(Solid(GaborParams(impulses=16, mode=mode, seed=seed)), x, n,
                                           kind=kind) for seed in (0, 7777, 99991)])
    expected = surface.variance(GaborParams(impulses=16, mode=mode), kind)
    assert abs(values.var() / expected - 1.0) < 0.05
    assert abs(values.mean()) < 0.05 * math.sqrt(expected)


def test_slab_closed_form():
    """∫ exp(−2π a² h²)(1 − exp(−2π a²(r² − h²))) dh / r over |h| < r by a midpoint sum."""
    params = GaborParams()
    a, r = params.a, params.radius
    h = (np.arange(200000) + 0.5) / 200000 * 2 * r - r
    integrand = np.exp(-2 * math.pi * a * a * h * h) * (1 - np.exp(-2 * math.pi * a * a * (r * r - h * h)))
    assert surface.slab() == pytest.approx(np.sum(integrand) * 2 * r / 200000 / r, rel=1e-8)


@pytest.mark.parametrize("mode", ["anisotropic", "isotropic"])
def test_solid_unfiltered_is_solid_noise(mode):
    """Unfiltered, the solid kind equals solid noise at the point (viewer.core.solid.noise.noise3,
    an independent implementation), whatever the normal."""
    params = GaborParams(impulses=8, mode=mode, seed=5)
    rng = np.random.default_rng(1)
    x = rng.uniform(-300, 300, (200, 3))
    n = rng.normal(size=(200, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    got = surface.noise(Solid(params, direction=(1.0, -2.0, 0.5)), x, n, kind="solid")
    r = params.radius
    want = noise3(Solid(params, direction=(1.0, -2.0, 0.5)), x[:, 0] / r, x[:, 1] / r, x[:, 2] / r)
    assert np.abs(got - want).max() < 1e-9 * max(1.0, np.abs(want).max())


@pytest.mark.slow
def test_surface_kernel_follows_the_projected_direction():
    """Anisotropic surface noise on the plane z = 0 with direction (cos ω0, sin ω0, 0): its
    periodogram peaks at F0 along ω0."""
    params = GaborParams(impulses=16, omega0=0.6, F0=0.08)
    x, n = plane_points((0.0, 0.0, 1.0), spacing=1.0, side=256, height=0.0)
    values = surface.noise(Solid(params), x, n).reshape(256, 256)
    e1, e2 = surface.tangent_basis(np.array([[0.0, 0.0, 1.0]]))
    power = np.abs(np.fft.fftshift(np.fft.fft2(values))) ** 2
    fv, fu = np.meshgrid((np.arange(256) - 128) / 256, (np.arange(256) - 128) / 256,
                         indexing="ij")  # rows along e2, columns along e1
    wx = fu * e1[0, 0] + fv * e2[0, 0]  # the bins in world x, y
    wy = fu * e1[0, 1] + fv * e2[0, 1]
    moments = np.array([[np.sum(power * wx * wx), np.sum(power * wx * wy)],
                        [np.sum(power * wx * wy), np.sum(power * wy * wy)]]) / power.sum()
    values, vectors = np.linalg.eigh(moments)
    angle = math.atan2(vectors[1, 1], vectors[0, 1]) % math.pi
    assert angle == pytest.approx(0.6, abs=0.05)
    lobe = params.a ** 2 / (4 * math.pi)  # each lobe's variance per axis, |G|² ∝ exp(−2π|f − F|²/a²)
    assert math.sqrt(values[1] - lobe) == pytest.approx(0.08, rel=0.1)  # window leakage: ~6 %


def test_tangent_basis_is_orthonormal_and_right_handed():
    rng = np.random.default_rng(3)
    n = rng.normal(size=(1000, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    e1, e2 = surface.tangent_basis(n)
    assert np.allclose(np.cross(e1, e2), n, atol=1e-12)
    assert np.allclose((e1 * n).sum(1), 0.0, atol=1e-12)


def test_filtered_fades_with_the_footprint():
    """A growing footprint lowers the variance (the filter works in the tangent plane)."""
    params = GaborParams(impulses=16, mode="isotropic")
    x, n = plane_points((0.0, 1.0, 0.0), spacing=9.0, side=60)
    e1, e2 = surface.tangent_basis(n[:1])
    spread = [np.var(surface.noise(Solid(params), x, n, np.broadcast_to(k * e1, x.shape),
                                   np.broadcast_to(k * e2, x.shape))) for k in (0.01, 4.0, 16.0)]
    assert spread[0] > spread[1] > spread[2]
    assert spread[0] / surface.variance(params, "surface") == pytest.approx(1.0, abs=0.15)


def test_primitives_have_uvs_and_unit_normals():
    for name in ("sphere", "torus", "plane", "knot"):
        mesh = primitive(name)
        assert mesh.uvs is not None and mesh.uvs.shape == (len(mesh.positions), 2)
        assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-5)
    sphere = primitive("sphere")  # smooth normals of the sphere: its radius vectors
    assert np.abs(sphere.normals - sphere.positions).max() < 1e-2  # the rings next to the poles


def test_smooth_normals_weld_duplicated_vertices():
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0.5]], float)
    faces = np.array([[0, 1, 2], [3, 4, 2]])
    normals = smooth_normals(positions, faces)
    assert np.allclose(normals[1], normals[3])


@pytest.mark.parametrize("positions, faces, needle", [
    (np.zeros((0, 3)), np.zeros((0, 3), int), "no vertices"),
    (np.zeros((3, 3)), np.zeros((0, 3), int), "no triangles"),
    (np.full((3, 3), np.nan), np.array([[0, 1, 2]]), "finite"),
    (np.zeros((3, 3)), np.array([[0, 1, 5]]), "does not exist"),
])
def test_bad_meshes_are_param_errors(positions, faces, needle):
    with pytest.raises(ParamError, match=needle) as error:
        checked(positions, faces, name="m")
    assert error.value.flag == "mesh"


@pytest.mark.parametrize("values, flag", [
    ({"view": "mesh"}, "mesh"), ({"view": "mesh", "mesh": "sphere", "mesh_scale": 0}, "mesh-scale"),
    ({"view": "mesh", "mesh": "sphere", "distance": 1.0}, "distance"),
    ({"view": "mesh", "mesh": "sphere", "surface_noise": "x"}, "surface-noise"),
    ({"view": "mesh", "mesh": "sphere", "pitch": -90.5}, "pitch"),
    ({"view": "mesh", "mesh": "sphere", "params": GaborParams(mode="band-limited")}, "mode"),
])
def test_bad_mesh_scenes(values, flag):
    with pytest.raises(ParamError) as error:
        Scene(**values)
    assert error.value.flag == flag


def test_mesh_metadata_only_with_the_mesh_views():
    assert "mesh" not in Scene().to_dict()
    stored = Scene(view="mesh", mesh="torus", mesh_scale=50.0).to_dict()
    assert stored["mesh"] == "torus" and stored["mesh_scale"] == 50.0
    assert Scene.from_dict(stored) == Scene(view="mesh", mesh="torus", mesh_scale=50.0)
