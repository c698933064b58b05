"""`gabor snippet --target osl`: compiled by Cycles' OSL and rendered in Blender (bpy, the
optional Blender venv: skipped with the reason where absent) on the plane whose object
coordinates are `gabor render`'s px, the picture within 1e-3 of `gabor render`'s on ≥ 99 % of
pixels, for every mode, tileable noise and the signals; bad scenes refused in one line."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO, gabor_here
from viewer.api import picture, render_scene
from viewer.core import GaborParams, Scene
from viewer.core.model.presets import PRESETS
from viewer.engines import osl

spec = importlib.util.spec_from_file_location("blender_compare", REPO / "bench" / "blender_compare.py")
compare = sys.modules.setdefault("blender_compare", importlib.util.module_from_spec(spec))
if not hasattr(compare, "why_no_blender"):
    spec.loader.exec_module(compare)
NO_BLENDER = compare.why_no_blender()

ISO = GaborParams(**{**PRESETS["report-iso-1"].to_dict(), "seed": 3_000_000_000})  # > 2^31
BAND = GaborParams(**{**ISO.to_dict(), "mode": "band-limited", "F0_min": 0.08, "F0_max": 0.25,
                      "omega_min": -0.4, "omega_max": 1.1})
CASES = {  # near the origin: Cycles' coordinates are float32
    "anisotropic": Scene(params=PRESETS["report-aniso-2"], width=64, height=48,
                         center=(37.0, -12.0)),
    "isotropic": Scene(params=ISO, width=64, height=48, center=(-20.0, 8.0)),
    "band-limited": Scene(params=BAND, width=64, height=48, center=(3.0, 40.0)),
    "tileable": Scene(params=ISO, width=64, height=48, center=(10.0, -5.0), tileable=True),
    "phasor": Scene(params=BAND, width=64, height=48, signal="phasor", profile="square",
                    duty=0.3),
    "intensity": Scene(params=ISO, width=64, height=48, signal="intensity"),
    "anisotropic-zoom2.5": Scene(params=PRESETS["report-aniso-2"], width=64, height=48,
                                 center=(-9.0, 14.0), zoom=2.5),  # the shader's zoom
}


def shader_of(scene: Scene) -> str:
    return osl.generate(scene.params, scene.grid() if scene.tileable else None,
                        (scene.signal, scene.profile, scene.duty), zoom=scene.zoom)


def region(scene: Scene) -> list[float]:
    """The plane's object coordinates under the view: `gabor render`'s px."""
    (cx, cy), (w, h), zoom = scene.center, scene.size, scene.zoom
    return [cx - w / 2 / zoom, cy - h / 2 / zoom, cx + w / 2 / zoom, cy + h / 2 / zoom]


FILTERED = {  # zoom 1/2: each output pixel averages over 2×2 noise px (docs/spec.md §3)
    name: Scene(params=params, width=64, height=48, center=center, zoom=0.5, filter=True)
    for name, params, center in (("anisotropic", PRESETS["report-aniso-2"], (5.0, 12.0)),
                                 ("isotropic", ISO, (-3.0, 2.0)),
                                 ("band-limited", BAND, (3.0, 40.0)))}


@pytest.fixture(scope="module")
def cycles(tmp_path_factory):
    """Every case's shader rendered by Cycles over the scene's px (bench/blender_node.py
    --osl-jobs: one Blender process): {("plain" | "filtered", case): Value}."""
    if NO_BLENDER:
        pytest.skip(NO_BLENDER)
    folder = tmp_path_factory.mktemp("cycles")
    jobs = []
    for kind, cases in (("plain", CASES), ("filtered", FILTERED)):
        for name, scene in cases.items():
            code = osl.generate(scene.params, filtered=True, width=scene.filter_width) \
                if kind == "filtered" else shader_of(scene)
            source = folder / f"{kind}-{name}.osl"
            source.write_text(code)
            scale = 1.0 if kind == "filtered" else scene.zoom  # Coordinate: zoom · noise px
            jobs.append({"osl": str(source), "out": str(folder / f"{kind}-{name}.exr"),
                         "region": [scale * x for x in region(scene)], "key": (kind, name)})
    (folder / "jobs.json").write_text(json.dumps(jobs))
    done = subprocess.run([str(compare.blender_python()), str(compare.HARNESS), "--osl-jobs",
                           str(folder / "jobs.json"), "--size", "64x48", "--threads", "1"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, (done.stdout + done.stderr)[-1500:]
    return {tuple(job["key"]): compare.read_exr(job["out"])[..., 0] for job in jobs}


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES)
def test_cycles_renders_gabor_render(cycles, case):
    scene = CASES[case]
    got = cycles[("plain", case)]
    want = picture(render_scene(scene, "gl", "egl"), scene)
    assert got.shape == want.shape and want.std() > 0.05
    error = np.abs(got.astype(np.float64) - want)
    assert np.mean(error <= 1e-3) >= 0.99, (error.max(), np.mean(error <= 1e-3))


@pytest.mark.slow
@pytest.mark.parametrize("case", FILTERED)
def test_cycles_filters_from_the_derivatives(cycles, case):
    """filtered = 1: the footprint from Dx/Dy of Coordinate (Cycles' ray differentials) gives
    `gabor render --filter`'s picture within 1e-3 on ≥ 99 % of pixels, which the unfiltered
    noise is far from."""
    scene = FILTERED[case]
    got = cycles[("filtered", case)].astype(np.float64)
    want = picture(render_scene(scene, "gl", "egl"), scene)
    plain = Scene(**{**{k: getattr(scene, k) for k in ("params", "width", "height", "center",
                                                        "zoom")}, "filter": False})
    error = np.abs(got - want)
    assert np.mean(error <= 1e-3) >= 0.99, (error.max(), np.mean(error <= 1e-3))
    unfiltered = picture(render_scene(plain, "gl", "egl"), plain)
    assert np.mean(np.abs(got - unfiltered) <= 1e-3) < 0.5


@pytest.mark.skipif(NO_BLENDER is not None, reason=str(NO_BLENDER))
def test_cycles_reports_a_broken_shader(tmp_path):
    """The compile is real: one type error and the harness exits naming the file and line."""
    code = shader_of(CASES["isotropic"]).replace("int k = 0;", "int k = vector(0);", 1)
    source = tmp_path / "bad.osl"
    source.write_text(code)
    done = subprocess.run([str(compare.blender_python()), str(compare.HARNESS), "--osl",
                           str(source), "--out", str(tmp_path / "x.exr"), "--size", "16"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode != 0 and "bad.osl:" in done.stdout + done.stderr
    assert not (tmp_path / "x.exr").exists()


def test_shader_parameters_are_the_flags_values():
    text = shader_of(CASES["band-limited"])
    for line in ("float F0min = 0.08,", "float omegaMax = 1.1,", "int mode = 2,",
                 "int seed = -1294967296,"):  # 3e9 as a 32-bit word
        assert line in text, line
    assert text.count("shader gabor_noise(") == 1


def test_cli_writes_the_shader_and_refuses_what_it_lacks(tmp_path):
    out = tmp_path / "gabor.osl"
    done = gabor_here("snippet", "--target", "osl", "--signal", "phase", "--zoom", "2",
                      "--out", out)
    assert done.returncode == 0, done.stderr
    assert "int signal = GABOR_SIGNAL_PHASE," in out.read_text()
    assert "float zoom = 2.0," in out.read_text()
    refused = gabor_here("snippet", "--target", "osl", "--kernel-window", "smooth",
                         "--out", tmp_path / "x")
    assert refused.returncode == 2 and refused.stderr.count("\n") == 1, refused.stderr
    assert "--kernel-window" in refused.stderr and not (tmp_path / "x").exists()
