"""``gabor snippet --target osl``: shaders/lib/gabor.osl (the OSL port of the l09 2-D noise) as a
complete shader for Cycles, Arnold, RenderMan and other OSL renderers (docs/spec.md §5,
docs/snippet.md).

The shader ``gabor_noise``: its input ``Coordinate`` (a point whose x, y are px of the noise,
default P), the parameters as shader parameters with the flags' values as defaults (the mode,
signal and profile as their numbers), and the outputs ``Value`` (the display value v of
docs/spec.md §2, or of the ``--signal``: §10) and ``Noise`` (the raw N, or the raw signal).
Pure functions: text, or ParamError for what the port does not cover.
"""

from __future__ import annotations

from .. import __version__
from ..core.model.checks import ParamError
from ..core.model.grid import CellGrid
from ..core.model.params import GaborParams
from ..gl import codes, shaders
from .glsl import comment, literal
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


def generate(params: GaborParams = GaborParams(), grid: CellGrid | None = None,
             signal: tuple = ("value", "sine", 0.5), filtered: bool = False,
             width: float = 0.5, zoom: float = 1.0) -> str:
    """The OSL shader drawing `params` at its Coordinate (band-limited, tileable over `grid`,
    `signal` = (signal, profile, duty) as viewer.engines.glsl.generate); `filtered`: the
    parameter `filtered`'s default, the noise averaged over a Gaussian pixel of `width` px
    (docs/spec.md "Anti-aliasing") from the derivatives of Coordinate; `zoom`: the parameter
    `zoom`'s default, Coordinate units per noise px (--zoom)."""
    if params.mode not in MODES:
        raise ParamError("mode", f"the osl target draws {', '.join(MODES)} noise, "
                                 f"got {params.mode!r}")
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
    declarations = ["    point Coordinate = P,  // x, y: px of the noise · zoom (default P)",
                    f"    float zoom = {literal('float', zoom)},  // Coordinate units per noise "
                    "px (--zoom)"]
    declarations += [f"    {kind} {name} = {value_literal(kind, value)},  // {text}"
                     for name, kind, value, text in rows]
    declarations += ["    output float Value = 0.0,  // the display value in [0, 1]",
                     "    output float Noise = 0.0)  // the raw noise N (or signal)"]
    options = (BAND_LIMITS if params.band_limited else "") + (PERIODIC if grid else "")
    body = BODY.format(options=options, evaluate=EVALUATE_SIGNAL if complex_sum else EVALUATE)
    return "".join([banner(), "\n", library().rstrip("\n"), "\n\n",
                    "// ---- the shader: the noise of `gabor render` at its Coordinate ----\n",
                    "shader gabor_noise(\n", "\n".join(declarations), "\n", body])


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
        prefix = "GABOR_PROFILE_" if value in ("sine", "sawtooth", "square") else "GABOR_SIGNAL_"
        return codes.macro(prefix, value)
    if kind == "int":
        word = int(value) % 2**32
        return str(word - 2**32 if word >= 2**31 else word)
    return literal(kind, value)
