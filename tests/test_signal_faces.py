"""Every face of the signals (docs/spec.md §10): the command line (render, snippet, preview),
the snippet's targets, raw files, metadata round trips and byte-identical determinism."""

from __future__ import annotations

import shutil
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO, gabor_here, run_gabor
from viewer.core import Scene
from viewer.engines import glsl as snippet
from viewer.io.images import read

TOOLS = pytest.mark.skipif(
    shutil.which("glslangValidator") is None or shutil.which("spirv-cross") is None
    or shutil.which("spirv-val") is None,
    reason="shader tools missing (apt-get install glslang-tools spirv-cross)")
CASES = {  # name → flags
    "imag": ("--signal", "imag"),
    "phase": ("--signal", "phase"),
    "intensity": ("--signal", "intensity", "--mode", "isotropic"),
    "phasor-sine": ("--signal", "phasor"),
    "phasor-sawtooth": ("--signal", "phasor", "--profile", "sawtooth", "--mode", "band-limited"),
    "phasor-square": ("--signal", "phasor", "--profile", "square", "--duty", "0.3"),
}
SIGNAL = ("phasor", "square", 0.3)


def assert_ok(result):
    assert result.returncode == 0, result.stderr


def close_pictures(a: np.ndarray, b: np.ndarray, flips: float = 0.005):
    """Two 8-bit pictures within one step but on ≤ `flips` of pixels (a square profile's
    edges, the phase's wrap at 0 ≡ 1 where GL and numpy round apart)."""
    assert a.shape == b.shape
    assert np.mean(np.abs(a - b) > 1.5 / 255) <= flips
    assert a.std() > 0.05


@pytest.mark.parametrize("case", CASES)
def test_glsl330_snippet_draws_gabor_renders_signal(tmp_path, case):
    """`gabor snippet --target glsl330 --signal …` in the moderngl example = gabor render."""
    frag = tmp_path / "s.frag"
    assert_ok(gabor_here("snippet", "--target", "glsl330", *CASES[case], "--out", frag))
    text = frag.read_text()
    assert "gaborComplex(" in text and "gaborSignalDisplay(" in text
    done = subprocess.run([sys.executable, str(REPO / "examples" / "moderngl" / "standalone.py"),
                           str(frag), "64x48", str(tmp_path / "s.png")], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert_ok(gabor_here("render", *CASES[case], "--size", "64x48", "--out", tmp_path / "r.png"))
    close_pictures(read(tmp_path / "s.png")[0], read(tmp_path / "r.png")[0])


def test_value_snippet_is_unchanged_by_the_signal_file():
    """The default signal keeps the value entry point and leaves gabor_signal.glsl out."""
    plain = snippet.generate("glsl330")
    assert "gaborSignal" not in plain and "float N = gaborNoise(" in plain
    assert snippet.generate("glsl330", signal=("value", "square", 0.3)) == plain


@TOOLS
@pytest.mark.parametrize("target", ["glsl330", "gles300", "shadertoy"])
def test_glslang_accepts_signal_targets(target):
    text = snippet.generate(target, signal=SIGNAL)
    if target == "shadertoy":
        text = snippet.shadertoy_harness(text)
    result = subprocess.run(["glslangValidator", "--stdin", "-S", "frag"], input=text,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout


@TOOLS
def test_vulkan_hlsl_msl_signal_targets(tmp_path):
    source, binary = tmp_path / "s.frag", tmp_path / "s.spv"
    source.write_text(snippet.generate("vulkan", signal=SIGNAL))
    for command in (["glslangValidator", "-V", str(source), "-o", str(binary)],
                    ["spirv-val", str(binary)]):
        done = subprocess.run(command, capture_output=True, text=True, timeout=60)
        assert done.returncode == 0, done.stdout + done.stderr
    hlsl = snippet.generate("hlsl", signal=SIGNAL)
    assert "float2 gaborComplex(float2 q, int2 cell, GaborParams g)" in hlsl
    assert "gaborSignalDisplay" in hlsl
    (tmp_path / "s.hlsl").write_text(hlsl)
    done = subprocess.run(["glslangValidator", "-D", "-V", "-S", "frag", "-e", "main",
                           str(tmp_path / "s.hlsl"), "-o", str(tmp_path / "h.spv")],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stdout
    assert "gaborSignalDisplay" in snippet.generate("msl", signal=SIGNAL)


def test_raw_files_hold_the_signal_values(tmp_path):
    """--raw EXR: phase in [0, 1), intensity = |S| = hypot(Re, Im) of the value and imag."""
    files = {}
    for name in ("value", "imag", "phase", "intensity"):
        files[name] = tmp_path / f"{name}.exr"
        assert_ok(gabor_here("render", "--signal", name, "--raw", "--size", "40x32",
                             "--backend", "numpy", "--out", files[name]))
    raw = {name: read(path)[0][..., 0].astype(np.float64) for name, path in files.items()}
    assert 0.0 <= raw["phase"].min() and raw["phase"].max() < 1.0
    assert np.allclose(raw["intensity"], np.hypot(raw["value"], raw["imag"]), rtol=1e-5)
    turns = (np.arctan2(raw["imag"], raw["value"]) + np.pi) / (2 * np.pi) % 1.0
    error = np.abs(turns - raw["phase"])
    assert np.minimum(error, 1 - error).max() < 1e-5


@pytest.mark.parametrize("backend", ["gl", "numpy"])
def test_params_from_round_trip_and_determinism(tmp_path, backend):
    """The same command twice → byte-identical files; --params-from reproduces them."""
    flags = ("--signal", "phasor", "--profile", "square", "--duty", "0.3", "--filter",
             "--zoom", "0.5", "--size", "48x40", "--backend", backend)
    first, second, third = (tmp_path / f"{n}.png" for n in "abc")
    assert_ok(run_gabor("render", *flags, "--out", first))  # a new interpreter, then this one
    assert_ok(gabor_here("render", *flags, "--out", second))
    assert first.read_bytes() == second.read_bytes()
    assert_ok(gabor_here("render", "--params-from", first, "--out", third))
    assert first.read_bytes() == third.read_bytes()
    _, record = read(first)
    assert (record["scene"]["signal"], record["scene"]["profile"], record["scene"]["duty"]) \
        == SIGNAL
    assert Scene.from_dict(record["scene"]).signal == "phasor"


@pytest.mark.parametrize("command,args,expected", [
    ("snippet", ("--target", "glsl330", "--signal", "phase2"), "--signal: must be one of"),
    ("preview", ("--duty", "2", "--frames", "1"), "--duty: must be in (0, 1)"),
    ("render", ("--signal", "phasor", "--filter", "--mode", "isotropic"),
     "--signal: --filter blurs phasor noise's profile"),
    ("render", ("--profile", "--duty"), "--profile: expected a value"),
    # flags the scene would ignore (viewer.core.model.applicable)
    ("render", ("--profile", "square"), "--profile: applies to --signal phasor only"),
    ("render", ("--signal", "phase", "--profile", "square"), "--profile: applies to"),
    ("render", ("--duty", "0.3"), "--duty: applies to --signal phasor --profile square"),
    ("render", ("--signal", "phasor", "--duty", "0.3"), "--duty: applies to"),
    ("snippet", ("--target", "glsl330", "--profile", "square"), "--profile: applies to"),
    ("render", ("--blender-scale", "3"), "--blender-scale: applies to --generator blender"),
    ("snippet", ("--target", "glsl330", "--blender-anisotropy", "0.5"),
     "--blender-anisotropy: applies to"),
])
def test_bad_signal_input_exits_2_with_one_line(tmp_path, command, args, expected):
    out = ("--out", tmp_path / "x.png") if command == "render" else ()
    result = gabor_here(command, *args, *out)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    assert lines[0].startswith(f"gabor: error: {expected}")
    assert not (tmp_path / "x.png").exists()


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("Xvfb") is None or shutil.which("xvfb-run") is None,
                    reason="Xvfb missing (apt-get install xvfb)")
def test_preview_noise_panel_shows_the_signal_as_gabor_render(tmp_path):
    """The window's noise panel, 1:1, equals gabor render's PNG of the same signal flags."""
    flags = ("--signal", "phasor", "--profile", "sawtooth", "--size", "96", "--F0", "0.1",
             "--filter")
    window = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", sys.executable,
                             "-m", "viewer.cli", "preview", *flags, "--frames", "3",
                             "--panel-screenshot", str(tmp_path / "panel.png")],
                            capture_output=True, text=True, timeout=180, cwd=REPO)
    assert window.returncode == 0, window.stderr
    assert_ok(gabor_here("render", *flags, "--out", tmp_path / "render.png"))
    panel, rendered = read(tmp_path / "panel.png")[0], read(tmp_path / "render.png")[0]
    assert np.array_equal(np.round(panel[..., 0] * 255), np.round(rendered[..., 0] * 255))
