"""Blender's Gabor Texture node (Blender ≥ 4.3), reimplemented: the numpy twin of
shaders/lib/blender_gabor.glsl, line for line (docs/spec.md §11). numpy only.

The node, as its documentation and the published algorithm describe it (Lagae et al. 2009
with Tavernier et al. 2019's stratified impulses and Bernoulli weights, Tricard et al. 2019's
phase and intensity), and as renders of bpy 5.0 confirm (tests/test_blender.py):

- noise space p = Vector · Scale (float32); unit cells; the 3×3 (3-D: 3×3×3) cells around
  floor(p); 8 impulses per cell, impulse k drawing from Jenkins' lookup3 hash of the float32
  bits of (cell, 3k) (orientation), (cell, 3k + 1) (position) and (cell, 3k + 2) (weight);
- kernel, d the offset from the impulse (|d| < 1):
  ``(0.5 + 0.5 cos(π|d|²)) · exp(−π|d|²) · exp(2πi F d·ω)``, weight ±1 (hash < ½ → −1);
- orientation ω: 2-D angle Orientation + (u − ½)·π·(1 − Anisotropy); 3-D: the unit
  Direction, or with isotropy > 0 its spherical angles (inclination, azimuth) plus
  (u₁, u₂)·π·(1 − Anisotropy);
- outputs of the complex sum S: Value = 0.5 + 0.5·Im S/(6σ), Phase = (atan2(Im S, Re S) + π)/2π,
  Intensity = |S|/(6σ), with σ² = 8 · ½ · ¼ = 1 (2-D) and 8 · ½ · 1/(4√2) (3-D).

The integer hash is bit-exact with the shader; the sums are float64 (GLSL float32).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.checks import ParamError, finite, quoted
from ..model.settings import BY_KEY
from ..model.frozen import Frozen, frozen

IMPULSES = 8  # impulses per cell (stratified: a fixed count)
SIGMA = {2: math.sqrt(IMPULSES * 0.5 * 0.25), 3: math.sqrt(IMPULSES * 0.5 / (4 * math.sqrt(2)))}
OUTPUTS = ("value", "phase", "intensity")  # the node's sockets, as --signal names them
FREQUENCY_MIN = 0.001  # the node clamps Frequency from below
HASH_INIT = 0xDEADBEEF  # lookup3's initial value, + (length in bytes) + 13
DEFAULT_DIRECTION = (math.sqrt(2.0), math.sqrt(2.0), 0.0)  # the node's Orientation 3D
_U32 = np.uint32
_TO_UNIT = np.float32(1.0 / 4294967295.0)  # = 2⁻³² in float32


@frozen
class BlenderParams(Frozen):
    """The node's inputs: Scale, Frequency, Anisotropy (0…1), Orientation (2-D angle, rad, or
    3-D direction), the dimension (2 or 3) and the slice z of the 3-D node (Vector z)."""

    scale: float = 5.0
    frequency: float = 2.0
    anisotropy: float = 1.0
    orientation: float = math.pi / 4
    dim: int = 2
    direction: tuple[float, float, float] = DEFAULT_DIRECTION
    z: float = 0.0

    def __post_init__(self):
        for name in ("scale", "frequency", "anisotropy"):  # their rows: blender_scale, …
            object.__setattr__(self, name, BY_KEY[f"blender_{name}"].check(getattr(self, name)))
        object.__setattr__(self, "orientation", finite("omega0", self.orientation))
        if self.dim not in (2, 3):
            raise ParamError("dim", f"expected 2 or 3, got {quoted(self.dim)}")
        direction = tuple(finite("direction", c) for c in self.direction)
        if len(direction) != 3 or not any(direction):
            raise ParamError("direction", f"expected X,Y,Z not all 0, got {quoted(self.direction)}")
        object.__setattr__(self, "direction", direction)
        object.__setattr__(self, "z", finite("z", self.z))
        if self.dim == 3 and self.anisotropy < 1.0 and direction[0] == direction[1] == 0.0:
            raise ParamError("direction", "along the z axis the node has no azimuth to jitter "
                                          "(Blender renders NaN, shown as 0) unless "
                                          "--blender-anisotropy is 1: tilt it")

    @property
    def carrier_frequency(self) -> float:
        """Frequency as the kernels use it: the node clamps it from below (FREQUENCY_MIN)."""
        return max(FREQUENCY_MIN, self.frequency)

    @property
    def isotropy(self) -> float:
        return 1.0 - self.anisotropy

    @property
    def unit_direction(self) -> np.ndarray:
        """The 3-D orientation normalised (float32, as the node normalises it)."""
        d = np.asarray(self.direction, dtype=np.float32)
        return d / np.float32(np.sqrt(np.sum(d * d, dtype=np.float32)))

    def to_dict(self) -> dict:
        """The node's own inputs (a Scene stores dim, z and direction itself, §12)."""
        return {"scale": self.scale, "frequency": self.frequency,
                "anisotropy": self.anisotropy, "orientation": self.orientation}

    @classmethod
    def from_dict(cls, values: dict) -> BlenderParams:
        values = dict(values)
        if "direction" in values:
            values["direction"] = tuple(values["direction"])
        return cls(**values)


NOT_APPLICABLE = {"K": "K", "a": "a", "F0": "F0", "impulses": "impulses", "mode": "mode",
                  "seed": "seed", "F0_min": "F0-min", "F0_max": "F0-max",
                  "omega_min": "omega-min", "omega_max": "omega-max", "atoms": "atoms"}
BLENDER_SIGNALS = OUTPUTS  # value, phase, intensity; imag and phasor are not the node's


def check_blender_scene(scene) -> None:
    """ParamError naming the first setting a scene of the blender generator cannot have:
    the l09 parameters (the node has its own; the orientation is BlenderParams'), layers,
    --tileable, --filter, a view other than noise, a signal the node has no output for."""
    from ..model.params import GaborParams

    if scene.layers:
        raise ParamError("generator", "layers cannot mix generators: a blender scene is one "
                                      "node, without [[layer]] tables")
    defaults = GaborParams()
    for key, flag in NOT_APPLICABLE.items():
        if getattr(scene.params, key) != getattr(defaults, key):
            raise ParamError(flag, "does not apply to --generator blender (its inputs: "
                                   "--blender-scale, --blender-frequency, --blender-anisotropy, "
                                   "--omega0)")
    refusals = (("tileable", scene.tileable, "Blender's node is not periodic"),
                ("filter", scene.filter, "Blender's node has no filtered form: drop --filter"),
                ("view", scene.view != "noise", f"--generator blender draws the noise view "
                 f"only, got {quoted(scene.view)}"),
                ("signal", scene.signal not in BLENDER_SIGNALS, "the node's outputs are "
                 f"{', '.join(BLENDER_SIGNALS)}, got {quoted(scene.signal)}"),
                ("profile", scene.profile != "sine", "phasor profiles do not apply to the node"),
                ("duty", scene.duty != 0.5, "phasor profiles do not apply to the node"),
                ("display", scene.display is not None, "a design's display key does not apply "
                 "to the node: its outputs are in [0, 1] already"),
                ("elevation-min", (scene.elevation_min, scene.elevation_max)
                 != (-math.pi / 2, math.pi / 2), "band-limited elevations do not apply to "
                 "the node (its jitter is Anisotropy's)"))
    for flag, refused, why in refusals:
        if refused:
            raise ParamError(flag, why)


def render(scene, rows: tuple[int, int] | None = None,
           cols: tuple[int, int] | None = None) -> np.ndarray:
    """The numpy twin of the blender generator: the output `scene.signal` (float32, H×W, or
    the rows (first, count) and columns (left, count)), at Vectors centre + offset/zoom
    (docs/spec.md §1, §11)."""
    px, py = scene.pixel_offsets()
    if rows is not None:
        py = py[rows[0]:rows[0] + rows[1]]
    if cols is not None:
        px = px[cols[0]:cols[0] + cols[1]]
    vector = vectors(scene.center, scene.zoom, (px, py), scene.blender.z)
    return node(vector, scene.blender)[scene.signal].astype(np.float32)


def kernel(scene, rows: tuple[int, int] | None = None) -> np.ndarray:
    """The node's kernel centred on the view (the preview window's kernel panel, docs/spec.md
    §11): ½ + ½·Im of impulse() of weight +1, the part of it the Value output sums, at
    d = Scale · offset/zoom, with ω the Orientation (2-D) or the unit direction (3-D: the
    kernel's slice through its centre, d_z = 0). float32, H×W or the rows (first, count)."""
    b = scene.blender
    px, py = scene.pixel_offsets()
    if rows is not None:
        py = py[rows[0]:rows[0] + rows[1]]
    dx, dy = np.meshgrid(px * (b.scale / scene.zoom), py * (b.scale / scene.zoom))
    if b.dim == 3:
        d, omega = np.stack([dx, dy, np.zeros_like(dx)], -1), b.unit_direction
    else:
        d, omega = np.stack([dx, dy], -1), np.array([math.cos(b.orientation),
                                                     math.sin(b.orientation)])
    _, im = impulse(d, omega, 1.0, b.carrier_frequency)
    return (0.5 + 0.5 * im).astype(np.float32)


# --- lookup3 (Jenkins), on uint32 arrays --------------------------------------------------

def _rot(x, k: int):
    return (x << _U32(k)) | (x >> _U32(32 - k))


def _mix(a, b, c):
    a = a - c; a = a ^ _rot(c, 4); c = c + b    # noqa: E702 (the rounds read as one block)
    b = b - a; b = b ^ _rot(a, 6); a = a + c    # noqa: E702
    c = c - b; c = c ^ _rot(b, 8); b = b + a    # noqa: E702
    a = a - c; a = a ^ _rot(c, 16); c = c + b   # noqa: E702
    b = b - a; b = b ^ _rot(a, 19); a = a + c   # noqa: E702
    c = c - b; c = c ^ _rot(b, 4); b = b + a    # noqa: E702
    return a, b, c


def _final(a, b, c):
    c = (c ^ b) - _rot(b, 14)
    a = (a ^ c) - _rot(c, 11)
    b = (b ^ a) - _rot(a, 25)
    c = (c ^ b) - _rot(b, 16)
    a = (a ^ c) - _rot(c, 4)
    b = (b ^ a) - _rot(a, 14)
    c = (c ^ b) - _rot(b, 24)
    return c


def bits(x) -> np.ndarray:
    """The IEEE bits of float32 values (uint32), as the hash reads the cell coordinates."""
    return np.ascontiguousarray(x, dtype=np.float32).view(_U32)


def hash3(x, y, z) -> np.ndarray:
    """lookup3 of three float32 keys → uint32 (the 2-D node's hash)."""
    a = b = c = _U32(HASH_INIT + 12 + 13)
    return _final(a + bits(x), b + bits(y), c + bits(z))


def hash4(x, y, z, w) -> np.ndarray:
    """lookup3 of four float32 keys → uint32 (the 3-D node's hash)."""
    a = b = c = _U32(HASH_INIT + 16 + 13)
    a, b, c = _mix(a + bits(x), b + bits(y), c + bits(z))
    return _final(a + bits(w), b, c)


def unit(h) -> np.ndarray:
    """A uint32 hash as a float in [0, 1]: float32(h) · 2⁻³² (float32; 1.0 can occur)."""
    return h.astype(np.float32) * _TO_UNIT


# --- the noise --------------------------------------------------------------------------

def impulse(d: np.ndarray, omega: np.ndarray, weight_u, frequency: float):
    """One impulse's term at offsets d from it (shape (..., n)), unit orientation omega:
    ±(½ + ½ cos π|d|²) exp(−π|d|²) e^{2πi F d·ω} inside |d| < 1 (− where weight_u < ½),
    0 outside. Returns (real, imaginary), float64."""
    d2 = np.sum(d.astype(np.float64) ** 2, axis=-1)
    phase = 2 * math.pi * frequency * np.sum(d * omega, axis=-1)
    envelope = (0.5 + 0.5 * np.cos(math.pi * d2)) * np.exp(-math.pi * d2)
    inside = np.where(d2 < 1.0, np.where(weight_u < 0.5, -1.0, 1.0), 0.0)
    return inside * envelope * np.cos(phase), inside * envelope * np.sin(phase)


def orientation3(b: BlenderParams, cell: tuple, seed) -> np.ndarray:
    """The 3-D kernel's unit orientation: the direction, or its spherical angles jittered by
    (u₁, u₂)·π·isotropy (u₁ = hash4(cell, seed), u₂ = hash4(z, x, seed, y)); shape (..., 3)."""
    x, y, z = (float(c) for c in b.unit_direction)
    if b.isotropy == 0.0:
        return np.broadcast_to(np.array([x, y, z]), (*seed.shape, 3))
    inclination = math.atan2(math.hypot(x, y), z)  # = acos(z)
    azimuth = math.atan2(y, x)  # = sign(y) acos(x / |xy|) (±π alike); 0 on the z axis
    cx, cy, cz = cell
    inclination = inclination + unit(hash4(cx, cy, cz, seed)) * math.pi * b.isotropy
    azimuth = azimuth + unit(hash4(cz, cx, seed, cy)) * math.pi * b.isotropy
    return np.stack([np.sin(inclination) * np.cos(azimuth),
                     np.sin(inclination) * np.sin(azimuth), np.cos(inclination)], -1)


def term(here: np.ndarray, cell: tuple, seed, frequency: float, b: BlenderParams):
    """Impulse seed/3 of the cell at `here` = points − cell corner (shape (..., dim)): its
    orientation, centre and weight from the hashes of the dimension's node (2-D: hash3 of the
    cell's x, y; 3-D: hash4). Returns (real, imaginary) as impulse()."""
    s1 = seed + 1
    if len(cell) == 2:
        cx, cy = cell
        omega = b.orientation + (unit(hash3(cx, cy, seed)) - 0.5) * math.pi * b.isotropy
        centre = np.stack([unit(hash3(cx, cy, s1)), unit(hash3(s1, cx, cy))], -1)
        return impulse(here - centre, np.stack([np.cos(omega), np.sin(omega)], -1),
                       unit(hash3(cx, cy, seed + 2)), frequency)
    cx, cy, cz = cell
    omega = orientation3(b, cell, seed)
    centre = np.stack([unit(hash4(cx, cy, cz, s1)), unit(hash4(cz, cx, s1, cy)),
                       unit(hash4(s1, cz, cy, cx))], -1)
    return impulse(here - centre, omega, unit(hash4(cx, cy, cz, seed + 2)), frequency)


def noise(p: np.ndarray, b: BlenderParams) -> tuple[np.ndarray, np.ndarray]:
    """The complex sum over the 3^dim cells around points p (float32, shape (..., dim), dim 2
    or 3, already × Scale), IMPULSES each: (Re, Im)."""
    dim = p.shape[-1]
    base = np.floor(p)
    local = p - base
    frequency = b.carrier_frequency
    re = np.zeros(p.shape[:-1])
    im = np.zeros(p.shape[:-1])
    layers = (-1, 0, 1) if dim == 3 else (0,)
    for dk in layers:
        for dj in (-1, 0, 1):
            for di in (-1, 0, 1):
                offset = np.array([di, dj, dk][:dim], dtype=np.float32)
                cell = tuple(base[..., a] + offset[a] for a in range(dim))
                here = local - offset
                for k in range(IMPULSES):
                    kr, ki = term(here, cell, np.full(re.shape, 3 * k, dtype=np.float32),
                                  frequency, b)
                    re += kr
                    im += ki
    return re, im


def outputs(re: np.ndarray, im: np.ndarray, dim: int) -> dict[str, np.ndarray]:
    """The node's Value, Phase and Intensity of the complex sum (float64)."""
    scale = 6.0 * SIGMA[dim]
    return {"value": 0.5 + 0.5 * im / scale,
            "phase": (np.arctan2(im, re) + math.pi) / (2 * math.pi),
            "intensity": np.hypot(re, im) / scale}


def node(vector: np.ndarray, b: BlenderParams) -> dict[str, np.ndarray]:
    """The node's outputs at Vector inputs (shape (..., 2) or (..., 3); a 2-D node reads x, y)."""
    p = np.asarray(vector, dtype=np.float32)[..., :b.dim] * np.float32(b.scale)
    re, im = noise(p, b)
    return outputs(re, im, b.dim)


def vectors(center, zoom: float, offsets: tuple, z: float) -> np.ndarray:
    """The Vector of each pixel (float32, shape (H, W, 3)): centre + offset/zoom, z; offsets
    as Scene.pixel_offsets (output px), so noise space is Blender's object space."""
    px, py = offsets
    zoom = np.float32(zoom)
    x = np.float32(center[0]) + px.astype(np.float32) / zoom  # float32 throughout, as the shader
    y = np.float32(center[1]) + py.astype(np.float32) / zoom
    xx, yy = np.meshgrid(x, y)
    return np.stack([xx, yy, np.full_like(xx, np.float32(z))], -1)
