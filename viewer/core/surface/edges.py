"""The mesh view's edge pixels (docs/spec.md §13): the pixels whose SAMPLES × SAMPLES points
disagree, and their supersampled light. numpy only.

A pixel is an edge pixel where the mesh covers some of its points and not others (the
silhouette), where two neighbouring points lie on different surfaces (an occlusion edge: one
point's surface, extended to the other by its screen-space derivative, misses it by more
than JUMP times that step) or where their normals part by more than a crease (cosine below
CREASE). Every point of an edge pixel is evaluated; its light is the mean of the points'
(linear albedo × shade, 0 off the mesh).
"""

from __future__ import annotations

import numpy as np

SAMPLES = 4  # points per pixel and axis of the edge pixels
JUMP = 1.0  # a point's surface extended one step misses its neighbour by this × the step
CREASE = 0.94  # two neighbouring points' normals with a cosine below this: a crease (about 20°)


def points(samples: np.ndarray, rows: np.ndarray, cols: np.ndarray, n: int) -> np.ndarray:
    """The n × n points (N, n, n, …) of the pixels (`rows`, `cols`: (N,) each) of a
    supersampled buffer (H·n, W·n, …), row by row."""
    offsets = np.arange(n)
    return samples[(rows[:, None] * n + offsets)[:, :, None], (cols[:, None] * n + offsets)[:, None, :]]


def edge_pixels(position: np.ndarray, normal: np.ndarray, dx: np.ndarray, dy: np.ndarray,
                n: int = SAMPLES) -> np.ndarray:
    """The edge pixels (rows, W) bool of a G-buffer drawn at `n` points per pixel and axis:
    `position` (rows·n, W·n, 4) xyz and coverage w, `normal` xyz, `dx`/`dy` the position's
    derivatives per point step (row 0 = top). The candidates first: the pixels around a
    discontinuity between neighbouring pixels' middle points (the same tests, steps × n);
    then each candidate's own points."""
    middle = (slice(n // 2, None, n), slice(n // 2, None, n))
    covered = position[middle][..., 3] > 0.5
    near = _grown(_apart(position[middle], normal[middle], n * dx[middle], n * dy[middle], 0, 1))
    near |= _grown(covered) & _grown(~covered)  # the mesh's outline
    rows, cols = np.nonzero(near)
    edge = np.zeros(covered.shape, bool)
    blocks = [points(a, rows, cols, n) for a in (position, normal, dx, dy)]
    edge[rows, cols] = _apart(*blocks, 1, 2).any(axis=(1, 2)) | _partial(blocks[0])
    return edge


def _partial(block: np.ndarray) -> np.ndarray:
    """Pixels (N, n, n, 4) the mesh covers in part: the silhouette."""
    covered = block[..., 3] > 0.5
    return covered.any(axis=(1, 2)) & ~covered.all(axis=(1, 2))


def _apart(position, normal, dx, dy, y_axis: int, x_axis: int) -> np.ndarray:
    """Where two neighbouring points, along x (axis `x_axis`) or down (`y_axis`; GL's y is
    up), lie on two surfaces or across a crease (module docstring): bool, the shape of
    position[..., 0], marked at the first point of each such pair."""
    covered = position[..., 3] > 0.5
    xyz, normals = position[..., :3], normal[..., :3]
    out = np.zeros(covered.shape, bool)
    for axis, step in ((x_axis, dx[..., :3]), (y_axis, -dy[..., :3])):
        ahead = [slice(None)] * covered.ndim
        behind = [slice(None)] * covered.ndim
        ahead[axis], behind[axis] = slice(1, None), slice(None, -1)
        ahead, behind = tuple(ahead), tuple(behind)
        gap = xyz[ahead] - xyz[behind]
        apart = np.einsum("...i,...i->...", normals[ahead], normals[behind]) < CREASE
        for own in (step[behind], step[ahead]):  # each point's surface extended to the other
            miss = gap - own
            apart |= np.einsum("...i,...i->...", miss, miss) > \
                JUMP * JUMP * np.einsum("...i,...i->...", own, own)
        out[behind] |= apart & covered[ahead] & covered[behind]
    return out


def _grown(mask: np.ndarray) -> np.ndarray:
    """`mask` (H, W) grown by one pixel each way (its 3 × 3 neighbourhoods)."""
    padded = np.pad(mask, 1)
    height, width = mask.shape
    out = np.zeros_like(mask)
    for dy in range(3):
        for dx in range(3):
            out |= padded[dy:dy + height, dx:dx + width]
    return out


def edge_light(albedo: np.ndarray, shade: np.ndarray, covered: np.ndarray,
               shading: bool = True) -> np.ndarray:
    """The light of edge pixels from their points: `albedo` (N, n·n) or (N, n·n, 3) linear,
    `shade` and `covered` (N, n·n); the mean of albedo × shade (× 1 without `shading`) over
    all the points, 0 where the mesh is not: (N,) or (N, 3)."""
    factor = (shade if shading else np.ones_like(shade)) * covered
    if albedo.ndim == 3:
        factor = factor[..., None]
    return (albedo * factor).mean(axis=1)


def pixel_share(coverage: np.ndarray, pixels: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """The share of each pixel (H, W) the mesh covers: `coverage` (the pixel centre's, 0 or
    1) where a pixel is not an edge pixel, the covered share of its points (`covered`
    (N, n·n)) where it is (`pixels`, flat indices)."""
    share = np.array(coverage, dtype=np.float32)
    share.reshape(-1)[pixels] = np.mean(np.asarray(covered) > 0.5, axis=1)
    return share
