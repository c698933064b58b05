"""The GL backend: the draws of one OpenGL context (viewer.gl.drawing) behind the Backend
interface, so that the composite views are built on them as on the numpy twin's."""

from __future__ import annotations

from ..gl.drawing import GLDrawing
from .backend import Backend


class GLBackend(GLDrawing, Backend):
    """The OpenGL renderer of one context (a headless one, or the preview window's)."""

    name = "gl"
