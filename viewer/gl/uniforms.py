"""The one table of the previewer's uniforms: name, GLSL type, how it is fed, what it means.

Everything else is produced from UNIFORMS: the declarations that render.frag, bench_ideal.frag
and user shaders include (the generated file ``previewer_uniforms.glsl``), the values of a
scene (``scene_uniforms``), a user shader's per-frame values (``frame_uniforms``) and the
reference page docs/uniforms.md (``python -m viewer.gl.uniforms > docs/uniforms.md``).

Feeds: ``scene`` — from the Scene, once per draw; ``tile`` — by the renderer for each tile it
draws; ``frame`` — a user shader's clock, pointer and size (Inputs), once per frame.
No OpenGL here: this module imports only the core. Its records are named tuples, the cheapest
records to define at start-up (docs/spec.md §14).
"""

from __future__ import annotations

import functools
from collections import namedtuple
from typing import Callable

from ..core.surface.plane import camera
from ..core.model.params import TABLE_MAX, WINDOW_SPECTRUM_SIZE
from ..core.model.scene import Scene
from ..core.l09.table import table_rows
from .codes import mode_codes

DECLARATIONS_FILE = "previewer_uniforms.glsl"  # the generated include


class Inputs(namedtuple("Inputs", "time delta frame mouse",
                        defaults=(0.0, 0.0, 0, (0.0, 0.0, 0.0, 0.0)))):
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

    __slots__ = ()


class Derived(namedtuple("Derived", "scene anchor grid carrier camera anchor3",
                         defaults=(None,))):
    """What the scene-fed values are computed from, computed once per draw: the Scene, its
    CellAnchor and CellGrid, the carrier (F0, ω0) of its parameters, the plane view's camera
    (a dict, viewer.core.surface.plane.camera); `anchor3` the 3-D slice's anchor at dim 3
    (viewer.core.solid.views, loaded with the first 3-D scene), else None."""

    __slots__ = ()

    @classmethod
    def of(cls, scene: Scene) -> Derived:
        derived = (scene, scene.anchor(), scene.grid(), scene.params.carrier, camera(scene))
        if scene.dim != 3:
            return cls(*derived)
        from ..core.solid.views import anchor3

        return cls(*derived, anchor3(scene))


class Uniform(namedtuple("Uniform", "name glsl feed doc value user count",
                         defaults=(None, False, 0))):
    """One uniform: `value` maps Derived (scene feed) or (Scene, Inputs) (frame feed) to its
    value; tile uniforms are set by the renderer itself. `user`: declared for user shaders.
    `count`: an array of that many elements (its value a list of them)."""

    __slots__ = ()

    @property
    def declared(self) -> str:
        """The name as declared: with ``[count]`` for an array."""
        return f"{self.name}[{self.count}]" if self.count else self.name


UNIFORMS = (
    # Shadertoy's and glslViewer's inputs, for user shaders
    Uniform("iResolution", "vec3", "frame", "render size, px (W, H, 1)",
            lambda s, i: (s.width, s.height, 1.0), True),
    Uniform("iTime", "float", "frame", "seconds since the shader was loaded",
            lambda s, i: i.time, True),
    Uniform("iTimeDelta", "float", "frame", "seconds since the previous frame",
            lambda s, i: i.delta, True),
    Uniform("iFrame", "int", "frame", "frames since the shader was loaded",
            lambda s, i: i.frame, True),
    Uniform("iMouse", "vec4", "frame", "Shadertoy's pointer: xy while pressed, zw where "
            "pressed (negative once released), px from the bottom left",
            lambda s, i: i.mouse, True),
    Uniform("u_resolution", "vec2", "frame", "glslViewer: render size, px",
            lambda s, i: (s.width, s.height), True),
    Uniform("u_time", "float", "frame", "glslViewer: seconds since the shader was loaded",
            lambda s, i: i.time, True),
    Uniform("u_mouse", "vec2", "frame", "glslViewer: the pointer, px from the bottom left",
            lambda s, i: i.mouse[:2], True),
    # the Gabor parameters (docs/spec.md §2)
    Uniform("u_K", "float", "scene", "envelope magnitude K", lambda d: d.scene.params.K, True),
    Uniform("u_a", "float", "scene", "envelope width a, 1/px", lambda d: d.scene.params.a, True),
    Uniform("u_F0", "float", "scene", "carrier frequency F0, cycles/px (band-limited: the "
            "middle of the range)", lambda d: d.carrier[0], True),
    Uniform("u_omega0", "float", "scene", "carrier orientation, rad (band-limited: the "
            "middle of the range)", lambda d: d.carrier[1], True),
    Uniform("u_impulses", "float", "scene", "mean impulses per cell",
            lambda d: d.scene.params.impulses, True),
    Uniform("u_mode", "int", "scene", "0 anisotropic, 1 isotropic, 2 band-limited",
            lambda d: mode_codes()[d.scene.params.mode], True),
    Uniform("u_offset", "uint", "scene", "the seed: global offset of every cell seed",
            lambda d: d.scene.params.seed, True),
    Uniform("u_radius", "float", "scene", "kernel radius r = cell size, px",
            lambda d: d.scene.params.radius, True),
    Uniform("u_sigma", "float", "scene", "σ of the noise, closed form",
            lambda d: d.scene.params.sigma, True),
    Uniform("u_F0min", "float", "scene", "band-limited: lowest frequency, cycles/px",
            lambda d: d.scene.params.F0_min, True),
    Uniform("u_F0max", "float", "scene", "band-limited: highest frequency, cycles/px",
            lambda d: d.scene.params.F0_max, True),
    Uniform("u_omegaMin", "float", "scene", "band-limited: lowest orientation, rad",
            lambda d: d.scene.params.angles[1], True),
    Uniform("u_omegaMax", "float", "scene", "band-limited: highest orientation, rad",
            lambda d: d.scene.params.angles[2], True),
    Uniform("u_table", "vec4", "scene", "spectrum-table: the atoms (Fx, Fy, c, 0), F in "
            "cycles/px, c the cumulative probability (the last atom's and the padding's 2)",
            lambda d: [tuple(row) for row in table_rows(d.scene.params.atoms).tolist()],
            count=TABLE_MAX),
    Uniform("u_windowSpectrum", "vec4", "scene", "--kernel-window smooth: the envelope's "
            "spectrum table, cubic pieces (c0, c1, c2, c3) (viewer/core/l09/window.py; "
            "zeros where truncated)", lambda d: _window_spectrum(d.scene.params.smooth),
            count=WINDOW_SPECTRUM_SIZE),
    # the frame (docs/spec.md §1, Precision)
    Uniform("u_cell", "ivec2", "scene", "the view centre's integer cell (mod 2^16, tileable: "
            "mod the period)", lambda d: d.anchor.cell, True),
    Uniform("u_frac", "vec2", "scene", "view centre minus u_cell, cell units",
            lambda d: d.anchor.frac, True),
    Uniform("u_cellsPerPixel", "float", "scene", "cells per output pixel, x",
            lambda d: d.anchor.cells_per_pixel, True),
    Uniform("u_cellStep", "vec2", "scene", "cells per output pixel in x and y",
            lambda d: d.anchor.steps, True),
    Uniform("u_pxPerPixel", "float", "scene", "noise px per output pixel, 1 / zoom",
            lambda d: 1.0 / d.scene.zoom, True),
    Uniform("u_period", "ivec2", "scene", "tileable: the period in cells; (0, 0) otherwise",
            lambda d: d.grid.period or (0, 0), True),
    Uniform("u_cellSize", "vec2", "scene", "cell size, px (tileable cells are wider than r)",
            lambda d: d.grid.size, True),
    Uniform("u_window", "int", "scene", "spectral sums over (2M+1)² cells: M",
            lambda d: d.scene.spectrum_window),
    Uniform("u_freqPerPixel", "vec2", "scene", "spectrum grid step 2 fmax / (W, H), "
            "cycles/px per pixel", lambda d: (2 * d.scene.fmax / d.scene.width,
                                              2 * d.scene.fmax / d.scene.height)),
    # anti-aliasing (docs/spec.md §2, Anti-aliasing)
    Uniform("u_filter", "int", "scene", "1: the views show the noise averaged over a "
            "Gaussian pixel (--filter); 0: point samples", lambda d: int(d.scene.filter), True),
    Uniform("u_filterWidth", "float", "scene", "the pixel filter's standard deviation s, "
            "output px", lambda d: d.scene.filter_width, True),
    Uniform("u_footprint", "mat2", "scene", "pixel footprint S = s² J Jᵀ of the flat views, "
            "noise px² (zero without the filter)",
            lambda d: tuple(float(v) for v in d.scene.footprint.T.ravel()), True),
    # the plane view's camera (viewer/core/surface/plane.py)
    Uniform("u_planeForward", "vec3", "scene", "plane view: the camera's forward axis",
            lambda d: d.camera["forward"]),
    Uniform("u_planeRight", "vec3", "scene", "plane view: the camera's right axis",
            lambda d: d.camera["right"]),
    Uniform("u_planeUp", "vec3", "scene", "plane view: the camera's up axis",
            lambda d: d.camera["up"]),
    Uniform("u_planeFocal", "float", "scene", "plane view: focal length, output px",
            lambda d: d.camera["focal"]),
    Uniform("u_cameraHeight", "float", "scene", "plane view: camera height, noise px",
            lambda d: d.scene.camera_height),
    # solid noise, dim 3 (docs/spec.md §12; unused at dim 2)
    Uniform("u_cellZ", "int", "scene", "dim 3: the slice's integer cell layer (mod 2^16)",
            lambda d: _solid(d, lambda s: d.anchor3.cell[2], 0)),
    Uniform("u_fracZ", "float", "scene", "dim 3: the slice's height minus u_cellZ, cell units",
            lambda d: _solid(d, lambda s: d.anchor3.frac[2], 0.0)),
    Uniform("u_direction", "vec3", "scene", "dim 3, anisotropic: the kernels' unit direction",
            lambda d: _solid(d, lambda s: s.unit, (1.0, 0.0, 0.0))),
    Uniform("u_carrier3", "vec3", "scene", "dim 3: the kernel views' frequency vector F d, "
            "cycles/px", lambda d: _solid(d, lambda s: s.carrier, (0.0, 0.0, 0.0))),
    Uniform("u_elevation", "vec2", "scene", "dim 3, band-limited: lowest and highest "
            "elevation, rad", lambda d: (d.scene.elevation_min, d.scene.elevation_max)),
    # where a tile sits, set by the renderer per tile
    Uniform("u_pixelOrigin", "vec2", "tile", "the tile's first pixel centre minus the image "
            "centre, output px, y up"),
    Uniform("u_freqOrigin", "vec2", "tile", "the tile's corner minus the DC pixel, whole "
            "pixels, y up"),
)


@functools.cache
def _window_spectrum(smooth: bool) -> list:
    """u_windowSpectrum's rows: the table where smooth (built on first use), else zeros."""
    if not smooth:
        return [(0.0,) * 4] * WINDOW_SPECTRUM_SIZE
    from ..core.l09.window import table

    return [tuple(row) for row in table().tolist()]


def _solid(derived: Derived, value: Callable, otherwise):
    """`value` of the scene's Solid at dim 3, else `otherwise` (the 2-D programs ignore it)."""
    solid = derived.scene.solid
    return otherwise if solid is None else value(solid)


def scene_uniforms(scene: Scene) -> dict:
    """The scene-fed uniforms' values for `scene` (parameters, frame, spectrum grid)."""
    derived = Derived.of(scene)
    return {u.name: u.value(derived) for u in UNIFORMS if u.feed == "scene"}


def frame_uniforms(scene: Scene, inputs: Inputs) -> dict:
    """A user shader's per-frame uniforms: size, clock and pointer."""
    return {u.name: u.value(scene, inputs) for u in UNIFORMS if u.feed == "frame"}


def declarations(user: bool = False, skip=frozenset()) -> str:
    """GLSL declarations: the scene and tile uniforms (render.frag), or with `user` those
    offered to user shaders; names in `skip` (declared by the shader itself) left out."""
    chosen = [u for u in UNIFORMS if (u.user if user else u.feed != "frame")
              and u.name not in skip]
    return "\n".join(f"uniform {u.glsl} {u.declared};  // {u.doc}" for u in chosen)


def reference_page() -> str:
    """docs/uniforms.md: every uniform with its type, feed and meaning."""
    rows = [f"| `{u.declared}` | `{u.glsl}` | {u.feed} | {'yes' if u.user else ''} | {u.doc} |"
            for u in UNIFORMS]
    return "\n".join([
        "# The previewer's uniforms",
        "",
        "Generated from `viewer/gl/uniforms.py` (`python -m viewer.gl.uniforms > "
        "docs/uniforms.md`); the table there is the one source. *scene*: set from the scene "
        "once per draw; *tile*: set by the renderer per tile; *frame*: a user shader's size, "
        "clock and pointer, once per frame. *user*: declared for user shaders "
        "(`gabor preview --shader`) unless they declare it themselves.",
        "",
        "| name | type | fed | user | meaning |",
        "|---|---|---|---|---|",
        *rows, ""])


if __name__ == "__main__":
    import sys

    sys.stdout.write(reference_page())
