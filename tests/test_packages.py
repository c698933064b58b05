"""`gabor snippet --target godot|unity|unreal --out FOLDER`: the packages' files, and their
code run: Unity's and Unreal's HLSL through glslang's HLSL front end (an entry point calling
GaborNoise_float, GaborNoise_half and PhasorNoise_float), SPIR-V → GLSL (spirv-cross), drawn by
moderngl; Godot's include as GLSL drawn the same way; each is `gabor render`'s picture within
1/255. Godot itself runs the package in tests/test_godot.py; Unity and Unreal did not run
here (docs/snippet.md)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import gabor_here
from test_targets import TOOLS, draw, to_spirv, tool
from viewer.api import picture, render_scene
from viewer.core import GaborParams, Scene
from viewer.core.model.presets import PRESETS
from viewer.engines import packages

BAND = GaborParams(**{**PRESETS["report-iso-1"].to_dict(), "mode": "band-limited",
                      "F0_min": 0.08, "F0_max": 0.25, "omega_min": -0.4, "omega_max": 1.1,
                      "seed": 12345})
SCENE = Scene(params=BAND, width=64, height=48, center=(-20.0, 30.0), profile="square",
              duty=0.3)
ANISO = Scene(params=PRESETS["report-aniso-2"], width=64, height=48, center=(37.0, -12.0),
              zoom=1.25, tileable=True)  # --zoom: the view span SizePx, OffsetPx; tileable: the
#                                            periodic grid through PeriodX, PeriodY, CellX, CellY


def arguments(scene: Scene, literal=lambda text: text) -> str:
    """The entry functions' inputs after UV for `scene`, as literals."""
    v = packages.values(scene)
    pairs = [f"{literal('float2')}({', '.join(v[k])})" for k in ("SizePx", "OffsetPx")]
    return ", ".join(pairs + [v[name] for name, _, _ in packages.INPUTS])


def hlsl_entry(scene: Scene, half: bool) -> str:
    """A Direct3D pixel shader: UV 0 … 1 over the target, y up; R GaborNoise's Value (the
    `_half` one where `half`), G PhasorNoise's."""
    suffix = "_half" if half else "_float"
    kind = "half" if half else "float"
    return (f"float4 frag(float4 position : SV_Position) : SV_Target {{\n"
            f"    float2 uv = float2(position.x / {scene.width}.0, "
            f"1.0 - position.y / {scene.height}.0);\n"
            f"    {kind} n, v, w;\n"
            f"    GaborNoise{suffix}(uv, {arguments(scene)}, n, v);\n"
            f"    PhasorNoise{suffix}(uv, {arguments(scene)}, "
            f"{packages.values(scene)['Profile']}, {packages.values(scene)['Duty']}, w);\n"
            f"    return float4(v, w, n, 1.0);\n}}\n")


def glsl_entry(scene: Scene) -> str:
    return ("out vec4 fragColor;\nvoid main() {\n"
            f"    vec2 uv = gl_FragCoord.xy / vec2({scene.width}.0, {scene.height}.0);\n"
            "    float n, v, w;\n"
            f"    GaborNoise_float(uv, {arguments(scene).replace('float2', 'vec2')}, n, v);\n"
            f"    PhasorNoise_float(uv, {arguments(scene).replace('float2', 'vec2')}, "
            f"{packages.values(scene)['Profile']}, {packages.values(scene)['Duty']}, w);\n"
            "    fragColor = vec4(v, w, n, 1.0);\n}\n")


def assert_pictures(gl, got_value: np.ndarray, got_phasor: np.ndarray, scene: Scene):
    for got, signal in ((got_value, "value"), (got_phasor, "phasor")):
        want_scene = Scene(**{**{k: getattr(scene, k) for k in (
            "params", "width", "height", "center", "zoom", "profile", "duty", "tileable")},
            "signal": signal})
        want = picture(render_scene(want_scene, "gl", "egl"), want_scene)
        assert want.std() > 0.05
        error = np.abs(got.astype(np.float64) - want)
        assert np.mean(error <= 1.0 / 255.0) >= 0.999, (signal, error.max())


def draw_channels(gl, fragment: str, scene: Scene, flip: bool) -> tuple:
    red = draw(gl, fragment, scene, {}, flip=flip)
    green = draw(gl, fragment.replace("fragColor = vec4(v, w, n, 1.0)",
                                      "fragColor = vec4(w, v, n, 1.0)"), scene, {}, flip=flip)
    return red, green


@TOOLS
@pytest.mark.parametrize("target, half", [("unity", False), ("unity", True), ("unreal", False)])
def test_hlsl_package_draws_gabor_render(gl, tmp_path, target, half):
    scene = SCENE if target == "unity" else ANISO
    files = packages.generate_package(target, scene)
    library = files["Runtime/GaborNoise.hlsl" if target == "unity" else "Gabor.ush"]
    channels = []
    for order in ("v, w", "w, v"):  # the value in red, then the phasor in red
        entry = hlsl_entry(scene, half).replace("float4(v, w, n, 1.0)", f"float4({order}, n, 1.0)")
        binary = to_spirv(tmp_path, library + entry, "package.hlsl", "-D", "-V", "-S", "frag",
                          "-e", "frag")
        glsl = tool("spirv-cross", str(binary), "--version", "330")
        assert glsl.returncode == 0, glsl.stderr
        channels.append(draw(gl, glsl.stdout, scene, {}, flip=False))
    red, green = channels
    assert_pictures(gl, red, green, scene)


@pytest.mark.parametrize("scene", (SCENE, ANISO), ids=("band-limited", "tileable"))
def test_godot_include_draws_gabor_render(gl, scene):
    files = packages.generate_package("godot", scene)
    fragment = "#version 330 core\n" + files["gabor.gdshaderinc"] + glsl_entry(scene)
    red, green = draw_channels(gl, fragment, scene, flip=True)
    assert_pictures(gl, red, green, scene)


def test_the_packages_hold_what_their_engines_expect():
    godot = packages.generate_package("godot", SCENE)
    assert set(godot) == {"gabor.gdshaderinc", "gabor_noise.gdshader",
                          "visual_shader_node_gabor_noise.gd", "README.md"}
    shader = godot["gabor_noise.gdshader"]
    assert shader.startswith("// Gabor noise for Godot") and "shader_type canvas_item;" in shader
    assert '#include "res://addons/gabor/gabor.gdshaderinc"' in shader
    assert "uniform float F0_min : hint_range(0.0, 0.5) = 0.08;" in shader
    node = godot["visual_shader_node_gabor_noise.gd"]
    assert "extends VisualShaderNodeCustom" in node and "class_name " in node
    unity = packages.generate_package("unity", SCENE)
    meta = json.loads(unity["package.json"])
    assert meta["name"] == "com.gabor-viewer.gabor-noise" and meta["unity"] == "2021.3"
    hlsl = unity["Runtime/GaborNoise.hlsl"]
    for name in ("GaborNoise_float", "GaborNoise_half", "PhasorNoise_float", "PhasorNoise_half"):
        assert hlsl.count(f"void {name}(") == 1, name
    for gone in ("frag_main", "cbuffer", "SV_Target", "SPIRV_Cross_Output"):
        assert gone not in hlsl, gone  # the keeper's entry point and interface are cut
    unreal = packages.generate_package("unreal", ANISO)
    assert unreal["Gabor.ush"].startswith("#pragma once\n")
    assert "GaborNoise_float(UV, SizePx, OffsetPx, K, A, F0" in unreal["README.md"]


def test_cli_writes_each_package_and_refuses_the_blender_node(tmp_path):
    for target in ("godot", "unity", "unreal"):
        out = tmp_path / target
        done = gabor_here("snippet", "--target", target, "--out", out)
        assert done.returncode == 0, done.stderr
        assert sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file()) == \
            sorted(packages.generate_package(target, Scene()))
    tiled = gabor_here("snippet", "--target", "godot", "--tileable", "--size", "64x48",
                       "--out", tmp_path / "godot")
    assert tiled.returncode == 0, tiled.stderr
    assert "uniform int period_x = 3;" in (tmp_path / "godot" / "gabor_noise.gdshader").read_text()
    refused = gabor_here("snippet", "--target", "unity", "--generator", "blender",
                         "--out", tmp_path / "t")
    assert refused.returncode == 2 and refused.stderr.startswith("gabor: error: --target:")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["godot", "unity", "unreal"]
