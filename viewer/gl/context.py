"""Headless OpenGL 3.3+ contexts for moderngl: EGL first, OSMesa as the fallback.

Each backend states once whether it can work here and why not (``availability``): its
libraries must load. ``create_context("auto")`` tries the available ones, EGL first, and
raises GLUnavailable (naming the Debian packages to install) when none gives a context;
``gabor info`` and the tests' skips read the same statement. ``GABOR_LIBOSMESA`` overrides
OSMesa's library path, as ``GLCONTEXT_LINUX_LIBEGL`` / ``GLCONTEXT_LINUX_LIBGL`` do for EGL.
"""

from __future__ import annotations

import ctypes
import functools
import os
from collections import namedtuple

from ..core.critical import deferred

GL_BACKENDS = ("auto", "egl", "osmesa")
INSTALL_HINT = ("install the system GL libraries (Debian: 'apt-get install libegl1 libgl1' "
                "for EGL, 'libosmesa6' for OSMesa) or use --backend numpy")

# OSMesaCreateContextAttribs keys and values (GL/osmesa.h)
OSMESA_FORMAT, OSMESA_RGBA = 0x22, 0x1908
OSMESA_DEPTH_BITS, OSMESA_STENCIL_BITS = 0x30, 0x31
OSMESA_PROFILE, OSMESA_CORE_PROFILE = 0x33, 0x34
OSMESA_CONTEXT_MAJOR_VERSION, OSMESA_CONTEXT_MINOR_VERSION = 0x36, 0x37
GL_UNSIGNED_BYTE = 0x1401


class GLUnavailable(RuntimeError):
    """No usable OpenGL 3.3 context could be made."""


class _OSMesaLoader:
    """An OSMesa core-profile context from the library at `path`, current on a 1×1 buffer
    kept alive by this object.

    moderngl calls ``load_opengl_function`` for every GL entry point it needs.
    """

    def __init__(self, path: str):
        self.lib = ctypes.CDLL(path)
        self.lib.OSMesaCreateContextAttribs.restype = ctypes.c_void_p
        self.lib.OSMesaCreateContextAttribs.argtypes = [ctypes.POINTER(ctypes.c_int),
                                                        ctypes.c_void_p]
        self.lib.OSMesaMakeCurrent.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int,
                                               ctypes.c_int, ctypes.c_int]
        self.lib.OSMesaGetProcAddress.restype = ctypes.c_void_p
        self.lib.OSMesaGetProcAddress.argtypes = [ctypes.c_char_p]
        self.lib.OSMesaDestroyContext.argtypes = [ctypes.c_void_p]
        attributes = (ctypes.c_int * 13)(
            OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 8,
            OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
            OSMESA_CONTEXT_MINOR_VERSION, 3, 0)
        self.handle = self.lib.OSMesaCreateContextAttribs(attributes, None)
        if not self.handle:
            raise OSError("OSMesaCreateContextAttribs failed")
        self.buffer = ctypes.create_string_buffer(4)
        if not self.lib.OSMesaMakeCurrent(self.handle, self.buffer, GL_UNSIGNED_BYTE, 1, 1):
            raise OSError("OSMesaMakeCurrent failed")

    def __enter__(self):  # moderngl's ``with ctx:`` makes this context current
        if not self.lib.OSMesaMakeCurrent(self.handle, self.buffer, GL_UNSIGNED_BYTE, 1, 1):
            raise OSError("OSMesaMakeCurrent failed")
        return self

    def __exit__(self, *exc):  # stays current, as a standalone context does after creation
        return False

    def load_opengl_function(self, name: str) -> int:
        return self.lib.OSMesaGetProcAddress(name.encode()) or 0

    def release(self):
        if self.handle:
            self.lib.OSMesaDestroyContext(self.handle)
            self.handle = None


def _egl(state: Availability):
    """An EGL context through glcontext's EGL backend, given the library files that
    `availability` loaded: glcontext's own search (``ctypes.util.find_library``, which imports
    tempfile and runs an ldconfig subprocess at every start) is skipped. A glcontext
    without that module gets moderngl's own EGL path."""
    import moderngl

    try:
        from glcontext import egl
    except ImportError:
        return moderngl.create_standalone_context(backend="egl", require=330)
    libegl, libgl = state.libraries
    loader = egl.create_context(mode="standalone", glversion=330, libegl=libegl, libgl=libgl,
                                device_index=int(os.environ.get("GLCONTEXT_DEVICE_INDEX", 0)))
    return moderngl.create_context(standalone=True, require=330, context=loader)


def _osmesa(state: Availability):
    import moderngl

    loader = _OSMesaLoader(state.libraries[0])
    ctx = moderngl.create_context(standalone=True, require=330, context=loader)
    ctx.extra = {"osmesa": loader}  # keep the context and its buffer alive with ctx
    return ctx


_FACTORIES = {"egl": _egl, "osmesa": _osmesa}
LIBRARIES = {  # backend → (environment variable overriding the path, default library names)
    "egl": (("GLCONTEXT_LINUX_LIBEGL", ("libEGL.so.1", "libEGL.so")),
            ("GLCONTEXT_LINUX_LIBGL", ("libGL.so.1", "libGL.so"))),
    # Mesa's soname first; None: ctypes' search (_osmesa_library), only where that fails
    "osmesa": (("GABOR_LIBOSMESA", ("libOSMesa.so.8", None)),),
}


@functools.cache
def _osmesa_library() -> str:
    """OSMesa's library by ctypes' search (it imports tempfile and runs ldconfig: only where
    the soname of LIBRARIES does not load)."""
    import ctypes.util

    return ctypes.util.find_library("OSMesa") or "libOSMesa.so"


class Availability(namedtuple("Availability", "name available why_not libraries",
                              defaults=(None, ()))):
    """Whether a GL backend can work on this machine, and if not, why (one line);
    `libraries`: the files that loaded, in LIBRARIES' order (the backend is made from them)."""

    __slots__ = ()


@functools.cache
def availability(name: str) -> Availability:
    """Whether backend `name` (``egl``, ``osmesa``) has its libraries; stated once per process."""
    loaded = []
    for variable, defaults in LIBRARIES[name]:
        paths = (os.environ[variable],) if os.environ.get(variable) else defaults
        errors = []
        for path in paths:
            path = path or _osmesa_library()
            try:
                ctypes.CDLL(path)
                loaded.append(path)
                break
            except OSError as error:
                errors.append(str(error).splitlines()[0])
        else:
            return Availability(name, False, f"{errors[0]} ({INSTALL_HINTS[name]})")
    return Availability(name, True, libraries=tuple(loaded))


INSTALL_HINTS = {"egl": "Debian: apt-get install libegl1 libgl1",
                 "osmesa": "Debian: apt-get install libosmesa6"}


def create_context(gl: str = "auto") -> tuple:
    """A standalone moderngl context and the name of the backend that made it.

    Raises GLUnavailable with the reasons of every backend tried.
    """
    if gl not in GL_BACKENDS:
        raise ValueError(f"unknown GL backend {gl!r}")
    failures = []
    for name in ("egl", "osmesa") if gl == "auto" else (gl,):
        state = availability(name)
        if not state.available:
            failures.append(f"{name}: {state.why_not}")
            continue
        try:
            with deferred():  # a stop signal waits for the context (and its threads) to exist
                return _FACTORIES[name](state), name
        except Exception as error:  # each library fails in its own way
            failures.append(f"{name}: {_first_line(error)}")
    raise GLUnavailable(f"no usable OpenGL ({'; '.join(failures)}): {INSTALL_HINT}")


def _first_line(error: Exception) -> str:
    return str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__


def current(ctx):
    """Make `ctx` the current context of this thread, and leave it current (a few µs).

    Every standalone context is current from its creation, so one made later (an API call's
    headless context, a second renderer's) takes the calls of the first: its programs,
    buffers and framebuffers drawn in the wrong context give wrong values or a crash. Each
    pass therefore makes its own context current before its GL calls. moderngl's
    ``with ctx:`` is not used: its exit leaves no context current.
    """
    ctx.__enter__()
    return ctx


def describe(ctx) -> dict:
    """Renderer, vendor and version strings of a context."""
    info = ctx.info
    return {"renderer": info["GL_RENDERER"], "vendor": info["GL_VENDOR"],
            "version": info["GL_VERSION"]}
