"""``gabor snippet``: shaders/lib/gabor.glsl packaged for other engines (docs/spec.md §5).

Every GLSL target is generated at run time from the one snippet file: a version header, the
snippet verbatim, and a minimal example entry point that evaluates the noise with the given
parameters (the defaults of ``gabor render`` unless told otherwise) over a view centred on a
point split into an integer cell and a fraction (docs/spec.md §2, Precision). HLSL and MSL are the
vulkan target compiled to SPIR-V with glslangValidator and translated with spirv-cross.

Pure functions: they return text or raise (ParamError for bad input, ToolMissing when a
compiler is not installed, SnippetError when one fails); nothing here prints or exits.
"""

from __future__ import annotations

import os

from .. import __version__
from ..core.model.checks import ParamError, quoted
from ..core.model.grid import CellGrid
from ..core.model.params import GaborParams
from ..gl import codes, shaders
from .targets import DESCRIPTIONS, PORTS, TARGETS

TOOL_PACKAGES = {"glslangValidator": "glslang-tools", "spirv-cross": "spirv-cross"}
TOOL_TIMEOUT = 60  # seconds for one compiler run

VERSION_LINES = {
    "glsl330": "#version 330 core\n",
    "gles300": "#version 300 es\nprecision highp float;\nprecision highp int;\n",
    "vulkan": "#version 450\n",
    "shadertoy": "",  # Shadertoy supplies its own prelude
}

# One row per parameter: the name used in every target, its GLSL type, the GaborParams
# attribute (or CellGrid field and axis) and, by its place, the specialization-constant id of
# the vulkan target (kept in this order: band ranges 7 … 10, the tileable grid 11 … 14, present
# only where the parameters ask for them).
PARAMETERS = (
    ("GABOR_K", "float", "K"),
    ("GABOR_A", "float", "a"),
    ("GABOR_F0", "float", "F0"),
    ("GABOR_OMEGA0", "float", "omega0"),
    ("GABOR_IMPULSES", "float", "impulses"),
    ("GABOR_NOISE_MODE", "int", "mode"),
    ("GABOR_SEED", "uint", "seed"),
)
BAND_PARAMETERS = (
    ("GABOR_F0_MIN", "float", "F0_min"),
    ("GABOR_F0_MAX", "float", "F0_max"),
    ("GABOR_OMEGA_MIN", "float", "omega_min"),
    ("GABOR_OMEGA_MAX", "float", "omega_max"),
)
PERIODIC_PARAMETERS = (  # the grid of viewer.core.model.params.GaborParams.periodic_grid
    ("GABOR_PERIOD_X", "int", ("period", 0)),
    ("GABOR_PERIOD_Y", "int", ("period", 1)),
    ("GABOR_CELL_X", "float", ("size", 0)),
    ("GABOR_CELL_Y", "float", ("size", 1)),
)
BAND_LIMITS = ("    g = gaborBandLimits(g, GABOR_F0_MIN, GABOR_F0_MAX, GABOR_OMEGA_MIN, "
               "GABOR_OMEGA_MAX);\n")
PERIODIC = ("    g = gaborPeriodic(g, ivec2(GABOR_PERIOD_X, GABOR_PERIOD_Y), "
            "vec2(GABOR_CELL_X, GABOR_CELL_Y));\n")

EVALUATE = """\
    GaborParams g = gaborParams(GABOR_K, GABOR_A, GABOR_F0, GABOR_OMEGA0, GABOR_IMPULSES,
                                GABOR_NOISE_MODE, GABOR_SEED);
{options}    float N = gaborNoise({q}, {cell}, g);
    float v = clamp(0.5 + 0.5 * N / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);"""
EVALUATE_SIGNAL = """\
    GaborParams g = gaborParams(GABOR_K, GABOR_A, GABOR_F0, GABOR_OMEGA0, GABOR_IMPULSES,
                                GABOR_NOISE_MODE, GABOR_SEED);
{options}    vec2 S = gaborComplex({q}, {cell}, g);  // (Re, Im): docs/spec.md §10
    float v = gaborSignalDisplay(S, GABOR_SIGNAL, GABOR_PROFILE, GABOR_DUTY, g);"""
# filtered (--filter): the pixel's average over a Gaussian of GABOR_FILTER_S output px, the
# footprint J = I / zoom ({footprint}); shown over the unfiltered sigma, as `gabor render --filter`
EVALUATE_FILTERED = """\
    GaborParams g = gaborParams(GABOR_K, GABOR_A, GABOR_F0, GABOR_OMEGA0, GABOR_IMPULSES,
                                GABOR_NOISE_MODE, GABOR_SEED);
{options}    mat2 J = {footprint};  // noise px per output px
    float N = gaborNoiseFiltered({q}, {cell},
                                 J, GABOR_FILTER_S, g);
    float v = clamp(0.5 + 0.5 * N / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);"""
EVALUATE_SIGNAL_FILTERED = """\
    GaborParams g = gaborParams(GABOR_K, GABOR_A, GABOR_F0, GABOR_OMEGA0, GABOR_IMPULSES,
                                GABOR_NOISE_MODE, GABOR_SEED);
{options}    mat2 J = {footprint};  // noise px per output px
    vec2 S = gaborComplexFiltered({q}, {cell},
                                  J, GABOR_FILTER_S, g);  // (Re, Im)
    float v = gaborSignalDisplay(S, GABOR_SIGNAL, GABOR_PROFILE, GABOR_DUTY, g);"""

# The entry points' common parts: the y-up pixel offset under Vulkan, Direct3D and Metal (their
# fragment origin is the top left), and the end that draws v as grey; {evaluate} sets v.
VULKAN_PIXEL = """\
    // Vulkan, Direct3D and Metal put the fragment origin at the top left: flip to y up
    vec2 pixel = vec2(gl_FragCoord.x - 0.5 * view.resolution.x,
                      0.5 * view.resolution.y - gl_FragCoord.y);  // px from the centre
"""
DRAW = """{evaluate}
    fragColor = vec4(v, v, v, 1.0);
}}
"""

GL_ENTRY = """\
uniform vec2 viewResolution;   // viewport size, px
uniform ivec2 viewCenterCell;  // view centre: integer cell floor(centre / radius) mod 65536,
uniform vec2 viewCenterFrac;   // and centre / radius - viewCenterCell in [0, 1), in float64
out vec4 fragColor;

void main() {{
    vec2 pixel = gl_FragCoord.xy - 0.5 * viewResolution;  // px from the view centre, y up
""" + DRAW

VULKAN_ENTRY = """\
layout(std140, set = 0, binding = 0) uniform GaborView {{
    vec2 resolution;   // viewport size, px
    vec2 centerFrac;   // view centre / radius - centerCell, in [0, 1), split in float64
    ivec2 centerCell;  // view centre: integer cell floor(centre / radius) mod 65536
}} view;
layout(location = 0) out vec4 fragColor;

void main() {{
""" + VULKAN_PIXEL + DRAW

SHADERTOY_ENTRY = """\
void mainImage(out vec4 fragColor, in vec2 fragCoord) {{
    vec2 pixel = fragCoord - 0.5 * iResolution.xy;  // px from the view centre, y up
""" + DRAW

# Per GLSL target: the entry point, and where it evaluates (q in cell units, integer cell;
# g.cell is vec2(radius) but for tileable noise, whose cells are those of its grid).
ENTRIES = {
    "glsl330": (GL_ENTRY, "viewCenterFrac + pixel / g.cell", "viewCenterCell"),
    "gles300": (GL_ENTRY, "viewCenterFrac + pixel / g.cell", "viewCenterCell"),
    "vulkan": (VULKAN_ENTRY, "view.centerFrac + pixel / g.cell", "view.centerCell"),
    "shadertoy": (SHADERTOY_ENTRY, "pixel / g.cell", "ivec2(0)"),
}

# What Shadertoy wraps around an Image tab (WebGL2): for checking the program as it runs there.
SHADERTOY_PRELUDE = """\
#version 300 es
#ifdef GL_ES
precision highp float;
precision highp int;
precision mediump sampler3D;
#endif
#define HW_PERFORMANCE 1
uniform vec3 iResolution;
uniform float iTime;
uniform float iTimeDelta;
uniform float iFrameRate;
uniform int iFrame;
uniform float iChannelTime[4];
uniform vec3 iChannelResolution[4];
uniform vec4 iMouse;
uniform vec4 iDate;
uniform float iSampleRate;
uniform sampler2D iChannel0;
uniform sampler2D iChannel1;
uniform sampler2D iChannel2;
uniform sampler2D iChannel3;
"""
SHADERTOY_EPILOGUE = """
out vec4 shadertoyColor;
void main() {
    vec4 color = vec4(0.0, 0.0, 0.0, 1.0);
    mainImage(color, gl_FragCoord.xy);
    shadertoyColor = vec4(color.rgb, 1.0);
}
"""


class ToolMissing(ParamError):
    """A shader compiler this target needs is not installed; names the Debian package."""

    def __init__(self, target: str, tool: str):
        packages = " ".join(dict.fromkeys(TOOL_PACKAGES.values()))
        super().__init__("target", f"{target} needs {tool}, which is not installed "
                                   f"(Debian: apt-get install {packages})")
        self.tool = tool


class SnippetError(RuntimeError):
    """A compiler rejected generated code (a bug here, or a tool too old)."""


def snippet_source(signals: bool = False, seen: set | None = None) -> str:
    """shaders/lib/gabor.glsl as shipped with this program, its parts inlined (one file); with
    `signals`, followed by shaders/lib/gabor_signal.glsl (phase, intensity, phasor noise). `seen`
    collects the files inlined (shaders.inline)."""
    seen = set() if seen is None else seen
    names = ("gabor.glsl", "gabor_signal.glsl") if signals else ("gabor.glsl",)
    return "\n".join(shaders.inline(name, seen) for name in names)


def check_target(target: str) -> str:
    if target not in TARGETS:
        raise ParamError("target", f"must be one of {', '.join(TARGETS)}, got {quoted(target)}")
    if target in PORTS:  # its own port, not generated from the GLSL (viewer.engines.registry)
        raise ParamError("target", f"{target} is generated by viewer.engines.{target}, "
                                   "not from the GLSL library")
    return target


def generate(target: str, params: GaborParams = GaborParams(),
             grid: CellGrid | None = None, signal: tuple = ("value", "sine", 0.5),
             zoom: float = 1.0, filter_width: float | None = None) -> str:
    """The complete program of `target` with an example entry point evaluating `params`:
    band-limited through gaborBandLimits when `params` are, tileable through gaborPeriodic
    over `grid` (Scene.grid() of a tileable scene: period in cells, cell size in px) if given;
    `signal` = (signal, profile, duty) of docs/spec.md §10: other than value, the entry point
    draws that signal of gaborComplex (shaders/lib/gabor_signal.glsl appended); at `zoom`
    output px per noise px (GABOR_ZOOM, written where it is not 1); `filter_width`: the noise
    averaged over a Gaussian pixel of that many output px (``--filter``: gaborNoiseFiltered,
    GABOR_FILTER_S), None unfiltered."""
    check_target(target)
    if target in ("hlsl", "msl"):
        return translate(generate("vulkan", params, grid, signal, zoom, filter_width), target)
    entry, q, cell = ENTRIES[target]
    q = zoomed(q, zoom)
    options = (BAND_LIMITS if params.band_limited else "") + (PERIODIC if grid else "")
    complex_sum = signal[0] != "value"
    if filter_width is None:
        evaluate = EVALUATE_SIGNAL if complex_sum else EVALUATE
    else:
        evaluate = EVALUATE_SIGNAL_FILTERED if complex_sum else EVALUATE_FILTERED
    block = parameter_block(params, grid, specialization=target == "vulkan")
    return program(target, banner(target) + window_define(params) + table_define(params),
                   snippet_source(complex_sum),
                   f"the noise view of `gabor render` at zoom {zoom:g}",
                   block + zoom_block(zoom, target == "vulkan")
                   + filter_block(filter_width, target == "vulkan")
                   + (signal_block(*signal) if complex_sum else ""),
                   entry.format(evaluate=evaluate.format(
                       q=q, cell=cell, options=options,
                       footprint="mat2(1.0)" if zoom == 1.0 else "mat2(1.0 / GABOR_ZOOM)")))


def program(target: str, header: str, source: str, title: str, block: str, entry: str) -> str:
    """A GLSL target's whole text: version lines, the `header` comment, the snippet `source`,
    then the example entry point: its `title` line, its parameter `block`, the `entry` code."""
    return "".join([VERSION_LINES[target], header, "\n", source.rstrip("\n"), "\n\n",
                    f"// ---- example entry point: {title} ----\n", block, "\n", entry])


ZOOM_ID = 21  # the vulkan target's specialization id of GABOR_ZOOM (after the solid rows)
FILTER_ID = 22  # and of GABOR_FILTER_S (--filter-width)


def zoomed(q: str, zoom: float) -> str:
    """An entry point's point `q` (viewer.engines.glsl.ENTRIES) at `zoom`: the pixel offset
    over GABOR_ZOOM · the cell where the zoom is not 1 (at zoom 1 the text names no zoom)."""
    return q if zoom == 1.0 else q.replace("pixel / g.cell", "pixel / (GABOR_ZOOM * g.cell)")


def zoom_block(zoom: float, specialization: bool = False) -> str:
    """--zoom as the entry point's GABOR_ZOOM (a #define in the LYGIA style, or the vulkan
    specialization constant ZOOM_ID); nothing at zoom 1."""
    if zoom == 1.0:
        return ""
    return float_option("GABOR_ZOOM", ZOOM_ID, zoom, "output px per noise px (--zoom)",
                        specialization)


def filter_block(width: float | None, specialization: bool = False) -> str:
    """--filter's width as the entry point's GABOR_FILTER_S (an #ifndef-guarded #define, or
    the vulkan specialization constant FILTER_ID); nothing unfiltered."""
    if width is None:
        return ""
    return float_option("GABOR_FILTER_S", FILTER_ID, width,
                        "--filter: the pixel filter's standard deviation, output px",
                        specialization)


def float_option(name: str, constant_id: int, value: float, text: str,
                 specialization: bool) -> str:
    """A float option of the entry point: an #ifndef-guarded #define in the LYGIA style, or
    the vulkan specialization constant `constant_id`; `text` its comment."""
    value = literal("float", value)
    if specialization:
        return f"layout(constant_id = {constant_id}) const float {name} = {value};  // {text}\n"
    return f"#ifndef {name}  // {text}\n#define {name} {value}\n#endif\n"


def window_define(params: GaborParams) -> str:
    """The kernels' window for the library, defined before it: the smooth one as
    ``#define GABOR_KERNEL_WINDOW 1`` (shaders/lib/gabor_params.glsl) with its spectrum table
    (window_table); nothing for the default truncation."""
    if not params.smooth:
        return ""
    return "#define GABOR_KERNEL_WINDOW 1  // --kernel-window smooth (docs/spec.md §2)\n" \
        + window_table()


def window_table() -> str:
    """The smooth window's spectrum table (viewer/core/l09/window.py) as the const array the
    library's spectra read (gaborEnvelopeSpectrum: GABOR_WINDOW_SPECTRUM_SIZE pieces of
    gaborWindowSpectrum), each float32 in its shortest exact literal."""
    from ..core.l09.window import table

    rows = table()
    pieces = ",\n".join("    vec4(" + ", ".join(literal("float", str(c)) for c in row) + ")"
                        for row in rows)
    return (f"#define GABOR_WINDOW_SPECTRUM_SIZE {len(rows)}  // the window's spectrum table "
            "(docs/spec.md §3)\n"
            f"const vec4 gaborWindowSpectrum[{len(rows)}] = vec4[{len(rows)}](\n{pieces});\n")


def table_define(params: GaborParams) -> str:
    """The spectrum table of spectrum-table `params`, defined before the library: the rows
    `gabor render` draws (viewer.core.l09.table's float32 rows) as a const array in an
    ``#ifndef GABOR_TABLE_SIZE`` option, which a host replaces by defining GABOR_TABLE_SIZE and
    declaring its own gaborTable (a uniform array, say); nothing for another mode."""
    if not params.spectrum_table:
        return ""
    from ..core.l09.table import table_rows

    rows = table_rows(params.atoms)
    lines = [f"    vec4({', '.join(literal('float', str(v)) for v in row)})" for row in rows]
    return (f"// the spectrum table: {len(params.atoms)} atoms as rows (Fx, Fy cycles/px, "
            "cumulative probability c;\n// the last atom's c and the padding's 2), as "
            "`gabor render` draws them; a host may define\n// GABOR_TABLE_SIZE and declare "
            "`uniform vec4 gaborTable[GABOR_TABLE_SIZE];`\n// (or a block member) instead "
            "(docs/snippet.md)\n"
            f"#ifndef GABOR_TABLE_SIZE\n#define GABOR_TABLE_SIZE {len(rows)}\n"
            "const vec4 gaborTable[GABOR_TABLE_SIZE] = vec4[GABOR_TABLE_SIZE](\n"
            + ",\n".join(lines) + ");\n#endif\n")


def signal_block(signal: str, profile: str, duty: float) -> str:
    """The entry point's signal as #defines (shaders/lib/gabor_signal.glsl's names)."""
    return (f"// signal {signal} (docs/spec.md §10), profile {profile}, duty {duty:g}\n"
            f"#define GABOR_SIGNAL {codes.macro('GABOR_SIGNAL_', signal)}\n"
            f"#define GABOR_PROFILE {codes.macro('GABOR_PROFILE_', profile)}\n"
            f"#define GABOR_DUTY {literal('float', duty)}\n")


def banner(target: str) -> str:
    """The header comment naming where the text came from."""
    lines = [f"Gabor noise for {DESCRIPTIONS[target]}.",
             f"Generated by `gabor snippet --target {target}` (gabor-viewer {__version__}) "
             "from shaders/lib/gabor.glsl;",
             "the example entry point at the end shows v = clamp(0.5 + 0.5 N / (3 sigma), 0, 1) "
             "(or the --signal of docs/spec.md §10).",
             "Usage, parameters and precision notes: docs/snippet.md."]
    return comment(lines)


def comment(lines) -> str:
    """`lines` as // comment lines."""
    return "".join(f"// {line}\n" for line in lines)


def parameter_block(params: GaborParams, grid: CellGrid | None = None,
                    specialization: bool = False) -> str:
    """The parameters as #defines, or as Vulkan specialization constants, with their units."""
    lines, rows = parameter_rows(params, grid)
    if grid:
        lines.append(f"// tileable: {grid.period[0]}×{grid.period[1]} cells of CELL px, "
                     f"period {grid.period[0] * grid.size[0]:.6g}×"
                     f"{grid.period[1] * grid.size[1]:.6g} px")
    for index, name, kind, value in rows:
        value = literal(kind, value)
        if specialization:
            lines.append(f"layout(constant_id = {index}) const {kind} {name} = {value};")
        else:
            lines.append(f"#define {name} {value}")
    return "\n".join(lines) + "\n"


def parameter_rows(params: GaborParams, grid: CellGrid | None = None) -> tuple:
    """The parameters' comment lines (their values and units, the band-limited range's) and
    their rows (specialization id, name, GLSL type, value as rendered): PARAMETERS, then
    BAND_PARAMETERS where band-limited, PERIODIC_PARAMETERS where tileable over `grid`."""
    p = params
    lines = [f"// K {p.K:g} (envelope magnitude), a {p.a:g} /px (envelope width), "
             f"F0 {p.F0:g} cycles/px, omega0 {p.omega0:g} rad,",
             f"// {p.impulses:g} impulses per cell, {p.mode}, seed offset {p.seed}; derived "
             f"(viewer/core/model/params.py): radius {p.radius:.6g} px, sigma {p.sigma:.6g}"]
    rows = [(i, name, kind, as_rendered(p, key)) for i, (name, kind, key) in enumerate(PARAMETERS)]
    if p.band_limited:
        lines.append("// band-limited: F0 in [F0_MIN, F0_MAX] cycles/px, orientation in "
                     "[OMEGA_MIN, OMEGA_MAX] rad")
        rows += [(7 + i, name, kind, as_rendered(p, key))
                 for i, (name, kind, key) in enumerate(BAND_PARAMETERS)]
    if grid:
        rows += [(11 + i, name, kind, getattr(grid, field)[axis])
                 for i, (name, kind, (field, axis)) in enumerate(PERIODIC_PARAMETERS)]
    return lines, rows


ANGLES = ("omega0", "omega_min", "omega_max")  # GaborParams.angles' order


def as_rendered(params: GaborParams, key: str):
    """Parameter `key` as the renderers take it: the angles reduced as for float32
    (GaborParams.angles: ω0 = 1e308 is fmod(ω0, 2π), as `gabor render` draws it)."""
    return params.angles[ANGLES.index(key)] if key in ANGLES else getattr(params, key)


def literal(kind: str, value) -> str:
    """`value` as a GLSL literal of type `kind` (float, int: a count or a mode's name, uint
    seed)."""
    if kind == "uint":
        return f"{int(value)}u"
    if kind == "int":
        return codes.macro("GABOR_", value) if isinstance(value, str) \
            else str(int(value))
    text = repr(float(value))
    return text if any(c in text for c in ".e") else text + ".0"


def shadertoy_harness(program: str) -> str:
    """An Image tab program as Shadertoy compiles it: its prelude, the tab, its main()."""
    return SHADERTOY_PRELUDE + program + SHADERTOY_EPILOGUE


def tool(name: str, target: str) -> str:
    """The path of compiler `name`, or ToolMissing naming its Debian package."""
    import shutil  # the tools' modules load where a tool runs (docs/spec.md §14)

    path = shutil.which(name)
    if path is None:
        raise ToolMissing(target, name)
    return path


def run_tool(command: list[str], what: str) -> str:
    """Run a compiler; its stdout, or SnippetError with what it said."""
    import subprocess

    try:
        result = subprocess.run(command, capture_output=True, text=True, timeout=TOOL_TIMEOUT)
    except subprocess.TimeoutExpired:
        raise SnippetError(f"{what}: no answer after {TOOL_TIMEOUT} s") from None
    if result.returncode != 0:
        said = (result.stdout + result.stderr).strip()
        raise SnippetError(f"{what} failed (exit {result.returncode}): {said}")
    return result.stdout


def translate(vulkan_source: str, target: str, header: str | None = None) -> str:
    """HLSL (shader model 5.0) or MSL (2.0) from vulkan GLSL via SPIR-V; `header`: the banner
    (default: the l09 snippet's)."""
    import tempfile

    glslang, cross = tool("glslangValidator", target), tool("spirv-cross", target)
    flags = {"hlsl": ["--hlsl", "--shader-model", "50"],
             "msl": ["--msl", "--msl-version", "20000"]}[target]
    with tempfile.TemporaryDirectory(prefix="gabor-snippet-") as folder:
        source, binary = os.path.join(folder, "gabor.frag"), os.path.join(folder, "gabor.spv")
        with open(source, "w") as file:
            file.write(vulkan_source)
        run_tool([glslang, "-V", source, "-o", binary], "glslangValidator -V")
        text = run_tool([cross, binary, *flags], f"spirv-cross --{target}")
    if not text.strip():
        raise SnippetError(f"spirv-cross --{target} produced no output")
    return (banner(target) if header is None else header) + "\n" + text
