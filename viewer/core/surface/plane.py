"""The ``plane`` view's camera (docs/spec.md §4): the noise on the plane z = 0 seen by a
pinhole camera, and each pixel's footprint Jacobian in closed form. numpy only.

The camera stands `camera_height` noise px above the view centre, looks along the yaw
(degrees counter-clockwise from +x), tilted `pitch` degrees below the horizon, with a
vertical field of view `fov` degrees over the image height. An output pixel at offset
(u, v) from the image centre (output px, y up) looks along d = forward + (u right + v up)/f,
f = (H/2)/tan(fov/2); it meets the plane at the offset −h d_xy / d_z from the centre where
d_z < HORIZON, and sees the sky (the mean, 0) elsewhere.
"""

from __future__ import annotations

import math

import numpy as np

HORIZON = -1e-3  # rays with d_z above this (nearly level or rising) see the sky


def camera(scene) -> dict:
    """The camera's frame: forward, right, up (unit 3-vectors) and the focal length f
    (output px), as the uniforms u_planeForward, u_planeRight, u_planeUp, u_planeFocal."""
    yaw, pitch = math.radians(scene.yaw), math.radians(scene.pitch)
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    return {"forward": (cp * cy, cp * sy, -sp), "right": (sy, -cy, 0.0),
            "up": (sp * cy, sp * sy, cp),
            "focal": 0.5 * scene.height / math.tan(0.5 * math.radians(scene.fov))}


def ground(scene, u: np.ndarray, v: np.ndarray) -> tuple:
    """Where pixels (u, v) (output px from the centre, y up) meet the plane.

    Returns ``(ground, ox, oy, J)``: a bool mask of the pixels that see the ground, their
    offsets from the view centre (noise px; 0 in the sky) and the Jacobian J = ∂(ox, oy)/∂(u, v)
    (shape + (2, 2); J[..., i, j] = ∂o_i/∂(u, v)_j), analytic: ∂o/∂u = −h right_xy/(f d_z),
    ∂o/∂v = −h (up_xy d_z − d_xy up_z)/(f d_z²); zero in the sky.
    """
    c = camera(scene)
    f, h = c["focal"], scene.camera_height
    d = [c["forward"][k] + (u * c["right"][k] + v * c["up"][k]) / f for k in range(3)]
    hit = d[2] < HORIZON
    dz = np.where(hit, d[2], -1.0)
    ox, oy = (np.where(hit, -h * d[k] / dz, 0.0) for k in range(2))
    J = np.zeros(np.shape(u) + (2, 2))
    for k in range(2):
        J[..., k, 0] = -h * c["right"][k] / (f * dz)
        J[..., k, 1] = -h * (c["up"][k] * dz - d[k] * c["up"][2]) / (f * dz * dz)
    return hit, ox, oy, np.where(hit[..., None, None], J, 0.0)
