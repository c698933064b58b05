"""Gabor noise previewer: GLSL shader, headless moderngl renderer and numpy twin.

The package's face. Its public names load on first use (PEP 562), so ``import viewer`` costs
nothing and a command imports only the layers it needs:

- ``GaborParams``, ``Layer``, ``Scene``, ``ParamError`` — from viewer.core (numpy only);
- ``render``, ``render_scene``, ``save``, ``fit_exemplar`` — from viewer.api.

The layers: viewer.core (numbers), viewer.gl (OpenGL), viewer.io (files), viewer.pipeline
(the render pipeline), viewer.preview (the window); viewer.api, viewer.cli and viewer.bench on
top (docs/spec.md §6).
"""

__version__ = "0.1.0"

_PUBLIC = {"GaborParams": "viewer.core", "Layer": "viewer.core", "Scene": "viewer.core",
           "ParamError": "viewer.core", "render": "viewer.api", "render_scene": "viewer.api",
           "save": "viewer.api", "fit_exemplar": "viewer.api"}

__all__ = [*_PUBLIC, "__version__"]


def __getattr__(name: str):
    if name not in _PUBLIC:
        raise AttributeError(f"module 'viewer' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(_PUBLIC[name]), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(__all__)
