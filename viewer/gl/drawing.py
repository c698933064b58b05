"""What the GL backend draws (viewer.pipeline.glbackend puts it behind the Backend interface):
the single-noise views by the renderer, the mesh views by the mesh pass, the blender
generator by its pass, colour maps by the colour pass.

Each pass is made in the renderer's context with the first scene that needs it, and the mesh
primitives and the UV bake load with the first mesh view (docs/spec.md §14); the context is
made current before each pass is used (another one may have been made current since).
"""

from __future__ import annotations

import numpy as np

from ..core.model.checks import ParamError
from ..core.model.scene import Scene
from ..core.model.views import MESH_VIEWS
from ..core.surface.params import variance
from .context import current


class GLDrawing:
    """The draws of the OpenGL renderer of one context (a headless one, or the preview
    window's)."""

    def __init__(self, renderer):
        self.renderer = renderer
        self._colour_pass = None
        self._blender_pass = None
        self._mesh_pass = None

    def draw(self, scene, progress=None, tile=None):
        """Raw values of a single-noise or mesh view of `scene` (float32 H×W)."""
        if scene.view in MESH_VIEWS:
            return self.draw_mesh(scene, progress)
        return self.renderer.render(scene, **_tile(tile), progress=progress)

    @staticmethod
    def meshes(spec: str):
        """The viewer.core.surface.mesh.Mesh that --mesh names, a primitive; the faces above the gl
        layer (viewer.api, the window) set the loader of viewer.io.mesh, which reads files."""
        from ..core.surface.mesh import primitive

        return primitive(spec)

    def mesh_pass(self):
        """The mesh views' passes in this backend's context (viewer.gl.meshpass), the
        context current."""
        current(self.renderer.ctx)
        if self._mesh_pass is None:
            from .meshpass import MeshPass

            self._mesh_pass = MeshPass(self.renderer.ctx)
        return self._mesh_pass

    def draw_mesh(self, scene, progress=None):
        """The mesh view's noise, or the UV bake's (gutter-dilated, viewer.core.surface.bake)."""
        from ..core.surface import bake

        mesh = self.meshes(scene.mesh)
        if scene.view == "mesh":
            return self.mesh_pass().render(scene, mesh, progress=progress)[0]
        if mesh.uvs is None:
            raise ParamError("mesh", f"{scene.mesh} has no texture coordinates: the UV bake "
                                     "needs them")
        values, coverage = self.mesh_pass().render(scene, mesh, uv_space=True, progress=progress)
        return bake.dilate(values, coverage)

    def shading(self, scene):
        """(shade, coverage) of the mesh view's pixels at their centres (MeshPass.shade)."""
        return self.mesh_pass().shade(scene, self.meshes(scene.mesh))

    def surface_share(self, scene) -> np.ndarray:
        """σ_f²/σ² (H, W) float32 of the mesh view's or the UV bake's pixels
        (viewer.core.surface.noise.filtered_share of the G-buffer; the bake's gutter dilated
        as its values): 0 where no mesh is."""
        from ..core.surface import bake

        uv_space = scene.view == "mesh-uv"
        g = self.mesh_pass().gbuffer(scene, self.meshes(scene.mesh), uv_space)
        covered = g["position"][..., 3] > 0.5
        share = covered_share(scene, covered, g["normal"][..., :3], g["dx"][..., :3],
                              g["dy"][..., :3])
        return bake.dilate(share, covered) if uv_space else share

    def edge_samples(self, scene) -> dict:
        """The mesh view's edge pixels and their points (MeshPass.edge_samples), with the
        points' raw noise ``raw`` (N, n·n; the layers summed) and, filtered, the share of the
        variance each keeps ``share`` (N, n·n; else None)."""
        from ..core.image import layers

        mesh_pass = self.mesh_pass()
        samples = mesh_pass.edge_samples(scene, self.meshes(scene.mesh))
        points = samples["gbuffer"]

        def noise(part, progress=None):
            return mesh_pass.noise(part, points)

        def summed(part):
            return layers.combine(part, noise) if part.layers else noise(part)

        samples["raw"] = np.stack([summed(part) for part in scene.channels], axis=-1) \
            if scene.coloured else summed(scene)
        samples["share"] = covered_share(scene, samples["covered"] > 0.5, samples["normal"],
                                         samples["dx"], samples["dy"]) if scene.filter else None
        return samples

    def draw_bands(self, scene, progress=None, tile=None, rows=None, cols=None):
        """``(top, rows)`` bands of a single-noise view of `scene` (GLRenderer.bands), of
        rows and columns (first, stop) where given."""
        return self.renderer.bands(scene, **_tile(tile), progress=progress, rows=rows,
                                   cols=cols)

    def blender_rows(self, scene: Scene, first: int, stop: int) -> np.ndarray:
        """Rows first … stop − 1 of the blender generator's image (the preview window's)."""
        return np.vstack([rows for _, rows in self.blender_bands(scene, rows=(first, stop))])

    def blender_bands(self, scene, progress=None, rows=None, cols=None):
        """``(top, rows)`` bands of the blender generator's output ``scene.signal``
        (docs/spec.md §11), of rows and columns ``(first, stop)`` where given."""
        if self._blender_pass is None:
            from .blendergl import BlenderPass

            self._blender_pass = BlenderPass(self.renderer.ctx)
        bands = self._blender_pass.bands(scene.blender, scene.size, scene.center, scene.zoom,
                                         scene.signal, rows, cols)
        first, stop = rows or (0, scene.height)
        for top, band in bands:
            yield top, band
            if progress:
                progress((top + len(band) - first) / (stop - first))

    def colourize(self, shown, stops, blur=0.0):
        """RGB of display values `shown` through a colour map, by the colour pass."""
        current(self.renderer.ctx)
        if self._colour_pass is None:
            from .colorpass import GLColormap

            self._colour_pass = GLColormap(self.renderer.ctx)
        return self._colour_pass.apply(shown, stops, blur)

    def release(self):
        """Release the passes made so far (the renderer is its owner's)."""
        current(self.renderer.ctx)
        for name in ("_blender_pass", "_mesh_pass", "_colour_pass"):
            if getattr(self, name) is not None:
                getattr(self, name).release()
                setattr(self, name, None)


def covered_share(scene, covered, normals, dx, dy) -> np.ndarray:
    """kept_share of the `covered` points of (..., 3) normals and derivatives: float32 of
    covered's shape, 0 where not covered."""
    share = np.zeros(covered.shape, np.float32)
    share[covered] = kept_share(scene, normals[covered], dx[covered], dy[covered])
    return share


def kept_share(scene, normals, dx, dy) -> np.ndarray:
    """σ_f²/σ² of surface points (normals, derivatives per output pixel: (N, 3) each): the
    layers' filtered variances (viewer.core.surface.noise.filtered_share) over σ²."""
    from ..core.surface.noise import filtered_share, solid_of

    kept = sum(w * w * variance(p, scene.surface_noise) * filtered_share(
        solid_of(scene, p), normals, dx, dy, scene.surface_noise, scene.filter_width,
        scene.surface_fade) for w, p in scene.noises)
    return kept / scene.sigma ** 2


def _tile(tile: int | None) -> dict:
    return {"tile": tile} if tile else {}
