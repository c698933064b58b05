"""`gabor snippet --target osl --dim 3` (shaders/lib/gabor3.osl) and `--generator blender`
(shaders/lib/blender_gabor.osl), compiled by Cycles' OSL and rendered in Blender (bpy, the
optional Blender venv: skipped with the reason where absent) on the plane whose object
coordinates are `gabor render`'s: the solid noise within 1e-3 of `gabor render --dim 3` on
≥ 99 % of pixels, the node's three outputs within 1e-3 of `gabor render --generator blender`
and of Blender's own Gabor node, and the arithmetic float bits the node's hash reads equal
to the IEEE bits; bad scenes refused in one line."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from conftest import REPO, gabor_here
from test_osl import BAND, ISO, NO_BLENDER, compare, region
from viewer.api import picture, render_scene
from viewer.core import Scene
from viewer.core.blender.node import BlenderParams
from viewer.core.model.presets import PRESETS
from viewer.engines import registry

SIZE = dict(width=64, height=48)
SOLID = {  # near the origin: Cycles' coordinates are float32
    "anisotropic": Scene(params=PRESETS["report-aniso-2"], **SIZE, center=(37.0, -12.0), dim=3,
                         z=5.5, direction=(1.0, 0.5, 0.25)),
    "isotropic": Scene(params=ISO, **SIZE, center=(-20.0, 8.0), dim=3, z=-13.0,
                       zoom=1.5),  # the shader's zoom: Coordinate / zoom is px of the noise
    "band-limited": Scene(params=BAND, **SIZE, center=(3.0, 40.0), dim=3, z=2.0,
                          elevation_min=-0.3, elevation_max=0.9),
}
NODE = dict(generator="blender", **SIZE, zoom=64.0)
NODES = {  # Blender's Vector space; negative cells (the hash's sign bits) included
    "2d-a0.5": Scene(**NODE, center=(0.5, 0.5),
                     blender=BlenderParams(scale=7, frequency=3, anisotropy=0.5, orientation=1)),
    "2d-a0": Scene(**NODE, center=(-2.3, 1.7), blender=BlenderParams(anisotropy=0.0)),
    "3d-a0.5": Scene(**NODE, center=(0.5, -0.5), dim=3, z=-1.7, direction=(0.2, -0.5, 0.7),
                     blender=BlenderParams(scale=4, anisotropy=0.5)),
    "3d-a1": Scene(**NODE, center=(1.5, 0.5), dim=3, z=0.3, direction=(1.0, 0.5, 0.25)),
}
OUTPUTS = ("Value", "Phase", "Intensity")

# x over the plane (-4 … 4) × (-3 … 3): the top rows small integers (0 and negatives), the
# rest Coordinate x scaled by 2^(-120 … 120): every exponent's mantissas and signs
BITS = """
shader float_bits(point Coordinate = P, output float High = 0.0, output float Low = 0.0,
                  output float X = 0.0)
{
    float x = Coordinate[1] > 2.5 ? floor(4.0 * Coordinate[0])
                                  : Coordinate[0] * blenderPow2((int)floor(40.0 * Coordinate[1]));
    int bits = blenderFloatBits(x);
    High = (float)((bits >> 16) & 65535);
    Low = (float)(bits & 65535);
    X = x;
}
"""


def node_inputs(scene: Scene) -> dict:
    node = scene.blender
    return {"dim": node.dim, "scale": node.scale, "frequency": node.frequency,
            "anisotropy": node.anisotropy, "orientation": node.orientation,
            "direction": list(node.direction), "z": node.z}


@pytest.fixture(scope="module")
def cycles(tmp_path_factory):
    """Every case rendered by Cycles (bench/blender_node.py --osl-jobs: one Blender process):
    {(kind, case, output): H×W×3 float32}; kind "solid", "osl" (our node shader), "node"
    (Blender's, all outputs as RGB) or "bits"."""
    if NO_BLENDER:
        pytest.skip(NO_BLENDER)
    folder = tmp_path_factory.mktemp("cycles")
    jobs = []

    def add(key, source=None, **job):
        out = folder / ("-".join(key) + ".exr")
        jobs.append({**({"osl": str(source)} if source else {}), "out": str(out),
                     "key": key, **job})

    for name, scene in SOLID.items():
        source = folder / f"solid-{name}.osl"
        source.write_text(registry.generate("osl", scene))
        add(("solid", name, "Value"), source,
            region=[scene.zoom * x for x in region(scene)])  # output px
    for name, scene in NODES.items():
        source = folder / f"osl-{name}.osl"
        source.write_text(registry.generate("osl", scene))
        for output in OUTPUTS:
            add(("osl", name, output), source, region=region(scene), output=output)
    bits = folder / "bits.osl"
    with open(REPO / "shaders" / "lib" / "blender_gabor.osl") as file:
        bits.write_text(file.read() + BITS)
    for output in ("High", "Low", "X"):
        add(("bits", "bits", output), bits, region=[-4.0, -3.0, 4.0, 3.0], output=output)
    for name, scene in NODES.items():  # last: the node's inputs stay set for later jobs
        add(("node", name, "all"), region=region(scene), node=node_inputs(scene))
    (folder / "jobs.json").write_text(json.dumps(jobs))
    done = subprocess.run([str(compare.blender_python()), str(compare.HARNESS), "--osl-jobs",
                           str(folder / "jobs.json"), "--size", "64x48", "--threads", "1"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, (done.stdout + done.stderr)[-1500:]
    return {tuple(job["key"]): compare.read_exr(job["out"]) for job in jobs}


@pytest.mark.slow
@pytest.mark.parametrize("case", SOLID)
def test_cycles_renders_solid_noise(cycles, case):
    scene = SOLID[case]
    got = cycles[("solid", case, "Value")][..., 0].astype(np.float64)
    want = picture(render_scene(scene, "gl", "egl"), scene)
    assert got.shape == want.shape and want.std() > 0.05
    error = np.abs(got - want)
    assert np.mean(error <= 1e-3) >= 0.99, (error.max(), np.mean(error <= 1e-3))


@pytest.mark.slow
@pytest.mark.parametrize("case", NODES)
def test_cycles_renders_blenders_node(cycles, case):
    """The OSL node = `gabor render --generator blender` = Blender's Gabor node, each output
    within 1e-3 on ≥ 99 % of pixels (the phase modulo 1 where the intensity is ≥ 1e-3)."""
    scene = NODES[case]
    node = cycles[("node", case, "all")]
    for index, output in enumerate(OUTPUTS):
        signal = output.lower()
        ours = render_scene(scene_with(scene, signal), "gl", "egl")
        got = cycles[("osl", case, output)][..., 0]
        assert ours.std() > 0.05
        for truth in (ours, node[..., index]):
            d = compare.differences(got, truth, signal, node[..., 2])
            assert np.mean(d <= 1e-3) >= 0.99, (output, d.max(), np.mean(d <= 1e-3))


def scene_with(scene: Scene, signal: str) -> Scene:
    return Scene(generator="blender", width=scene.width, height=scene.height,
                 center=scene.center, zoom=scene.zoom, dim=scene.dim, z=scene.z,
                 direction=scene.direction, blender=BlenderParams(
                     scale=scene.blender.scale, frequency=scene.blender.frequency,
                     anisotropy=scene.blender.anisotropy,
                     orientation=scene.blender.orientation), signal=signal)


@pytest.mark.slow
def test_arithmetic_float_bits_are_the_ieee_bits(cycles):
    """blenderFloatBits in Cycles = numpy's view of the same float32 as uint32, exactly, for
    zero, small integers of both signs and floats of every exponent from 2^-120 to 2^122."""
    x = cycles[("bits", "bits", "X")][..., 0].astype(np.float32)
    high, low = (cycles[("bits", "bits", name)][..., 0] for name in ("High", "Low"))
    got = high.astype(np.uint64) * 65536 + low.astype(np.uint64)
    want = x.view(np.uint32).astype(np.uint64)
    exponents = np.unique((want >> 23) & 255)
    assert (x == 0).any() and (x < 0).any() and len(exponents) > 200
    assert np.array_equal(got, want), np.argwhere(got != want)[:5]


def test_the_shaders_parameters_are_the_flags_values():
    solid = registry.generate("osl", SOLID["band-limited"])
    for line in ("vector Offset = vector(0.0, 0.0, 2.0),", "float elevationMax = 0.9,",
                 "float azimuthMin = -0.4,", "int seed = -1294967296,", "int mode = 2,"):
        assert line in solid, line
    assert "gabor3BandLimits(g," in solid and "#include" not in solid
    node = registry.generate("osl", NODES["3d-a0.5"])
    for line in ("float Scale = 4.0,", "float Anisotropy = 0.5,",
                 "vector Direction = vector(0.2, -0.5, 0.7),",
                 "vector Offset = vector(0.0, 0.0, -1.7),", "output float Intensity = 0.0)"):
        assert line in node, line
    assert "blenderGabor3(Coordinate + Offset" in node
    flat = registry.generate("osl", NODES["2d-a0"])
    assert "float Orientation = 0.7853981633974483," in flat and "Offset" not in flat


def test_cli_writes_them_and_refuses_the_filter(tmp_path):
    out = tmp_path / "solid.osl"
    done = gabor_here("snippet", "--target", "osl", "--dim", "3", "--z", "4", "--out", out)
    assert done.returncode == 0, done.stderr
    assert "vector Offset = vector(0.0, 0.0, 4.0)," in out.read_text()
    node = gabor_here("snippet", "--target", "osl", "--generator", "blender", "--dim", "3")
    assert node.returncode == 0 and "blenderGabor3(" in node.stdout, node.stderr
    for extra in (("--dim", "3"), ("--generator", "blender")):
        refused = gabor_here("snippet", "--target", "osl", *extra, "--filter",
                             "--out", tmp_path / "x")
        assert refused.returncode == 2 and refused.stderr.count("\n") == 1, refused.stderr
        assert "--filter" in refused.stderr and not (tmp_path / "x").exists()


@pytest.mark.parametrize("target", ("osl", "materialx", "godot", "unity", "unreal"))
def test_truncated_ports_refuse_the_smooth_window(tmp_path, target):
    """Their kernels are truncated at the radius: --kernel-window smooth would draw another
    noise than `gabor render`'s, so it is refused in one line, nothing written."""
    refused = gabor_here("snippet", "--target", target, "--kernel-window", "smooth",
                         "--out", tmp_path / "x")
    assert refused.returncode == 2 and refused.stderr.count("\n") == 1, refused.stderr
    assert "--kernel-window" in refused.stderr and not (tmp_path / "x").exists()
