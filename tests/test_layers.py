"""Layered designs (the 2009 paper's §3.3): the image is the weighted sum of independent
noises; its σ² and power spectrum are Σ weight² of the layers'. Params files hold the layers
as [[layer]] tables; images keep them in their metadata."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from conftest import REPO, gabor_here, level_ratios
from test_cli import assert_ok, assert_one_error_line
from viewer.core.l09 import spectrum
from viewer.api import render_scene
from viewer.core.model.checks import ParamError
from viewer.io.paramsfile import LAYER_SEED_STEP, resolve
from viewer.core.image.display import display_value
from viewer.io.images import read
from viewer.core import GaborParams, Layer, Scene

LOW = GaborParams(mode="isotropic", K=1.0, a=0.03, F0=0.04, impulses=16)
HIGH = GaborParams(K=0.7, a=0.05, F0=0.18, omega0=2.0, impulses=16)
BAND = GaborParams(mode="band-limited", a=0.06, F0_min=0.1, F0_max=0.2, omega_min=0.0,
                   omega_max=0.8, impulses=16)
SEEDS = [3001 * k + 1 for k in range(8)]


def design(seed: int = 0, **frame) -> Scene:
    seeds = [(seed + k * LAYER_SEED_STEP) % 2**32 for k in range(3)]  # as the CLI's defaults
    layers = (Layer(dataclasses.replace(LOW, seed=seeds[0]), 1.0),
              Layer(dataclasses.replace(HIGH, seed=seeds[1]), 0.6),
              Layer(dataclasses.replace(BAND, seed=seeds[2]), 0.8))
    return Scene(layers=layers, **{"width": 256, "height": 256, **frame})


def test_the_image_is_the_weighted_sum_of_its_layers():
    scene = design(seed=5, width=64, height=48, center=(1e7, 2.0))
    layered = render_scene(scene, "gl", "egl")
    alone = [w * render_scene(dataclasses.replace(scene, params=p, layers=()), "gl", "egl")
             .astype(np.float64) for w, p in scene.noises]
    assert np.abs(layered - np.sum(alone, axis=0)).max() <= 1e-6 * scene.sigma
    assert scene.params == scene.layers[0].params


def test_sigma_and_display_use_the_summed_variance(gl):
    scene = design()
    by_hand = np.sqrt(LOW.variance + 0.36 * HIGH.variance + 0.64 * BAND.variance)
    assert scene.sigma == pytest.approx(by_hand, rel=1e-12)
    raw = np.array([[0.0, 3 * by_hand, -6 * by_hand]], dtype=np.float32)
    assert display_value(raw, dataclasses.replace(scene, width=3, height=1)).tolist() == \
        [[0.5, 1.0, 0.0]]
    ratios = [render_scene(design(seed=s), "gl", "egl").astype(np.float64).var()
              / scene.sigma**2 for s in SEEDS]
    assert abs(np.mean(ratios) - 1) < 0.05


@pytest.mark.slow
@pytest.mark.parametrize("view", ["periodogram", "noise-spectrum"])
def test_spectral_views_show_the_summed_spectrum(view):
    """Pooled over 8 seeds: measured / Σ weight² Sᵢ over the region above 10 % of the peak in
    0.9 … 1.1, in total and in four level groups (the periodogram against Σ weight² of the
    layers' expected periodograms). The spectral sums run over 5×5 cells: over 3×3, the
    weights' and counts' noise alone is ~4 % for 8 seeds."""
    frame = {"view": view, "spectrum_window": 2}
    scene = design(**frame)
    measured = np.mean([render_scene(design(seed=s, **frame), "gl", "egl") for s in SEEDS], axis=0)
    closed = spectrum.expected_on_grid(scene)
    single = [w * w * spectrum.expected_spectrum(p, *np.meshgrid(*scene.frequencies()))
              for w, p in scene.noises]
    assert np.allclose(closed, np.sum(single, axis=0))
    levels = spectrum.expected_periodogram(scene) if view == "periodogram" else closed
    total, groups = level_ratios(measured, levels, closed)
    assert 0.9 <= total <= 1.1 and all(0.9 <= ratio <= 1.1 for ratio in groups)


@pytest.mark.parametrize("view", ["noise", "kernel", "kernel-spectrum", "noise-spectrum"])
def test_glsl_matches_numpy(view):
    scene = design(seed=9, width=64, height=64, view=view, center=(-5e8, 1e3), fmax=0.3)
    got, want = render_scene(scene, "gl", "egl"), render_scene(scene, "numpy")
    scale = scene.sigma if view == "noise" else np.abs(want).max()
    assert np.mean(np.abs(got.astype(np.float64) - want) <= 1e-3 * scale) >= 0.999


def test_layers_tile_too():
    scene = dataclasses.replace(design(seed=4, width=128, height=96), tileable=True)
    image = render_scene(scene, "gl", "egl")
    moved = render_scene(dataclasses.replace(scene, center=(128.0, -96.0)), "gl", "egl")
    assert np.abs(moved - image).max() <= 2e-5 * scene.sigma


# ---- params files and metadata ----

LAYERS_TOML = """
size = "48x40"
impulses = 8
a = 0.04

[[layer]]
mode = "isotropic"
F0 = 0.05
seed = 11

[[layer]]
F0 = 0.2
K = 0.5
weight = 0.25

[[layer]]
mode = "band-limited"
F0_min = 0.1
F0_max = 0.3
weight = 0.5
"""


def layers_of(path) -> list[dict]:
    return read(path)[1]["scene"]["layers"]


def test_params_file_layers_inherit_the_top_level_and_round_trip(tmp_path):
    design_file = tmp_path / "design.toml"
    design_file.write_text(LAYERS_TOML)
    first, second = tmp_path / "a.png", tmp_path / "b.png"
    assert_ok(gabor_here("render", "--params", design_file, "--out", first))
    layers = layers_of(first)
    assert [layer["mode"] for layer in layers] == ["isotropic", "anisotropic", "band-limited"]
    assert all(layer["impulses"] == 8 and layer["a"] == 0.04 for layer in layers)
    assert [layer["weight"] for layer in layers] == [1.0, 0.25, 0.5]
    assert [layer["seed"] for layer in layers] == [11, LAYER_SEED_STEP, 2 * LAYER_SEED_STEP % 2**32]
    assert "F0_min" in layers[2] and "F0_min" not in layers[0]
    assert_ok(gabor_here("render", "--params-from", first, "--out", second))
    assert first.read_bytes() == second.read_bytes()


def test_flags_apply_to_every_layer_and_seed_keeps_them_independent(tmp_path):
    design_file = tmp_path / "design.toml"
    design_file.write_text(LAYERS_TOML)
    out = tmp_path / "c.png"
    assert_ok(gabor_here("render", "--params", design_file, "--impulses", "4", "--seed", "100",
                         "--out", out))
    layers = layers_of(out)
    assert [layer["impulses"] for layer in layers] == [4.0] * 3
    assert [layer["seed"] for layer in layers] == [(100 + k * LAYER_SEED_STEP) % 2**32
                                                   for k in range(3)]


def test_layered_image_is_the_api_render(tmp_path):
    design_file = tmp_path / "design.json"
    design_file.write_text(json.dumps({"size": [40, 30], "layer": [
        {"seed": 1, "impulses": 6}, {"seed": 2, "impulses": 6, "mode": "isotropic", "weight": 2}]}))
    out = tmp_path / "d.exr"
    assert_ok(gabor_here("render", "--params", design_file, "--raw", "--backend", "numpy",
                         "--out", out))
    pixels, record = read(out)
    scene = Scene.from_dict(record["scene"])
    assert [layer.weight for layer in scene.layers] == [1.0, 2.0]
    assert np.array_equal(pixels[..., 0], render_scene(scene, "numpy"))


@pytest.mark.parametrize("name", ["layers-granite.toml", "layers-woven.toml"])
def test_example_designs_render(tmp_path, name):
    out = tmp_path / "x.png"
    assert_ok(gabor_here("render", "--params", REPO / "examples" / name, "--size", "64",
                         "--out", out))
    pixels, record = read(out)
    assert len(record["scene"]["layers"]) >= 2 and pixels.shape == (64, 64, 3)


@pytest.mark.parametrize("text, patterns", [
    ('[[layer]]\nK = 1\nweight = 0\n', [r"--weight", r"> 0|\(0, ", r"layer 1"]),
    ('[[layer]]\nK = 1\n[[layer]]\nbogus = 2\n', [r"--params", r"'bogus'", r"layer 2"]),
    ('[[layer]]\na = 5\n', [r"--a", r"\[0\.001, 1\]", r"layer 1"]),
    ('layer = 3\n', [r"--params", r"\[\[layer\]\]"]),
    ("".join("[[layer]]\nK = 1\n" for _ in range(17)), [r"--params", r"1 … 16"]),
])
def test_bad_layers_exit_2(tmp_path, text, patterns):
    design_file, out = tmp_path / "bad.toml", tmp_path / "x.png"
    design_file.write_text(text)
    proc = gabor_here("render", "--params", design_file, "--size", "8", "--out", out)
    assert_one_error_line(proc, 2, patterns)
    assert not out.exists()


def test_params_file_keys_are_the_flag_names_either_way(tmp_path):
    dashed, underscored = tmp_path / "dashed.toml", tmp_path / "underscored.toml"
    dashed.write_text('mode = "band-limited"\nF0-min = 0.02\nF0-max = 0.3\n'
                      'spectrum-window = 2\n[[layer]]\nomega-max = 1.0\n')
    underscored.write_text('mode = "band-limited"\nF0_min = 0.02\nF0_max = 0.3\n'
                           'spectrum_window = 2\n[[layer]]\nomega_max = 1.0\n')
    scenes = [resolve({}, params_file=str(path))[0] for path in (dashed, underscored)]
    assert scenes[0] == scenes[1]
    assert scenes[0].layers[0].params.F0_min == 0.02 and scenes[0].spectrum_window == 2
    assert scenes[0].layers[0].params.omega_max == 1.0


@pytest.mark.parametrize("text, suggestion", [
    ("F0-mni = 0.02\n", "'F0_min'"), ("sise = 64\n", "'size'"), ("colourmap = 'magma'\n", "'colormap'"),
    ("[[layer]]\nwieght = 2\n", "'weight'")])
def test_unknown_params_file_keys_suggest_the_closest(tmp_path, text, suggestion):
    path = tmp_path / "typo.toml"
    path.write_text(text)
    result = gabor_here("render", "--params", path, "--out", tmp_path / "x.png")
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert result.stderr.startswith("gabor: error: --params: unknown key")
    assert f"did you mean {suggestion}?" in result.stderr
    assert not (tmp_path / "x.png").exists()


def test_a_key_given_twice_is_refused(tmp_path):
    path = tmp_path / "twice.toml"
    path.write_text("F0-min = 0.02\nF0_min = 0.03\n")
    with pytest.raises(ParamError, match="twice"):
        resolve({}, params_file=str(path))
