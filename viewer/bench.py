"""``gabor bench``: median render times of the GL and numpy backends."""

from __future__ import annotations

import json
import statistics
import time

from .api import gl_renderer, render_scene
from .params import GaborParams, Scene

CASES = [  # (size, impulses per cell, mode, backend, runs)
    (512, 8, "anisotropic", "gl", 5),
    (512, 20, "anisotropic", "gl", 5),
    (512, 64, "anisotropic", "gl", 5),
    (512, 64, "isotropic", "gl", 5),
    (1024, 64, "anisotropic", "gl", 3),
    (256, 64, "anisotropic", "numpy", 1),
]


def time_case(size: int, impulses: float, mode: str, backend: str, runs: int, gl: str) -> dict:
    """Median wall time of `runs` renders (after one warm-up for GL), ms and Mpixel/s."""
    scene = Scene(params=GaborParams(impulses=impulses, mode=mode), width=size, height=size)
    if backend == "gl":
        render_scene(scene, backend, gl)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        render_scene(scene, backend, gl)
        times.append(time.perf_counter() - start)
    median = statistics.median(times)
    return {"size": size, "impulses": impulses, "mode": mode, "backend": backend,
            "runs": runs, "median_ms": round(median * 1e3, 2),
            "mpixel_per_s": round(size * size / median / 1e6, 3)}


def run_bench(json_output: bool = False, gl: str = "auto") -> int:
    renderer = gl_renderer(gl)
    results = {"renderer": renderer.info["renderer"], "gl_backend": renderer.backend,
               "cases": [time_case(*case, gl=gl) for case in CASES]}
    if json_output:
        print(json.dumps(results, indent=2))
        return 0
    print(f"renderer: {results['renderer']} ({results['gl_backend']})")
    print(f"{'size':>6} {'impulses':>8} {'mode':>12} {'backend':>7} {'median ms':>10} {'Mpx/s':>8}")
    for c in results["cases"]:
        print(f"{c['size']:>6} {c['impulses']:>8} {c['mode']:>12} {c['backend']:>7} "
              f"{c['median_ms']:>10.1f} {c['mpixel_per_s']:>8.2f}")
    return 0
