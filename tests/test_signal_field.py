"""The signal fields of the scene (docs/spec.md §10): checks, flags, params files, metadata."""

from __future__ import annotations

import pytest

from conftest import gabor_here
from viewer.core import Scene
from viewer.core.model.checks import ParamError


@pytest.mark.parametrize("flag,value,expected", [
    ("signal", "bogus", "--signal: must be one of value, imag, phase, intensity, phasor"),
    ("profile", "triangle", "--profile: must be one of sine, sawtooth, square"),
    ("duty", "1", "--duty: must be in (0, 1)"),
    ("duty", "0", "--duty: must be in (0, 1)"),
    ("duty", "nan", "--duty: must be a finite number in (0, 1)"),
])
def test_bad_signal_flags_exit_2_one_line(tmp_path, flag, value, expected):
    out = tmp_path / "x.png"
    result = gabor_here("render", f"--{flag}", value, "--backend", "numpy", "--size", "8",
                        "--out", str(out))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"gabor: error: {expected}"), lines
    assert not out.exists()


def test_defaults_are_not_stored():
    """A default scene's metadata has no signal keys: files made before stay byte-identical."""
    stored = Scene().to_dict()
    assert not {"signal", "profile", "duty"} & set(stored)
    phasor = Scene(signal="phasor", profile="square", duty=0.25).to_dict()
    assert (phasor["signal"], phasor["profile"], phasor["duty"]) == ("phasor", "square", 0.25)
    assert Scene.from_dict(phasor) == Scene(signal="phasor", profile="square", duty=0.25)


def test_params_file_keys(tmp_path):
    from viewer.io.paramsfile import resolve

    design = tmp_path / "d.toml"
    design.write_text('signal = "phasor"\nprofile = "sawtooth"\nduty = 0.2\n')
    scene, _ = resolve({}, params_file=str(design))
    assert (scene.signal, scene.profile, scene.duty) == ("phasor", "sawtooth", 0.2)
    scene, _ = resolve({"signal": "phase"}, params_file=str(design))  # a flag wins
    assert scene.signal == "phase"


def test_scene_checks_name_the_flag():
    with pytest.raises(ParamError, match="--duty"):
        Scene(duty=1.5)
    with pytest.raises(ParamError, match="--signal"):
        Scene(signal="Value")
