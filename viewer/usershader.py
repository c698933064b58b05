"""User fragment shaders for ``gabor preview --shader FILE.frag``.

A user shader ``#include "gabor.glsl"`` (resolved next to the file, then in the package's
shaders folder) and either defines ``main()`` writing its own ``out vec4``, or Shadertoy's
``void mainImage(out vec4 fragColor, in vec2 fragCoord)``, for which a ``main()`` is added.
The previewer declares the uniforms of Shadertoy (``iResolution``, ``iTime``, ``iTimeDelta``,
``iFrame``, ``iMouse``), of glslViewer (``u_resolution``, ``u_time``, ``u_mouse``) and of the
Gabor parameters and view (``u_K`` … ``u_pxPerPixel``, as in render.frag), each unless the
shader declares it itself, and helpers such as ``gaborNoiseAt(fragCoord)``
(``shaders/user_prelude.glsl``). Compile errors name the user's file and line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .params import Scene
from .renderer import scene_uniforms, set_uniforms
from .shaders import ShaderError, Source, expand, link, shader_dir

DEFAULT_VERSION = "#version 330 core"
PRELUDE, HELPERS = "user_prelude.glsl", "user_helpers.glsl"
GLES_PRECISION = "#ifdef GL_ES\nprecision highp float;\nprecision highp int;\n#endif"
PREVIEWER_UNIFORMS = (  # (type, name), declared for the shader unless it declares them
    ("vec3", "iResolution"), ("float", "iTime"), ("float", "iTimeDelta"), ("int", "iFrame"),
    ("vec4", "iMouse"), ("vec2", "u_resolution"), ("float", "u_time"), ("vec2", "u_mouse"),
    ("float", "u_K"), ("float", "u_a"), ("float", "u_F0"), ("float", "u_omega0"),
    ("float", "u_impulses"), ("int", "u_mode"), ("uint", "u_offset"), ("float", "u_radius"),
    ("float", "u_sigma"), ("ivec2", "u_cell"), ("vec2", "u_frac"),
    ("float", "u_cellsPerPixel"), ("float", "u_pxPerPixel"),
)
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


@dataclass(frozen=True)
class Inputs:
    """The previewer's per-frame inputs to a user shader.

    Attributes
    ----------
    time : float
        Seconds since the shader was loaded (``iTime``, ``u_time``).
    delta : float
        Seconds since the previous frame (``iTimeDelta``).
    frame : int
        Frames since the shader was loaded (``iFrame``).
    mouse : (float, float, float, float)
        Shadertoy's ``iMouse`` in pixels of the render, origin bottom left: xy the pointer
        while a button is down, zw where it went down (negative once released).
    """

    time: float = 0.0
    delta: float = 0.0
    frame: int = 0
    mouse: tuple = (0.0, 0.0, 0.0, 0.0)


def declared_uniforms(text: str) -> set[str]:
    """Names of the uniforms that GLSL text declares (``uniform vec2 a, b[2];`` → a, b)."""
    names = set()
    for declaration in UNIFORM.findall(_strip_comments(text)):
        names.update(DECLARED_NAME.findall(declaration.strip()))
    return names


def _strip_comments(text: str) -> str:
    return re.sub(r"//[^\n]*|/\*.*?\*/", " ", text, flags=re.DOTALL)


@dataclass
class UserSource(Source):
    """A wrapped user shader: its GLSL text and files, and whether it reads a time uniform."""

    animated: bool = False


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
    uniforms = "\n".join(f"uniform {kind} {name};" for kind, name in PREVIEWER_UNIFORMS
                         if name not in declared)
    # The user's file keeps index 0: Mesa reports undeclared identifiers as source 0,
    # whichever #line index is in force, so they land on the file most likely at fault.
    files = list(user.files)
    texts = [_append(files, Source(f"#line 1 0\n{uniforms}", [Path("<previewer uniforms>")])),
             _append(files, expand(shader_dir() / PRELUDE)), body,
             _append(files, expand(shader_dir() / HELPERS))]
    if not has_main:
        texts.append(_append(files, Source(f"#line 1 0\n{MAIN_IMAGE_ADAPTER}",
                                           [Path("<mainImage adapter>")])))
    head = [version.group(0).strip() if version else DEFAULT_VERSION, GLES_PRECISION]
    return UserSource(text="\n".join(head + texts), files=files,
                      animated=TIME_NAMES.search(code) is not None)


def _append(files: list[Path], source: Source) -> str:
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
        self.program = link(ctx, expand(shader_dir() / "fullscreen.vert"), self.source)
        self.vao = ctx.vertex_array(self.program, [])
        self.animated = self.source.animated
        self._target = None

    @property
    def files(self) -> list[Path]:
        """The files the shader is made of (to watch for changes), each once."""
        return list(dict.fromkeys(f for f in self.source.files if f.is_file()))

    def render_rows(self, scene: Scene, first: int, stop: int, inputs: Inputs) -> np.ndarray:
        """Rows ``first … stop − 1`` of the W×H image, uint8, shape (stop − first, W, 3).

        ``gl_FragCoord`` is the pixel of the whole image (origin bottom left), whichever rows
        are drawn, so rows drawn separately agree with one draw of the whole image.
        """
        width, height = scene.size
        self._set_uniforms(scene, inputs)
        fbo = self._framebuffer(width, height)
        fbo.use()
        bottom = height - stop  # GL rows count from the bottom
        fbo.viewport = (0, bottom, width, stop - first)
        self.vao.render(vertices=3)
        data = fbo.read(viewport=(0, bottom, width, stop - first), components=3, alignment=1)
        return np.frombuffer(data, np.uint8).reshape(stop - first, width, 3)[::-1]

    def _set_uniforms(self, scene: Scene, inputs: Inputs):
        width, height = scene.size
        set_uniforms(self.program, {
            **scene_uniforms(scene), "u_sigma": scene.params.sigma,
            "iResolution": (width, height, 1.0), "u_resolution": (width, height),
            "iTime": inputs.time, "u_time": inputs.time, "iTimeDelta": inputs.delta,
            "iFrame": inputs.frame, "iMouse": inputs.mouse, "u_mouse": inputs.mouse[:2],
        })

    def _framebuffer(self, width: int, height: int):
        if self._target is None or self._target[0].size != (width, height):
            self._release_target()
            texture = self.ctx.texture((width, height), 4)
            self._target = (texture, self.ctx.framebuffer(color_attachments=[texture]))
        return self._target[1]

    def _release_target(self):
        if self._target is not None:
            self._target[1].release()
            self._target[0].release()
            self._target = None

    def release(self):
        self._release_target()
        self.vao.release()
        self.program.release()
