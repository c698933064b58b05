"""``gabor bench``'s performance sections (docs/spec.md §14): the noise view's two GL paths
A/B, start-up, Mesa's shader cache, and whole processes against Blender's Gabor Texture node.

Each A/B is measured in one process, back to back, so load on a shared machine skews both
sides alike; the tables say the renderer they ran on.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..core.model.params import GaborParams
from ..core.model.scene import Scene
from . import startup

ROOT = Path(__file__).resolve().parents[2]  # the checkout
# the Blender venv (make blender-venv): in this checkout, or beside the running venv
BLENDER_VENVS = (ROOT / ".venv-blender", Path(sys.prefix).parent / ".venv-blender")
BLENDER_HARNESS = ROOT / "bench" / "blender_node.py"
BLENDER_IMPULSES = 8  # the node's fixed impulses per cell; its cells are its kernel radius
BLENDER_SIZES = (512, 2048)



def markdown(head: tuple, align: str, rows) -> list[str]:
    """A Markdown table's lines: the `head` row, the alignment row (`align`: one letter a
    column, r right, l left) and one line per row of cell strings."""
    bar = "|" + "|".join("---:" if side == "r" else "---" for side in align) + "|"

    def line(cells):
        return f"| {' | '.join(cells)} |"
    return [line(head), bar, *map(line, rows)]


def timed(render, runs: int) -> float:
    """Median ms of `runs` calls after one warm-up."""
    render()
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        render()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def path_case(renderer, size: int, impulses: float, mode: str, runs: int) -> dict:
    """One scene drawn by the quads and by the impulse table (forced on): ms each, their
    largest difference in σ, and the renderer's own choice under ``auto``."""
    scene = Scene(params=GaborParams(impulses=impulses, mode=mode), width=size, height=size)
    saved, out = renderer.fast_path, {}
    try:
        for setting in ("off", "on"):
            renderer.fast_path = setting
            out[setting] = (timed(lambda: renderer.render(scene), runs), renderer.render(scene))
        renderer.fast_path = "auto"
        auto = "table" if renderer.uses_table(scene) else "quads"
    finally:
        renderer.fast_path = saved
    (quads_ms, quads), (table_ms, table) = out["off"], out["on"]
    return {"size": size, "impulses": impulses, "mode": mode, "quads_ms": round(quads_ms, 2),
            "table_ms": round(table_ms, 2), "table_over_quads": round(table_ms / quads_ms, 2),
            "max_diff_sigma": float(abs(table.astype("f8") - quads).max() / scene.sigma),
            "auto": auto}


def path_table(cases: list[dict], renderer: str) -> list[str]:
    return ["", f"Paths of the noise view (renderer: {renderer}; median ms, A/B in one process)",
            "", *markdown(("size", "impulses", "mode", "quads ms", "table ms", "table / quads",
                           "max Δ / σ", "auto takes"), "rrlrrrrl",
                          [[f"{c['size']}²", f"{c['impulses']:g}", c["mode"],
                            f"{c['quads_ms']:.1f}", f"{c['table_ms']:.1f}",
                            f"{c['table_over_quads']:.2f}", f"{c['max_diff_sigma']:.1e}",
                            c["auto"]] for c in cases])]


def startup_section(runs: int, gl: str = "auto") -> dict:
    """Start-up rows and the shader-cache measurement (viewer/bench/startup.py)."""
    with tempfile.TemporaryDirectory(prefix="gabor-startup-") as folder:
        rows = startup.run(Path(folder), runs)
    with tempfile.TemporaryDirectory(prefix="gabor-shadercache-") as folder:
        rows["shader_cache"] = startup.shader_cache(Path(folder), gl)
    return rows


def startup_table(section: dict) -> list[str]:
    base = section["baseline_ms"]
    lines = ["", "Start-up (fresh processes, median ms; byte code cached)", "",
             f"python -c pass: {base['python -c pass']:.0f} ms; import numpy, OpenImageIO: "
             f"{base['import numpy, OpenImageIO']:.0f} ms", "",
             *markdown(("command", "imports beyond numpy + OpenImageIO ms (fastest run)",
                        "of which viewer.* ms", "whole process ms", "heavy libraries loaded"),
                       "lrrrl",
                       [[f"gabor {c['command']}",
                         f"{c['own_import_ms']:.1f} ({c['own_import_fastest_ms']:.1f})",
                         f"{c['package_import_ms']:.1f}", f"{c['process_ms']:.0f}",
                         ", ".join(c["heavy"])] for c in section["commands"]])]
    cache = section["shader_cache"]
    if "skipped" in cache:
        return lines + ["", f"shader cache: skipped ({cache['skipped']})"]
    return lines + ["", f"Mesa shader cache (first draw of a fresh process): empty cache "
                        f"{cache['cold_first_draw_ms']:.0f} ms, same cache again "
                        f"{cache['warm_first_draw_ms']:.0f} ms "
                        f"({'hit' if cache['hit'] else 'NOT hit'}; "
                        f"{cache['cache_bytes'] / 1024:.0f} KiB stored)"]


def _wall(command: list[str], runs: int) -> tuple[float, list[str]]:
    """Median whole-process seconds of `command` and the last run's stdout lines."""
    times, lines = [], []
    for _ in range(runs):
        start = time.perf_counter()
        proc = subprocess.run(command, capture_output=True, text=True, timeout=900, cwd=ROOT)
        times.append(time.perf_counter() - start)
        if proc.returncode:
            raise RuntimeError(f"{command[1]} failed: {proc.stderr.strip()[-300:]}")
        lines = proc.stdout.strip().splitlines()
    return statistics.median(times), lines


def blender_section(renderer, runs: int = 3, sizes=BLENDER_SIZES) -> dict:
    """Whole processes at equal work: Blender's Gabor Texture node (bpy, Cycles CPU,
    1 sample, a float EXR of the Value) against ``gabor render --raw`` to a float EXR, at
    BLENDER_IMPULSES impulses per cell (both: cells of one kernel radius, 3×3 cells per
    pixel); with each side's noise-only time (Blender's render_s; the GL render in this
    process). Skipped, with the reason, where the Blender venv or its harness is absent."""
    python = next((v / "bin" / "python" for v in BLENDER_VENVS
                   if (v / "bin" / "python").exists()), None)
    if python is None or not BLENDER_HARNESS.exists():
        return {"skipped": "no .venv-blender (make blender-venv) or no bench/blender_node.py"}
    cases = []
    with tempfile.TemporaryDirectory(prefix="gabor-blender-") as folder:
        for size in sizes:
            out = Path(folder) / f"b{size}.exr"
            blender_s, lines = _wall([str(python), str(BLENDER_HARNESS), "--out",
                                      str(out), "--size", str(size), "--output", "Value"], runs)
            record = json.loads(lines[-1])
            env = startup.environment(Path(folder) / "pycache")
            ours = [sys.executable, "-m", "viewer.cli", "render", "--size", str(size),
                    "--impulses", str(BLENDER_IMPULSES), "--raw", "--quiet",
                    "--out", str(Path(folder) / f"g{size}.exr")]
            gabor_s = startup.wall_ms(ours, env, ROOT, runs) / 1e3
            scene = Scene(params=GaborParams(impulses=BLENDER_IMPULSES), width=size,
                          height=size)
            noise_ms = timed(lambda: renderer.render(scene), runs)
            cases.append({"size": size, "blender_process_s": round(blender_s, 3),
                          "blender_render_s": record["render_s"],
                          "gabor_process_s": round(gabor_s, 3),
                          "gabor_noise_s": round(noise_ms / 1e3, 3),
                          "process_ratio": round(blender_s / gabor_s, 2),
                          "noise_ratio": round(record["render_s"] / (noise_ms / 1e3), 2),
                          "blender": record["blender"]})
    return {"impulses": BLENDER_IMPULSES, "cases": cases}


def blender_table(section: dict) -> list[str]:
    if "skipped" in section:
        return ["", f"Against Blender: skipped ({section['skipped']})"]
    return ["", f"Against Blender {section['cases'][0]['blender']}'s Gabor Texture node "
                 f"({section['impulses']} impulses per cell, cell = kernel radius, float EXR; "
                 "median s)", "",
             *markdown(("size", "Blender process", "gabor process", "ratio",
                        "Blender render only", "gabor noise only", "ratio"), "rrrrrrr",
                       [[f"{c['size']}²", f"{c['blender_process_s']:.2f}",
                         f"{c['gabor_process_s']:.2f}", f"{c['process_ratio']:.1f}×",
                         f"{c['blender_render_s']:.2f}", f"{c['gabor_noise_s']:.3f}",
                         f"{c['noise_ratio']:.1f}×"] for c in section["cases"]])]
