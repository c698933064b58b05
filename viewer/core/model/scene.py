"""What to render: the scene (noise parameters, frame of docs/spec.md §1, view of docs/spec.md §4), its
checks and metadata, and its frame maths (pixel offsets, spectrum grid, the cell anchor).
numpy only.

The views' names and costs live in viewer.core.model.views, the 3-D settings' checks in
viewer.core.solid.settings; both are importable from here too.
"""

from __future__ import annotations

import dataclasses
import math

from .checks import ParamError, in_range, finite, integer, quoted
from .frozen import Frozen, frozen
from ..image.colormap import colormap_to_json, parse_colormap
from .grid import CELL_PERIOD, CellAnchor, CellGrid
from ..blender.node import DEFAULT_DIRECTION, BlenderParams, check_blender_scene
from .params import GaborParams, Layer
from .settings import BY_KEY, GENERATORS, PROFILES, SIGNALS  # noqa: F401  (re-exported)
from ..solid.settings import SOLID_KEYS, check_solid, solid_dict  # noqa: F401  (SOLID_KEYS re-exported)
from .views import (
    MESH_VIEWS, PANEL_LAYOUT, SIGNAL_VIEWS, SPECTRAL_VIEWS, SURFACE_NOISES, VIEWS, is_complex,
    work_per_pixel)  # (re-exported: the views' own module)

MESH_KEYS = ("mesh", "surface_noise", "mesh_scale", "distance", "shading")  # stored with them
SIZE_MAX = 65536
LAYERS_MAX = 16  # a layered design sums at most this many noises
CAMERA_KEYS = ("camera_height", "pitch", "fov", "yaw")  # the plane view's camera
DISPLAY_KEYS = ("mean", "contrast")  # a design's display key (Scene.display)
SIGNAL_KEYS = ("signal", "profile", "duty")  # stored in metadata only when not the default
# checked by their rows of the settings table (viewer.core.model.settings)
TABLE_CHECKED = ("zoom", "view", "fmax", "spectrum_window", "spectrum_scale", "taper",
                 "filter_width", "camera_height", "fov", "yaw", "signal", "profile",
                 "generator", "surface_noise", "mesh_scale", "distance")


@frozen
class Scene(Frozen):
    """What to render: noise parameters plus the frame of docs/spec.md §1 and the view of docs/spec.md §4.

    `layers` makes the image the weighted sum of several independent noises (then `params`
    is the first layer's); `tileable` makes the noise periodic over the output, W × H output
    pixels whatever the zoom and centre (``grid``); `period` pins that period instead, in
    noise px (the preview window keeps it while panning and zooming; None, and any value
    equal to W/zoom × H/zoom, is the default); `taper` is the periodogram view's data
    window (``none`` or ``hann``, viewer.core.l09.spectrum.periodogram); `colormap` maps display
    values to colours (``"grey"``: one grey channel, as without it); `filter` averages every
    view of the noise over a Gaussian pixel of `filter_width` output px (docs/spec.md §2,
    Anti-aliasing); `display` = (mean, contrast) replaces the noise's display mapping
    0.5 + 0.5 N/(3σ) by mean + contrast · N/σ (a fitted design shows its exemplar's grey
    levels), None keeps it.
    """

    params: GaborParams = GaborParams()
    width: int = 512
    height: int = 512
    center: tuple[float, float] = (0.0, 0.0)
    zoom: float = 1.0
    view: str = "noise"
    fmax: float = 0.5
    spectrum_window: int = 1
    spectrum_scale: str = "linear"
    layers: tuple[Layer, ...] = ()
    tileable: bool = False
    colormap: str | tuple = "grey"
    period: tuple[float, float] | None = None
    taper: str = "none"
    filter: bool = False
    filter_width: float = 0.5
    camera_height: float = 100.0
    pitch: float = 20.0
    fov: float = 60.0
    yaw: float = 0.0
    display: tuple | None = None
    signal: str = "value"
    profile: str = "sine"
    duty: float = 0.5
    generator: str = "l09"
    blender: BlenderParams = BlenderParams()
    mesh: str | None = None
    surface_noise: str = "surface"
    mesh_scale: float = 100.0
    distance: float = 3.0
    shading: bool = True
    dim: int = 2
    z: float = 0.0
    direction: tuple | None = None
    elevation_min: float = -math.pi / 2
    elevation_max: float = math.pi / 2

    def __post_init__(self):
        layers = tuple(self.layers)
        if not all(isinstance(layer, Layer) for layer in layers):
            raise TypeError("Scene.layers must hold Layer objects")
        if len(layers) > LAYERS_MAX:
            raise ParamError("params", f"at most {LAYERS_MAX} layers, got {len(layers)}")
        object.__setattr__(self, "layers", layers)
        for key in TABLE_CHECKED:
            object.__setattr__(self, key, BY_KEY[key].check(getattr(self, key)))
        if layers:
            object.__setattr__(self, "params", layers[0].params)
        if not isinstance(self.params, GaborParams):
            raise TypeError("Scene.params must be a GaborParams")
        if not isinstance(self.tileable, bool):
            raise ParamError("tileable", f"expected true or false, got {self.tileable!r}")
        object.__setattr__(self, "colormap", parse_colormap(self.colormap))
        if not isinstance(self.filter, bool):
            raise ParamError("filter", f"expected true or false, got {self.filter!r}")
        self._check_camera()
        self._check_mesh()
        object.__setattr__(self, "display", parse_display(self.display))
        self._check_signal()
        if not isinstance(self.blender, BlenderParams):
            raise TypeError("Scene.blender must be a BlenderParams")
        object.__setattr__(self, "width", integer("size", self.width, 1, SIZE_MAX))
        object.__setattr__(self, "height", integer("size", self.height, 1, SIZE_MAX))
        if not isinstance(self.center, (tuple, list)) or len(self.center) != 2:
            raise ParamError("center", f"expected X,Y, got {self.center!r}")
        center = tuple(finite("center", c) for c in self.center)
        object.__setattr__(self, "center", center)
        self._check_period()
        check_solid(self)
        if self.generator == "blender":
            self._sync_blender()
            check_blender_scene(self)
        for _, params in self.noises:
            self.grid(params)  # a tileable frame too small for a kernel fails here

    def _check_period(self):
        """`period`: two finite positive numbers, or None; None when not tileable or when
        it is the default W/zoom × H/zoom (one spelling per design)."""
        if self.period is None:
            return
        if not isinstance(self.period, (tuple, list)) or len(self.period) != 2:
            raise ParamError("period", f"expected [X, Y] noise px, got {self.period!r}")
        period = tuple(in_range("period", p, 0.0, 1e12, open_low=True) for p in self.period)
        default = (self.width / self.zoom, self.height / self.zoom)
        object.__setattr__(self, "period",
                           None if not self.tileable or period == default else period)

    @property
    def tile_period(self) -> tuple[float, float]:
        """The tileable period in noise px: `period`, or W/zoom × H/zoom."""
        return self.period or (self.width / self.zoom, self.height / self.zoom)
    @property
    def size(self) -> tuple[int, int]:
        return (self.width, self.height)

    @property
    def noises(self) -> list[tuple[float, GaborParams]]:
        """(weight, parameters) of every noise the image sums: the layers, or params alone."""
        if not self.layers:
            return [(1.0, self.params)]
        return [(layer.weight, layer.params) for layer in self.layers]

    @property
    def solid(self):
        """The 3-D noise of a ``dim`` 3 scene (viewer.core.solid.noise.Solid), else None."""
        if self.dim != 3:
            return None
        from ..solid.params import Solid

        return Solid(self.params, self.direction, self.elevation_min, self.elevation_max)

    @property
    def sigma(self) -> float:
        """Standard deviation of the image's noise: sqrt(Σ weight² σᵢ²) over independent layers."""
        if self.view in MESH_VIEWS:  # the surface noise's own (viewer.core.surface.noise)
            from ..surface.params import variance

            return math.sqrt(sum(w * w * variance(p, self.surface_noise) for w, p in self.noises))
        if self.dim == 3:
            return self.solid.sigma
        if not self.layers:
            return self.params.sigma
        return math.sqrt(sum(w * w * p.variance for w, p in self.noises))

    def part_sigma(self, name: str) -> float:
        """A closed-form scale of the image's noise summed over independent layers,
        sqrt(Σ weight² sᵢ²): `name` = ``sigma``, ``imag_sigma`` or ``intensity_scale``
        (GaborParams; docs/spec.md §10)."""
        return math.sqrt(sum(w * w * getattr(p, name) ** 2 for w, p in self.noises))

    @property
    def kernel_peak(self) -> float:
        """Peak of the kernel view, Σ weight · K (K without layers): its display scale."""
        if not self.layers:
            return self.params.K
        return sum(w * p.K for w, p in self.noises)

    def grid(self, params: GaborParams | None = None) -> CellGrid:
        """The cell grid of `params` (default: the scene's) in this frame.

        Tileable: periodic over `tile_period` noise px, by default W/zoom × H/zoom, the output
        (GaborParams.periodic_grid).
        """
        params = params or self.params
        if not self.tileable:
            return params.grid
        return params.periodic_grid(*self.tile_period)

    def pixel_offsets(self) -> tuple:
        """Offsets of pixel centres from the view centre, in output pixels (docs/spec.md §1).

        Returns ``(px, py)``: px has shape (W,) for columns left to right, py shape (H,) for
        rows top to bottom, y up: ``px = col + 0.5 − W/2``, ``py = (H − 1 − row) + 0.5 − H/2``.
        """
        import numpy as np

        px = np.arange(self.width, dtype=np.float64) + 0.5 - self.width / 2
        py = (self.height - 1 - np.arange(self.height, dtype=np.float64)) + 0.5 - self.height / 2
        return px, py

    def frequencies(self) -> tuple:
        """The spectrum grid of docs/spec.md §1, cycles per noise px.

        Returns ``(fx, fy)``: fx shape (W,) left to right, fy shape (H,) top to bottom:
        ``fx = (col − W/2)/W · 2 fmax``, ``fy = ((H − 1 − row) − H/2)/H · 2 fmax``; DC sits at
        column W/2, row H/2 − 1, and with fmax = 0.5 each pixel is one bin of an fftshifted FFT.
        """
        import numpy as np

        fx = (np.arange(self.width) - self.width // 2) / self.width * 2 * self.fmax
        fy = ((self.height - 1 - np.arange(self.height)) - self.height // 2) / self.height \
            * 2 * self.fmax
        return fx, fy

    def anchor(self) -> CellAnchor:
        """The view centre in cell units, split into integer cell (mod 2**16) and fraction."""
        if self.tileable:
            return self._periodic_anchor()
        r = self.params.radius
        cells = [c / r for c in self.center]
        whole = [math.floor(c) for c in cells]
        frac = tuple(c - w for c, w in zip(cells, whole))
        cell = tuple(w % CELL_PERIOD for w in whole)
        return CellAnchor(cell=cell, frac=frac, cells_per_pixel=1.0 / (self.zoom * r))

    def _periodic_anchor(self) -> CellAnchor:
        """Tileable: the centre's cell modulo the period; P cells per W output pixels exactly
        (a pinned period: 1 / (zoom · cell size))."""
        grid = self.grid()
        cells = [c / s for c, s in zip(self.center, grid.size)]
        whole = [math.floor(c) for c in cells]
        frac = tuple(c - w for c, w in zip(cells, whole))
        cell = tuple(w % p for w, p in zip(whole, grid.period))
        if self.period is None:
            per_pixel = (grid.period[0] / self.width, grid.period[1] / self.height)
        else:
            per_pixel = tuple(1.0 / (self.zoom * s) for s in grid.size)
        return CellAnchor(cell=cell, frac=frac, cells_per_pixel=per_pixel[0],
                          cells_per_pixel_y=per_pixel[1])

    def to_dict(self) -> dict:
        return {"params": self.params.to_dict(), "width": self.width, "height": self.height,
                "center": list(self.center), "zoom": self.zoom, "view": self.view,
                "fmax": self.fmax, "spectrum_window": self.spectrum_window,
                "spectrum_scale": self.spectrum_scale,
                "layers": [layer.to_dict() for layer in self.layers],
                "tileable": self.tileable, "colormap": colormap_to_json(self.colormap),
                **({"period": list(self.period)} if self.period else {}),
                **({"taper": self.taper} if self.taper != "none" else {}),
                **self._filter_dict(),
                **({"display": dict(zip(DISPLAY_KEYS, self.display))} if self.display else {}),
                **self._signal_dict(), **self._generator_dict(), **solid_dict(self)}

    def _sync_blender(self):
        """The node's gabor_type, Vector z and Orientation 3D are the scene's dim, z and
        direction (docs/spec.md §11; direction None: the node's default (√2, √2, 0))."""
        node = self.blender
        direction = DEFAULT_DIRECTION if self.direction is None else tuple(self.direction)
        given = (node.dim, node.z, node.direction)
        if given != (2, 0.0, DEFAULT_DIRECTION) and given != (self.dim, self.z, direction):
            raise ParamError("dim", "the node's dimension, slice and direction are the "
                                    "scene's: Scene(dim=…, z=…, direction=…)")
        object.__setattr__(self, "blender", dataclasses.replace(
            node, dim=self.dim, z=self.z, direction=direction))

    def _generator_dict(self) -> dict:
        """generator and the node's inputs: stored only for the blender generator."""
        if self.generator == "l09":
            return {}
        return {"generator": self.generator, "blender": self.blender.to_dict()}

    def _check_signal(self):
        """`signal` one of SIGNALS, `profile` one of PROFILES, `duty` in (0, 1) (the square
        profile's fraction of a period at 1). The generator decides what each signal means."""
        duty = finite("duty", self.duty, "in (0, 1)")
        if not 0.0 < duty < 1.0:
            raise ParamError("duty", f"must be in (0, 1), got {quoted(self.duty)}")
        object.__setattr__(self, "duty", duty)
        if self.signal == "phasor" and self.filter and (
                self.layers or self.params.mode != "anisotropic"):
            raise ParamError("signal", "--filter blurs phasor noise's profile at the one local "
                                       "frequency F0·ω0 of anisotropic noise: drop --filter, or "
                                       "use one anisotropic noise (docs/spec.md §10)")

    def _signal_dict(self) -> dict:
        """signal, profile, duty: each stored only when not its default (files made without
        them stay byte-identical)."""
        defaults = {f.name: f.default for f in dataclasses.fields(self)}
        return {key: getattr(self, key) for key in SIGNAL_KEYS
                if getattr(self, key) != defaults[key]}

    def _check_camera(self):
        """The pitch: the plane's tilt (0, 90], else the orbit's elevation [−90, 90] (the
        camera's other settings: their rows); the plane is not tileable."""
        pitch = (0.0, 90.0, True) if self.view == "plane" else (-90.0, 90.0, False)
        object.__setattr__(self, "pitch", in_range("pitch", self.pitch, *pitch[:2],
                                                   open_low=pitch[2]))
        if self.view == "plane" and self.tileable:
            raise ParamError("tileable", "the plane view is not tileable")

    def _check_mesh(self):
        """The mesh views' settings (docs/spec.md §13): a mesh, surface noise ``surface`` or
        ``solid``, mesh scale (0, 1e6] noise px per mesh unit, distance (1, 1e4] bounding
        radii, shading a bool; anisotropic or isotropic noise, not tileable."""
        if not isinstance(self.shading, bool):
            raise ParamError("shading", f"expected true or false, got {self.shading!r}")
        if self.view not in MESH_VIEWS:
            return
        if not isinstance(self.mesh, str) or not self.mesh:
            raise ParamError("mesh", f"--view {self.view} needs --mesh FILE or one of "
                                     "sphere, torus, plane, knot")
        if self.tileable:
            raise ParamError("tileable", "the mesh views are not tileable")
        for _, params in self.noises:
            if params.mode not in ("anisotropic", "isotropic"):
                raise ParamError("mode", f"the mesh views draw anisotropic or isotropic noise, "
                                         f"got {params.mode!r}")

    def _filter_dict(self) -> dict:
        """The filter settings, stored only when on (unfiltered metadata stays as it was)."""
        values = {"filter": True, "filter_width": self.filter_width} if self.filter else {}
        if self.view == "plane":  # the camera: stored with the view that uses it
            values.update({key: getattr(self, key) for key in CAMERA_KEYS})
        if self.view in MESH_VIEWS:  # the mesh and its orbit camera, with the mesh views only
            values.update({key: getattr(self, key) for key in (*MESH_KEYS, "pitch", "fov", "yaw")})
            if self.direction is not None:  # the surface noise's 3-D direction (§13), any dim
                values["direction"] = list(self.direction)
        return values

    @property
    def footprint(self):
        """The pixel footprint S = s² J Jᵀ (noise px², (2, 2)) of the flat views, J = I/zoom;
        all zeros without the filter."""
        import numpy as np

        if not self.filter:
            return np.zeros((2, 2))
        from ..l09.filtering import footprint, zoom_jacobian  # loaded with the first filtered scene

        return footprint(zoom_jacobian(self.zoom), self.filter_width)

    @property
    def filtered_sigma(self) -> float:
        """σ of the image's noise after the pixel filter (closed form; σ without the filter,
        and in the mesh views, whose footprint varies per pixel)."""
        from ..l09.filtering import variance

        if self.view in MESH_VIEWS:
            return self.sigma
        if self.dim == 3:  # the filtered slice (docs/spec.md §12)
            from ..solid.spectrum import filtered_variance

            return math.sqrt(float(filtered_variance(self.solid, self.footprint)))
        return math.sqrt(sum(w * w * float(variance(p, self.footprint)) for w, p in self.noises))

    @classmethod
    def from_dict(cls, values: dict) -> Scene:
        values = dict(values)
        params = GaborParams.from_dict(values.pop("params", {}))
        unknown = set(values) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise ParamError(sorted(unknown)[0], "unknown setting")
        for key in ("center", "period"):
            if values.get(key) is not None:
                values[key] = tuple(values[key])
        if "layers" in values:
            values["layers"] = tuple(Layer.from_dict(layer) for layer in values["layers"])
        if "blender" in values:
            values["blender"] = BlenderParams.from_dict(values["blender"])
        return cls(params=params, **values)


def parse_display(value) -> tuple | None:
    """A design's display key: None, or {mean, contrast} / (mean, contrast) → (mean, contrast),
    mean finite, contrast in (0, 1e6]; else ParamError (--display)."""
    if value is None:
        return None
    if isinstance(value, dict):
        if set(value) != set(DISPLAY_KEYS):
            raise ParamError("display", f"expected a table {{mean, contrast}}, got {value!r}")
        value = tuple(value[key] for key in DISPLAY_KEYS)
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise ParamError("display", f"expected a table {{mean, contrast}}, got {value!r}")
    return (finite("display", value[0]),
            in_range("display", value[1], 0.0, 1e6, open_low=True))
