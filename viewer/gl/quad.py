"""The fullscreen pass: a fragment program drawn over the viewport by one triangle.

Every GL pass of the previewer — the renderer's views, the colour map, user shaders, the
benchmark's ideal shader — is one of these: shaders/app/fullscreen.vert makes the triangle from
gl_VertexID, so no vertex buffer is needed.
"""

from __future__ import annotations

import os

from . import shaders


class FullscreenPass:
    """A linked program over fullscreen.vert and its vertex array.

    Parameters
    ----------
    ctx : moderngl.Context
    fragment : str, os.PathLike or shaders.Source
        The fragment shader file (``#include`` expanded, `defines` inserted after its
        ``#version``), or an already expanded source (user shaders).
    defines : dict, optional
        ``#define NAME VALUE`` lines for a fragment file.

    Raises ShaderError (file:line) when the program does not compile.
    """

    def __init__(self, ctx, fragment, defines: dict | None = None):
        self.ctx = ctx
        vertex = shaders.expand(shaders.shader_file("fullscreen.vert"))
        if isinstance(fragment, (str, os.PathLike)):
            fragment = shaders.with_defines(shaders.expand(fragment), defines)
        self.program = shaders.link(ctx, vertex, fragment)
        self.vao = ctx.vertex_array(self.program, [])

    def set(self, values: dict):
        """Set those of `values` that the program uses (the driver drops unused uniforms)."""
        for name, value in values.items():
            if name in self.program:
                self.program[name] = value

    def draw(self, viewport: tuple[int, int, int, int], target):
        """Draw into framebuffer `target` over `viewport` (x, y, width, height)."""
        target.use()
        target.viewport = viewport
        self.vao.render(vertices=3)

    def release(self):
        self.vao.release()
        self.program.release()


class Target:
    """Colour textures with their framebuffer, drawn into by passes and read back.

    moderngl restores the framebuffer that was bound before it makes a new one; if that one
    was released meanwhile, the bind fails (GL_INVALID_OPERATION). A Target therefore binds
    the context's resting framebuffer (framebuffer 0: the window's screen, or a headless
    context's) before it is released.

    Parameters
    ----------
    ctx : moderngl.Context
    size : (int, int)
        Width and height, pixels.
    components : int
        Colour channels.
    dtype : str
        ``"f4"`` (RGBA32F read-back, exact) or ``"f1"`` (8-bit).
    attachments : int
        Colour attachments (fragment outputs at locations 0, 1, …); ``texture`` is the first.
    """

    def __init__(self, ctx, size: tuple[int, int], components: int = 4, dtype: str = "f4",
                 attachments: int = 1):
        self.ctx, self.size = ctx, tuple(size)
        self.textures = [ctx.texture(self.size, components, dtype=dtype)
                         for _ in range(attachments)]
        self.texture = self.textures[0]
        self.framebuffer = ctx.framebuffer(color_attachments=self.textures)

    def read(self, viewport, components: int = 4, dtype: str = "f4", alignment: int = 1,
             attachment: int = 0):
        return self.framebuffer.read(viewport=viewport, components=components, dtype=dtype,
                                     alignment=alignment, attachment=attachment)

    def release(self):
        resting(self.ctx).use()
        self.framebuffer.release()
        for texture in self.textures:
            texture.release()


def resting(ctx):
    """The context's resting framebuffer (framebuffer 0), bound before a pass releases the
    framebuffer it drew into (Target)."""
    if not hasattr(ctx, "gabor_resting"):
        ctx.gabor_resting = ctx.detect_framebuffer(0)
    return ctx.gabor_resting
