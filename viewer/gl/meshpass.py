"""The mesh views' GL passes (docs/spec.md §13): a mesh rasterised with a depth buffer (MSAA
off) into a G-buffer, then the surface noise of every covered pixel; for the anti-aliased
silhouette, the coverage alone rasterised at COVERAGE_SAMPLES² points per pixel.

Pass 1 (shaders/app/mesh_raster.vert/.frag) draws the mesh through the orbit camera — or, for
the UV bake, at its texture coordinates — into four RGBA32F targets: the noise-space
position and coverage, the normal facing the camera and its Lambert shade, and the
position's screen-space derivatives (the footprint). Pass 2 (shaders/app/mesh_eval.frag, a
fullscreen pass) evaluates gabor_surface.glsl there, in strips of rows so that no draw runs
long. The G-buffer is what viewer.core.surface.noise's numpy twin reads in the tests.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.surface import orbit
from ..core.surface.mesh import Mesh
from ..core.model.scene import Scene
from ..core.surface.noise import solid_of
from . import codes, shaders
from .quad import FullscreenPass, Target
from .uniforms import scene_uniforms

DRAW_BUDGET = 40e6  # impulses tested per draw call of the noise pass: short enough that a stop
# signal, acted on between draws, ends a bake within a second (docs/spec.md §5)
GBUFFER = ("position", "normal", "dx", "dy")
COVERAGE_SAMPLES = 4  # points per pixel and axis of the mesh view's edge coverage
COVERAGE_SIDE_MAX = 8192  # the coverage raster's side at most (fewer samples for larger views)
SAMPLERS = ("u_gPosition", "u_gNormal", "u_gDx", "u_gDy")  # mesh_eval.frag's, in GBUFFER's order


class MeshPass:
    """The two passes in one context; the last mesh drawn stays uploaded."""

    def __init__(self, ctx):
        self.ctx = ctx
        self.raster = shaders.program(ctx, shaders.shader_file("mesh_raster.vert"),
                                      shaders.shader_file("mesh_raster.frag"))
        self.evaluators: dict[bool, FullscreenPass] = {}
        self._mesh, self._vao, self._buffers = None, None, []

    def _upload(self, mesh: Mesh):
        if self._mesh is mesh:
            return
        self._release_mesh()
        uvs = mesh.uvs if mesh.uvs is not None else np.zeros((len(mesh.positions), 2), np.float32)
        self._buffers = [self.ctx.buffer(np.ascontiguousarray(a, np.float32).tobytes())
                         for a in (mesh.positions, mesh.normals, uvs)]
        index = self.ctx.buffer(np.ascontiguousarray(mesh.faces, np.uint32).tobytes())
        self._buffers.append(index)
        content = [(b, fmt, name) for b, fmt, name in zip(
            self._buffers, ("3f", "3f", "2f"), ("in_position", "in_normal", "in_uv"))
            if name in self.raster]
        self._vao = self.ctx.vertex_array(self.raster, content, index_buffer=index,
                                          index_element_size=4)
        self._mesh = mesh

    def _gbuffer(self, scene: Scene, mesh: Mesh, uv_space: bool, samples: int = 0):
        """Draw pass 1; returns (framebuffer, textures, depth) — the caller releases them.
        `samples` ≥ 1: only the coverage (one RGBA8 target, w = 1 where the mesh is) at
        `samples` × the size per axis."""
        import moderngl

        self._upload(mesh)
        size = (scene.width * max(samples, 1), scene.height * max(samples, 1))
        textures = [self.ctx.texture(size, 4, dtype="f4") for _ in GBUFFER] if samples == 0 \
            else [self.ctx.texture(size, 4, dtype="f1")]
        depth = self.ctx.depth_renderbuffer(size)
        fbo = self.ctx.framebuffer(color_attachments=textures, depth_attachment=depth)
        camera = orbit.orbit(scene, mesh.bounds)
        values = {"u_viewProj": tuple(camera["view_proj"].T.ravel()),
                  "u_meshScale": scene.mesh_scale, "u_uvSpace": int(uv_space),
                  "u_light": tuple(camera["light"]),
                  "u_eye": tuple(camera["eye"] * scene.mesh_scale)}
        for name, value in values.items():
            if name in self.raster:
                self.raster[name] = value
        fbo.use()
        fbo.viewport = (0, 0, *size)
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        self.ctx.disable(moderngl.CULL_FACE)
        if uv_space:  # overlapping UVs: the triangle drawn last (highest index) wins
            self.ctx.disable(moderngl.DEPTH_TEST)
        else:
            self.ctx.enable(moderngl.DEPTH_TEST)
        self._vao.render(moderngl.TRIANGLES)
        self.ctx.disable(moderngl.DEPTH_TEST)
        self.ctx.finish()
        return fbo, textures, depth

    def gbuffer(self, scene: Scene, mesh: Mesh, uv_space: bool = False) -> dict:
        """The G-buffer as arrays, row 0 = top: ``position``, ``normal``, ``dx``, ``dy``
        (H, W, 4) float32 (their meaning: shaders/app/mesh_raster.frag)."""
        fbo, textures, depth = self._gbuffer(scene, mesh, uv_space)
        try:
            return {name: np.frombuffer(t.read(), np.float32).reshape(
                scene.height, scene.width, 4)[::-1].copy() for name, t in zip(GBUFFER, textures)}
        finally:
            self._release(fbo, textures, depth)

    def render(self, scene: Scene, mesh: Mesh, uv_space: bool = False,
               progress=None) -> tuple[np.ndarray, np.ndarray]:
        """(raw surface noise, coverage) (H, W) float32, row 0 = top: the noise 0 and the
        coverage 0 where no mesh is, the coverage 1 where it is."""
        fbo, textures, depth = self._gbuffer(scene, mesh, uv_space)
        target = Target(self.ctx, (scene.width, scene.height))
        try:
            evaluator = self._evaluator(scene.filter)
            evaluator.set(scene_uniforms(scene))
            evaluator.set({"u_direction": solid_of(scene).unit,
                           "u_surfaceKind": codes.surface_codes()[scene.surface_noise]})
            for unit, (sampler, texture) in enumerate(zip(SAMPLERS, textures)):
                texture.use(location=unit)
                evaluator.set({sampler: unit})
            rows = strip_rows(scene)
            for y in range(0, scene.height, rows):
                evaluator.draw((0, y, scene.width, min(rows, scene.height - y)), target.framebuffer)
                self.ctx.finish()
                if progress:
                    progress(min(1.0, (y + rows) / scene.height))
            data = target.read((0, 0, scene.width, scene.height))
            pixels = np.frombuffer(data, np.float32).reshape(scene.height, scene.width, 4)[::-1]
            return pixels[..., 0].copy(), pixels[..., 1].copy()
        finally:
            target.release()
            self._release(fbo, textures, depth)

    def coverage(self, scene: Scene, mesh: Mesh, samples: int = COVERAGE_SAMPLES) -> np.ndarray:
        """The share of each pixel the mesh covers (H, W) float32, row 0 = top: the G-buffer
        drawn at `samples` × `samples` points per pixel (a grid of their centres), the covered
        ones counted — 1 inside, k/samples² on the silhouette, 0 outside."""
        samples = max(1, min(samples, COVERAGE_SIDE_MAX // max(scene.width, scene.height)))
        fbo, textures, depth = self._gbuffer(scene, mesh, False, samples)
        try:
            size = (scene.height * samples, scene.width * samples)
            covered = np.frombuffer(textures[0].read(), np.uint8).reshape(*size, 4)[::-1, :, 3]
        finally:
            self._release(fbo, textures, depth)
        return (covered > 127).reshape(scene.height, samples, scene.width, samples) \
            .mean(axis=(1, 3), dtype=np.float64).astype(np.float32)

    def shade(self, scene: Scene, mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
        """(shade, coverage) (H, W) float32, row 0 = top: the Lambert factor of the camera's
        view (orbit.shade) and 1 where the mesh is, 0 elsewhere."""
        buffers = self.gbuffer(scene, mesh)
        return buffers["normal"][..., 3], buffers["position"][..., 3]

    def check(self):
        """Compile every program (ShaderError with file:line if one fails), then release."""
        try:
            for filtered in (False, True):
                self._evaluator(filtered)
        finally:
            self.release()

    def _evaluator(self, filtered: bool) -> FullscreenPass:
        if filtered not in self.evaluators:
            self.evaluators[filtered] = FullscreenPass(
                self.ctx, shaders.shader_file("mesh_eval.frag"), {"MESH_FILTER": int(filtered)})
        return self.evaluators[filtered]

    def _release(self, fbo, textures, depth):
        if hasattr(self.ctx, "gabor_resting"):  # as Target: bind the resting framebuffer first
            self.ctx.gabor_resting.use()
        fbo.release()
        depth.release()
        for texture in textures:
            texture.release()

    def _release_mesh(self):
        if self._vao is not None:
            self._vao.release()
        for buffer in self._buffers:
            buffer.release()
        self._mesh, self._vao, self._buffers = None, None, []

    def release(self):
        self._release_mesh()
        for evaluator in self.evaluators.values():
            evaluator.release()
        self.raster.release()


def strip_rows(scene: Scene) -> int:
    """Rows per draw of the noise pass: about DRAW_BUDGET impulses tested per draw."""
    cells = 125 if scene.filter else 27
    per_pixel = cells * (scene.params.impulses + 1)
    return max(1, math.floor(DRAW_BUDGET / (per_pixel * scene.width)))
