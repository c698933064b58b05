"""The README's Python examples run as pasted, and what they save round-trips through
``gabor render --params-from``; viewer.save refuses what would store wrong metadata."""

from __future__ import annotations

import re

import numpy as np
import pytest

import viewer
from viewer.io.images import read
from conftest import REPO, run_gabor


def python_blocks() -> list[str]:
    text = (REPO / "README.md").read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.DOTALL)


def test_readme_python_examples_run_and_round_trip(gl, tmp_path, monkeypatch):
    blocks = python_blocks()
    assert len(blocks) >= 2
    monkeypatch.chdir(tmp_path)
    namespace = {}  # the blocks follow on from each other, as in one session
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)
    written = sorted(p for p in tmp_path.iterdir() if p.suffix in (".exr", ".png"))
    assert [p.name for p in written] == ["design.png", "noise.exr"]
    for path in written:
        again = tmp_path / f"again{path.suffix}"
        result = run_gabor("render", "--params-from", path, "--out", again, cwd=tmp_path)
        assert result.returncode == 0, result.stderr
        (ours, record), (theirs, _) = read(path), read(again)
        assert ours.shape == theirs.shape
        # noise.exr: raw float values, exactly; design.png: host colours against the GL
        # pass (within 1e-6, so at most one 8-bit step)
        tolerance = 0.0 if record["raw"] else 1.0 / 255 + 1e-6
        assert np.abs(ours - theirs).max() <= tolerance, path.name
    _, record = read(tmp_path / "noise.exr")
    assert record["scene"]["center"] == [1000.0, 0.0] and record["scene"]["zoom"] == 2.0


def test_save_refuses_parameters_and_mismatched_arrays(tmp_path):
    p = viewer.GaborParams(impulses=4)
    scene = viewer.Scene(params=p, width=16, height=8)
    values = viewer.render_scene(scene, "numpy")
    with pytest.raises(TypeError, match="Scene"):
        viewer.save(tmp_path / "a.exr", values, p, raw=True)
    with pytest.raises(ValueError, match=r"\(8, 16\)"):
        viewer.save(tmp_path / "a.exr", values.T, scene, raw=True)
    panels = viewer.Scene(params=p, width=16, height=8, view="panels")
    with pytest.raises(ValueError):
        viewer.save(tmp_path / "a.exr", values, panels, raw=True)
    viewer.save(tmp_path / "p.exr", viewer.render_scene(panels, "numpy"), panels, raw=True)
    assert not (tmp_path / "a.exr").exists() and (tmp_path / "p.exr").exists()
