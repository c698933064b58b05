"""The mesh view's orbit camera (docs/spec.md §13): a perspective camera circling the mesh's
bounding sphere, and the light of the Lambert shading. numpy only.

The camera looks at the bounding sphere's centre c from `distance` bounding radii R away,
at azimuth `yaw` (degrees about +y, 0 = in front, on +z) and elevation `pitch` (degrees
above the xz plane): eye = c + distance R (cos p sin y, sin p, cos p cos y). Vertical field
of view `fov` degrees over the image height; near/far planes hug the bounding sphere.
"""

from __future__ import annotations

import math

import numpy as np

LIGHT = (0.4, 0.6, 1.0)  # the light's direction in the camera's (right, up, back) frame
AMBIENT = 0.15  # shade = AMBIENT + (1 − AMBIENT) max(n · l, 0)


def orbit(scene, bounds: tuple) -> dict:
    """The camera of `scene` around `bounds` (centre, radius): ``eye``, ``right``, ``up``,
    ``forward`` (unit 3-vectors), ``view_proj`` (4×4, row-major: clip = M @ (x, y, z, 1)),
    ``light`` (unit, towards the light) and ``focal`` (output px)."""
    centre, radius = np.asarray(bounds[0], np.float64), float(bounds[1])
    yaw, pitch = math.radians(scene.yaw), math.radians(scene.pitch)
    distance = scene.distance * radius
    back = np.array([math.cos(pitch) * math.sin(yaw), math.sin(pitch),
                     math.cos(pitch) * math.cos(yaw)])
    eye = centre + distance * back
    forward = -back
    right = np.cross(forward, [0.0, 1.0, 0.0])
    if np.linalg.norm(right) < 1e-9:  # looking straight down or up: any right will do
        right = np.array([math.cos(yaw), 0.0, -math.sin(yaw)])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    near = max(distance - 1.01 * radius, 1e-3 * distance)
    far = distance + 1.01 * radius
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = right, up, back
    view[:3, 3] = -view[:3, :3] @ eye
    f = 1.0 / math.tan(0.5 * math.radians(scene.fov))
    aspect = scene.width / scene.height
    proj = np.zeros((4, 4))
    proj[0, 0], proj[1, 1] = f / aspect, f
    proj[2, 2], proj[2, 3] = (far + near) / (near - far), 2 * far * near / (near - far)
    proj[3, 2] = -1.0
    light = LIGHT[0] * right + LIGHT[1] * up + LIGHT[2] * back
    return {"eye": eye, "right": right, "up": up, "forward": forward, "view_proj": proj @ view,
            "light": light / np.linalg.norm(light), "focal": 0.5 * scene.height * f}


def shade(normals: np.ndarray, light) -> np.ndarray:
    """Lambert shading of unit normals (..., 3) facing the camera: AMBIENT + (1 − AMBIENT)
    max(n · l, 0), a factor on linear light."""
    return AMBIENT + (1.0 - AMBIENT) * np.maximum(normals @ np.asarray(light), 0.0)


def lit(shown: np.ndarray, shade: np.ndarray, coverage: np.ndarray,
        shading: bool = True) -> np.ndarray:
    """The mesh view's picture from display values or colours `shown` ((H, W) or (H, W, 3),
    sRGB-encoded), one point per pixel: in linear light, the albedo times the shade where
    `shading`, black (0) where `coverage` (the pixel centre's) is 0, encoded again."""
    from ..image.colormap import to_linear, to_srgb

    factor = (shade if shading else np.ones_like(shade)) * coverage
    albedo = to_linear(shown).astype(np.float32)
    return to_srgb(albedo * (factor if albedo.ndim == 2 else factor[..., None])).astype(np.float32)
