"""Colour exemplars (docs/spec.md §7, issue 27): the pixels' principal axes, each decorrelated
channel fitted with its own design and kept as its quantile map, drawn as three independent
noises and mixed back; the colour design's params file, its render on both backends, and
its bad input (exit 2, one line)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from conftest import gabor_here
from test_cli import assert_one_error_line
from test_fit_cli import write_image
from viewer.api import fit_exemplar, render_scene, synthesis
from viewer.core import GaborParams, Scene
from viewer.core.fit.decompose import principal_axes
from viewer.core.fit.exemplar import multitaper
from viewer.core.fit.select import grid
from viewer.core.l09.spectrum import expected_spectrum
from viewer.core.model.params import Layer
from viewer.core.model.records import Colour
from viewer.core.image import channels as channels_module
from viewer.core.model.checks import ParamError
from viewer.io.images import read
from viewer.io.paramsfile import load_params_file, resolve
from viewer.pipeline.picture import picture

TRUTH = (GaborParams(a=0.06, F0=0.08, omega0=0.4, impulses=32, seed=1),  # 128², ground truth
         GaborParams(mode="isotropic", a=0.05, F0=0.15, impulses=32, seed=2),
         GaborParams(a=0.08, F0=0.25, omega0=2.0, impulses=32, seed=3))
STDS = (0.12, 0.05, 0.025)  # the channels' contrasts, largest first (PCA's order)
MEAN = np.array([0.5, 0.45, 0.4])


def mixing() -> np.ndarray:
    """An orthonormal mixing matrix (rows: each channel's RGB direction), not the axes."""
    rows = np.array([[1, 1, 1], [1, 0, -1], [1, -2, 1]], float)
    rows /= np.linalg.norm(rows, axis=1)[:, None]
    c, s = math.cos(0.35), math.sin(0.35)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ rows


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    """Three known independent noises mixed by a known matrix, an 8-bit PNG, and `gabor fit`
    of it: (its pixels, the design's params file, the folder)."""
    folder = tmp_path_factory.mktemp("colour")
    planes = [render_scene(Scene(params=p, width=128, height=128), "gl", "egl") / p.sigma * s
              for p, s in zip(TRUTH, STDS)]
    rgb = MEAN + np.einsum("hwk,kc->hwc", np.stack(planes, -1), mixing())
    write_image(folder / "mixed.png", (np.clip(rgb, 0, 1) * 255 + 0.5).astype(np.uint8))
    proc = gabor_here("fit", folder / "mixed.png", "--out", folder / "design.toml",
                      "--texton-out", folder / "texton.exr", "--view", "panels",
                      "--panels-out", folder / "panels.png")
    assert proc.returncode == 0, proc.stderr
    assert "colour design, channel 0: 1 layer: one anisotropic noise" in proc.stdout
    lines = [line for line in proc.stdout.splitlines() if line.startswith("gabor: channel ")]
    assert [line.split()[2] for line in lines] == ["0", "1", "2"], proc.stdout
    for line, std in zip(lines, STDS):  # each channel's own std, D and band table
        assert float(line.split("; std ")[1].split(",")[0]) == pytest.approx(std, rel=0.15)
        assert "random-phase copy's" in line and "bands: 0." in line
    return read(folder / "mixed.png")[0], load_params_file(str(folder / "design.toml")), folder


def test_mixed_noises_come_back_channel_by_channel(mixed):
    _, values, _ = mixed
    basis = np.array(values["colour"]["basis"])
    for got, truth in zip(basis, mixing()):  # the mixing basis within a few degrees
        assert math.degrees(math.acos(min(1.0, abs(float(got @ truth))))) <= 3.0
    layers = values["layer"]
    assert [layer.get("channel", 0) for layer in layers] == [0, 1, 2]
    for layer, truth in zip(layers, TRUTH):  # each its own noise: F within 3 %, ω within 2°
        assert layer["mode"] == truth.mode
        assert layer["F0"] == pytest.approx(truth.F0, rel=0.03)
        if truth.mode == "anisotropic":
            error = (layer["omega0"] - truth.omega0 + math.pi / 2) % math.pi - math.pi / 2
            assert abs(error) <= math.radians(2)
    assert all(len(q) == 64 for q in values["colour"]["quantiles"])


def test_the_synthesis_keeps_each_channels_mean_and_std(mixed):
    pixels, _, folder = mixed
    scene, _ = resolve({"size": "512"}, params_file=str(folder / "design.toml"))
    made = synthesis(scene, 1, "gl", "egl").reshape(-1, 3)  # 512²: its own sampling small
    exemplar = pixels.reshape(-1, 3)
    assert np.abs(made.mean(axis=0) - exemplar.mean(axis=0)).max() <= 0.005
    assert np.abs(made.std(axis=0) - exemplar.std(axis=0)).max() <= 0.005
    channels = (made - made.mean(axis=0)) @ np.array(scene.colour.basis).T
    correlation = np.corrcoef(channels.T)  # three independent noises: decorrelated
    assert np.abs(correlation - np.eye(3)).max() < 0.03


def test_a_colour_designs_texton_keeps_the_channels(mixed):
    """--texton-out of a colour design: RGB, the exemplar's per-channel mean and std (its
    random phases at the exemplar's size: within 0.01), channels as the basis says."""
    pixels, values, folder = mixed
    texton = read(folder / "texton.exr")[0].reshape(-1, 3).astype(np.float64)
    exemplar = pixels.reshape(-1, 3)
    assert np.abs(texton.mean(axis=0) - exemplar.mean(axis=0)).max() <= 0.01
    assert np.abs(texton.std(axis=0) - exemplar.std(axis=0)).max() <= 0.01
    basis = np.array(values["colour"]["basis"])
    made, own = ((x - x.mean(axis=0)) @ basis.T for x in (texton, exemplar))
    assert np.allclose(made.std(axis=0), own.std(axis=0), rtol=0.1)


def test_the_colour_random_phase_copy_keeps_every_cross_spectrum(mixed):
    from viewer.core.fit.exemplar import periodic_component, random_phase_noise

    pixels, _, _ = mixed
    copy = random_phase_noise(pixels, 3)
    spectra = [np.fft.fft2(periodic_component(x)) for x in (pixels[:, :, c] for c in range(3))]
    made = [np.fft.fft2(copy[:, :, c]) for c in range(3)]
    for i, j in ((0, 0), (0, 1), (1, 2)):  # every channel's modulus, every pair's cross term
        a, b = (x[i] * np.conj(x[j]) for x in (made, spectra))
        assert np.allclose(a.ravel()[1:], b.ravel()[1:], atol=1e-9 * abs(b).max())
    assert not np.allclose(copy, pixels, atol=0.05)


def test_the_per_channel_report_measures_each_decorrelated_channel(mixed):
    """channel_report: the exemplar against itself D 0 and every band 1.00; channel 1 of the
    synthesis replaced by a white noise of its std: channel 1's D alone moves."""
    from viewer.core.fit.exemplar import channel_report

    pixels, values, _ = mixed
    mean, basis = np.array(values["colour"]["mean"]), np.array(values["colour"]["basis"])
    same = channel_report(pixels, pixels, mean, basis)
    assert all(" D 0.000," in line for line in same), same
    assert {r.split()[-1] for line in same for r in line.split("bands: ")[1].split(",")} == {"1.00"}
    own = (pixels - mean) @ basis[1]
    white = np.random.default_rng(0).normal(0.0, own.std(), own.shape)
    other = pixels + (white - own)[..., None] * basis[1]
    D = [float(line.split(" D ")[1].split(",")[0]) for line in
         channel_report(pixels, other, mean, basis)]
    assert D[0] < 1e-3 and D[2] < 1e-3 and D[1] > 0.3, D


def test_the_design_renders_and_reads_back_byte_for_byte(mixed, tmp_path):
    _, _, folder = mixed
    png, again = tmp_path / "made.png", tmp_path / "again.png"
    assert gabor_here("render", "--params", folder / "design.toml", "--out", png,
                      "--quiet").returncode == 0
    assert gabor_here("render", "--params-from", png, "--out", again, "--quiet").returncode == 0
    first, second = read(png)[0], read(again)[0]
    assert first.shape == (128, 128, 3) and np.array_equal(first, second)
    proc = gabor_here("render", "--params-from", png, "--out", tmp_path / "r.exr", "--raw")
    assert_one_error_line(proc, 2, [r"--raw", r"colours"])


@pytest.mark.parametrize("view", [["--view", "panels"], ["--view", "mesh", "--mesh", "sphere"]])
def test_the_fitted_design_renders_its_panels_and_mesh_in_colour(mixed, tmp_path, view):
    """`gabor render` of the fitted design (one anisotropic or isotropic noise a channel: a
    surface form) in the views that need the whole image."""
    _, _, folder = mixed
    png = tmp_path / "view.png"
    proc = gabor_here("render", "--params", folder / "design.toml", *view, "--size", "32",
                      "--out", png)
    assert proc.returncode == 0, proc.stderr
    pixels = read(png)[0]
    assert pixels.shape[2] == 3 and np.ptp(pixels - pixels.mean(axis=-1, keepdims=True)) > 0.05


def test_channels_of_one_design_are_independent_noises(tmp_path):
    """Three channels with the same unseeded layer: each its own seed, so uncorrelated."""
    head = ('[colour]\nmean = [0.5, 0.5, 0.5]\nbasis = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n'
            'quantiles = [[-0.3, 0.3], [-0.3, 0.3], [-0.3, 0.3]]\n')
    layer = "[[layer]]\nF0 = 0.2\na = 0.2\nomega0 = 0.5\nchannel = {}\n"
    path = tmp_path / "same.toml"
    path.write_text(head + "\n".join(layer.format(k) for k in range(3)))
    out = tmp_path / "same.png"
    assert gabor_here("render", "--params", path, "--size", "96", "--out", out,
                      "--quiet").returncode == 0
    scene, _ = resolve({"size": "96"}, params_file=str(path))
    for rgb in (read(out)[0], synthesis(scene, 7, "gl", "egl")):  # the file's seeds, --seed's
        correlation = np.corrcoef(rgb.reshape(-1, 3).T)
        assert np.abs(correlation - np.eye(3)).max() < 0.1


def centroid(power: np.ndarray, fx: np.ndarray, fy: np.ndarray) -> float:
    """The power-weighted mean radial frequency, cycles/px."""
    return float(np.sum(power * np.hypot(fx, fy)) / np.sum(power))


@pytest.mark.slow
def test_a_real_colour_textures_chroma_has_its_own_spectrum():
    """scikit-image's immunohistochemistry (a stationary colour texture), 128² crop: each
    channel's design is nearer its own channel's spectrum than the others', and the
    chroma's differs from the principal (luminance-like) channel's."""
    skimage = pytest.importorskip("skimage.data")
    rgb = skimage.immunohistochemistry()[:128, :128] / 255.0
    fit = fit_exemplar(rgb)
    mean, basis = principal_axes(rgb.reshape(-1, 3))
    fx, fy = grid((128, 128))
    made, own = [], []
    for k, part in enumerate(fit.channels):
        design = sum(layer.weight**2 * expected_spectrum(layer.params, fx, fy)
                     for layer in part.scene.layers)
        made.append(centroid(design, fx, fy))
        own.append(centroid(multitaper((rgb - mean) @ basis[k]), fx, fy))
    for k in range(3):
        assert int(np.argmin([abs(made[k] - o) for o in own])) == k, (made, own)
    assert min(abs(m - made[0]) / made[0] for m in made[1:]) > 0.25, made


def small_colour_scene(table: bool = True, **flags) -> Scene:
    """A hand-made colour design: anisotropic, spectrum-table (without `table`, for the mesh
    views: anisotropic) and isotropic channels."""
    table = (GaborParams(mode="spectrum-table", a=0.07, atoms=((0.1, 0.05, 0.6), (0.0, 0.2, 0.4)),
                         seed=5, impulses=16) if table else
             GaborParams(a=0.07, F0=0.12, omega0=-0.5, seed=5, impulses=16))
    quantiles = tuple(tuple(np.linspace(-s, s, 8) ** 3 / s**2) for s in (0.2, 0.1, 0.05))
    colour = Colour(tuple(MEAN), tuple(map(tuple, mixing())), quantiles,
                    ((Layer(table, 0.7),),
                     (Layer(GaborParams(mode="isotropic", a=0.05, F0=0.2, seed=6, impulses=16)),)))
    first = Layer(GaborParams(a=0.05, F0=0.07, omega0=1.0, seed=4, impulses=16), 1.3)
    return Scene(layers=(first,), colour=colour, **{"width": 48, "height": 40, **flags})


def test_colour_design_glsl_equals_numpy():
    scene = small_colour_scene(center=(17.0, -5.0), zoom=1.5)
    raw = {name: render_scene(scene, name, "egl") for name in ("gl", "numpy")}
    assert raw["gl"].shape == (40, 48, 3)
    sigmas = np.array([part.sigma for part in scene.channels])
    assert np.abs(raw["gl"] - raw["numpy"]).max() <= 1e-4 * sigmas.min()
    shown = [picture(values, scene, None) for values in raw.values()]
    assert shown[0].shape == (40, 48, 3) and np.abs(shown[0] - shown[1]).max() <= 1e-5
    assert np.ptp(shown[0], axis=(0, 1)).min() > 0.05  # every colour channel moves
    alone = dataclasses.replace(scene, colour=None)  # the other views: channel 0, grey
    for view in ("kernel", "periodogram"):
        drawn = render_scene(dataclasses.replace(scene, view=view), "gl", "egl")
        assert np.array_equal(drawn, render_scene(dataclasses.replace(alone, view=view), "gl", "egl"))


def test_a_colour_designs_panels_show_the_noise_in_colour_and_channel_0s_spectra():
    """The panels view: each channel's panels stacked; the noise panel the noise view's
    colours, the kernel and spectra channel 0's grey panels."""
    scene = small_colour_scene(view="panels", width=24, height=20)
    raw = render_scene(scene, "numpy")
    assert raw.shape == (40, 48, 3)
    for k, part in enumerate(scene.channels):
        assert np.array_equal(raw[..., k], render_scene(part, "numpy"))
    shown = picture(raw, scene, None)
    grey = picture(raw[..., 0], scene.channels[0], None)
    noise = dataclasses.replace(scene, view="noise")
    assert np.array_equal(shown[:20, 24:], picture(render_scene(noise, "numpy"), noise, None))
    for rows, cols in ((slice(0, 20), slice(0, 24)), (slice(20, 40), slice(None))):
        assert np.array_equal(shown[rows, cols], np.repeat(grey[rows, cols, None], 3, -1))


PLANE = {"view": "plane", "filter": True, "pitch": 15.0, "camera_height": 60.0, "yaw": 30.0}
MESHES = {"mesh": {"view": "mesh", "mesh": "sphere", "mesh_scale": 30.0, "filter": True},
          "mesh-uv": {"view": "mesh-uv", "mesh": "sphere", "mesh_scale": 30.0}}


def test_a_colour_designs_plane_view_glsl_equals_numpy_and_its_sky_is_q0():
    """The filtered plane of a colour design: each channel GL = numpy (1e-3 σ on ≥ 99.9 %,
    as the grey plane), the pictures alike, the sky (raw 0) the colour of Q_k(0) (§7)."""
    scene = small_colour_scene(**PLANE)
    raw = {name: render_scene(scene, name, "egl") for name in ("gl", "numpy")}
    for k, part in enumerate(scene.channels):
        close = np.abs(raw["gl"][..., k] - raw["numpy"][..., k]) <= 1e-3 * part.sigma
        assert np.mean(close) >= 0.999
    shown = [picture(values, scene, None) for values in raw.values()]
    assert shown[0].shape == (40, 48, 3) and np.abs(shown[0] - shown[1]).max() <= 1e-4
    z = channels_module.stops(8)
    sky = np.clip(MEAN + sum(np.interp(0.0, z, q) * np.array(b) for q, b
                             in zip(scene.colour.quantiles, scene.colour.basis)), 0, 1)
    assert not raw["numpy"][:8].any() and np.allclose(shown[1][:8], sky, atol=1e-6)
    assert np.ptp(shown[1][20:], axis=(0, 1)).min() > 0.02  # the ground's colours move


@pytest.mark.parametrize("view", ["plane", *MESHES])
def test_a_views_colour_design_is_the_mix_of_its_channels_alone(view):
    """Each channel drawn through the view's own geometry, alone, then mixed (and for the
    mesh view lit by its shade, black off the mesh) is the colour design's picture."""
    from viewer.core.surface.orbit import lit
    from viewer.pipeline.choose import headless

    backend = headless("egl")
    scene = small_colour_scene(view == "plane", **(PLANE if view == "plane" else MESHES[view]))
    raw = render_scene(scene, backend)
    alone = np.stack([render_scene(part, backend) for part in scene.channels], axis=-1)
    assert np.array_equal(raw, alone)
    want = channels_module.mix(alone, scene)
    if view == "mesh":
        shade, coverage = backend.shading(scene)
        want = lit(want, shade, coverage, scene.shading)
        assert not want[0, 0].any()  # the corner misses the sphere: black
    got = picture(raw, scene, backend, edges=False)
    assert got.shape == (40, 48, 3) and np.array_equal(got, want)
    assert np.ptp(got - got.mean(axis=-1, keepdims=True)) > 0.05  # in colour, not grey
    if view == "mesh":  # the edge pass changes edge pixels only, to their points' mixed colours
        edged = picture(raw, scene, backend).reshape(-1, 3)
        pixels = backend.edge_samples(scene)["pixels"]
        changed = np.flatnonzero((edged != got.reshape(-1, 3)).any(axis=-1))
        assert len(pixels) and set(changed) <= set(pixels.tolist())
        chroma = np.ptp(edged[pixels], axis=-1)
        assert chroma.mean() > 0.3 * np.ptp(got.reshape(-1, 3)[got.reshape(-1, 3).any(axis=-1)],
                                            axis=-1).mean()


def test_a_colour_design_refuses_the_mesh_views_for_a_spectrum_table_channel():
    with pytest.raises(ParamError, match=r"--mode: .* 'spectrum-table' in colour channel 1"):
        small_colour_scene(**MESHES["mesh"])
    from viewer.preview.app import mesh_refusal  # the window: a message, the box unticked

    assert "in colour channel 1" in mesh_refusal(small_colour_scene())
    assert mesh_refusal(small_colour_scene(False)) is None


def test_the_windows_plane_and_mesh_panels_draw_a_colour_design_as_render_does(gl, tmp_path):
    from viewer.api import export
    from viewer.io.images import Output
    from viewer.io.mesh import load_mesh
    from viewer.pipeline.glbackend import GLBackend
    from viewer.preview.panels import pixels_of
    from viewer.preview.sources import MeshSource, PlaneSource, view_key

    backend = GLBackend(gl)
    programs = type("Programs", (), {"renderer": gl, "backend": backend,
                                     "generations": {"previewer": 0}})()
    plane, mesh = small_colour_scene(**PLANE), small_colour_scene(False, **MESHES["mesh"])
    source = PlaneSource(programs)
    rows = np.vstack([source.draw(source.frame(plane), a, a + 20) for a in (0, 20)])
    drawn = MeshSource(programs, load_mesh).draw(mesh, 0, 40)
    for scene, pixels in ((plane, pixels_of(rows, plane)), (mesh, drawn)):
        export(scene, Output(str(tmp_path / f"{scene.view}.png")), "gl")
        written = np.rint(read(tmp_path / f"{scene.view}.png")[0] * 255).astype(np.uint8)
        assert pixels.shape == (40, 48, 3) and np.array_equal(pixels, written), scene.view
        other = dataclasses.replace(scene.colour, mean=(0.4, 0.4, 0.4))
        assert view_key(scene, scene.view) != view_key(dataclasses.replace(scene, colour=other),
                                                       scene.view)


BAD = {
    "no basis": ('[colour]\nmean = [0.5, 0.5, 0.5]\nquantiles = [[0, 1], [0, 1], [0, 1]]\n',
                 [r"--colour"]),
    "falling quantiles": ('[colour]\nmean = [0.5, 0.5, 0.5]\nbasis = [[1, 0, 0], [0, 1, 0], '
                          '[0, 0, 1]]\nquantiles = [[1, 0], [0, 1], [0, 1]]\n', [r"--colour", r"rising"]),
    "a channel without colour": ("", [r"--channel", r"\[colour\]"]),
    "channel 3": ('[colour]\nmean = [0.5, 0.5, 0.5]\nbasis = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n'
                  'quantiles = [[0, 1], [0, 1], [0, 1]]\n', [r"--channel", r"0 … 2"]),
}


@pytest.mark.parametrize("case", BAD)
def test_bad_colour_designs_exit_2(case, tmp_path):
    head, patterns = BAD[case]
    channel = 3 if case == "channel 3" else 1
    layers = f'[[layer]]\nF0 = 0.1\n\n[[layer]]\nchannel = {channel}\n\n[[layer]]\nchannel = 2\n'
    path = tmp_path / "design.toml"
    path.write_text(head + "\n" + layers)
    proc = gabor_here("render", "--params", path, "--size", "32", "--out", tmp_path / "x.png")
    assert_one_error_line(proc, 2, patterns)
    assert not (tmp_path / "x.png").exists()


def test_a_colour_design_refuses_a_colour_map():
    with pytest.raises(Exception, match="colour design"):
        small_colour_scene(colormap="viridis")


def test_the_windows_noise_panel_draws_a_colour_design_as_render_does(gl, tmp_path):
    from viewer.api import save
    from viewer.pipeline.glbackend import GLBackend
    from viewer.preview.panels import pixels_of
    from viewer.preview.sources import ViewSource, view_key

    scene = small_colour_scene()
    programs = type("Programs", (), {"renderer": gl, "generations": {"previewer": 0}})()
    source = ViewSource("noise", programs)
    whole = render_scene(scene, GLBackend(gl))
    assert np.array_equal(source.draw(source.frame(scene), 8, 24), whole[8:24])
    save(tmp_path / "made.png", whole, scene)
    written = np.rint(read(tmp_path / "made.png")[0] * 255).astype(np.uint8)
    assert np.array_equal(pixels_of(whole, scene), written)  # the panel = the PNG
    other = dataclasses.replace(scene.colour, mean=(0.4, 0.4, 0.4))
    assert view_key(scene, "noise") != view_key(dataclasses.replace(scene, colour=other), "noise")
