"""Gabor noise previewer: GLSL shader, headless moderngl renderer and numpy twin."""

__version__ = "0.1.0"

from .params import GaborParams, Layer, ParamError, Scene  # noqa: E402
from .api import render, render_scene, save  # noqa: E402

__all__ = ["GaborParams", "Layer", "Scene", "ParamError", "render", "render_scene", "save",
           "__version__"]
