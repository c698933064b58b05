"""Start-up costs of the ``gabor`` commands, measured in fresh processes (``gabor bench``'s
start-up rows, docs/spec.md §14).

Two figures per command:

- **own import ms**: the cost of importing what the command imports *beyond numpy and
  OpenImageIO* (the package, moderngl, the stdlib modules it pulls in); **package import
  ms** the part of it spent in imports of ``viewer.*`` modules (with what only they pull in). Measured by running
  the command once, as the ``gabor`` entry point does (``viewer.cli.commands``), to record
  ``sys.modules`` in import order, then, in fresh processes, by importing numpy and
  OpenImageIO first and timing the import of the recorded rest. Neither step imports
  anything of its own (the record is plain text): what they would import would be missed
  (json, which the commands use) or charged to the command (runpy, which only ``python -m``
  uses).
- **process ms**: the whole command's wall time (interpreter start to exit), beside the
  bare interpreter and ``import numpy, OpenImageIO``.

The import figures are medians of the runs, with the fastest run's own figure beside them:
on a shared machine the median is the loaded figure and the fastest run the quiet one (what
the code costs without other work in the way).

The processes run with byte-code caching on, under a private ``PYTHONPYCACHEPREFIX``, so an
environment with PYTHONDONTWRITEBYTECODE (which recompiles every module of the package at each
start) measures what an installed package costs. Imports nothing of the project.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

RECORD = """
import atexit, sys
def _dump():  # writes the names without importing anything (json would be recorded)
    names = [n for n, m in sys.modules.items() if getattr(m, "__spec__", None) is not None]
    with open({out!r}, "w") as f:
        f.write("\\n".join(names))
atexit.register(_dump)
from viewer.cli import main  # as the ``gabor`` entry point runs it (runpy is python -m's)
try:
    main({argv!r})
except SystemExit:
    pass
"""
TIMED = """
import sys, time
import numpy, OpenImageIO
names = [n for n in open({record!r}).read().split() if n not in sys.modules]
total = package = 0.0
for name in names:
    if name not in sys.modules:
        start = time.perf_counter()
        try:
            __import__(name)  # (importlib itself is a module a command may import)
        except Exception:
            pass
        took = time.perf_counter() - start
        total += took
        package += took if name.split(".")[0] == "viewer" else 0.0
print(1e3 * total, 1e3 * package)
"""
FIRST_DRAW = """
import time
from viewer.core import Scene
from viewer.pipeline.choose import headless
renderer = headless({gl!r}).renderer
start = time.perf_counter()
renderer.render(Scene(width=64, height=64))
print(1e3 * (time.perf_counter() - start))
"""
HEAVY = ("numpy", "OpenImageIO", "moderngl", "imgui_bundle", "scipy", "trimesh")


def environment(cache: Path) -> dict:
    """The environment of a measured process: byte-code cached under `cache`."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = str(cache)
    return env


def _python(code: str, env: dict, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, cwd=cwd, timeout=120)


def modules_of(argv: list[str], env: dict, cwd: Path, scratch: Path) -> list[str]:
    """The modules a run of ``gabor ARGV`` has loaded when it exits, in import order."""
    out = scratch / "modules.txt"
    try:
        proc = _python(RECORD.format(out=str(out), argv=argv), env, cwd)
        if not out.exists():
            raise RuntimeError(f"gabor {' '.join(argv)} failed: {proc.stderr.strip()[-300:]}")
        return out.read_text().split()
    finally:
        out.unlink(missing_ok=True)


def wall_ms(command: list[str], env: dict, cwd: Path, runs: int) -> float:
    """Median wall time of a whole process, ms (after one warm-up run)."""
    times = []
    for index in range(runs + 1):
        start = time.perf_counter()
        subprocess.run(command, capture_output=True, env=env, cwd=cwd, timeout=120)
        if index:
            times.append(1e3 * (time.perf_counter() - start))
    return statistics.median(times)


def command_case(name: str, argv: list[str], env: dict, cwd: Path, scratch: Path,
                 runs: int) -> dict:
    """Own import ms, process ms and the heavy libraries loaded, for one command."""
    loaded = modules_of(argv, env, cwd, scratch)
    record = scratch / "record.txt"
    record.write_text("\n".join(loaded))
    try:
        pairs = [_python(TIMED.format(record=str(record)), env, cwd).stdout.split()
                 for _ in range(runs)]
    finally:
        record.unlink(missing_ok=True)
    own, package = ([float(p[i]) for p in pairs] for i in (0, 1))
    process = wall_ms([sys.executable, "-m", "viewer.cli", *argv], env, cwd, runs)
    return {"command": name, "own_import_ms": round(statistics.median(own), 1),
            "own_import_fastest_ms": round(min(own), 1),
            "package_import_ms": round(statistics.median(package), 1),
            "process_ms": round(process, 1),
            "heavy": [h for h in HEAVY if h in loaded]}


def run(work: Path, runs: int = 5, root: Path | None = None) -> dict:
    """The start-up rows: per command, and the interpreter and numpy + OpenImageIO alone.

    `work` is a scratch folder (byte-code cache, the render's output); `root` the checkout
    whose ``viewer`` runs (default: this one; another checkout gives an A/B)."""
    cwd = Path(root) if root else Path(__file__).resolve().parents[2]
    env = environment(work / "pycache")
    out = str(work / "startup.png")
    commands = {"--help": ["--help"], "info": ["info"],
                "snippet": ["snippet", "--target", "glsl330"],
                "render 16²": ["render", "--size", "16", "--quiet", "--out", out]}
    base = {"python -c pass": wall_ms([sys.executable, "-c", "pass"], env, cwd, runs),
            "import numpy, OpenImageIO": wall_ms(
                [sys.executable, "-c", "import numpy, OpenImageIO"], env, cwd, runs)}
    return {"baseline_ms": {k: round(v, 1) for k, v in base.items()},
            "commands": [command_case(n, a, env, cwd, work, runs) for n, a in commands.items()]}


def shader_cache(work: Path, gl: str = "auto", runs: int = 3) -> dict:
    """Mesa's shader disk cache: the first draw (compile + link + one 64² render) of a fresh
    process with an empty ``MESA_SHADER_CACHE_DIR`` (cold), then again with the same folder
    (warm: the driver finds the compiled program there). Median of `runs` pairs, ms."""
    cwd = Path(__file__).resolve().parents[2]
    cold, warm, stored = [], [], 0
    for index in range(runs):
        folder = work / f"mesa-cache-{index}"
        folder.mkdir()
        env = environment(work / "pycache")
        env.pop("MESA_SHADER_CACHE_DISABLE", None)
        env["MESA_SHADER_CACHE_DIR"] = str(folder)
        for times in (cold, warm):
            proc = _python(FIRST_DRAW.format(gl=gl), env, cwd)
            if proc.returncode:
                return {"skipped": proc.stderr.strip().splitlines()[-1]}
            times.append(float(proc.stdout.strip()))
        stored = sum(f.stat().st_size for f in folder.rglob("*") if f.is_file())
    cold_ms, warm_ms = statistics.median(cold), statistics.median(warm)
    return {"cold_first_draw_ms": round(cold_ms, 1), "warm_first_draw_ms": round(warm_ms, 1),
            "cache_bytes": stored, "hit": warm_ms < 0.5 * cold_ms}
