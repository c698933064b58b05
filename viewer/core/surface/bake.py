"""The UV bake's host side (docs/spec.md §13): gutter dilation of the baked texture. numpy only.

The bake rasterises the mesh at its texture coordinates (viewer/gl/meshpass.py), one sample
per texel centre, so a texel is covered where a texel centre falls inside a triangle in UV
space. Overlapping UVs: the triangle drawn last (the highest index) wins. Parts of triangles
outside [0, 1]² are clipped (not baked, no wrapping). Empty texels within GUTTER texels of
covered ones take the mean of their covered 8-neighbours, ring by ring, so bilinear and mip
lookups at the charts' edges do not fetch the background.
"""

from __future__ import annotations

import numpy as np

GUTTER = 4  # texels of dilation around the charts


def dilate(values: np.ndarray, coverage: np.ndarray, rings: int = GUTTER) -> np.ndarray:
    """`values` (H, W) with the empty texels (coverage < 0.5) next to covered ones filled by
    the mean of their covered 8-neighbours, `rings` times; float32, the rest 0."""
    out = np.where(coverage > 0.5, values, 0.0).astype(np.float64)
    filled = coverage > 0.5
    for _ in range(rings):
        total, count = np.zeros_like(out), np.zeros_like(out)
        padded_v, padded_c = np.pad(out, 1), np.pad(filled, 1).astype(np.float64)
        h, w = out.shape
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                if dx == dy == 0:
                    continue
                view = (slice(1 + dy, 1 + dy + h), slice(1 + dx, 1 + dx + w))
                total += padded_v[view] * padded_c[view]
                count += padded_c[view]
        ring = ~filled & (count > 0)
        out[ring] = total[ring] / count[ring]
        filled = filled | ring
    return out.astype(np.float32)
