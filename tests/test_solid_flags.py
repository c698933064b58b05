"""The solid-noise flags and keys (docs/spec.md §12): they reach the scene, the params file
and the metadata; 2-D scenes keep their files; bad values exit 2 with one line."""

from __future__ import annotations

import math

import pytest

from viewer.core import GaborParams, Scene
from viewer.io.paramsfile import resolve

from conftest import gabor_here


def test_flags_reach_the_scene():
    scene, _ = resolve({"dim": "3", "z": "-12.5", "direction": "0,0,2", "mode": "band-limited",
                        "elevation_min": "-0.5", "elevation_max": "1"})
    assert (scene.dim, scene.z, scene.direction) == (3, -12.5, (0.0, 0.0, 2.0))
    assert (scene.elevation_min, scene.elevation_max) == (-0.5, 1.0)
    assert scene.solid.unit == (0.0, 0.0, 1.0)
    # σ of the 3-D closed form, not the 2-D one
    p = scene.params
    C = scene.solid.carrier_energy
    assert scene.sigma ** 2 == pytest.approx(p.impulses / p.radius ** 3 / 3 * p.K ** 2 / 2
                                             * (2 * p.a ** 2) ** -1.5 * (1 + C), rel=1e-12)


def test_params_file_keys_and_metadata_round_trip(tmp_path):
    path = tmp_path / "solid.toml"
    path.write_text('dim = 3\nz = 40.0\ndirection = [1, 1, 0]\nmode = "isotropic"\n')
    scene, _ = resolve({}, params_file=str(path))
    assert (scene.dim, scene.z, scene.direction) == (3, 40.0, (1.0, 1.0, 0.0))
    stored = scene.to_dict()
    assert stored["dim"] == 3 and stored["direction"] == [1.0, 1.0, 0.0]
    assert Scene.from_dict(stored) == scene


def test_two_d_metadata_unchanged():
    assert not {"dim", "z", "direction", "elevation_min"} & set(Scene().to_dict())
    assert Scene(direction=(0, 1, 0)).solid is None and Scene().sigma == GaborParams().sigma


def test_default_direction_follows_omega0():
    scene = Scene(params=GaborParams(omega0=1.0), dim=3)
    assert scene.solid.unit == pytest.approx((math.cos(1.0), math.sin(1.0), 0.0))


@pytest.mark.parametrize("args, flag", [
    (["--dim", "4"], "--dim"), (["--dim", "x"], "--dim"), (["--dim", "3", "--z", "inf"], "--z"),
    (["--dim", "3", "--direction", "0,0,0"], "--direction"),
    (["--dim", "3", "--direction", "1,2"], "--direction"),
    (["--dim", "3", "--direction", "1,nan,0"], "--direction"),
    (["--dim", "3", "--mode", "band-limited", "--elevation-min", "2"], "--elevation-min"),
    (["--dim", "3", "--mode", "band-limited", "--elevation-min", "1", "--elevation-max", "0"],
     "--elevation-min"),
    (["--dim", "3", "--tileable"], "--dim"), (["--dim", "3", "--view", "plane"], "--dim"),
    # flags the scene would ignore (viewer.core.model.applicable)
    (["--z", "5"], "--z"), (["--direction", "1,0,0"], "--direction"),
    (["--dim", "3", "--mode", "isotropic", "--direction", "1,0,0"], "--direction"),
    (["--elevation-min", "0"], "--elevation-min"), (["--dim", "3", "--elevation-max", "1"],
                                                     "--elevation-max"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, args, flag):
    out = tmp_path / "x.png"
    done = gabor_here("render", *args, "--size", "16", "--out", out)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"gabor: error: {flag}:"), done.stderr
    assert not out.exists()
