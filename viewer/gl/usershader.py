"""User fragment shaders for ``gabor preview --shader FILE.frag``.

A user shader ``#include "gabor.glsl"`` (resolved next to the file, then in the package's
shaders folder) and either defines ``main()`` writing its own ``out vec4``, or Shadertoy's
``void mainImage(out vec4 fragColor, in vec2 fragCoord)``, for which a ``main()`` is added.
The previewer declares the uniforms of Shadertoy (``iResolution``, ``iTime``, ``iTimeDelta``,
``iFrame``, ``iMouse``), of glslViewer (``u_resolution``, ``u_time``, ``u_mouse``) and of the
Gabor parameters and view (docs/uniforms.md, from the table in viewer/gl/uniforms.py), each
unless the shader declares it itself, and helpers such as ``gaborNoiseAt(fragCoord)``
(``shaders/app/user_prelude.glsl``). Compile errors name the user's file and line.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from ..core.model.scene import Scene
from . import shaders
from .quad import FullscreenPass, Target
from .shaders import ShaderError, Source, expand
from .uniforms import Inputs, declarations, frame_uniforms, scene_uniforms

DEFAULT_VERSION = "#version 330 core"
PRELUDE, HELPERS = "user_prelude.glsl", "user_helpers.glsl"
GLES_PRECISION = "#ifdef GL_ES\nprecision highp float;\nprecision highp int;\n#endif"
MAIN_IMAGE_ADAPTER = """out vec4 gaborFragColor;
void main() {
    vec4 color = vec4(0.0, 0.0, 0.0, 1.0);
    mainImage(color, gl_FragCoord.xy);
    gaborFragColor = color;
}"""
VERSION = re.compile(r"^[ \t]*#[ \t]*version\b.*$", re.MULTILINE)
LINE_MARKER = re.compile(r"^#line (\d+) (\d+)$", re.MULTILINE)
UNIFORM = re.compile(r"\buniform\b([^;{]*);")
DECLARED_NAME = re.compile(r"(\w+)\s*(?:\[[^\]]*\])?\s*(?:,|$)")
TIME_NAMES = re.compile(r"\b(iTime|u_time|iTimeDelta|iFrame)\b")


def declared_uniforms(text: str) -> set[str]:
    """Names of the uniforms that GLSL text declares (``uniform vec2 a, b[2];`` → a, b)."""
    names = set()
    for declaration in UNIFORM.findall(_strip_comments(text)):
        names.update(DECLARED_NAME.findall(declaration.strip()))
    return names


def _strip_comments(text: str) -> str:
    return re.sub(r"//[^\n]*|/\*.*?\*/", " ", text, flags=re.DOTALL)


class UserSource(Source):
    """A wrapped user shader: its GLSL text and files, and whether it reads a time uniform."""

    def __init__(self, text: str, files: list[str], animated: bool = False):
        super().__init__(text, files)
        self.animated = animated


def wrap(path: Path) -> UserSource:
    """The user shader at `path` as the previewer compiles it, with ``#line`` file indices.

    Order: the shader's ``#version`` (default 330 core), the previewer's uniforms it does not
    declare, user_prelude.glsl, the shader, user_helpers.glsl, and a ``main()`` calling
    ``mainImage`` where the shader has none. Raises ShaderError for an unreadable
    file, a missing include, or a shader with neither entry point.
    """
    path = Path(path)
    user = expand(path)
    code = _strip_comments(user.text)
    has_main = re.search(r"\bvoid\s+main\s*\(", code) is not None
    if not has_main and re.search(r"\bmainImage\s*\(", code) is None:
        raise ShaderError(f"{path.name}: defines neither main() nor "
                          "mainImage(out vec4 fragColor, in vec2 fragCoord)")
    version = VERSION.search(user.text)
    body = VERSION.sub("", user.text, count=1) if version else user.text
    declared = declared_uniforms(body)
    uniforms = declarations(user=True, skip=declared)
    # The user's file keeps index 0: Mesa reports undeclared identifiers as source 0,
    # whichever #line index is in force, so they land on the file most likely at fault.
    files = list(user.files)
    texts = [_append(files, Source(f"#line 1 0\n{uniforms}", ["<previewer uniforms>"])),
             _append(files, expand(shaders.shader_file(PRELUDE))), body,
             _append(files, expand(shaders.shader_file(HELPERS)))]
    if not has_main:
        texts.append(_append(files, Source(f"#line 1 0\n{MAIN_IMAGE_ADAPTER}",
                                           ["<mainImage adapter>"])))
    head = [version.group(0).strip() if version else DEFAULT_VERSION, GLES_PRECISION]
    return UserSource(text="\n".join(head + texts), files=files,
                      animated=TIME_NAMES.search(code) is not None)


def _append(files: list[str], source: Source) -> str:
    """Add `source`'s files to `files`; its text with ``#line`` indices renumbered to match."""
    offset = len(files)
    files.extend(source.files)
    return LINE_MARKER.sub(lambda m: f"#line {m.group(1)} {int(m.group(2)) + offset}",
                           source.text)


class UserShader:
    """A compiled user shader that renders a scene's frame into RGB rows.

    Parameters
    ----------
    ctx : moderngl.Context
    path : Path
        The fragment shader.
    """

    def __init__(self, ctx, path: Path):
        self.ctx, self.path = ctx, Path(path)
        self.source = wrap(self.path)
        self.quad = FullscreenPass(ctx, self.source)
        self.program = self.quad.program
        self.animated = self.source.animated
        self._target = None

    @property
    def files(self) -> list[Path]:
        """The files the shader is made of (to watch for changes), each once."""
        return list(dict.fromkeys(Path(f) for f in self.source.files if os.path.isfile(f)))

    def render_rows(self, scene: Scene, first: int, stop: int, inputs: Inputs) -> np.ndarray:
        """Rows ``first … stop − 1`` of the W×H image, uint8, shape (stop − first, W, 3).

        ``gl_FragCoord`` is the pixel of the whole image (origin bottom left), whichever rows
        are drawn, so rows drawn separately agree with one draw of the whole image.
        """
        width, height = scene.size
        self._set_uniforms(scene, inputs)
        target = self._target_of(width, height)
        bottom = height - stop  # GL rows count from the bottom
        self.quad.draw((0, bottom, width, stop - first), target.framebuffer)
        data = target.read((0, bottom, width, stop - first), components=3, dtype="f1")
        return np.frombuffer(data, np.uint8).reshape(stop - first, width, 3)[::-1]

    def _set_uniforms(self, scene: Scene, inputs: Inputs):
        self.quad.set({**scene_uniforms(scene), **frame_uniforms(scene, inputs)})

    def _target_of(self, width: int, height: int) -> Target:
        if self._target is None or self._target.size != (width, height):
            self._release_target()
            self._target = Target(self.ctx, (width, height), dtype="f1")
        return self._target

    def _release_target(self):
        if self._target is not None:
            self._target.release()
            self._target = None

    def release(self):
        self._release_target()
        self.quad.release()
