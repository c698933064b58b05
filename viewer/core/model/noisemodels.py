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
    """A noise model.

    Attributes
    ----------
    name : str
        Its name in the layers' registries.
    generator, dim : str, int
        The scene settings that select it.
    section : str
        The specification's section that defines it.
    twin : str or None
        The core module (under viewer.core) whose ``render(scene, rows)`` is its numpy twin
        of the flat views; None where the model draws through its own bands (``node``).
    node : bool
        Blender's node: its outputs are display values in [0, 1], drawn in bands by the
        node's own pass, in Blender's unit square; the paper's closed forms (σ, spectra, the
        analytic filter) and the plane and mesh views do not apply.
    """

    name: str
    generator: str
    dim: int
    section: str
    twin: str | None
    node: bool


MODELS = (NoiseModel("l09-2d", "l09", 2, "docs/spec.md §2", "l09.reference", False),
          NoiseModel("l09-3d", "l09", 3, "docs/spec.md §12", "solid.views", False),
          NoiseModel("blender-2d", "blender", 2, "docs/spec.md §11", None, True),
          NoiseModel("blender-3d", "blender", 3, "docs/spec.md §11", None, True))
BY_SELECTION = {(model.generator, model.dim): model for model in MODELS}


def model_of(scene) -> NoiseModel:
    """The model a scene draws: its generator at its dimension."""
    return BY_SELECTION[(scene.generator, scene.dim)]
