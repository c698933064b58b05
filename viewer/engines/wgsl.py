"""``gabor snippet --target wgsl``: shaders/lib/gabor.wgsl (the WGSL port of the l09 2-D noise;
with ``--dim 3`` followed by gabor3.wgsl, solid noise) as a complete WebGPU module
(docs/spec.md §5, docs/snippet.md).

The module: the banner, the library verbatim, then an example entry point: the parameters as
``override`` constants (WGSL has no preprocessor; a pipeline may set them by name, as Vulkan's
specialization constants), a uniform GaborView (resolution, centre fraction, centre cell, as
the vulkan target's block), a full-screen-triangle vertex stage ``vs_main`` and the fragment
stage ``fs_main`` drawing the noise view of ``gabor render`` (or its slice z) at the scene's
zoom (``override GABOR_ZOOM``) in grey (or the ``--signal`` of docs/spec.md §10). Pure
functions: text, or ParamError for what the port does not cover.
"""

from __future__ import annotations

from .. import __version__
from ..core.model.checks import ParamError
from ..core.model.grid import CellGrid
from ..core.model.params import GaborParams
from ..gl import codes, shaders
from .glsl import comment, literal, parameter_rows

TYPES = {"float": "f32", "int": "i32", "uint": "u32"}  # GLSL's scalar types in WGSL
MODES = ("anisotropic", "isotropic", "band-limited")  # the modes every port draws
TABLE_MODE = "spectrum-table"  # the wgsl module's 4th mode (shaders/lib/gabor_table.wgsl)

# the entry points' common part: the vertex stage, and the fragment stage's pixel (y up)
STAGES = """\
// a triangle covering the viewport
@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {{
    let corner = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4<f32>(2.0 * corner - 1.0, 0.0, 1.0);
}}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {{
    // WebGPU puts the fragment origin at the top left: flip to y up
    let pixel = vec2<f32>(position.x - 0.5 * view.resolution.x,
                          0.5 * view.resolution.y - position.y);  // px from the centre
"""

ENTRY = """\
struct GaborView {{
    resolution: vec2<f32>,  // viewport size, px
    centerFrac: vec2<f32>,  // view centre / radius - centerCell, in [0, 1), split in float64
    centerCell: vec2<i32>,  // view centre: integer cell floor(centre / radius) mod 65536
}}
@group(0) @binding(0) var<uniform> view: GaborView;

""" + STAGES + """\
{params}{options}{evaluate}
    return vec4<f32>(v, v, v, 1.0);
}}
"""
PARAMS = """\
    var g = gaborParams(GABOR_K, GABOR_A, GABOR_F0, GABOR_OMEGA0, GABOR_IMPULSES,
                        GABOR_NOISE_MODE, GABOR_SEED);
"""
# solid noise (--dim 3): the slice z = GABOR_SLICE_Z px, the view centre's cell in layer 0
PARAMS3 = """\
    var g = gabor3Params(GABOR_K, GABOR_A, GABOR_F0,
                         vec3<f32>(GABOR_DIRECTION_X, GABOR_DIRECTION_Y, GABOR_DIRECTION_Z),
                         GABOR_IMPULSES, GABOR_NOISE_MODE, GABOR_SEED);
"""
EVALUATE3 = """\
    let N = gaborNoise3(vec3<f32>(view.centerFrac + pixel / (GABOR_ZOOM * g.radius),
                                  GABOR_SLICE_Z / g.radius), vec3<i32>(view.centerCell, 0), g);
    let v = clamp(0.5 + 0.5 * N / (3.0 * sqrt(gabor3Variance(g))), 0.0, 1.0);"""
BAND_LIMITS3 = ("    g = gabor3BandLimits(g, GABOR_F0_MIN, GABOR_F0_MAX, GABOR_OMEGA_MIN, "
                "GABOR_OMEGA_MAX,\n                         GABOR_ELEVATION_MIN, "
                "GABOR_ELEVATION_MAX);\n")
EVALUATE = """\
    let N = gaborNoise(view.centerFrac + pixel / (GABOR_ZOOM * g.cell), view.centerCell, g);
    let v = clamp(0.5 + 0.5 * N / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);"""
EVALUATE_SIGNAL = """\
    let S = gaborComplex(view.centerFrac + pixel / (GABOR_ZOOM * g.cell), view.centerCell,
                         g);  // (Re, Im)
    let v = gaborSignalDisplay(S, GABOR_SIGNAL, GABOR_PROFILE, GABOR_DUTY, g);"""
# filtered (--filter): the pixel's average over a Gaussian of GABOR_FILTER_S output px, the
# footprint J = I / zoom; shown over the unfiltered sigma, as `gabor render --filter`
FOOTPRINT = """\
    let J = mat2x2<f32>(1.0 / GABOR_ZOOM, 0.0, 0.0, 1.0 / GABOR_ZOOM);  // noise px per px
"""
EVALUATE_FILTERED = FOOTPRINT + """\
    let N = gaborNoiseFiltered(view.centerFrac + pixel / (GABOR_ZOOM * g.cell),
                               view.centerCell, J, GABOR_FILTER_S, g);
    let v = clamp(0.5 + 0.5 * N / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);"""
EVALUATE_SIGNAL_FILTERED = FOOTPRINT + """\
    let S = gaborComplexFiltered(view.centerFrac + pixel / (GABOR_ZOOM * g.cell),
                                 view.centerCell, J, GABOR_FILTER_S, g);  // (Re, Im)
    let v = gaborSignalDisplay(S, GABOR_SIGNAL, GABOR_PROFILE, GABOR_DUTY, g);"""
EVALUATE3_FILTERED = FOOTPRINT + """\
    let S = gaborFootprint(J, GABOR_FILTER_S);  // px^2
    let N = gaborNoise3Footprint(vec3<f32>(view.centerFrac + pixel / (GABOR_ZOOM * g.radius),
                                           GABOR_SLICE_Z / g.radius),
                                 vec3<i32>(view.centerCell, 0), S, g);
    let v = clamp(0.5 + 0.5 * N / (3.0 * sqrt(gabor3Variance(g))), 0.0, 1.0);"""
BAND_LIMITS = ("    g = gaborBandLimits(g, GABOR_F0_MIN, GABOR_F0_MAX, GABOR_OMEGA_MIN, "
               "GABOR_OMEGA_MAX);\n")
PERIODIC = ("    g = gaborPeriodic(g, vec2<i32>(GABOR_PERIOD_X, GABOR_PERIOD_Y), "
            "vec2<f32>(GABOR_CELL_X, GABOR_CELL_Y));\n")


def library(name: str = "gabor.wgsl") -> str:
    """shaders/lib/gabor.wgsl (or `name`) as shipped with this program."""
    with open(shaders.shader_file(name)) as file:
        return file.read()


WINDOW = "const GABOR_KERNEL_WINDOW: i32 = 0;"  # shaders/lib/gabor.wgsl's default: truncated


def windowed(source: str, params: GaborParams) -> str:
    """The library `source` with the kernels' window of `params`: the smooth one sets
    GABOR_KERNEL_WINDOW to 1 (as the GLSL targets' #define)."""
    if not params.smooth:
        return source
    if source.count(WINDOW) != 1:
        raise AssertionError(f"shaders/lib/gabor.wgsl declares {WINDOW!r} once")
    return source.replace(WINDOW, "const GABOR_KERNEL_WINDOW: i32 = 1;  // --kernel-window "
                                  "smooth (docs/spec.md §2)")


def check_mode(params: GaborParams, table: bool = False):
    """ParamError for a mode the module cannot draw: `table`, the spectrum table too."""
    if params.mode not in MODES + ((TABLE_MODE,) if table else ()):
        modes = ", ".join(MODES) + (f" or {TABLE_MODE}" if table else "")
        raise ParamError("mode", f"the wgsl target draws {modes} noise here, "
                                 f"got {params.mode!r}")


TABLE_BLOCK = ("// ---- spectrum table: none (gabor_table.wgsl replaces this block) ----\n",
               "// ---- end of the spectrum table ----\n")


def tabled(source: str, params: GaborParams) -> str:
    """The library `source` with the spectrum table of shaders/lib/gabor_table.wgsl in place
    of its block "spectrum table: none" where `params` are spectrum-table noise (WGSL has no
    preprocessor)."""
    if not params.spectrum_table:
        return source
    start, end = TABLE_BLOCK
    if source.count(start) != 1 or source.count(end) != 1:
        raise AssertionError("shaders/lib/gabor.wgsl has one block 'spectrum table: none'")
    table = library("gabor_table.wgsl")
    table = table[table.index("// ---- spectrum table: gabor_table.wgsl ----"):]
    head, rest = source.split(start)
    return head + table + rest.split(end, 1)[1]


def table_declaration(params: GaborParams) -> str:
    """The entry point's gaborTable: the rows `gabor render` draws (viewer.core.l09.table) as
    a private array; nothing for another mode."""
    if not params.spectrum_table:
        return ""
    from ..core.l09.table import table_rows

    lines = [f"    vec4<f32>({', '.join(literal('float', float(v)) for v in row)}),"
             for row in table_rows(params.atoms)]
    return (f"// the spectrum table: {len(params.atoms)} atoms as rows (Fx, Fy cycles/px, "
            "cumulative probability c;\n// the last atom's c and the padding's 2), as "
            "`gabor render` draws them; a host may declare\n// gaborTable as a uniform or "
            "storage binding instead (shaders/lib/gabor_table.wgsl)\n"
            "var<private> gaborTable: array<vec4<f32>, GABOR_TABLE_SIZE> = "
            "array<vec4<f32>, GABOR_TABLE_SIZE>(\n" + "\n".join(lines) + "\n);\n")


def generate(params: GaborParams = GaborParams(), grid: CellGrid | None = None,
             signal: tuple = ("value", "sine", 0.5), filter_width: float | None = None,
             zoom: float = 1.0) -> str:
    """The WGSL module drawing `params` (band-limited, tileable over `grid`, `signal` =
    (signal, profile, duty) as viewer.engines.glsl.generate) at `zoom` output px per noise px;
    `filter_width`: the noise averaged over a Gaussian pixel of that many output px
    (``--filter``), None unfiltered. Spectrum-table noise: its table in the module
    (tabled)."""
    check_mode(params, table=True)
    complex_sum = signal[0] != "value"
    options = (BAND_LIMITS if params.band_limited else "") + (PERIODIC if grid else "")
    evaluate = ((EVALUATE_SIGNAL_FILTERED if complex_sum else EVALUATE_FILTERED)
                if filter_width is not None else EVALUATE_SIGNAL if complex_sum else EVALUATE)
    entry = ENTRY.format(params=PARAMS, options=options, evaluate=evaluate)
    return "".join([banner(), "\n", tabled(windowed(library(), params), params).rstrip("\n"),
                    "\n\n",
                    f"// ---- example entry point: the noise view of `gabor render` at zoom "
                    f"{zoom:g} ----\n", overrides(params, grid, filter_width, zoom),
                    signal_block(*signal) if complex_sum else "", table_declaration(params),
                    "\n", entry])


def generate3(solid, z: float = 0.0, zoom: float = 1.0,
              filter_width: float | None = None) -> str:
    """The WGSL module drawing the slice z (px) of solid noise `solid`
    (viewer.core.solid.params.Solid) at `zoom`: shaders/lib/gabor.wgsl, gabor3.wgsl and the
    entry point of viewer.engines.solid's GLSL targets; `filter_width` as generate's (the
    slice averaged over an in-plane Gaussian pixel: gaborNoise3Footprint)."""
    from .solid import ELEVATION_PARAMETERS, SOLID_PARAMETERS

    check_mode(solid.params)
    band = solid.params.band_limited
    rows = list(SOLID_PARAMETERS) + (list(ELEVATION_PARAMETERS) if band else [])
    lines = [overrides(solid.params, None, filter_width, zoom).rstrip("\n"),
             f"// solid noise: direction (normalised), the slice z = {z:g} px; derived "
             f"(viewer/core/solid/params.py): sigma {solid.sigma:.6g}"]
    lines += [f"override {name}: {TYPES[kind]} = {literal(kind, value(solid, z))};"
              for name, kind, value in rows]
    entry = ENTRY.format(params=PARAMS3, options=BAND_LIMITS3 if band else "",
                         evaluate=EVALUATE3 if filter_width is None else EVALUATE3_FILTERED)
    return "".join([banner(), "\n", library().rstrip("\n"), "\n\n",
                    library("gabor3.wgsl").rstrip("\n"), "\n\n",
                    f"// ---- example entry point: the slice z = GABOR_SLICE_Z of `gabor render "
                    f"--dim 3` at zoom {zoom:g} ----\n", "\n".join(lines), "\n\n", entry])


def banner() -> str:
    return comment([
        "Gabor noise for WebGPU: a WGSL module (entry points vs_main, fs_main).",
        f"Generated by `gabor snippet --target wgsl` (gabor-viewer {__version__}) from "
        "shaders/lib/gabor.wgsl;",
        "the example entry point at the end shows v = clamp(0.5 + 0.5 N / (3 sigma), 0, 1) "
        "(or the --signal of docs/spec.md §10).",
        "Usage, parameters and precision notes: docs/snippet.md."])


def overrides(params: GaborParams, grid: CellGrid | None,
              filter_width: float | None = None, zoom: float = 1.0) -> str:
    """The parameters as WGSL `override` constants, by the GLSL targets' names and units."""
    lines, rows = parameter_rows(params, grid)
    if grid:
        lines.append(f"// tileable: {grid.period[0]}×{grid.period[1]} cells of CELL px")
    for _, name, kind, value in rows:
        lines.append(f"override {name}: {TYPES[kind]} = {value_literal(kind, value)};")
    lines.append(f"override GABOR_ZOOM: f32 = {literal('float', zoom)};  "
                 "// output px per noise px (--zoom)")
    if filter_width is not None:
        lines.append(f"override GABOR_FILTER_S: f32 = {literal('float', filter_width)};  "
                     "// --filter: the pixel filter's standard deviation, output px")
    return "\n".join(lines) + "\n"


def value_literal(kind: str, value) -> str:
    """`value` as a WGSL literal of GLSL type `kind` (a mode's name as its number)."""
    if kind == "int" and isinstance(value, str):
        return str((*MODES, TABLE_MODE).index(value))
    return literal(kind, value)


def signal_block(signal: str, profile: str, duty: float) -> str:
    """The entry point's signal as constants (shaders/lib/gabor.wgsl's names)."""
    return (f"// signal {signal} (docs/spec.md §10), profile {profile}, duty {duty:g}\n"
            f"const GABOR_SIGNAL: i32 = {codes.macro('GABOR_SIGNAL_', signal)};\n"
            f"const GABOR_PROFILE: i32 = {codes.macro('GABOR_PROFILE_', profile)};\n"
            f"override GABOR_DUTY: f32 = {literal('float', duty)};\n")


BLENDER_ENTRY = """\
struct BlenderView {{
    resolution: vec2<f32>,  // viewport size, px
    center: vec2<f32>,      // Blender's Vector x, y at the view centre
    zoom: f32,              // output px per unit of Vector
}}
@group(0) @binding(0) var<uniform> view: BlenderView;

""" + STAGES + """\
    let vector = vec3<f32>(view.center + pixel / view.zoom, BLENDER_Z);
    let node = {call};
    let v = node.{channel};  // the node's {output} (x Value, y Phase, z Intensity)
    return vec4<f32>(v, v, v, 1.0);
}}
"""


def generate_blender(node, signal: str = "value") -> str:
    """The WGSL module showing Blender's node output `signal` (Value, Phase, Intensity) of
    `node` (viewer.core.blender.node.BlenderParams) over a view of its Vector space, as the
    GLSL targets of viewer.engines.blender do."""
    from .blender import CHANNELS, INPUTS as NODE_INPUTS

    with open(shaders.shader_file("blender_gabor.wgsl")) as file:
        source = file.read()
    lines = [f"// Scale {node.scale:g}, Frequency {node.frequency:g}, Anisotropy "
             f"{node.anisotropy:g}, " + (f"Orientation 3D {tuple(node.direction)}, z {node.z:g}"
                                         if node.dim == 3 else
                                         f"Orientation {node.orientation:g} rad")]
    for name, kind, key in NODE_INPUTS:
        value = getattr(node, key[0])[key[1]] if isinstance(key, tuple) else getattr(node, key)
        lines.append(f"override {name}: f32 = {literal(kind, value)};")
    if node.dim == 3:
        call = ("blenderGabor3(vector, BLENDER_SCALE, BLENDER_FREQUENCY, BLENDER_ANISOTROPY,\n"
                "                             vec3<f32>(BLENDER_DIRECTION_X, BLENDER_DIRECTION_Y,"
                " BLENDER_DIRECTION_Z))")
    else:
        call = ("blenderGabor2(vector, BLENDER_SCALE, BLENDER_FREQUENCY, BLENDER_ANISOTROPY,\n"
                "                             BLENDER_ORIENTATION)")
    banner_text = comment([
        f"Blender's Gabor Texture node ({node.dim}-D) for WebGPU: a WGSL module (vs_main, "
        "fs_main).",
        f"Generated by `gabor snippet --target wgsl --generator blender` (gabor-viewer "
        f"{__version__}) from shaders/lib/blender_gabor.wgsl;",
        f"the entry point shows the node's {signal.capitalize()} as grey. docs/spec.md §11."])
    return "".join([banner_text, "\n", source.rstrip("\n"), "\n\n",
                    "// ---- example entry point: `gabor render --generator blender`'s view "
                    "----\n", "\n".join(lines), "\n\n",
                    BLENDER_ENTRY.format(call=call, channel=CHANNELS[signal],
                                         output=signal.capitalize())])
