"""``gabor snippet --target godot|unity|unreal --out FOLDER``: folders that drop into those
engines (docs/spec.md §5, docs/snippet.md).

Each package calls the same two entry functions, written once in GLSL below and appended to
shaders/lib/gabor.glsl (its parts and gabor_signal.glsl inlined):

    GaborNoise_float(uv, sizePx, offsetPx, k, a, f0, omega0, impulses, mode, seed, f0Min,
                     f0Max, omegaMin, omegaMax, periodX, periodY, cellX, cellY, out n,
                     out value)
    PhasorNoise_float(uv, sizePx, offsetPx, …, omegaMax, profile, duty, out value)

the noise at offsetPx + uv · sizePx px, Shader Graph's Custom Function convention (float
inputs, `out` results, the `_float` suffix). Godot includes the GLSL as it is; Unity and Unreal
get it as HLSL: a Vulkan program calling both functions, through SPIR-V (glslangValidator) and
spirv-cross (viewer.engines.glsl.translate), its entry point, view block and stage variables
cut off, plus `_half` variants for Shader Graph. Pure functions: {relative name: text}.
"""

from __future__ import annotations

import json
import re

from .. import __version__
from ..core.model.checks import ParamError
from ..core.model.settings import PROFILES
from .glsl import literal, snippet_source, translate
from .wgsl import MODES

# the entry functions' scalar inputs after UV, SizePx, OffsetPx: name, GaborParams attribute,
# help (units as docs/snippet.md's table)
INPUTS = (
    ("K", "K", "envelope magnitude"),
    ("A", "a", "envelope width, 1/px"),
    ("F0", "F0", "carrier frequency, cycles/px"),
    ("Omega0", "omega0", "carrier orientation, rad"),
    ("Impulses", "impulses", "mean impulses per cell"),
    ("Mode", "mode", "0 anisotropic, 1 isotropic, 2 band-limited"),
    ("Seed", "seed", "global seed offset, a whole number 0 … 2^24"),
    ("F0Min", "F0_min", "band-limited: lowest frequency, cycles/px"),
    ("F0Max", "F0_max", "band-limited: highest frequency, cycles/px"),
    ("OmegaMin", "omega_min", "band-limited: lowest orientation, rad"),
    ("OmegaMax", "omega_max", "band-limited: highest orientation, rad"),
    ("PeriodX", ("period", 0), "tileable: cells per period in x, a whole number (0: not tiled)"),
    ("PeriodY", ("period", 1), "tileable: cells per period in y, a whole number (0: not tiled)"),
    ("CellX", ("size", 0), "tileable: cell width, px (>= the kernel radius)"),
    ("CellY", ("size", 1), "tileable: cell height, px (>= the kernel radius)"),
)
PHASOR_INPUTS = (("Profile", "0 sine, 1 sawtooth, 2 square"),
                 ("Duty", "the square profile's duty, (0, 1)"))
ARGUMENTS = ", ".join(name for name, _, _ in INPUTS)  # the Custom nodes' input names


def parameter(name: str) -> str:
    """An input's parameter name in the functions: lower camel case (Godot reserves UV …)."""
    return name[0].lower() + name[1:]


SCALARS = ", ".join(f"float {parameter(name)}" for name, _, _ in INPUTS)
PARAMETERS = ", ".join(parameter(name) for name, _, _ in INPUTS)

ENTRY_GLSL = f"""
// ---- the packages' entry functions: the noise at offsetPx + uv * sizePx px ----
GaborParams gaborPackageParams({SCALARS}) {{
    GaborParams g = gaborParams(k, a, f0, omega0, impulses, int(mode), uint(seed));
    g = gaborBandLimits(g, f0Min, f0Max, omegaMin, omegaMax);
    return gaborPeriodic(g, ivec2(int(periodX), int(periodY)), vec2(cellX, cellY));  // 0: Morton
}}

// n: the raw noise; value = clamp(0.5 + 0.5 n / (3 sigma), 0, 1)
void GaborNoise_float(vec2 uv, vec2 sizePx, vec2 offsetPx, {SCALARS},
                      out float n, out float value) {{
    GaborParams g = gaborPackageParams({PARAMETERS});
    vec2 q = (offsetPx + uv * sizePx) / g.cell;
    vec2 cell = floor(q);
    float noise = gaborNoise(q - cell, ivec2(cell), g);  // n is written once: an `out`
    n = noise;
    value = clamp(0.5 + 0.5 * noise / (3.0 * sqrt(gaborVariance(g))), 0.0, 1.0);
}}

// value: phasor noise, the profile of the phase of S (docs/spec.md §10), in [0, 1]
void PhasorNoise_float(vec2 uv, vec2 sizePx, vec2 offsetPx, {SCALARS},
                       float profile, float duty, out float value) {{
    GaborParams g = gaborPackageParams({PARAMETERS});
    vec2 q = (offsetPx + uv * sizePx) / g.cell;
    vec2 cell = floor(q);
    vec2 S = gaborComplex(q - cell, ivec2(cell), g);
    value = gaborSignalDisplay(S, GABOR_SIGNAL_PHASOR, int(profile), duty, g);
}}
"""

# a Vulkan program whose main calls both entry functions with run-time values, so that
# SPIR-V keeps them (and everything they call) for spirv-cross to translate
KEEPER = """
layout(std140, set = 0, binding = 0) uniform GaborInputs { vec4 i[6]; } inputs;
layout(location = 0) out vec4 fragColor;

void main() {
    vec4 a = inputs.i[0], b = inputs.i[1], c = inputs.i[2], d = inputs.i[3], e = inputs.i[4];
    vec4 f = inputs.i[5];
    float n, v, w;
    GaborNoise_float(a.xy, a.zw, b.xy, b.z, b.w, c.x, c.y, c.z, c.w, d.x, d.y, d.z, d.w, e.x,
                     e.y, e.z, e.w, f.x, n, v);
    PhasorNoise_float(a.xy, a.zw, b.xy, b.z, b.w, c.x, c.y, c.z, c.w, d.x, d.y, d.z, d.w, e.x,
                      e.y, e.z, e.w, f.x, f.y, f.z, w);
    fragColor = vec4(n, v, w, 1.0);
}
"""

HALF = """
// Shader Graph's half precision variants: the noise itself is evaluated in float
void GaborNoise_half(half2 uv, half2 sizePx, half2 offsetPx, {half}, out half n,
                     out half value)
{{
    float n32, value32;
    GaborNoise_float(float2(uv), float2(sizePx), float2(offsetPx), {cast}, n32, value32);
    n = half(n32);
    value = half(value32);
}}

void PhasorNoise_half(half2 uv, half2 sizePx, half2 offsetPx, {half}, half profile, half duty,
                      out half value)
{{
    float value32;
    PhasorNoise_float(float2(uv), float2(sizePx), float2(offsetPx), {cast}, float(profile),
                      float(duty), value32);
    value = half(value32);
}}
""".format(half=", ".join(f"half {parameter(name)}" for name, _, _ in INPUTS),
           cast=", ".join(f"float({parameter(name)})" for name, _, _ in INPUTS))

# what spirv-cross writes for the keeper's entry point and interface, cut from the library
CUTS = (r"\ncbuffer GaborInputs : register\(b0\)\n\{.*?\n\};\n",
        r"\nstatic float4 fragColor;\n", r"\nstruct SPIRV_Cross_Output\n\{.*?\n\};\n")


def check(scene):
    if scene.params.mode not in MODES:
        raise ParamError("mode", f"the packages draw {', '.join(MODES)} noise, "
                                 f"got {scene.params.mode!r}")


def glsl_library() -> str:
    """The GLSL library with the entry functions (Godot's .gdshaderinc)."""
    return snippet_source(True) + "\n" + ENTRY_GLSL


def hlsl_library(header: str) -> str:
    """The library and entry functions as HLSL (shader model 5.0), no entry point."""
    text = translate("#version 450\n" + glsl_library() + KEEPER, "hlsl", header)
    text = text[:text.index("\nvoid frag_main()")] + "\n"
    for cut in CUTS:
        text, found = re.subn(cut, "\n", text, count=1, flags=re.S)
        if not found:
            raise RuntimeError(f"spirv-cross's HLSL changed: {cut!r} not found")
    return text + HALF


def values(scene) -> dict:
    """Each input's value for the scene, as GLSL float literals, UV 0 … 1 spanning its view
    (at its zoom: viewer.engines.materialx.view_span); tileable: the scene's grid (else
    periods 0)."""
    from .materialx import view_span

    p = scene.params
    span, corner = view_span(scene.size, scene.center, scene.zoom)
    grid = scene.grid() if scene.tileable else None
    out = {"SizePx": span, "OffsetPx": corner,
           "Profile": PROFILES.index(scene.profile), "Duty": scene.duty}
    for name, key, _ in INPUTS:
        if isinstance(key, tuple):
            out[name] = getattr(grid, key[0])[key[1]] if grid else 0
            continue
        value = getattr(p, key)
        out[name] = MODES.index(value) if isinstance(value, str) else value
    return {k: tuple(literal("float", x) for x in v) if isinstance(v, tuple)
            else literal("float", v) for k, v in out.items()}


def comment_banner(target: str, mark: str = "//") -> str:
    return (f"{mark} Gabor noise for {target}: generated by `gabor snippet --target "
            f"{target.lower()}` (gabor-viewer {__version__})\n"
            f"{mark} from shaders/lib/gabor.glsl; usage: README.md here, docs/snippet.md.\n")


GODOT_SHADER = """\
{banner}// A CanvasItem shader (ColorRect, Sprite2D, TextureRect) drawing the noise over the rect:
// UV 0 … 1 spans size_px px from offset_px, y up as in `gabor render`.
shader_type canvas_item;

#include "res://addons/gabor/gabor.gdshaderinc"

uniform float K : hint_range(0.01, 10.0) = {K};
uniform float a : hint_range(0.001, 1.0) = {A};
uniform float F0 : hint_range(0.0, 0.5) = {F0};
uniform float omega0 : hint_range(-3.1416, 3.1416) = {Omega0};
uniform float impulses : hint_range(1.0, 256.0) = {Impulses};
uniform int mode : hint_enum("anisotropic", "isotropic", "band-limited") = {mode};
uniform int seed = {seed};
uniform float F0_min : hint_range(0.0, 0.5) = {F0Min};
uniform float F0_max : hint_range(0.0, 0.5) = {F0Max};
uniform float omega_min : hint_range(-3.1416, 3.1416) = {OmegaMin};
uniform float omega_max : hint_range(-3.1416, 3.1416) = {OmegaMax};
uniform int period_x = {period_x};  // tileable: cells per period (0: not tiled)
uniform int period_y = {period_y};
uniform float cell_x = {CellX};  // tileable: cell size, px
uniform float cell_y = {CellY};
uniform vec2 size_px = vec2({SizePx[0]}, {SizePx[1]});
uniform vec2 offset_px = vec2({OffsetPx[0]}, {OffsetPx[1]});

void fragment() {{
    float n, v;
    GaborNoise_float(vec2(UV.x, 1.0 - UV.y), size_px, offset_px, K, a, F0, omega0, impulses,
                     float(mode), float(seed), F0_min, F0_max, omega_min, omega_max,
                     float(period_x), float(period_y), cell_x, cell_y, n, v);
    COLOR = vec4(vec3(v), 1.0);
}}
"""

GODOT_NODE = """\
{banner}# The visual shader node "GaborNoise" (Textures/Noise) for Godot 4's shader editor.
@tool
extends VisualShaderNodeCustom
class_name VisualShaderNodeGaborNoise

const INPUTS = {inputs}
const DEFAULTS = {defaults}


func _get_name() -> String:
    return "GaborNoise"


func _get_category() -> String:
    return "Textures/Noise"


func _get_description() -> String:
    return "Gabor noise (gabor-viewer) at offset_px + uv * size_px px: n raw, value in [0, 1]"


func _get_return_icon_type() -> PortType:
    return PORT_TYPE_SCALAR


func _get_input_port_count() -> int:
    return INPUTS.size()


func _get_input_port_name(port: int) -> String:
    return INPUTS[port]


func _get_input_port_type(port: int) -> PortType:
    return PORT_TYPE_VECTOR_2D if port < 3 else PORT_TYPE_SCALAR


func _get_input_port_default_value(port: int) -> Variant:
    return DEFAULTS[port]


func _get_output_port_count() -> int:
    return 2


func _get_output_port_name(port: int) -> String:
    return ["n", "value"][port]


func _get_output_port_type(port: int) -> PortType:
    return PORT_TYPE_SCALAR


func _get_global_code(mode: Shader.Mode) -> String:
    return '#include "res://addons/gabor/gabor.gdshaderinc"\\n'


func _get_code(input_vars: Array[String], output_vars: Array[String], mode: Shader.Mode,
        type: VisualShader.Type) -> String:
    return "GaborNoise_float(%s, %s);" % [", ".join(input_vars), ", ".join(output_vars)]
"""


def readme(title: str, lines: list[str]) -> str:
    return f"# {title}\n\n" + "\n".join(lines) + "\n"


def input_table(scene) -> list[str]:
    v = values(scene)
    rows = ["| input | type | this package's example value | meaning |", "|---|---|---|---|",
            "| UV | float2 | the mesh's UV | where, with SizePx and OffsetPx |",
            f"| SizePx | float2 | {', '.join(v['SizePx'])} | px of the noise per unit of UV |",
            f"| OffsetPx | float2 | {', '.join(v['OffsetPx'])} | px at UV (0, 0) |"]
    rows += [f"| {name} | float | {v[name]} | {text} |" for name, _, text in INPUTS]
    rows += [f"| {name} | float | {v[name]} | phasor only: {text} |"
             for name, text in PHASOR_INPUTS]
    return rows


def godot(scene) -> dict:
    check(scene)
    v = values(scene)
    banner = comment_banner("Godot")
    fields = {**v, "mode": MODES.index(scene.params.mode), "seed": int(scene.params.seed),
              "period_x": int(float(v["PeriodX"])), "period_y": int(float(v["PeriodY"]))}
    defaults = (["Vector2(0, 0)", f"Vector2({v['SizePx'][0]}, {v['SizePx'][1]})",
                 f"Vector2({v['OffsetPx'][0]}, {v['OffsetPx'][1]})"]
                + [v[name] for name, _, _ in INPUTS])
    names = ["uv", "size_px", "offset_px"] + [name.lower() for name, _, _ in INPUTS]
    return {
        "gabor.gdshaderinc": banner + "#define GABOR_QUADS 0  // Godot has no mat2x4\n"
                             + glsl_library(),
        "gabor_noise.gdshader": GODOT_SHADER.format(banner=banner, **fields),
        "visual_shader_node_gabor_noise.gd": GODOT_NODE.format(
            banner=comment_banner("Godot", "#"), inputs=json.dumps(names),
            defaults="[" + ", ".join(defaults) + "]"),
        "README.md": readme("Gabor noise for Godot 4", [
            "Copy this folder to `res://addons/gabor/` (the include paths name it).", "",
            "- `gabor.gdshaderinc`: the library; `#include \"res://addons/gabor/gabor.gdshaderinc\"`",
            "  and call `GaborNoise_float(...)` or `PhasorNoise_float(...)`.",
            "- `gabor_noise.gdshader`: a canvas_item example, the parameters as uniforms.",
            "- `visual_shader_node_gabor_noise.gd`: the visual shader node GaborNoise.", "",
            *input_table(scene)]),
    }


def unity(scene) -> dict:
    check(scene)
    package = {"name": "com.gabor-viewer.gabor-noise", "version": __version__,
               "displayName": "Gabor Noise", "unity": "2021.3",
               "description": "Gabor and phasor noise (sparse convolution) as Shader Graph "
                              "Custom Function nodes: GaborNoise and PhasorNoise (File mode, "
                              "Runtime/GaborNoise.hlsl).",
               "keywords": ["noise", "procedural", "shader graph", "gabor"],
               "license": "MIT"}
    return {
        "package.json": json.dumps(package, indent=2) + "\n",
        "Runtime/GaborNoise.hlsl": hlsl_library(comment_banner("Unity")),
        "README.md": readme("Gabor Noise for Unity Shader Graph", [
            "Add this folder with the Package Manager (Add package from disk: package.json).",
            "In Shader Graph add a Custom Function node, Type File, Source",
            "`Packages/com.gabor-viewer.gabor-noise/Runtime/GaborNoise.hlsl`, Name `GaborNoise`",
            "(or `PhasorNoise`), with these inputs in this order and the outputs N, Value",
            "(float; PhasorNoise: Value only). Precision float or half (`_half` evaluates in",
            "float).", "", *input_table(scene)]),
    }


def unreal(scene) -> dict:
    check(scene)
    return {
        "Gabor.ush": "#pragma once\n" + hlsl_library(comment_banner("Unreal")),
        "README.md": readme("Gabor noise for Unreal Engine (Custom material expression)", [
            "Put `Gabor.ush` in a shader folder your project or plugin maps, e.g. in a",
            "module's StartupModule:",
            "`AddShaderSourceDirectoryMapping(TEXT(\"/Gabor\"), FPaths::Combine(FPaths::ProjectDir(), TEXT(\"Shaders\")));`",
            "then a Custom node: Include File Paths `/Gabor/Gabor.ush`, Output Type Float 1,",
            "inputs named as below, and the code", "",
            "```hlsl", "float N, Value;",
            f"GaborNoise_float(UV, SizePx, OffsetPx, {ARGUMENTS}, N, Value);", "return Value;",
            "```", "", *input_table(scene)]),
    }


PACKAGES = {"godot": godot, "unity": unity, "unreal": unreal}


def generate_package(target: str, scene) -> dict:
    return PACKAGES[target](scene)
