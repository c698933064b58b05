"""A colour design's picture (docs/spec.md §7): its three channel noises, each through its
quantile map, mixed back to RGB by the basis and the mean. numpy only.

The channels' raw values come as an H×W×3 array (channel k's layered noise N_k in plane k,
drawn from ``Scene.channels``); the picture is clamp(mean + Σ_k Q_k(N_k/σ_k) basis_k, 0, 1),
σ_k the closed-form σ of channel k's design and Q_k linear between its quantiles, placed at
the standard normal quantiles z_j of (j + ½)/n and constant beyond z_0 and z_{n−1}.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..model.scene import PANEL_LAYOUT, Scene
from .display import display_value


def normal_quantile(p: float) -> float:
    """z with Φ(z) = p, 0 < p < 1: √2 erf⁻¹(2p − 1), by Newton's method on math.erf."""
    y, x = 2.0 * p - 1.0, 0.0
    for _ in range(60):
        step = (math.erf(x) - y) / (2.0 / math.sqrt(math.pi) * math.exp(-x * x))
        x -= step
        if abs(step) < 1e-15:
            break
    return math.sqrt(2.0) * x


def stops(count: int) -> np.ndarray:
    """The standard normal quantiles z_j of (j + ½)/count, j = 0 … count − 1."""
    return np.array([normal_quantile((j + 0.5) / count) for j in range(count)])


def bin_means(values: np.ndarray, count: int) -> np.ndarray:
    """The means of `values`' `count` equal-count quantile bins (a histogram to keep)."""
    ordered = np.sort(np.asarray(values, np.float64).ravel())
    return np.array([part.mean() for part in np.array_split(ordered, count)])


def mix(raw: np.ndarray, scene: Scene) -> np.ndarray:
    """RGB (float32, H×W×3, in [0, 1]) of a colour design's channel noises `raw` (H×W×3);
    of the panels view (2H×2W×3, each channel's panels): the noise panel mixed, the others
    channel 0's, grey."""
    if scene.view == "panels":
        return _panels(raw, scene)
    colour = scene.colour
    z = stops(len(colour.quantiles[0]))
    out = np.empty(raw.shape[:2] + (3,), np.float64)
    out[...] = colour.mean
    for k, part in enumerate(scene.channels):
        value = np.interp(raw[..., k].astype(np.float64) / part.sigma, z, colour.quantiles[k])
        out += value[..., None] * np.asarray(colour.basis[k])
    return np.clip(out, 0.0, 1.0).astype(np.float32)


def _panels(raw: np.ndarray, scene: Scene) -> np.ndarray:
    """The panels view's picture: channel 0's panels in grey, the noise panel in colour."""
    out = np.repeat(display_value(raw[..., 0], scene.channels[0])[..., None], 3, axis=-1)
    h, w = scene.height, scene.width
    r, c = next((r, row.index("noise")) for r, row in enumerate(PANEL_LAYOUT) if "noise" in row)
    panel = (slice(r * h, (r + 1) * h), slice(c * w, (c + 1) * w))
    out[panel] = mix(raw[panel], dataclasses.replace(scene, view="noise"))
    return out
