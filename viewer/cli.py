"""The ``gabor`` command (docs/spec.md §5): argument parsing, precedence, messages and exit codes.

Exit codes: 0 done; 2 bad input (one ``gabor: error: …`` line); 3 no usable OpenGL; 1 other.
Everything below this face raises; only this module prints and exits.
"""

from __future__ import annotations

import argparse
import difflib
import json
import os
import re
import signal
import sys
import time
from pathlib import Path

from . import __version__
from .core.checks import ParamError, choice, quoted
from .core.colormap import COLORMAPS
from .core.presets import PRESETS, describe, table as presets_table
from .core.scene import VIEWS, Scene
from .gl.snippet import TARGETS
from .io.paramsfile import PARAM_FLAGS, SCENE_KEYS, resolve

EXIT_BAD_INPUT, EXIT_NO_GL, EXIT_OTHER = 2, 3, 1
SIGNALS = (signal.SIGTERM, signal.SIGHUP)  # end like Ctrl-C: exit 128 + signal, nothing left
NUMBERISH = re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)  # a negative value, not a flag


class UsageError(Exception):
    """A malformed command line; the message is the whole line to print."""


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived: unwinds like KeyboardInterrupt, so temporary files go."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _terminate(signum, frame):
    raise Terminated(signum)


ARGPARSE_MESSAGES = (  # argparse's wording → the README's ``--FLAG: …`` form
    (r"argument (--[\w-]+): invalid choice: (.*) \(choose from (.*)\)",
     lambda m: f"{m[1]}: must be one of {m[3].replace(chr(39), '')}, got {_cut(m[2])}"),
    (r"argument (--[\w-]+): invalid (\w+) value: (.*)",
     lambda m: f"{m[1]}: expected {'an integer' if m[2] == 'int' else 'a number'}, "
               f"got {_cut(m[3])}"),
    (r"argument (--[\w-]+): expected one argument", lambda m: f"{m[1]}: expected a value"),
    (r"argument (--[\w-]+): ignored explicit argument (.*)",
     lambda m: f"{m[1]}: takes no value, got {_cut(m[2])}"),
    (r"argument command: invalid choice: (.*) \(choose from (.*)\)",
     lambda m: f"unknown command {_cut(m[1])}: use one of {m[2].replace(chr(39), '')}"),
    (r"the following arguments are required: (--[\w-]+).*",
     lambda m: f"{m[1]}: required (give {m[1]} VALUE)"),
)


def _cut(text: str, most: int = 80) -> str:
    return text if len(text) <= most else text[:most - 1] + "…"


class Parser(argparse.ArgumentParser):
    flags: tuple = ()  # every flag of every command, for suggestions

    def error(self, message):  # one line in the --FLAG form, no usage block
        raise UsageError(usage_message(message, self.flags))


def usage_message(message: str, flags) -> str:
    """argparse's `message` in the ``--FLAG: …`` form; an unknown flag gets the closest
    known one suggested (``--sizee`` → ``--size``)."""
    unknown = re.fullmatch(r"unrecognized arguments: (\S+).*", message, re.DOTALL)
    if unknown:
        flag = unknown[1].split("=", 1)[0]
        close = difflib.get_close_matches(flag, flags, n=1, cutoff=0.6)
        hint = f" (did you mean {close[0]}?)" if close else ""
        return f"{_cut(flag)}: unknown flag{hint}"
    for pattern, rewrite in ARGPARSE_MESSAGES:
        match = re.fullmatch(pattern, message, re.DOTALL)
        if match:
            return rewrite(match)
    return _cut(message)


def add_scene_flags(parser: argparse.ArgumentParser):
    """The parameter and frame flags shared by ``render`` and ``preview``."""
    add_param_flags(parser)
    add_frame_flags(parser)


def add_param_flags(parser: argparse.ArgumentParser):
    """The noise parameter flags and their sources (``render``, ``preview``, ``snippet``)."""
    parser.add_argument("--preset", help="; ".join(f"{name}: {describe(p)}"
                                                    for name, p in PRESETS.items())
                        + " (gabor info --presets)")
    parser.add_argument("--params", metavar="FILE", help="parameters from a TOML or JSON file")
    parser.add_argument("--params-from", metavar="IMAGE", help="parameters of an image made by gabor")
    parser.add_argument("--K", help="envelope magnitude, > 0 (default 1)")
    parser.add_argument("--a", help="envelope width, 1/px, 0.001 … 1 (default 0.05)")
    parser.add_argument("--F0", help="carrier frequency, cycles/px, 0 … 1 (default 0.0625)")
    parser.add_argument("--omega0", help="carrier orientation, rad (default π/4)")
    parser.add_argument("--impulses", help="mean impulses per cell, (0, 1024] (default 64)")
    parser.add_argument("--mode", help="anisotropic, isotropic, band-limited or spectrum-table (its atoms in a params file)")
    parser.add_argument("--seed", help="global seed offset, 0 … 4294967295, or 'random'")
    parser.add_argument("--F0-min", help="band-limited: lowest kernel frequency, 0 … F0-max "
                                         "(default 0.05)")
    parser.add_argument("--F0-max", help="band-limited: highest kernel frequency, F0-min … 1 "
                                         "(default 0.1)")
    parser.add_argument("--omega-min", help="band-limited: lowest orientation, rad (default 0)")
    parser.add_argument("--omega-max", help="band-limited: highest orientation, rad, ≥ "
                                            "omega-min (default π)")


def add_frame_flags(parser: argparse.ArgumentParser):
    """The design and frame flags beyond one noise's parameters (``render``, ``preview``)."""
    parser.add_argument("--tileable", action="store_true", default=None,
                        help="periodic over the output size (W×H output pixels): seamless tiles")
    parser.add_argument("--colormap", help=f"one of: {', '.join(COLORMAPS)} (default grey); a "
                                           "params file may give a list of stops instead")
    parser.add_argument("--filter", action=argparse.BooleanOptionalAction, default=None,
                        help="anti-aliased: each pixel the noise's average over a Gaussian "
                             "pixel (render: off by default; preview: on, --no-filter)")
    parser.add_argument("--filter-width", metavar="S",
                        help="the pixel filter's standard deviation, output px, > 0 (default 0.5)")
    parser.add_argument("--camera-height", metavar="H",
                        help="plane view: camera height, noise px, (0, 1e6] (default 100)")
    parser.add_argument("--pitch", metavar="DEG",
                        help="plane view: degrees below the horizon, (0, 90] (default 20)")
    parser.add_argument("--fov", metavar="DEG",
                        help="plane view: vertical field of view, degrees, 1 … 150 (default 60)")
    parser.add_argument("--yaw", metavar="DEG", help="plane view: heading, degrees (default 0)")
    parser.add_argument("--size", help="N or WxH pixels, 1 … 65536 (default 512)")
    parser.add_argument("--center", metavar="X,Y", help="view centre in px, y up (default 0,0)")
    parser.add_argument("--zoom", help="output pixels per noise px, > 0 (default 1)")
    parser.add_argument("--view", help=f"one of: {', '.join(VIEWS)} (default noise); panels "
                                       "writes 2W×2H: the four views, each --size")
    parser.add_argument("--fmax", help="spectrum views reach ±fmax cycles/px, > 0 (default 0.5)")
    parser.add_argument("--spectrum-window", metavar="M",
                        help="spectral sums over (2M+1)² cells, M = 0 … 16 (default 1)")
    parser.add_argument("--spectrum-scale", help="linear or log display of spectra")
    parser.add_argument("--taper", help="periodogram data window: none (default) or hann "
                                        "(less '+'-shaped leakage from the image's edges)")
    parser.add_argument("--backend", choices=("gl", "numpy"), default=None,
                        help="gl: the GLSL renderer, headless (default, or the one stored in a "
                             "--params-from image); numpy: the float64 reference, no OpenGL "
                             "needed, slower")
    parser.add_argument("--gl", choices=("auto", "egl", "osmesa"), default="auto",
                        help="the headless OpenGL context: auto (EGL, else OSMesa), egl, osmesa")


def build_parser() -> Parser:
    parser = Parser(prog="gabor", description="Gabor noise previewer and exporter.",
                    allow_abbrev=False)
    parser.add_argument("--version", action="version", version=f"gabor {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    render = commands.add_parser("render", help="render a view to PNG/EXR/TIFF",
                                 allow_abbrev=False)
    add_scene_flags(render)
    render.add_argument("--raw", action="store_true", help="raw values (float formats only)")
    render.add_argument("--bit-depth", help="PNG: 8 (default) or 16 bits per channel; EXR and "
                                            "TIFF are float32")
    render.add_argument("--tile", help="tile size in pixels, even, 16 … 16384 (default 1024)")
    render.add_argument("--out", required=True, metavar="PATH",
                        help="the file to write: .png, .exr, .tif or .tiff (written atomically)")
    render.add_argument("--quiet", action="store_true", help="no progress bar, no summary line")
    preview = commands.add_parser("preview", help="the live preview window", allow_abbrev=False)
    add_scene_flags(preview)
    preview.add_argument("--shader", metavar="FILE.frag", help="a user fragment shader to run")
    preview.add_argument("--screenshot", metavar="PNG", help="save the last frame (with --frames)")
    preview.add_argument("--panel-screenshot", metavar="PNG",
                         help="save the noise panel as drawn, 1:1, unscaled (with --frames)")
    preview.add_argument("--screenshot-when", choices=("complete", "frames"), default="complete",
                         help="complete (default): after --frames wait (at most 120 s) until "
                              "every panel is at full resolution; frames: right after --frames")
    preview.add_argument("--frames", metavar="N", help="draw N frames, then exit")
    preview.add_argument("--trace", metavar="FILE", help="append JSON lines of events")
    bench = commands.add_parser("bench", help="time the renderers", allow_abbrev=False)
    bench.add_argument("--json", action="store_true", help="print JSON instead of a table")
    bench.add_argument("--quick", action="store_true", help="a few cases at 512² only")
    bench.add_argument("--out", metavar="FILE.json", help="also write the results there")
    bench.add_argument("--gl", choices=("auto", "egl", "osmesa"), default="auto",
                       help="the headless OpenGL context: auto (EGL, else OSMesa), egl, osmesa")
    bench.add_argument("--window", action="store_true",
                       help="UI frame rate of the preview window (needs an X display)")
    bench.add_argument("--fit", action="store_true", help="time gabor fit of a 512² exemplar")
    info = commands.add_parser("info", help="OpenGL backends found, renderer, versions",
                               allow_abbrev=False)
    info.add_argument("--presets", action="store_true",
                      help="list the presets and their values instead")
    add_fit_command(commands)
    snippet = commands.add_parser(
        "snippet", allow_abbrev=False, help="the noise shader for another engine",
        description="Print (or with --out write) shaders/gabor.glsl as a complete program for "
                    "another engine, with an example entry point evaluating the parameters "
                    "given (flags, --preset, --params, --params-from; default: the defaults) "
                    "for one anisotropic, isotropic or band-limited noise, tileable with "
                    "--tileable. hlsl and msl need glslangValidator and spirv-cross (Debian "
                    "packages glslang-tools, spirv-cross); without them: exit 2.")
    snippet.add_argument("--target", required=True, choices=TARGETS,
                         help="glsl330 (OpenGL 3.3), gles300 (WebGL2), vulkan (GLSL 450), "
                              "shadertoy (an Image tab), hlsl (SM 5.0), msl (Metal 2.0)")
    snippet.add_argument("--out", metavar="PATH", help="write here (atomically), not to stdout")
    add_param_flags(snippet)
    snippet.add_argument("--tileable", action="store_true", default=None,
                         help="the entry point draws tileable noise through gaborPeriodic, "
                              "periodic over --size pixels")
    snippet.add_argument("--size", help="tileable: the period, N or WxH px (default 512)")
    Parser.flags = tuple(sorted({flag for sub in (parser, render, preview, bench, snippet)
                                 for action in sub._actions for flag in action.option_strings}))
    return parser


def add_fit_command(commands):
    fit = commands.add_parser(
        "fit", allow_abbrev=False, help="fit a spectrum-table noise to an exemplar texture",
        description="Gabor noise by example (Galerne et al. 2012): estimate the exemplar's "
                    "power spectrum, decompose it into Gabor atoms, write the design as a params "
                    "file for gabor render --params.")
    fit.add_argument("exemplar", metavar="EXEMPLAR", help="any image OpenImageIO reads, ≥ 32²")
    fit.add_argument("--out", required=True, metavar="DESIGN.toml",
                     help="the params file to write (TOML, atomically)")
    fit.add_argument("--max-atoms", metavar="N", help="atoms per layer, 1 … 128 (default 128)")
    fit.add_argument("--bandwidths", metavar="A,A,…",
                     help="the layers' bandwidths a, 1/px, each 0.001 … 1 (default: octaves)")
    fit.add_argument("--view", choices=("panels",), help="panels: exemplar | synthesis over "
                                                          "their log spectra, to --panels-out")
    fit.add_argument("--panels-out", metavar="P.png", help="where --view panels goes (PNG)")
    fit.add_argument("--baseline", choices=("rpn",), help="rpn: also write the random-phase "
                                                          "noise of the exemplar")
    fit.add_argument("--baseline-out", metavar="B.png", help="where (default OUT-rpn.png)")
    fit.add_argument("--seed", help="the synthesis of the panels: its seed (default 0)")
    fit.add_argument("--backend", choices=("gl", "numpy"), default="gl",
                     help="what draws the panels' synthesis: gl (default) or numpy")
    fit.add_argument("--gl", choices=("auto", "egl", "osmesa"), default="auto",
                     help="the headless GL library: auto (EGL, then OSMesa), egl, osmesa")
    fit.add_argument("--quiet", action="store_true", help="no summary line")


def join_negative_values(argv: list[str]) -> list[str]:
    """``--center -1e6,2.5`` → ``--center=-1e6,2.5``, so argparse does not see a flag."""
    out, i = [], 0
    while i < len(argv):
        token = argv[i]
        if (token.startswith("--") and "=" not in token and i + 1 < len(argv)
                and NUMBERISH.match(argv[i + 1])):
            out.append(f"{token}={argv[i + 1]}")
            i += 2
            continue
        out.append(token)
        i += 1
    return out


def scene_from_args(args) -> tuple[Scene, dict]:
    """The scene of a parsed command line (viewer.io.paramsfile.resolve has the rules)."""
    flags = {key: getattr(args, key, None) for key in (*PARAM_FLAGS, *SCENE_KEYS)}
    return resolve(flags, args.preset, args.params, args.params_from)


def parse_tile(text) -> int | None:
    if text is None:
        return None
    if not re.fullmatch(r"\d+", str(text)) or not 16 <= int(text) <= 16384 or int(text) % 2:
        raise ParamError("tile", f"expected an even integer 16 … 16384, got {quoted(text)}")
    return int(text)


class ProgressBar:
    """A one-line progress bar with an ETA on stderr, drawn at most ten times a second."""

    def __init__(self, stream=sys.stderr, width: int = 30):
        self.stream, self.width = stream, width
        self.start = self.drawn = time.perf_counter()

    def __call__(self, fraction: float):
        now = time.perf_counter()
        if now - self.drawn < 0.1 and fraction < 1.0:
            return
        self.drawn = now
        elapsed = now - self.start
        left = elapsed * (1.0 - fraction) / fraction if fraction > 0 else float("inf")
        filled = int(self.width * fraction)
        self.stream.write(f"\rgabor: [{'#' * filled}{'.' * (self.width - filled)}] "
                          f"{100 * fraction:5.1f} %  {elapsed:6.1f} s, {left:6.1f} s left ")
        self.stream.flush()

    def close(self):
        self.stream.write("\n")
        self.stream.flush()


def command_render(args) -> int:
    from .api import export
    from .io.images import FLOAT_FORMATS, Output

    scene, stored = scene_from_args(args)
    # --params-from restores raw, bit depth and backend too: the same command reproduces the file
    is_float = Path(args.out).suffix.lower() in FLOAT_FORMATS
    if is_float and args.bit_depth and args.bit_depth.strip() == "16":  # 8: the default, moot
        raise ParamError("bit-depth", f"{quoted(Path(args.out).suffix)} is always float32: 16 "
                                      "bits are for .png")
    raw = args.raw or (stored.get("raw", False) and is_float)
    depth = int(choice("bit-depth", args.bit_depth.strip(), ("8", "16"))) if args.bit_depth \
        else stored.get("bit_depth", 8)
    output = Output(args.out, raw=raw, bit_depth=depth)
    backend = args.backend or stored.get("backend") or "gl"  # an explicit flag wins
    tile = parse_tile(args.tile)
    if stored.get("random_seed"):
        print(f"gabor: seed {scene.params.seed}")
    if not args.quiet:
        announce_duration(scene, output, backend, args.gl)
    start = time.perf_counter()
    bar = ProgressBar() if sys.stderr.isatty() and not args.quiet else None
    try:
        height, width = export(scene, output, backend, args.gl, tile, progress=bar)
    finally:
        if bar:
            bar.close()
    elapsed = time.perf_counter() - start
    if not args.quiet:
        print(f"gabor: wrote {output.path} ({width}×{height} {scene.view}, "
              f"{backend}, {elapsed:.2f} s)")
    return 0


ANNOUNCE_SECONDS = 60.0  # renders estimated to take longer say so before they start


def announce_duration(scene: Scene, output, backend: str, gl: str):
    """Print the estimated time of a long render (terminal or not), after the checks that
    fail at once (memory, target) and before the work."""
    from .api import check_memory, estimated_seconds, worth_estimating

    if not worth_estimating(scene):
        return
    output.check_writable()
    check_memory(scene, output)
    seconds = estimated_seconds(scene, backend, gl)
    if seconds > ANNOUNCE_SECONDS:
        print(f"gabor: this render should take about {seconds:.0f} s "
              f"({seconds / 60:.1f} min, timed from a small draw)", flush=True)


def command_preview(args) -> int:
    if args.filter is None:  # the window filters by default
        args.filter = True
    scene, _ = scene_from_args(args)
    if args.backend not in (None, "gl"):
        raise ParamError("backend", "the preview window draws with OpenGL: use --backend gl")
    shader = Path(args.shader) if args.shader else None
    if shader and not shader.is_file():
        raise ParamError("shader", f"no such file {quoted(args.shader)}")
    frames = None if args.frames is None else parse_frames(args.frames)
    for flag in ("screenshot", "panel_screenshot"):
        if getattr(args, flag) and frames is None:
            raise ParamError(flag.replace("_", "-"), "needs --frames N: the frame to save")
    from .api import export
    from .preview import PreviewOptions, run_preview  # imgui only when asked for

    run_preview(PreviewOptions(
        scene=scene, shader=shader, frames=frames, exporter=export,
        screenshot=Path(args.screenshot) if args.screenshot else None,
        panel_screenshot=Path(args.panel_screenshot) if args.panel_screenshot else None,
        screenshot_when=args.screenshot_when,
        trace=Path(args.trace) if args.trace else None, idling=frames is None,
        export_view=scene.view if args.view else "panels"))
    if args.screenshot:
        print(f"gabor: wrote {args.screenshot}")
    return 0


def parse_frames(text) -> int:
    if not re.fullmatch(r"\s*\d+\s*", str(text)) or int(text) < 1:
        raise ParamError("frames", f"expected an integer ≥ 1, got {quoted(text)}")
    return int(text)


def command_info(args) -> int:
    if args.presets:
        print(presets_table())
        return 0
    from .gl.context import availability, create_context, describe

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
        print(f"{name}: {info['renderer']} | OpenGL {info['version']} | {info['vendor']}")
        ctx.release()
    import moderngl
    import numpy
    import OpenImageIO
    print(f"moderngl {moderngl.__version__}, numpy {numpy.__version__}, "
          f"OpenImageIO {OpenImageIO.__version__}, Python {sys.version.split()[0]}")
    return 0


def command_bench(args) -> int:
    from . import bench

    if args.window:
        return bench.run_window_bench(json_output=args.json)
    if args.fit:
        return bench.run_fit_bench(json_output=args.json)
    note = (lambda text: print(f"gabor: bench {text}", file=sys.stderr)) if sys.stderr.isatty() else None
    results = bench.run(gl=args.gl, quick=args.quick, progress=note)
    print(json.dumps(results, indent=1) if args.json else bench.table(results))
    if args.out:
        bench.save(results, Path(args.out))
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
    from .gl.snippet import generate
    from .io.atomic import write_text

    scene, _ = scene_from_args(args)
    check_snippet_scene(scene)
    text = generate(args.target, scene.params, scene.grid() if scene.tileable else None)
    if args.out is None:
        sys.stdout.write(text)
        return 0
    write_text(args.out, text)
    print(f"gabor: wrote {args.out} ({args.target})")
    return 0


def parse_fit_options(args):
    """FitOptions of the command line, or ParamError naming the flag."""
    from .core.checks import in_range, integer
    from .core.fit import FitOptions
    from .core.params import TABLE_MAX

    values = {}
    if args.max_atoms is not None:
        values["max_atoms"] = integer("max-atoms", args.max_atoms, 1, TABLE_MAX)
    if args.bandwidths is not None:
        parts = [part for part in str(args.bandwidths).split(",") if part.strip()]
        if not 1 <= len(parts) <= 16:
            raise ParamError("bandwidths", f"expected 1 … 16 values a, 0.001 … 1, got "
                                           f"{args.bandwidths!r}")
        values["bandwidths"] = tuple(sorted(in_range("bandwidths", p, 0.001, 1.0) for p in parts))
    return FitOptions(**values)


def fit_targets(args) -> dict:
    """The files `gabor fit` writes, each checked before any work: name → path."""
    from .io.atomic import check_target

    targets = {"out": Path(args.out)}
    if args.view == "panels":
        if not args.panels_out:
            raise ParamError("panels-out", "--view panels needs --panels-out P.png")
        targets["panels-out"] = Path(args.panels_out)
    if args.baseline:
        out = Path(args.out)
        targets["baseline-out"] = Path(args.baseline_out or out.with_name(out.stem + "-rpn.png"))
    for flag, path in targets.items():
        suffix = ".toml" if flag == "out" else ".png"
        if path.suffix.lower() != suffix:
            raise ParamError(flag, f"expected a {suffix} file, got {str(path)!r}")
        check_target(path, flag)
    return targets


def command_fit(args) -> int:
    import numpy as np

    from .api import fit_exemplar, synthesis
    from .core import exemplar as texture
    from .io.designfile import write_design
    from .io.images import read_exemplar, write_picture
    from .io.paramsfile import parse_seed

    options = parse_fit_options(args)
    targets = fit_targets(args)
    seed = parse_seed(args.seed) if args.seed is not None else 0
    pixels = texture.check_exemplar(read_exemplar(args.exemplar))
    start = time.perf_counter()
    result = fit_exemplar(pixels, options)
    elapsed = time.perf_counter() - start
    grey = texture.luminance(pixels)
    pictures = {}
    if "panels-out" in targets:
        made = synthesis(result.scene, seed, args.backend, args.gl)
        pictures["panels-out"] = texture.comparison_panels(grey, made)
    if "baseline-out" in targets:
        pictures["baseline-out"] = texture.random_phase_noise(grey, seed)
    write_design(targets["out"], result.scene, Path(args.exemplar).name)
    for flag, picture in pictures.items():
        rgb = np.repeat((np.clip(picture, 0, 1) * 255 + 0.5).astype(np.uint8)[:, :, None], 3, 2)
        write_picture(targets[flag], rgb, flag)
    if not args.quiet:
        atoms = sum(len(layer.params.atoms) for layer in result.scene.layers)
        print(f"gabor: wrote {args.out} ({len(result.scene.layers)} layers, {atoms} atoms, "
              f"relative gap {result.gap:.1e}, fit {elapsed:.2f} s)")
    return 0


COMMANDS = {"fit": command_fit, "render": command_render, "info": command_info, "bench": command_bench,
            "snippet": command_snippet, "preview": command_preview}


def main(argv: list[str] | None = None) -> int:
    argv = join_negative_values(list(sys.argv[1:] if argv is None else argv))
    from .gl.context import GLUnavailable
    from .io.atomic import WriteError

    previous = {sig: signal.signal(sig, _terminate) for sig in SIGNALS}
    try:
        args = build_parser().parse_args(argv)
        return COMMANDS[args.command](args)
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
    except WriteError as error:
        print(f"gabor: error: {error}", file=sys.stderr)
        return EXIT_OTHER
    except Exception as error:  # the face turns anything else into one line
        if os.environ.get("GABOR_DEBUG"):
            raise
        print(f"gabor: error: {type(error).__name__}: {_cut(str(error), 400)}", file=sys.stderr)
        return EXIT_OTHER
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


if __name__ == "__main__":
    sys.exit(main())
