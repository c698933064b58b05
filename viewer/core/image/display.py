"""Display mapping: raw values of a view → grey levels in [0, 1] (docs/spec.md §2, §3, §4)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import signals
from ..model.scene import PANEL_LAYOUT, Scene, is_complex

LOG_DECADES = 3.0  # the log scale shows three decades of magnitude (60 dB)


def display_value(raw: np.ndarray, scene: Scene) -> np.ndarray:
    """Grey level of each raw value, float32 in [0, 1], same shape as `raw`.

    noise: v = clamp(0.5 + 0.5 · N / (3σ), 0, 1), or with the scene's display key (mean m,
    contrast c) v = clamp(m + c · N / σ, 0, 1); kernel: v = clamp(0.5 + 0.5 · g / K, 0, 1)
    (a layered scene: σ of the sum and Σ weight · K, Scene.sigma and Scene.kernel_peak);
    spectra: magnitude (|G|, or the square root of a power spectrum) over the panel maximum,
    linear, or on a log scale 1 + log10(m / max) / 3 (three decades); panels: each panel its own.
    The other signals of the noise and plane views: viewer.core.image.signals.display.
    The blender generator's outputs (Value, Phase, Intensity) are shown as they are, clamped.
    """
    if scene.view == "panels":
        return _panels(raw, scene)
    if scene.model.node:  # the node's outputs are display values (§11)
        return _clamp(raw)
    values = raw.astype(np.float64)
    if is_complex(scene):  # another signal than the value: its own mapping (§10)
        return _clamp(signals.display(values, scene))
    if scene.view == "noise" and scene.display:  # a design's own mean and contrast
        mean, contrast = scene.display
        return _clamp(mean + contrast * values / scene.sigma)
    if scene.view in ("noise", "plane", "mesh", "mesh-uv"):
        return _clamp(0.5 + 0.5 * values / (3.0 * scene.sigma))  # layers: the summed σ
    if scene.view == "kernel":
        return _clamp(0.5 + 0.5 * values / scene.kernel_peak)
    magnitude = np.abs(values) if scene.view == "kernel-spectrum" else np.sqrt(np.abs(values))
    peak = magnitude.max(initial=0.0)
    if peak <= 0.0:
        return np.zeros(raw.shape, dtype=np.float32)
    if scene.spectrum_scale == "linear":
        return _clamp(magnitude / peak)
    with np.errstate(divide="ignore"):
        return _clamp(1.0 + np.log10(magnitude / peak) / LOG_DECADES)


POINTWISE_VIEWS = ("noise", "kernel", "plane")  # display values from each raw value alone


def is_pointwise(scene: Scene) -> bool:
    """Whether each display value depends on its raw value alone (spectra need the maximum)."""
    return scene.view in POINTWISE_VIEWS


def _clamp(values: np.ndarray) -> np.ndarray:
    return np.clip(values, 0.0, 1.0).astype(np.float32)


def _panels(raw: np.ndarray, scene: Scene) -> np.ndarray:
    out = np.empty(raw.shape, dtype=np.float32)
    h, w = scene.height, scene.width
    for r, row in enumerate(PANEL_LAYOUT):
        for c, view in enumerate(row):
            panel = (slice(r * h, (r + 1) * h), slice(c * w, (c + 1) * w))
            out[panel] = display_value(raw[panel], dataclasses.replace(scene, view=view))
    return out


def colour_blur(scene: Scene) -> float:
    """The colour map's blur for a filtered flat noise view: the standard deviation of the
    variance the pixel lost, sqrt(σ² − σ_f²), in display units (1/(6σ) per unit of N); 0
    otherwise (the plane and mesh views, whose footprint varies per pixel: plane_blur and
    blur_of_share)."""
    if not scene.filter or scene.view != "noise" or scene.signal != "value":
        return 0.0
    lost = scene.sigma**2 - scene.filtered_sigma**2
    return math.sqrt(max(lost, 0.0)) / (6.0 * scene.sigma)


def blurs_colour(scene: Scene) -> bool:
    """Whether the colour map of `scene` is looked up blurred per pixel: a filtered plane or
    mesh view of the value (their footprints vary per pixel; the flat view's: colour_blur)."""
    return scene.filter and scene.signal == "value" and scene.view in PER_PIXEL_BLUR


PER_PIXEL_BLUR = ("plane", "mesh", "mesh-uv")  # the views whose colour blur varies per pixel


def blur_of_share(share) -> np.ndarray:
    """The colour blur (display units) of pixels that keep the share σ_f²/σ² of the
    variance: sqrt(1 − share)/6, the lost standard deviation over the display's 6σ."""
    return (np.sqrt(np.clip(1.0 - np.asarray(share, np.float64), 0.0, 1.0)) / 6.0
            ).astype(np.float32)


def plane_blur(scene: Scene, top: int = 0, rows: int | None = None, left: int = 0,
               cols: int | None = None) -> np.ndarray:
    """The plane view's colour blur per pixel, rows `top` … and columns `left` … (float32
    (rows, cols)): the share Σ w² σ_f²(S)/σ² of each pixel's footprint S = s² J Jᵀ
    (viewer.core.l09.filtering's closed form); the sky, the plane's far limit, keeps none
    (the mean colour)."""
    from ..l09 import filtering
    from ..surface import plane

    px, py = scene.pixel_offsets()
    rows = scene.height - top if rows is None else rows
    px = px[left:] if cols is None else px[left:left + cols]
    out = np.empty((rows, len(px)), np.float32)
    for start in range(0, rows, BLUR_ROWS):  # bounds the band-limited quadrature's temporaries
        hit, _, _, J = plane.ground(scene, *np.meshgrid(px, py[top + start:top + rows][:BLUR_ROWS]))
        S = filtering.footprint(J, scene.filter_width)
        kept = sum(w * w * filtering.variance(p, S) for w, p in scene.noises)
        out[start:start + len(hit)] = blur_of_share(np.where(hit, kept / scene.sigma**2, 0.0))
    return out


BLUR_ROWS = 16  # rows of the plane's blur computed at a time
