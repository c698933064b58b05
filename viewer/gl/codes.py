"""The enum codes GLSL and Python share, read from the GLSL that defines them: one source.

The shaders name each code with a ``#define`` (``GABOR_ISOTROPIC 1`` in gabor_params.glsl,
``VIEW_PLANE 6`` in render.frag, …); Python reads the numbers from there, so a code is
written once. Names map as ``band-limited`` ↔ ``BAND_LIMITED`` after the prefix. No OpenGL
here: plain text, read once per process.
"""

from __future__ import annotations

import functools
import re

from .shaderdir import shader_file

DEFINE = re.compile(r"^\s*#\s*define\s+(\w+)\s+(-?\d+)u?\b", re.MULTILINE)


@functools.cache
def defines(name: str) -> dict[str, int]:
    """Every ``#define NAME INTEGER`` of shader file `name` (its own text, not its includes):
    NAME → the integer."""
    with open(shader_file(name)) as file:
        return {macro: int(value) for macro, value in DEFINE.findall(file.read())}


def macro(prefix: str, name: str) -> str:
    """The GLSL name of code `name`: ``prefix`` + `name` upper-cased, '-' as '_'."""
    return prefix + name.upper().replace("-", "_")


def codes(file: str, prefix: str, names) -> dict[str, int]:
    """{name: code} for each of `names` from the ``#define`` macro(prefix, name) of shader
    file `file`; KeyError naming the file where one is missing."""
    found = defines(file)
    missing = [macro(prefix, n) for n in names if macro(prefix, n) not in found]
    if missing:
        raise KeyError(f"{file}: no #define {', '.join(missing)}")
    return {n: found[macro(prefix, n)] for n in names}


@functools.cache
def mode_codes() -> dict[str, int]:
    """The noise modes' codes (GaborParams.mode, uniform u_mode): gabor_params.glsl's."""
    from ..core.model.params import MODES

    return codes("gabor_params.glsl", "GABOR_", MODES)


@functools.cache
def surface_codes() -> dict[str, int]:
    """The mesh views' noise kinds (uniform u_surfaceKind): gabor_surface.glsl's."""
    from ..core.model.views import SURFACE_NOISES

    return codes("gabor_surface.glsl", "GABOR_", SURFACE_NOISES)


VIEWS = ("noise", "kernel", "kernel-spectrum", "noise-spectrum", "noise-quads",
         "noise-filtered", "plane", "table", "noise-filtered-quads")  # RENDER_VIEW's layouts


@functools.cache
def view_codes() -> dict[str, int]:
    """RENDER_VIEW's codes: render.frag's VIEW_ defines, one per layout the renderer draws."""
    return codes("render.frag", "VIEW_", VIEWS)
