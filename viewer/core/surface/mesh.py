"""Triangle meshes (docs/spec.md §13): the Mesh record, the built-in primitives and smooth
normals. numpy only; files are read by viewer/io/mesh.py (trimesh).

Conventions: positions in mesh units, +y up (glTF's), counter-clockwise front faces; UV
(0, 0) is the texture's bottom-left corner (OpenGL, OBJ, trimesh), v up.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..model.checks import ParamError, quoted

PRIMITIVES = ("sphere", "torus", "plane", "knot")


@dataclass(frozen=True, eq=False)
class Mesh:
    """A triangle mesh ready to draw.

    positions (V, 3) float32 mesh units; normals (V, 3) float32, unit; faces (F, 3) uint32
    vertex indices; uvs (V, 2) float32 or None (no texture coordinates); name: what
    ``--mesh`` said.
    """

    positions: np.ndarray
    normals: np.ndarray
    faces: np.ndarray
    uvs: np.ndarray | None
    name: str

    @functools.cached_property  # a frozen Mesh's arrays are read-only: computed once
    def bounds(self) -> tuple[np.ndarray, float]:
        """The bounding sphere about the box centre: (centre (3,), radius > 0), mesh units."""
        low, high = self.positions.min(axis=0), self.positions.max(axis=0)
        centre = 0.5 * (low.astype(np.float64) + high)
        radius = float(np.sqrt(((self.positions - centre) ** 2).sum(axis=1)).max())
        return centre, max(radius, 1e-12)


def checked(positions, faces, normals=None, uvs=None, name: str = "mesh") -> Mesh:
    """A Mesh from arrays, or ParamError (--mesh) naming what is wrong; smooth normals are
    generated where `normals` is None (or not one finite unit vector per vertex)."""
    positions = np.asarray(positions, dtype=np.float64)
    faces = np.asarray(faces)
    if positions.ndim != 2 or positions.shape[1] != 3 or len(positions) == 0:
        raise ParamError("mesh", f"{name}: no vertices")
    if faces.ndim != 2 or faces.shape[1] != 3 or len(faces) == 0:
        raise ParamError("mesh", f"{name}: no triangles")
    if not np.isfinite(positions).all() or np.abs(positions).max() > 1e15:
        raise ParamError("mesh", f"{name}: vertex positions must be finite numbers below 1e15")
    if faces.min() < 0 or faces.max() >= len(positions):
        raise ParamError("mesh", f"{name}: a triangle names a vertex that does not exist")
    if normals is None or np.shape(normals) != positions.shape or not np.isfinite(normals).all():
        normals = smooth_normals(positions, faces)
    if uvs is not None and (np.shape(uvs) != (len(positions), 2) or not np.isfinite(uvs).all()):
        uvs = None
    normals = np.asarray(normals, dtype=np.float64)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.where(length > 1e-12, normals / np.maximum(length, 1e-30), [0.0, 1.0, 0.0])
    arrays = [positions.astype(np.float32), normals.astype(np.float32), faces.astype(np.uint32),
              None if uvs is None else np.asarray(uvs, np.float32)]
    for array in arrays:  # shared by every draw of the mesh (primitive and the file reader
        if array is not None:  # cache it): nobody may change them
            array.flags.writeable = False
    return Mesh(*arrays, name)


def smooth_normals(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals (V, 3) float64, unit, shared by vertices at the same
    position to 1e-9 of the mesh's extent (so a UV seam's duplicated vertices get one normal); (0, 1, 0) where a vertex
    touches only degenerate triangles."""
    positions = np.asarray(positions, dtype=np.float64)
    scale = max(float(np.abs(positions).max()), 1e-30)
    _, weld = np.unique(np.round(positions / scale, 9), axis=0, return_inverse=True)
    weld = weld.ravel()
    a, b, c = (positions[faces[:, k]] for k in range(3))
    area = np.cross(b - a, c - a)  # length: twice the triangle's area
    sums = np.zeros((weld.max() + 1, 3))
    for k in range(3):
        np.add.at(sums, weld[faces[:, k]], area)
    normals = sums[weld]
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return np.where(length > 0, normals / np.where(length > 0, length, 1.0), [0.0, 1.0, 0.0])


@functools.lru_cache(maxsize=8)
def primitive(name: str, detail: int = 1) -> Mesh:
    """A built-in mesh: ``sphere`` (radius 1), ``torus`` (radii 1 and 0.4), ``plane``
    ([−1, 1]² in y = 0, normal +y), ``knot`` (a (2, 3) torus knot tube); all with UVs.
    `detail` multiplies the grid resolution. Made once per process (building one takes a
    noticeable part of a frame), so that every draw gets the same Mesh and the GL pass keeps
    its uploaded buffers."""
    grids = {"sphere": (_sphere, 128, 64), "torus": (_torus, 128, 48), "plane": (_plane, 64, 64),
             "knot": (_knot, 512, 24)}
    if name not in grids:
        raise ParamError("mesh", f"expected a file or one of {', '.join(PRIMITIVES)}, got {quoted(name)}")
    shape, nu, nv = grids[name]
    return _grid(shape, nu * detail, nv * detail, name)


def _grid(shape, nu: int, nv: int, name: str) -> Mesh:
    """A (nu × nv)-quad parametric surface with its seam vertices duplicated (UVs continue)."""
    u, v = np.meshgrid(np.linspace(0.0, 1.0, nu + 1), np.linspace(0.0, 1.0, nv + 1))
    positions = shape(u.ravel(), v.ravel())
    index = np.arange((nu + 1) * (nv + 1)).reshape(nv + 1, nu + 1)
    a, b = index[:-1, :-1].ravel(), index[:-1, 1:].ravel()
    c, d = index[1:, 1:].ravel(), index[1:, :-1].ravel()
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    faces = faces[np.linalg.norm(np.cross(positions[faces[:, 1]] - positions[faces[:, 0]],
                                          positions[faces[:, 2]] - positions[faces[:, 0]]),
                                 axis=1) > 1e-12]  # the poles' degenerate triangles
    uvs = np.stack([u.ravel(), v.ravel()], 1)
    return checked(positions, faces, None, uvs, name)


def _sphere(u, v):
    """Longitude 2πu about +y, latitude from the south pole (v = 0) to the north (v = 1)."""
    rho, y = np.sin(math.pi * v), -np.cos(math.pi * v)
    return np.stack([rho * np.sin(2 * math.pi * u), y, rho * np.cos(2 * math.pi * u)], 1)


def _torus(u, v, major: float = 1.0, minor: float = 0.4):
    ring = major + minor * np.cos(2 * math.pi * v)
    return np.stack([ring * np.sin(2 * math.pi * u), minor * np.sin(2 * math.pi * v),
                     ring * np.cos(2 * math.pi * u)], 1)


def _plane(u, v):
    return np.stack([2.0 * u - 1.0, np.zeros_like(u), 1.0 - 2.0 * v], 1)


def _knot(u, v, tube: float = 0.16):
    """A (2, 3) torus knot, c(t) = 0.4 ((2 + cos 3t) cos 2t, sin 3t, (2 + cos 3t) sin 2t),
    with a tube of radius `tube` in the frame N = T × y, B = T × N."""
    t = 2 * math.pi * u

    def curve(t):
        ring = 2.0 + np.cos(3 * t)
        return 0.4 * np.stack([ring * np.cos(2 * t), np.sin(3 * t), ring * np.sin(2 * t)], 1)

    tangent = curve(t + 1e-4) - curve(t - 1e-4)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.cross(tangent, [0.0, 1.0, 0.0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    binormal = np.cross(tangent, normal)
    angle = 2 * math.pi * v[:, None]
    return curve(t) + tube * (np.cos(angle) * normal + np.sin(angle) * binormal)
