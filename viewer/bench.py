"""``gabor bench``: median render times of the GL and numpy backends; with ``--window``, the
preview window's UI frame rate while a slider is dragged and when idle."""

from __future__ import annotations

import dataclasses
import json
import math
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


WINDOW_PHASE = 3.0  # seconds of dragging, then of idling


class SliderDrive:
    """Drives the preview window like a hand on the K slider: warm up, drag for
    WINDOW_PHASE seconds (K swept every frame), let go until the images are complete, then
    idle for WINDOW_PHASE seconds; records the time between frames of each phase."""

    def __init__(self, phase: float = WINDOW_PHASE):
        self.phase, self.name, self.since = phase, "warm", None
        self.frames = {"drag": [], "idle": []}
        self.last, self.factors, self.refine_s = None, [], None

    def __call__(self, app) -> bool:
        now = time.perf_counter()
        if self.name in self.frames and self.last is not None:
            self.frames[self.name].append(now - self.last)
        self.last = now
        self.since = self.since or now
        elapsed = now - self.since
        if self.name == "warm" and (app.live.complete() or elapsed > 10) and app.frame > 5:
            self._enter("drag", now)
        elif self.name == "drag":
            if elapsed > self.phase:
                self._enter("settle", now)
            else:
                app.set_params(K=1.0 + 0.5 * math.sin(2 * math.pi * elapsed / 1.5))
                self.factors.append(app.live.factor)
        elif self.name == "settle" and app.live.complete():
            self.refine_s = elapsed
            self._enter("idle", now)
        elif self.name == "idle" and elapsed > self.phase:
            return False
        return True

    def _enter(self, name: str, now: float):
        self.name, self.since = name, now

    def results(self) -> dict:
        out = {}
        for name, times in self.frames.items():
            out[f"{name}_fps"] = round(len(times) / sum(times), 1) if times else None
            out[f"{name}_frame_ms_median"] = round(statistics.median(times) * 1e3, 1) \
                if times else None
            out[f"{name}_frame_ms_p95"] = round(sorted(times)[int(0.95 * (len(times) - 1))]
                                                * 1e3, 1) if times else None
        out["drag_preview_factor"] = statistics.median(self.factors) if self.factors else None
        out["refine_s"] = round(self.refine_s, 2) if self.refine_s is not None else None
        return out


def window_case(size: int = 512) -> dict:
    """The preview window at the default parameters with size × size panels, driven by
    SliderDrive (needs an X display: under Xvfb, set DISPLAY)."""
    from .params import Scene
    from .window import PreviewOptions, run_preview

    drive = SliderDrive()
    app = run_preview(PreviewOptions(scene=dataclasses.replace(Scene(), width=size, height=size),
                                     automation=drive, idling=False))
    return {"panel_size": size, "renderer": app.renderer_name, **drive.results()}


def run_window_bench(json_output: bool = False) -> int:
    result = window_case()
    if json_output:
        print(json.dumps(result, indent=2))
        return 0
    print(f"renderer: {result['renderer']}   panels: {result['panel_size']}² each")
    for phase in ("drag", "idle"):
        print(f"{phase:>5}: {result[f'{phase}_fps']} fps, frame median "
              f"{result[f'{phase}_frame_ms_median']} ms, 95th percentile "
              f"{result[f'{phase}_frame_ms_p95']} ms")
    print(f"preview while dragging at 1/{result['drag_preview_factor']} resolution; "
          f"full resolution {result['refine_s']} s after letting go")
    return 0
