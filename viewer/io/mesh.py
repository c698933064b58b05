"""Mesh files (docs/spec.md §13): OBJ, PLY, STL, glTF/GLB through trimesh (imported only when
a file is read), flattened into one viewer.core.surface.mesh.Mesh; the built-in names through
viewer.core.surface.mesh. Never imports viewer.gl.

A file's scene graph is flattened with every node's transform applied; its vertex normals
are kept where the file has them (transformed with the nodes), else generated smooth
(area-weighted, viewer.core.surface.mesh.smooth_normals); its texture coordinates are kept where
every part has them. Anything unreadable is a ParamError (--mesh), exit 2.
"""

from __future__ import annotations

import functools
import os
import re
from pathlib import Path

import numpy as np

from ..core.model.checks import ParamError, quoted
from ..core.surface.mesh import PRIMITIVES, Mesh, checked, primitive

SUFFIXES = (".obj", ".ply", ".stl", ".gltf", ".glb")


def load_mesh(spec: str) -> Mesh:
    """The Mesh that ``--mesh`` names: a built-in (sphere, torus, plane, knot) or a file."""
    if spec in PRIMITIVES:
        return primitive(spec)
    path = Path(spec)
    if path.suffix.lower() not in SUFFIXES:
        raise ParamError("mesh", f"expected a {', '.join(SUFFIXES)} file or one of "
                                 f"{', '.join(PRIMITIVES)}, got {quoted(spec)}")
    try:
        stat = path.stat()
    except OSError as error:
        raise ParamError("mesh", f"cannot read {quoted(spec)}: {error.strerror.lower()}") from None
    if not path.is_file():
        raise ParamError("mesh", f"{quoted(spec)} is not a file")
    return _load_file(str(path.resolve()), stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=2)
def _load_file(path: str, mtime: int, size: int) -> Mesh:
    """A file read once per (path, modification time, size)."""
    try:
        import trimesh
    except ImportError:
        raise ParamError("mesh", "reading mesh files needs trimesh (pip install trimesh)") from None
    name = os.path.basename(path)
    if path.lower().endswith(".obj"):
        _check_obj_indices(path, name)
    try:
        scene = trimesh.load(path, force="scene", process=False)
        parts = _parts(scene)
    except ParamError:
        raise
    except Exception as error:  # trimesh raises many kinds on a bad file
        raise ParamError("mesh", f"cannot read {quoted(name)}: {type(error).__name__}: "
                                 f"{str(error)[:120] or 'not a mesh'}") from None
    if not parts:
        raise ParamError("mesh", f"{quoted(name)} holds no triangles")
    return _joined(parts, name)


OBJ_ZERO_INDEX = re.compile(rb"^[ \t]*f[ \t](?:.*[ \t])?0(?:/\S*)?[ \t]*(?:[ \t].*)?$", re.M)


def _check_obj_indices(path: str, name: str):
    """ParamError for an OBJ face with vertex index 0: OBJ counts from 1 (negative indices
    count back from the end), and trimesh would take 0 as the last vertex."""
    with open(path, "rb") as file:
        text = file.read()
    for match in OBJ_ZERO_INDEX.finditer(text):  # candidates; a comment may hold the 0
        line = match.group(0).split(b"#", 1)[0]
        if not any(token.split(b"/", 1)[0] == b"0" for token in line.split()[1:]):
            continue
        line = line.decode("utf-8", "replace").strip()
        raise ParamError("mesh", f"{quoted(name)}: face {quoted(line)} has vertex index 0 "
                                 "(OBJ's indices start at 1)")


def _parts(scene) -> list[dict]:
    """Each triangle mesh of the scene graph with its node transform applied."""
    import trimesh

    parts = []
    for node in scene.graph.nodes_geometry:
        transform, geometry_name = scene.graph[node]
        geometry = scene.geometry[geometry_name]
        if not isinstance(geometry, trimesh.Trimesh) or len(geometry.faces) == 0:
            continue
        positions = np.asarray(geometry.vertices, np.float64)
        with np.errstate(invalid="ignore", over="ignore"):  # an inf vertex: refused below
            positions = positions @ transform[:3, :3].T + transform[:3, 3]
        normals = None
        if "vertex_normals" in geometry._cache.cache:  # the file's own
            linear = np.linalg.inv(transform[:3, :3]).T  # normals transform by the inverse transpose
            normals = np.asarray(geometry.vertex_normals, np.float64) @ linear.T
        uv = getattr(geometry.visual, "uv", None)
        parts.append({"positions": positions, "faces": np.asarray(geometry.faces, np.int64),
                      "normals": normals, "uvs": None if uv is None else np.asarray(uv)})
    return parts


def _joined(parts: list[dict], name: str) -> Mesh:
    offsets = np.cumsum([0] + [len(p["positions"]) for p in parts[:-1]])
    positions = np.concatenate([p["positions"] for p in parts])
    faces = np.concatenate([p["faces"] + o for p, o in zip(parts, offsets)])
    normals = None if any(p["normals"] is None for p in parts) else \
        np.concatenate([p["normals"] for p in parts])
    uvs = None if any(p["uvs"] is None or len(p["uvs"]) != len(p["positions"]) for p in parts) \
        else np.concatenate([p["uvs"] for p in parts])
    return checked(positions, faces, normals, uvs, name)
