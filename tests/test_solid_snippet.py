"""`gabor snippet --dim 3` (docs/spec.md §12): every target holds gaborNoise3, and the programs
that run here draw `gabor render --dim 3`'s slice by value."""

from __future__ import annotations

import pytest

from viewer.core import GaborParams, Scene
from viewer.engines.solid import generate3, solid_source

from conftest import gabor_here
from test_targets import TOOLS, assert_agrees, draw, sigma_errors, to_spirv, tool, view_block

SCENES = {
    "aniso": Scene(params=GaborParams(K=4.0, F0=0.2, seed=9), width=96, height=64,
                   center=(-2.5e8, 4.5e7), dim=3, z=-321.25, direction=(0.3, -1.0, 0.6)),
    "band": Scene(params=GaborParams(mode="band-limited", F0_min=0.08, F0_max=0.2,
                                     omega_min=-0.4, omega_max=1.1, seed=77),
                  width=80, height=72, center=(1234.5, -777.0), dim=3, z=55.5,
                  elevation_min=-0.2, elevation_max=0.8, zoom=0.5),
}


def gl_uniforms(scene: Scene) -> dict:
    anchor = scene.anchor()
    return {"viewResolution": scene.size, "viewCenterCell": anchor.cell,
            "viewCenterFrac": anchor.frac}


@pytest.mark.parametrize("name", sorted(SCENES))
def test_glsl330_program_draws_the_slice(gl, name):
    scene = SCENES[name]
    text = generate3("glsl330", scene.solid, scene.z, scene.zoom)
    assert text.count("#version") == 1 and 'include "gabor.glsl"' not in text
    assert_agrees(sigma_errors(draw(gl, text, scene, gl_uniforms(scene)), scene, gl))


def test_shadertoy_tab_draws_the_slice_near_the_origin(gl):
    from viewer.engines import glsl as snippet

    scene = Scene(params=GaborParams(mode="isotropic", F0=0.15, seed=5), width=64, height=48,
                  dim=3, z=7.0, zoom=3.0)
    text = snippet.shadertoy_harness(generate3("shadertoy", scene.solid, scene.z, scene.zoom))
    got = draw(gl, text, scene, {"iResolution": (*scene.size, 1.0)})
    assert_agrees(sigma_errors(got, scene, gl))


@TOOLS
@pytest.mark.parametrize("name", sorted(SCENES))
def test_vulkan_spirv_draws_the_slice(gl, tmp_path, name):
    """vulkan → SPIR-V (validated) → GLSL 330 by spirv-cross, drawn in GL."""
    scene = SCENES[name]
    binary = to_spirv(tmp_path, generate3("vulkan", scene.solid, scene.z, scene.zoom),
                       "solid.frag", "-V")
    glsl = tool("spirv-cross", str(binary), "--version", "330")
    assert glsl.returncode == 0, glsl.stderr
    got = draw(gl, glsl.stdout, scene, {}, block=view_block(scene), flip=False)
    assert_agrees(sigma_errors(got, scene, gl))


@TOOLS
def test_hlsl_and_msl_hold_the_solid_functions(tmp_path):
    scene = SCENES["band"]
    hlsl = generate3("hlsl", scene.solid, scene.z)
    assert "float gaborNoise3(float3 q, int3 cell, Gabor3Params g)" in hlsl
    to_spirv(tmp_path, hlsl, "solid.hlsl", "-D", "-V", "-S", "frag", "-e", "main")
    msl = generate3("msl", scene.solid, scene.z)
    assert "gabor3Seed" in msl and "[[function_constant(20)]]" in msl


def test_gles300_compiles_and_holds_both_sources():
    text = generate3("gles300", SCENES["aniso"].solid, 0.0)
    assert solid_source() in text
    result = tool("glslangValidator", "--stdin", "-S", "frag", stdin=text)
    assert result.returncode == 0, result.stdout


def test_command_writes_the_solid_program(tmp_path):
    out = tmp_path / "solid.frag"
    done = gabor_here("snippet", "--target", "glsl330", "--dim", "3", "--z", "12",
                      "--direction", "0,0,1", "--out", out)
    assert done.returncode == 0, done.stderr
    text = out.read_text()
    assert "#define GABOR_SLICE_Z 12.0" in text and "#define GABOR_DIRECTION_Z 1.0" in text
    bad = gabor_here("snippet", "--target", "glsl330", "--dim", "3", "--direction", "0,0,0")
    assert bad.returncode == 2 and bad.stderr.startswith("gabor: error: --direction:")
