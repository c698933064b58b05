"""shaders/lib/gabor.glsl as other engines see it: compiles alone, under GLSL 330 and ES 300,
its include guard holds, and its derived quantities match viewer/core/model/params.py."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from viewer.core import GaborParams
from viewer.gl.quad import Target
from viewer.gl.shaders import inline, shader_file
from viewer.io.images import read
from conftest import REPO, gabor_here, run_gabor

HEADERS = {"glsl330": "#version 330 core\n",
           "gles300": "#version 300 es\nprecision highp float;\nprecision highp int;\n"}
MAIN = """
out vec4 fragColor;
void main() {
    GaborParams g = gaborParams(1.0, 0.05, 0.0625, 0.785398, 64.0, GABOR_ISOTROPIC, 7u);
    fragColor = vec4(gaborNoise(gl_FragCoord.xy, g), gaborRadius(g.a), gaborVariance(g), 1.0);
}
"""


def standalone(target: str, twice: bool = False) -> str:
    snippet = inline("gabor.glsl")  # the parts inlined, as other engines get it
    return HEADERS[target] + snippet + (snippet if twice else "") + MAIN


def test_snippet_has_no_version_no_uniforms_and_a_guard():
    text = inline("gabor.glsl")
    assert "#version" not in text and "uniform " not in text
    assert "#ifndef FNC_GABOR\n" in text and text.rstrip().endswith("#endif")


@pytest.mark.parametrize("target", HEADERS)
def test_snippet_compiles_standalone_in_moderngl(gl, target):
    """Included twice: the guard keeps the second copy out."""
    vertex = Path(shader_file("fullscreen.vert")).read_text()
    if target == "gles300":
        vertex = vertex.replace("#version 330 core", "#version 300 es")
    prog = gl.ctx.program(vertex_shader=vertex, fragment_shader=standalone(target, twice=True))
    target = Target(gl.ctx, (4, 4))
    target.framebuffer.use()
    gl.ctx.vertex_array(prog, []).render(vertices=3)
    out = np.frombuffer(target.read((0, 0, 4, 4)), np.float32).reshape(4, 4, 4)
    target.release()
    p = GaborParams(mode="isotropic", seed=7)
    assert out[0, 0, 1] == pytest.approx(p.radius, rel=1e-6)
    assert out[0, 0, 2] == pytest.approx(p.variance, rel=1e-5)
    assert np.all(np.isfinite(out[..., 0])) and np.ptp(out[..., 0]) > 0


@pytest.mark.skipif(shutil.which("glslangValidator") is None,
                    reason="glslangValidator missing (apt-get install glslang-tools)")
@pytest.mark.parametrize("target", HEADERS)
def test_snippet_validates_with_glslang(tmp_path, target):
    source = tmp_path / "noise.frag"
    source.write_text(standalone(target))
    result = subprocess.run(["glslangValidator", str(source)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout


def test_compile_errors_name_the_included_file_and_line(gl, tmp_path):
    from viewer.gl.shaders import ShaderError, program

    (tmp_path / "lib.glsl").write_text("float ok() { return 1.0; }\nfloat bad() {\n"
                                       "    return undefined_thing;\n}\n")
    (tmp_path / "main.frag").write_text('#version 330 core\n// a comment\n#include "lib.glsl"\n'
                                        "out vec4 c;\nvoid main() { c = vec4(ok()); oops; }\n")
    with pytest.raises(ShaderError) as caught:
        program(gl.ctx, shader_file("fullscreen.vert"), tmp_path / "main.frag")
    message = str(caught.value)
    assert "lib.glsl:3:" in message and "undefined_thing" in message
    assert "main.frag:5:" in message and "oops" in message


def test_missing_include_is_reported(tmp_path):
    from viewer.gl.shaders import ShaderError, expand

    (tmp_path / "main.frag").write_text('#version 330 core\n#include "nowhere.glsl"\n')
    with pytest.raises(ShaderError, match=r'main.frag:2: #include "nowhere.glsl" not found'):
        expand(tmp_path / "main.frag")


def test_moderngl_example_writes_a_png_of_the_noise(tmp_path):
    """examples/moderngl/standalone.py: the glsl330 snippet's PNG is gabor render's (within
    one 8-bit step: the snippet draws the noise to 1e-3·σ)."""
    frag = tmp_path / "g.frag"
    assert gabor_here("snippet", "--target", "glsl330", "--out", frag).returncode == 0
    example = REPO / "examples" / "moderngl" / "standalone.py"
    done = subprocess.run([sys.executable, str(example), str(frag), "64x32",
                           str(tmp_path / "s.png")], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert gabor_here("render", "--size", "64x32", "--out", tmp_path / "r.png").returncode == 0
    ours, theirs = read(tmp_path / "s.png")[0], read(tmp_path / "r.png")[0]
    assert ours.shape == theirs.shape == (32, 64, 1)
    assert np.abs(ours - theirs).max() <= 1.0 / 255 + 1e-6 and ours.std() > 0.05


def test_snippet_takes_the_parameter_flags_and_files(tmp_path):
    """The entry point evaluates the parameters given: the same text as generate(params)."""
    from viewer.engines.glsl import generate

    params = GaborParams(K=2.0, a=0.03, F0=0.1, omega0=1.0, impulses=16, mode="isotropic",
                         seed=9)
    flags = run_gabor("snippet", "--target", "glsl330", "--K", "2", "--a", "0.03", "--F0",
                      "0.1", "--omega0", "1", "--impulses", "16", "--mode", "isotropic",
                      "--seed", "9")
    assert flags.returncode == 0, flags.stderr
    assert flags.stdout == generate("glsl330", params) != generate("glsl330")
    design = tmp_path / "one.toml"
    design.write_text('K = 2.0\na = 0.03\nF0 = 0.1\nomega0 = 1.0\nimpulses = 16\n'
                      'mode = "isotropic"\nseed = 9\nsize = 64\n')
    assert run_gabor("snippet", "--target", "glsl330", "--params", design).stdout == flags.stdout
    design.write_text(design.read_text() + "zoom = 3.0\n")  # a params file's zoom is baked
    zoomed = gabor_here("snippet", "--target", "glsl330", "--params", design)
    assert zoomed.stdout == generate("glsl330", params, zoom=3.0), zoomed.stderr
    assert "#define GABOR_ZOOM 3.0" in zoomed.stdout


def test_snippet_flags_draw_band_limited_and_tileable_noise():
    """--mode band-limited goes through gaborBandLimits, --tileable through gaborPeriodic over
    the grid of --size (docs/spec.md §7), as render's scene has it."""
    from viewer.core import Scene
    from viewer.engines.glsl import generate

    band = ("--mode", "band-limited", "--F0-min", "0.1", "--F0-max", "0.3", "--omega-min",
            "-1", "--omega-max", "1")
    result = run_gabor("snippet", "--target", "glsl330", *band, "--tileable", "--size", "96x64")
    assert result.returncode == 0, result.stderr
    params = GaborParams(mode="band-limited", F0_min=0.1, F0_max=0.3, omega_min=-1.0,
                         omega_max=1.0)
    grid = Scene(params=params, width=96, height=64, tileable=True).grid()
    assert result.stdout == generate("glsl330", params, grid)
    assert "#define GABOR_F0_MIN 0.1" in result.stdout
    assert f"#define GABOR_PERIOD_X {grid.period[0]}" in result.stdout
    assert "g = gaborPeriodic(g, ivec2(GABOR_PERIOD_X" in result.stdout
    plain = run_gabor("snippet", "--target", "glsl330").stdout
    assert "gaborBandLimits(g," not in plain and "gaborPeriodic(g," not in plain


@pytest.mark.parametrize("args, flag", [
    (["--params", REPO / "examples" / "layers-woven.toml"], "--params"),
    (["--colormap", "viridis"], "--colormap")])
def test_snippet_refuses_what_its_entry_point_cannot_draw(args, flag):
    result = run_gabor("snippet", "--target", "glsl330", *args)
    assert result.returncode == 2 and result.stderr.startswith(f"gabor: error: {flag}:")
    assert result.stderr.count("\n") == 1 and result.stdout == ""


def test_inline_is_one_file_of_every_part_once():
    """gabor.glsl as other engines get it: no #include left, each part's guard defined once,
    and `python -m viewer.gl.shaders gabor.glsl` (docs/snippet.md) prints the same text."""
    import re

    text = inline("gabor.glsl")
    assert not re.search(r"^\s*#\s*include", text, re.MULTILINE)
    parts = re.findall(r'^#include "(gabor_\w+\.glsl)"', Path(shader_file("gabor.glsl")).read_text(),
                       re.MULTILINE)
    assert len(parts) == 6
    for part in parts:
        guard = re.search(r"^#ifndef (FNC_\w+)", Path(shader_file(part)).read_text(), re.M)[1]
        assert text.count(f"#define {guard}\n") == 1, part
    printed = subprocess.run([sys.executable, "-m", "viewer.gl.shaders", "gabor.glsl"],
                             capture_output=True, text=True, cwd=REPO, check=True).stdout
    assert printed == text + "\n"
