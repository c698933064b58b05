"""The snippet generator of each noise model (viewer.core.model.noisemodels): ``gabor
snippet`` asks the scene's model, not its generator and dimension."""

from __future__ import annotations

from ..core.model.checks import ParamError
from ..core.model.noisemodels import model_of
from .targets import FOLDERS, PORTS


def _l09_2d(target: str, scene) -> str:
    grid = scene.grid() if scene.tileable else None
    signal = (scene.signal, scene.profile, scene.duty)
    width = scene.filter_width if scene.filter else None
    if target in PORTS:  # a port of its own: viewer.engines.wgsl, viewer.engines.osl
        import importlib

        port = importlib.import_module(f"{__package__}.{target}")
        if target == "osl":  # filtered from Coordinate's derivatives: the default of `filtered`
            return port.generate(scene.params, grid, signal, scene.filter, scene.filter_width,
                                 scene.zoom)
        return port.generate(scene.params, grid, signal, width, scene.zoom)
    from .glsl import generate

    return generate(target, scene.params, grid, signal, scene.zoom, width)


def _l09_3d(target: str, scene) -> str:
    if target == "wgsl":
        from .wgsl import generate3

        return generate3(scene.solid, scene.z, scene.zoom,
                         scene.filter_width if scene.filter else None)
    if target == "osl":
        from .osl import generate3 as osl3

        return osl3(scene.solid, scene.z, scene.zoom)
    from .solid import generate3

    return generate3(target, scene.solid, scene.z, scene.zoom)  # the slice z (docs/spec.md §12)


def _blender(target: str, scene) -> str:
    if target == "wgsl":
        from .wgsl import generate_blender

        return generate_blender(scene.blender, scene.signal)
    if target == "osl":
        from .osl import generate_blender as osl_node

        return osl_node(scene.blender)
    from .blender import generate

    return generate(target, scene.blender, scene.signal)


# the snippet generator of each noise model (viewer.core.model.noisemodels); each module
# loads with the first snippet of its model
SNIPPETS = {"l09-2d": _l09_2d, "l09-3d": _l09_3d, "blender-2d": _blender, "blender-3d": _blender}


GLSL_TARGETS = ("glsl330", "gles300", "vulkan", "shadertoy", "hlsl", "msl")  # from gabor.glsl
# the targets whose snippet draws the filtered noise of --filter, and of which noise models
# (docs/snippet.md)
FILTERED = {"wgsl": ("l09-2d", "l09-3d"), "osl": ("l09-2d",),
            **{name: ("l09-2d",) for name in GLSL_TARGETS}}
# the ports whose kernels are truncated at the radius (wgsl draws the window itself)
TRUNCATED = ("osl", "materialx", "godot", "unity", "unreal")


def check_covered(target: str, scene) -> str:
    """The scene's noise model, or ParamError where `target` is a port that lacks it or the
    filter the scene asks for."""
    model = model_of(scene).name
    if scene.filter and model not in FILTERED.get(target, ()):
        offers = "; ".join(f"--target {name} of the {', '.join(models)} noise"
                           for name, models in FILTERED.items() if name not in GLSL_TARGETS)
        offers += f"; the GLSL targets ({', '.join(GLSL_TARGETS)}) of the l09-2d noise"
        raise ParamError("filter", f"the {target} snippet of the {model} noise draws it "
                                   f"unfiltered; filtered: {offers} (docs/snippet.md)")
    covered = PORTS.get(target)
    if target in TRUNCATED and scene.params.kernel_window != "truncated":
        raise ParamError("kernel-window", f"the {target} snippet truncates the kernels at the "
                                          "radius: truncated only (docs/snippet.md)")
    if covered is not None and model not in covered:
        raise ParamError("target", f"{target} covers the {', '.join(covered)} noise, the "
                                   f"scene's is {model} (docs/snippet.md)")
    return model


# where each target's entry point for Blender's node takes its zoom from
NODE_ZOOM = {"shadertoy": "the canvas: iResolution.y output px per unit of Vector",
             "osl": "the host: scale the Coordinate (the node's Vector) there",
             "wgsl": "the host's view block, BlenderView.zoom: set {zoom:g} there"}
NODE_ZOOM_DEFAULT = "the host's view block, viewZoom: set {zoom:g} there"


def check_zoom(scene, target: str) -> None:
    """ParamError where the noise is Blender's node and the scene's zoom (--zoom or a params
    file's) is not the node's default frame, the unit square over the height (zoom = H px):
    the `target`'s entry point takes the zoom from its host (NODE_ZOOM), as its centre. The
    l09 targets bake any zoom (GABOR_ZOOM, the osl shader's zoom, the folders' view span)."""
    unit = float(scene.height)
    if model_of(scene).name.startswith("blender") and scene.zoom != unit:
        source = NODE_ZOOM.get(target, NODE_ZOOM_DEFAULT).format(zoom=scene.zoom)
        raise ParamError("zoom", f"Blender's node in {target} takes its zoom from {source}; "
                                 f"--zoom {unit:g} (the unit square over the height) writes "
                                 "the snippet (docs/snippet.md)")


def generate(target: str, scene) -> str:
    """The complete program of `target` drawing `scene`'s noise, by its model."""
    if target in FOLDERS:
        raise ParamError("out", f"the {target} target writes a folder: give --out FOLDER")
    return SNIPPETS[check_covered(target, scene)](target, scene)


def generate_folder(target: str, scene) -> dict:
    """The files of a folder target ({relative name: text}) for `scene`."""
    import importlib

    check_covered(target, scene)
    if target == "materialx":
        return importlib.import_module(f"{__package__}.materialx").generate(scene)
    return importlib.import_module(f"{__package__}.packages").generate_package(target, scene)
