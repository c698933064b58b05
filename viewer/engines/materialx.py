"""``gabor snippet --target materialx --out FOLDER``: a MaterialX node library of Gabor and
phasor noise (docs/spec.md §5, docs/snippet.md): the nodedefs ND_gabor_noise2d_float,
ND_phasor_noise2d_float (tileable through their period inputs) and ND_gabor_noise3d_float
(solid noise, docs/spec.md §12), their implementations for genglsl (shaders/lib/gabor.glsl and
gabor3.glsl inlined, as every GLSL target), genmsl (the same GLSL source, as MaterialX's own
library does) and genosl (shaders/lib/gabor.osl, gabor3.osl), and an example document with a
node of each kind set to the flags' values. Pure functions: the folder's files as {relative
name: text}.
"""

from __future__ import annotations

from .. import __version__
from ..core.model.grid import CellGrid
from ..core.model.params import GaborParams
from ..core.model.settings import PROFILES
from ..core.solid.params import Solid
from ..gl import shaders
from .glsl import literal, snippet_source
from .solid import solid_source
from .osl import check_mode, library as osl_library, signed_word
from .wgsl import MODES

# MaterialX name, type, default's GaborParams attribute (None: its own), ui range, help
INPUTS = (
    ("texcoord", "vector2", None, None, "the noise's coordinate (default UV0)"),
    ("pixelsize", "vector2", None, None, "px of the noise per unit of texcoord"),
    ("offset", "vector2", None, None, "px of the noise at texcoord (0, 0)"),
    ("K", "float", "K", (0.0, 10.0), "envelope magnitude"),
    ("a", "float", "a", (0.001, 1.0), "envelope width, 1/px"),
    ("F0", "float", "F0", (0.0, 0.5), "carrier frequency, cycles/px"),
    ("omega0", "float", "omega0", (-3.14159, 3.14159), "carrier orientation, rad"),
    ("impulses", "float", "impulses", (1.0, 256.0), "mean impulses per cell"),
    ("mode", "integer", "mode", None, "0 anisotropic, 1 isotropic, 2 band-limited"),
    ("seed", "integer", "seed", None, "global seed offset (a 32-bit word)"),
    ("F0min", "float", "F0_min", (0.0, 0.5), "band-limited: lowest frequency, cycles/px"),
    ("F0max", "float", "F0_max", (0.0, 0.5), "band-limited: highest frequency, cycles/px"),
    ("omegamin", "float", "omega_min", (-3.14159, 3.14159),
     "band-limited: lowest orientation, rad"),
    ("omegamax", "float", "omega_max", (-3.14159, 3.14159),
     "band-limited: highest orientation, rad"),
)
PERIODIC_INPUTS = (  # 0 periods: the Morton grid; --tileable: the scene's grid (paper eq. 16)
    ("periodx", "integer", ("period", 0), None, "tileable: cells per period in x (0: not tiled)"),
    ("periody", "integer", ("period", 1), None, "tileable: cells per period in y (0: not tiled)"),
    ("cellx", "float", ("size", 0), None, "tileable: cell width, px (>= the kernel radius)"),
    ("celly", "float", ("size", 1), None, "tileable: cell height, px (>= the kernel radius)"),
)
INPUTS3 = (
    ("position", "vector3", None, None, "the noise's coordinate (default Pobject)"),
    ("pixelsize", "vector3", None, None, "px of the noise per unit of position"),
    ("offset", "vector3", None, None, "px of the noise at position (0, 0, 0)"),
) + INPUTS[3:6] + (
    ("direction", "vector3", None, None, "anisotropic: the kernels' direction (normalised)"),
) + INPUTS[7:12] + (
    ("azimuthmin", "float", "omega_min", (-3.14159, 3.14159),
     "band-limited: lowest azimuth, rad"),
    ("azimuthmax", "float", "omega_max", (-3.14159, 3.14159),
     "band-limited: highest azimuth, rad"),
    ("elevationmin", "float", None, (-1.5708, 1.5708), "band-limited: lowest elevation, rad"),
    ("elevationmax", "float", None, (-1.5708, 1.5708), "band-limited: highest elevation, rad"),
)
PHASOR_INPUTS = (
    ("profile", "integer", None, None, "0 sine, 1 sawtooth, 2 square"),
    ("duty", "float", None, (0.0, 1.0), "the square profile's duty"),
)
NODES = {  # node name → (its inputs, what `out` is, its source file's stem)
    "gabor_noise2d": (INPUTS + PERIODIC_INPUTS, "v = clamp(0.5 + 0.5 N / (3 sigma), 0, 1) "
                                                "(docs/spec.md §2)", "mx_gabor_noise2d"),
    "phasor_noise2d": (INPUTS + PERIODIC_INPUTS + PHASOR_INPUTS,
                       "the phasor profile of the phase of S, in [0, 1] (docs/spec.md §10)",
                       "mx_gabor_noise2d"),
    "gabor_noise3d": (INPUTS3, "solid noise v = clamp(0.5 + 0.5 N / (3 sigma), 0, 1) "
                               "(docs/spec.md §12)", "mx_gabor_noise3d"),
}
GROUPS = {"gabor_noise3d": "procedural3d"}
TARGETS = ("genglsl", "genosl", "genmsl")

GLSL_WRAPPER = """
// the MaterialX nodes' functions: the noise at offset + texcoord * pixelsize px
GaborParams mx_gabor_params(float K, float a, float F0, float omega0, float impulses, int mode,
                            int seed, float F0min, float F0max, float omegamin, float omegamax,
                            int periodx, int periody, float cellx, float celly)
{
    GaborParams g = gaborParams(K, a, F0, omega0, impulses, mode, uint(seed));
    g = gaborBandLimits(g, F0min, F0max, omegamin, omegamax);
    return gaborPeriodic(g, ivec2(periodx, periody), vec2(cellx, celly));  // 0: not tiled
}

void mx_gabor_noise2d_float(vec2 texcoord, vec2 pixelsize, vec2 offset, float K, float a,
                            float F0, float omega0, float impulses, int mode, int seed,
                            float F0min, float F0max, float omegamin, float omegamax,
                            int periodx, int periody, float cellx, float celly,
                            out float result)
{
    GaborParams g = mx_gabor_params(K, a, F0, omega0, impulses, mode, seed, F0min, F0max,
                                    omegamin, omegamax, periodx, periody, cellx, celly);
    vec2 q = (offset + texcoord * pixelsize) / g.cell;
    vec2 cell = floor(q);
    float N = gaborNoise(q - cell, ivec2(cell), g);
    result = clamp(0.5 + 0.5 * N / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);
}

void mx_phasor_noise2d_float(vec2 texcoord, vec2 pixelsize, vec2 offset, float K, float a,
                             float F0, float omega0, float impulses, int mode, int seed,
                             float F0min, float F0max, float omegamin, float omegamax,
                             int periodx, int periody, float cellx, float celly,
                             int profile, float duty, out float result)
{
    GaborParams g = mx_gabor_params(K, a, F0, omega0, impulses, mode, seed, F0min, F0max,
                                    omegamin, omegamax, periodx, periody, cellx, celly);
    vec2 q = (offset + texcoord * pixelsize) / g.cell;
    vec2 cell = floor(q);
    vec2 S = gaborComplex(q - cell, ivec2(cell), g);
    result = gaborSignalDisplay(S, GABOR_SIGNAL_PHASOR, profile, duty, g);
}
"""

OSL_WRAPPER = """
// the MaterialX nodes' functions: the noise at offset + texcoord * pixelsize px
void mx_gabor_params(float K, float a, float F0, float omega0, float impulses, int mode,
                     int seed, float F0min, float F0max, float omegamin, float omegamax,
                     int periodx, int periody, float cellx, float celly, output GaborParams g)
{
    gaborParams(K, a, F0, omega0, impulses, mode, seed, g);
    gaborBandLimits(g, F0min, F0max, omegamin, omegamax);
    gaborPeriodic(g, periodx, periody, cellx, celly);  // 0: not tiled
}

// the point offset + texcoord * pixelsize px in cell units: the fraction q, the cell (ci, cj)
void mx_gabor_point(vector2 texcoord, vector2 pixelsize, vector2 offset, GaborParams g,
                    output vector q, output int ci, output int cj)
{
    float cx = (offset.x + texcoord.x * pixelsize.x) / g.cell[0];
    float cy = (offset.y + texcoord.y * pixelsize.y) / g.cell[1];
    q = vector(cx - floor(cx), cy - floor(cy), 0.0);
    ci = (int)floor(cx);
    cj = (int)floor(cy);
}

void mx_gabor_noise2d_float(vector2 texcoord, vector2 pixelsize, vector2 offset, float K,
                            float a, float F0, float omega0, float impulses, int mode, int seed,
                            float F0min, float F0max, float omegamin, float omegamax,
                            int periodx, int periody, float cellx, float celly,
                            output float result)
{
    GaborParams g;
    mx_gabor_params(K, a, F0, omega0, impulses, mode, seed, F0min, F0max, omegamin, omegamax,
                    periodx, periody, cellx, celly, g);
    vector q; int ci, cj;
    mx_gabor_point(texcoord, pixelsize, offset, g, q, ci, cj);
    float n = gaborNoise(q, ci, cj, g);
    result = clamp(0.5 + 0.5 * n / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);
}

void mx_phasor_noise2d_float(vector2 texcoord, vector2 pixelsize, vector2 offset, float K,
                             float a, float F0, float omega0, float impulses, int mode,
                             int seed, float F0min, float F0max, float omegamin,
                             float omegamax, int periodx, int periody, float cellx,
                             float celly, int profile, float duty, output float result)
{
    GaborParams g;
    mx_gabor_params(K, a, F0, omega0, impulses, mode, seed, F0min, F0max, omegamin, omegamax,
                    periodx, periody, cellx, celly, g);
    vector q; int ci, cj;
    mx_gabor_point(texcoord, pixelsize, offset, g, q, ci, cj);
    vector S = gaborComplex(q, ci, cj, g);
    result = gaborSignalDisplay(S, GABOR_SIGNAL_PHASOR, profile, duty, g);
}
"""

GLSL_WRAPPER3 = """
// the MaterialX node's function: solid noise at offset + position * pixelsize px
void mx_gabor_noise3d_float(vec3 position, vec3 pixelsize, vec3 offset, float K, float a,
                            float F0, vec3 direction, float impulses, int mode, int seed,
                            float F0min, float F0max, float azimuthmin, float azimuthmax,
                            float elevationmin, float elevationmax, out float result)
{
    Gabor3Params g = gabor3Params(K, a, F0, normalize(direction), impulses, mode, uint(seed));
    g = gabor3BandLimits(g, F0min, F0max, azimuthmin, azimuthmax, elevationmin, elevationmax);
    vec3 q = (offset + position * pixelsize) / g.radius;
    vec3 cell = floor(q);
    float N = gaborNoise3(q - cell, ivec3(cell), g);
    result = clamp(0.5 + 0.5 * N / (3.0 * sqrt(gabor3Variance(g))), 0.0, 1.0);
}
"""

OSL_WRAPPER3 = """
// the MaterialX node's function: solid noise at offset + position * pixelsize px
void mx_gabor_noise3d_float(vector position, vector pixelsize, vector offset, float K,
                            float a, float F0, vector direction, float impulses, int mode,
                            int seed, float F0min, float F0max, float azimuthmin,
                            float azimuthmax, float elevationmin, float elevationmax,
                            output float result)
{
    Gabor3Params g;
    gabor3Params(K, a, F0, normalize(direction), impulses, mode, seed, g);
    gabor3BandLimits(g, F0min, F0max, azimuthmin, azimuthmax, elevationmin, elevationmax);
    vector q = (offset + position * pixelsize) / g.radius;
    vector cell = floor(q);
    float N = gaborNoise3(q - cell, (int)cell[0], (int)cell[1], (int)cell[2], g);
    result = clamp(0.5 + 0.5 * N / (3.0 * sqrt(gabor3Variance(g))), 0.0, 1.0);
}
"""


def view_span(size, center, zoom: float = 1.0) -> tuple:
    """The noise px that a view of `size` output px centred on `center` at `zoom` (output px
    per noise px) spans, and its lower left corner: UV / texcoord (0, 0) … (1, 1) over it."""
    span = (size[0] / zoom, size[1] / zoom)
    return span, (center[0] - span[0] / 2, center[1] - span[1] / 2)


def defaults(params: GaborParams, size=(512, 512), center=(0.0, 0.0),
             signal=("value", "sine", 0.5), zoom: float = 1.0,
             grid: CellGrid | None = None) -> dict:
    """Each 2-D node input's value (MaterialX text, floats in full: repr) for `params` over a
    view of `size` px centred on `center` at `zoom`, texcoord (0, 0) … (1, 1) spanning it;
    tileable over `grid` where given (else periods 0: the Morton grid)."""
    span, corner = view_span(size, center, zoom)
    values = {"pixelsize": vector_text(span),
              "offset": vector_text(corner),
              "profile": str(PROFILES.index(signal[1])),
              "duty": literal("float", signal[2])}
    for name, kind, key, _, _ in INPUTS + PERIODIC_INPUTS:
        if isinstance(key, tuple):  # the grid's period and cell size
            value = getattr(grid, key[0])[key[1]] if grid else 0
            values[name] = str(int(value)) if kind == "integer" else literal("float", value)
        elif key is not None:
            values[name] = value_text(kind, getattr(params, key))
    return values


def defaults3(solid: Solid, size=(512, 512), center=(0.0, 0.0), z: float = 0.0,
              zoom: float = 1.0) -> dict:
    """Each 3-D node input's value for `solid`: position (0, 0, 0) … (1, 1, 0) spanning the
    view of `size` px centred on `center` at `zoom` at the slice z px (pixelsize (W/zoom,
    H/zoom, 1))."""
    span, corner = view_span(size, center, zoom)
    values = {"pixelsize": vector_text((span[0], span[1], 1.0)),
              "offset": vector_text((corner[0], corner[1], z)),
              "direction": vector_text(solid.unit),
              "elevationmin": literal("float", solid.elevation_min),
              "elevationmax": literal("float", solid.elevation_max)}
    for name, kind, key, _, _ in INPUTS3:
        if key is not None:
            values[name] = value_text(kind, getattr(solid.params, key))
    return values


def value_text(kind: str, value) -> str:
    """A MaterialX value: an integer input's mode by its number or 32-bit word as a signed
    int; a float in full (repr)."""
    if kind == "integer":
        return str(MODES.index(value)) if isinstance(value, str) else signed_word(value)
    return literal("float", value)


def vector_text(values) -> str:
    return ", ".join(literal("float", v) for v in values)


def xml_input(name, kind, value, ui=None, text=None, enum=None) -> str:
    extra = "" if value is None else f' value="{value}"'
    if name in GEOMPROPS:
        extra = f' defaultgeomprop="{GEOMPROPS[name]}"'
    if ui:
        extra += f' uimin="{ui[0]:g}" uimax="{ui[1]:g}"'
    if enum:
        extra += f' enum="{enum[0]}" enumvalues="{enum[1]}"'
    if text:
        extra += f' doc="{text}"'
    return f'    <input name="{name}" type="{kind}"{extra} />\n'


ENUMS = {"mode": ("anisotropic,isotropic,band-limited", "0,1,2"),
         "profile": ("sine,sawtooth,square", "0,1,2")}
GEOMPROPS = {"texcoord": "UV0", "position": "Pobject"}  # the coordinates' default streams


def definitions(values: dict) -> str:
    """The nodedefs, `values` ({node: {input: text}}) their defaults."""
    parts = []
    for node, (inputs, meaning, _) in NODES.items():
        parts.append(f'  <nodedef name="ND_{node}_float" node="{node}" '
                     f'nodegroup="{GROUPS.get(node, "procedural2d")}" '
                     f'doc="Gabor noise (gabor-viewer): out = {meaning}">\n')
        for name, kind, _, ui, text in inputs:
            parts.append(xml_input(name, kind, values[node].get(name), ui, text,
                                   ENUMS.get(name)))
        parts.append('    <output name="out" type="float" default="0.0" />\n  </nodedef>\n')
    return document("".join(parts), "nodedefs")


def source_file(target: str, node: str) -> str:
    """A node's source file, relative to the library's folder (genmsl: the GLSL, as
    MaterialX's own library does)."""
    stem = NODES[node][2]
    return f"genosl/{stem}.osl" if target == "genosl" else f"genglsl/{stem}.glsl"


def implementations(target: str) -> str:
    # relative to the library's folder, which the host puts on its source search path
    rows = "".join(f'  <implementation name="IM_{node}_float_{target}" nodedef="ND_{node}_float" '
                   f'file="{source_file(target, node)}" function="mx_{node}_float" '
                   f'target="{target}" />\n' for node in NODES)
    return document(rows, f"{target} implementations")


def example(values: dict) -> str:
    """A nodegraph with one node of each kind, the flags' values set, each to an output."""
    parts = ['  <nodegraph name="NG_gabor_example">\n']
    for node, (inputs, _, _) in NODES.items():
        parts.append(f'    <{node} name="{node}1" type="float">\n')
        for name, kind, _, _, _ in inputs:
            if name not in GEOMPROPS:
                parts.append(f'      <input name="{name}" type="{kind}" '
                             f'value="{values[node][name]}" />\n')
        parts.append(f'    </{node}>\n')
        parts.append(f'    <output name="{node}_out" type="float" nodename="{node}1" />\n')
    parts.append("  </nodegraph>\n")
    return document("".join(parts), "an example")


def document(body: str, what: str) -> str:
    return ('<?xml version="1.0"?>\n<materialx version="1.39">\n'
            f"  <!-- Gabor and phasor noise, {what}: generated by `gabor snippet --target "
            f"materialx` (gabor-viewer {__version__}); docs/snippet.md -->\n"
            + body + "</materialx>\n")


def generate(scene) -> dict:
    """The folder's files, {relative name: text}, with the scene's parameters as the
    nodedefs' defaults and the example's values (texcoord (0, 0) … (1, 1) spanning the
    scene's view; the 3-D node's position likewise at the slice z)."""
    params = scene.params
    check_mode(params, "materialx")
    flat = defaults(params, scene.size, scene.center, (scene.signal, scene.profile,
                                                        scene.duty), scene.zoom,
                    scene.grid() if scene.tileable else None)
    solid = scene.solid or Solid(params, scene.direction, scene.elevation_min,
                                 scene.elevation_max)
    values = {"gabor_noise2d": flat, "phasor_noise2d": flat,
              "gabor_noise3d": defaults3(solid, scene.size, scene.center, scene.z, scene.zoom)}
    header = (f"// Gabor noise for MaterialX's genglsl and genmsl: generated by `gabor snippet "
              f"--target materialx` (gabor-viewer {__version__})\n"
              "// from shaders/lib/{}; docs/snippet.md\n")
    return {
        "gabor_defs.mtlx": definitions(values),
        "gabor_example.mtlx": example(values),
        "genglsl/gabor_genglsl_impl.mtlx": implementations("genglsl"),
        "genglsl/mx_gabor_noise2d.glsl": header.format("gabor.glsl and gabor_signal.glsl")
                                         + snippet_source(True) + "\n" + GLSL_WRAPPER,
        "genglsl/mx_gabor_noise3d.glsl": header.format("gabor.glsl and gabor3.glsl")
                                         + solid_source() + "\n" + GLSL_WRAPPER3,
        "genmsl/gabor_genmsl_impl.mtlx": implementations("genmsl"),
        "genosl/gabor_genosl_impl.mtlx": implementations("genosl"),
        "genosl/mx_gabor_noise2d.osl": osl_library() + "\n" + OSL_WRAPPER,
        "genosl/mx_gabor_noise3d.osl": shaders.inline("gabor3.osl") + "\n" + OSL_WRAPPER3,
    }
