"""The noise models (viewer.core.model.noisemodels): one per generator and dimension, and
each layer's registry has an entry for every model."""

from __future__ import annotations

import pytest

from viewer.core import Scene
from viewer.core.model.noisemodels import MODELS, model_of
from viewer.core.model.settings import BY_KEY


def test_every_generator_and_dimension_has_one_model():
    selections = {(m.generator, m.dim) for m in MODELS}
    assert len(selections) == len(MODELS)
    assert selections == {(g, d) for g in BY_KEY["generator"].choices
                          for d in range(BY_KEY["dim"].low, BY_KEY["dim"].high + 1)}


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.name)
def test_each_model_has_a_snippet_that_draws_its_noise(model):
    """The registry picks the generator by the model: each model's entry point calls its
    own noise (the paper's 2-D or 3-D noise, the node at its Orientation 2D or 3D)."""
    from viewer.engines.registry import SNIPPETS, generate

    assert set(SNIPPETS) == {m.name for m in MODELS}
    scene = Scene(generator=model.generator, dim=model.dim)
    assert model_of(scene) == model
    entry = generate("glsl330", scene).split("void main")[-1]
    calls = {"l09-2d": "gaborNoise(", "l09-3d": "gaborNoise3(",
             "blender-2d": "BLENDER_ORIENTATION)", "blender-3d": "BLENDER_DIRECTION_X"}
    assert [name for name, call in calls.items() if call in entry] == [model.name]
