"""Signals of the complex sum (docs/spec.md §10): GLSL = numpy for every signal and mode, the
closed forms of its parts and its intensity, phasor noise's contrast claim, and the filtered
phasor against a supersampled truth."""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest

from viewer.api import render_scene
from viewer.core import Scene
from viewer.core.image import signals
from viewer.core.model.checks import ParamError
from viewer.core.model.params import GaborParams, Layer

TABLE = GaborParams(mode="spectrum-table", atoms=((0.05, 0.02, 1.0), (0.0, 0.08, 2.0)))
NOISES = {
    "anisotropic": GaborParams(F0=0.15, omega0=0.6),
    "isotropic": GaborParams(F0=0.12, mode="isotropic", seed=9),
    "band-limited": GaborParams(mode="band-limited", F0_min=0.05, F0_max=0.2, omega_min=0.2,
                                omega_max=1.5, seed=3),
    "spectrum-table": TABLE,
}
SIGNALS = ("imag", "phase", "intensity", "phasor")


def scale(scene: Scene) -> float:
    """The unit a signal's raw values are compared in: its σ, or 1 for phase and phasor."""
    name = {"imag": "imag_sigma", "intensity": "intensity_scale"}.get(scene.signal)
    return scene.part_sigma(name) if name else 1.0


def assert_gl_is_numpy(scene: Scene):
    """GL = numpy within 1e-3 of the signal's scale on ≥ 99.9 % of pixels (docs/spec.md §9);
    phase and phasor modulo 1, ignoring pixels whose intensity is below 1e-3 σ_I; a square
    profile may flip on ≤ 0.5 % of pixels (its edges)."""
    got, want = render_scene(scene, "gl"), render_scene(scene, "numpy")
    assert got.shape == want.shape == (scene.height, scene.width)
    error = np.abs(got.astype(np.float64) - want) / scale(scene)
    if scene.signal in ("phase", "phasor"):
        error = np.minimum(error, 1.0 - error)
        strength = render_scene(dataclasses.replace(scene, signal="intensity"), "numpy")
        error = error[strength > 1e-3 * scene.part_sigma("intensity_scale")]
    if scene.signal == "phasor" and scene.profile == "square":
        assert np.mean(error > 1e-3) <= 0.005
        return
    assert np.mean(error <= 1e-3) >= 0.999, (error.max(), np.mean(error <= 1e-3))
    assert np.std(want) > 0.01  # a real image


@pytest.mark.parametrize("mode", NOISES)
@pytest.mark.parametrize("signal", SIGNALS)
def test_gl_equals_numpy_every_signal_and_mode(gl, mode, signal):
    scene = Scene(params=NOISES[mode], width=48, height=40, center=(3e8, -1e9), signal=signal,
                  profile="sawtooth")
    assert_gl_is_numpy(scene)


@pytest.mark.parametrize("signal", SIGNALS)
@pytest.mark.parametrize("frame", ["filtered", "tileable", "plane", "layers"])
def test_gl_equals_numpy_filtered_tileable_plane_layers(gl, signal, frame):
    base = Scene(params=NOISES["anisotropic"], width=48, height=40, center=(1234.5, -77.0),
                 signal=signal, profile="square", duty=0.3)
    scene = {
        "filtered": dataclasses.replace(base, zoom=0.3, filter=True),
        "tileable": dataclasses.replace(base, tileable=True),
        "plane": dataclasses.replace(base, view="plane", filter=True),
        "layers": dataclasses.replace(base, signal="phase" if signal == "phasor" else signal,
                                      layers=(Layer(NOISES["isotropic"], 0.7),
                                              Layer(NOISES["band-limited"], 1.3))),
    }[frame]
    assert_gl_is_numpy(scene)


def test_layers_show_the_signal_of_the_summed_complex_sum():
    """A layered scene's phase is the phase of Σ weight · Sᵢ, not a sum of phases."""
    one, two = NOISES["anisotropic"], NOISES["isotropic"]
    scene = Scene(layers=(Layer(one, 0.5), Layer(two, 2.0)), width=32, height=24,
                  signal="phase")
    parts = [render_scene(dataclasses.replace(scene, layers=(), params=p, signal="imag"),
                          "numpy").astype(np.float64) for p in (one, two)]
    reals = [render_scene(dataclasses.replace(scene, layers=(), params=p, signal="value"),
                          "numpy").astype(np.float64) for p in (one, two)]
    im, re = 0.5 * parts[0] + 2.0 * parts[1], 0.5 * reals[0] + 2.0 * reals[1]
    error = np.abs(render_scene(scene, "numpy") - signals.phase(re, im))
    assert np.max(np.minimum(error, 1 - error)) < 1e-5


def test_value_keeps_the_real_only_path(gl):
    """The default signal renders the real-only loop's noise bit for bit: Re S of the complex
    sum is it to float32 rounding, but value never runs the complex loop."""
    scene = Scene(params=NOISES["isotropic"], width=40, height=32)
    value = render_scene(scene, "gl")
    assert value.ndim == 2
    real = render_scene(dataclasses.replace(scene, signal="value"), "numpy")
    assert np.abs(value - real).max() < 1e-3 * scene.sigma


# ---- closed forms (docs/spec.md §10) ----

def moments(params: GaborParams, seeds=(0, 1, 2, 3), size=384) -> dict:
    """Pooled moments of S over `seeds`, each a size² view at zoom 1/8 (≈ 150² cells)."""
    re, im = [], []
    for seed in seeds:
        scene = Scene(params=dataclasses.replace(params, seed=seed), width=size, height=size,
                      zoom=0.125, signal="imag")
        im.append(render_scene(scene, "gl").astype(np.float64).ravel())
        re.append(render_scene(dataclasses.replace(scene, signal="value"), "gl")
                  .astype(np.float64).ravel())
    re, im = np.concatenate(re), np.concatenate(im)
    power = re * re + im * im
    return {"re2": np.mean(re * re), "im2": np.mean(im * im), "reim": np.mean(re * im),
            "S2": np.mean(power), "S4": np.mean(power * power)}


@pytest.mark.parametrize("F0", [0.0218, 0.05])
def test_parts_and_intensity_match_their_closed_forms(gl, F0):
    """Var Re = σ₀²(1 + C), Var Im = σ₀²(1 − C), Cov = 0, E|S|² = 2σ₀², and
    E|S|⁴ = σ₀⁴(8 + 4C²) + λ E[w⁴] K⁴/(4a²) (Gaussian part plus the shot noise's fourth
    cumulant λ E[w⁴] ∫|h|⁴, E[w⁴] = 1/5). At F0 = 0.0218, a = 0.05, C = 0.30: the parts'
    variances differ by (1 + C)/(1 − C) = 1.86, so imag's variance is not value's."""
    params = GaborParams(F0=F0, a=0.05, impulses=16)
    C, base = params.carrier_term, params.sigma**2 / (1.0 + params.carrier_term)
    m = moments(params)
    assert m["re2"] == pytest.approx(base * (1 + C), rel=0.02)
    assert m["im2"] == pytest.approx(base * (1 - C), rel=0.02)
    assert params.imag_sigma**2 == pytest.approx(base * (1 - C), rel=1e-12)
    assert abs(m["reim"]) < 0.03 * base
    assert m["S2"] == pytest.approx(2 * base, rel=0.02)
    assert m["S2"] == pytest.approx(params.intensity_scale**2, rel=1e-2)
    fourth = base**2 * (8 + 4 * C * C) + params.density / 5 * params.K**4 / (4 * params.a**2)
    assert m["S4"] == pytest.approx(fourth, rel=0.03)  # without the cumulant: 3.4 %, 4.9 % off
    if C > 0.2:  # the non-circular case: the closed form tells the parts apart
        assert m["re2"] / m["im2"] == pytest.approx((1 + C) / (1 - C), rel=0.08)


# ---- phasor noise: the contrast claim (Tricard et al. 2019) ----

def arcsine_cdf(t):
    return 1.0 - np.arccos(np.clip(2 * t - 1, -1, 1)) / np.pi


def ks(values: np.ndarray, cdf) -> float:
    """Kolmogorov–Smirnov distance of the sample `values` from `cdf`."""
    x = np.sort(values.ravel())
    n = len(x)
    f = cdf(x)
    return float(max(np.max(np.arange(1, n + 1) / n - f), np.max(f - np.arange(n) / n)))


@functools.cache
def phasor_image(impulses: float, profile="sine", duty=0.5, signal="phasor") -> np.ndarray:
    """Phasor noise at F0 = 0.2 ≳ a = 0.05 (C = e^(−32 π)), 512² at zoom 1/8 (≈ 210² cells);
    rendered once per argument list for the tests below (read-only)."""
    params = GaborParams(F0=0.2, a=0.05, impulses=impulses, omega0=0.3, seed=11)
    scene = Scene(params=params, width=512, height=512, zoom=0.125, signal=signal,
                  profile=profile, duty=duty)
    image = render_scene(scene, "gl").astype(np.float64)
    image.setflags(write=False)
    return image


@pytest.mark.slow
@pytest.mark.parametrize("impulses", [8, 64])
def test_phasor_histograms_are_the_profiles_own_law(gl, impulses):
    """sine: the arcsine law; sawtooth: uniform; square: P(1) = duty — at 8 and 64 impulses
    alike (KS ≤ 0.02), while value noise is Gaussian, far from the arcsine law."""
    assert ks(phasor_image(impulses), arcsine_cdf) <= 0.02
    assert ks(phasor_image(impulses, "sawtooth"), lambda t: np.clip(t, 0, 1)) <= 0.02
    square = phasor_image(impulses, "square", duty=0.3)
    assert set(np.unique(square)) <= {0.0, 1.0}
    assert np.mean(square) == pytest.approx(0.3, abs=0.01)
    value = phasor_image(impulses, signal="value")
    shown = np.clip(0.5 + 0.5 * value / (3 * value.std()), 0, 1)
    assert ks(shown, arcsine_cdf) > 0.1  # the claim can fail: Gabor noise is not arcsine


def test_value_sigma_scales_with_the_density_phasor_contrast_does_not(gl):
    few, many = phasor_image(8, signal="value"), phasor_image(64, signal="value")
    assert many.std() / few.std() == pytest.approx(math.sqrt(8), rel=0.05)
    assert phasor_image(64).std() == pytest.approx(phasor_image(8).std(), rel=0.03)
    assert phasor_image(64).std() == pytest.approx(math.sqrt(0.125), rel=0.03)  # arcsine σ


# ---- the filtered phasor: harmonics attenuated by the footprint ----

def supersampled(scene: Scene, n: int = 7) -> np.ndarray:
    """The unfiltered signal n×n per output pixel, blurred by the pixel filter's Gaussian
    (s output px = n s fine px), sampled at the output pixel centres: the truth."""
    fine = dataclasses.replace(scene, filter=False, width=scene.width * n,
                               height=scene.height * n, zoom=scene.zoom * n)
    y = render_scene(fine, "gl").astype(np.float64)
    k = np.arange(-3 * n, 3 * n + 1)
    w = np.exp(-0.5 * (k / (scene.filter_width * n)) ** 2)
    w /= w.sum()
    padded = np.pad(y, 3 * n, mode="edge")
    rows = np.apply_along_axis(lambda r: np.convolve(r, w, mode="valid"), 1, padded)
    both = np.apply_along_axis(lambda c: np.convolve(c, w, mode="valid"), 0, rows)
    return both[n // 2::n, n // 2::n]


@pytest.mark.parametrize("profile", ["square", "sawtooth", "sine"])
@pytest.mark.parametrize("zoom", [0.5, 0.125])
def test_filtered_phasor_follows_the_supersampled_truth(gl, profile, zoom):
    """Blurring the profile by s_ψ = 2π sqrt(f₀ᵀSf₀) (harmonic k × exp(−k² s_ψ²/2)) is within
    0.08 RMS of the truth and at least 1.4× nearer than the profile of the filtered phase
    alone."""
    scene = Scene(params=GaborParams(F0=0.0625), width=64, height=64, zoom=zoom,
                  signal="phasor", profile=profile, duty=0.4, filter=True)
    truth = supersampled(scene)
    blurred = render_scene(scene, "gl").astype(np.float64)
    phase = render_scene(dataclasses.replace(scene, signal="phase"), "gl").astype(np.float64)
    sharp = signals.profile(phase, profile, 0.4)
    rms = lambda a: float(np.sqrt(np.mean((a - truth) ** 2)))
    assert rms(blurred) <= 0.08
    assert rms(blurred) * 1.4 <= rms(sharp)


def test_blurred_profiles_keep_their_means_and_fade_to_them():
    """∫ y_s dφ = ∫ y dφ for every blur; a wide blur gives the mean (1/2, D)."""
    phi = (np.arange(4096) + 0.5) / 4096
    for name, mean in (("sine", 0.5), ("sawtooth", 0.5), ("square", 0.3)):
        for s in (0.0, 0.3, 2.0):
            assert np.mean(signals.profile(phi, name, 0.3, s)) == pytest.approx(mean, abs=2e-3)
        assert np.ptp(signals.profile(phi, name, 0.3, 9.0)) < 1e-6
    # harmonic 1 of the blurred square is the sharp one's times exp(−s²/2)
    sharp, soft = (signals.profile(phi, "square", 0.3, s) for s in (0.0, 0.7))
    h = lambda y: np.abs(np.sum(y * np.exp(-2j * np.pi * phi)))
    assert h(soft) / h(sharp) == pytest.approx(math.exp(-0.5 * 0.7**2), rel=2e-3)


def test_filtered_phasor_refuses_other_modes_and_layers():
    for bad in ({"params": NOISES["isotropic"]},
                {"layers": (Layer(NOISES["anisotropic"]), Layer(NOISES["anisotropic"]))}):
        with pytest.raises(ParamError, match="--signal: --filter blurs phasor"):
            Scene(signal="phasor", filter=True, **bad)
    Scene(signal="phase", filter=True, params=NOISES["isotropic"])  # the others filter


@pytest.mark.parametrize("filtered", [False, True])
@pytest.mark.parametrize("mode", NOISES)
def test_complex_quads_equal_one_pixel_per_fragment(gl, mode, filtered):
    """The complex sum in 2×2 quads (gaborComplex4, gaborComplexFootprint4: Re and Im in two
    colour attachments; anisotropic carriers by the angle sums) gives one pixel per
    fragment's (Re, Im) to float rounding, odd sizes and a tileable grid included."""
    from viewer.gl.renderer import GLRenderer

    one = GLRenderer(ctx=gl.ctx, quads=False)
    try:
        for tileable in (False, True):
            scene = Scene(params=NOISES[mode], width=61, height=45, zoom=0.6, signal="imag",
                          filter=filtered, tileable=tileable)
            layout = gl.layout("noise", filtered, True)
            assert (layout.block, layout.attachments) == (2, 2)
            quads, single = gl.render(scene), one.render(scene)
            assert quads.shape == single.shape == (45, 61, 2) and np.std(single) > 0.05
            assert np.abs(quads.astype(np.float64) - single).max() <= 2e-5 * scene.sigma
    finally:
        one.release()


def test_tiles_and_bands_never_change_a_signal_pixel(gl):
    """Tile size (GL) and streamed bands (numpy: 64 rows each, the plane view's per-pixel
    footprint taken from each band's own rows) give the whole image's pixels."""
    from viewer.api import render_bands

    scene = Scene(params=NOISES["anisotropic"], width=40, height=150, view="plane",
                  filter=True, signal="phasor", profile="sawtooth", pitch=30)
    whole = render_scene(scene, "numpy")
    streamed = np.vstack([rows for _, rows in render_bands(scene, "numpy")])
    assert np.array_equal(whole, streamed) and np.std(whole) > 0.05
    flat = dataclasses.replace(scene, view="noise", zoom=0.5, height=70)
    assert np.array_equal(render_scene(flat, "gl", tile=16), render_scene(flat, "gl"))
