"""The preview window (``gabor preview``): the imgui window and its parts, live refinement,
hot reload. Imports viewer.core, viewer.gl and viewer.io; imgui only where a window opens.

Public names: ``PreviewOptions``, ``run_preview`` (loaded on first use).
"""

__all__ = ["PreviewOptions", "run_preview"]


def __getattr__(name: str):
    if name not in __all__:
        raise AttributeError(f"module 'viewer.preview' has no attribute {name!r}")
    from . import app

    return getattr(app, name)
