"""Parameter sources and their precedence (docs/spec.md §5): params files (TOML, JSON), the
parameters stored in an image, presets and explicit values, merged into one Scene.

The rules live here, not in the command line: defaults < preset < params file < image
(``--params-from``) < explicit flags; a params file's ``[[layer]]`` tables take the file's
top-level keys as their base and the explicit flags over both; a layer without a seed, and
every layer when a seed is given explicitly, gets ``seed + index · LAYER_SEED_STEP``.
Never imports viewer.gl.
"""

from __future__ import annotations

import dataclasses
import json
import re
import secrets
import tomllib
from pathlib import Path

from ..core.checks import ParamError
from ..core.params import SEED_MAX, GaborParams, Layer
from ..core.presets import preset as named_preset
from ..core.scene import LAYERS_MAX, Scene

PARAM_FLAGS = ("K", "a", "F0", "omega0", "impulses", "mode", "seed",
               "F0_min", "F0_max", "omega_min", "omega_max")
NOISE_KEYS = (*PARAM_FLAGS, "atoms")  # a file's noise keys: the flags' and the spectrum table
SCENE_KEYS = ("size", "center", "zoom", "view", "fmax", "spectrum_window", "spectrum_scale",
              "tileable", "colormap")
FLOAT_PARAMS = ("K", "a", "F0", "omega0", "impulses", "F0_min", "F0_max", "omega_min",
                "omega_max")
DESIGN_KEYS = ("display",)  # params-file scene keys that have no flag (a fitted design's)
LAYER_KEY = "layer"  # a params file's [[layer]] tables: the noises of a layered design
LAYER_SEED_STEP = 0x9E3779B9  # default layer seeds: seed + index · step (mod 2**32), far apart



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
        text = file.read_text(encoding="utf-8")
    except OSError as error:
        raise ParamError("params", f"cannot read {path!r}: {error.strerror}") from None
    except UnicodeDecodeError:
        raise ParamError("params", f"{path!r} is not UTF-8 text") from None
    try:
        values = tomllib.loads(text) if suffix == ".toml" else json.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as error:
        raise ParamError("params", f"cannot parse {path!r}: {error}") from None
    if not isinstance(values, dict):
        raise ParamError("params", f"{path!r} must hold a table of parameters")
    unknown = (set(values) - set(NOISE_KEYS) - set(SCENE_KEYS) - set(DESIGN_KEYS)
               - {"preset", LAYER_KEY})
    if unknown:
        raise ParamError("params", f"unknown key {sorted(unknown)[0]!r} in {path!r}")
    if LAYER_KEY in values:
        check_layer_tables(values[LAYER_KEY], path)
    return values


def check_layer_tables(tables, path: str):
    """ParamError unless `tables` is a list of 1 … LAYERS_MAX tables of parameter keys."""
    if not isinstance(tables, list) or not 1 <= len(tables) <= LAYERS_MAX:
        raise ParamError("params", f"{LAYER_KEY!r} in {path!r} must be 1 … {LAYERS_MAX} "
                                   f"[[{LAYER_KEY}]] tables")
    for index, table in enumerate(tables, start=1):
        if not isinstance(table, dict):
            raise ParamError("params", f"layer {index} in {path!r} must be a table")
        unknown = set(table) - set(NOISE_KEYS) - {"weight"}
        if unknown:
            raise ParamError("params", f"unknown key {sorted(unknown)[0]!r} in layer {index} "
                                       f"of {path!r}")


def scene_layer(scene: Scene) -> dict:
    """A scene as one flat layer of settings (the keys of a params file)."""
    values = {**dataclasses.asdict(scene.params), "size": scene.size,
              **{key: getattr(scene, key) for key in (*SCENE_KEYS, *DESIGN_KEYS) if key != "size"}}
    if scene.layers:
        values[LAYER_KEY] = [layer.to_dict() for layer in scene.layers]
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
        params[key] = _float(key, params[key])
    noise_layers = _noise_layers(tables, base, layers[-1], params["seed"]) if tables else ()
    size = parse_size(frame["size"]) if isinstance(frame["size"], str) else _pair("size", frame["size"])
    scene = Scene(params=GaborParams(**params), width=size[0], height=size[1],
                  center=parse_center(frame["center"]), zoom=_float("zoom", frame["zoom"]),
                  view=frame["view"], fmax=_float("fmax", frame["fmax"]),
                  spectrum_window=frame["spectrum_window"], spectrum_scale=frame["spectrum_scale"],
                  layers=noise_layers, tileable=frame["tileable"], colormap=frame["colormap"],
                  display=frame["display"])
    return scene, stored


def _noise_layers(tables: list[dict], base: dict, flags: dict, seed: int) -> tuple[Layer, ...]:
    """The layers of a layered design: each table's keys over the top-level parameters
    `base`, the explicit `flags` over both. A layer without a seed, and every layer when
    --seed is given, gets ``(seed + index · LAYER_SEED_STEP) mod 2**32``: independent noises."""
    out = []
    for index, table in enumerate(tables):
        values = {**base, **table, **{k: v for k, v in flags.items() if k in PARAM_FLAGS}}
        if "seed" in flags or "seed" not in table:
            values["seed"] = layer_seed(seed, index)
        weight = values.pop("weight", 1.0)
        try:
            floats = {key: _float(key, values[key]) for key in FLOAT_PARAMS}
            out.append(Layer(GaborParams(**{**values, **floats}), weight=weight))
        except ParamError as error:
            raise ParamError(error.flag, f"{error.detail} (layer {index + 1})") from None
    return tuple(out)


def layer_seed(seed: int, index: int) -> int:
    """The seed of layer `index` of a design seeded `seed`: far apart, mod 2**32."""
    return (seed + index * LAYER_SEED_STEP) % (SEED_MAX + 1)


def reseeded(scene: Scene, seed: int) -> Scene:
    """`scene` with every layer seeded ``seed + index · LAYER_SEED_STEP``, as ``--seed`` does."""
    if not scene.layers:
        return dataclasses.replace(scene, params=dataclasses.replace(scene.params, seed=seed))
    layers = tuple(Layer(dataclasses.replace(layer.params, seed=layer_seed(seed, i)),
                         layer.weight) for i, layer in enumerate(scene.layers))
    return dataclasses.replace(scene, layers=layers)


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
