"""Spectrum-table noise (docs/spec.md §2): each kernel's frequency vector is an atom of a
table, drawn by weight by the inverse CDF of a 5th draw. The draw against numpy's
searchsorted and against the weights; variance and spectrum against their closed forms;
GLSL against numpy; bad tables refused."""

from __future__ import annotations

import dataclasses
import shutil
import subprocess

import numpy as np
import pytest

from test_agreement import agreement
from test_stream import python_uniforms
from viewer.core import GaborParams, ParamError, Scene
from viewer.core.l09 import reference, spectrum
from viewer.core.model.params import TABLE_MAX
from viewer.core.l09.table import pick, probabilities, table_rows
from viewer.gl.shaders import inline

ATOMS = ((0.08, 0.02, 1.0), (-0.03, 0.1, 0.5), (0.0, 0.0, 0.2), (0.15, -0.05, 2.0))
TABLE = GaborParams(mode="spectrum-table", atoms=ATOMS, a=0.04, impulses=32, seed=5)


def test_pick_is_the_inverse_cdf():
    """The binary search equals numpy's searchsorted on the float32 cumulative weights."""
    rng = np.random.default_rng(1)
    atoms = [(0.1, 0.0, w) for w in rng.uniform(0.01, 1.0, 77)]
    rows = table_rows(atoms)
    u = np.concatenate([rng.uniform(0, 1, 5000), rows[:76, 2], [1.0]]).astype(np.float32)
    want = np.minimum(np.searchsorted(rows[:77, 2], u, side="right"), 76)
    assert np.array_equal(pick(rows, u), want)
    assert rows.shape == (TABLE_MAX, 4) and np.all(rows[76:, 2] == 2.0)


def test_atoms_are_drawn_by_weight():
    p = dataclasses.replace(TABLE, impulses=64)
    i, j = np.meshgrid(np.arange(40), np.arange(40))
    got = reference.cell_impulses(p, i.ravel(), j.ravel())
    F = got["F"][got["valid"]]
    counts = [np.sum(np.isclose(F, np.hypot(fx, fy), atol=1e-6)) for fx, fy, _ in ATOMS]
    n = sum(counts)
    assert n == got["valid"].sum() > 90_000
    expected = probabilities(ATOMS) * n
    assert np.all(np.abs(counts - expected) < 4 * np.sqrt(expected))  # 4 binomial σ


def test_table_impulses_take_five_draws_by_hand():
    p = dataclasses.replace(TABLE, seed=77, impulses=3.0)
    seed = int(reference.cell_seed(np.array([2]), np.array([9]), p.seed)[0])
    got = reference.cell_impulses(p, np.array([2]), np.array([9]))
    n = int(got["valid"].sum())
    skipped = n + 1  # Knuth's product: n + 1 draws for the count
    draws = np.array(python_uniforms(seed, 100)[skipped:skipped + 5 * n]).reshape(n, 5)
    rows = table_rows(ATOMS)
    for k in range(n):
        first = next(j for j in range(len(ATOMS)) if np.float32(draws[k, 4]) < rows[j, 2])
        fx, fy, _ = ATOMS[first]
        assert got["F"][0, k] == pytest.approx(np.hypot(np.float32(fx), np.float32(fy)))
        assert got["x"][0, k] == draws[k, 0]
    assert n >= 2


def test_variance_and_spectrum_closed_forms():
    """σ² = λ/3 K²/(4a²) Σ p_j (1 + exp(−2π|F_j|²/a²)), and its spectrum integrates to σ²."""
    p = TABLE
    carrier = sum(q * (1 + np.exp(-2 * np.pi * (fx * fx + fy * fy) / p.a**2))
                  for (fx, fy, _), q in zip(ATOMS, probabilities(ATOMS)))
    assert p.variance == pytest.approx(p.density / 3 * p.K**2 / (4 * p.a**2) * carrier, rel=1e-12)
    f = np.linspace(-0.5, 0.5, 801)
    fx, fy = np.meshgrid(f, f)
    S = spectrum.expected_spectrum(p, fx, fy)
    assert np.sum(S) * (f[1] - f[0]) ** 2 == pytest.approx(p.variance, rel=1e-4)
    single = GaborParams(a=0.04, impulses=32, F0=0.1, omega0=0.7)
    one = dataclasses.replace(single, mode="spectrum-table",
                              atoms=((0.1 * np.cos(0.7), 0.1 * np.sin(0.7), 3.0),))
    assert np.allclose(spectrum.expected_spectrum(one, fx, fy),
                       spectrum.expected_spectrum(single, fx, fy), rtol=1e-9, atol=0)
    assert one.variance == pytest.approx(single.variance, rel=1e-12)


def test_measured_variance_and_spectral_sums(gl):
    """The image's variance and the spectral sums over many cells match the closed forms
    (a looped binary search once made llvmpipe cut the 17² cells' sums short by a quarter)."""
    p = TABLE
    values = [gl.render(Scene(params=dataclasses.replace(p, seed=s), width=512, height=512))
              for s in (1, 2)]
    assert np.var(values) == pytest.approx(p.variance, rel=0.06)
    scene = Scene(params=p, width=96, height=96, view="noise-spectrum", fmax=0.25,
                  spectrum_window=4)
    sums = gl.render(scene).astype(np.float64)
    fx, fy = np.meshgrid(*scene.frequencies())
    expected = spectrum.expected_spectrum(p, fx, fy)
    assert np.sum(sums) == pytest.approx(np.sum(expected), rel=0.08)
    peak = np.unravel_index(np.argmax(sums), sums.shape)  # the heaviest atom's blob
    assert np.hypot(fx[peak] - 0.15, fy[peak] + 0.05) < 0.011 or \
        np.hypot(fx[peak] + 0.15, fy[peak] - 0.05) < 0.011


@pytest.mark.parametrize("frame", [{}, {"center": (1e9, -3e8)}, {"tileable": True, "zoom": 0.5},
                                   {"view": "noise-spectrum", "fmax": 0.2},
                                   {"view": "noise-spectrum", "spectrum_window": 8,
                                    "width": 48, "height": 48}])
def test_glsl_matches_numpy(gl, frame):
    scene = Scene(params=TABLE, **{"width": 128, "height": 128, **frame})
    got, want = gl.render(scene), reference.render(scene)
    if scene.view == "noise":
        assert np.std(want) > 0.3 * TABLE.sigma
        assert agreement(got, want, TABLE.sigma) >= 0.999
    else:
        assert np.abs(got - want).max() <= 1e-4 * want.max()


def test_full_table_matches_numpy(gl):
    rng = np.random.default_rng(3)
    atoms = tuple((fx, fy, w) for fx, fy, w in zip(rng.uniform(-0.3, 0.3, TABLE_MAX),
                                                  rng.uniform(-0.3, 0.3, TABLE_MAX),
                                                  rng.uniform(0.1, 1.0, TABLE_MAX)))
    p = GaborParams(mode="spectrum-table", atoms=atoms, a=0.08, impulses=16, seed=9)
    scene = Scene(params=p, width=96, height=96)
    assert agreement(gl.render(scene), reference.render(scene), p.sigma) >= 0.999


@pytest.mark.parametrize("atoms, why", [
    ((), "1 … 128 atoms"), (((0.1, 0.0, 0.0),), "weight > 0"), (((0.9, 0.9, 1.0),), "|F| ≤ 1"),
    (((0.1, 0.0),), "[Fx, Fy, weight]"), (((0.1, float("nan"), 1.0),), "weight > 0"),
    (((0.1, 0.0, 1.0),) * (TABLE_MAX + 1), "129 atoms"), ("abc", "expected")])
def test_bad_tables_are_refused(atoms, why):
    with pytest.raises(ParamError, match="--atoms") as error:
        GaborParams(mode="spectrum-table", atoms=atoms)
    assert why in str(error.value)


def test_atoms_round_trip_and_stay_out_of_other_modes():
    assert "atoms" not in GaborParams().to_dict()
    values = TABLE.to_dict()
    assert values["atoms"][1] == [-0.03, 0.1, 0.5]
    assert GaborParams.from_dict(values) == TABLE


def test_periodogram_matches_its_expectation(gl):
    """The measured periodogram (8 seeds) against expected_periodogram, region above 10 %."""
    scene = Scene(params=TABLE, width=128, height=128, view="periodogram", fmax=0.25)
    from viewer.api import render_scene
    measured = np.mean([render_scene(dataclasses.replace(
        scene, params=dataclasses.replace(TABLE, seed=s)), "gl", "egl") for s in range(8)], axis=0)
    expected = spectrum.expected_periodogram(scene)
    region = expected > 0.1 * expected.max()
    assert np.sum(measured[region]) == pytest.approx(np.sum(expected[region]), rel=0.06)


GLES_TABLE = """#version 300 es
precision highp float;
precision highp int;
#define GABOR_TABLE_SIZE 128
#define GABOR_MODE GABOR_SPECTRUM_TABLE
layout(std140) uniform Atoms { vec4 gaborTable[GABOR_TABLE_SIZE]; };
{snippet}
out vec4 colour;
void main() {
    GaborParams g = gaborParams(1.0, 0.05, 0.1, 0.0, 16.0, GABOR_SPECTRUM_TABLE, 0u);
    colour = vec4(gaborNoise(gl_FragCoord.xy, g), gaborVariance(g),
                  gaborNoiseSpectrum(vec2(0.1), ivec2(0), 1, g), 1.0);
}
"""


@pytest.mark.skipif(shutil.which("glslangValidator") is None, reason="needs glslang-tools")
def test_table_mode_compiles_for_webgl2():
    """GLSL ES 3.00 (WebGL2) with the table in a uniform block: 128 vec4 = 128 of the 224
    vectors WebGL2 guarantees a fragment shader."""
    snippet = inline("gabor.glsl")
    source = GLES_TABLE.replace("{snippet}", snippet)
    result = subprocess.run(["glslangValidator", "--stdin", "-S", "frag"], input=source,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout


GLSL_TABLE_VARIANCE = """#version 330 core
#define GABOR_TABLE_SIZE 128
uniform vec4 gaborTable[GABOR_TABLE_SIZE];
#include "gabor.glsl"
uniform float u_a;
out vec4 colour;
void main() {
    GaborParams g = gaborParams(1.0, u_a, 0.0, 0.0, 32.0, GABOR_SPECTRUM_TABLE, 0u);
    colour = vec4(gaborVariance(g), 0.0, 0.0, 1.0);
}
"""


def test_glsl_variance_over_the_table_matches_the_closed_form(gl, tmp_path):
    """The snippet's gaborVariance, reading the rows the previewer feeds as u_table (its
    probabilities from the cumulative c), equals GaborParams.variance."""
    from conftest import run_probe
    from viewer.gl.uniforms import scene_uniforms

    p = dataclasses.replace(TABLE, impulses=32.0)
    rows = scene_uniforms(Scene(params=p, width=8, height=8))["u_table"]
    assert np.array_equal(np.array(rows, np.float32), table_rows(ATOMS))
    out = run_probe(gl, tmp_path, GLSL_TABLE_VARIANCE.replace(
        '#include "gabor.glsl"', inline("gabor.glsl")), (1, 1),
        gaborTable=rows, u_a=p.a)
    assert out[0, 0, 0] == pytest.approx(p.variance, rel=1e-5)
