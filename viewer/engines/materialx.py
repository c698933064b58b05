"""``gabor snippet --target materialx --out FOLDER``: a MaterialX node library of Gabor and
phasor noise (docs/spec.md §5, docs/snippet.md): the nodedefs ND_gabor_noise2d_float and
ND_phasor_noise2d_float, their implementations for genglsl (shaders/lib/gabor.glsl inlined, as
every GLSL target), genmsl (the same GLSL source, as MaterialX's own library does) and genosl
(shaders/lib/gabor.osl), and an example document with a node of each kind set to the flags'
values. Pure functions: the folder's files as {relative name: text}.
"""

from __future__ import annotations

from .. import __version__
from ..core.model.checks import ParamError
from ..core.model.params import GaborParams
from .glsl import literal, snippet_source
from .osl import library as osl_library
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
PHASOR_INPUTS = (
    ("profile", "integer", None, None, "0 sine, 1 sawtooth, 2 square"),
    ("duty", "float", None, (0.0, 1.0), "the square profile's duty"),
)
NODES = {  # node name → (its extra inputs, what `out` is)
    "gabor_noise2d": ((), "v = clamp(0.5 + 0.5 N / (3 sigma), 0, 1) (docs/spec.md §2)"),
    "phasor_noise2d": (PHASOR_INPUTS, "the phasor profile of the phase of S, in [0, 1] "
                                      "(docs/spec.md §10)"),
}
TARGETS = ("genglsl", "genosl", "genmsl")

GLSL_WRAPPER = """
// the MaterialX nodes' functions: the noise at offset + texcoord * pixelsize px
GaborParams mx_gabor_params(float K, float a, float F0, float omega0, float impulses, int mode,
                            int seed, float F0min, float F0max, float omegamin, float omegamax)
{
    GaborParams g = gaborParams(K, a, F0, omega0, impulses, mode, uint(seed));
    return gaborBandLimits(g, F0min, F0max, omegamin, omegamax);
}

void mx_gabor_noise2d_float(vec2 texcoord, vec2 pixelsize, vec2 offset, float K, float a,
                            float F0, float omega0, float impulses, int mode, int seed,
                            float F0min, float F0max, float omegamin, float omegamax,
                            out float result)
{
    GaborParams g = mx_gabor_params(K, a, F0, omega0, impulses, mode, seed, F0min, F0max,
                                    omegamin, omegamax);
    vec2 q = (offset + texcoord * pixelsize) / g.cell;
    vec2 cell = floor(q);
    float N = gaborNoise(q - cell, ivec2(cell), g);
    result = clamp(0.5 + 0.5 * N / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);
}

void mx_phasor_noise2d_float(vec2 texcoord, vec2 pixelsize, vec2 offset, float K, float a,
                             float F0, float omega0, float impulses, int mode, int seed,
                             float F0min, float F0max, float omegamin, float omegamax,
                             int profile, float duty, out float result)
{
    GaborParams g = mx_gabor_params(K, a, F0, omega0, impulses, mode, seed, F0min, F0max,
                                    omegamin, omegamax);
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
                     output GaborParams g)
{
    gaborParams(K, a, F0, omega0, impulses, mode, seed, g);
    gaborBandLimits(g, F0min, F0max, omegamin, omegamax);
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
                            output float result)
{
    GaborParams g;
    mx_gabor_params(K, a, F0, omega0, impulses, mode, seed, F0min, F0max, omegamin, omegamax,
                    g);
    vector q; int ci, cj;
    mx_gabor_point(texcoord, pixelsize, offset, g, q, ci, cj);
    float n = gaborNoise(q, ci, cj, g);
    result = clamp(0.5 + 0.5 * n / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);
}

void mx_phasor_noise2d_float(vector2 texcoord, vector2 pixelsize, vector2 offset, float K,
                             float a, float F0, float omega0, float impulses, int mode,
                             int seed, float F0min, float F0max, float omegamin,
                             float omegamax, int profile, float duty, output float result)
{
    GaborParams g;
    mx_gabor_params(K, a, F0, omega0, impulses, mode, seed, F0min, F0max, omegamin, omegamax,
                    g);
    vector q; int ci, cj;
    mx_gabor_point(texcoord, pixelsize, offset, g, q, ci, cj);
    vector S = gaborComplex(q, ci, cj, g);
    result = gaborSignalDisplay(S, GABOR_SIGNAL_PHASOR, profile, duty, g);
}
"""


def view_span(size, center, zoom: float = 1.0) -> tuple:
    """The noise px that a view of `size` output px centred on `center` at `zoom` (output px
    per noise px) spans, and its lower left corner: UV / texcoord (0, 0) … (1, 1) over it."""
    span = (size[0] / zoom, size[1] / zoom)
    return span, (center[0] - span[0] / 2, center[1] - span[1] / 2)


def defaults(params: GaborParams, size=(512, 512), center=(0.0, 0.0),
             signal=("value", "sine", 0.5), zoom: float = 1.0) -> dict:
    """Each input's value (MaterialX text) for `params` over a view of `size` px centred on
    `center` at `zoom`, texcoord (0, 0) … (1, 1) spanning it."""
    span, corner = view_span(size, center, zoom)
    values = {"pixelsize": f"{span[0]:.17g}, {span[1]:.17g}",
              "offset": f"{corner[0]:.17g}, {corner[1]:.17g}",
              "profile": str(("sine", "sawtooth", "square").index(signal[1])),
              "duty": literal("float", signal[2])}
    for name, kind, key, _, _ in INPUTS:
        if key is None:
            continue
        value = getattr(params, key)
        if kind == "integer":
            word = MODES.index(value) if isinstance(value, str) else int(value) % 2**32
            values[name] = str(word - 2**32 if word >= 2**31 else word)
        else:
            values[name] = literal("float", value)
    return values


def xml_input(name, kind, value, ui=None, text=None, enum=None) -> str:
    extra = "" if value is None else f' value="{value}"'
    if name == "texcoord":
        extra = ' defaultgeomprop="UV0"'
    if ui:
        extra += f' uimin="{ui[0]:g}" uimax="{ui[1]:g}"'
    if enum:
        extra += f' enum="{enum[0]}" enumvalues="{enum[1]}"'
    if text:
        extra += f' doc="{text}"'
    return f'    <input name="{name}" type="{kind}"{extra} />\n'


ENUMS = {"mode": ("anisotropic,isotropic,band-limited", "0,1,2"),
         "profile": ("sine,sawtooth,square", "0,1,2")}


def definitions(values: dict) -> str:
    parts = []
    for node, (extra, meaning) in NODES.items():
        parts.append(f'  <nodedef name="ND_{node}_float" node="{node}" nodegroup="procedural2d" '
                     f'doc="Gabor noise (gabor-viewer): out = {meaning}">\n')
        for name, kind, _, ui, text in INPUTS + extra:
            parts.append(xml_input(name, kind, values[name] if name != "texcoord" else None,
                                   ui, text, ENUMS.get(name)))
        parts.append('    <output name="out" type="float" default="0.0" />\n  </nodedef>\n')
    return document("".join(parts), "nodedefs")


def implementations(target: str) -> str:
    # relative to the library's folder, which the host puts on its source search path
    source = {"genglsl": "genglsl/mx_gabor_noise2d.glsl", "genosl": "genosl/mx_gabor_noise2d.osl",
              "genmsl": "genglsl/mx_gabor_noise2d.glsl"}[target]
    rows = "".join(f'  <implementation name="IM_{node}_float_{target}" nodedef="ND_{node}_float" '
                   f'file="{source}" function="mx_{node}_float" target="{target}" />\n'
                   for node in NODES)
    return document(rows, f"{target} implementations")


def example(values: dict) -> str:
    """A nodegraph with one node of each kind, the flags' values set, each to an output."""
    parts = ['  <nodegraph name="NG_gabor_example">\n']
    for node, (extra, _) in NODES.items():
        parts.append(f'    <{node} name="{node}1" type="float">\n')
        for name, kind, _, _, _ in INPUTS[1:] + extra:
            parts.append(f'      <input name="{name}" type="{kind}" value="{values[name]}" />\n')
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
    scene's view)."""
    params = scene.params
    if params.mode not in MODES:
        raise ParamError("mode", f"the materialx target draws {', '.join(MODES)} noise, "
                                 f"got {params.mode!r}")
    if scene.tileable:
        raise ParamError("tileable", "the materialx nodes draw the Morton grid only "
                                     "(docs/snippet.md)")
    values = defaults(params, scene.size, scene.center, (scene.signal, scene.profile,
                                                          scene.duty), scene.zoom)
    header = (f"// Gabor noise for MaterialX's genglsl and genmsl: generated by `gabor snippet "
              f"--target materialx` (gabor-viewer {__version__})\n"
              "// from shaders/lib/gabor.glsl and gabor_signal.glsl; docs/snippet.md\n")
    return {
        "gabor_defs.mtlx": definitions(values),
        "gabor_example.mtlx": example(values),
        "genglsl/gabor_genglsl_impl.mtlx": implementations("genglsl"),
        "genglsl/mx_gabor_noise2d.glsl": header + snippet_source(True) + "\n" + GLSL_WRAPPER,
        "genmsl/gabor_genmsl_impl.mtlx": implementations("genmsl"),
        "genosl/gabor_genosl_impl.mtlx": implementations("genosl"),
        "genosl/mx_gabor_noise2d.osl": osl_library() + "\n" + OSL_WRAPPER,
    }
