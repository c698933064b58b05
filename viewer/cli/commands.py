"""The ``gabor`` command (docs/spec.md §5): the commands, messages and exit codes.

Exit codes: 0 done; 2 bad input (one ``gabor: error: …`` line); 3 no usable OpenGL; 1 other;
``preview`` with a screenshot: 4 saved before full resolution, 5 the shader did not compile.
Everything below this face raises; only this module prints and exits.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time

from .. import __version__
from .flags import UsageError, clip_text, build_parser, join_negative_values
from ..core import critical
from ..core.critical import Terminated
from ..core.model.applicable import check_applicable
from ..core.model.checks import ParamError, TaskFailed, choice, digits, quoted
from ..core.model.presets import table as presets_table
from ..core.model.scene import Scene
from ..io.paramsfile import BLENDER_KEYS, PARAM_FLAGS, SCENE_KEYS, resolve

EXIT_BAD_INPUT, EXIT_NO_GL, EXIT_OTHER = 2, 3, 1
EXIT_UNFINISHED, EXIT_SHADER_FAILED = 4, 5  # preview --screenshot: not full resolution / no shader


def scene_from_args(args, strict: bool = True) -> tuple[Scene, dict]:
    """The scene of a parsed command line (viewer.io.paramsfile.resolve has the rules);
    `strict`: an explicit flag the scene does not use is an error (viewer.core.model.applicable;
    the window keeps them for its controls)."""
    flags = {key: getattr(args, key, None) for key in (*PARAM_FLAGS, *SCENE_KEYS, *BLENDER_KEYS)}
    if args.preset is not None and not args.preset.strip():
        raise ParamError("preset", "expected a preset's name (gabor info --presets), got ''")
    scene, stored = resolve(flags, args.preset, args.params, args.params_from)
    if strict:
        check_applicable(flags, scene)
    return scene, stored


def parse_tile(text) -> int | None:
    if text is None:
        return None
    valid = "an even integer 16 … 16384"
    tile = digits("tile", text, valid)
    if not 16 <= tile <= 16384 or tile % 2:
        raise ParamError("tile", f"expected {valid}, got {quoted(text)}")
    return tile


class ProgressBar:
    """A one-line progress bar with an ETA, drawn at most ten times a second once the render
    has run for SHOW_AFTER seconds (a short render draws nothing).

    It writes to its own duplicate of file descriptor 2, taken here: the image writer points
    fd 2 at /dev/null while the bands render (viewer.io.images.quiet_stderr), and the bar
    must not go with it."""

    SHOW_AFTER = 0.5

    def __init__(self, stream=None, width: int = 30):
        self.owned = stream is None
        if self.owned:
            try:
                stream = os.fdopen(os.dup(sys.stderr.fileno()), "w", encoding="utf-8")
            except (OSError, ValueError, AttributeError):  # no descriptor (captured stderr)
                stream, self.owned = sys.stderr, False
        self.stream, self.width = stream, width
        self.start = time.perf_counter()
        self.drawn = None
        self.counted = ""  # "k/N tiles" of a render in tiles

    def tiles(self, done: int, total: int):
        """The tiles done of total (a big texture's render, in process or on a cluster)."""
        self.counted = f"  {done}/{total} tiles"

    def __call__(self, fraction: float):
        now = time.perf_counter()
        elapsed = now - self.start
        if elapsed < self.SHOW_AFTER or (self.drawn is not None and now - self.drawn < 0.1
                                         and fraction < 1.0):
            return
        self.drawn = now
        left = elapsed * (1.0 - fraction) / fraction if fraction > 0 else float("inf")
        filled = int(self.width * min(max(fraction, 0.0), 1.0))
        self.stream.write(f"\rgabor: [{'#' * filled}{'.' * (self.width - filled)}] "
                          f"{100 * fraction:5.1f} %  {elapsed:6.1f} s, {left:6.1f} s left"
                          f"{self.counted} ")
        self.stream.flush()

    def close(self):
        if self.drawn is not None:
            self.stream.write("\n")
            self.stream.flush()
        if self.owned:
            self.stream.close()


def bake_target(args):
    """``--bake-uv OUT`` is ``--view mesh-uv --out OUT``; one of --out, --bake-uv is needed."""
    if args.bake_uv is not None:
        if args.out is not None:
            raise ParamError("bake-uv", "give --bake-uv OUT or --out PATH, not both")
        if args.view not in (None, "mesh-uv"):
            raise ParamError("bake-uv", f"bakes the mesh-uv view, not --view {args.view}")
        args.out, args.view = args.bake_uv, "mesh-uv"
    if args.out is None:
        raise ParamError("out", "required (give --out PATH, or --bake-uv OUT)")
    return args


def command_render(args) -> int:
    from ..api import export
    from ..io.images import FLOAT_FORMATS, Output, extension
    from ..pipeline.backend import check_draws

    args = bake_target(args)
    scene, stored = scene_from_args(args)
    check_draws(scene.view, args.backend or stored.get("backend"))
    # --params-from restores raw, bit depth and backend too: the same command reproduces the file
    is_float = extension(args.out).lower() in FLOAT_FORMATS
    if is_float and args.bit_depth is not None:  # spec §4: a bit depth is a PNG's only
        raise ParamError("bit-depth", f"{quoted(extension(args.out))} is always float32: "
                                      "--bit-depth 8 or 16 is for .png")
    raw = args.raw or (stored.get("raw", False) and is_float)
    depth = int(choice("bit-depth", args.bit_depth.strip(), ("8", "16"))) \
        if args.bit_depth is not None else stored.get("bit_depth", 8)
    output = Output(args.out, raw=raw, bit_depth=depth)
    backend = args.backend or stored.get("backend") or "gl"  # an explicit flag wins
    tile = parse_tile(args.tile)
    big = big_texture_options(args)
    tiled = big["mipmap"] or big["workers"] or big["scheduler"]  # --tile: the tasks' side
    for flag in ("fast_path",) if tiled else ("tile", "fast_path"):  # the GL renderer's
        if backend == "numpy" and getattr(args, flag) is not None:
            raise ParamError(flag.replace("_", "-"), "applies to --backend gl only, got "
                                                     "--backend numpy")
    if stored.get("random_seed"):
        print(f"gabor: seed {scene.params.seed}")
    if not args.quiet:
        announce_duration(scene, output, backend, args.gl, big)
    start = time.perf_counter()
    bar = ProgressBar() if sys.stderr.isatty() and not args.quiet else None
    progress = bar
    if (big["workers"] or big["scheduler"]) and not args.quiet:  # timed on the cluster
        from .estimate import FirstTiles, say_duration

        progress = FirstTiles(bar, say_duration, ANNOUNCE_SECONDS)
    used = [backend]
    if (big["workers"] or big["scheduler"]) and not (args.backend or stored.get("backend")):
        backend = "auto"  # a cluster's workers without GL render the numpy twin, all of them

    def say(line: str):  # the cluster's one notice: the whole render falls back to the twin
        print(f"gabor: {line}", file=sys.stderr)
        used[0] = "numpy"
    try:
        height, width = export(scene, output, backend, args.gl, tile, progress=progress,
                               fast_path=args.fast_path or "auto", tell=say, **big)
    finally:
        if bar:
            bar.close()
    elapsed = time.perf_counter() - start
    if not args.quiet:
        from ..io.texture import udim_pattern

        written = udim_pattern(output.path) if big["udim"] else output.path
        print(f"gabor: wrote {written} ({width}×{height} {scene.view}, "
              f"{used[0]}, {elapsed:.2f} s)")
    return 0


def big_texture_options(args) -> dict:
    """export's keywords of --mipmap, --udim, --workers and --scheduler."""
    from ..io.texture import parse_udim

    workers = None
    if args.workers is not None:
        workers = digits("workers", args.workers, "an integer 1 … 256")
        if not 1 <= workers <= 256:
            raise ParamError("workers", f"expected an integer 1 … 256, got {quoted(args.workers)}")
    if workers and args.scheduler:
        raise ParamError("scheduler", "give --workers N (a local cluster) or --scheduler "
                                      "ADDRESS, not both")
    return {"mipmap": bool(args.mipmap), "workers": workers, "scheduler": args.scheduler or None,
            "udim": parse_udim(args.udim) if args.udim is not None else None}


ANNOUNCE_SECONDS = 2.0  # renders estimated to take longer say so before they start


def announce_duration(scene: Scene, output, backend: str, gl: str, big: dict | None = None):
    """Print the estimated time of a long render (terminal or not), after the checks that
    fail at once (memory, target) and before the work; a cluster's render announces it from
    its first tiles instead (viewer.cli.estimate)."""
    from ..api import check_memory, estimated_seconds, worth_estimating
    from .estimate import pixel_factor, say_duration

    big = big or {}
    if not worth_estimating(scene) or big.get("workers") or big.get("scheduler"):
        return
    output.check_writable()
    check_memory(scene, output)
    seconds = estimated_seconds(scene, backend, gl) * pixel_factor(scene, big.get("mipmap"),
                                                                   big.get("udim"))
    if seconds > ANNOUNCE_SECONDS:
        say_duration(seconds, "timed from a small draw")


def command_preview(args) -> int:
    if args.filter is None:  # the window filters by default (Blender's node has no filter)
        args.filter = args.generator != "blender"
    scene, _ = scene_from_args(args, strict=False)
    if args.backend not in (None, "gl"):
        raise ParamError("backend", "the preview window draws with OpenGL: use --backend gl")
    if scene.mesh:  # read now, also for the mesh box of another view: a bad --mesh is exit 2
        from ..io.mesh import load_mesh

        load_mesh(scene.mesh)
    if args.shader and not os.path.isfile(args.shader):
        raise ParamError("shader", f"no such file {quoted(args.shader)}")
    if args.trace:  # appended to while the window runs: its folder must be there now
        from ..io.atomic import folder_of

        is_dir = os.path.isdir(args.trace)
        if not os.path.isdir(folder_of(args.trace)) or is_dir:
            raise ParamError("trace", f"cannot append to {quoted(args.trace)}: "
                             + ("it is a folder" if is_dir else "no such folder"))
    frames = None if args.frames is None else parse_frames(args.frames)
    wait = 120.0 if args.screenshot_wait is None else parse_wait(args.screenshot_wait)
    for flag in ("screenshot", "panel_screenshot"):
        if getattr(args, flag) and frames is None:
            raise ParamError(flag.replace("_", "-"), "needs --frames N: the frame to save")
    from ..api import export
    try:
        from ..preview.app import PreviewOptions, run_preview  # imgui only when asked for
    except ModuleNotFoundError as error:  # installed without the window's extra
        if error.name != "imgui_bundle":
            raise
        print("gabor: error: the preview window needs imgui-bundle, not installed here: "
              "pip install '.[window]' (make render installs it)", file=sys.stderr)
        return EXIT_OTHER
    app = run_preview(PreviewOptions(
        scene=scene, shader=args.shader or None, frames=frames, exporter=export,
        screenshot=args.screenshot or None, panel_screenshot=args.panel_screenshot or None,
        screenshot_when=args.screenshot_when, screenshot_wait=wait, trace=args.trace or None,
        idling=frames is None, fast_path=args.fast_path or "auto",
        export_view=scene.view if args.view else ("shader" if args.shader else "panels")))
    for written in (args.screenshot, args.panel_screenshot):
        if written:
            print(f"gabor: wrote {written}")
    return screenshot_verdict(args, app, frames)


def screenshot_verdict(args, app, frames) -> int:
    """0, or the exit code (one line on stderr) of a screenshot that is not what it claims:
    a shader that did not compile (5), panels still refining when the wait passed (4). A
    window stopped before its frames (a signal, closed) is not judged here."""
    if not (args.screenshot or args.panel_screenshot) or app.stop_requested \
            or app.frame < frames:
        return 0
    failed = app.programs.errors.get("user") if args.shader else None
    if failed:
        lines = [line for line in str(failed).splitlines() if line.strip()]
        first = next((line for line in lines if "error" in line.lower()), lines[0] if lines else "")
        print(f"gabor: error: --shader: {clip_text(args.shader)} did not compile, the "
              f"screenshot shows no shader: {clip_text(first)}", file=sys.stderr)
        return EXIT_SHADER_FAILED
    if app.gave_up:
        print(f"gabor: error: --screenshot-wait: saved before full resolution: the panels "
              f"were still refining {app.options.screenshot_wait:g} s after --frames {frames}",
              file=sys.stderr)
        return EXIT_UNFINISHED
    return 0


def parse_wait(text) -> float:
    try:
        value = float(str(text))
    except ValueError:
        value = float("nan")
    if not 0.0 <= value <= 3600.0:
        raise ParamError("screenshot-wait", f"expected seconds 0 … 3600, got {quoted(text)}")
    return value


def parse_frames(text) -> int:
    if digits("frames", text, "an integer ≥ 1") < 1:
        raise ParamError("frames", f"expected an integer ≥ 1, got {quoted(text)}")
    return int(text)


def command_info(args) -> int:
    if args.presets:
        print(presets_table())
        return 0
    from ..gl.context import availability, create_context, describe
    from ..gl.fastpath import choose_fast

    print(f"gabor {__version__}")
    for name in ("egl", "osmesa"):
        state = availability(name)
        if not state.available:
            print(f"{name}: unavailable ({state.why_not})")
            continue
        try:
            ctx, _ = create_context(name)
        except Exception as error:
            print(f"{name}: unavailable ({error})")
            continue
        info = describe(ctx)
        fast = choose_fast("auto", info["renderer"], ctx.version_code)
        print(f"{name}: {info['renderer']} | OpenGL {info['version']} | {info['vendor']} | "
              f"--fast-path auto: {'impulse table' if fast else 'quads'}")
        ctx.release()
    from importlib.metadata import version  # the installed versions, no module imported

    print(f"moderngl {version('moderngl')}, numpy {version('numpy')}, "
          f"OpenImageIO {version('OpenImageIO')}, Python {sys.version.split()[0]}")
    print(optional_parts(version))
    return 0


def optional_parts(version) -> str:
    """What the optional parts need and whether they are here: the window's imgui-bundle,
    the hlsl and msl snippets' compilers (their Debian packages where missing)."""
    import shutil
    from importlib.metadata import PackageNotFoundError

    from ..engines.glsl import TOOL_PACKAGES

    try:
        window = f"imgui-bundle {version('imgui-bundle')}"
    except PackageNotFoundError:
        window = "imgui-bundle not installed (pip install '.[window]')"
    tools = [f"{name} {'found' if shutil.which(name) else f'missing (apt-get install {package})'}"
             for name, package in TOOL_PACKAGES.items()]
    return f"window (gabor preview): {window}; snippet --target hlsl, msl: {', '.join(tools)}"


def command_bench(args) -> int:
    from ..bench import main as bench

    alone = [flag for flag in ("window", "fit", "mesh", "scale") if getattr(args, flag)
             is not None and getattr(args, flag) is not False]
    given = [f"--{flag}" for flag in ("quick", "out") if getattr(args, flag)] + \
        [f"--{flag}" for flag in alone[1:]]
    if alone and given:  # each of these runs alone and prints its own table or JSON
        raise ParamError(given[0][2:], f"does not apply to gabor bench --{alone[0]}")
    if args.window:
        return bench.run_window_bench(json_output=args.json)
    if args.fit:
        return bench.run_fit_bench(json_output=args.json)
    if args.mesh:
        return bench.run_mesh_bench(json_output=args.json, gl=args.gl)
    if args.scale:
        from ..bench.scale import run_scale_bench

        size = digits("scale", args.scale, "an integer 512 … 65536")
        if not 512 <= size <= 65536:
            raise ParamError("scale", f"expected an integer 512 … 65536, got {quoted(args.scale)}")
        return run_scale_bench(json_output=args.json, gl=args.gl, size=size)
    if args.out:  # checked before the minutes of timing, as gabor render checks --out
        from ..io.atomic import check_target

        check_target(args.out, "out")
    note = (lambda text: print(f"gabor: bench {text}", file=sys.stderr)) if sys.stderr.isatty() else None
    results = bench.run(gl=args.gl, quick=args.quick, progress=note)
    print(json.dumps(results, indent=1) if args.json else bench.table(results))
    if args.out:
        bench.save(results, args.out)
    return 0


def check_snippet_scene(scene: Scene):
    """ParamError for what the snippet's example entry point cannot express: it draws one
    noise in grey (band-limited and tileable included: docs/snippet.md)."""
    if scene.layers:
        raise ParamError("params", f"the snippet draws one noise, the design has "
                                   f"{len(scene.layers)} layers: call gaborNoise once per "
                                   "layer and sum weight · N (docs/snippet.md)")
    if scene.colormap != "grey":
        raise ParamError("colormap", "the snippet's entry point writes grey: map v through "
                                     "your own lookup")


def command_snippet(args) -> int:
    from ..engines.registry import generate
    from ..engines.targets import FOLDERS
    from ..io.atomic import write_text

    scene, _ = scene_from_args(args)
    if args.size is not None and not scene.tileable:
        raise ParamError("size", "applies to --tileable only (the period); a snippet has no "
                                 "image size")
    check_snippet_scene(scene)
    from ..engines.registry import check_zoom

    check_zoom(scene, args.target)  # --zoom or a params file's: baked, or refused for the node
    if args.target in FOLDERS:  # a folder of files, all or nothing
        from ..engines.registry import generate_folder
        from ..io.atomic import write_folder

        if args.out is None:
            raise ParamError("out", f"the {args.target} target writes a folder: give "
                                    "--out FOLDER")
        write_folder(args.out, generate_folder(args.target, scene))
        print(f"gabor: wrote {args.out}/ ({args.target})")
        return 0
    text = generate(args.target, scene)
    if args.out is None:
        sys.stdout.write(text)
        return 0
    write_text(args.out, text)
    print(f"gabor: wrote {args.out} ({args.target})")
    return 0


def parse_fit_options(args):
    """FitOptions of the command line, or ParamError naming the flag."""
    from ..core.model.checks import in_range, integer
    from ..core.fit.decompose import FitOptions
    from ..core.model.params import TABLE_MAX

    values = {}
    if args.max_atoms is not None:
        values["max_atoms"] = integer("max-atoms", args.max_atoms, 1, TABLE_MAX)
    if args.bandwidths is not None:
        parts = [part for part in str(args.bandwidths).split(",") if part.strip()]
        if not 1 <= len(parts) <= 16:
            raise ParamError("bandwidths", f"expected 1 … 16 values a, 0.001 … 1, got "
                                           f"{quoted(args.bandwidths)}")
        values["bandwidths"] = tuple(sorted(in_range("bandwidths", p, 0.001, 1.0) for p in parts))
    if args.colour is not None:
        values["colour"] = args.colour
    return FitOptions(**values)


FIT_NEEDS = (("panels_out", "--view panels", ("view",)), ("backend", "--view panels", ("view",)),
             ("gl", "--view panels", ("view",)), ("baseline_out", "--baseline rpn", ("baseline",)),
             ("seed", "--view panels, --baseline rpn or --texton-out",
              ("view", "baseline", "texton_out")))


def fit_applicable(args) -> None:
    """ParamError for a flag `gabor fit` would ignore (as render refuses them, docs/spec.md §5)."""
    for name, needs, uses in FIT_NEEDS:
        if getattr(args, name) is not None and not any(getattr(args, use) for use in uses):
            raise ParamError(name.replace("_", "-"), f"applies with {needs} only")


def fit_targets(args) -> dict:
    """The files `gabor fit` writes, each checked before any work: name → path."""
    from ..io.atomic import check_target
    from ..io.images import extension

    targets = {"out": args.out}
    if args.view == "panels":
        if not args.panels_out:
            raise ParamError("panels-out", "--view panels needs --panels-out P.png")
        targets["panels-out"] = args.panels_out
    if args.baseline:
        targets["baseline-out"] = args.baseline_out or os.path.splitext(args.out)[0] + "-rpn.png"
    if args.texton_out:
        targets["texton-out"] = args.texton_out
    for flag, path in targets.items():
        suffix = {"out": ".toml", "texton-out": ".exr"}.get(flag, ".png")
        if extension(path).lower() != suffix:
            raise ParamError(flag, f"expected a {suffix} file, got {quoted(path)}")
        check_target(path, flag)
    return targets


def command_fit(args) -> int:
    import numpy as np

    from ..api import fit_exemplar, synthesis
    from ..core.fit import exemplar as texture
    from ..io.designfile import write_design
    from ..io.images import read_exemplar, write_picture
    from ..io.labels import labelled_panels
    from ..io.paramsfile import parse_seed

    fit_applicable(args)
    options = parse_fit_options(args)
    targets = fit_targets(args)
    seed = parse_seed(args.seed) if args.seed is not None else 0
    pixels = texture.check_exemplar(read_exemplar(args.exemplar))
    start = time.perf_counter()
    result = fit_exemplar(pixels, options)
    elapsed = time.perf_counter() - start
    grey = texture.luminance(pixels)
    pictures, report = {}, []
    if "panels-out" in targets:
        made = synthesis(result.scene, seed, args.backend or "gl", args.gl or "auto")
        pictures["panels-out"] = labelled_panels(pixels, made, result.scene.colormap)
        report = texture.fit_report(grey, texture.luminance(made), seed)
        if pixels.ndim == 3 and pixels.shape[2] >= 3:  # and per decorrelated channel (§7)
            report += texture.channel_report(pixels, texture.synthesis_colours(
                made, result.scene.colormap), *colour_axes(result.scene, pixels), seed)
    if "baseline-out" in targets:
        coloured = pixels.ndim == 3 and pixels.shape[2] >= 3  # in its colours (§7)
        rpn = texture.random_phase_noise(pixels[:, :, :3] if coloured else grey, seed)
        pictures["baseline-out"] = np.clip(rpn if coloured else
                                           np.repeat(rpn[:, :, None], 3, 2), 0, 1)
    texton = None
    if "texton-out" in targets:
        from ..core.fit.texton import texton as random_phase_texton

        texton = random_phase_texton(result.scene, seed)
    write_design(targets["out"], result.scene, os.path.basename(args.exemplar))
    if texton is not None:
        from ..io.images import write_texton

        write_texton(targets["texton-out"], *texton)
    for flag, picture in pictures.items():
        write_picture(targets[flag], (np.clip(picture, 0, 1) * 255 + 0.5).astype(np.uint8), flag)
    if not args.quiet:
        what = "; ".join(f"channel {k}: {fit_phrase(part)}"
                         for k, part in enumerate(result.channels)) or fit_phrase(result)
        if result.channels:
            what = f"colour design, {what}"
        print(f"gabor: wrote {args.out} ({what}, fit {elapsed:.2f} s)")
        for line in report:
            print(f"gabor: {line}")
    return 0


def colour_axes(scene, pixels) -> tuple:
    """(mean, basis) a colour exemplar's report projects on: a colour design's own, else
    the exemplar's principal axes (a luminance-map design, compared on the same axes)."""
    if scene.colour is not None:
        return scene.colour.mean, scene.colour.basis
    from ..core.fit.decompose import principal_axes

    return principal_axes(pixels[..., :3].reshape(-1, 3))


def fit_phrase(result) -> str:
    """"1 layer: one MODE noise, goodness q Q" or "L layers, N atoms, relative gap G"."""
    from ..io.designfile import layers_phrase

    layers = result.scene.layers
    if result.single is not None:
        return (f"{layers_phrase(1)}: one {layers[0].params.mode} noise, "
                f"goodness q {result.single.q:.2f}")
    atoms = sum(len(layer.params.atoms) for layer in layers)
    return (f"{layers_phrase(len(layers))}, {atoms} atom{'s' * (atoms != 1)}, "
            f"relative gap {result.gap:.1e}")


COMMANDS = {"fit": command_fit, "render": command_render, "info": command_info, "bench": command_bench,
            "snippet": command_snippet, "preview": command_preview}


def _drop_stdout():
    """Point standard output at /dev/null: what is still buffered for a reader that has
    gone is dropped, and the interpreter's own flush at exit finds nothing to fail on."""
    sink = os.open(os.devnull, os.O_WRONLY)
    os.dup2(sink, sys.stdout.fileno())
    os.close(sink)


def _reader_gone() -> bool:
    """Whether standard output is a pipe whose reader has closed it."""
    import select

    try:
        poller = select.poll()
        poller.register(sys.stdout.fileno(), select.POLLOUT)
        return any(events & select.POLLERR for _, events in poller.poll(0))
    except (OSError, ValueError, AttributeError):  # no file descriptor (redirected in-process)
        return False


def main(argv: list[str] | None = None) -> int:
    """Run the command; a stop signal (viewer.core.critical) ends it with 128 + N."""
    as_command = critical.held()  # viewer.cli held the signals through its imports
    critical.install()
    try:
        return _main(argv)
    finally:
        critical.install(held=True)  # the exit code is decided: a signal now changes nothing
        atomic = sys.modules.get("viewer.io.atomic")
        if atomic:  # a temporary file a signal left outside its with block
            atomic.remove_unfinished()
        if not as_command:  # in-process (tests): the caller's handlers back
            critical.uninstall()


def _main(argv: list[str] | None) -> int:
    from ..gl.context import GLUnavailable
    from ..io.atomic import WriteError

    try:
        critical.release()  # a signal that came during the imports acts here
        argv = join_negative_values(list(sys.argv[1:] if argv is None else argv))
        if not argv:  # `gabor` alone: what to type, not argparse's complaint
            print("usage: gabor {render,preview,snippet,fit,bench,info} [FLAGS]   (gabor --help; "
                  "gabor COMMAND --help)", file=sys.stderr)
            return EXIT_BAD_INPUT
        try:
            args = build_parser().parse_args(argv)
        except SystemExit as done:  # --help, --version: flushed here, as a command's output
            sys.stdout.flush()
            if done.code == 0 and _reader_gone():  # argparse drops its own write errors
                raise BrokenPipeError from None
            return done.code if isinstance(done.code, int) else int(done.code is not None)
        code = COMMANDS[args.command](args)
        sys.stdout.flush()  # a closed pipe shows here, not at the interpreter's exit
        return code
    except BrokenPipeError:  # the reader left (gabor info | head): quiet, as a shell tool
        _drop_stdout()
        return 128 + signal.SIGPIPE
    except (UsageError, ParamError) as error:
        print(f"gabor: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except GLUnavailable as error:
        print(f"gabor: error: {error}", file=sys.stderr)
        return EXIT_NO_GL
    except KeyboardInterrupt:
        print("gabor: interrupted", file=sys.stderr)
        return 130
    except Terminated as stop:
        print(f"gabor: stopped by {stop}", file=sys.stderr)
        return 128 + stop.signum
    except (WriteError, TaskFailed) as error:
        print(f"gabor: error: {clip_text(str(error), 400)}", file=sys.stderr)
        return EXIT_OTHER
    except Exception as error:  # the face turns anything else into one line
        if os.environ.get("GABOR_DEBUG"):
            raise
        print(f"gabor: error: {type(error).__name__}: {clip_text(str(error), 400)}", file=sys.stderr)
        return EXIT_OTHER

