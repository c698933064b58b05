"""The mesh views on GL (docs/spec.md §13): GLSL = numpy on the G-buffer, a sphere's noise
stationary and seamless, grazing angles against a supersampled truth, the UV bake, big
meshes, files, and the command's errors and determinism."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from conftest import gabor_here, run_gabor
from viewer.core.surface import noise as surface
from viewer.core.surface.mesh import primitive
from viewer.core.model.params import GaborParams
from viewer.core.model.scene import Scene
from viewer.pipeline.choose import choose


@pytest.fixture(scope="module")
def backend(gl):
    return choose("gl", "egl")


def mesh_scene(**values) -> Scene:
    base = {"view": "mesh", "mesh": "sphere", "width": 96, "height": 96,
            "params": GaborParams(impulses=8), "pitch": 30.0, "mesh_scale": 120.0}
    return Scene(**{**base, **values})


def twin(scene: Scene, buffers: dict) -> tuple[np.ndarray, np.ndarray]:
    """numpy's surface noise at the G-buffer's covered pixels, with the same footprint."""
    covered = buffers["position"][..., 3] > 0.5
    x, n = buffers["position"][covered][:, :3], buffers["normal"][covered][:, :3]
    deriv = (buffers["dx"][covered][:, :3], buffers["dy"][covered][:, :3]) if scene.filter \
        else (None, None)
    return covered, surface.noise(surface.solid_of(scene), x, n, *deriv, kind=scene.surface_noise,
                                  width=scene.filter_width)


@pytest.mark.parametrize("kind", ["surface", "solid"])
@pytest.mark.parametrize("mode", ["anisotropic", "isotropic"])
@pytest.mark.parametrize("filtered", [False, True])
def test_glsl_equals_numpy(backend, kind, mode, filtered):
    scene = mesh_scene(surface_noise=kind, filter=filtered, mesh="torus", distance=2.0,
                       params=GaborParams(impulses=8, mode=mode, seed=11),
                       direction=(0.3, 1.0, -0.2))
    mesh = backend.meshes(scene.mesh)
    gl_values, coverage = backend.mesh_pass().render(scene, mesh)
    covered, numpy_values = twin(scene, backend.mesh_pass().gbuffer(scene, mesh))
    assert np.array_equal(coverage > 0.5, covered)
    assert covered.mean() > 0.2
    error = np.abs(gl_values[covered] - numpy_values) / scene.sigma
    assert np.mean(error < 1e-3) >= 0.999, np.sort(error)[-5:]
    assert np.all(gl_values[~covered] == 0.0)


def test_bake_glsl_equals_numpy_at_texel_centres(backend):
    scene = mesh_scene(view="mesh-uv", filter=True, width=64, height=64, mesh="sphere")
    mesh = backend.meshes("sphere")
    buffers = backend.mesh_pass().gbuffer(scene, mesh, uv_space=True)
    gl_values, coverage = backend.mesh_pass().render(scene, mesh, uv_space=True)
    covered, numpy_values = twin(scene, buffers)
    assert covered.mean() > 0.9  # the sphere's UVs fill the square (less the poles' triangles)
    error = np.abs(gl_values[covered] - numpy_values) / scene.sigma
    assert np.mean(error < 1e-3) >= 0.999
    # texel centres: the UV sphere's position at (u, v) = ((col + ½)/N, 1 − (row + ½)/N)
    rows, cols = np.nonzero(covered)
    u, v = (cols + 0.5) / 64, 1.0 - (rows + 0.5) / 64
    longitude = np.arctan2(buffers["position"][rows, cols, 0], buffers["position"][rows, cols, 2])
    assert np.abs(((longitude / (2 * math.pi)) % 1.0 - u + 0.5) % 1.0 - 0.5).max() < 1.5 / 64
    height = buffers["position"][rows, cols, 1] / scene.mesh_scale
    assert np.abs(height + np.cos(math.pi * v)).max() < 0.02


SPHERE = GaborParams(impulses=16, mode="isotropic", a=0.1, F0=0.1)  # r = 9.8 px: radius 20 r


@pytest.fixture(scope="module")
def sphere_samples(backend):
    """Isotropic surface noise over the sphere of radius 200 px from four cameras (both poles),
    with each pixel's unit position and its neighbour jumps."""
    views = [(0.0, 60.0, 1), (180.0, 60.0, 2), (90.0, -60.0, 3), (270.0, -60.0, 4)]
    out = []
    for yaw, pitch, seed in views:
        scene = mesh_scene(width=320, height=320, mesh_scale=200.0, yaw=yaw, pitch=pitch,
                           distance=2.2, params=dataclasses.replace(SPHERE, seed=seed))
        mesh = backend.meshes("sphere")
        values, coverage = backend.mesh_pass().render(scene, mesh)
        position = backend.mesh_pass().gbuffer(scene, mesh)["position"][..., :3]
        out.append((values / scene.sigma, coverage > 0.5, position / 200.0))
    return out


def test_sphere_isotropic_noise_is_stationary(sphere_samples):
    """The std in 6 equal-area latitude bands and 6 longitude sectors within 10 % of each
    other (no pole artefacts)."""
    values = np.concatenate([v[c] for v, c, _ in sphere_samples])
    unit = np.concatenate([p[c] for _, c, p in sphere_samples])
    unit /= np.linalg.norm(unit, axis=1, keepdims=True)
    latitude = np.minimum((unit[:, 1] + 1.0) / 2.0 * 6, 5).astype(int)  # z-uniform: equal area
    longitude = ((np.arctan2(unit[:, 0], unit[:, 2]) / (2 * math.pi)) % 1.0 * 6).astype(int)
    for bands in (latitude, longitude):
        std = np.array([values[bands == b].std() for b in range(6)])
        assert std.max() / std.min() < 1.1, std
    assert abs(values.std() - 1.0) < 0.05


def test_sphere_noise_has_no_seam(sphere_samples):
    """The largest jump between neighbouring pixels inside the silhouette near the UV seam
    (longitude 0) and the poles is like the largest elsewhere."""
    seam, rest = [], []
    for values, covered, position in sphere_samples:
        inner = covered.copy()
        for axis in (0, 1):  # two pixels away from the silhouette
            for shift in (-2, -1, 1, 2):
                inner &= np.roll(covered, shift, axis)
        unit = position / np.maximum(np.linalg.norm(position, axis=-1, keepdims=True), 1e-9)
        special = (np.abs(np.arctan2(unit[..., 0], unit[..., 2])) < 0.05) | (np.abs(unit[..., 1]) > 0.995)
        for axis in (0, 1):
            jump = np.abs(np.diff(values, axis=axis))
            both = inner[:-1] & inner[1:] if axis == 0 else inner[:, :-1] & inner[:, 1:]
            near = special[:-1] if axis == 0 else special[:, :-1]
            seam.append(jump[both & near])
            rest.append(jump[both & ~near])
    seam, rest = np.concatenate(seam), np.concatenate(rest)
    assert len(seam) > 500
    assert seam.max() <= 1.2 * rest.max()
    assert np.percentile(seam, 99) <= 1.2 * np.percentile(rest, 99)


def test_grazing_plane_filtered_against_supersampled_truth(backend):
    """A plane seen at 80° from its normal: the filtered noise against the unfiltered noise
    7×7 per pixel blurred by the same Gaussian (3.5 fine px), within 0.05 σ RMS."""
    params = GaborParams(impulses=16, mode="isotropic", seed=3)
    scene = mesh_scene(mesh="plane", pitch=10.0, distance=1.2, width=96, height=96,
                       mesh_scale=100.0, params=params, filter=True)
    mesh = backend.meshes("plane")
    filtered, coverage = backend.mesh_pass().render(scene, mesh)
    fine = dataclasses.replace(scene, width=7 * 96, height=7 * 96, filter=False)
    truth, fine_coverage = backend.mesh_pass().render(fine, mesh)
    radius = 11
    taps = np.arange(-radius, radius + 1)
    kernel = np.exp(-0.5 * (taps / 3.5) ** 2)
    kernel /= kernel.sum()
    blurred = truth.astype(np.float64)
    for axis in (0, 1):
        blurred = np.apply_along_axis(lambda line: np.convolve(line, kernel, "same"), axis, blurred)
    centres = blurred[3::7, 3::7]
    full = np.ones((96, 96), bool)
    for dy in range(-2, 3):  # whole neighbourhoods of the fine image on the plane
        for dx in range(-2, 3):
            full &= np.roll(fine_coverage[3::7, 3::7] > 0.5, (dy, dx), (0, 1))
    full &= coverage > 0.5
    full[:3], full[-3:], full[:, :3], full[:, -3:] = False, False, False, False
    assert full.mean() > 0.15
    rms = np.sqrt(np.mean((filtered[full] - centres[full]) ** 2)) / scene.sigma
    assert rms < 0.05, rms
    unfiltered = truth[3::7, 3::7]  # the point samples are far off: the test can fail
    assert np.sqrt(np.mean((unfiltered[full] - centres[full]) ** 2)) / scene.sigma > 0.2


@pytest.mark.slow
def test_a_million_triangles_render(backend, tmp_path):
    trimesh = pytest.importorskip("trimesh")
    big = primitive("sphere", detail=8)
    assert len(big.faces) >= 1_000_000
    path = tmp_path / "big.ply"
    trimesh.Trimesh(big.positions, big.faces, process=False).export(path)
    scene = mesh_scene(mesh=str(path), width=64, height=64)
    values, coverage = backend.mesh_pass().render(scene, backend.meshes(str(path)))
    assert 0.2 < coverage.mean() < 0.6 and np.std(values[coverage > 0.5]) > 0.3 * scene.sigma


def test_gltf_node_transforms_are_applied(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    from viewer.io.mesh import load_mesh

    box = trimesh.creation.box()
    scene = trimesh.Scene()
    scene.add_geometry(box, transform=trimesh.transformations.translation_matrix([4, 0, 0]))
    scene.add_geometry(box, transform=trimesh.transformations.scale_matrix(2.0))
    scene.export(tmp_path / "two.glb")
    mesh = load_mesh(str(tmp_path / "two.glb"))
    assert len(mesh.faces) == 24
    assert mesh.positions[:, 0].max() == pytest.approx(4.5)
    assert mesh.positions[:, 1].min() == pytest.approx(-1.0)


def test_render_and_bake_are_deterministic(tmp_path):
    outputs = []
    for name, gabor in (("a", run_gabor), ("b", gabor_here)):  # a new interpreter, this one
        args = ["--mesh", "knot", "--size", "64", "--impulses", "4", "--filter", "--quiet",
                "--direction", "0,1,0"]  # not the default: --params-from must restore it
        assert gabor("render", "--view", "mesh", *args, "--out", tmp_path / f"{name}.png",
                     "--colormap", "viridis").returncode == 0
        assert gabor("render", *args, "--bake-uv", tmp_path / f"{name}.exr").returncode == 0
        outputs.append(((tmp_path / f"{name}.png").read_bytes(), (tmp_path / f"{name}.exr").read_bytes()))
    assert outputs[0] == outputs[1]
    again = gabor_here("render", "--params-from", tmp_path / "a.png", "--out", tmp_path / "c.png",
                       "--quiet")
    assert again.returncode == 0 and (tmp_path / "c.png").read_bytes() == outputs[0][0]


def test_bake_writes_a_dilated_texture(tmp_path):
    from viewer.io.images import read_metadata
    import OpenImageIO as oiio

    out = tmp_path / "bake.png"
    result = gabor_here("render", "--mesh", "torus", "--size", "64", "--impulses", "4",
                        "--bit-depth", "16", "--bake-uv", out, "--quiet")
    assert result.returncode == 0, result.stderr
    image = oiio.ImageInput.open(str(out))
    assert image.spec().format == oiio.UINT16
    pixels = image.read_image(format="float")[..., 0]
    assert pixels.std() > 0.05  # the torus's UVs fill the square: noise everywhere
    scene, _ = read_metadata(str(out))
    assert scene.view == "mesh-uv" and scene.mesh == "torus"


@pytest.mark.parametrize("args, needle", [
    (["--view", "mesh"], "--mesh: --view mesh needs --mesh"),
    (["--view", "mesh", "--mesh", "nothere.obj"], "--mesh: cannot read"),
    (["--view", "mesh", "--mesh", "BAD"], "--mesh: 'bad.obj' holds no triangles"),
    (["--view", "mesh", "--mesh", "sphere", "--mesh-scale", "0"], "--mesh-scale:"),
    (["--view", "mesh", "--mesh", "sphere", "--surface-noise", "x"], "--surface-noise:"),
    (["--view", "mesh", "--mesh", "sphere", "--backend", "numpy"], "--backend:"),
    (["--view", "mesh", "--mesh", "sphere", "--mode", "band-limited"], "--mode:"),
    (["--bake-uv", "OUT", "--mesh", "STL"], "no texture coordinates"),
    # flags the scene would ignore (viewer.core.model.applicable)
    (["--mesh", "torus"], "--mesh: applies to --view mesh"),
    (["--surface-noise", "solid"], "--surface-noise: applies to"),
    (["--mesh-scale", "3"], "--mesh-scale: applies to"), (["--distance", "5"], "--distance:"),
    (["--no-shading"], "--no-shading: applies to"),
    (["--view", "mesh", "--mesh", "torus", "--signal", "phase"], "--signal: the mesh views"),
    (["--view", "mesh", "--mesh", "torus", "--dim", "3"], "--dim: the mesh views"),
    (["--view", "mesh", "--mesh", "torus", "--mode", "isotropic", "--direction", "0,1,0"],
     "--direction:"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, args, needle):
    (tmp_path / "bad.obj").write_text("v 0 0 0\nnonsense\n")
    stl = tmp_path / "ico.stl"
    (tmp_path / "ico.stl").write_bytes(b"solid x\nendsolid x\n")
    trimesh = pytest.importorskip("trimesh")
    trimesh.creation.icosphere(1).export(stl)
    args = [str(tmp_path / "bad.obj") if a == "BAD" else str(stl) if a == "STL"
            else str(tmp_path / "out.png") if a == "OUT" else a for a in args]
    out = [] if "--bake-uv" in args else ["--out", tmp_path / "out.png"]
    result = gabor_here("render", *args, *out, "--size", "16")
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], lines
    assert not (tmp_path / "out.png").exists()


def test_bench_mesh_case_times_the_mesh_view(gl):
    from viewer.bench.main import mesh_case

    case = mesh_case(4, "solid", True, size=32, gl="egl")
    assert case["surface_noise"] == "solid" and case["filter"] is True
    assert case["median_ms"] > 0 and case["mpixel_per_s"] > 0
    assert case["picture_ms"] > 0 and case["edge_pixels"] > 20  # the sphere's outline


def test_layers_sum_on_the_mesh(backend):
    """A layered mesh scene is the weighted sum of its layers' mesh views (as §7)."""
    from viewer.core.model.params import Layer

    layers = (Layer(GaborParams(impulses=4, seed=1), 0.5),
              Layer(GaborParams(impulses=4, mode="isotropic", seed=9), 2.0))
    scene = mesh_scene(layers=layers, width=48, height=48)
    summed = backend.render_scene(scene)
    parts = [backend.render_scene(dataclasses.replace(scene, layers=(), params=layer.params))
             for layer in layers]
    assert np.allclose(summed, 0.5 * parts[0] + 2.0 * parts[1], atol=1e-5)
    assert scene.sigma == pytest.approx(math.hypot(
        0.5 * math.sqrt(surface.variance(layers[0].params, "surface")),
        2.0 * math.sqrt(surface.variance(layers[1].params, "surface"))))


@pytest.mark.parametrize("K", [1e-10, 1e10])
@pytest.mark.parametrize("view", ["mesh", "mesh-uv"])
def test_extreme_K_stays_finite_and_scales(backend, K, view):
    """Both ends of K's range on a mesh (also a = 0.001 with 1024 impulses): finite, and
    K only scales the values."""
    unit = mesh_scene(view=view, width=24, height=24, filter=True)
    scaled = dataclasses.replace(unit, params=dataclasses.replace(unit.params, K=K))
    values, reference = backend.render_scene(scaled), backend.render_scene(unit)
    assert np.isfinite(values).all()
    np.testing.assert_allclose(values / K, reference, rtol=1e-5, atol=1e-5 * np.abs(reference).max())
    wide = dataclasses.replace(unit, params=GaborParams(K=K, a=0.001, F0=0.0, impulses=1024))
    assert np.isfinite(backend.render_scene(wide)).all()


def test_api_save_of_the_mesh_view_is_gabor_render(gl, tmp_path):
    """viewer.save shades a mesh render as gabor render does (the shade needs GL's normals):
    the PNG equals the one --params-from draws from it, pixel for pixel."""
    import viewer
    from viewer.io.images import read

    scene = Scene(params=GaborParams(seed=3, impulses=8), width=48, height=40, view="mesh",
                  mesh="torus", direction=(0, 1, 0), colormap="magma")
    viewer.save(tmp_path / "a.png", viewer.render_scene(scene), scene)
    again = gabor_here("render", "--params-from", tmp_path / "a.png", "--out", tmp_path / "b.png")
    assert again.returncode == 0, again.stderr
    (ours, _), (theirs, _) = read(tmp_path / "a.png"), read(tmp_path / "b.png")
    assert ours.shape == (40, 48, 3) and ours.std() > 0.05
    assert np.array_equal(ours, theirs)
