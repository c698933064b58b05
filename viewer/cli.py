"""The ``gabor`` command (SPEC §5): argument parsing, precedence, messages and exit codes.

Exit codes: 0 done; 2 bad input (one ``gabor: error: …`` line); 3 no usable OpenGL; 1 other.
Everything below this face raises; only this module prints and exits.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import secrets
import sys
import time
import tomllib
from pathlib import Path

from . import __version__
from .params import PRESETS, SEED_MAX, VIEWS, GaborParams, ParamError, Scene, preset

EXIT_BAD_INPUT, EXIT_NO_GL, EXIT_OTHER = 2, 3, 1
NUMBERISH = re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)  # a negative value, not a flag
PARAM_FLAGS = ("K", "a", "F0", "omega0", "impulses", "mode", "seed")
SCENE_KEYS = ("size", "center", "zoom", "view", "fmax", "spectrum_window", "spectrum_scale")


class UsageError(Exception):
    """A malformed command line; the message is the whole line to print."""


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage block
        raise UsageError(message)


def add_scene_flags(parser: argparse.ArgumentParser):
    """The parameter and frame flags shared by ``render`` and ``preview``."""
    parser.add_argument("--preset", help=f"one of: {', '.join(PRESETS)}")
    parser.add_argument("--params", metavar="FILE", help="parameters from a TOML or JSON file")
    parser.add_argument("--params-from", metavar="IMAGE", help="parameters of an image made by gabor")
    parser.add_argument("--K", help="envelope magnitude, > 0 (default 1)")
    parser.add_argument("--a", help="envelope width, 1/px, 0.001 … 1 (default 0.05)")
    parser.add_argument("--F0", help="carrier frequency, cycles/px, 0 … 1 (default 0.0625)")
    parser.add_argument("--omega0", help="carrier orientation, rad (default π/4)")
    parser.add_argument("--impulses", help="mean impulses per cell, (0, 1024] (default 64)")
    parser.add_argument("--mode", help="anisotropic or isotropic")
    parser.add_argument("--seed", help="global seed offset, 0 … 4294967295, or 'random'")
    parser.add_argument("--size", help="N or WxH pixels, 1 … 65536 (default 512)")
    parser.add_argument("--center", metavar="X,Y", help="view centre in px, y up (default 0,0)")
    parser.add_argument("--zoom", help="output pixels per noise px, > 0 (default 1)")
    parser.add_argument("--view", help=f"one of: {', '.join(VIEWS)}")
    parser.add_argument("--fmax", help="spectrum views reach ±fmax cycles/px, > 0 (default 0.5)")
    parser.add_argument("--spectrum-window", metavar="M",
                        help="spectral sums over (2M+1)² cells, M = 0 … 16 (default 1)")
    parser.add_argument("--spectrum-scale", help="linear or log display of spectra")
    parser.add_argument("--backend", choices=("gl", "numpy"), default="gl")
    parser.add_argument("--gl", choices=("auto", "egl", "osmesa"), default="auto")


def build_parser() -> Parser:
    parser = Parser(prog="gabor", description="Gabor noise previewer and exporter.",
                    allow_abbrev=False)
    parser.add_argument("--version", action="version", version=f"gabor {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    render = commands.add_parser("render", help="render a view to PNG/EXR/TIFF",
                                 allow_abbrev=False)
    add_scene_flags(render)
    render.add_argument("--raw", action="store_true", help="raw values (float formats only)")
    render.add_argument("--bit-depth", type=int, choices=(8, 16), default=None)
    render.add_argument("--tile", help="tile size in pixels, 16 … 16384 (default 1024)")
    render.add_argument("--out", required=True, metavar="PATH")
    preview = commands.add_parser("preview", help="the live preview window", allow_abbrev=False)
    add_scene_flags(preview)
    preview.add_argument("--shader", metavar="FILE.frag", help="a user fragment shader to run")
    preview.add_argument("--screenshot", metavar="PNG", help="save the last frame (with --frames)")
    preview.add_argument("--frames", metavar="N", help="draw N frames, then exit")
    preview.add_argument("--trace", metavar="FILE", help="append JSON lines of events")
    bench = commands.add_parser("bench", help="time the renderers", allow_abbrev=False)
    bench.add_argument("--json", action="store_true", help="print JSON instead of a table")
    bench.add_argument("--gl", choices=("auto", "egl", "osmesa"), default="auto")
    bench.add_argument("--window", action="store_true",
                       help="UI frame rate of the preview window (needs an X display)")
    commands.add_parser("info", help="OpenGL backends found, renderer, versions")
    return parser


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


def parse_size(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"\s*(\d+)\s*(?:[x×]\s*(\d+)\s*)?", str(text))
    if not match:
        raise ParamError("size", f"expected N or WxH with 1 ≤ N ≤ 65536, got {text!r}")
    width = int(match.group(1))
    return width, int(match.group(2) or width)


def parse_center(text) -> tuple[float, float]:
    if isinstance(text, (list, tuple)):
        parts = list(text)
    else:
        parts = str(text).split(",")
    if len(parts) != 2:
        raise ParamError("center", f"expected X,Y (two finite numbers), got {text!r}")
    values = []
    for part in parts:
        try:
            values.append(float(part))
        except (TypeError, ValueError):
            raise ParamError("center", f"expected X,Y (two finite numbers), got {text!r}") from None
    return tuple(values)


def parse_seed(text) -> int:
    if str(text).strip().lower() == "random":
        return secrets.randbelow(SEED_MAX + 1)
    if not re.fullmatch(r"\s*\d+\s*", str(text)):
        raise ParamError("seed", f"expected an integer 0 … {SEED_MAX} or 'random', got {text!r}")
    return int(text)


def load_params_file(path: str) -> dict:
    """A flat dict of parameters and settings from a TOML or JSON file."""
    file = Path(path)
    suffix = file.suffix.lower()
    if suffix not in (".toml", ".json"):
        raise ParamError("params", f"expected a .toml or .json file, got {path!r}")
    try:
        text = file.read_text()
    except OSError as error:
        raise ParamError("params", f"cannot read {path!r}: {error.strerror}") from None
    try:
        values = tomllib.loads(text) if suffix == ".toml" else json.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError, UnicodeDecodeError) as error:
        raise ParamError("params", f"cannot parse {path!r}: {error}") from None
    if not isinstance(values, dict):
        raise ParamError("params", f"{path!r} must hold a table of parameters")
    unknown = set(values) - set(PARAM_FLAGS) - set(SCENE_KEYS) - {"preset"}
    if unknown:
        raise ParamError("params", f"unknown key {sorted(unknown)[0]!r} in {path!r}")
    return values


def scene_from_args(args) -> tuple[Scene, dict]:
    """The scene of a command line: defaults < preset < --params < --params-from < flags.

    Returns the scene and the output settings (raw, bit_depth) taken from --params-from.
    """
    layers = []
    if args.preset:
        layers.append({"preset": args.preset})
    if args.params:
        layers.append(load_params_file(args.params))
    stored = {}
    if args.params_from:
        from .image_io import read_metadata  # image I/O only when needed
        record = read_metadata(args.params_from)
        scene = record["scene"]
        layers.append({**scene["params"], "size": (scene["width"], scene["height"]),
                       **{k: v for k, v in scene.items() if k in SCENE_KEYS}})
        stored = {"raw": record.get("raw", False), "bit_depth": record.get("bit_depth", 8)}
    flags = {k: getattr(args, k) for k in (*PARAM_FLAGS, *SCENE_KEYS) if getattr(args, k) is not None}
    layers.append(flags)
    return _merge(layers), stored


def _merge(layers: list[dict]) -> Scene:
    defaults = Scene()
    params = defaults.params.to_dict()
    frame = {"size": defaults.size, "center": defaults.center, "zoom": defaults.zoom,
             "view": defaults.view, "fmax": defaults.fmax,
             "spectrum_window": defaults.spectrum_window, "spectrum_scale": defaults.spectrum_scale}
    for layer in layers:
        if "preset" in layer:
            params = preset(layer["preset"]).to_dict()
        for key, value in layer.items():
            if key in frame:
                frame[key] = value
            elif key in params:
                params[key] = value
    params["seed"] = parse_seed(params["seed"]) if isinstance(params["seed"], str) else params["seed"]
    for key in ("K", "a", "F0", "omega0", "impulses"):
        params[key] = _float(key, params[key])
    size = parse_size(frame["size"]) if isinstance(frame["size"], str) else _pair("size", frame["size"])
    return Scene(params=GaborParams(**params), width=size[0], height=size[1],
                 center=parse_center(frame["center"]), zoom=_float("zoom", frame["zoom"]),
                 view=frame["view"], fmax=_float("fmax", frame["fmax"]),
                 spectrum_window=frame["spectrum_window"], spectrum_scale=frame["spectrum_scale"])


def _float(flag: str, value) -> float:
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            raise ParamError(flag, f"expected a number, got {value!r}") from None
    return value


def _pair(flag: str, value) -> tuple[int, int]:
    if isinstance(value, int) and not isinstance(value, bool):
        return value, value
    if isinstance(value, (list, tuple)) and len(value) == 2:
        return tuple(value)
    raise ParamError(flag, f"expected N or WxH with 1 ≤ N ≤ 65536, got {value!r}")


def parse_tile(text) -> int | None:
    if text is None:
        return None
    if not re.fullmatch(r"\d+", str(text)) or not 16 <= int(text) <= 16384:
        raise ParamError("tile", f"expected an integer 16 … 16384, got {text!r}")
    return int(text)


def command_render(args) -> int:
    from .api import export
    from .image_io import FLOAT_FORMATS, Output

    scene, stored = scene_from_args(args)
    # --params-from restores raw and bit depth too, so the same command reproduces the file
    raw = args.raw or (stored.get("raw", False) and Path(args.out).suffix.lower() in FLOAT_FORMATS)
    output = Output(args.out, raw=raw, bit_depth=args.bit_depth or stored.get("bit_depth", 8))
    output.check_writable()
    tile = parse_tile(args.tile)
    if args.seed is not None and args.seed.strip().lower() == "random":
        print(f"gabor: seed {scene.params.seed}")
    start = time.perf_counter()
    values = export(output, scene, backend=args.backend, gl=args.gl, tile=tile)
    elapsed = time.perf_counter() - start
    height, width = values.shape
    print(f"gabor: wrote {output.path} ({width}×{height} {scene.view}, "
          f"{args.backend}, {elapsed:.2f} s)")
    return 0


def command_preview(args) -> int:
    scene, _ = scene_from_args(args)
    if args.backend != "gl":
        raise ParamError("backend", "the preview window draws with OpenGL: use --backend gl")
    shader = Path(args.shader) if args.shader else None
    if shader and not shader.is_file():
        raise ParamError("shader", f"no such file {args.shader!r}")
    frames = None if args.frames is None else parse_frames(args.frames)
    if args.screenshot and frames is None:
        raise ParamError("screenshot", "needs --frames N: the frame to save")
    from .window import PreviewOptions, run_preview  # imgui only when asked for

    run_preview(PreviewOptions(
        scene=scene, shader=shader, frames=frames,
        screenshot=Path(args.screenshot) if args.screenshot else None,
        trace=Path(args.trace) if args.trace else None, idling=frames is None,
        export_view=scene.view if args.view else "panels"))
    if args.screenshot:
        print(f"gabor: wrote {args.screenshot}")
    return 0


def parse_frames(text) -> int:
    if not re.fullmatch(r"\s*\d+\s*", str(text)) or int(text) < 1:
        raise ParamError("frames", f"expected an integer ≥ 1, got {text!r}")
    return int(text)


def command_info(args) -> int:
    from .glcontext import create_context, describe

    print(f"gabor {__version__}")
    for name in ("egl", "osmesa"):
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
    from .bench import run_bench, run_window_bench

    if args.window:
        return run_window_bench(json_output=args.json)
    return run_bench(json_output=args.json, gl=args.gl)


COMMANDS = {"render": command_render, "info": command_info, "bench": command_bench,
            "preview": command_preview}


def main(argv: list[str] | None = None) -> int:
    argv = join_negative_values(list(sys.argv[1:] if argv is None else argv))
    from .glcontext import GLUnavailable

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
    except Exception as error:  # the face turns anything else into one line
        if os.environ.get("GABOR_DEBUG"):
            raise
        print(f"gabor: error: {type(error).__name__}: {error}", file=sys.stderr)
        return EXIT_OTHER


if __name__ == "__main__":
    sys.exit(main())
