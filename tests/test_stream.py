"""The impulse stream of docs/spec.md §2 against hand-computed values, and the GLSL integer parts
bit-exact against the numpy twin."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest

from viewer.core.l09 import reference
from viewer.core import GaborParams, Scene
from viewer.gl.quad import Target
from viewer.gl.shaders import program, shader_file


def f32(x: float) -> float:
    """x rounded to float32, in pure Python (independent of numpy)."""
    return struct.unpack("f", struct.pack("f", x))[0]


def python_uniforms(seed: int, count: int) -> list[float]:
    """The first `count` uniforms of the LCG from `seed`, in plain Python integers."""
    out, x = [], seed
    for _ in range(count):
        x = (x * 3039177861) % 2**32
        out.append(f32(float(x)) / 4294967296.0)
    return out


def python_poisson(seed: int, mean: float) -> int:
    """Knuth's product in float32 arithmetic, written out independently of the twin."""
    x, k = seed, 0
    chunks = math.ceil(f32(mean) / 64.0)
    g = f32(math.exp(-f32(f32(mean) / chunks)))
    for _ in range(chunks):
        x = (x * 3039177861) % 2**32
        t = f32(float(x)) / 4294967296.0
        while t > g:
            k += 1
            x = (x * 3039177861) % 2**32
            t = f32(t * (f32(float(x)) / 4294967296.0))
    return k


@pytest.mark.parametrize("i, j, code", [
    (0, 0, 0), (1, 0, 1), (0, 1, 2), (3, 5, 39), (2, 3, 14),
    (0xFFFF, 0, 0x55555555), (0, 0xFFFF, 0xAAAAAAAA), (-1, -1, 0xFFFFFFFF),
    (65536 + 3, 5, 39), (-65536, 1, 2),
])
def test_morton_interleaves_bits(i, j, code):
    assert int(reference.morton(np.array([i]), np.array([j]))[0]) == code


def test_cell_seed_adds_offset_and_avoids_zero():
    assert int(reference.cell_seed(np.array([3]), np.array([5]), 100)[0]) == 139
    assert int(reference.cell_seed(np.array([0]), np.array([0]), 0)[0]) == 1
    # morton(1, 0) = 1; 1 + (2**32 − 1) wraps to 0, which becomes 1
    assert int(reference.cell_seed(np.array([1]), np.array([0]), 2**32 - 1)[0]) == 1
    assert int(reference.cell_seed(np.array([3]), np.array([5]), 2**32 - 1)[0]) == 38


def test_lcg_matches_integer_arithmetic():
    lcg = reference.Lcg(np.array([1, 12345, 2**32 - 1], dtype=np.uint32))
    assert int(lcg.next()[0]) == 3039177861
    assert int(lcg.next()[0]) == (3039177861 * 3039177861) % 2**32
    lcg = reference.Lcg(np.array([987654321], dtype=np.uint32))
    got = [float(lcg.uniform()[0]) for _ in range(1000)]
    assert got == python_uniforms(987654321, 1000)


def test_lcg_advances_only_active_generators():
    lcg = reference.Lcg(np.array([5, 5], dtype=np.uint32))
    lcg.uniform(np.array([True, False]))
    assert int(lcg.state[0]) == (5 * 3039177861) % 2**32 and int(lcg.state[1]) == 5


@pytest.mark.parametrize("mean", [0.5, 5.0, 20.37, 64.0, 64.5, 200.0, 1024.0])
def test_poisson_matches_independent_knuth(mean):
    seeds = np.arange(1, 201, dtype=np.uint32) * np.uint32(2654435761)
    counts = reference.poisson(reference.Lcg(seeds), mean)
    assert list(counts) == [python_poisson(int(s), mean) for s in seeds]


def test_poisson_mean_and_variance():
    seeds = np.arange(1, 20001, dtype=np.uint32)
    for mean in (8.0, 64.0, 300.0):
        counts = reference.poisson(reference.Lcg(reference.cell_seed(seeds, seeds * 7, 0)), mean)
        stderr = math.sqrt(mean / len(seeds))
        assert abs(counts.mean() - mean) < 4 * stderr
        assert abs(counts.var() / mean - 1) < 0.05


def test_draw_order_x_y_w_omega():
    """Impulse k of a cell uses draws 4k+1 … 4k+4 after the Poisson draws."""
    params = GaborParams(impulses=3.0, mode="isotropic", seed=7)
    imp = reference.cell_impulses(params, np.array([2]), np.array([9]))
    seed = int(reference.cell_seed(np.array([2]), np.array([9]), 7)[0])
    n = python_poisson(seed, 3.0)
    draws = python_uniforms(seed, 200)
    poisson_draws = n + 1  # Knuth uses n + 1 uniforms for a count of n
    assert int(imp["valid"].sum()) == n
    for k in range(n):
        x, y, w, o = draws[poisson_draws + 4 * k: poisson_draws + 4 * k + 4]
        assert imp["x"][0, k] == x and imp["y"][0, k] == y
        assert imp["w"][0, k] == pytest.approx(-1 + 2 * w, abs=1e-7)
        assert imp["omega"][0, k] == pytest.approx(2 * math.pi * o, abs=1e-6)


def test_derived_quantities_by_hand():
    p = GaborParams(K=2.0, a=0.05, F0=0.0625, impulses=64)
    # r = sqrt(ln 20 / π) / a: ln 20 = 2.9957323, / π = 0.9535712, sqrt = 0.9765097
    assert p.radius == pytest.approx(19.530194, rel=1e-6)
    assert p.density == pytest.approx(64 / 19.530194**2, rel=1e-6)
    # σ² = λ/3 · K²/(4a²) · (1 + exp(−2π F0²/a²)); exp(−2π·1.5625) = 5.5e−5
    lam = 64 / 19.530194**2
    assert p.variance == pytest.approx(lam / 3 * 4 / 0.01 * (1 + math.exp(-9.817477)), rel=1e-6)
    assert GaborParams(a=0.1).radius == pytest.approx(9.765097, rel=1e-6)


def test_anchor_splits_large_centres_exactly():
    p = GaborParams()
    scene = Scene(params=p, center=(1e9, -1e9))
    anchor = scene.anchor()
    whole = math.floor(1e9 / p.radius)
    assert anchor.cell[0] == whole % 65536 and anchor.cell[1] == (-whole - 1) % 65536
    assert 0 <= anchor.frac[0] < 1 and 0 <= anchor.frac[1] < 1
    assert anchor.frac[0] == pytest.approx(1e9 / p.radius - whole, abs=1e-7)


PROBE = """#version 330 core
#include "gabor.glsl"
uniform ivec2 u_cellBase;
uniform float u_impulses;
uniform uint u_offset;
out vec4 fragColor;
void main() {
    ivec2 cell = u_cellBase + ivec2(gl_FragCoord.xy);
    uint seed = gaborCellSeed(cell, u_offset);
    uint x = seed;
    GaborParams g = gaborParams(1.0, 0.05, 0.0, 0.0, u_impulses, GABOR_ANISOTROPIC, u_offset);
    int n = gaborPoisson(x, g.parts, g.threshold);
    float xi = gaborUniform(x);
    fragColor = vec4(uintBitsToFloat(seed), float(n), xi, uintBitsToFloat(x));
}
"""


@pytest.mark.parametrize("impulses, offset, base", [
    (20.37, 0, (0, 0)), (64.0, 12345, (-40, 65500)), (300.0, 2**32 - 1, (65530, -3)),
])
def test_glsl_integer_stream_is_bit_exact(gl, tmp_path, impulses, offset, base):
    """Seeds, Poisson counts, first draws and generator states of 64×64 cells, GLSL = numpy."""
    frag = tmp_path / "probe.frag"
    frag.write_text(PROBE)
    prog = program(gl.ctx, shader_file("fullscreen.vert"), frag)
    prog["u_cellBase"], prog["u_impulses"], prog["u_offset"] = base, impulses, offset
    target = Target(gl.ctx, (64, 64))
    target.framebuffer.use()
    gl.ctx.vertex_array(prog, []).render(vertices=3)
    out = np.frombuffer(target.read((0, 0, 64, 64)), np.float32).reshape(64, 64, 4)
    target.release()
    j, i = np.mgrid[0:64, 0:64]
    seeds = reference.cell_seed(i.ravel() + base[0], j.ravel() + base[1], offset)
    lcg = reference.Lcg(seeds)
    counts = reference.poisson(lcg, impulses)
    xi = lcg.uniform()
    assert np.array_equal(out[..., 0].view(np.uint32).ravel(), seeds)
    assert np.array_equal(out[..., 1].ravel(), counts.astype(np.float32))
    assert np.array_equal(out[..., 2].ravel(), xi)
    assert np.array_equal(out[..., 3].view(np.uint32).ravel(), lcg.state)
