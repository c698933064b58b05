"""The noise models: one per (generator, dimension) — the 2009 paper's 2-D noise, its solid
(3-D) noise, and Blender's node in 2-D and 3-D (docs/spec.md §2, §11, §12).

A scene names its model once (``model_of``); the layers above look their part up by the
model's name in registries of their own (viewer.engines.SNIPPETS: the snippet generator of
each model) instead of asking ``generator ==`` and ``dim ==`` again.
"""

from __future__ import annotations

from .frozen import Frozen, frozen


@frozen
class NoiseModel(Frozen):
    """A noise model: its registry name, the generator and dimension that select it, and
    the spec section that defines it."""

    name: str
    generator: str
    dim: int
    section: str


MODELS = (NoiseModel("l09-2d", "l09", 2, "docs/spec.md §2"),
          NoiseModel("l09-3d", "l09", 3, "docs/spec.md §12"),
          NoiseModel("blender-2d", "blender", 2, "docs/spec.md §11"),
          NoiseModel("blender-3d", "blender", 3, "docs/spec.md §11"))
BY_SELECTION = {(model.generator, model.dim): model for model in MODELS}


def model_of(scene) -> NoiseModel:
    """The model a scene draws: its generator at its dimension."""
    return BY_SELECTION[(scene.generator, scene.dim)]
