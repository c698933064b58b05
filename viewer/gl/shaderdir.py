"""Where the shader sources live: the one place that knows (tests point it elsewhere).

A module of its own, below viewer.gl.shaders (which expands and compiles them) and
viewer.gl.codes (which reads their enum codes), so that neither imports the other.
"""

from __future__ import annotations

import os

LIBRARY, APPLICATION = "lib", "app"  # the portable library users include; the previewer's programs


def shader_dir() -> str:
    """The root of the shader sources — the only place that knows where they live: its
    ``lib/`` holds the portable library (what ``gabor snippet`` ships), its ``app/`` the
    previewer's own programs and fragments.

    Installed from a wheel they are package data, ``viewer/shaders`` (pyproject.toml
    force-includes the top-level folder there); in a checkout or an editable install they
    are the top-level ``shaders/`` beside the package.
    """
    package = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))  # viewer/
    packaged = os.path.join(package, "shaders")  # viewer/shaders (a wheel installs files:
    # importlib.resources would only add its readers' import to every command)
    for candidate in (packaged, os.path.join(os.path.dirname(package), "shaders")):
        if os.path.isfile(os.path.join(candidate, LIBRARY, "gabor.glsl")):
            return candidate
    raise FileNotFoundError(f"shaders/{LIBRARY}/gabor.glsl not found in {packaged} or beside "
                            "the package")


def shader_folders() -> list[str]:
    """The folders a shader name resolves in, in order: the application's, then the library's
    (a name is in one of them)."""
    root = shader_dir()
    return [os.path.join(root, APPLICATION), os.path.join(root, LIBRARY)]


def shader_file(name: str) -> str:
    """The path of shader source `name`: in shader_dir()'s app/ or lib/ (FileNotFoundError
    where in neither)."""
    path = find(name, shader_folders())
    if path is None:
        raise FileNotFoundError(f"shader {name!r} is in neither {' nor '.join(shader_folders())}")
    return path


def find(name: str, folders) -> str | None:
    """The path of `name` in the first of `folders` that holds it, else None."""
    for folder in folders:
        if os.path.isfile(os.path.join(folder, name)):
            return os.path.join(folder, name)
    return None
