"""The views of a ``dim`` 3 scene (docs/spec.md §12): the slice z = `Scene.z` of solid noise
through the 2-D views, the numpy twin of render.frag's RENDER_DIM 3 programs. numpy only.

``noise`` is the solid noise on the slice, ``kernel`` the 3-D kernel through its centre at the
kernel views' carrier F d (a 2-D kernel of frequency vector F d_xy), ``kernel-spectrum`` its
spectrum (the 3-D one integrated along the normal), ``noise-spectrum`` the slice's spectral
sums over the impulses of the (2M+1)² × 3 cells around the anchor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..l09 import filtering, reference
from ..model.grid import CELL_PERIOD
from ..model.scene import Scene
from .noise import cell_impulses3, noise3, noise3_filtered
from .params import Solid


@dataclass(frozen=True)
class SolidAnchor:
    """The slice's frame in cell units: the integer cell (i, j, k) (mod 2**16), the fraction
    of the view centre (cx, cy, z) in it, and cells per output pixel in x and y."""

    cell: tuple[int, int, int]
    frac: tuple[float, float, float]
    steps: tuple[float, float]


def anchor3(scene: Scene) -> SolidAnchor:
    """The view centre (cx, cy, z) split into anchor cell and fraction (docs/spec.md §12
    Precision): x, y as Scene.anchor, z likewise."""
    flat = scene.anchor()
    height = scene.z / scene.params.radius
    whole = math.floor(height)
    return SolidAnchor(cell=(*flat.cell, whole % CELL_PERIOD),
                       frac=(*flat.frac, height - whole), steps=flat.steps)


def kernel_slice(solid: Solid, x, y, dz, F) -> np.ndarray:
    """gabor3KernelSlice: the 3-D kernel at (x, y, dz) px, frequency vector F (cycles/px):
    K exp(−π a² (x² + y² + dz²)) cos(2π (F_x x + F_y y + F_z dz)), float64."""
    p = solid.params
    envelope = p.K * np.exp(-np.pi * p.a**2 * (x * x + y * y + dz * dz))
    return envelope * np.cos(2.0 * np.pi * (F[0] * x + F[1] * y + F[2] * dz))


def slice_power(solid: Solid, fx, fy, F, dz) -> np.ndarray:
    """gabor3SlicePower: |G(f)|² of one kernel's slice at height offset dz px (docs/spec.md
    §12): K²/(4a⁴) e^(−2π a² dz²) [e(f − F_xy)² + e(f + F_xy)² + 2 cos(4π F_z dz) e e]."""
    p = solid.params
    s = np.pi / p.a**2
    minus = np.exp(-s * ((fx - F[0]) ** 2 + (fy - F[1]) ** 2))
    plus = np.exp(-s * ((fx + F[0]) ** 2 + (fy + F[1]) ** 2))
    scale = p.K / (2.0 * p.a**2)
    return scale * scale * np.exp(-2.0 * np.pi * p.a**2 * dz * dz) \
        * (minus * minus + plus * plus + 2.0 * np.cos(4.0 * np.pi * F[2] * dz) * minus * plus)


def noise_spectrum3(solid: Solid, fx, fy, anchor: SolidAnchor, window: int = 1) -> np.ndarray:
    """gaborNoiseSpectrum3: (1/A) Σ wᵢ² |Gᵢ(f)|² over the impulses of the (2M+1)² × 3 cells
    around the anchor whose |δz| < r, A = (2M+1)² r², px², float64."""
    span = np.arange(-window, window + 1)
    dk, dj, di = (a.ravel() for a in np.meshgrid((-1, 0, 1), span, span, indexing="ij"))
    i, j, k = anchor.cell
    imp = cell_impulses3(solid, di + i, dj + j, dk + k)
    dz = anchor.frac[2] - dk[:, None] - imp["xi"][..., 2]  # cell units
    keep = imp["valid"] & (dz * dz < 1.0)
    w2, F, dz = imp["w"][keep] ** 2, imp["F"][keep], dz[keep] * solid.radius
    fx, fy = np.broadcast_arrays(fx, fy)
    total = np.zeros(fx.shape)
    for weight, vector, height in zip(w2, F, dz):
        total += weight * slice_power(solid, fx, fy, vector, height)
    side = (2 * window + 1) * solid.radius
    return total / (side * side)


def render(scene: Scene, rows: tuple[int, int] | None = None,
           cols: tuple[int, int] | None = None) -> np.ndarray:
    """The dim-3 scene's raw values, float32, H×W, row 0 = top; `rows` = (top, count),
    `cols` = (left, count)."""
    solid = scene.solid
    band, span = reference.pixel_slice(rows), reference.pixel_slice(cols)
    F = solid.carrier
    if scene.view in ("kernel-spectrum", "noise-spectrum"):
        fx, fy = scene.frequencies()
        fx, fy = np.meshgrid(fx[span], fy[band])
        if scene.view == "kernel-spectrum":
            inplane = math.hypot(F[0], F[1])
            values = reference.kernel_spectrum(scene.params, fx, fy, math.atan2(F[1], F[0]),
                                               inplane)
            power = 0.5
        else:
            values = noise_spectrum3(solid, fx, fy, anchor3(scene), scene.spectrum_window)
            power = 1.0
        if scene.filter:
            values = values * filtering.transfer(fx, fy, scene.footprint) ** power
        return values.astype(np.float32)
    px, py = scene.pixel_offsets()
    px, py = np.meshgrid(px[span], py[band])
    if scene.view == "kernel":
        return kernel_slice(solid, px / scene.zoom, py / scene.zoom, 0.0, F).astype(np.float32)
    if scene.view != "noise":
        raise NotImplementedError(f"view {scene.view!r} has no 3-D form")
    anchor = anchor3(scene)
    qx, qy = anchor.frac[0] + px * anchor.steps[0], anchor.frac[1] + py * anchor.steps[1]
    qz = np.full(qx.shape, anchor.frac[2])
    if scene.filter:
        return noise3_filtered(solid, qx, qy, qz, scene.footprint, anchor.cell).astype(np.float32)
    return noise3(solid, qx, qy, qz, anchor.cell).astype(np.float32)
