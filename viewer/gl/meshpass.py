"""The mesh views' GL passes (docs/spec.md §13): a mesh rasterised with a depth buffer (MSAA
off) into a G-buffer, then the surface noise of every covered pixel; for the anti-aliased
edges, the G-buffer rasterised at edges.SAMPLES² points per pixel, strip by strip, and the
noise of the edge pixels' points.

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

from ..core.surface import edges, orbit
from ..core.surface.mesh import Mesh
from ..core.model.scene import Scene
from ..core.surface.noise import solid_of
from . import codes, shaders
from .quad import FullscreenPass, Target, resting
from .uniforms import scene_uniforms

DRAW_BUDGET = 40e6  # impulses tested per draw call of the noise pass: short enough that a stop
# signal, acted on between draws, ends a bake within a second (docs/spec.md §5)
GBUFFER = ("position", "normal", "dx", "dy")
EDGE_SIDE_MAX = 8192  # the edge pixels' raster's width at most (fewer points for wider views)
SAMPLERS = ("u_gPosition", "u_gNormal", "u_gDx", "u_gDy")  # mesh_eval.frag's, in GBUFFER's order
EDGE_STRIP = 1 << 21  # G-buffer points drawn at a time for the edge pixels (4 × 16 B each)
PACK_WIDTH = 1024  # the packed edge points' texture width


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

    def _gbuffer(self, scene: Scene, mesh: Mesh, uv_space: bool,
                 rows: tuple[int, int] | None = None, scale: int = 1):
        """Draw pass 1; returns (framebuffer, textures, depth) — the caller releases them.
        `scale` > 1: at `scale` × the size per axis; `rows` (first, stop): only those image
        rows (the projection cropped)."""
        import moderngl

        self._upload(mesh)
        first, stop = rows or (0, scene.height)
        size = (scene.width * scale, (stop - first) * scale)
        textures = [self.ctx.texture(size, 4, dtype="f4") for _ in GBUFFER]
        depth = self.ctx.depth_renderbuffer(size)
        fbo = self.ctx.framebuffer(color_attachments=textures, depth_attachment=depth)
        camera = orbit.orbit(scene, mesh.bounds)
        values = {"u_viewProj": tuple((crop(scene.height, first, stop)
                                       @ camera["view_proj"]).T.ravel()),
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

    def gbuffer(self, scene: Scene, mesh: Mesh, uv_space: bool = False,
                names: tuple[str, ...] = GBUFFER) -> dict:
        """The G-buffer as arrays, row 0 = top: ``position``, ``normal``, ``dx``, ``dy``
        (H, W, 4) float32 (their meaning: shaders/app/mesh_raster.frag); only `names` read
        back."""
        fbo, textures, depth = self._gbuffer(scene, mesh, uv_space)
        try:
            return {name: np.frombuffer(t.read(), np.float32).reshape(
                scene.height, scene.width, 4)[::-1].copy()
                for name, t in zip(GBUFFER, textures) if name in names}
        finally:
            self._release(fbo, textures, depth)

    def render(self, scene: Scene, mesh: Mesh, uv_space: bool = False,
               progress=None) -> tuple[np.ndarray, np.ndarray]:
        """(raw surface noise, coverage) (H, W) float32, row 0 = top: the noise 0 and the
        coverage 0 where no mesh is, the coverage 1 where it is."""
        fbo, textures, depth = self._gbuffer(scene, mesh, uv_space)
        try:
            pixels = self._evaluate(scene, textures, (scene.width, scene.height), progress)[::-1]
            return pixels[..., 0].copy(), pixels[..., 1].copy()
        finally:
            self._release(fbo, textures, depth)

    def _evaluate(self, scene: Scene, textures, size: tuple[int, int], progress=None):
        """Pass 2 on G-buffer `textures` of `size` (w, h): RGBA float32 (h, w, 4) as GL
        reads it (row 0 = bottom), the raw noise in .r and the coverage in .g."""
        width, height = size
        target = Target(self.ctx, size)
        try:
            evaluator = self._evaluator(scene.filter)
            evaluator.set(scene_uniforms(scene))
            evaluator.set({"u_direction": solid_of(scene).unit,
                           "u_surfaceKind": codes.surface_codes()[scene.surface_noise],
                           "u_surfaceFade": scene.surface_fade})
            for unit, (sampler, texture) in enumerate(zip(SAMPLERS, textures)):
                texture.use(location=unit)
                evaluator.set({sampler: unit})
            rows = strip_rows(scene, width)
            for y in range(0, height, rows):
                evaluator.draw((0, y, width, min(rows, height - y)), target.framebuffer)
                self.ctx.finish()
                if progress:
                    progress(min(1.0, (y + rows) / height))
            data = target.read((0, 0, width, height))
            return np.frombuffer(data, np.float32).reshape(height, width, 4)
        finally:
            target.release()

    def edge_samples(self, scene: Scene, mesh: Mesh, n: int = edges.SAMPLES) -> dict:
        """The mesh view's edge pixels (viewer.core.surface.edges) and their n × n points:
        ``pixels`` (N,) flat indices (row 0 = top), ``normal``, ``dx``, ``dy`` (N, n·n, 3:
        the derivatives per output pixel, so each point is filtered as its pixel),
        ``shade`` and ``covered`` (N, n·n), and ``gbuffer`` (the points' G-buffer, packed
        for noise()). The G-buffer is drawn at n × the size in strips of rows (n fewer where
        the width × n would pass EDGE_SIDE_MAX; at 1 there are no edge pixels)."""
        n = max(1, min(n, EDGE_SIDE_MAX // scene.width))
        found = {name: [np.zeros((0, n * n, 4), np.float32)] for name in GBUFFER}
        found["pixels"] = [np.zeros(0, np.int64)]
        step = max(1, EDGE_STRIP // (scene.width * n * n))
        for first in range(0, scene.height if n > 1 else 0, step):
            stop = min(scene.height, first + step)
            fbo, textures, depth = self._gbuffer(scene, mesh, False, (first, stop), n)
            try:
                g = {name: np.frombuffer(t.read(), np.float32).reshape(
                    (stop - first) * n, scene.width * n, 4)[::-1]
                    for name, t in zip(GBUFFER, textures)}
            finally:
                self._release(fbo, textures, depth)
            rows, cols = np.nonzero(edges.edge_pixels(g["position"], g["normal"], g["dx"],
                                                      g["dy"], n))
            found["pixels"].append((rows + first) * scene.width + cols)
            for name in GBUFFER:
                found[name].append(edges.points(g[name], rows, cols, n).reshape(len(rows), n * n, 4))
        out = {name: np.concatenate(parts) for name, parts in found.items()}
        for name in ("dx", "dy"):
            out[name][..., :3] *= n  # per output pixel
        points = out["position"]
        return {"pixels": out["pixels"], "normal": out["normal"][..., :3],
                "dx": out["dx"][..., :3], "dy": out["dy"][..., :3],
                "shade": out["normal"][..., 3], "covered": points[..., 3],
                "gbuffer": {name: out[name] for name in GBUFFER}}

    def noise(self, scene: Scene, gbuffer: dict) -> np.ndarray:
        """The raw surface noise of packed G-buffer points (edge_samples' ``gbuffer``: each
        (N, k, 4)): float32 (N, k)."""
        count, k = gbuffer["position"].shape[:2]
        if count == 0:
            return np.zeros((0, k), np.float32)
        width = PACK_WIDTH
        height = -(-count * k // width)
        textures = []
        try:
            for name in GBUFFER:
                flat = np.zeros((height * width, 4), np.float32)
                flat[:count * k] = gbuffer[name].reshape(-1, 4)
                textures.append(self.ctx.texture((width, height), 4, flat.tobytes(), dtype="f4"))
            values = self._evaluate(scene, textures, (width, height))
        finally:
            for texture in textures:
                texture.release()
        return values[..., 0].reshape(-1)[:count * k].reshape(count, k).copy()

    def shade(self, scene: Scene, mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
        """(shade, coverage) (H, W) float32, row 0 = top: the Lambert factor of the camera's
        view (orbit.shade) and 1 where the mesh is, 0 elsewhere."""
        buffers = self.gbuffer(scene, mesh, names=("position", "normal"))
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
        resting(self.ctx).use()  # as Target: else the next framebuffer made rebinds this one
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


def strip_rows(scene: Scene, width: int | None = None) -> int:
    """Rows per draw of the noise pass (`width` pixels wide, the scene's by default): about
    DRAW_BUDGET impulses tested per draw."""
    cells = 125 if scene.filter else 27
    per_pixel = cells * (scene.params.impulses + 1)
    return max(1, math.floor(DRAW_BUDGET / (per_pixel * (width or scene.width))))


def crop(height: int, first: int, stop: int) -> np.ndarray:
    """The clip-space matrix that shows image rows first … stop − 1 (row 0 = top) of an image
    `height` rows tall on the whole viewport: y' = s·y + t·w."""
    out = np.eye(4)
    if (first, stop) == (0, height):
        return out
    top, bottom = 1.0 - 2.0 * first / height, 1.0 - 2.0 * stop / height  # their NDC y
    out[1, 1] = 2.0 / (top - bottom)
    out[1, 3] = -(top + bottom) / (top - bottom)
    return out
