"""Gabor noise previewer: GLSL shader, headless moderngl renderer and numpy twin."""

__version__ = "0.1.0"

from .params import GaborParams, ParamError, Scene  # noqa: E402
from .api import render, save  # noqa: E402

__all__ = ["GaborParams", "Scene", "ParamError", "render", "save", "__version__"]
