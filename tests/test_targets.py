"""`gabor snippet`: every target is accepted by the tools engines use, and the programs that can
run here (glsl330 standalone, shadertoy, vulkan and HLSL through SPIR-V) draw the noise of
`gabor render` by value."""

from __future__ import annotations

import dataclasses
import re
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, coarse, gabor_here, run_gabor
from viewer.engines import glsl as snippet
from viewer.core.image.display import display_value
from viewer.core.model.presets import PRESETS
from viewer.core import GaborParams, Scene
from viewer.gl.quad import Target
from viewer.gl.shaders import shader_file

TOOLS = pytest.mark.skipif(
    shutil.which("glslangValidator") is None or shutil.which("spirv-cross") is None
    or shutil.which("spirv-val") is None,
    reason="shader tools missing (apt-get install glslang-tools spirv-cross)")
ISO = GaborParams(**{**PRESETS["report-iso-1"].to_dict(), "seed": 2024})
FAR = Scene(params=PRESETS["report-aniso-2"], width=96, height=64, center=(1e9, -1e9))
BAND = GaborParams(**{**ISO.to_dict(), "mode": "band-limited", "F0_min": 0.08, "F0_max": 0.25,
                      "omega_min": -0.4, "omega_max": 1.1})
TABLE = GaborParams(mode="spectrum-table", a=0.04, impulses=32, seed=5, atoms=(
    (0.1, 0.0, 1.0), (0.0, 0.08, 2.0), (-0.06, 0.05, 0.5), (0.03, -0.12, 1.5), (0.2, 0.1, 0.25)))
DESIGNS = {  # band-limited, tileable, both: far from the origin, periodic across the edges;
    # --zoom (GABOR_ZOOM) 4 and 1/2
    "band-limited": Scene(params=BAND, width=96, height=64, center=(-3.5e9, 2.25e8)),
    "tileable": Scene(params=ISO, width=96, height=64, center=(1234.5, -777.0), tileable=True),
    "both-zoom1/2": Scene(params=BAND, width=80, height=72, center=(5e8, 3e8), tileable=True,
                          zoom=0.5),
    "zoom4-anisotropic": Scene(params=PRESETS["report-aniso-2"], width=64, height=48,
                               center=(1e9, -1e9), zoom=4.0),
    "smooth": Scene(params=GaborParams(**{**ISO.to_dict(), "impulses": 2.0,
                                         "kernel_window": "smooth"}), width=96, height=64),
    # the spectrum table (its rows a const array before the library), far; tileable at zoom 1/2
    "spectrum-table-far": Scene(params=TABLE, width=64, height=48, center=(1e9, -1e9)),
    "spectrum-table-tileable-zoom1/2": Scene(params=TABLE, width=64, height=48,
                                             center=(77.0, 3.0), tileable=True, zoom=0.5),
}
TIMEOUT = 60


def tool(*command, stdin: str | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(command, input=stdin, capture_output=True, text=True, timeout=TIMEOUT)


def to_spirv(tmp_path: Path, source: str, name: str, *flags) -> Path:
    """`source` compiled to SPIR-V by glslangValidator (flags pick the language), validated."""
    path, binary = tmp_path / name, tmp_path / f"{name}.spv"
    path.write_text(source)
    compiled = tool("glslangValidator", *flags, str(path), "-o", str(binary))
    assert compiled.returncode == 0, compiled.stdout
    checked = tool("spirv-val", str(binary))
    assert checked.returncode == 0, checked.stdout + checked.stderr
    return binary


def draw(gl, fragment: str, scene: Scene, uniforms: dict, block: bytes | None = None,
         flip: bool = True) -> np.ndarray:
    """The red channel of `fragment` drawn over scene.size in RGBA32F, row 0 = top.

    `flip`: the program's y goes up with GL's gl_FragCoord (False for programs written for a
    top-left origin, whose first row is already the top of the image).
    """
    vertex = Path(shader_file("fullscreen.vert")).read_text()
    if fragment.startswith("#version 300 es"):
        vertex = vertex.replace("#version 330 core", "#version 300 es")
    ctx = gl.ctx
    program = ctx.program(vertex_shader=vertex, fragment_shader=fragment)
    for name, value in uniforms.items():
        program[name] = value
    buffer = ctx.buffer(block) if block else None
    if buffer:
        buffer.bind_to_uniform_block(0)
    target = Target(ctx, scene.size)
    vao = ctx.vertex_array(program, [])
    try:
        target.framebuffer.use()
        vao.render(vertices=3)
        rgba = np.frombuffer(target.read((0, 0, *scene.size)), np.float32)
    finally:
        target.release()
        for thing in (vao, program, buffer):
            if thing:
                thing.release()
    red = rgba.reshape(scene.height, scene.width, 4)[..., 0]
    return red[::-1] if flip else red


def sigma_errors(got: np.ndarray, scene: Scene, gl) -> np.ndarray:
    """|ΔN| / σ between display values `got` and `gabor render`'s (v = 0.5 + N/(6σ))."""
    want = display_value(gl.render(scene), scene)
    assert np.std(want) > 0.05  # a real noise image
    return 6.0 * np.abs(got.astype(np.float64) - want)


def assert_agrees(errors: np.ndarray):
    """docs/spec.md §2's tolerance: ≤ 1e-3·σ on ≥ 99.9 % of pixels."""
    assert np.mean(errors <= 1e-3) >= 0.999, (errors.max(), np.mean(errors <= 1e-3))


def view_block(scene: Scene) -> bytes:
    """The vulkan target's GaborView block, std140: resolution, centerFrac, centerCell."""
    anchor = scene.anchor()
    return struct.pack("<2f2f2i8x", *scene.size, *anchor.frac, *anchor.cell)


# ---- text: generated from the one snippet file ----

@pytest.mark.parametrize("target", ["glsl330", "gles300", "vulkan", "shadertoy"])
def test_glsl_targets_hold_the_snippet_verbatim(target):
    text = snippet.generate(target)
    assert snippet.snippet_source().rstrip("\n") in text
    assert text.count("#version") == (0 if target == "shadertoy" else 1)
    assert text.startswith("#version") or target == "shadertoy"
    assert "void main()" in text or "void mainImage(" in text


def test_parameters_follow_the_given_values():
    text = snippet.generate("shadertoy", ISO)
    for line in ("#define GABOR_K 4.0", "#define GABOR_A 0.05", "#define GABOR_F0 0.2",
                 "#define GABOR_OMEGA0 0.8", "#define GABOR_IMPULSES 64.0",
                 "#define GABOR_NOISE_MODE GABOR_ISOTROPIC", "#define GABOR_SEED 2024u"):
        assert line in text
    assert f"radius {ISO.radius:.6g} px, sigma {ISO.sigma:.6g}" in text
    vulkan = snippet.generate("vulkan", ISO)
    assert "layout(constant_id = 6) const uint GABOR_SEED = 2024u;" in vulkan


def test_spectrum_table_is_an_option_before_the_library():
    text = snippet.generate("glsl330", TABLE)
    head, library = text.split(snippet.snippet_source().rstrip("\n"))
    assert "#ifndef GABOR_TABLE_SIZE\n#define GABOR_TABLE_SIZE 128\n" in head
    assert "vec4(0.03, -0.12, 0.95238096, 0.0),\n    vec4(0.2, 0.1, 2.0, 0.0)," in head
    assert "const vec4 gaborTable" not in snippet.generate("glsl330", ISO)


def test_unknown_target_is_a_param_error():
    with pytest.raises(snippet.ParamError, match="--target: must be one of glsl330"):
        snippet.generate("glsl100")
    with pytest.raises(snippet.ParamError, match="--target: wgsl is generated by "):
        snippet.generate("wgsl")  # its own port (viewer.engines.wgsl)


# ---- the tools engines use accept every target ----

@TOOLS
@pytest.mark.parametrize("target", ["glsl330", "gles300"])
def test_glslang_accepts_gl_targets(target):
    result = tool("glslangValidator", "--stdin", "-S", "frag", stdin=snippet.generate(target))
    assert result.returncode == 0, result.stdout


@TOOLS
def test_glslang_accepts_shadertoy_in_its_prelude():
    wrapped = snippet.shadertoy_harness(snippet.generate("shadertoy"))
    result = tool("glslangValidator", "--stdin", "-S", "frag", stdin=wrapped)
    assert result.returncode == 0, result.stdout
    # and the check is real: the tab alone, without Shadertoy's uniforms, is rejected
    alone = tool("glslangValidator", "--stdin", "-S", "frag",
                 stdin="#version 300 es\nprecision highp float;\nprecision highp int;\n"
                       + snippet.generate("shadertoy"))
    assert alone.returncode != 0 and "iResolution" in alone.stdout


@TOOLS
def test_vulkan_target_compiles_to_valid_spirv(tmp_path):
    binary = to_spirv(tmp_path, snippet.generate("vulkan"), "gabor.frag", "-V")
    assert binary.read_bytes()[:4] == struct.pack("<I", 0x07230203)  # SPIR-V magic


@TOOLS
def test_hlsl_is_produced_and_reparses(tmp_path):
    text = snippet.generate("hlsl")
    assert "cbuffer GaborView" in text and "SV_Target0" in text and "SV_Position" in text
    for signature in ("float gaborNoise(float2 q, int2 cell, GaborParams g)",
                      "GaborParams gaborParams(float K, float a, float F0, float omega0, "
                      "float impulses, int mode, uint offset)",
                      "float gaborKernelCell(float2 d, float d2, float2 direction, float phase, "
                      "GaborParams g)",
                      "float gaborRadius(float a)", "float gaborVariance(GaborParams g)"):
        assert signature in text  # the API of docs/snippet.md, as Unity sees it
    assert "#define SPIRV_CROSS_CONSTANT_ID_0 1.0f" in text  # K, overridable
    # glslang's HLSL front end re-parses it to SPIR-V that spirv-val accepts
    to_spirv(tmp_path, text, "gabor.hlsl", "-D", "-V", "-S", "frag", "-e", "main")


@TOOLS
def test_msl_is_produced():
    text = snippet.generate("msl")
    assert "#include <metal_stdlib>" in text
    assert "fragment main0_out main0(constant GaborView& view [[buffer(0)]]" in text
    assert "[[position]]" in text and "[[function_constant(6)]]" in text
    assert "float gaborNoise(thread const float2& q, thread const int2& cell" in text


@TOOLS
@pytest.mark.parametrize("target", ["glsl330", "gles300", "shadertoy", "vulkan"])
def test_extreme_parameters_make_valid_literals(tmp_path, target):
    """Exponents, negative angles and the largest seed still give literals glslang accepts."""
    params = GaborParams(K=1e-05, a=0.001, F0=1.0, omega0=-2.5e-7, impulses=1024,
                         mode="isotropic", seed=2**32 - 1)
    text = snippet.generate(target, params)
    assert "4294967295u" in text and "1e-05" in text
    if target == "vulkan":
        to_spirv(tmp_path, text, "noise.frag", "-V")
        return
    if target == "shadertoy":
        text = snippet.shadertoy_harness(text)
    result = tool("glslangValidator", "--stdin", "-S", "frag", stdin=text)
    assert result.returncode == 0, result.stdout


# ---- by value: the programs draw the noise of `gabor render` ----

def test_standalone_moderngl_program_matches_by_value(gl, tmp_path):
    """The glsl330 target in a moderngl program that cannot import the project."""
    scene = Scene(width=160, height=120)
    frag, out = tmp_path / "gabor330.frag", tmp_path / "v.npy"
    assert gabor_here("snippet", "--target", "glsl330", "--out", frag).returncode == 0
    script = REPO / "examples" / "moderngl" / "standalone.py"
    no_project = ("import runpy, sys; sys.modules['viewer'] = None; "  # `import viewer` fails
                  "sys.argv = sys.argv[1:]; runpy.run_path(sys.argv[0], run_name='__main__')")
    result = subprocess.run([sys.executable, "-I", "-c", no_project, str(script), str(frag),
                             "160x120", str(out)], capture_output=True, text=True,
                            timeout=TIMEOUT, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert_agrees(sigma_errors(np.load(out), scene, gl))


def test_shadertoy_program_matches_by_value(gl):
    """Pasted into Shadertoy's prelude, with other parameters: the same noise."""
    scene = Scene(params=ISO, width=96, height=64)
    fragment = snippet.shadertoy_harness(snippet.generate("shadertoy", ISO))
    got = draw(gl, fragment, scene, {"iResolution": (96.0, 64.0, 1.0)})
    assert_agrees(sigma_errors(got, scene, gl))


def test_gl_target_far_from_the_origin_matches_by_value(gl):
    scene = Scene(params=ISO, width=96, height=64, center=(-3.5e9, 2.25e8))
    anchor = scene.anchor()
    got = draw(gl, snippet.generate("glsl330", ISO), scene,
               {"viewResolution": scene.size, "viewCenterCell": anchor.cell,
                "viewCenterFrac": anchor.frac})
    assert_agrees(sigma_errors(got, scene, gl))


SPECTRUM_ENTRY = """
uniform vec2 origin;  // the spectrum grid's corner minus DC, whole pixels
uniform vec2 step;    // cycles/px per pixel
uniform vec4 carrier; // K, a, F0, omega
out vec4 fragColor;
void main() {
    vec2 f = (floor(gl_FragCoord.xy) + origin) * step;
    fragColor = vec4(gaborKernelSpectrum(f, carrier.x, carrier.y, carrier.z, carrier.w));
}
"""


@pytest.mark.parametrize("window", ["smooth", "truncated"])
def test_gl_target_library_draws_the_kernel_spectrum(gl, window):
    """The glsl330 target's library (the example entry point replaced by one drawing
    gaborKernelSpectrum on the spectrum grid) = `gabor render --view kernel-spectrum`'s raw
    values within 2e-6 of the peak: smooth through the table it embeds as a const array
    (measured 0: the same float32 pieces), truncated the Gaussian; the Gaussian is 9 % off
    the smooth one (the library without the table: 0.092)."""
    params = GaborParams(kernel_window=window, F0=0.1, omega0=0.6, a=0.08)
    scene = Scene(params=params, width=48, height=40, view="kernel-spectrum", fmax=0.25)
    library = snippet.generate("glsl330", params).split("// ---- example entry point")[0]
    origin = (-(scene.width // 2), -(scene.height // 2))
    uniforms = {"origin": origin, "step": (2 * scene.fmax / scene.width,
                                           2 * scene.fmax / scene.height),
                "carrier": (params.K, params.a, params.F0, params.omega0)}
    got, want = draw(gl, library + SPECTRUM_ENTRY, scene, uniforms), gl.render(scene)
    assert np.abs(got - want).max() < 2e-6 * want.max()
    gaussian = gl.render(dataclasses.replace(scene, params=dataclasses.replace(
        params, kernel_window="truncated")))
    assert (np.abs(gaussian - want).max() > 0.05 * want.max()) == (window == "smooth")


def assert_spirv_draws_far_view(gl, binary, scene: Scene = FAR):
    """SPIR-V translated back to GLSL 330 by spirv-cross draws `scene`'s noise in GL."""
    glsl = tool("spirv-cross", str(binary), "--version", "330")
    assert glsl.returncode == 0, glsl.stderr
    got = draw(gl, glsl.stdout, scene, {}, block=view_block(scene), flip=False)
    assert_agrees(sigma_errors(got, scene, gl))
    return got


def generate(target: str, scene: Scene) -> str:
    """`gabor snippet`'s program for `scene`'s noise (tileable over its grid, at its zoom)."""
    return snippet.generate(target, scene.params, scene.grid() if scene.tileable else None,
                            zoom=scene.zoom)


def assert_tiles(got: np.ndarray, scene: Scene, gl):
    """Tileable: the drawn image is one period: it equals the render of the scene shifted by
    whole periods (a centre whose anchor differs, the same cells modulo the period)."""
    if scene.tileable:
        width, height = scene.tile_period
        shifted = dataclasses.replace(scene, center=(scene.center[0] + width,
                                                     scene.center[1] - 2 * height))
        assert_agrees(sigma_errors(got, shifted, gl))


@pytest.mark.parametrize("design", sorted(DESIGNS))
def test_gl_target_draws_band_limited_and_tileable_noise(gl, design):
    scene = DESIGNS[design]
    anchor = scene.anchor()
    got = draw(gl, generate("glsl330", scene), scene,
               {"viewResolution": scene.size, "viewCenterCell": anchor.cell,
                "viewCenterFrac": anchor.frac})
    assert_agrees(sigma_errors(got, scene, gl))
    assert_tiles(got, scene, gl)


@pytest.mark.parametrize("design", sorted(DESIGNS))
def test_shadertoy_draws_band_limited_and_tileable_noise(gl, design):
    scene = dataclasses.replace(DESIGNS[design], center=(0.0, 0.0))  # Shadertoy: centred at 0
    fragment = snippet.shadertoy_harness(generate("shadertoy", scene))
    got = draw(gl, fragment, scene, {"iResolution": (*map(float, scene.size), 1.0)})
    assert_agrees(sigma_errors(got, scene, gl))


@TOOLS
@pytest.mark.parametrize("design", sorted(DESIGNS))
@pytest.mark.parametrize("target", ["vulkan", "hlsl"])
def test_spirv_targets_draw_band_limited_and_tileable_noise(gl, tmp_path, target, design):
    """gaborBandLimits and gaborPeriodic survive into SPIR-V and HLSL and draw by value."""
    scene = DESIGNS[design]
    text = generate(target, scene)
    if target == "hlsl":
        for name in ("gaborBandLimits", "gaborPeriodic"):
            assert (f"{name}(" in text) == (name == "gaborPeriodic" and scene.tileable
                                      or name == "gaborBandLimits" and scene.params.band_limited)
        flags = ("-D", "-V", "-S", "frag", "-e", "main")
    else:
        flags = ("-V",)
    binary = to_spirv(tmp_path, text, f"gabor.{'hlsl' if target == 'hlsl' else 'frag'}", *flags)
    assert_tiles(assert_spirv_draws_far_view(gl, binary, scene), scene, gl)


def test_host_uniform_table_replaces_the_const_array(gl):
    """A host defining GABOR_TABLE_SIZE and declaring gaborTable a uniform, filled with
    viewer.core.l09.table's rows, draws `gabor render`'s picture; other rows draw another."""
    from viewer.core.l09.table import table_rows

    scene = DESIGNS["spectrum-table-far"]
    anchor = scene.anchor()
    version, rest = generate("glsl330", scene).split("\n", 1)
    host = f"{version}\n#define GABOR_TABLE_SIZE 128\nuniform vec4 gaborTable[128];\n{rest}"
    uniforms = {"viewResolution": scene.size, "viewCenterCell": anchor.cell,
                "viewCenterFrac": anchor.frac}
    rows = table_rows(TABLE.atoms).tolist()
    assert_agrees(sigma_errors(draw(gl, host, scene, {**uniforms, "gaborTable": rows}),
                               scene, gl))
    other = draw(gl, host, scene, {**uniforms,
                                   "gaborTable": table_rows(TABLE.atoms[::-1]).tolist()})
    assert np.mean(sigma_errors(other, scene, gl) > 1e-3) > 0.5


FILTERED = {  # --filter (the analytic pixel filter, docs/spec.md §2), pairwise over the targets
    "glsl330-anisotropic-zoom1/4": ("glsl330", dict(params=coarse(PRESETS["report-aniso-2"]),
                                                    center=(1e9, -1e9), zoom=0.25)),
    "shadertoy-spectrum-table": ("shadertoy", dict(params=TABLE)),
    "vulkan-spectrum-table-zoom1/4": ("vulkan", dict(params=coarse(TABLE), center=(4e8, -2e8),
                                                     zoom=0.25)),
    "hlsl-band-limited-tileable-zoom1/4": ("hlsl", dict(params=coarse(BAND), tileable=True,
                                                        center=(5e8, 3e8), zoom=0.25)),
    "glsl330-isotropic-imag-width0.8": ("glsl330", dict(params=ISO, signal="imag",
                                                        filter_width=0.8)),
}


@pytest.mark.parametrize("case", sorted(FILTERED))
def test_filtered_targets_draw_gabor_render_filter(gl, tmp_path, case):
    """snippet --filter: the entry point's gaborNoiseFiltered (or gaborComplexFiltered) under
    J = I / GABOR_ZOOM is `gabor render --filter`'s noise by value, and the filter shows: the
    unfiltered noise is off by more than the tolerance on most pixels."""
    from viewer.engines import registry

    target, values = FILTERED[case]
    scene = Scene(**{"width": 64, "height": 48, "filter": True, "filter_width": 0.5, **values})
    text = registry.generate(target, scene)
    assert f"#define GABOR_FILTER_S {scene.filter_width!r}" in text or target in ("vulkan",
                                                                                   "hlsl")
    if target in ("vulkan", "hlsl"):
        if shutil.which("glslangValidator") is None or shutil.which("spirv-cross") is None:
            pytest.skip("shader tools missing (apt-get install glslang-tools spirv-cross)")
        flags = ("-D", "-V", "-S", "frag", "-e", "main") if target == "hlsl" else ("-V",)
        binary = to_spirv(tmp_path, text, f"gabor.{'hlsl' if target == 'hlsl' else 'frag'}",
                          *flags)
        glsl = tool("spirv-cross", str(binary), "--version", "330")
        assert glsl.returncode == 0, glsl.stderr
        got = draw(gl, glsl.stdout, scene, {}, block=view_block(scene), flip=False)
    elif target == "shadertoy":
        got = draw(gl, snippet.shadertoy_harness(text), scene,
                   {"iResolution": (*map(float, scene.size), 1.0)})
    else:
        anchor = scene.anchor()
        got = draw(gl, text, scene, {"viewResolution": scene.size,
                                     "viewCenterCell": anchor.cell,
                                     "viewCenterFrac": anchor.frac})
    from viewer.api import picture, render_scene

    def errors(scene):  # |ΔN| / σ (imag: / σ_im) against `gabor render`'s display values
        want = picture(render_scene(scene, "gl", "egl"), scene)
        assert np.std(want) > 0.05  # a real noise image
        return 6.0 * np.abs(got.astype(np.float64) - want)

    assert_agrees(errors(scene))
    assert np.mean(errors(dataclasses.replace(scene, filter=False)) > 1e-3) > 0.5


@TOOLS
def test_msl_keeps_band_limited_and_tileable_functions():
    text = generate("msl", DESIGNS["both-zoom1/2"])
    assert "gaborBandLimits(" in text and "gaborPeriodic(" in text
    assert "[[function_constant(7)]]" in text and "[[function_constant(14)]]" in text


@TOOLS
def test_vulkan_spirv_matches_by_value(gl, tmp_path):
    """vulkan → SPIR-V → GLSL 330 (spirv-cross) in GL; the block carries a far-away view."""
    assert_spirv_draws_far_view(
        gl, to_spirv(tmp_path, snippet.generate("vulkan", FAR.params), "gabor.frag", "-V"))


@TOOLS
def test_hlsl_matches_by_value(gl, tmp_path):
    """The HLSL target, compiled back by glslang's HLSL front end, draws the same noise."""
    assert_spirv_draws_far_view(
        gl, to_spirv(tmp_path, snippet.generate("hlsl", FAR.params), "gabor.hlsl",
                     "-D", "-V", "-S", "frag", "-e", "main"))


@TOOLS
def test_docs_unity_example_compiles_and_matches_by_value(gl, tmp_path):
    """docs/snippet.md's HLSL for Unity, with a Direct3D entry point, draws the same noise."""
    docs = (REPO / "docs" / "snippet.md").read_text()
    example = re.search(r"```hlsl\n(.*?)```", docs, re.S).group(1)
    (tmp_path / "gabor.hlsl").write_text(snippet.generate("hlsl"))
    scene, p = Scene(params=ISO, width=80, height=60), ISO
    arguments = ", ".join(repr(float(x)) for x in (p.K, p.a, p.F0, p.omega0, p.impulses,
                                                   p.isotropic, p.seed))
    entry = (f"float4 frag(float4 position : SV_Position) : SV_Target {{\n"
             f"    float n, v;  // D3D: origin top left, y down\n"
             f"    float2 pixel = float2(position.x - 0.5 * {scene.width}.0, "
             f"0.5 * {scene.height}.0 - position.y);\n"
             f"    GaborNoise_float(pixel, {arguments}, n, v);\n"
             f"    return float4(v, v, v, 1.0);\n}}\n")
    binary = to_spirv(tmp_path, example + entry, "unity.hlsl", "-D", "-V", "-S", "frag",
                      "-e", "frag", f"-I{tmp_path}")
    glsl = tool("spirv-cross", str(binary), "--version", "330")
    assert glsl.returncode == 0, glsl.stderr
    got = draw(gl, glsl.stdout, scene, {}, flip=False)
    assert_agrees(sigma_errors(got, scene, gl))


# ---- the command ----

def test_command_prints_the_target():
    result = run_gabor("snippet", "--target", "gles300")
    assert result.returncode == 0 and result.stderr == ""
    assert result.stdout == snippet.generate("gles300")


def test_command_writes_atomically(tmp_path):
    out = tmp_path / "noise.glsl"
    out.write_text("old")
    result = run_gabor("snippet", "--target", "shadertoy", "--out", out)
    assert result.returncode == 0, result.stderr
    assert out.read_text() == snippet.generate("shadertoy")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["noise.glsl"]  # no temporary left
    assert out.stat().st_mode & 0o644 == 0o644


def test_command_without_tools_names_the_packages_and_keeps_the_old_file(tmp_path):
    out = tmp_path / "noise.hlsl"
    out.write_text("old")
    result = run_gabor("snippet", "--target", "hlsl", "--out", out,
                       env={"PATH": str(tmp_path / "empty")})
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [result.stderr.strip()]  # one line
    assert "glslangValidator" in result.stderr and "apt-get install glslang-tools spirv-cross" \
        in result.stderr
    assert out.read_text() == "old" and len(list(tmp_path.iterdir())) == 1


@pytest.mark.parametrize("args, message", [
    (["--target", "glsl100"], "--target: must be one of glsl330, gles300"),
    (["--target", "glsl330", "--out", "/nonexistent/folder/x.frag"], "--out: folder"),
    ([], "--target"),
])
def test_command_bad_input_exits_2(args, message):
    result = run_gabor("snippet", *args)
    assert result.returncode == 2 and message in result.stderr and result.stdout == ""
