"""Colour maps: stops linearly interpolated after the display mapping, in the shader
(shaders/lib/colormap.glsl) and its numpy twin; named perceptually uniform maps; user gradients
from params files; RGB output."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from conftest import gabor_here
from test_cli import assert_ok, assert_one_error_line
from viewer.core.image import colormap
from viewer.api import picture, render_scene
from viewer.pipeline.choose import headless
from viewer.core.image.display import display_value
from viewer.io.images import read
from viewer.core.image.colormap import COLORMAPS
from viewer.core import GaborParams, Scene

NAMED = [name for name in COLORMAPS if name != "grey"]
EDGY = ((0.1, (0.0, 0.0, 0.0)), (0.5, (1.0, 0.0, 0.0)), (0.5, (0.0, 1.0, 0.0)),
        (0.9, (0.2, 0.4, 1.0)))  # stops not at 0 and 1, and a hard edge at 0.5


def decoded(rgb):
    """sRGB-encoded components to linear light (IEC 61966-2-1), written here independently."""
    rgb = np.asarray(rgb, dtype=np.float64)
    return np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)


def encoded(linear):
    """Linear light to sRGB-encoded components: decoded's inverse."""
    linear = np.asarray(linear, dtype=np.float64)
    return np.where(linear <= 0.0031308, 12.92 * linear,
                    1.055 * np.abs(linear) ** (1 / 2.4) - 0.055)


def lightness(rgb: np.ndarray) -> np.ndarray:
    """CIE L* of sRGB colours (D65)."""
    Y = decoded(rgb) @ np.array([0.2126, 0.7152, 0.0722])
    return np.where(Y > (6 / 29) ** 3, 116 * np.cbrt(Y) - 16, Y * (29 / 3) ** 3)


# ---- the interpolation ----

@pytest.mark.parametrize("name", COLORMAPS)
def test_tables_are_well_formed(name):
    values, colors = colormap.stops(name)
    assert 2 <= len(values) <= 32 and values[0] == 0 and values[-1] == 1
    assert np.all(np.diff(values) > 0) and colors.min() >= 0 and colors.max() <= 1


def test_transfer_functions_are_srgbs():
    """The colour-science reference values: sRGB code 0.5 is 0.214041 linear; linear 0.5 is
    code 0.735357 (188/255); 0.04045 and 0.0031308 are the two branches' joints."""
    assert abs(float(colormap.to_linear(0.5)) - 0.2140411) < 1e-6
    assert abs(float(colormap.to_srgb(0.5)) - 0.7353570) < 1e-6
    assert round(float(colormap.to_srgb(0.5)) * 255) == 188
    codes = np.linspace(0.0, 1.0, 1001)
    assert np.allclose(colormap.to_linear(codes), decoded(codes), atol=1e-12)
    assert np.allclose(colormap.to_srgb(colormap.to_linear(codes)), codes, atol=1e-12)
    assert abs(float(colormap.to_linear(0.04045)) - 0.04045 / 12.92) < 1e-12


def test_interpolation_hits_the_stops_and_is_linear_in_light_between():
    """At a stop its colour; midway between two stops the sRGB encoding of their linear
    mean (not the mean of the codes); grey the identity on display values."""
    for name in NAMED:
        values, colors = colormap.stops(name)
        assert np.allclose(colormap.apply(values, name), colors, atol=1e-6)
        middle = 0.5 * (values[1:] + values[:-1])
        assert np.allclose(colormap.apply(middle, name),
                           encoded(0.5 * (decoded(colors[1:]) + decoded(colors[:-1]))), atol=1e-6)
    got = colormap.apply(np.array([0.0, 0.05, 0.3, 0.5, 0.7, 0.95]), EDGY)
    half = encoded(0.5)
    want = [[0, 0, 0], [0, 0, 0], [half, 0, 0], [0, 1, 0],
            encoded([decoded(0.2) / 2, (1 + decoded(0.4)) / 2, 0.5]), [0.2, 0.4, 1]]
    assert np.allclose(got, np.array(want, dtype=np.float32), atol=1e-6)
    assert abs(got[2, 0] - 188 / 255) < 0.5 / 255  # black-red midway: code 188, not 128
    grey = colormap.apply(np.linspace(0, 1, 11), "grey")
    assert np.allclose(grey, np.repeat(np.linspace(0, 1, 11)[:, None], 3, axis=1))


def test_named_maps_match_the_published_ends():
    ends = {"viridis": ("#440154", "#fde725"), "magma": ("#000004", "#fcfdbf"),
            "inferno": ("#000004", "#fcffa4"), "plasma": ("#0d0887", "#f0f921"),
            "cividis": ("#00224e", "#fee838")}
    for name, (first, last) in ends.items():
        assert (colormap.LUTS[name][0][1], colormap.LUTS[name][-1][1]) == (first, last)


@pytest.mark.parametrize("name", NAMED)
def test_named_maps_are_perceptually_ordered(name):
    """Lightness L* rises steadily from end to end (monotone, no flat stretch), the property
    that makes these maps read as ordered values."""
    L = lightness(colormap.apply(np.linspace(0, 1, 256), name).astype(np.float64))
    steps = np.diff(L)
    assert np.all(steps > 0) and L[-1] - L[0] > 60
    assert steps.max() / steps.mean() < 3


# ---- GLSL = numpy ----

@pytest.mark.parametrize("cmap", [*NAMED, EDGY], ids=[*NAMED, "user-edgy"])
def test_shader_pass_matches_numpy(gl, cmap):
    ramp = np.linspace(-0.1, 1.1, 5000, dtype=np.float32).reshape(50, 100)
    stops_values = colormap.stops(cmap)[0].astype(np.float32)
    exact = np.repeat(stops_values, 2).reshape(1, -1)  # on the stops themselves
    noise = display_value(render_scene(Scene(width=120, height=90), "gl", "egl"), Scene())
    for values in (ramp, exact, noise):
        got = headless("egl").colourize(values, cmap)
        assert got.shape == values.shape + (3,)
        assert np.abs(got - colormap.apply(values, cmap)).max() <= 1e-6


def test_wide_images_go_through_in_blocks(gl):
    values = np.random.default_rng(3).random((3, 5000)).astype(np.float32)
    assert np.abs(headless("egl").colourize(values, "magma")
                  - colormap.apply(values, "magma")).max() <= 1e-6


def test_picture_is_the_display_value_through_the_map():
    scene = Scene(params=GaborParams(seed=3), width=40, height=30, colormap="inferno")
    raw = render_scene(scene, "numpy")
    assert np.array_equal(picture(raw, scene, "numpy"),
                          colormap.apply(display_value(raw, scene), "inferno"))
    grey = dataclasses.replace(scene, colormap="grey")
    assert picture(raw, grey, "numpy").shape == (30, 40)


# ---- files ----

@pytest.mark.parametrize("suffix, depth, dtype", [(".png", 8, 255), (".png", 16, 65535),
                                                  (".exr", None, None)])
def test_colour_files_are_rgb_and_reproduce(tmp_path, suffix, depth, dtype):
    first, second = tmp_path / f"a{suffix}", tmp_path / f"b{suffix}"
    args = ("--size", "48x32", "--seed", "5", "--colormap", "viridis",
            *(("--bit-depth", str(depth)) if depth else ()))  # EXR: float32, no bit depth
    assert_ok(gabor_here("render", *args, "--out", first))
    assert_ok(gabor_here("render", "--params-from", first, "--out", second))
    assert first.read_bytes() == second.read_bytes()
    pixels, record = read(first)
    assert pixels.shape == (32, 48, 3) and record["scene"]["colormap"] == "viridis"
    scene = Scene.from_dict(record["scene"])
    want = colormap.apply(display_value(render_scene(scene, "numpy"), scene), "viridis")
    tolerance = 1e-5 if dtype is None else 1.0 / dtype + 1e-6  # quantisation, float32 noise
    assert np.abs(pixels - want).max() <= tolerance


def test_gl_and_numpy_backends_write_the_same_colours(tmp_path):
    outs = [tmp_path / f"{backend}.exr" for backend in ("gl", "numpy")]
    for backend, out in zip(("gl", "numpy"), outs):
        assert_ok(gabor_here("render", "--size", "40", "--colormap", "plasma", "--view", "panels",
                             "--backend", backend, "--out", out))
    gl_pixels, np_pixels = read(outs[0])[0], read(outs[1])[0]
    assert gl_pixels.shape == (80, 80, 3)
    assert np.mean(np.abs(gl_pixels - np_pixels) <= 1e-3) >= 0.999


def test_user_gradient_from_a_params_file(tmp_path):
    design = tmp_path / "g.toml"
    design.write_text('size = 32\ncolormap = [{value = 0.0, color = "#000000"}, '
                      '{value = 1.0, color = [1.0, 0.5, 0.0]}]\n')
    out = tmp_path / "g.exr"
    assert_ok(gabor_here("render", "--params", design, "--out", out))
    pixels, record = read(out)
    assert record["scene"]["colormap"] == [{"value": 0.0, "color": [0.0, 0.0, 0.0]},
                                           {"value": 1.0, "color": [1.0, 0.5, 0.0]}]
    linear = decoded(pixels)  # black to (1, 0.5, 0) in linear light: green ∝ red
    assert np.allclose(linear[..., 1], decoded(0.5) * linear[..., 0], atol=1e-6)
    assert np.all(pixels[..., 2] == 0)


def test_grey_stays_one_channel(tmp_path):
    out = tmp_path / "g.png"
    assert_ok(gabor_here("render", "--size", "16", "--colormap", "grey", "--out", out))
    assert read(out)[0].shape == (16, 16, 1)


@pytest.mark.parametrize("args, text, patterns", [
    (("--colormap", "jet"), None, [r"--colormap", "viridis"]),
    (("--colormap", "viridis", "--raw"), None, [r"--colormap", r"--raw"]),
    ((), 'colormap = [{value = 0.0, color = "#000000"}]', [r"--colormap", r"2 … 32 stops"]),
    ((), 'colormap = [{value = 0.5, color = "#000000"}, {value = 0.2, color = "#ffffff"}]',
     [r"--colormap", "must not decrease"]),
    ((), 'colormap = [{value = 0.0, color = "red"}, {value = 1.0, color = "#ffffff"}]',
     [r"--colormap", r"#rrggbb"]),
    ((), 'colormap = [{value = 0.0, color = [0, 0, 2]}, {value = 1.0, color = "#ffffff"}]',
     [r"--colormap", r"\[0, 1\]"]),
    ((), 'colormap = [{value = 1.5, color = "#000000"}, {value = 2.0, color = "#ffffff"}]',
     [r"--colormap", r"\[0, 1\]"]),
])
def test_bad_colour_maps_exit_2(tmp_path, args, text, patterns):
    out = tmp_path / "x.exr"
    extra = ()
    if text is not None:
        design = tmp_path / "bad.toml"
        design.write_text(text + "\n")
        extra = ("--params", design)
    proc = gabor_here("render", "--size", "8", *extra, *args, "--out", out)
    assert_one_error_line(proc, 2, patterns)
    assert not out.exists()
