"""Display mapping: raw values of a view → grey levels in [0, 1] (SPEC §2, §4)."""

from __future__ import annotations

import numpy as np

from .params import Scene


def display_value(raw: np.ndarray, scene: Scene) -> np.ndarray:
    """Grey level of each raw value, float32 in [0, 1], same shape as `raw`.

    noise: v = clamp(0.5 + 0.5 · N / (3σ), 0, 1); kernel: v = clamp(0.5 + 0.5 · g / K, 0, 1).
    """
    p = scene.params
    scale = 3.0 * p.sigma if scene.view == "noise" else p.K
    return np.clip(0.5 + 0.5 * raw.astype(np.float64) / scale, 0.0, 1.0).astype(np.float32)
