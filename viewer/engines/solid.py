"""``gabor snippet --dim 3``: solid noise for other engines (docs/spec.md §12, §5).

The program holds shaders/lib/gabor.glsl and shaders/lib/gabor3.glsl (its ``#include`` inlined) and an
example entry point drawing the slice z = GABOR_SLICE_Z px of solid noise at --zoom; the view
centre comes in as in the 2-D targets (integer cell + fraction), the slice's height as a
parameter (absolute px: exact for |z| up to ~1e5). hlsl and msl are the vulkan target
translated by viewer.engines.glsl. Imports viewer.engines.glsl, never the other way round.
"""

from __future__ import annotations

from ..core.solid.params import Solid
from ..gl import shaders
from . import glsl as snippet

# the 3-D rows of the parameter block: name, type, value of the Solid; by their place the
# vulkan specialization ids 15 … 18 (band-limited elevations 19, 20)
SOLID_PARAMETERS = (
    ("GABOR_DIRECTION_X", "float", lambda s, z: s.unit[0]),
    ("GABOR_DIRECTION_Y", "float", lambda s, z: s.unit[1]),
    ("GABOR_DIRECTION_Z", "float", lambda s, z: s.unit[2]),
    ("GABOR_SLICE_Z", "float", lambda s, z: z),
)
ELEVATION_PARAMETERS = (
    ("GABOR_ELEVATION_MIN", "float", lambda s, z: s.elevation_min),
    ("GABOR_ELEVATION_MAX", "float", lambda s, z: s.elevation_max),
)

EVALUATE3 = """\
    Gabor3Params g = gabor3Params(GABOR_K, GABOR_A, GABOR_F0,
                                  vec3(GABOR_DIRECTION_X, GABOR_DIRECTION_Y, GABOR_DIRECTION_Z),
                                  GABOR_IMPULSES, GABOR_NOISE_MODE, GABOR_SEED);
{options}    float N = gaborNoise3(vec3({q}, GABOR_SLICE_Z / g.radius), ivec3({cell}, 0), g);
    float v = clamp(0.5 + 0.5 * N / (3.0 * sqrt(gabor3Variance(g))), 0.0, 1.0);"""
BAND_LIMITS3 = ("    g = gabor3BandLimits(g, GABOR_F0_MIN, GABOR_F0_MAX, GABOR_OMEGA_MIN, "
                "GABOR_OMEGA_MAX,\n                         GABOR_ELEVATION_MIN, "
                "GABOR_ELEVATION_MAX);\n")


def solid_source() -> str:
    """gabor.glsl (its parts inlined) followed by gabor3.glsl, whose #include of the first
    becomes a comment."""
    seen: set = set()
    return snippet.snippet_source(seen=seen) + "\n\n" + shaders.inline("gabor3.glsl", seen)


def generate3(target: str, solid: Solid, z: float = 0.0, zoom: float = 1.0) -> str:
    """The complete program of `target` drawing the slice z (px) of `solid` at `zoom` (output
    px per noise px: GABOR_ZOOM, as viewer.engines.glsl.zoom_block)."""
    snippet.check_target(target)
    if target in ("hlsl", "msl"):
        return snippet.translate(generate3("vulkan", solid, z, zoom), target)
    entry, q, cell = snippet.ENTRIES[target]
    options = BAND_LIMITS3 if solid.params.band_limited else ""
    q = snippet.zoomed(q, zoom).replace("g.cell", "g.radius")
    evaluate = EVALUATE3.format(q=q, cell=cell, options=options)
    vulkan = target == "vulkan"
    return snippet.program(target, snippet.banner(target), solid_source(),
                           f"the slice z = GABOR_SLICE_Z of `gabor render --dim 3` at zoom "
                           f"{zoom:g}", parameter_block3(solid, z, specialization=vulkan)
                           + snippet.zoom_block(zoom, vulkan), entry.format(evaluate=evaluate))


def parameter_block3(solid: Solid, z: float, specialization: bool = False) -> str:
    """viewer.engines.glsl's parameter block plus the direction (normalised), the slice's
    height and the band-limited elevations."""
    rows = list(SOLID_PARAMETERS) + (list(ELEVATION_PARAMETERS) if solid.params.band_limited
                                     else [])
    lines = [snippet.parameter_block(solid.params, specialization=specialization).rstrip("\n"),
             f"// solid noise: direction (normalised), the slice z = {z:g} px; derived "
             f"(viewer/core/solid/params.py): sigma {solid.sigma:.6g}"]
    for index, (name, kind, value) in enumerate(rows, start=15):
        text = snippet.literal(kind, value(solid, z))
        lines.append(f"layout(constant_id = {index}) const {kind} {name} = {text};"
                     if specialization else f"#define {name} {text}")
    return "\n".join(lines) + "\n"
