"""The snippet generator of each noise model (viewer.core.model.noisemodels): ``gabor
snippet`` asks the scene's model, not its generator and dimension."""

from __future__ import annotations

from ..core.model.noisemodels import model_of


def _l09_2d(target: str, scene) -> str:
    from .glsl import generate

    return generate(target, scene.params, scene.grid() if scene.tileable else None,
                    (scene.signal, scene.profile, scene.duty))


def _l09_3d(target: str, scene) -> str:
    from .solid import generate3

    return generate3(target, scene.solid, scene.z)  # the slice z (docs/spec.md §12)


def _blender(target: str, scene) -> str:
    from .blender import generate

    return generate(target, scene.blender, scene.signal)


# the snippet generator of each noise model (viewer.core.model.noisemodels); each module
# loads with the first snippet of its model
SNIPPETS = {"l09-2d": _l09_2d, "l09-3d": _l09_3d, "blender-2d": _blender, "blender-3d": _blender}


def generate(target: str, scene) -> str:
    """The complete program of `target` drawing `scene`'s noise, by its model."""
    return SNIPPETS[model_of(scene).name](target, scene)
