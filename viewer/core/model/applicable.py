"""Flags a scene would silently ignore (docs/spec.md §5): the one-shot commands refuse them.

`gabor render` and `gabor snippet` draw one scene once, so an explicit flag that this scene
does not use (``--profile`` without ``--signal phasor``, ``--z`` without ``--dim 3``,
``--blender-scale`` without ``--generator blender``, ``--mesh`` outside the mesh views, …) is
a mistake to name, not a setting to drop. The preview window keeps such settings: its
controls can switch to the view, signal, generator or dimension that uses them. Only the
explicit flags count; settings from a preset, a params file or an image stay as they are.
Numpy only, like the rest of the core.
"""

from __future__ import annotations

from .checks import ParamError

MESH_FLAGS = ("mesh", "surface_noise", "mesh_scale", "distance", "shading")
BLENDER_INPUTS = ("blender_scale", "blender_frequency", "blender_anisotropy")


def refusals(given: set, scene) -> list[tuple[str, bool, str]]:
    """(flag key, refused, why) for each rule; `given` the keys of the explicit flags."""
    mesh_view = scene.view in ("mesh", "mesh-uv")
    solid_band = scene.dim == 3 and scene.params.band_limited
    directed = (scene.dim == 3 or mesh_view) and (
        scene.generator == "blender" or scene.params.mode == "anisotropic")
    signal = f"got --signal {scene.signal}"
    rules = [("profile", scene.signal != "phasor", f"applies to --signal phasor only, {signal}"),
             ("duty", scene.signal != "phasor" or scene.profile != "square",
              f"applies to --signal phasor --profile square only, {signal}"
              + (f" --profile {scene.profile}" if scene.signal == "phasor" else "")),
             *((key, scene.generator != "blender", "applies to --generator blender only")
               for key in BLENDER_INPUTS),
             ("dim", mesh_view and scene.dim == 3, "the mesh views draw from solid noise's "
              "stream already (--surface-noise solid slices it by the tangent plane): drop "
              "--dim 3"),
             ("z", scene.dim != 3, "applies to --dim 3 only (the slice's height), got --dim 2"),
             ("direction", not directed, "applies to anisotropic noise at --dim 3 or in the "
              "mesh views only"),
             *((key, not solid_band, "applies to --dim 3 --mode band-limited only")
               for key in ("elevation_min", "elevation_max")),
             *((key, not mesh_view, "applies to --view mesh and --view mesh-uv (--bake-uv) "
               "only") for key in MESH_FLAGS),
             ("signal", mesh_view and scene.signal != "value", "the mesh views draw the "
              "noise's value only (--signal value)")]
    return [(key, key in given and refused, why) for key, refused, why in rules]


def check_applicable(flags: dict, scene) -> None:
    """ParamError naming the first explicit flag (`flags`: key → value, None = not given)
    that `scene` does not use; the message says what it applies to."""
    given = {key for key, value in flags.items() if value is not None}
    for key, refused, why in refusals(given, scene):
        if refused:
            flag = "no-shading" if key == "shading" and not flags[key] else key
            raise ParamError(flag.replace("_", "-"), why)
