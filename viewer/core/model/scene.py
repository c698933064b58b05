"""What to render: the scene (noise parameters, frame of docs/spec.md §1, view of docs/spec.md §4), its
checks and metadata, and its frame maths (pixel offsets, spectrum grid, the cell anchor).
numpy only.

The views' names and costs live in viewer.core.model.views, the 3-D settings' checks in
viewer.core.solid.settings; both are importable from here too.
"""

from __future__ import annotations

import dataclasses
import math
from operator import attrgetter

from .checks import ParamError, in_range, quoted
from .frozen import Frozen, frozen
from ..image.colormap import colormap_to_json, is_grey
from .grid import CELL_PERIOD, CellAnchor, CellGrid
from ..blender.node import DEFAULT_DIRECTION, BlenderParams, check_blender_scene
from .noisemodels import NoiseModel, model_of
from .params import GaborParams, Layer
from .records import (DISPLAY_KEYS, FLAT, RECORDS, SIZE_MAX, Antialias, Camera,  # noqa: F401
                      Colour, Dimension, Frame, Look, Spectra, Surface, parse_display, routed)
from .settings import BY_KEY, GENERATORS, PROFILES, SETTINGS, SIGNALS, keys  # noqa: F401
from ..solid.settings import check_solid
from .views import (
    COLOUR_VIEWS, MESH_VIEWS, PANEL_LAYOUT, SIGNAL_VIEWS, SPECTRAL_VIEWS, SURFACE_NOISES, VIEWS,
    is_complex, work_per_pixel)  # (re-exported: the views' own module)

MESH_KEYS = keys("mesh")  # the mesh views' settings
LAYERS_MAX = 16  # a layered design sums at most this many noises
CAMERA_KEYS = keys("camera")  # the plane view's camera


@frozen
class Scene(Frozen):
    """What to render: the noise, the view (docs/spec.md §4) and the records that say how —
    frame (docs/spec.md §1), spectra, antialias, camera, look, surface, dimension
    (viewer.core.model.records), each with its own checks; this class checks what joins
    them.

    `layers` makes the image the weighted sum of several independent noises (then `params`
    is the first layer's); `generator` picks the paper's noise or Blender's node, whose
    inputs `blender` holds. Every record field is also taken and shown by its flat name
    (``Scene(zoom=2)``, ``scene.spectrum_window``, ``dataclasses.replace(scene, fov=40)``:
    records.FLAT), as the command line and the metadata spell it.
    """

    params: GaborParams = GaborParams()
    view: str = "noise"
    layers: tuple[Layer, ...] = ()
    generator: str = "l09"
    blender: BlenderParams = BlenderParams()
    frame: Frame = Frame()
    spectra: Spectra = Spectra()
    antialias: Antialias = Antialias()
    camera: Camera = Camera()
    look: Look = Look()
    surface: Surface = Surface()
    dimension: Dimension = Dimension()
    colour: Colour | None = None

    def __post_init__(self):
        layers = tuple(self.layers)
        if not all(isinstance(layer, Layer) for layer in layers):
            raise TypeError("Scene.layers must hold Layer objects")
        if len(layers) > LAYERS_MAX:
            raise ParamError("params", f"at most {LAYERS_MAX} layers, got {len(layers)}")
        object.__setattr__(self, "layers", layers)
        for key in ("view", "generator"):
            object.__setattr__(self, key, BY_KEY[key].check(getattr(self, key)))
        for name, record in RECORDS.items():
            if not isinstance(getattr(self, name), record):
                raise TypeError(f"Scene.{name} must be a {record.__name__}")
        if layers:
            object.__setattr__(self, "params", layers[0].params)
        if not isinstance(self.params, GaborParams):
            raise TypeError("Scene.params must be a GaborParams")
        self._check_camera()
        self._check_mesh()
        self._check_signal()
        self._check_colour()
        if not isinstance(self.blender, BlenderParams):
            raise TypeError("Scene.blender must be a BlenderParams")
        check_solid(self)
        if self.generator == "blender":
            self._sync_blender()
            check_blender_scene(self)
        for _, params in self.noises:
            self.grid(params)  # a tileable frame too small for a kernel fails here

    @property
    def model(self) -> NoiseModel:
        """The noise model this scene draws (viewer.core.model.noisemodels)."""
        return model_of(self)

    @property
    def tile_period(self) -> tuple[float, float]:
        """The tileable period in noise px: `period`, or W/zoom × H/zoom."""
        return self.frame.tile_period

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
        """Standard deviation of the image's noise: the mesh views' surface noise's, else the
        model's (sqrt(Σ weight² σᵢ²) over independent layers)."""
        if self.view in MESH_VIEWS:  # the surface noise's own (viewer.core.surface.noise)
            from ..surface.params import variance

            return math.sqrt(sum(w * w * variance(p, self.surface_noise) for w, p in self.noises))
        return self.model.sigma(self)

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
        """The metadata's scene (docs/spec.md §4): the noise, size and layers, every setting
        whose row says it is stored for this scene (settings.Setting.stored), a pinned period,
        a design's display key and the node's inputs with the blender generator."""
        values = {"params": self.params.to_dict(), "width": self.width, "height": self.height,
                  "layers": [layer.to_dict() for layer in self.layers]}
        values.update({s.key: _json(getattr(self, s.key)) for s in SETTINGS
                       if s.stored is not None and s.stored(self)})
        values["colormap"] = colormap_to_json(self.colormap)
        if self.period:
            values["period"] = list(self.period)
        if self.display:
            values["display"] = dict(zip(DISPLAY_KEYS, self.display))
        if self.model.node:
            values["blender"] = self.blender.to_dict()
        if self.colour is not None:
            values["colour"] = self.colour.to_dict()
        return values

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

    def _check_signal(self):
        """Phasor noise and the filter: only for one anisotropic noise (the look's own checks:
        viewer.core.model.records.Look). The generator decides what each signal means."""
        if self.signal == "phasor" and self.filter and (
                self.layers or self.params.mode != "anisotropic"):
            raise ParamError("signal", "--filter blurs phasor noise's profile at the one local "
                                       "frequency F0·ω0 of anisotropic noise: drop --filter, or "
                                       "use one anisotropic noise (docs/spec.md §10)")

    @property
    def coloured(self) -> bool:
        """Whether the image is a colour design's RGB (docs/spec.md §7): its noise, plane,
        mesh views and panels."""
        return self.colour is not None and self.view in COLOUR_VIEWS

    @property
    def channels(self) -> list:
        """A colour design's three channels as grey scenes (channel 0: the scene's layers),
        each drawn as a layered design is; [] without a colour design."""
        if self.colour is None:
            return []
        grey = dataclasses.replace(self, colour=None)
        return [grey] + [dataclasses.replace(grey, layers=part) for part in self.colour.layers]

    def _check_colour(self):
        """A colour design (records.Colour): a layered design of the paper's 2-D noise, its
        value not colour-mapped (the channels' quantile maps colour it)."""
        if self.colour is None:
            return
        if not isinstance(self.colour, Colour):
            raise TypeError("Scene.colour must be a Colour")
        if not self.layers:
            raise ParamError("colour", "a colour design needs its channel 0 layers")
        refused = (("colormap", not is_grey(self.colormap)),
                   ("signal", self.signal != "value"),
                   ("generator", self.generator != "l09"), ("dim", self.dim != 2))
        for flag, wrong in refused:
            if wrong:
                raise ParamError(flag, "a colour design draws the 2-D noise's value, "
                                       "coloured by its channels (drop the flag)")
        for k, part in enumerate(self.colour.layers, 1):  # the mesh views' modes (§13)
            modes = {layer.params.mode for layer in part} - {"anisotropic", "isotropic"}
            if self.view in MESH_VIEWS and modes:
                raise ParamError("mode", f"the mesh views draw anisotropic or isotropic noise, "
                                         f"got {quoted(min(modes))} in colour channel {k}")

    def _check_camera(self):
        """The pitch: the plane's tilt (0, 90], else the orbit's elevation [−90, 90] (the
        camera's other settings: their rows); the plane is not tileable."""
        pitch = (0.0, 90.0, True) if self.view == "plane" else (-90.0, 90.0, False)
        in_range("pitch", self.pitch, *pitch[:2], open_low=pitch[2])
        if self.view == "plane" and self.tileable:
            raise ParamError("tileable", "the plane view is not tileable")

    def _check_mesh(self):
        """The mesh views (docs/spec.md §13; the surface's own checks: records.Surface): a
        mesh, anisotropic or isotropic noise, not tileable."""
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
                                         f"got {quoted(params.mode)}")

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
        """σ of the image's noise after the pixel filter (the model's closed form; σ in the
        mesh views, whose footprint varies per pixel)."""
        if self.view in MESH_VIEWS:
            return self.sigma
        return self.model.filtered_sigma(self)

    @classmethod
    def from_dict(cls, values: dict) -> Scene:
        values = dict(values)
        params = GaborParams.from_dict(values.pop("params", {}))
        unknown = set(values) - set(FLAT) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise ParamError(sorted(unknown)[0], "unknown setting")
        for key in ("center", "period"):
            if values.get(key) is not None:
                values[key] = tuple(values[key])
        if "layers" in values:
            values["layers"] = tuple(Layer.from_dict(layer) for layer in values["layers"])
        if "blender" in values:
            values["blender"] = BlenderParams.from_dict(values["blender"])
        if values.get("colour") is not None:
            values["colour"] = Colour.from_dict(values["colour"])
        return cls(params=params, **values)


_record_init = Scene.__init__


def _init(self, *args, **kwargs):
    _record_init(self, *args, **routed(kwargs))


_init.__doc__ = "Scene(params, view, …, frame, …, zoom=…): flat names go into their records."
_init.__qualname__, _init.__signature__ = _record_init.__qualname__, _record_init.__signature__
Scene.__init__ = _init
for _name, (_record, _field) in FLAT.items():  # scene.zoom is scene.frame.zoom
    setattr(Scene, _name, property(attrgetter(f"{_record}.{_field}")))


def _json(value):
    """A setting's value as JSON holds it: tuples as lists."""
    return list(value) if isinstance(value, tuple) else value
