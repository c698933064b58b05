"""The remedy for anisotropic surface noise's singular points (docs/spec.md §13,
--surface-fade): where the direction's projection onto the tangent plane is short, each
kernel's direction fades toward its impulse's own isotropic one; the pinch at the singular
point goes (the local second differences drop to the solid noise's), nothing changes
elsewhere, GLSL = numpy. (The variance is the closed form's by construction: each kernel
keeps its frequency |F|, the projection only turns it.)"""

from __future__ import annotations

import numpy as np
import pytest

from conftest import gabor_here
from test_cli import assert_one_error_line
from viewer.core import Scene
from viewer.core.surface import noise as surface

UP = (0.0, 1.0, 0.0)  # the direction: the sphere's poles are singular
RADIUS = 400.0  # the sphere's, noise px (F0 1/16: 25 periods per radius)


def scene_of(kind="surface", fade=0.0, seed=0, **extra) -> Scene:
    return Scene.from_dict({"view": "mesh", "mesh": "sphere", "surface_noise": kind,
                            "direction": list(UP), "surface_fade": fade,
                            "params": {"seed": seed, "impulses": 32}, **extra})


def on_sphere(axis, u, v):
    """Points of the sphere of RADIUS about the origin near `axis` (unit), at tangent offsets
    u, v (px): (points, normals), (..., 3)."""
    axis = np.asarray(axis, np.float64)
    e1 = np.cross(axis, [0.0, 0.0, 1.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    n = RADIUS * axis + np.asarray(u)[..., None] * e1 + np.asarray(v)[..., None] * e2
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return RADIUS * n, n


def second_difference(scene: Scene, axis=UP) -> float:
    """The largest |5-point Laplacian × h²| (h = 1 px) within 1.5 px of `axis` on the sphere,
    in units of σ: a kink (the pinch) shows as a jump, a smooth field as its curvature."""
    k = np.arange(-3.0, 4.0)
    u, v = np.meshgrid(k, k)
    x, n = on_sphere(axis, u, v)
    values = surface.noise(surface.solid_of(scene), x.reshape(-1, 3), n.reshape(-1, 3),
                           kind=scene.surface_noise, fade=scene.surface_fade).reshape(u.shape)
    laplacian = values[1:-1, 2:] + values[1:-1, :-2] + values[2:, 1:-1] + values[:-2, 1:-1] \
        - 4.0 * values[1:-1, 1:-1]
    near = np.hypot(u[1:-1, 1:-1], v[1:-1, 1:-1]) <= 1.5
    return float(np.abs(laplacian[near]).max() / scene.sigma)


def test_fade_removes_the_pinch():
    """At the pole (the direction along the normal) the unfaded surface noise's second
    differences jump (measured 4.4 σ, mean of 12 seeds) where solid noise's are 0.2 σ; faded
    they are 0.3 σ. Away from the pole all three are the field's own curvature (0.2 … 0.4 σ)."""
    seeds = range(4)
    plain = np.mean([second_difference(scene_of(seed=s)) for s in seeds])
    faded = np.mean([second_difference(scene_of(fade=0.3, seed=s)) for s in seeds])
    solid = np.mean([second_difference(scene_of("solid", seed=s)) for s in seeds])
    assert plain > 2.0 and faded < 2.0 * solid < 1.0, (plain, faded, solid)
    away = (0.8, 0.6, 0.0)
    assert second_difference(scene_of(seed=1), away) == second_difference(
        scene_of(fade=0.3, seed=1), away)


def test_fade_changes_only_the_short_projections(gl):
    """On GL: the torus' pixels whose normal leaves the direction's projection a share ≥ the
    fade are those of no fade, bit for bit; inside the ring around the top they differ; the
    faded noise is numpy's on the G-buffer (1e-3 σ on ≥ 99.9 % of pixels)."""
    from viewer.pipeline.choose import choose

    backend = choose("gl", "egl")
    base = {"view": "mesh", "mesh": "torus", "width": 64, "height": 64, "pitch": 60.0,
            "mesh_scale": 120.0, "direction": list(UP), "filter": True,
            "params": {"impulses": 8, "seed": 3}}
    plain, faded = (Scene.from_dict({**base, "surface_fade": fade}) for fade in (0.0, 0.5))
    mesh = backend.meshes("torus")
    got = backend.mesh_pass().render(faded, mesh)[0]
    want = backend.mesh_pass().render(plain, mesh)[0]
    g = backend.mesh_pass().gbuffer(faded, mesh)
    covered = g["position"][..., 3] > 0.5
    n = g["normal"][..., :3]
    share = np.sqrt(np.maximum(0.0, 1.0 - (n @ np.asarray(UP)) ** 2))
    kept = covered & (share >= 0.5 + 1e-3)
    short = covered & (share < 0.4)
    assert kept.sum() > 200 and short.sum() > 100
    assert np.array_equal(got[kept], want[kept])
    assert np.mean(got[short] != want[short]) > 0.9
    twin = surface.noise(surface.solid_of(faded), g["position"][covered][:, :3], n[covered],
                         g["dx"][covered][:, :3], g["dy"][covered][:, :3], fade=0.5)
    error = np.abs(got[covered] - twin) / faded.sigma
    assert np.mean(error < 1e-3) >= 0.999, np.sort(error)[-5:]


@pytest.mark.parametrize("args, needle", [
    (("--surface-fade", "1.5"), r"\[0, 1\]"),
    (("--surface-fade", "0.3", "--surface-noise", "solid"), "surface noise only"),
])
def test_bad_fade_exits_2(tmp_path, args, needle):
    out = tmp_path / "x.png"
    proc = gabor_here("render", "--view", "mesh", "--mesh", "sphere", "--size", "8", *args,
                      "--out", out)
    assert_one_error_line(proc, 2, [r"--surface-fade", needle])
    assert not out.exists()
