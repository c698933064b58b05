"""--generator blender (docs/spec.md §11): the node against Blender itself (bpy, skipped with
the reason where the Blender venv is absent), GLSL = numpy, the flags that do not apply."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, gabor_here, run_gabor
from viewer.core.blender import node as blender
from viewer.core.blender.node import BlenderParams
from viewer.core.model.scene import Scene

spec = importlib.util.spec_from_file_location("blender_compare", REPO / "bench" / "blender_compare.py")
compare = sys.modules["blender_compare"] = importlib.util.module_from_spec(spec)
spec.loader.exec_module(compare)
NO_BLENDER = compare.why_no_blender()
CASES = {case.name: case for case in compare.CASES}


@pytest.fixture(scope="module")
def blender_renders(tmp_path_factory):
    """Blender's three outputs of every case, rendered once (bench/blender_node.py)."""
    if NO_BLENDER:
        pytest.skip(NO_BLENDER)
    folder = tmp_path_factory.mktemp("bpy")
    return {name: compare.render_blender(case, folder)[0] for name, case in CASES.items()}


@pytest.mark.parametrize("signal", compare.SIGNALS)
@pytest.mark.parametrize("name", CASES)
def test_equals_blender(blender_renders, tmp_path, name, signal):
    """`gabor render --generator blender --size 256 --zoom 256 --center 0.5,0.5 --signal S
    --raw` = Blender's node over its unit square: within 1e-3 on ≥ 99 % of the pixels
    (the phase modulo 1, where the intensity is ≥ 1e-3)."""
    theirs = blender_renders[name]
    out = tmp_path / "ours.exr"  # the bench's command, run in this process
    assert gabor_here(*compare.gabor_render_args(CASES[name], signal, out)).returncode == 0
    ours = compare.read_exr(out)[..., 0]
    assert ours.shape == (compare.SIZE, compare.SIZE)
    assert np.std(theirs[signal]) > 0.01  # a real image, not a constant
    d = compare.differences(ours, theirs[signal], signal, theirs["intensity"])
    assert d.size > 0.5 * ours.size
    assert compare.summary(d)[1] >= 99.0


GL_CASES = {
    "2d-a1": (BlenderParams(), (0.5, 0.5), 64.0),
    "2d-a0.5-far": (BlenderParams(anisotropy=0.5, scale=3.0, orientation=-2.0), (-310.2, 71.5), 20.0),
    "2d-a0": (BlenderParams(anisotropy=0.0, frequency=0.5), (0.0, 0.0), 100.0),
    "3d-a0.5": (BlenderParams(dim=3, anisotropy=0.5, z=0.4, direction=(0.2, -0.5, 0.7)),
                (0.5, 0.5), 48.0),
    "3d-a0": (BlenderParams(dim=3, anisotropy=0.0, z=-3.0), (2.0, 1.0), 30.0),
}


@pytest.mark.parametrize("name", GL_CASES)
def test_glsl_matches_numpy(gl, name):
    """shaders/lib/blender_gabor.glsl = viewer/core/blender/node.py: every output within 1e-4 (phase
    modulo 1, where the intensity is ≥ 1e-3) on ≥ 99.9 % of pixels."""
    from viewer.pipeline.choose import headless
    from viewer.pipeline.twin import NumpyBackend

    node, center, zoom = GL_CASES[name]
    for signal in compare.SIGNALS:
        scene = Scene(width=40, height=34, center=center, zoom=zoom, generator="blender",
                      blender=node, signal=signal, **solid_of(node))
        got = headless("egl").render_scene(scene)
        want = NumpyBackend().render_scene(scene)
        intensity = NumpyBackend().render_scene(Scene(**{**scene_kwargs(scene),
                                                         "signal": "intensity"}))
        assert np.std(want) > 1e-3
        d = compare.differences(got, want, signal, intensity)
        assert np.mean(d <= 1e-4) >= 0.999, (signal, d.max())


def scene_kwargs(scene: Scene) -> dict:
    return {"width": scene.width, "height": scene.height, "center": scene.center,
            "zoom": scene.zoom, "generator": "blender", "blender": scene.blender,
            **solid_of(scene.blender)}


def solid_of(node: BlenderParams) -> dict:
    """The Scene's dim, z and direction of a node (the scene holds them, docs/spec.md §11)."""
    return {"dim": node.dim, "z": node.z, "direction": node.direction}


def test_outputs_closed_forms():
    """Value = ½ + ½ Im/(6σ), Phase = (atan2(Im, Re) + π)/2π, Intensity = |S|/(6σ) with
    σ = 1 (2-D) and (1/√2)^½ (3-D): the node's normalisation, frequency-independent."""
    re, im = np.array([3.0, -1.0, 0.0]), np.array([0.0, 2.0, -6.0])
    out2, out3 = blender.outputs(re, im, 2), blender.outputs(re, im, 3)
    np.testing.assert_allclose(out2["value"], 0.5 + 0.5 * im / 6.0)
    np.testing.assert_allclose(out2["phase"], [0.5, (math.atan2(2, -1) + math.pi) / (2 * math.pi), 0.25])
    np.testing.assert_allclose(out2["intensity"], np.hypot(re, im) / 6.0)
    np.testing.assert_allclose(out3["intensity"] * 6 * 2 ** -0.25, np.hypot(re, im))


@pytest.mark.parametrize("dim", [2, 3])
def test_kernel_panel_is_the_closed_form(dim):
    """The window's kernel panel (blender.kernel): ½ + ½ (½ + ½ cos πr²) exp(−πr²)
    sin(2πF d·ω) at d = Scale·offset/zoom, 0 beyond r = 1 (½ shown), ω the Orientation or, at
    dim 3, the unit direction with d_z = 0; rows as the whole."""
    node = BlenderParams(scale=3.0, frequency=1.7, orientation=0.4, dim=dim,
                         direction=(1.0, 2.0, 2.0), anisotropy=0.5)
    scene = Scene(generator="blender", blender=node, width=40, height=30, zoom=12.0,
                  center=(5.0, -2.0), dim=dim, direction=node.direction)
    image = blender.kernel(scene)
    px, py = scene.pixel_offsets()
    dx, dy = np.meshgrid(px * 3.0 / 12.0, py * 3.0 / 12.0)
    w = (math.cos(0.4), math.sin(0.4)) if dim == 2 else (1 / 3, 2 / 3)  # (1, 2, 2)/3, d_z = 0
    r2 = dx ** 2 + dy ** 2
    expected = 0.5 + 0.5 * np.where(r2 < 1, (0.5 + 0.5 * np.cos(math.pi * r2))
                                    * np.exp(-math.pi * r2)
                                    * np.sin(2 * math.pi * 1.7 * (dx * w[0] + dy * w[1])), 0.0)
    assert image.shape == (30, 40) and image.dtype == np.float32
    np.testing.assert_allclose(image, expected, atol=1e-6)
    assert image.min() < 0.3 and image.max() > 0.7 and (image == 0.5).mean() > 0.2
    np.testing.assert_array_equal(blender.kernel(scene, rows=(7, 9)), image[7:16])


def test_hash_is_lookup3():
    """hash3 of zero keys: lookup3's final() over 0xdeadbeef + 12 + 13 in all three words
    (computed here independently, in Python integers)."""
    def rot(x, k):
        return ((x << k) | (x >> (32 - k))) & 0xFFFFFFFF

    a = b = c = (0xDEADBEEF + 25) & 0xFFFFFFFF
    for x, y, k in (("c", "b", 14), ("a", "c", 11), ("b", "a", 25), ("c", "b", 16),
                    ("a", "c", 4), ("b", "a", 14), ("c", "b", 24)):
        v = {"a": a, "b": b, "c": c}
        v[x] = ((v[x] ^ v[y]) - rot(v[y], k)) & 0xFFFFFFFF
        a, b, c = v["a"], v["b"], v["c"]
    zero = np.zeros(1, dtype=np.float32)
    assert int(blender.hash3(zero, zero, zero)[0]) == c
    assert blender.unit(np.array([0xFFFFFFFF], dtype=np.uint32))[0] == 1.0  # [0, 1] inclusive


def test_raw_file_is_deterministic_and_reproducible(tmp_path):
    """The same command writes a byte-identical EXR; --params-from reproduces it."""
    args = ["render", "--generator", "blender", "--size", "48", "--zoom", "48", "--center",
            "0.5,0.5", "--blender-anisotropy", "0.3", "--omega0", "0.2", "--signal", "phase",
            "--raw", "--quiet"]
    # two runs in two processes: a new interpreter, then this one
    assert run_gabor(*args, "--out", tmp_path / "a.exr").returncode == 0
    assert gabor_here(*args, "--out", tmp_path / "b.exr").returncode == 0
    again = gabor_here("render", "--params-from", tmp_path / "a.exr", "--quiet",
                       "--out", tmp_path / "c.exr")
    assert again.returncode == 0, again.stderr
    data = [(tmp_path / n).read_bytes() for n in ("a.exr", "b.exr", "c.exr")]
    assert data[0] == data[1] == data[2]


@pytest.mark.parametrize("flags, named", [
    (["--K", "1"], "--K"), (["--a", "0.05"], "--a"), (["--F0", "0.1"], "--F0"),
    (["--impulses", "8"], "--impulses"), (["--mode", "isotropic"], "--mode"),
    (["--seed", "3"], "--seed"), (["--tileable"], "--tileable"), (["--filter"], "--filter"),
    (["--signal", "imag"], "--signal"), (["--signal", "phasor"], "--signal"),
    (["--profile", "square"], "--profile"), (["--view", "kernel"], "--view"),
    (["--blender-anisotropy", "1.5"], "--blender-anisotropy"),
    (["--blender-frequency", "-1"], "--blender-frequency"),
    (["--blender-scale", "nan"], "--blender-scale"), (["--generator", "cycles"], "--generator"),
])
def test_flags_that_do_not_apply_exit_2(tmp_path, flags, named):
    out = tmp_path / "x.png"
    done = gabor_here("render", "--generator", "blender", *flags, "--out", out)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"gabor: error: {named}:"), done.stderr
    assert not out.exists()


def test_the_scene_holds_dim_z_and_direction(tmp_path):
    """The 3-D node's gabor_type, slice and Orientation 3D are the Scene's dim, z, direction;
    a BlenderParams that says otherwise is refused (--dim), and the z axis needs anisotropy 1."""
    from viewer.core.model.checks import ParamError

    scene = Scene(generator="blender", dim=3, z=0.5, direction=(0, 1, 1))
    assert (scene.blender.dim, scene.blender.z, scene.blender.direction) == (3, 0.5, (0, 1, 1))
    assert Scene(generator="blender").blender.direction == blender.DEFAULT_DIRECTION
    with pytest.raises(ParamError, match="--dim"):
        Scene(generator="blender", blender=BlenderParams(dim=3))
    with pytest.raises(ParamError, match="--direction"):
        Scene(generator="blender", dim=3, direction=(0, 0, 1),
              blender=BlenderParams(anisotropy=0.5))
    done = gabor_here("render", "--generator", "blender", "--dim", "3", "--direction", "0,0,2",
                      "--size", "16", "--out", tmp_path / "x.png")
    assert done.returncode == 0, done.stderr  # anisotropy 1: no azimuth needed


def test_layers_cannot_mix_generators(tmp_path):
    design = tmp_path / "d.toml"
    design.write_text('generator = "blender"\n[[layer]]\nF0 = 0.1\n[[layer]]\nF0 = 0.2\n')
    done = gabor_here("render", "--params", design, "--out", tmp_path / "x.png")
    assert done.returncode == 2 and "--generator: layers cannot mix" in done.stderr


def draw_snippet(gl, source: str, size: int, **uniforms) -> np.ndarray:
    """Draw a generated fragment program over size² px; rows top first (H×W float32)."""
    from viewer.gl.quad import Target
    from viewer.gl.shaders import shader_file

    vertex = Path(shader_file("fullscreen.vert")).read_text()
    if source.startswith("#version 300 es"):
        vertex = vertex.replace("#version 330 core", "#version 300 es")
    program = gl.ctx.program(vertex_shader=vertex, fragment_shader=source)
    for name, value in uniforms.items():
        program[name] = value
    target = Target(gl.ctx, (size, size))
    target.framebuffer.use()
    gl.ctx.viewport = (0, 0, size, size)
    gl.ctx.vertex_array(program, []).render(vertices=3)
    out = np.frombuffer(target.read((0, 0, size, size)), np.float32).reshape(size, size, 4)
    target.release()
    return out[::-1, :, 0]


@pytest.mark.parametrize("target, signal, dim", [("glsl330", "value", 2), ("gles300", "phase", 2),
                                                 ("shadertoy", "intensity", 2),
                                                 ("glsl330", "value", 3)])
def test_snippet_draws_the_render(gl, target, signal, dim):
    """`gabor snippet --generator blender` draws what `gabor render --generator blender`
    renders (same Vector mapping; Shadertoy: the unit square filling the height)."""
    from viewer.engines.blender import generate
    from viewer.engines.glsl import shadertoy_harness

    node = BlenderParams(anisotropy=0.4, dim=dim, z=0.25)
    source = generate(target, node, signal)
    size = 48
    if target == "shadertoy":
        got = draw_snippet(gl, shadertoy_harness(source), size, iResolution=(size, size, 1.0))
    else:
        got = draw_snippet(gl, source, size, viewResolution=(size, size), viewCenter=(0.5, 0.5),
                           viewZoom=float(size))
    scene = Scene(width=size, height=size, center=(0.5, 0.5), zoom=size, generator="blender",
                  blender=node, signal=signal, **solid_of(node))
    want = blender.render(scene)
    intensity = blender.render(Scene(**{**scene_kwargs(scene), "signal": "intensity"}))
    d = compare.differences(got, want, signal, intensity)
    assert np.std(want) > 1e-3 and np.mean(d <= 1e-4) >= 0.999


def test_snippet_3d_of_both_generators():
    """--dim 3 reaches the blender snippet (the 3-D node) and the l09 one (the slice of solid
    noise, docs/spec.md §12): each its own program."""
    done = gabor_here("snippet", "--target", "glsl330", "--generator", "blender", "--dim", "3",
                      "--z", "0.5", "--direction", "0,1,1")
    assert done.returncode == 0 and "(3-D)" in done.stdout and "#define BLENDER_Z 0.5" in done.stdout
    solid = gabor_here("snippet", "--target", "glsl330", "--dim", "3")
    assert solid.returncode == 0 and "gaborNoise3" in solid.stdout
    assert "BLENDER_Z" not in solid.stdout


@pytest.mark.parametrize("target", ["vulkan", "hlsl", "msl"])
def test_snippet_every_target(tmp_path, target):
    """Every target generates (hlsl/msl through SPIR-V) and names Blender's node."""
    import shutil

    if target != "vulkan" and not (shutil.which("glslangValidator") and shutil.which("spirv-cross")):
        pytest.skip("glslangValidator/spirv-cross missing (apt-get install glslang-tools spirv-cross)")
    done = gabor_here("snippet", "--target", target, "--generator", "blender",
                      "--blender-scale", "3", "--signal", "phase")
    assert done.returncode == 0, done.stderr
    assert "Blender's Gabor Texture node" in done.stdout
    if target == "vulkan" and shutil.which("glslangValidator"):
        import subprocess

        source = tmp_path / "b.frag"
        source.write_text(done.stdout)
        check = subprocess.run(["glslangValidator", "-V", str(source), "-o", str(tmp_path / "b.spv")],
                               capture_output=True, text=True)
        assert check.returncode == 0, check.stdout
