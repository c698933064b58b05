"""The wheel carries the shaders, and an installed `gabor` works outside the checkout (docs/spec.md §6).

Builds the wheel from the checkout, installs it into a fresh virtual environment (its
dependencies come from the package registry through pip's cache) and renders from a folder
that is not the checkout. Every step has its own subprocess timeout (no pytest-timeout here).
"""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO
from viewer.io.images import read


def _env() -> dict:
    """The environment without anything that would point Python at the checkout."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV", "PYTHONSTARTUP")}
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    return env


def _run(argv, timeout, cwd) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(a) for a in argv], capture_output=True, text=True, env=_env(),
                          timeout=timeout, cwd=cwd)
    assert proc.returncode == 0, (f"{argv} → rc={proc.returncode}\nstdout={proc.stdout[-3000:]}\n"
                                  f"stderr={proc.stderr[-3000:]}")
    return proc


def _inside(path: Path, folder: Path) -> bool:
    return path.resolve().is_relative_to(folder.resolve())


@pytest.mark.slow
def test_installed_wheel_renders_outside_the_checkout(tmp_path):
    dist, venv, work = tmp_path / "dist", tmp_path / "venv", tmp_path / "work"
    work.mkdir()
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
          "-w", dist, REPO], timeout=120, cwd=tmp_path)
    wheels = list(dist.glob("*.whl"))
    assert len(wheels) == 1, wheels
    with zipfile.ZipFile(wheels[0]) as wheel:
        names = set(wheel.namelist())
        entry_points = next((wheel.read(n).decode() for n in names
                             if n.endswith(".dist-info/entry_points.txt")), "")
    for shader in ("viewer/shaders/lib/gabor.glsl", "viewer/shaders/app/render.frag"):
        assert shader in names, sorted(names)
    assert "gabor = viewer.cli:main" in entry_points

    # A venv without its own pip (ensurepip alone took 3 s): this pip installs into it.
    _run([sys.executable, "-m", "venv", "--without-pip", venv], timeout=120, cwd=tmp_path)
    python, gabor = venv / "bin" / "python", venv / "bin" / "gabor"
    _run([sys.executable, "-m", "pip", "--python", python, "install", "--quiet", wheels[0]],
         timeout=300, cwd=tmp_path)
    assert gabor.is_file()

    proc = _run([gabor, "render", "--size", "64", "--out", "out.png"], timeout=120, cwd=work)
    out = work / "out.png"
    assert out.is_file(), proc.stdout
    image, record = read(out)
    assert image.shape == (64, 64, 1) and np.std(image) > 0
    assert record["scene"]["width"] == record["scene"]["height"] == 64

    probe = _run([python, "-c", "import viewer, viewer.gl.shaders; print(viewer.__file__); "
                                "print(viewer.gl.shaders.shader_dir())"], timeout=60, cwd=work)
    package, shaders = (Path(line) for line in probe.stdout.split("\n")[:2])
    assert _inside(package, venv) and not _inside(package, REPO), package
    assert _inside(shaders, venv) and not _inside(shaders, REPO), shaders
    assert (shaders / "lib" / "gabor.glsl").is_file()
