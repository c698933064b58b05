"""`gabor fit` (docs/spec.md §5, §7) through the command line: a design that `gabor render
--params` draws at the exemplar's size with its contrast and grey levels, the panels and the
RPN baseline, colour exemplars, and bad input (exit 2, one line, nothing written)."""

from __future__ import annotations

import numpy as np
import OpenImageIO as oiio
import pytest

from conftest import gabor_here
from test_cli import assert_one_error_line
from viewer.core import GaborParams, Scene
from viewer.api import render_scene
from viewer.io.images import read
from viewer.io.paramsfile import load_params_file


def write_image(path, pixels: np.ndarray, kind: str = "uint8"):
    pixels = pixels if pixels.ndim == 3 else pixels[:, :, None]
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], kind))
    out.write_image(pixels)
    out.close()


@pytest.fixture(scope="module")
def exemplar(tmp_path_factory):
    """A 192×160 anisotropic noise as an 8-bit PNG, grey 0.4, contrast 0.1."""
    p = GaborParams(a=0.06, F0=0.1, omega0=0.5, impulses=32, seed=9)
    raw = render_scene(Scene(params=p, width=192, height=160), "gl", "egl")
    pixels = np.clip(0.4 + 0.1 * raw / p.sigma, 0, 1)
    path = tmp_path_factory.mktemp("fit") / "exemplar.png"
    write_image(path, (pixels * 255 + 0.5).astype(np.uint8))
    return path


@pytest.fixture(scope="module")
def fitted(exemplar, tmp_path_factory):
    """`gabor fit` of the exemplar with its panels and the RPN baseline, run once: (the
    completed command, its folder holding design.toml, panels.png and design-rpn.png)."""
    folder = tmp_path_factory.mktemp("fitted")
    proc = gabor_here("fit", exemplar, "--out", folder / "design.toml", "--view", "panels",
                      "--panels-out", folder / "panels.png", "--baseline", "rpn")
    return proc, folder


@pytest.mark.slow
def test_fit_writes_a_design_that_renders_like_the_exemplar(exemplar, fitted, tmp_path):
    proc, folder = fitted
    design, panels = folder / "design.toml", folder / "panels.png"
    assert proc.returncode == 0, proc.stderr
    assert "1 layer: one anisotropic noise" in proc.stdout
    assert (folder / "design-rpn.png").is_file()
    values = load_params_file(str(design))
    assert values["size"] == "192x160" and [t["mode"] for t in values["layer"]] == ["anisotropic"]
    layer = values["layer"][0]  # the exemplar's own noise, from 8 bits at 192×160
    assert layer["F0"] == pytest.approx(0.1, rel=0.03) and layer["a"] == pytest.approx(0.06, rel=0.15)
    assert abs(layer["omega0"] - 0.5) <= np.radians(2)
    pixels, _ = read(exemplar)
    mean, std = pixels.mean(), pixels.std()
    assert values["display"]["mean"] == pytest.approx(mean, rel=1e-6)
    assert values["display"]["contrast"] == pytest.approx(std, rel=1e-6)
    raw = tmp_path / "raw.exr"
    assert gabor_here("render", "--params", design, "--raw", "--seed", "77", "--out", raw,
                      "--quiet").returncode == 0
    synthesis, _ = read(raw)
    assert synthesis.shape[:2] == (160, 192)
    assert synthesis.std() == pytest.approx(std, rel=0.15)  # a small exemplar: few kernels
    png = tmp_path / "grey.png"
    assert gabor_here("render", "--params", design, "--out", png, "--quiet").returncode == 0
    grey, _ = read(png)
    assert grey.mean() == pytest.approx(mean, abs=0.02)  # the display key: the grey levels
    shown, _ = read(panels)
    assert shown.shape == (320, 384, 3)


def test_colour_luminance_gets_a_quantile_colour_map(exemplar, tmp_path):
    pixels, _ = read(exemplar)
    grey = pixels[:, :, 0]
    rgb = np.stack([grey, grey ** 2, 1 - grey], axis=2)  # blue in the dark, red in the light
    path, design = tmp_path / "colour.png", tmp_path / "colour.toml"
    write_image(path, (rgb * 255 + 0.5).astype(np.uint8))
    assert gabor_here("fit", path, "--out", design, "--colour", "luminance",
                      "--quiet").returncode == 0
    stops = load_params_file(str(design))["colormap"]
    assert len(stops) == 32
    values = [s["value"] for s in stops]
    assert values == sorted(values)
    assert stops[0]["color"][2] > stops[-1]["color"][2] and stops[-1]["color"][0] > 0.5
    out = tmp_path / "colour-render.png"
    assert gabor_here("render", "--params", design, "--out", out, "--quiet").returncode == 0
    made, _ = read(out)
    assert made.shape[2] == 3
    assert made.mean(axis=(0, 1)) == pytest.approx(rgb.mean(axis=(0, 1)), abs=0.04)
    panels = tmp_path / "panels.png"
    proc = gabor_here("fit", path, "--out", tmp_path / "again.toml", "--view", "panels",
                      "--panels-out", panels, "--backend", "numpy", "--colour", "luminance")
    assert "D " in proc.stdout and "per band" in proc.stdout  # issue 27: D beside the bands
    shown, _ = read(panels)
    h, w = rgb.shape[:2]
    top = shown[h // 3: h, : w]  # below the caption: the exemplar in its colours
    assert np.abs(top - rgb[h // 3:]).max() < 1 / 255 + 1e-6
    synthesis = shown[h // 3: h, w:]
    assert np.ptp(synthesis, axis=2).mean() > 0.1  # the synthesis through the colour map
    for row, col in ((0, 0), (0, w), (h, 0), (h, w)):  # a caption on every panel: white text
        assert shown[row: row + 14, col: col + 60].max() > 0.9
        assert np.median(shown[row + 2: row + 14, col + 2: col + 60]) < 0.4  # its dark band


def test_the_texton_has_the_designs_spectrum_and_the_exemplars_grey_levels(exemplar, tmp_path):
    """--texton-out: the periodogram of the texton is contrast² · S/mean(S), S the design's
    closed-form spectrum (two spectrum-table layers here), computed on the DFT grid (y up)."""
    from viewer.core.l09.spectrum import expected_spectrum
    from viewer.io.paramsfile import resolve

    design, texton = tmp_path / "design.toml", tmp_path / "texton.exr"
    proc = gabor_here("fit", exemplar, "--out", design, "--bandwidths", "0.03,0.12",
                      "--texton-out", texton, "--seed", "4", "--quiet")
    assert proc.returncode == 0, proc.stderr
    values, stored = read(texton)
    assert stored is None and values.shape == (160, 192, 1)
    t = values[:, :, 0].astype(np.float64)
    pixels, _ = read(exemplar)
    assert t.mean() == pytest.approx(pixels.mean(), abs=1e-6)
    assert t.std() == pytest.approx(pixels.std(), rel=1e-5)
    scene, _ = resolve({}, params_file=str(design))
    fy, fx = -np.fft.fftfreq(160)[:, None], np.fft.fftfreq(192)[None, :]
    S = sum(w * w * expected_spectrum(p, fx, fy) for w, p in scene.noises)
    S[0, 0] = 0.0
    made = np.abs(np.fft.fft2(t - t.mean())) ** 2 / t.size
    shown = S > 1e-6 * S.max()
    assert np.allclose(made[shown], pixels.var() * S[shown] / S.mean(), rtol=2e-3)
    spec = oiio.ImageInput.open(str(texton)).spec()
    assert "random-phase texton" in spec.get_string_attribute("gabor:texton")


@pytest.mark.parametrize("case", ["text", "small", "constant", "nan", "missing"])
def test_bad_exemplars_exit_2_and_write_nothing(case, tmp_path):
    path = tmp_path / ("in.exr" if case == "nan" else "in.png")
    if case == "text":
        path.write_text("not an image")
    elif case == "small":
        write_image(path, np.full((31, 40), 100, np.uint8) + np.eye(31, 40, dtype=np.uint8))
    elif case == "constant":
        write_image(path, np.full((64, 64), 100, np.uint8))
    elif case == "nan":
        values = np.random.default_rng(0).random((64, 64)).astype(np.float32)
        values[5, 7] = np.nan
        write_image(path, values, "float")
    out = tmp_path / "design.toml"
    proc = gabor_here("fit", path, "--out", out, "--view", "panels", "--panels-out",
                      tmp_path / "p.png", "--baseline", "rpn")
    why = {"text": "cannot read", "small": "at least 32×32", "constant": "constant",
           "nan": "NaN or inf", "missing": "no such file"}[case]
    assert_one_error_line(proc, 2, ["--exemplar", why])
    assert sorted(p.name for p in tmp_path.iterdir()) == (["in.exr"] if case == "nan" else
                                                          [] if case == "missing" else ["in.png"])


@pytest.mark.parametrize("flags, pattern", [
    (["--max-atoms", "0"], "--max-atoms: expected an integer 1 … 128"),
    (["--max-atoms", "129"], "--max-atoms"), (["--bandwidths", "0.0001"], "--bandwidths"),
    (["--bandwidths", "x"], "--bandwidths"), (["--view", "panels"], "--panels-out"),
    (["--panels-out", "p.jpg", "--view", "panels"], "--panels-out: expected a .png"),
    (["--panels-out", "p.png"], "--panels-out: applies with --view panels only"),
    (["--texton-out", "t.png"], "--texton-out: expected a .exr"),
    (["--baseline-out", "b.png"], "--baseline-out: applies with --baseline rpn only"),
    (["--seed", "3"], "--seed: applies with --view panels, --baseline rpn or --texton-out only"),
    (["--backend", "numpy", "--baseline", "rpn"], "--backend: applies with --view panels only"),
    (["--gl", "egl"], "--gl: applies with --view panels only"),
])
def test_bad_flags_exit_2_and_write_nothing(exemplar, tmp_path, flags, pattern):
    proc = gabor_here("fit", exemplar, "--out", tmp_path / "d.toml", *flags)
    assert_one_error_line(proc, 2, [pattern])
    assert list(tmp_path.iterdir()) == []


def test_out_must_be_toml(exemplar, tmp_path):
    assert_one_error_line(gabor_here("fit", exemplar, "--out", tmp_path / "d.json"), 2,
                          ["--out: expected a .toml"])


def test_preview_panels_sum_a_designs_layers(gl, exemplar, tmp_path):
    """The window's panels draw a fitted (layered) design as gabor render does."""
    from viewer.io.paramsfile import resolve
    from viewer.preview.sources import ViewSource

    design = tmp_path / "layers.toml"
    assert gabor_here("fit", exemplar, "--out", design, "--bandwidths", "0.03,0.06").returncode == 0
    scene, _ = resolve({}, params_file=str(design))
    assert len(scene.layers) == 2 and scene.layers[0].params.mode == "spectrum-table"
    programs = type("Programs", (), {"renderer": gl, "generations": {"previewer": 0}})()
    for view in ("noise", "noise-spectrum"):
        source = ViewSource(view, programs)
        framed = source.frame(scene)
        rows = source.draw(framed, 10, 30)
        assert np.array_equal(rows, render_scene(framed, gl_backend(gl))[10:30])


def gl_backend(gl):
    from viewer.pipeline.glbackend import GLBackend

    return GLBackend(gl)
