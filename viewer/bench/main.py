"""``gabor bench``: the project's benchmark (``--window``: the preview window's UI frame rate
while a slider is dragged and when idle).

Per case: the median of several renders in ms, megapixels per second, and kernel evaluations
per second (in-radius impulses actually summed, counted by the shader itself). Each GL case is
measured against the **ideal** shader (shaders/app/bench_ideal.frag): exactly π·impulses kernel
evaluations per pixel and nothing else, the arithmetic floor of the algorithm on this
renderer; efficiency = ideal time / real time.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import platform
import statistics
import time

from .. import __version__
from . import paths as benchpaths
from .paths import markdown, timed as median_ms  # median ms of runs after a warm-up
from ..api import render_scene
from ..core.model.params import GaborParams
from ..core.model.scene import Scene
from ..gl import shaders
from ..gl.renderer import GLRenderer
from ..pipeline.choose import headless

SIZES = (256, 512, 1024, 2048)
IMPULSES = (8, 20, 64, 256)
MODES = ("anisotropic", "isotropic")
NUMPY_SIZES = (256, 512)  # the float64 twin takes seconds per image beyond these
QUICK = {"sizes": (512,), "impulses": (8, 64), "numpy_sizes": (512,)}
FILTER_ZOOMS = (1.0, 0.25, 1 / 32)  # filtered against unfiltered (docs/spec.md §2 Anti-aliasing)
FILTER_F0 = (0.0, 0.2)
FILTER_SIZE = 512
SIGNAL_CASES = (("anisotropic", 8), ("anisotropic", 64), ("isotropic", 64))  # docs/spec.md §10
PATH_SIZES, PATH_IMPULSES = (512, 2048), (8, 20, 64)  # quads against the impulse table


def runs_for(size: int, impulses: float) -> int:
    """Fewer repetitions for the slow cases: about 5 s of rendering per case at most."""
    work = size * size * impulses / (512 * 512 * 64)
    return 5 if work <= 1 else 3 if work <= 8 else 1


class Bench:
    """The three GL programs of the benchmark, sharing one context."""

    def __init__(self, gl: str = "auto"):
        self.real = headless(gl).renderer
        self.ideal = GLRenderer(ctx=self.real.ctx,
                                fragment=shaders.shader_file("bench_ideal.frag"),
                                quads=False)
        self.counter = GLRenderer(ctx=self.real.ctx, defines={"GABOR_COUNT_KERNELS": 1},
                                  quads=False)
        self.single = GLRenderer(ctx=self.real.ctx, quads=False)  # the real sum, 1 px/fragment

    def gl_case(self, size: int, impulses: float, mode: str) -> dict:
        scene = Scene(params=GaborParams(impulses=impulses, mode=mode), width=size, height=size)
        runs = runs_for(size, impulses)
        real = median_ms(lambda: self.real.render(scene), runs)
        ideal = median_ms(lambda: self.ideal.render(scene), runs)
        kernels = float(self.counter.render(scene, channel=1).sum(dtype="float64"))
        return {**case_fields(scene, "gl", real, runs), "ideal_ms": round(ideal, 2),
                "efficiency": round(ideal / real, 3), "kernels": int(kernels),
                "kernels_per_s": round(kernels / (real / 1e3), 1)}


    def filter_case(self, zoom: float, F0: float, size: int = FILTER_SIZE) -> dict:
        """The default noise at `zoom` and `F0`, unfiltered and with --filter: ms and ratio."""
        scene = Scene(params=GaborParams(F0=F0), width=size, height=size, zoom=zoom)
        filtered = dataclasses.replace(scene, filter=True)
        plain_ms = median_ms(lambda: self.real.render(scene), 3)
        filtered_ms = median_ms(lambda: self.real.render(filtered), 3)
        return {"size": size, "zoom": zoom, "F0": F0, "unfiltered_ms": round(plain_ms, 2),
                "filtered_ms": round(filtered_ms, 2), "ratio": round(filtered_ms / plain_ms, 2),
                "filtered_sigma": round(filtered.filtered_sigma / scene.sigma, 4)}


    def signal_case(self, mode: str, impulses: float, size: int = 512) -> dict:
        """The complex sum (``--signal phase``: cos and sin, in 2×2 quads with Re and Im in
        two colour attachments) against the real one, in 2×2 quads (``value``, the default)
        and one pixel per fragment: ms and ratios, A/B in one process; the host's phase from
        (Re, Im) is timed apart."""
        from ..api import render_scene
        from ..pipeline.glbackend import GLBackend

        scene = Scene(params=GaborParams(impulses=impulses, mode=mode), width=size, height=size)
        phase = dataclasses.replace(scene, signal="phase")
        runs = runs_for(size, impulses)
        quads = median_ms(lambda: self.real.render(scene), runs)
        single = median_ms(lambda: self.single.render(scene), runs)
        complex_sum = median_ms(lambda: self.real.render(phase), runs)
        signal = median_ms(lambda: render_scene(phase, GLBackend(self.real)), runs)
        return {"size": size, "mode": mode, "impulses": impulses, "value_quads_ms": round(quads, 2),
                "value_single_ms": round(single, 2), "complex_ms": round(complex_sum, 2),
                "phase_ms": round(signal, 2), "complex_over_single": round(complex_sum / single, 2),
                "complex_over_value": round(complex_sum / quads, 2)}

SOLID_IMPULSES = (8, 64)  # the 3-D slice (docs/spec.md §12) against the 2-D noise, 512²


def solid_case(bench: Bench, impulses: float, mode: str, size: int = 512) -> dict:
    """The slice z = 0 of solid noise (--dim 3) against the 2-D noise of the same parameters,
    unfiltered and filtered at zoom 1: median ms of 3 renders each."""
    flat = Scene(params=GaborParams(impulses=impulses, mode=mode), width=size, height=size)
    solid = dataclasses.replace(flat, dim=3, z=0.0)
    times = {name: median_ms(lambda s=scene: bench.real.render(s), 3) for name, scene in (
        ("flat_ms", flat), ("solid_ms", solid),
        ("solid_filtered_ms", dataclasses.replace(solid, filter=True)))}
    return {"size": size, "impulses": impulses, "mode": mode,
            **{k: round(v, 2) for k, v in times.items()},
            "solid_per_flat": round(times["solid_ms"] / times["flat_ms"], 2)}


def solid_table(cases: list[dict]) -> list[str]:
    """The solid-noise cases as Markdown table lines (none: no lines)."""
    return cases and ["", *markdown(
        ("size", "impulses", "mode", "2-D ms", "3-D slice ms", "slice filtered ms",
         "slice / 2-D"), "rrlrrrr",
        [[f"{c['size']}²", f"{c['impulses']:g}", c["mode"], f"{c['flat_ms']:.1f}",
          f"{c['solid_ms']:.1f}", f"{c['solid_filtered_ms']:.1f}",
          f"{c['solid_per_flat']:.2f}"] for c in cases])]


def case_fields(scene: Scene, backend: str, ms: float, runs: int) -> dict:
    return {"size": scene.width, "impulses": scene.params.impulses, "mode": scene.params.mode,
            "backend": backend, "runs": runs, "median_ms": round(ms, 2),
            "mpixel_per_s": round(scene.width * scene.height / (ms / 1e3) / 1e6, 3)}


def numpy_case(size: int, impulses: float, mode: str) -> dict:
    scene = Scene(params=GaborParams(impulses=impulses, mode=mode), width=size, height=size)
    start = time.perf_counter()
    render_scene(scene, "numpy")
    return case_fields(scene, "numpy", 1e3 * (time.perf_counter() - start), 1)


def run(gl: str = "auto", quick: bool = False, progress=None) -> dict:
    """All cases; returns the results record written to bench/results.json."""
    sizes = QUICK["sizes"] if quick else SIZES
    impulses = QUICK["impulses"] if quick else IMPULSES
    numpy_sizes = QUICK["numpy_sizes"] if quick else NUMPY_SIZES
    bench = Bench(gl)
    plan = [("gl", s, m, mode) for s in sizes for m in impulses for mode in MODES]
    plan += [("numpy", s, m, mode) for s in numpy_sizes for m in impulses if m <= 64
             for mode in MODES]
    cases = []
    for backend, size, m, mode in plan:
        if progress:
            progress(f"{backend} {size}² {m} impulses {mode}")
        cases.append(bench.gl_case(size, m, mode) if backend == "gl" else numpy_case(size, m, mode))
    filter_cases = []
    for zoom in FILTER_ZOOMS:
        for F0 in FILTER_F0:
            if progress:
                progress(f"filter zoom {zoom:g} F0 {F0:g}")
            filter_cases.append(bench.filter_case(zoom, F0, 256 if quick else FILTER_SIZE))
    signal_cases = []
    for mode, m in SIGNAL_CASES:
        if progress:
            progress(f"complex sum {mode} {m} impulses")
        signal_cases.append(bench.signal_case(mode, m, 256 if quick else 512))
    solid_cases = [solid_case(bench, m, mode, 256 if quick else 512)
                   for m in SOLID_IMPULSES for mode in MODES]
    perf = performance(bench, quick, progress)
    return {"version": __version__, "renderer": bench.real.info["renderer"],
            "gl_version": bench.real.info["version"], "gl_backend": bench.real.backend,
            "machine": machine(),
            "date": time.strftime("%Y-%m-%d"), "cases": cases, "filter_cases": filter_cases,
            "signal_cases": signal_cases,
            "solid_cases": solid_cases,
            **perf}



def machine() -> str:
    """The architecture, the CPU's model name (Linux: /proc/cpuinfo) and the core count: the
    same renderer string can run at very different speeds on different CPUs (llvmpipe)."""
    model = platform.processor() or "cpu"
    try:
        with open("/proc/cpuinfo") as info:
            model = next((line.split(":", 1)[1].strip() for line in info
                          if line.startswith("model name")), model)
    except OSError:
        pass
    return f"{platform.machine()}, {model}, {os.cpu_count()} cores"


def performance(bench: Bench, quick: bool, progress=None) -> dict:
    """docs/spec.md §14's measurements: both paths per case, start-up, Blender."""
    note = progress or (lambda text: None)
    paths = []
    for size in PATH_SIZES[:1] if quick else PATH_SIZES:
        for m in (8, 64) if quick else PATH_IMPULSES:
            for mode in MODES[:1] if quick else MODES:
                note(f"paths {size}² {m} impulses {mode}")
                paths.append(benchpaths.path_case(bench.real, size, m, mode,
                                                  runs_for(size, m)))
    note("start-up")
    section = benchpaths.startup_section(3 if quick else 11, bench.real.backend)
    note("against Blender")
    blender = benchpaths.blender_section(bench.real, 1 if quick else 3,
                                         benchpaths.BLENDER_SIZES[:1] if quick
                                         else benchpaths.BLENDER_SIZES)
    return {"paths": paths, "startup": section, "blender": blender}


def table(results: dict) -> str:
    """The results as a Markdown table."""
    rows = []
    for c in results["cases"]:
        gl = c["backend"] == "gl"
        rows.append([f"{c['size']}²", f"{c['impulses']:g}", c["mode"], c["backend"],
                     f"{c['median_ms']:.1f}", f"{c['mpixel_per_s']:.3g}",
                     f"{c['kernels_per_s'] / 1e6:.0f} M" if gl else "",
                     f"{c['ideal_ms']:.1f}" if gl else "", f"{c['efficiency']:.2f}" if gl else ""])
    lines = [f"renderer: {results['renderer']} ({results['gl_backend']}), "
             f"{results['machine']}, {results['date']}", "",
             *markdown(("size", "impulses", "mode", "backend", "median ms", "Mpx/s", "kernels/s",
                        "ideal ms", "efficiency"), "rrllrrrrr", rows)]
    lines += filter_table(results.get("filter_cases", []))
    lines += signal_table(results.get("signal_cases", []))
    lines += solid_table(results.get("solid_cases", []))
    if "paths" in results:
        lines += benchpaths.path_table(results["paths"], results["renderer"])
        lines += benchpaths.startup_table(results["startup"])
        lines += benchpaths.blender_table(results["blender"])
    return "\n".join(lines)


def filter_table(cases: list[dict]) -> list[str]:
    """The filtered-against-unfiltered cases as Markdown table lines (none: no lines)."""
    return cases and ["", *markdown(
        ("size", "zoom", "F0", "unfiltered ms", "filtered ms", "filtered / unfiltered",
         "σ_f / σ"), "rrrrrrr",
        [[f"{c['size']}²", f"{c['zoom']:g}", f"{c['F0']:g}", f"{c['unfiltered_ms']:.1f}",
          f"{c['filtered_ms']:.1f}", f"{c['ratio']:.2f}", f"{c['filtered_sigma']:.3g}"]
         for c in cases])]


def signal_table(cases: list[dict]) -> list[str]:
    """The complex-sum cases as Markdown table lines (none: no lines)."""
    return cases and ["", *markdown(
        ("size", "mode", "impulses", "value ms (quads)", "value ms (1 px)", "complex ms",
         "phase ms (+ host)", "complex / value 1 px", "complex / value"), "rlrrrrrrr",
        [[f"{c['size']}²", c["mode"], f"{c['impulses']:g}", f"{c['value_quads_ms']:.1f}",
          f"{c['value_single_ms']:.1f}", f"{c['complex_ms']:.1f}", f"{c['phase_ms']:.1f}",
          f"{c['complex_over_single']:.2f}", f"{c['complex_over_value']:.2f}"] for c in cases])]


def save(results: dict, path):
    """Write `results` as JSON to `path` atomically: a failed write (a full disk, a signal)
    leaves the old file as it was and no temporary file; the folder must exist."""
    from ..io.atomic import write_text

    write_text(path, json.dumps(results, indent=1) + "\n", "out")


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
                app.holding = False
                self._enter("settle", now)
            else:
                app.holding = True  # as a hand on the slider: the panels' focus policy applies
                app.set_params(K=1.0 + 0.5 * math.sin(2 * math.pi * elapsed / 1.5))
                self.factors.append(app.live.factor)
        elif self.name == "settle" and app.live.complete():
            self.refine_s = elapsed
            self._enter("idle", now)
        elif self.name == "idle" and elapsed > self.phase:
            return False
        return True

    def _enter(self, name: str, now: float, app=None):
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


WINDOW_IMPULSES = (8, 20, 64)


WINDOW_LOAD = 2  # busy processes beside the window in the loaded runs (this machine's cores)


def window_case(size: int = 512, impulses: float = 64, load: int = 0) -> dict:
    """The preview window at the default parameters but `impulses`, with size × size
    panels, driven by SliderDrive (needs an X display: under Xvfb, set DISPLAY), with `load`
    busy processes running beside it; and the seconds `gabor render --view panels` takes for
    the same four panels (a process of its own, after the window, under the same load)."""
    import subprocess
    import sys
    import tempfile

    from ..preview import PreviewOptions, run_preview

    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(load)]
    try:
        drive = SliderDrive()
        scene = Scene(params=GaborParams(impulses=impulses), width=size, height=size)
        app = run_preview(PreviewOptions(scene=scene, automation=drive, idling=False))
        with tempfile.TemporaryDirectory() as folder:
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "viewer.cli", "render", "--view", "panels",
                            "--size", str(size), "--impulses", f"{impulses:g}", "--quiet",
                            "--out", os.path.join(folder, "panels.png")], check=True)
            render_s = time.perf_counter() - start
    finally:
        for process in busy:
            process.kill()
            process.wait()
    return {"panel_size": size, "impulses": impulses, "load": load,
            "renderer": app.renderer_name, **drive.results(), "render_s": round(render_s, 2)}


def run_window_bench(json_output: bool = False) -> int:
    results = [window_case(impulses=m, load=load) for m in WINDOW_IMPULSES
               for load in (0, WINDOW_LOAD)]
    if json_output:
        print(json.dumps(results, indent=2))
        return 0
    print(f"renderer: {results[0]['renderer']}   panels: {results[0]['panel_size']}² each; "
          f"load average at the end {os.getloadavg()[0]:.1f}")
    for result in results:
        print(f"{result['impulses']:g} impulses per cell, {result['load']} busy processes "
              "beside:")
        for phase in ("drag", "idle"):
            print(f"  {phase:>5}: {result[f'{phase}_fps']} fps, frame median "
                  f"{result[f'{phase}_frame_ms_median']} ms, 95th percentile "
                  f"{result[f'{phase}_frame_ms_p95']} ms")
        print(f"  preview while dragging at 1/{result['drag_preview_factor']} resolution "
              f"(the focus panel); full resolution {result['refine_s']} s after letting go; "
              f"gabor render --view panels {result['render_s']} s (a new process)")
    return 0


def fit_exemplars(size: int) -> list:
    """(name, pixels) of the fit bench: scikit-image's brick and gravel where installed
    (cropped to size²) and its immunohistochemistry (a colour exemplar: three channels'
    designs), and this project's anisotropic noise (a 0.05, F0 0.0625, ω0 π/4)."""
    out = []
    try:
        from skimage import data

        out += [(f"skimage {name}", getattr(data, name)()[:size, :size] / 255.0)
                for name in ("brick", "gravel", "immunohistochemistry")]
    except ImportError:
        pass
    p = GaborParams(a=0.05, F0=0.0625, omega0=math.pi / 4, seed=3)
    raw = render_scene(Scene(params=p, width=size, height=size), "numpy")
    return out + [("anisotropic noise", 0.5 + 0.12 * raw / p.sigma)]


def fit_case(name: str, pixels, runs: int = 3) -> dict:
    """Seconds for `gabor fit` of one exemplar (median of `runs`, after a warm-up): with the
    BLAS threads the fit takes (api.free_cores) and with one; the design it finds."""
    from ..api import blas_threads, fit_exemplar, free_cores
    from ..core.fit.decompose import fit

    threads = free_cores()
    seconds = median_ms(lambda: fit_exemplar(pixels), runs) / 1e3
    with blas_threads(1):
        single = median_ms(lambda: fit(pixels), runs) / 1e3
    result = fit_exemplar(pixels)
    layers = result.scene.layers
    design = layers[0].params.mode if result.single else f"{len(layers)} spectrum-table layers"
    if result.channels:
        design = "colour design: " + ", ".join(
            part.scene.layers[0].params.mode if part.single else f"{len(part.scene.layers)} layers"
            for part in result.channels)
    return {"exemplar": name, "size": pixels.shape[0], "threads": threads,
            "fit_s_median": round(seconds, 2), "one_thread_s_median": round(single, 2),
            "runs": runs, "load": round(os.getloadavg()[0], 2), "design": design}


def run_fit_bench(json_output: bool = False) -> int:
    results = [fit_case(name, pixels) for name, pixels in fit_exemplars(512)]
    if json_output:
        print(json.dumps(results, indent=2))
        return 0
    for r in results:
        print(f"gabor fit of {r['exemplar']} {r['size']}²: {r['fit_s_median']} s with "
              f"{r['threads']} BLAS thread{'s' * (r['threads'] != 1)}, {r['one_thread_s_median']} s "
              f"with 1 (median of {r['runs']}, load {r['load']}): {r['design']}")
    return 0


def mesh_case(impulses: float, kind: str, filtered: bool, size: int = 512, gl: str = "auto") -> dict:
    """The mesh view of the built-in sphere (radius 100 noise px = 5 r), `size`², ms (median
    of 3), surface or solid noise, filtered or not (docs/spec.md §13): the raw values, and the
    picture made of them (the shade and the anti-aliased edge pixels, each point's noise)."""
    from ..api import picture

    scene = Scene(params=GaborParams(impulses=impulses), width=size, height=size, view="mesh",
                  mesh="sphere", surface_noise=kind, filter=filtered, distance=2.0)
    ms = median_ms(lambda: render_scene(scene, "gl", gl), 3)
    raw = render_scene(scene, "gl", gl)
    picture_ms = median_ms(lambda: picture(raw, scene, "gl", gl), 3)
    return {"size": size, "impulses": impulses, "surface_noise": kind, "filter": filtered,
            "median_ms": round(ms, 1), "picture_ms": round(picture_ms, 1),
            "edge_pixels": len(headless(gl).edge_samples(scene)["pixels"]),
            "mpixel_per_s": round(size * size / (ms / 1e3) / 1e6, 3)}


def run_mesh_bench(json_output: bool = False, gl: str = "auto") -> int:
    cases = [mesh_case(m, kind, f, gl=gl) for m in (8, 64) for kind in ("surface", "solid")
             for f in (False, True)]
    if json_output:
        print(json.dumps({"renderer": headless(gl).renderer.info["renderer"], "cases": cases},
                         indent=1))
        return 0
    print(f"mesh view, 512² sphere ({headless(gl).renderer.info['renderer']})")
    print("impulses  noise    filter   median ms   Mpixel/s  picture ms  edge pixels")
    for c in cases:
        print(f"{c['impulses']:>8}  {c['surface_noise']:<7}  {str(c['filter']):<7}  "
              f"{c['median_ms']:>9}  {c['mpixel_per_s']:>9}  {c['picture_ms']:>10}  "
              f"{c['edge_pixels']:>11}")
    return 0
