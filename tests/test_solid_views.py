"""Solid noise through the 2-D views (docs/spec.md §12): GLSL = numpy on every view, also 10⁶
cells away; the slice's variance and spectra against the closed forms (pooled over seeds);
the closed forms against independent numerical projections of the 3-D spectra; files
byte-identical and reproducible."""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest

from viewer.api import render_scene
from viewer.core import GaborParams, Scene
from viewer.core.l09 import spectrum
from viewer.core.solid.spectrum import expected_periodogram3, slice_spectrum

from conftest import gabor_here, level_ratios, run_gabor

SEEDS = [7919 * k + 3 for k in range(8)]
MODES = {"aniso": GaborParams(K=4.0, F0=0.2, omega0=0.8),
         "iso": GaborParams(K=4.0, F0=0.2, mode="isotropic"),
         "band": GaborParams(F0_min=0.05, F0_max=0.15, omega_min=0.2, omega_max=1.5,
                             mode="band-limited")}
DIRECTION = (1.0, 0.5, 0.7)


def solid_scene(name: str, **frame) -> Scene:
    extra = {"direction": DIRECTION} if name == "aniso" else {}
    if name == "band":
        extra = {"elevation_min": -0.3, "elevation_max": 0.9}
    return Scene(params=MODES[name], dim=3, **{**extra, **frame})


def seeded(scene: Scene, seed: int) -> Scene:
    return dataclasses.replace(scene, params=dataclasses.replace(scene.params, seed=seed))


@pytest.mark.parametrize("name", sorted(MODES))
@pytest.mark.parametrize("view", ["noise", "kernel", "kernel-spectrum", "noise-spectrum",
                                  "periodogram"])
@pytest.mark.parametrize("where", [((0.0, 0.0), 0.0), ((2.1e7, -3.3e7), 4.4e7)],
                         ids=["origin", "far"])
def test_glsl_matches_numpy(name, view, where):
    """Within 1e-3 σ (spectra: of the panel's maximum) on ≥ 99.9 % of pixels; 'far' puts the
    slice more than 10⁶ cells (r = 19.5 px) from the origin on every axis."""
    center, z = where
    scene = solid_scene(name, width=64, height=48, view=view, center=center, z=z, fmax=0.4)
    got, want = render_scene(scene, "gl", "egl"), render_scene(scene, "numpy")
    scale = scene.sigma if view == "noise" else np.abs(want).max()
    assert np.abs(want).max() > (0.5 * scale if view == "noise" else 0)
    assert np.mean(np.abs(got - want) <= 1e-3 * scale) >= 0.999


@pytest.mark.slow
@pytest.mark.parametrize("name", ["aniso", "iso"])
def test_slice_variance_matches_closed_form(name):
    """Pooled over 8 seeds (512² each): variance / σ² within 5 % (truncation: −0.75 %)."""
    scene = solid_scene(name, width=512, height=512, z=3.0)
    ratios = [render_scene(seeded(scene, s), "gl", "egl").astype(np.float64).var()
              / scene.sigma ** 2 for s in SEEDS]
    assert abs(np.mean(ratios) - 1.0) < 0.05


@pytest.mark.slow
@pytest.mark.parametrize("name, view", [("aniso", "periodogram"), ("iso", "periodogram"),
                                        ("aniso", "noise-spectrum"), ("iso", "noise-spectrum")])
def test_slice_spectrum_levels_match_the_projected_closed_form(name, view):
    """Pooled over 8 seeds: estimate / expectation within 10 % over the region above 10 % of
    the closed form's peak and over four parts of it of equal bin count
    (tests/conftest.level_ratios). The anisotropic periodogram is held to its exact
    expectation (kernels truncated in 3-D — a slice far from a kernel's centre cuts a small
    disk of it, which spreads the slice's spectrum — and the finite window): against the
    untruncated closed form its parts read 0.82 … 1.17. The isotropic disk's parts stay
    within 5 % of the closed form."""
    scene = solid_scene(name, width=256, height=256, view=view)
    measured = np.mean([render_scene(seeded(scene, s), "gl", "egl") for s in SEEDS], axis=0)
    fx, fy = np.meshgrid(*scene.frequencies())
    closed = slice_spectrum(scene.solid, fx, fy)
    exact = name == "aniso" and view == "periodogram"
    levels = expected_periodogram3(scene) if exact else closed
    total, parts = level_ratios(measured, levels, closed)
    assert 0.9 <= total <= 1.1
    assert all(0.9 <= part <= 1.1 for part in parts), parts


def test_expected_periodogram_keeps_the_variance_less_the_truncation():
    """The 3-D truncation at r removes 0.75 % of ∫g² (docs/spec.md §12); the window keeps C(0)."""
    scene = solid_scene("aniso", width=128, height=128, view="periodogram")
    assert expected_periodogram3(scene).mean() == pytest.approx(scene.sigma ** 2 * 0.9925,
                                                                rel=2e-3)


def three_d_spectrum(scene: Scene, fx, fy, fz) -> np.ndarray:
    """The 3-D power spectrum λ₃/3 E|G₃|², written out independently: anisotropic from the
    kernel's two Gaussians; isotropic through E_d exp(κ cos) = sinh κ / κ over the sphere."""
    p, solid = scene.params, scene.solid
    s = 2.0 * math.pi / p.a ** 2
    scale = solid.density / 3.0 * p.K ** 2 / (4.0 * p.a ** 6)
    f2 = fx * fx + fy * fy + fz * fz
    if p.isotropic:
        kappa = np.maximum(2.0 * s * p.F0 * np.sqrt(f2), 1e-12)
        base = -s * (f2 + p.F0 ** 2)  # e^base sinh κ / κ without overflow
        shell = (np.exp(base + kappa) - np.exp(base - kappa)) / (2.0 * kappa)
        return scale * 2.0 * (shell + np.exp(base))
    F = np.array(solid.carrier)
    minus = np.exp(-0.5 * s * ((fx - F[0]) ** 2 + (fy - F[1]) ** 2 + (fz - F[2]) ** 2))
    plus = np.exp(-0.5 * s * ((fx + F[0]) ** 2 + (fy + F[1]) ** 2 + (fz + F[2]) ** 2))
    return scale * (minus + plus) ** 2


@pytest.mark.parametrize("name", ["aniso", "iso"])
def test_closed_form_is_the_3d_spectrum_integrated_along_the_normal(name):
    scene = solid_scene(name, width=48, height=40, fmax=0.35)
    fx, fy = np.meshgrid(*scene.frequencies())
    fz = np.linspace(-0.6, 0.6, 2401)
    numeric = np.trapezoid(three_d_spectrum(scene, fx[..., None], fy[..., None], fz), fz, axis=-1)
    closed = slice_spectrum(scene.solid, fx, fy)
    assert np.abs(closed - numeric).max() <= 2e-3 * numeric.max()


@pytest.mark.parametrize("name", sorted(MODES))
def test_closed_form_integrates_to_the_variance(name):
    scene = solid_scene(name, width=512, height=512)
    total = spectrum.expected_on_grid(scene).sum() / (512 * 512)  # bin area 1/512²
    assert total == pytest.approx(scene.sigma ** 2, rel=2e-3)


def test_kernel_spectrum_view_is_the_projected_kernel_spectrum():
    """G of the kernel through its centre = ∫ G₃ df_z (numerically), G₃ = K/(2a³)[e + e]."""
    scene = solid_scene("aniso", width=40, height=40, view="kernel-spectrum", fmax=0.35)
    p, F = scene.params, np.array(scene.solid.carrier)
    fx, fy = np.meshgrid(*scene.frequencies())
    fz = np.linspace(-0.8, 0.8, 3201)[None, None]
    s = math.pi / p.a ** 2
    G3 = p.K / (2 * p.a ** 3) * sum(np.exp(-s * ((fx[..., None] - c * F[0]) ** 2
                                                 + (fy[..., None] - c * F[1]) ** 2
                                                 + (fz - c * F[2]) ** 2)) for c in (1, -1))
    numeric = np.trapezoid(G3, fz[0, 0], axis=-1)
    got = render_scene(scene, "gl", "egl")
    assert np.abs(got - numeric).max() <= 1e-4 * numeric.max()


@functools.cache
def iso_slice(seed: int, z: float) -> np.ndarray:
    """The isotropic solid's 256² slice at z (GL), flattened; rendered once for the lags
    below, which all correlate against z = 0 (read-only)."""
    base = solid_scene("iso", width=256, height=256, z=z)
    values = render_scene(seeded(base, seed), "gl", "egl").ravel()
    values.setflags(write=False)
    return values


@pytest.mark.slow
@pytest.mark.parametrize("lag", [0.5, 1.0, 2.0, 60.0])
def test_slices_correlate_as_the_closed_form_along_z(lag):
    """The correlation of slices τ px apart, isotropic: exp(−π a² τ²/2) · sin(2πF0τ)/(2πF0τ)
    (the kernels' autocorrelation averaged over the sphere; the DC term, e^(−2πF0²/a²) =
    1e-14 here, left out), pooled over 4 seeds of 256² (numpy)."""
    base = solid_scene("iso", width=256, height=256, z=0.0)
    p = base.params
    want = math.exp(-math.pi * p.a ** 2 * lag ** 2 / 2) * math.sin(2 * math.pi * p.F0 * lag) \
        / (2 * math.pi * p.F0 * lag)
    got = []
    for seed in SEEDS[:4]:
        a, b = iso_slice(seed, 0.0), iso_slice(seed, lag)
        got.append(np.mean(a * b) / base.sigma ** 2)
    assert np.mean(got) == pytest.approx(want, abs=0.05)


def test_files_are_deterministic_and_reproducible(tmp_path):
    flags = ["--dim", "3", "--z", "12.5", "--direction", "0.2,1,0.4", "--size", "64",
             "--impulses", "8"]
    a, b, c = (tmp_path / n for n in ("a.png", "b.png", "c.png"))
    for out, gabor in ((a, run_gabor), (b, gabor_here)):  # a new interpreter, then this one
        assert gabor("render", *flags, "--out", out, "--quiet").returncode == 0
    assert a.read_bytes() == b.read_bytes()
    assert gabor_here("render", "--params-from", a, "--out", c, "--quiet").returncode == 0
    assert c.read_bytes() == a.read_bytes()
    d = tmp_path / "d.png"
    assert gabor_here("render", *flags[:2], "--z", "13", *flags[4:], "--out", d,
                      "--quiet").returncode == 0
    assert d.read_bytes() != a.read_bytes()


def test_slice_800_periods_away_equals_the_one_near_the_origin():
    """2¹⁶ cells per axis is the period: a slice moved by 800 periods (> 10⁹ px) on every axis
    equals the near one within 1e-4 σ (GL), its cell carried as integers."""
    near = solid_scene("iso", width=64, height=64, center=(30.0, -20.0), z=12.0)
    shift = 800 * 65536 * near.params.radius
    far = dataclasses.replace(near, center=(30.0 + shift, -20.0 - shift), z=12.0 + shift)
    a, b = render_scene(near, "gl", "egl"), render_scene(far, "gl", "egl")
    assert np.abs(a - b).max() <= 1e-4 * near.sigma
    moved = dataclasses.replace(near, center=(30.0 + 1024 * near.params.radius, -20.0))
    assert np.abs(render_scene(moved, "gl", "egl") - a).max() > 0.5 * near.sigma  # no 1024 tiling


@pytest.mark.parametrize("filtered", [False, True])
@pytest.mark.parametrize("tile", [16, 1024])
def test_rows_tiles_and_quads_never_change_a_pixel(gl, filtered, tile):
    """The preview's refinement (render_rows) and any tile size give the whole image's
    pixels bit for bit: the slice's 2×2 quads sit on the image's fixed grid."""
    scene = solid_scene("iso", width=90, height=78, center=(123.25, -40.5), zoom=1.3, z=-9.0,
                        filter=filtered)
    whole = gl.render(scene)
    parts = np.vstack([gl.render_rows(scene, a, b) for a, b in ((0, 7), (7, 50), (50, 78))])
    assert np.array_equal(parts, whole)
    assert np.array_equal(gl.render(scene, tile=tile), whole)
