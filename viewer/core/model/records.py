"""The records a Scene is made of (docs/spec.md §1, §3, §4, §10, §12, §13), each with its own
checks: the frame, the spectral views' settings, the pixel filter, the plane camera, the
look (signal and colours), the mesh views' surface and the noise's dimension.

A record checks what it holds alone (ranges from the settings table,
viewer.core.model.settings); rules that join records (a pitch whose range depends on the
view, a tileable frame in a view that cannot tile) are the Scene's. ``FLAT`` names each
field as the command line and the metadata spell it (``spectrum_window`` is
``spectra.window``): the Scene takes and shows them by those names. numpy-free.
"""

from __future__ import annotations

import dataclasses
import math

from .checks import ParamError, finite, in_range, integer, quoted
from .frozen import Frozen, frozen
from .settings import BY_KEY
from ..image.colormap import parse_colormap
from .params import Layer
from ..solid.settings import check_elevations, parse_direction

SIZE_MAX = 65536
DISPLAY_KEYS = ("mean", "contrast")  # a design's display key (Look.display)


def checked(record, keys: dict):
    """Each field of `record` checked by its settings row (field → settings key)."""
    for field, key in keys.items():
        object.__setattr__(record, field, BY_KEY[key].check(getattr(record, field)))


def switch(flag: str, value) -> bool:
    """`value` if it is a bool, else ParamError naming `flag`."""
    if not isinstance(value, bool):
        raise ParamError(flag, f"expected true or false, got {quoted(value)}")
    return value


@frozen
class Frame(Frozen):
    """The image's frame (docs/spec.md §1): W × H output pixels around `center` (noise px,
    y up) at `zoom` output px per noise px; `tileable` makes the noise periodic over the
    output, `period` pins that period in noise px (None, and any value equal to the
    default W/zoom × H/zoom: the default)."""

    width: int = 512
    height: int = 512
    center: tuple = (0.0, 0.0)
    zoom: float = 1.0
    tileable: bool = False
    period: tuple | None = None

    def __post_init__(self):
        object.__setattr__(self, "width", integer("size", self.width, 1, SIZE_MAX))
        object.__setattr__(self, "height", integer("size", self.height, 1, SIZE_MAX))
        if not isinstance(self.center, (tuple, list)) or len(self.center) != 2:
            raise ParamError("center", f"expected X,Y, got {quoted(self.center)}")
        object.__setattr__(self, "center", tuple(finite("center", c) for c in self.center))
        checked(self, {"zoom": "zoom"})
        switch("tileable", self.tileable)
        object.__setattr__(self, "period", self._period())

    def _period(self):
        """`period` as two positive numbers, or None (not tileable, or the default)."""
        if self.period is None:
            return None
        if not isinstance(self.period, (tuple, list)) or len(self.period) != 2:
            raise ParamError("period", f"expected [X, Y] noise px, got {quoted(self.period)}")
        period = tuple(in_range("period", p, 0.0, 1e12, open_low=True) for p in self.period)
        return None if not self.tileable or period == self.default_period else period

    @property
    def default_period(self) -> tuple[float, float]:
        return (self.width / self.zoom, self.height / self.zoom)

    @property
    def tile_period(self) -> tuple[float, float]:
        """The tileable period in noise px: `period`, or W/zoom × H/zoom."""
        return self.period or self.default_period


@frozen
class Spectra(Frozen):
    """The spectral views (docs/spec.md §3): they reach ±`fmax` cycles/px; the spectral sums
    span (2·window + 1)² cells; linear or log `scale`; the periodogram's data `taper`."""

    fmax: float = 0.5
    window: int = 1
    scale: str = "linear"
    taper: str = "none"

    def __post_init__(self):
        checked(self, {"fmax": "fmax", "window": "spectrum_window", "scale": "spectrum_scale",
                       "taper": "taper"})


@frozen
class Antialias(Frozen):
    """The pixel filter (docs/spec.md §2, Anti-aliasing): `on`, a Gaussian pixel of std
    `width` output px."""

    on: bool = False
    width: float = 0.5

    def __post_init__(self):
        switch("filter", self.on)
        checked(self, {"width": "filter_width"})


@frozen
class Camera(Frozen):
    """The camera of the plane view (docs/spec.md §4) and the mesh view's orbit (§13): the
    plane camera's `height` (noise px), `pitch` (the plane's tilt or the orbit's elevation:
    its range is the view's, checked by the Scene), `fov` and `yaw` (degrees)."""

    height: float = 100.0
    pitch: float = 20.0
    fov: float = 60.0
    yaw: float = 0.0

    def __post_init__(self):
        checked(self, {"height": "camera_height", "fov": "fov", "yaw": "yaw"})
        object.__setattr__(self, "pitch", finite("pitch", self.pitch))


@frozen
class Look(Frozen):
    """What a pixel shows (docs/spec.md §10, §7): the `signal` of the complex sum, phasor
    noise's `profile` and square `duty`, the `colormap`, and `display` = (mean, contrast)
    replacing 0.5 + 0.5 N/(3σ) by mean + contrast · N/σ (a fitted design's; None keeps it)."""

    signal: str = "value"
    profile: str = "sine"
    duty: float = 0.5
    colormap: object = "grey"
    display: tuple | None = None

    def __post_init__(self):
        checked(self, {"signal": "signal", "profile": "profile"})
        duty = finite("duty", self.duty, "in (0, 1)")
        if not 0.0 < duty < 1.0:
            raise ParamError("duty", f"must be in (0, 1), got {quoted(self.duty)}")
        object.__setattr__(self, "duty", duty)
        object.__setattr__(self, "colormap", parse_colormap(self.colormap))
        object.__setattr__(self, "display", parse_display(self.display))


@frozen
class Surface(Frozen):
    """The mesh views (docs/spec.md §13): the `mesh` (a file or a built-in name), the surface
    `noise` (surface or solid), `scale` noise px per mesh unit, the orbit's `distance` in
    bounding radii, Lambert `shading` and the surface noise's `fade` at its singular points."""

    mesh: str | None = None
    noise: str = "surface"
    scale: float = 100.0
    distance: float = 3.0
    shading: bool = True
    fade: float = 0.0

    def __post_init__(self):
        checked(self, {"noise": "surface_noise", "scale": "mesh_scale", "distance": "distance",
                       "fade": "surface_fade"})
        switch("shading", self.shading)


@frozen
class Dimension(Frozen):
    """The noise's dimension (docs/spec.md §12): 2, or 3 with the slice at height `z`; the
    3-D anisotropic `direction` (X, Y, Z as given, not all 0; None: (cos ω0, sin ω0, 0)) and
    the band-limited elevations (rad)."""

    dim: int = 2
    z: float = 0.0
    direction: tuple | None = None
    elevation_min: float = -math.pi / 2
    elevation_max: float = math.pi / 2

    def __post_init__(self):
        checked(self, {"dim": "dim", "z": "z"})
        object.__setattr__(self, "direction", parse_direction(self.direction))
        low, high = check_elevations(self.elevation_min, self.elevation_max)
        object.__setattr__(self, "elevation_min", low)
        object.__setattr__(self, "elevation_max", high)


CONTRAST_MAX = 1e6  # a design's display contrast: (0, CONTRAST_MAX]
CHANNELS = 3  # a colour design's decorrelated channels
QUANTILES = (2, 256)  # … each with this many values of its quantile map
COLOUR_KEYS = ("mean", "basis", "quantiles")  # a params file's [colour] table


@frozen
class Colour(Frozen):
    """A colour design (docs/spec.md §7): three decorrelated channels drawn as independent
    noises N_k and mapped back to RGB = `mean` + Σ_k Q_k(N_k/σ_k) · `basis`[k], Q_k the
    channel's quantile map (its `quantiles` at the standard normal quantiles of
    (j + ½)/n, linear between, constant beyond the ends). Channel 0 is the scene's own
    layers; `layers` holds channel 1's and channel 2's. Flag ``colour`` in its errors."""

    mean: tuple
    basis: tuple
    quantiles: tuple
    layers: tuple = ((), ())

    def __post_init__(self):
        object.__setattr__(self, "mean", _vector(self.mean, "mean"))
        basis = _rows(self.basis, "basis", CHANNELS)
        object.__setattr__(self, "basis", tuple(_vector(row, "basis") for row in basis))
        quantiles = tuple(_vector(row, "quantiles", None) for row in
                          _rows(self.quantiles, "quantiles", CHANNELS))
        low, high = QUANTILES
        if len({len(q) for q in quantiles}) != 1 or not low <= len(quantiles[0]) <= high or \
                any(b < a for q in quantiles for a, b in zip(q, q[1:])):
            raise ParamError("colour", f"quantiles: expected {CHANNELS} rising lists of "
                                       f"{low} … {high} values, all as long")
        object.__setattr__(self, "quantiles", quantiles)
        layers = _rows(self.layers, "layers", CHANNELS - 1)
        for part in layers:
            if not 1 <= len(part) <= 16 or not all(isinstance(x, Layer) for x in part):
                raise ParamError("colour", "channels 1 and 2 need 1 … 16 layers each")
        object.__setattr__(self, "layers", tuple(tuple(part) for part in layers))

    def to_dict(self, layers: bool = True) -> dict:
        values = {"mean": list(self.mean), "basis": [list(row) for row in self.basis],
                  "quantiles": [list(row) for row in self.quantiles]}
        if layers:
            values["layers"] = [[layer.to_dict() for layer in part] for part in self.layers]
        return values

    @classmethod
    def from_dict(cls, values) -> Colour:
        """A [colour] table (mean, basis, quantiles; the metadata's also layers)."""
        if not isinstance(values, dict) or not set(COLOUR_KEYS) <= set(values) <= \
                {*COLOUR_KEYS, "layers"}:
            raise ParamError("colour", f"expected a table {{{', '.join(COLOUR_KEYS)}}}, got "
                                       f"{quoted(values)}")
        layers = _rows(values.get("layers", [[], []]), "layers", CHANNELS - 1)
        return cls(values["mean"], values["basis"], values["quantiles"],
                   tuple(tuple(Layer.from_dict(x) if isinstance(x, dict) else x for x in part)
                         for part in layers))


def _rows(value, name: str, count: int) -> tuple:
    if not isinstance(value, (tuple, list)) or len(value) != count:
        raise ParamError("colour", f"{name}: expected {count} lists, got {quoted(value)}")
    return tuple(value)


def _vector(value, name: str, size: int | None = CHANNELS) -> tuple:
    if not isinstance(value, (tuple, list)) or (size is not None and len(value) != size):
        raise ParamError("colour", f"{name}: expected {size or 'a list of'} finite numbers, "
                                   f"got {quoted(value)}")
    return tuple(finite("colour", v) for v in value)


def parse_display(value) -> tuple | None:
    """A design's display key: None, or {mean, contrast} / (mean, contrast) → (mean, contrast),
    mean finite, contrast in (0, 1e6]; else ParamError (--display)."""
    if value is None:
        return None
    if isinstance(value, dict):
        if set(value) != set(DISPLAY_KEYS):
            raise ParamError("display", f"expected a table {{mean, contrast}}, got {quoted(value)}")
        value = tuple(value[key] for key in DISPLAY_KEYS)
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise ParamError("display", f"expected a table {{mean, contrast}}, got {quoted(value)}")
    return (finite("display", value[0]),
            in_range("display", value[1], 0.0, CONTRAST_MAX, open_low=True))


RECORDS = {"frame": Frame, "spectra": Spectra, "antialias": Antialias, "camera": Camera,
           "look": Look, "surface": Surface, "dimension": Dimension}
# the fields by the names of the command line and the metadata: name → (record, field)
FLAT = {**{name: ("frame", name) for name in ("width", "height", "center", "zoom", "tileable",
                                               "period")},
        "fmax": ("spectra", "fmax"), "spectrum_window": ("spectra", "window"),
        "spectrum_scale": ("spectra", "scale"), "taper": ("spectra", "taper"),
        "filter": ("antialias", "on"), "filter_width": ("antialias", "width"),
        "camera_height": ("camera", "height"), "pitch": ("camera", "pitch"),
        "fov": ("camera", "fov"), "yaw": ("camera", "yaw"),
        **{name: ("look", name) for name in ("signal", "profile", "duty", "colormap", "display")},
        "mesh": ("surface", "mesh"), "surface_noise": ("surface", "noise"),
        "mesh_scale": ("surface", "scale"), "distance": ("surface", "distance"),
        "shading": ("surface", "shading"), "surface_fade": ("surface", "fade"),
        **{name: ("dimension", name) for name in ("dim", "z", "direction", "elevation_min",
                                                   "elevation_max")}}


def routed(kwargs: dict) -> dict:
    """Scene's keyword arguments with every flat name (``zoom``, ``spectrum_window``) put into
    its record, over the record given (or the default one)."""
    flat = [name for name in kwargs if name in FLAT]
    if not flat:
        return kwargs
    kwargs = dict(kwargs)
    changes: dict[str, dict] = {}
    for name in flat:
        record, field = FLAT[name]
        changes.setdefault(record, {})[field] = kwargs.pop(name)
    for record, fields in changes.items():
        base = kwargs.get(record)
        kwargs[record] = RECORDS[record](**fields) if base is None else \
            dataclasses.replace(base, **fields)
    return kwargs
