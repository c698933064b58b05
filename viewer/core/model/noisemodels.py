"""The noise models: one per (generator, dimension) — the 2009 paper's 2-D noise, its solid
(3-D) noise, and Blender's node in 2-D and 3-D (docs/spec.md §2, §11, §12).

A scene names its model once (``model_of``, ``Scene.model``). The model answers what depends
on it — its σ and filtered σ, its numpy twin, whether it is Blender's node — and the layers
above look their own part up by the model's name (viewer.engines.registry.SNIPPETS: the
snippet generator of each model) instead of asking ``generator ==`` and ``dim ==`` again.
"""

from __future__ import annotations

import math


class NoiseModel:
    """A noise model; its subclasses know its statistics.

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

    __slots__ = ("name", "generator", "dim", "section", "twin", "node")

    def __init__(self, name: str, generator: str, dim: int, section: str, twin: str | None,
                 node: bool):
        self.name, self.generator, self.dim, self.section = name, generator, dim, section
        self.twin, self.node = twin, node

    def __repr__(self):
        return f"{type(self).__name__}({self.name!r})"

    def sigma(self, scene) -> float:
        """σ of the scene's noise (closed form)."""
        raise NotImplementedError

    def filtered_sigma(self, scene) -> float:
        """σ of the scene's noise after its pixel filter (closed form)."""
        raise NotImplementedError


class PlaneNoise(NoiseModel):
    """2-D noise (docs/spec.md §2): σ² = Σ weight² σᵢ² over the independent layers."""

    def sigma(self, scene) -> float:
        if not scene.layers:
            return scene.params.sigma
        return math.sqrt(sum(w * w * p.variance for w, p in scene.noises))

    def filtered_sigma(self, scene) -> float:
        from ..l09.filtering import variance  # loaded with the first filtered σ

        return math.sqrt(sum(w * w * float(variance(p, scene.footprint))
                             for w, p in scene.noises))


class SolidNoise(NoiseModel):
    """The slice z of solid noise (docs/spec.md §12): σ of the 3-D noise, the filtered slice's
    from its spectrum."""

    def sigma(self, scene) -> float:
        return scene.solid.sigma

    def filtered_sigma(self, scene) -> float:
        from ..solid.spectrum import filtered_variance  # loaded with the first filtered slice

        return math.sqrt(float(filtered_variance(scene.solid, scene.footprint)))


MODELS = (PlaneNoise("l09-2d", "l09", 2, "docs/spec.md §2", "l09.reference", False),
          SolidNoise("l09-3d", "l09", 3, "docs/spec.md §12", "solid.views", False),
          PlaneNoise("blender-2d", "blender", 2, "docs/spec.md §11", None, True),
          SolidNoise("blender-3d", "blender", 3, "docs/spec.md §11", None, True))
BY_SELECTION = {(model.generator, model.dim): model for model in MODELS}


def model_of(scene) -> NoiseModel:
    """The model a scene draws: its generator at its dimension."""
    return BY_SELECTION[(scene.generator, scene.dim)]
