"""Writing a fitted design (docs/spec.md §7) as a params file that ``gabor render --params``
reads back: scene keys, the display key, a colour map, and one ``[[layer]]`` table per
bandwidth with its atoms. TOML by hand (floats as Python's shortest round-trip repr).
Never imports viewer.gl.
"""

from __future__ import annotations

from pathlib import Path

from ..core.model.checks import ParamError, quoted
from ..core.model.scene import DISPLAY_KEYS, Scene
from .atomic import write_text

LAYER_KEYS = ("mode", "a", "K", "impulses", "weight")
MODE_KEYS = {"anisotropic": ("F0", "omega0"), "isotropic": ("F0",),
             "band-limited": ("F0_min", "F0_max", "omega_min", "omega_max")}


def design_text(scene: Scene, source: str = "") -> str:
    """The params file of a layered design: spectrum-table layers, or the one noise that
    explains the exemplar (layers without seeds: ``--seed`` re-seeds them all, docs/spec.md §5)."""
    parts = [scene.layers, *(scene.colour.layers if scene.colour else ())]
    modes = sorted({layer.params.mode for part in parts for layer in part})
    what = " + ".join(layers_phrase(len(part)) for part in parts)
    what = f"a colour design of 3 channels, {what}," if scene.colour else what
    lines = [f"# gabor fit{' of ' + source if source else ''}: {what} "
             f"of {' and '.join(modes)} noise (docs/spec.md §7); zoom 1 = exemplar pixels",
             f'size = "{scene.width}x{scene.height}"']
    if scene.display:
        pairs = ", ".join(f"{k} = {_number(v)}" for k, v in zip(DISPLAY_KEYS, scene.display))
        lines.append(f"display = {{ {pairs} }}")
    if not isinstance(scene.colormap, str):
        lines.append("colormap = [")
        lines += [f"  {{ value = {_number(v)}, color = [{', '.join(map(_number, c))}] }},"
                  for v, c in scene.colormap]
        lines.append("]")
    channels = [(0, layer) for layer in scene.layers]
    if scene.colour is not None:  # channel k's layers say their channel (docs/spec.md §7)
        colour = scene.colour.to_dict(layers=False)
        lines += ["", "[colour]  # RGB = mean + Σ_k Q_k(N_k/σ_k) · basis[k] (decorrelated channels)",
                  f"mean = {_numbers(colour['mean'])}",
                  "basis = [" + ", ".join(map(_numbers, colour["basis"])) + "]",
                  "quantiles = ["] + [f"  {_numbers(row)}," for row in colour["quantiles"]] + ["]"]
        channels += [(k + 1, layer) for k, part in enumerate(scene.colour.layers)
                     for layer in part]
    for channel, layer in channels:
        values = {**layer.params.to_dict(), "weight": layer.weight}
        lines += ["", "[[layer]]"] + ([f"channel = {channel}"] if scene.colour else [])
        keys = LAYER_KEYS + MODE_KEYS.get(layer.params.mode, ())
        lines += [f"{key} = {_value(values[key])}" for key in keys]
        if layer.params.spectrum_table:
            lines.append("atoms = [  # [Fx, Fy, weight]: cycles/px (y up), relative weight")
            lines += [f"  [{', '.join(map(_number, atom))}]," for atom in layer.params.atoms]
            lines.append("]")
    return "\n".join(lines) + "\n"


def layers_phrase(count: int) -> str:
    """"1 layer", "3 layers"."""
    return f"{count} layer{'' if count == 1 else 's'}"


def write_design(path, scene: Scene, source: str = ""):
    """Write the design atomically to a ``.toml`` file (ParamError --out otherwise)."""
    if Path(path).suffix.lower() != ".toml":
        raise ParamError("out", f"expected a .toml file, got {quoted(str(path))}")
    write_text(path, design_text(scene, source))


def _numbers(values) -> str:
    return "[" + ", ".join(map(_number, values)) + "]"


def _value(value) -> str:
    return f'"{value}"' if isinstance(value, str) else _number(value)


def _number(value) -> str:
    return repr(float(value))
