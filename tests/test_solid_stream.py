"""The 3-D stream of docs/spec.md §12: seeds against hand-computed values, the period, the
GLSL integer parts bit-exact against the numpy twin, and the isotropic draw uniform on the
sphere."""

from __future__ import annotations

import math

import numpy as np
import pytest

from viewer.core import GaborParams
from viewer.core.solid.noise import cell_impulses3, cell_seed3, directions, mix, morton3
from viewer.core.solid.params import Solid

from conftest import run_probe


def python_mix(x: int) -> int:
    """The mixer of docs/spec.md §12 in plain Python integers."""
    x ^= x >> 16
    x = (x * 0x7FEB352D) % 2**32
    x ^= x >> 15
    x = (x * 0x846CA68B) % 2**32
    return x ^ (x >> 16)


def python_seed(i: int, j: int, k: int, offset: int) -> int:
    """The cell seed written out bit by bit, independently of the twin."""
    u = [c % 65536 for c in (i, j, k)]
    code = sum(((u[axis] >> b) & 1) << (3 * b + axis) for axis in range(3) for b in range(10))
    high = sum(((u[axis] >> 10) & 0x3F) << (6 * axis) for axis in range(3))
    s = ((code ^ python_mix(high)) + offset) % 2**32
    return s or 1


@pytest.mark.parametrize("i, j, k, code", [
    (0, 0, 0, 0), (1, 0, 0, 1), (0, 1, 0, 2), (0, 0, 1, 4), (3, 0, 0, 9), (1023, 1023, 1023,
                                                                          2**30 - 1)])
def test_morton3_interleaves_bits(i, j, k, code):
    assert int(morton3(np.array([i]), np.array([j]), np.array([k]))[0]) == code


def test_seed_matches_independent_arithmetic():
    rng = np.random.default_rng(3)
    cells = rng.integers(-2**31, 2**31, size=(200, 3))
    offsets = rng.integers(0, 2**32, size=200)
    got = [int(cell_seed3(i, j, k, int(o))) for (i, j, k), o in zip(cells, offsets)]
    assert got == [python_seed(int(i), int(j), int(k), int(o)) for (i, j, k), o in zip(cells, offsets)]
    assert int(mix(np.array([0]))[0]) == 0 and python_mix(12345) == int(mix(np.array([12345]))[0])
    assert int(cell_seed3(0, 0, 0, 0)) == 1  # 0 → 1


def test_period_is_65536_cells_and_1024_apart_differ():
    """Cells 2**16 apart share their seed; cells 1024 apart (the Morton code's period) do
    not — no tiling at 1024 cells; nor do cells 1e6 apart."""
    base = np.array([[5, -7, 12], [1000, 3, 999], [-1, -1, -1], [40000, 123, 65535]])
    for axis in range(3):
        for step, same in ((65536, True), (1024, False), (2048, False), (10**6, False)):
            moved = base.copy()
            moved[:, axis] += step
            a = cell_seed3(*base.T, 77)
            b = cell_seed3(*moved.T, 77)
            assert np.all(a == b) if same else np.all(a != b), (axis, step)
    # and the noise itself differs 1024 cells away
    solid = Solid(GaborParams(impulses=16, seed=3))
    from viewer.core.solid.noise import noise3

    q = np.random.default_rng(1).uniform(0, 4, size=(3, 200))
    near = noise3(solid, *q)
    far = noise3(solid, q[0] + 1024, q[1], q[2])
    wrapped = noise3(solid, q[0] + 65536, q[1], q[2])
    assert np.abs(near - far).max() > 0.1 * solid.sigma
    assert np.allclose(near, wrapped, atol=1e-9 * solid.sigma)


PROBE = """#version 330 core
#include "gabor3.glsl"
uniform ivec3 u_base;
uniform uint u_offset;
uniform int u_mode;
out vec4 fragColor;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec3 cell = u_base + ivec3(p.x % 16, p.x / 16, p.y);
    Gabor3Params g = gabor3BandLimits(gabor3Params(1.0, 0.05, 0.1, normalize(vec3(1.0, 2.0, 3.0)),
                                      5.5, u_mode, u_offset), 0.05, 0.2, 0.3, 2.0, -0.4, 1.1);
    uint seed = gabor3Seed(cell, g.offset);
    uint x = seed;
    int n = gabor3Count(x, g);
    vec3 xi = vec3(0.0); float w = 0.0; vec3 F = vec3(0.0);
    if (n > 0) gabor3Impulse(x, g, xi, w, F);
    fragColor = vec4(uintBitsToFloat(seed), float(n), uintBitsToFloat(x), xi.z);
}
"""


@pytest.mark.parametrize("mode", ["isotropic", "band-limited"])
@pytest.mark.parametrize("base", [(0, 0, 0), (-5, 1020, 7), (10**6, -10**6, 3 * 10**6)])
def test_glsl_stream_is_bit_exact(gl, tmp_path, mode, base):
    """Seeds, counts, the generator state after the first impulse and its ξz: GLSL = numpy
    bit for bit, also a million cells away (the cell passed as integers)."""
    codes = {"isotropic": 1, "band-limited": 2}
    out = run_probe(gl, tmp_path, PROBE, (64, 8), u_base=base, u_offset=123456789,
                    u_mode=codes[mode])
    py, px = np.mgrid[0:8, 0:64]
    cells = [base[0] + px % 16, base[1] + px // 16, base[2] + py]
    params = GaborParams(F0=0.1, impulses=5.5, mode=mode, seed=123456789, F0_min=0.05,
                         F0_max=0.2, omega_min=0.3, omega_max=2.0)
    solid = Solid(params, direction=(1, 2, 3), elevation_min=-0.4, elevation_max=1.1)
    flat = [c.ravel() for c in cells]
    seeds = cell_seed3(*flat, params.seed)
    assert np.array_equal(out[..., 0].view(np.uint32).ravel(), seeds)
    imp = cell_impulses3(solid, *flat)
    count = imp["valid"].sum(axis=1)
    assert np.array_equal(out[..., 1].ravel().astype(int), count)
    has = count > 0
    assert np.array_equal(out[..., 3].ravel()[has], imp["xi"][has, 0, 2].astype(np.float32))
    # the state after one impulse: the seed advanced by the count's draws and 6 (7) more
    from viewer.core.l09.reference import Lcg, poisson

    lcg = Lcg(seeds)
    poisson(lcg, params.impulses)
    for _ in range(6 + (mode == "band-limited")):
        lcg.next(has)
    assert np.array_equal(out[..., 2].view(np.uint32).ravel(), lcg.state)


def test_isotropic_directions_are_uniform_on_the_sphere():
    """z = d_z and φ of the isotropic draw: a chi-square test of 20 bins each against the
    uniform law (area-uniform: z uniform on [−1, 1]); uniform angles (θ uniform) fail it."""
    solid = Solid(GaborParams(mode="isotropic", impulses=64, seed=11))
    rng = np.arange(4000)
    imp = cell_impulses3(solid, rng % 16, rng // 16 % 16, rng // 256)
    d = imp["F"][imp["valid"]] / solid.params.F0
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0)
    n = len(d)
    assert n > 100000
    critical = 43.82  # chi-square, 19 degrees of freedom, p = 0.001

    def chi2(values, low, high):
        counts, _ = np.histogram(values, bins=20, range=(low, high))
        expected = n / 20
        return float(np.sum((counts - expected) ** 2 / expected))

    assert chi2(d[:, 2], -1, 1) < critical
    assert chi2(np.arctan2(d[:, 1], d[:, 0]), -math.pi, math.pi) < critical
    theta = np.random.default_rng(0).uniform(0, math.pi, n)  # uniform angles: not area-uniform
    assert chi2(np.cos(theta), -1, 1) > 10 * critical


def test_band_limited_directions_stay_in_their_ranges():
    solid = Solid(GaborParams(mode="band-limited", omega_min=0.5, omega_max=1.0, F0_min=0.1,
                              F0_max=0.2), elevation_min=0.2, elevation_max=0.6)
    u = np.random.default_rng(2).uniform(0, 1, size=(2, 5000)).astype(np.float32)
    d = directions(solid, *u)
    elevation, azimuth = np.arcsin(d[:, 2]), np.arctan2(d[:, 1], d[:, 0])
    assert elevation.min() >= 0.2 - 1e-9 and elevation.max() <= 0.6 + 1e-9
    assert azimuth.min() >= 0.5 - 1e-9 and azimuth.max() <= 1.0 + 1e-9
    counts, _ = np.histogram(d[:, 2], bins=10, range=(math.sin(0.2), math.sin(0.6)))
    assert counts.min() > 0.8 * counts.mean()  # area-uniform: d_z uniform


NOISE_PROBE = """#version 330 core
#include "gabor3.glsl"
uniform ivec3 u_base;
uniform vec3 u_frac;
uniform float u_step;
uniform int u_mode;
out vec4 fragColor;
void main() {
    Gabor3Params g = gabor3BandLimits(gabor3Params(2.0, 0.05, 0.08, normalize(vec3(1.0, -2.0, 0.5)),
                                      12.0, u_mode, 99u), 0.04, 0.12, 0.3, 2.0, -0.4, 1.1);
    vec3 q = u_frac + vec3(gl_FragCoord.xy - 32.0, 0.0) * u_step;
    fragColor = vec4(gaborNoise3(q, u_base, g), 0.0, 0.0, 1.0);
}
"""


@pytest.mark.parametrize("mode", ["anisotropic", "isotropic", "band-limited"])
@pytest.mark.parametrize("base", [(0, 0, 0), (10**6, -3 * 10**6, 2 * 10**6)])
def test_glsl_noise_matches_numpy(gl, tmp_path, mode, base):
    """gaborNoise3 = noise3 within 1e-3 σ on ≥ 99.9 % of 64² points, near the origin and
    10⁶ cells away (the anchor cell as integers, the fraction small)."""
    codes = {"anisotropic": 0, "isotropic": 1, "band-limited": 2}
    frac, step = (0.25, 0.75, 0.4), 0.05
    out = run_probe(gl, tmp_path, NOISE_PROBE, (64, 64), u_base=base, u_frac=frac,
                    u_step=step, u_mode=codes[mode])[..., 0]
    params = GaborParams(K=2.0, F0=0.08, impulses=12.0, mode=mode, seed=99, F0_min=0.04,
                         F0_max=0.12, omega_min=0.3, omega_max=2.0)
    solid = Solid(params, direction=(1, -2, 0.5), elevation_min=-0.4, elevation_max=1.1)
    from viewer.core.solid.noise import noise3

    py, px = np.mgrid[0:64, 0:64] + 0.5 - 32.0
    want = noise3(solid, frac[0] + px * step, frac[1] + py * step, np.full(px.shape, frac[2]),
                  cell=base)
    assert np.abs(want).max() > solid.sigma  # a real signal, not zeros
    close = np.abs(out - want) <= 1e-3 * solid.sigma
    assert close.mean() >= 0.999
