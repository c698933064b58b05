"""Parameter sources and their precedence (docs/spec.md §5): params files (TOML, JSON), the
parameters stored in an image, presets and explicit values, merged into one Scene.

A params file's keys are the flags' names without the dashes, spelt either way (``F0-min`` or
``F0_min``); an unknown key names the closest known one.

The rules live here, not in the command line: defaults < preset < params file < image
(``--params-from``) < explicit flags; a params file's ``[[layer]]`` tables take the file's
top-level keys as their base and the explicit flags over both; a layer without a seed, and
every layer when a seed is given explicitly, gets ``seed + index · LAYER_SEED_STEP``.
Never imports viewer.gl.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import os
import re
import stat

from ..core.blender.node import NOT_APPLICABLE, BlenderParams
from ..core.model.checks import ParamError, digits, integer, parse_json, quoted
from ..core.model.params import (LAYER_SEED_STEP, SEED_MAX, GaborParams, Layer,  # noqa: F401
                                 layer_seed, seeded)
from ..core.model.records import CHANNELS, Colour
from ..core.model.presets import preset as named_preset
from ..core.model.scene import LAYERS_MAX, Scene
from ..core.model.settings import BY_KEY, keys

# the keys of a params file: the settings table's (viewer.core.model.settings) and these
PARAM_FLAGS = keys("noise", "band")  # one noise's parameters
NOISE_KEYS = (*PARAM_FLAGS, "atoms")  # a file's noise keys: the flags' and the spectrum table
SCENE_KEYS = keys("frame", "filter", "camera", "spectrum", "signal", "mesh", "solid")
BLENDER_KEYS = keys("generator")
NUMBER_KEYS = frozenset(key for key in keys() if BY_KEY[key].kind == "number")
FLOAT_PARAMS = tuple(key for key in PARAM_FLAGS if key in NUMBER_KEYS)
DESIGN_KEYS = ("display", "colour")  # params-file scene keys that have no flag (a fitted design's)
CHANNEL_KEY = "channel"  # a colour design's layer: its channel, 0 … 2 (default 0)
LAYER_KEY = "layer"  # a params file's [[layer]] tables: the noises of a layered design
PARAMS_FILE_MAX = 1 << 20  # bytes of a params file read at most (/dev/zero must not fill memory)



def parse_size(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"\s*(\d{1,12})\s*(?:[x×]\s*(\d{1,12})\s*)?", str(text))
    if not match:
        raise ParamError("size", f"expected N or WxH with 1 ≤ N ≤ 65536, got {quoted(text)}")
    width = int(match.group(1))
    return width, int(match.group(2) or width)


def parse_center(text) -> tuple[float, float]:
    if not isinstance(text, (str, bytes)) and hasattr(text, "__len__"):  # a pair, an array
        parts = list(text)
    else:
        parts = str(text).split(",")
    if len(parts) != 2:
        raise ParamError("center", f"expected X,Y (two finite numbers), got {quoted(text)}")
    values = []
    for part in parts:
        try:
            values.append(float(part))
        except (TypeError, ValueError, OverflowError):
            raise ParamError("center", f"expected X,Y (two finite numbers), "
                                       f"got {quoted(text)}") from None
    return tuple(values)


def parse_seed(text) -> int:
    if str(text).strip().lower() == "random":
        import secrets  # the stdlib heavyweights load where used (docs/spec.md §14)

        return secrets.randbelow(SEED_MAX + 1)
    return digits("seed", text, f"an integer 0 … {SEED_MAX} or 'random'")


def load_params_file(path) -> dict:
    """A flat dict of parameters and settings from a TOML or JSON file (str or os.PathLike)."""
    path = os.fspath(path)
    suffix = os.path.splitext(path)[1].lower()
    name = quoted(path)
    if suffix not in (".toml", ".json") and not _is_pipe(path):
        raise ParamError("params", f"expected a .toml or .json file, got {name}")
    text = _read_params_text(path, name)
    try:
        values = _parse_toml(text) if suffix == ".toml" or (
            suffix != ".json" and not text.lstrip().startswith("{")) else parse_json(text)
    except ValueError as error:  # TOMLDecodeError, JSONDecodeError, limits, nesting
        raise ParamError("params", f"cannot parse {name}: {str(error)[:200]}") from None
    if not isinstance(values, dict):
        raise ParamError("params", f"{name} must hold a table of parameters")
    values = normalised_keys(values, f"in {name}")
    check_keys(values, (*NOISE_KEYS, *SCENE_KEYS, *BLENDER_KEYS, *DESIGN_KEYS, "preset",
                        LAYER_KEY),
               f"in {name}")
    if LAYER_KEY in values:
        values[LAYER_KEY] = check_layer_tables(values[LAYER_KEY], path,
                                               CHANNELS if "colour" in values else 1)
    return values


def _is_pipe(file: str) -> bool:
    """A FIFO, a process substitution (``--params <(…)``) or a character device
    (``/dev/stdin`` on a terminal): read whatever its name, up to the size limit."""
    try:
        mode = os.stat(file).st_mode
        return stat.S_ISFIFO(mode) or stat.S_ISCHR(mode)
    except OSError:
        return False


def _read_params_text(file: str, name: str) -> str:
    """At most PARAMS_FILE_MAX bytes of `file` as UTF-8 (ParamError beyond, or unreadable)."""
    try:
        if os.path.isdir(file):
            raise IsADirectoryError(21, "is a folder")
        with open(file, "rb") as stream:
            data = stream.read(PARAMS_FILE_MAX + 1)
    except OSError as error:
        raise ParamError("params", f"cannot read {name}: {error.strerror}") from None
    if len(data) > PARAMS_FILE_MAX:
        raise ParamError("params", f"{name} is larger than {PARAMS_FILE_MAX} bytes (1 MiB), "
                                   "the most a params file may hold")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise ParamError("params", f"{name} is not UTF-8 text") from None


def _parse_toml(text: str) -> dict:
    """tomllib.loads; an integer beyond Python's digit limit or nesting beyond its recursion
    limit is a ValueError that names the key where it can."""
    import tomllib

    try:
        return tomllib.loads(text)
    except RecursionError:
        raise ValueError("nested too deeply") from None
    except ValueError as error:
        long_number = re.search(r"([\w-]+)\s*=\s*[-+]?[\d_]{4000}", text)
        if long_number and not isinstance(error, tomllib.TOMLDecodeError):
            raise ValueError(f"{long_number.group(1)!r}: an integer of too many digits") from None
        raise


def normalised_keys(table: dict, where: str) -> dict:
    """`table` with every key spelt as the attributes are: a flag's spelling (``F0-min``,
    ``spectrum-window``) and the attribute's (``F0_min``) are the same key; both at once is
    a ParamError."""
    out = {}
    for key, value in table.items():
        name = key.replace("-", "_") if isinstance(key, str) else key
        if name in out:
            raise ParamError("params", f"key {quoted(name)} given twice {where} (as {quoted(key)} too)")
        out[name] = value
    return out


def check_keys(table: dict, known, where: str):
    """ParamError for the first unknown key of `table`, suggesting the closest known one."""
    unknown = sorted(set(table) - set(known), key=str)
    if not unknown:
        return
    key = unknown[0]
    spelled = {k.lower(): k for k in known}
    import difflib  # only for a wrong key

    close = difflib.get_close_matches(str(key).lower(), spelled, n=1, cutoff=0.6)
    hint = f" (did you mean {spelled[close[0]]!r}?)" if close else \
        " (the keys are the flags' names: gabor render --help, docs/settings.md)"
    raise ParamError("params", f"unknown key {quoted(key)} {where}{hint}")


def check_layer_tables(tables, path: str, channels: int = 1) -> list[dict]:
    """The layer tables with normalised keys, or ParamError unless `tables` is a list of
    1 … LAYERS_MAX tables of parameter keys (a colour design: LAYERS_MAX per channel)."""
    most = LAYERS_MAX * channels
    if not isinstance(tables, list) or not 1 <= len(tables) <= most:
        raise ParamError("params", f"{quoted(LAYER_KEY)} in {quoted(path)} must be 1 … {most} "
                                   f"[[{LAYER_KEY}]] tables")
    out = []
    for index, table in enumerate(tables, start=1):
        if not isinstance(table, dict):
            raise ParamError("params", f"layer {index} in {quoted(path)} must be a table")
        where = f"in layer {index} of {quoted(path)}"
        table = normalised_keys(table, where)
        check_keys(table, (*NOISE_KEYS, "weight", CHANNEL_KEY), where)
        out.append(table)
    return out


def scene_layer(scene: Scene) -> dict:
    """A scene as one flat layer of settings (the keys of a params file)."""
    values = {**dataclasses.asdict(scene.params), "size": scene.size,
              **{key: getattr(scene, key) for key in (*SCENE_KEYS, *DESIGN_KEYS) if key != "size"}}
    if scene.layers:
        values[LAYER_KEY] = [layer.to_dict() for layer in scene.layers]
    if scene.colour is not None:  # every channel's layers, each table saying its channel
        values["colour"] = scene.colour.to_dict(layers=False)
        values[LAYER_KEY] += [{**layer.to_dict(), CHANNEL_KEY: k + 1}
                              for k, part in enumerate(scene.colour.layers) for layer in part]
    values["period"] = scene.period  # pinned by the preview window; not a flag
    values["generator"] = scene.generator
    values.update({f"blender_{key}": getattr(scene.blender, key)
                   for key in ("scale", "frequency", "anisotropy")})
    if scene.generator == "blender":  # --omega0 is the node's orientation
        values["omega0"] = scene.blender.orientation
    return values


def resolve(flags: dict, preset: str | None = None, params_file: str | None = None,
            params_from: str | None = None) -> tuple[Scene, dict]:
    """The scene of a command line: defaults < preset < params file < image < flags.

    `flags` holds the explicit values by key (PARAM_FLAGS, SCENE_KEYS; None = not given).
    Returns the scene and the output settings taken from `params_from` (raw, bit_depth),
    plus ``random_seed`` when the seed was drawn ('random', from a flag or a params file).
    """
    sources = []
    if preset:
        sources.append({"preset": preset})
    if params_file:
        sources.append(load_params_file(params_file))
    stored = {}
    if params_from:
        from .images import read_metadata  # OpenImageIO only when an image is read

        scene, stored = read_metadata(params_from)
        sources.append(scene_layer(scene))
    sources.append({k: v for k, v in flags.items() if v is not None})
    return _merge(sources, stored)


def _merge(layers: list[dict], stored: dict) -> tuple[Scene, dict]:
    frame = scene_layer(Scene())
    params = {key: frame.pop(key) for key in NOISE_KEYS}
    tables, base = None, params
    for index, layer in enumerate(layers):
        if index == len(layers) - 1:  # the explicit flags: over the noise layers too
            base = dict(params)
        if "preset" in layer:
            params = dataclasses.asdict(named_preset(layer["preset"]))
        tables = layer.get(LAYER_KEY, tables)
        for key, value in layer.items():
            if key in frame:
                frame[key] = value
            elif key in params:
                params[key] = value
    if isinstance(params["seed"], str):
        stored = {**stored, "random_seed": params["seed"].strip().lower() == "random"}
        params["seed"] = parse_seed(params["seed"])
    for key in FLOAT_PARAMS:
        params[key] = _float(params[key])
    noise_layers = _noise_layers(tables, base, layers[-1], params["seed"]) if tables else ()
    noise_layers, frame["colour"] = _colour_design(frame["colour"], noise_layers, tables or [])
    node = _blender_node(frame, params, layers[-1])
    size = size_of(frame["size"])
    if frame["generator"] == "blender":  # the node's default frame: Blender's unit square
        given = {key for layer in layers for key in layer}
        frame["zoom"] = frame["zoom"] if "zoom" in given else float(size[1])
        frame["center"] = frame["center"] if "center" in given else (0.5, 0.5)
    settings = {key: _float(value) if key in NUMBER_KEYS else value
                for key, value in frame.items() if key not in ("size", "center")}
    scene = Scene(params=GaborParams(**params), width=size[0], height=size[1],
                  center=parse_center(frame["center"]), layers=noise_layers, blender=node,
                  **settings)
    return scene, stored


def _blender_node(frame: dict, params: dict, flags: dict) -> BlenderParams:
    """The node's inputs from the merged settings (docs/spec.md §11): --blender-* and --omega0
    as its orientation (popped from the l09 parameters, which keep their default). With the
    blender generator, an explicit l09 flag is an error naming it, even at its default value."""
    keys = ("scale", "frequency", "anisotropy")
    inputs = {key: _float(frame.pop(f"blender_{key}")) for key in keys}
    if frame["generator"] != "blender":
        return BlenderParams(**inputs)
    for key, flag in NOT_APPLICABLE.items():
        if flags.get(key) is not None:
            raise ParamError(flag, "does not apply to --generator blender (its inputs: "
                                   "--blender-scale, --blender-frequency, --blender-anisotropy, "
                                   "--omega0)")
    orientation = _float(params["omega0"])
    params["omega0"] = GaborParams().omega0
    return BlenderParams(**inputs, orientation=orientation)


def _noise_layers(tables: list[dict], base: dict, flags: dict, seed: int) -> tuple[Layer, ...]:
    """The layers of a layered design: each table's keys over the top-level parameters
    `base`, the explicit `flags` over both. A layer without a seed, and every layer when
    --seed is given, gets ``(seed + index · LAYER_SEED_STEP) mod 2**32``: independent noises."""
    out = []
    for index, table in enumerate(tables):
        values = {**base, **table, **{k: v for k, v in flags.items() if k in PARAM_FLAGS}}
        values.pop(CHANNEL_KEY, None)
        if "seed" in flags or "seed" not in table:
            values["seed"] = layer_seed(seed, index)
        weight = values.pop("weight", 1.0)
        try:
            floats = {key: _float(values[key]) for key in FLOAT_PARAMS}
            out.append(Layer(GaborParams(**{**values, **floats}), weight=weight))
        except ParamError as error:
            raise ParamError(error.flag, f"{error.detail} (layer {index + 1})") from None
    return tuple(out)


def _colour_design(colour, layers: tuple, tables: list) -> tuple:
    """(channel 0's layers, the Colour) of a [colour] table and the layers, each table's
    ``channel`` picking its channel; (layers, None) without a colour table."""
    channels = [integer(CHANNEL_KEY, table.get(CHANNEL_KEY, 0), 0, CHANNELS - 1)
                for table in tables]
    if colour is None:
        if any(channels):
            raise ParamError(CHANNEL_KEY, "a layer's channel needs the design's [colour] table")
        return layers, None
    parts = [tuple(layer for layer, c in zip(layers, channels) if c == k)
             for k in range(CHANNELS)]
    if not all(1 <= len(part) <= LAYERS_MAX for part in parts):
        raise ParamError(CHANNEL_KEY, f"a colour design needs 1 … {LAYERS_MAX} layers in each "
                                      f"of its channels 0, 1, 2, got {[len(p) for p in parts]}")
    return parts[0], Colour.from_dict({**colour, "layers": parts[1:]})


def reseeded(scene: Scene, seed: int) -> Scene:
    """`scene` with every layer seeded ``seed + index · LAYER_SEED_STEP``, as ``--seed`` does
    (a colour design's channels 1 and 2 counting on after channel 0's layers)."""
    if not scene.layers:
        return dataclasses.replace(scene, params=dataclasses.replace(scene.params, seed=seed))
    colour = scene.colour
    if colour is not None:
        first, parts = len(scene.layers), []
        for part in colour.layers:
            parts.append(seeded(part, seed, first))
            first += len(part)
        colour = dataclasses.replace(colour, layers=tuple(parts))
    return dataclasses.replace(scene, layers=seeded(scene.layers, seed), colour=colour)


def _float(value) -> float:
    """A number's text as a float; anything else is left to the range checks (GaborParams,
    Scene), whose message names the flag and its valid range."""
    if isinstance(value, str):
        try:
            number = float(value)
        except ValueError:
            return value
        return number if math.isfinite(number) else value  # quoted as given
    return value


def size_of(value) -> tuple[int, int]:
    """(W, H) of a size given as 'N' or 'WxH', N, or (W, H); ParamError (--size) otherwise."""
    if isinstance(value, str):
        return parse_size(value)
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return int(value), int(value)
    if isinstance(value, (list, tuple)) and len(value) == 2:
        return tuple(value)
    raise ParamError("size", f"expected N or WxH with 1 ≤ N ≤ 65536, got {quoted(value)}")
