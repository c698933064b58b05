"""The README's examples run as pasted: its Python blocks (and what they save round-trips
through ``gabor render --params-from``), its shell blocks (those that open a window in
reduced form, --frames 3, as their marker says); viewer.save refuses what would store wrong
metadata."""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys

import numpy as np
import pytest

import viewer
from viewer.io.images import read
from conftest import REPO, gabor_here
from test_window import display  # noqa: F401 (the fixture: an Xvfb of the tests' own)


def python_blocks() -> list[str]:
    text = (REPO / "README.md").read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.DOTALL)


@pytest.mark.slow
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
        result = gabor_here("render", "--params-from", path, "--out", again)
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


SHELL_BLOCK = re.compile(r"(?:<!-- readme-test: (\w+)[^>]*-->\n)?```sh\n(.*?)```", re.DOTALL)


def shell_blocks() -> list[tuple[str, list[str]]]:
    """The README's ```sh blocks: (marker, command lines without comments); unmarked: run."""
    text = (REPO / "README.md").read_text()
    return [(marker or "run", [line.split("  #")[0].strip() for line in body.splitlines()
                               if line.strip() and not line.startswith("#")])
            for marker, body in SHELL_BLOCK.findall(text)]


def gabor_args(line: str, frames: int | None = None) -> list[str]:
    """The arguments of a README line `gabor …`, in reduced form (--frames N) for a window;
    examples/… read from the checkout, so that it runs in a scratch folder (its relative
    outputs land there, not in the checkout)."""
    words = [str(REPO / w) if w.startswith("examples/") else w for w in shlex.split(line)]
    assert words[0] == "gabor", line
    if frames is not None:
        if "--frames" in words:
            words[words.index("--frames") + 1] = str(frames)
        else:
            words += ["--frames", str(frames)]
    return words[1:]


@pytest.mark.slow
def test_every_readme_shell_block_is_marked_or_runs(tmp_path, monkeypatch):
    blocks = shell_blocks()
    assert {marker for marker, _ in blocks} <= {"run", "skip", "window"}
    monkeypatch.chdir(tmp_path)
    for marker, lines in blocks:
        if marker != "run":
            continue
        for line in lines:
            done = gabor_here(*gabor_args(line))
            assert done.returncode == 0, (line, done.stderr)


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("Xvfb") is None, reason="Xvfb missing")
def test_readme_window_commands_run_reduced(display, tmp_path):
    lines = [line for marker, block in shell_blocks() if marker == "window" for line in block]
    assert len(lines) >= 4
    for line in lines:
        command = [sys.executable, "-m", "viewer.cli", *gabor_args(line, frames=3)]
        done = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True,
                              timeout=300, env={**os.environ, "DISPLAY": display,
                                                "PYTHONPATH": str(REPO)})
        assert done.returncode == 0, (line, done.stderr)
    assert (tmp_path / "shot.png").exists()  # the screenshot line saved the window


def test_the_docs_say_how_to_reach_bare_gabor_and_their_snippet_synopses_run():
    """The README's commands type bare `gabor` (Quick start says how to put it on PATH once);
    a `gabor snippet` synopsis in the docs names the --target it requires."""
    readme = (REPO / "README.md").read_text()
    quick = readme.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    assert "`. .venv/bin/activate`" in quick
    for name in ("README.md", "docs/snippet.md", "docs/spec.md"):
        for span in re.findall(r"`(gabor snippet [^`]*\[[^`]*)`", (REPO / name).read_text()):
            assert "--target" in span, (name, span)
