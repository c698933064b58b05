"""The backend an entry point names, resolved once there and passed down as an object:
``"gl"`` (the process's headless context), ``"numpy"``, or a Backend as it is. The GL
context and moderngl load only when GL is asked for (docs/spec.md §14).
"""

from __future__ import annotations

from .backend import Backend
from .glbackend import GLBackend
from .twin import NumpyBackend

BACKENDS = ("gl", "numpy")

_headless: dict[str, GLBackend] = {}


def headless(gl: str = "auto", fast_path: str = "auto") -> GLBackend:
    """The process's headless GL backend (contexts are slow to make), drawing the noise view
    by `fast_path` (``auto``, ``on``, ``off``: viewer/gl/fastpath.py) from now on.

    One context per process: ``auto`` reuses whichever backend was made first, so that two
    contexts never compete for the GL dispatch (Mesa's EGL and OSMesa share it).
    """
    if gl == "auto" and _headless:
        chosen = next(iter(_headless.values()))
    elif gl not in _headless:
        from ..gl.renderer import GLRenderer  # OpenGL only when asked for

        renderer = GLRenderer(gl)
        chosen = _headless[renderer.backend] = GLBackend(renderer)  # "auto" under what it made
    else:
        chosen = _headless[gl]
    chosen.renderer.fast_path = fast_path
    return chosen


def choose(backend="gl", gl: str = "auto", fast_path: str = "auto") -> Backend:
    """The backend an entry point names: ``"gl"`` (headless, `gl` = auto, egl or osmesa;
    `fast_path` = auto, on, off), ``"numpy"``, or a Backend object as it is; a GL backend
    reads mesh files through viewer.io.mesh."""
    if isinstance(backend, Backend):
        chosen = backend
    elif backend == "numpy":
        chosen = NumpyBackend()
    elif backend == "gl":
        chosen = headless(gl, fast_path)
    else:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if isinstance(chosen, GLBackend):
        chosen.meshes = _load_mesh
    return chosen


def _load_mesh(spec: str):
    """viewer.io.mesh.load_mesh, imported with the first mesh view (docs/spec.md §14)."""
    from ..io.mesh import load_mesh

    return load_mesh(spec)
