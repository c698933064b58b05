"""The ``gabor`` command's flags (docs/spec.md §5): the argparse tree and its messages.

Every flag of every command is declared here, each group in its own ``add_…_flags``; argparse's
wording is rewritten into the one-line ``--FLAG: …`` form. Nothing here validates values: the
core's checks do, when the scene is built.
"""

from __future__ import annotations

import argparse
import functools
import os
import re
import sys

from .. import __version__
from ..core.model.presets import PRESETS, describe
from ..core.model.settings import of_command
from ..gl.fastpath import FAST_PATHS, QUAD_RENDERERS
from ..engines.targets import TARGETS


@functools.cache
def numberish() -> re.Pattern:
    """A negative value, not a flag (compiled on first use: only a value that begins with a
    single "-" needs it)."""
    return re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)


class UsageError(Exception):
    """A malformed command line; the message is the whole line to print."""


ARGPARSE_MESSAGES = (  # argparse's wording → the README's ``--FLAG: …`` form
    (r"argument (--[\w-]+): invalid choice: (.*) \(choose from (.*)\)",
     lambda m: f"{m[1]}: must be one of {m[3].replace(chr(39), '')}, got {clip_text(m[2])}"),
    (r"argument (--[\w-]+): invalid (\w+) value: (.*)",
     lambda m: f"{m[1]}: expected {'an integer' if m[2] == 'int' else 'a number'}, "
               f"got {clip_text(m[3])}"),
    (r"argument (--[\w-]+): expected one argument", lambda m: f"{m[1]}: expected a value"),
    (r"argument (--[\w-]+): ignored explicit argument (.*)",
     lambda m: f"{m[1]}: takes no value, got {clip_text(m[2])}"),
    (r"argument command: invalid choice: (.*) \(choose from (.*)\)",
     lambda m: f"unknown command {clip_text(m[1])}: use one of {m[2].replace(chr(39), '')}"),
    (r"the following arguments are required: (--[\w-]+).*",
     lambda m: f"{m[1]}: required (give {m[1]} VALUE)"),
)


def clip_text(text: str, most: int = 80) -> str:
    return text if len(text) <= most else text[:most - 1] + "…"


def terminal_columns() -> int:
    """The terminal's width, as shutil.get_terminal_size finds it: $COLUMNS, else the
    terminal of stdout, else 80 columns."""
    try:
        columns = int(os.environ.get("COLUMNS", 0))
    except ValueError:
        columns = 0
    if columns <= 0:
        try:
            columns = os.get_terminal_size(sys.__stdout__.fileno()).columns
        except (AttributeError, ValueError, OSError):
            columns = 0
    return columns if columns > 0 else 80


class Formatter(argparse.HelpFormatter):
    """argparse's help layout at the terminal's width: argparse's own formatter imports
    shutil (with bz2 and lzma) to ask it, and makes a formatter for every flag added."""

    def __init__(self, prog, **kwargs):
        kwargs.setdefault("width", terminal_columns() - 2)  # argparse's margin
        super().__init__(prog, **kwargs)


class Parser(argparse.ArgumentParser):
    flags: tuple = ()  # every flag of every command, for suggestions
    owners: dict = {}  # flag → the commands that take it

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line in the --FLAG form, no usage block
        raise UsageError(usage_message(message, self.flags))


def usage_message(message: str, flags) -> str:
    """argparse's `message` in the ``--FLAG: …`` form; an unknown flag gets the closest
    known one suggested (``--sizee`` → ``--size``)."""
    unknown = re.fullmatch(r"unrecognized arguments: (\S+).*", message, re.DOTALL)
    if unknown:
        flag = unknown[1].split("=", 1)[0]
        if flag in Parser.owners:  # another command's flag (preview --bake-uv)
            return f"{flag}: not a flag of this command (a flag of {Parser.owners[flag]})"
        import difflib  # only for a wrong flag

        close = difflib.get_close_matches(flag, flags, n=1, cutoff=0.6)
        hint = f" (did you mean {close[0]}?)" if close else ""
        return f"{clip_text(flag)}: unknown flag{hint}"
    for pattern, rewrite in ARGPARSE_MESSAGES:
        match = re.fullmatch(pattern, message, re.DOTALL)
        if match:
            return rewrite(match)
    return clip_text(message)

GL_HELP = "the headless OpenGL context: auto (EGL, else OSMesa), egl, osmesa"


def add_settings(parser: argparse.ArgumentParser, command: str, *groups: str):
    """The flags of the scene settings in `groups` that `command` takes, from their rows of
    viewer.core.model.settings (help, metavar, switch or value; values are checked by the
    scene, not here)."""
    for setting in of_command(command):
        if setting.group not in groups:
            continue
        if setting.kind == "switch":
            action = argparse.BooleanOptionalAction if setting.negatable else "store_true"
            parser.add_argument(setting.flag, action=action, default=None,
                                help=setting.help_text())
        else:
            parser.add_argument(setting.flag, metavar=setting.metavar,
                                help=setting.help_text())


def add_gl_flag(parser: argparse.ArgumentParser, text: str = GL_HELP):
    """``--gl``: which headless OpenGL library (``render``, ``preview``, ``bench``, ``fit``)."""
    parser.add_argument("--gl", choices=("auto", "egl", "osmesa"), default="auto", help=text)


def add_scene_flags(parser: argparse.ArgumentParser, command: str):
    """The parameter, frame and scene flags of ``render`` and ``preview``."""
    add_source_flags(parser)
    add_settings(parser, command, "noise", "band", "frame", "filter", "camera", "spectrum")
    parser.add_argument("--backend", choices=("gl", "numpy"), default=None,
                        help="gl: the GLSL renderer, headless (default, or the one stored in a "
                             "--params-from image); numpy: the float64 reference, no OpenGL "
                             "needed, slower")
    add_gl_flag(parser)
    add_settings(parser, command, "signal", "generator", "mesh", "solid")


def add_source_flags(parser: argparse.ArgumentParser):
    """Where the parameters come from: a preset, a params file, an image made by gabor."""
    parser.add_argument("--preset", help="; ".join(f"{name}: {describe(p)}"
                                                    for name, p in PRESETS.items())
                        + " (gabor info --presets)")
    parser.add_argument("--params", metavar="FILE", help="parameters from a TOML or JSON file")
    parser.add_argument("--params-from", metavar="IMAGE", help="parameters of an image made by gabor")


def add_perf_flags(parser: argparse.ArgumentParser):
    """How the GL renderer draws the noise view (``render``, ``preview``; docs/spec.md §14)."""
    parser.add_argument("--fast-path", choices=FAST_PATHS, default=None,
                        help="the impulse-table fast path: auto (default: where OpenGL "
                             f"≥ 4.3, not on Mesa's CPU renderers {'/'.join(QUAD_RENDERERS)}), "
                             "on, off (the quads)")


def build_parser() -> Parser:
    parser = Parser(prog="gabor", description="Gabor noise previewer and exporter.",
                    allow_abbrev=False)
    parser.add_argument("--version", action="version", version=f"gabor {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    render = commands.add_parser("render", help="render a view to PNG/EXR/TIFF",
                                 allow_abbrev=False)
    add_scene_flags(render, "render")
    render.add_argument("--raw", action="store_true", help="raw values (float formats only)")
    render.add_argument("--bit-depth", help="PNG: 8 (default) or 16 bits per channel; EXR and "
                                            "TIFF are float32")
    render.add_argument("--tile", help="tile size in pixels, even, 16 … 16384 (default 1024; "
                        "--workers, --mipmap: the tasks' square tiles, default 512)")
    render.add_argument("--out", metavar="PATH",
                        help="the file to write: .png, .exr, .tif or .tiff (written atomically)")
    render.add_argument("--quiet", action="store_true", help="no progress bar, no summary line")
    render.add_argument("--bake-uv", metavar="OUT",
                        help="bake the surface noise of --mesh into its UV texture, --size "
                             "texels, written to OUT (.png 8/16-bit, .exr): --view mesh-uv")
    render.add_argument("--mipmap", action="store_true",
                        help="a tiled, MIP-mapped texture (.exr, .tif): every level rendered "
                             "with the filter at its own size and zoom (needs --filter)")
    render.add_argument("--udim", metavar="COLSxROWS",
                        help="a UDIM set OUT's NAME.1001.EXT …, each tile --size px, one noise")
    render.add_argument("--workers", help="render on a local Dask cluster of N processes, "
                                          "1 … 256 (default: in this process)")
    render.add_argument("--scheduler", metavar="ADDRESS",
                        help="render on the Dask cluster at ADDRESS (tcp://HOST:8786)")
    add_perf_flags(render)
    preview = commands.add_parser("preview", help="the live preview window", allow_abbrev=False)
    add_scene_flags(preview, "preview")
    preview.add_argument("--shader", metavar="FILE.frag", help="a user fragment shader to run")
    preview.add_argument("--screenshot", metavar="PNG", help="save the last frame (with --frames)")
    preview.add_argument("--panel-screenshot", metavar="PNG",
                         help="save the noise panel as drawn, 1:1, unscaled (with --frames)")
    preview.add_argument("--screenshot-when", choices=("complete", "frames"), default="complete",
                         help="complete (default): after --frames wait (--screenshot-wait) until "
                              "every panel is at full resolution; frames: right after --frames")
    preview.add_argument("--screenshot-wait", metavar="S",
                         help="the most seconds --screenshot-when complete waits (default 120); "
                              "when it passes first the picture is saved and gabor exits 4")
    preview.add_argument("--frames", metavar="N", help="draw N frames, then exit")
    preview.add_argument("--trace", metavar="FILE", help="append JSON lines of events")
    add_perf_flags(preview)
    bench = commands.add_parser("bench", help="time the renderers", allow_abbrev=False)
    bench.add_argument("--json", action="store_true", help="print JSON instead of a table")
    bench.add_argument("--quick", action="store_true",
                       help="a few 512² and 256² cases of each table (about a minute)")
    bench.add_argument("--out", metavar="FILE.json", help="also write the results there")
    add_gl_flag(bench)
    bench.add_argument("--window", action="store_true",
                       help="UI frame rate of the preview window (needs an X display)")
    bench.add_argument("--fit", action="store_true", help="time gabor fit of a 512² exemplar")
    bench.add_argument("--scale", nargs="?", const="8192", metavar="SIZE",
                       help="big textures: an 8192² (or SIZE²) EXR export in process and on 2 "
                            "Dask workers in 512² and 256² tasks, the tiled EXR writer's MB/s "
                            "(minutes)")
    bench.add_argument("--mesh", action="store_true",
                       help="time the mesh view: a 512² sphere, 8 and 64 impulses, surface and "
                            "solid noise, filtered and not")
    info = commands.add_parser("info", help="OpenGL backends found, renderer, versions",
                               allow_abbrev=False)
    info.add_argument("--presets", action="store_true",
                      help="list the presets and their values instead")
    add_fit_command(commands)
    snippet = commands.add_parser(
        "snippet", allow_abbrev=False, help="the noise shader for another engine",
        description="Print (or with --out write) shaders/lib/gabor.glsl as a complete program for "
                    "another engine, with an example entry point evaluating the parameters "
                    "given (flags, --preset, --params, --params-from; default: the defaults) "
                    "for one anisotropic, isotropic or band-limited noise, tileable with "
                    "--tileable. hlsl and msl need glslangValidator and spirv-cross (Debian "
                    "packages glslang-tools, spirv-cross); without them: exit 2.")
    snippet.add_argument("--target", required=True, choices=TARGETS,
                         help="glsl330 (OpenGL 3.3), gles300 (WebGL2), vulkan (GLSL 450), "
                              "shadertoy (an Image tab), hlsl (SM 5.0), msl (Metal 2.0)")
    snippet.add_argument("--out", metavar="PATH", help="write here (atomically), not to stdout")
    add_source_flags(snippet)
    add_settings(snippet, "snippet", "noise", "band", "frame", "filter", "signal", "generator",
                 "solid")
    snippet.add_argument("--tileable", action="store_true", default=None,
                         help="the entry point draws tileable noise through gaborPeriodic, "
                              "periodic over --size pixels")
    snippet.add_argument("--size", help="tileable: the period, N or WxH px (default 512)")
    Parser.flags = tuple(sorted({flag for sub in (parser, render, preview, bench, snippet)
                                 for action in sub._actions for flag in action.option_strings}))
    owners = {flag: [name for name, sub in commands.choices.items()
                     if flag in sub._option_string_actions] for flag in Parser.flags}
    Parser.owners = {flag: ", ".join(f"gabor {name}" for name in names)
                     for flag, names in owners.items() if names}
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
    fit.add_argument("--colour", choices=("pca", "luminance"), default=None,
                     help="a colour exemplar: pca (default), each decorrelated channel its own "
                          "design; luminance, one design through a quantile colour map")
    fit.add_argument("--view", choices=("panels",), help="panels: exemplar | synthesis over "
                                                          "their log spectra, to --panels-out")
    fit.add_argument("--panels-out", metavar="P.png", help="where --view panels goes (PNG)")
    fit.add_argument("--baseline", choices=("rpn",), help="rpn: also write the random-phase "
                                                          "noise of the exemplar")
    fit.add_argument("--baseline-out", metavar="B.png", help="where (default OUT-rpn.png)")
    fit.add_argument("--texton-out", metavar="T.exr",
                     help="also write the design's random-phase texton: one period, float EXR")
    fit.add_argument("--seed", help="the seed of the panels' synthesis, the baseline and the "
                                    "texton (default 0)")
    fit.add_argument("--backend", choices=("gl", "numpy"), default=None,
                     help="what draws the panels' synthesis: gl (default) or numpy")
    add_gl_flag(fit, "the headless GL library of the panels' synthesis: auto (EGL, then "
                     "OSMesa), egl, osmesa")
    fit.set_defaults(gl=None)  # given or not: fit_applicable refuses it without --view panels
    fit.add_argument("--quiet", action="store_true", help="no summary line")


def join_negative_values(argv: list[str]) -> list[str]:
    """``--center -1e6,2.5`` → ``--center=-1e6,2.5``, so argparse does not see a flag."""
    out, i = [], 0
    while i < len(argv):
        token = argv[i]
        if (token.startswith("--") and "=" not in token and i + 1 < len(argv)
                and argv[i + 1][:1] == "-" and argv[i + 1][1:2] != "-"
                and numberish().match(argv[i + 1])):
            out.append(f"{token}={argv[i + 1]}")
            i += 2
            continue
        out.append(token)
        i += 1
    return out
