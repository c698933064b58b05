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


def design_text(scene: Scene, source: str = "") -> str:
    """The params file of a layered spectrum-table design (layers without seeds: ``--seed``
    re-seeds them all, docs/spec.md §5)."""
    lines = [f"# gabor fit{' of ' + source if source else ''}: {len(scene.layers)} layers of "
             "spectrum-table noise (docs/spec.md §7); zoom 1 = exemplar pixels",
             f'size = "{scene.width}x{scene.height}"']
    if scene.display:
        pairs = ", ".join(f"{k} = {_number(v)}" for k, v in zip(DISPLAY_KEYS, scene.display))
        lines.append(f"display = {{ {pairs} }}")
    if not isinstance(scene.colormap, str):
        lines.append("colormap = [")
        lines += [f"  {{ value = {_number(v)}, color = [{', '.join(map(_number, c))}] }},"
                  for v, c in scene.colormap]
        lines.append("]")
    for layer in scene.layers:
        values = {**layer.params.to_dict(), "weight": layer.weight}
        lines += ["", "[[layer]]"]
        lines += [f"{key} = {_value(values[key])}" for key in LAYER_KEYS]
        lines.append("atoms = [  # [Fx, Fy, weight]: cycles/px (y up), relative weight")
        lines += [f"  [{', '.join(map(_number, atom))}]," for atom in layer.params.atoms]
        lines.append("]")
    return "\n".join(lines) + "\n"


def write_design(path, scene: Scene, source: str = ""):
    """Write the design atomically to a ``.toml`` file (ParamError --out otherwise)."""
    if Path(path).suffix.lower() != ".toml":
        raise ParamError("out", f"expected a .toml file, got {quoted(str(path))}")
    write_text(path, design_text(scene, source))


def _value(value) -> str:
    return f'"{value}"' if isinstance(value, str) else _number(value)


def _number(value) -> str:
    return repr(float(value))
