"""``gabor snippet --target osl``: shaders/lib/gabor.osl (the OSL port of the l09 2-D noise),
gabor3.osl (its solid noise, ``--dim 3``) and blender_gabor.osl (Blender's node,
``--generator blender``) as a complete shader for Cycles, Arnold, RenderMan and other OSL
renderers (docs/spec.md §5, docs/snippet.md).

The shader ``gabor_noise``: its input ``Coordinate`` (a point in px of the noise times
``zoom``, default P; the node's Vector for Blender's node; 3-D: plus ``Offset`` (0, 0, z)
after the zoom), the parameters as
shader parameters with the flags' values as defaults (the mode, signal and profile as their
numbers), and the outputs ``Value`` (the display value v of docs/spec.md §2, or of the
``--signal``: §10) and ``Noise`` (the raw N, or the raw signal); the node's: ``Value``,
``Phase``, ``Intensity``. Pure functions: text, or ParamError for what the port does not cover.
"""

from __future__ import annotations

from .. import __version__
from ..core.blender.node import BlenderParams
from ..core.model.checks import ParamError
from ..core.model.grid import CellGrid
from ..core.model.params import GaborParams
from ..core.model.settings import PROFILES
from ..core.solid.params import Solid
from ..gl import codes, shaders
from .glsl import as_rendered, comment, literal
from .wgsl import MODES

# name in the shader, OSL type, GaborParams attribute (or CellGrid field and axis), help
PARAMETERS = (
    ("K", "float", "K", "envelope magnitude"),
    ("a", "float", "a", "envelope width, 1/px"),
    ("F0", "float", "F0", "carrier frequency, cycles/px"),
    ("omega0", "float", "omega0", "carrier orientation, rad"),
    ("impulses", "float", "impulses", "mean impulses per cell"),
    ("mode", "int", "mode", "0 anisotropic, 1 isotropic, 2 band-limited"),
    ("seed", "int", "seed", "global seed offset (a 32-bit word)"),
)
BAND_PARAMETERS = (
    ("F0min", "float", "F0_min", "band-limited: lowest frequency, cycles/px"),
    ("F0max", "float", "F0_max", "band-limited: highest frequency, cycles/px"),
    ("omegaMin", "float", "omega_min", "band-limited: lowest orientation, rad"),
    ("omegaMax", "float", "omega_max", "band-limited: highest orientation, rad"),
)
PERIODIC_PARAMETERS = (
    ("periodX", "int", ("period", 0), "tileable: cells per period in x"),
    ("periodY", "int", ("period", 1), "tileable: cells per period in y"),
    ("cellX", "float", ("size", 0), "tileable: cell width, px"),
    ("cellY", "float", ("size", 1), "tileable: cell height, px"),
)

BODY = """\
{{
    GaborParams g;
    gaborParams(K, a, F0, omega0, impulses, mode, seed, g);
{options}    // the point in cell units, split into its integer cell and the rest
    point noisePx = Coordinate / zoom;  // px of the noise
    float cx = noisePx[0] / g.cell[0], cy = noisePx[1] / g.cell[1];
    int ci = (int)floor(cx), cj = (int)floor(cy);
    vector q = vector(cx - floor(cx), cy - floor(cy), 0.0);
{evaluate}
}}
"""
SUM = """\
    // filtered: the pixel's footprint from the derivatives of the point (noise px per pixel)
    vector S = filtered ? gaborFootprintSum(q, ci, cj, gaborFootprint(Dx(noisePx),
                                            Dy(noisePx), filterWidth), g, {imag})
                        : gaborNoiseSum(q, ci, cj, g, {imag});  // (Re, Im, 0): §10
"""
EVALUATE = SUM.format(imag=0) + """\
    Noise = S[0];
    Value = clamp(0.5 + 0.5 * Noise / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);"""
EVALUATE_SIGNAL = SUM.format(imag=1) + """\
    Noise = gaborSignal(S, signal, profile, duty);
    Value = gaborSignalDisplay(S, signal, profile, duty, g);"""
BAND_LIMITS = "    gaborBandLimits(g, F0min, F0max, omegaMin, omegaMax);\n"
PERIODIC = "    gaborPeriodic(g, periodX, periodY, cellX, cellY);\n"


def library() -> str:
    """shaders/lib/gabor.osl as shipped with this program."""
    with open(shaders.shader_file("gabor.osl")) as file:
        return file.read()


def check_mode(params: GaborParams, target: str = "osl") -> None:
    """ParamError for a mode the `target`'s port cannot draw (every one but the spectrum
    table's)."""
    if params.mode not in MODES:
        raise ParamError("mode", f"the {target} target draws {', '.join(MODES)} noise, "
                                 f"got {params.mode!r}")


def generate(params: GaborParams = GaborParams(), grid: CellGrid | None = None,
             signal: tuple = ("value", "sine", 0.5), filtered: bool = False,
             width: float = 0.5, zoom: float = 1.0) -> str:
    """The OSL shader drawing `params` at its Coordinate (band-limited, tileable over `grid`,
    `signal` = (signal, profile, duty) as viewer.engines.glsl.generate); `filtered`: the
    parameter `filtered`'s default, the noise averaged over a Gaussian pixel of `width` px
    (docs/spec.md "Anti-aliasing") from the derivatives of Coordinate; `zoom`: the parameter
    `zoom`'s default, Coordinate units per noise px (--zoom)."""
    check_mode(params)
    complex_sum = signal[0] != "value"
    rows = [(name, kind, getattr(params, key), text) for name, kind, key, text in PARAMETERS]
    if params.band_limited:
        rows += [(name, kind, getattr(params, key), text)
                 for name, kind, key, text in BAND_PARAMETERS]
    if grid:
        rows += [(name, kind, getattr(grid, field)[axis], text)
                 for name, kind, (field, axis), text in PERIODIC_PARAMETERS]
    if complex_sum:
        rows += [("signal", "int", signal[0], "docs/spec.md §10: 1 imag, 2 phase, "
                                              "3 intensity, 4 phasor"),
                 ("profile", "int", signal[1], "phasor: 0 sine, 1 sawtooth, 2 square"),
                 ("duty", "float", signal[2], "phasor's square profile: its duty")]
    rows += [("filtered", "int", int(filtered), "1: averaged over the pixel's footprint, "
                                                 "Dx/Dy of Coordinate"),
             ("filterWidth", "float", width, "the pixel filter's standard deviation, px")]
    options = (BAND_LIMITS if params.band_limited else "") + (PERIODIC if grid else "")
    body = BODY.format(options=options, evaluate=EVALUATE_SIGNAL if complex_sum else EVALUATE)
    return shader(library(), banner(), rows, body, zoom=zoom)


def shader(source: str, head: str, rows: list, body: str, offset=None, zoom=None,
           outputs=(("Value", "the display value in [0, 1]"),
                    ("Noise", "the raw noise N (or signal)"))) -> str:
    """The file: `head`, the library `source` and the shader gabor_noise whose parameters are
    `rows` ((name, OSL type, value, help)) after Coordinate (and zoom where `zoom`, Coordinate
    units per noise px; and Offset where `offset`, a 3-D point px added to it), its float
    `outputs` and its `body`."""
    if zoom is None:
        declarations = ["    point Coordinate = P,  // the noise's coordinate, px (default P)"]
    else:
        declarations = ["    point Coordinate = P,  // x, y: px of the noise · zoom (default P)",
                        f"    float zoom = {literal('float', zoom)},  // Coordinate units per "
                        "noise px (--zoom)"]
    if offset is not None:
        declarations.append(f"    vector Offset = {vector_literal(offset)},  // added to "
                            "Coordinate, px (the slice z = Offset[2] on a z = 0 plane)")
    declarations += [f"    {kind} {name} = {value_literal(kind, value)},  // {text}"
                     for name, kind, value, text in rows]
    declarations += [f"    output float {name} = 0.0{',' if i < len(outputs) - 1 else ')'}"
                     f"  // {text}" for i, (name, text) in enumerate(outputs)]
    return "".join([head, "\n", source.rstrip("\n"), "\n\n",
                    "// ---- the shader: the noise of `gabor render` at its Coordinate ----\n",
                    "shader gabor_noise(\n", "\n".join(declarations), "\n", body])


SOLID_PARAMETERS = (
    ("direction", "vector", "unit", "anisotropic: the kernels' direction (normalised here)"),
)
SOLID_BAND_PARAMETERS = BAND_PARAMETERS[:2] + (
    ("azimuthMin", "float", "omega_min", "band-limited: lowest azimuth, rad"),
    ("azimuthMax", "float", "omega_max", "band-limited: highest azimuth, rad"),
    ("elevationMin", "float", "elevation_min", "band-limited: lowest elevation, rad"),
    ("elevationMax", "float", "elevation_max", "band-limited: highest elevation, rad"),
)
BODY3 = """\
{{
    Gabor3Params g;
    gabor3Params(K, a, F0, normalize(direction), impulses, mode, seed, g);
{options}    // the point in cell units, split into its integer cell and the rest
    point p = Coordinate / zoom + Offset;  // px of the noise
    vector q = vector(p[0], p[1], p[2]) / g.radius;
    vector cell = floor(q);
    Noise = gaborNoise3(q - cell, (int)cell[0], (int)cell[1], (int)cell[2], g);
    Value = clamp(0.5 + 0.5 * Noise / (3.0 * sqrt(gabor3Variance(g))), 0.0, 1.0);
}}
"""
BAND_LIMITS3 = ("    gabor3BandLimits(g, F0min, F0max, azimuthMin, azimuthMax, elevationMin, "
                "elevationMax);\n")


def generate3(solid: Solid, z: float = 0.0, zoom: float = 1.0) -> str:
    """The OSL shader drawing the solid noise of `solid` at Coordinate / zoom + Offset (px),
    Offset (0, 0, `z`): on a plane z = 0 whose coordinates are output px,
    `gabor render --dim 3 --z z --zoom zoom`."""
    params = solid.params
    check_mode(params)
    rows = [(name, kind, getattr(params, key), text) for name, kind, key, text in PARAMETERS
            if name != "omega0"]
    rows += [(name, kind, getattr(solid, key), text) for name, kind, key, text in SOLID_PARAMETERS]
    if params.band_limited:
        rows += [(name, kind, getattr(solid, key) if key.startswith("elevation")
                  else as_rendered(params, key), text)
                 for name, kind, key, text in SOLID_BAND_PARAMETERS]
    body = BODY3.format(options=BAND_LIMITS3 if params.band_limited else "")
    head = comment([
        "Solid Gabor noise for the Open Shading Language: the shader gabor_noise.",
        f"Generated by `gabor snippet --target osl --dim 3` (gabor-viewer {__version__}) from "
        "shaders/lib/gabor3.osl;",
        "Value = clamp(0.5 + 0.5 N / (3 sigma), 0, 1) at Coordinate / zoom + Offset (px), "
        "docs/spec.md §12.",
        "Usage, parameters and precision notes: docs/snippet.md."])
    return shader(shaders.inline("gabor3.osl"), head, rows, body, offset=(0.0, 0.0, z), zoom=zoom,
                  outputs=(("Value", "the display value in [0, 1]"),
                           ("Noise", "the raw noise N")))


NODE_OUTPUTS = (("Value", "0.5 + 0.5 Im S / (6 sigma)"), ("Phase", "(arg S + pi) / 2 pi"),
                ("Intensity", "|S| / (6 sigma)"))
NODE_BODY = """\
{{
    vector node = {call};
    Value = node[0];
    Phase = node[1];
    Intensity = node[2];
}}
"""


def generate_blender(node: BlenderParams = BlenderParams()) -> str:
    """The OSL shader of Blender's Gabor Texture node (`node`'s inputs as its parameters' defaults)
    at Coordinate, the node's Vector (3-D: plus Offset (0, 0, node.z)): the outputs Value,
    Phase and Intensity of `gabor render --generator blender`."""
    rows = [("Scale", "float", node.scale, "the node's Scale"),
            ("Frequency", "float", node.frequency, "the node's Frequency"),
            ("Anisotropy", "float", node.anisotropy, "the node's Anisotropy, 0 ... 1")]
    if node.dim == 3:
        rows.append(("Direction", "vector", node.direction, "the node's Orientation 3D "
                                                            "(normalised here)"))
        call = "blenderGabor3(Coordinate + Offset, Scale, Frequency, Anisotropy, Direction)"
    else:
        rows.append(("Orientation", "float", node.orientation, "the node's Orientation 2D, rad"))
        call = "blenderGabor2(Coordinate, Scale, Frequency, Anisotropy, Orientation)"
    head = comment([
        f"Blender's Gabor Texture node ({node.dim}-D) for the Open Shading Language: the shader "
        "gabor_noise.",
        f"Generated by `gabor snippet --target osl --generator blender` (gabor-viewer "
        f"{__version__}) from shaders/lib/blender_gabor.osl;",
        "Coordinate is the node's Vector; the outputs are the node's. docs/spec.md §11, "
        "docs/snippet.md."])
    with open(shaders.shader_file("blender_gabor.osl")) as file:
        source = file.read()
    return shader(source, head, rows, NODE_BODY.format(call=call),
                  offset=(0.0, 0.0, node.z) if node.dim == 3 else None, outputs=NODE_OUTPUTS)


def vector_literal(value) -> str:
    return "vector(" + ", ".join(literal("float", c) for c in value) + ")"


def banner() -> str:
    return comment([
        "Gabor noise for the Open Shading Language: the shader gabor_noise.",
        f"Generated by `gabor snippet --target osl` (gabor-viewer {__version__}) from "
        "shaders/lib/gabor.osl;",
        "Value = clamp(0.5 + 0.5 N / (3 sigma), 0, 1) at Coordinate (px), or the --signal of "
        "docs/spec.md §10.",
        "Usage, parameters and precision notes: docs/snippet.md."])


def value_literal(kind: str, value) -> str:
    """`value` as an OSL literal: a mode, signal or profile by its number; the seed as the
    signed int of its 32-bit word."""
    if kind == "int" and isinstance(value, str):
        if value in MODES:
            return str(MODES.index(value))
        prefix = "GABOR_PROFILE_" if value in PROFILES else "GABOR_SIGNAL_"
        return codes.macro(prefix, value)
    if kind == "vector":
        return vector_literal(value)
    if kind == "int":
        return signed_word(value)
    return literal(kind, value)


def signed_word(value) -> str:
    """An integer's 32-bit word as the signed int literal that holds it (a seed)."""
    word = int(value) % 2**32
    return str(word - 2**32 if word >= 2**31 else word)
