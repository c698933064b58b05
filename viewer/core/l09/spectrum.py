"""Spectral analysis (docs/spec.md §3): the periodogram, radial and angular profiles, and the
expected power spectra of Gabor noise: closed forms for anisotropic and isotropic noise, a
numerical average over the frequency and orientation ranges for band-limited noise, and
Σ weight² Sᵢ for layered designs. numpy only, no OpenGL.

All spectra live on the docs/spec.md §1 grid (``Scene.frequencies``): row 0 = highest fy (y up),
DC at column W//2, row H − 1 − H//2; frequencies in cycles per noise px.
"""

from __future__ import annotations

import numpy as np

from .filtering import transfer
from ..model.params import GaborParams, mean_carrier_energy
from ..model.scene import Scene
from .reference import kernel, kernel_spectrum, kernel_spectrum_radial, windowed
from .table import probabilities

WEIGHT_ENERGY = 1.0 / 3.0  # E[w²] for weights uniform on [−1, 1]
BAND_SPACING = 1.0 / 8.0  # band-limited averages: carrier samples a/8 cycles/px apart at most
BAND_SAMPLES_MAX = 512  # … and at most this many per range
BAND_SAMPLES_TOTAL = 16384  # expected_spectrum: at most this many samples (ranges of many a)
PERIODOGRAM_KERNELS_MAX = 1024  # expected_periodogram: one FFT per sample, at most this many
ISOTROPIC_CHUNK = 2048  # isotropic_power: distinct radii per pass
BAND_CHUNK = 16  # band_window_power: carrier samples per pass


PERIODOGRAM_BYTES = 24  # peak bytes per pixel of periodogram(): input, half spectrum, power




def hann(n: int) -> np.ndarray:
    """The Hann taper at pixel centres: w_k = sin²(π (k + 0.5) / n), float32, shape (n,)."""
    return (np.sin(np.pi * (np.arange(n) + 0.5) / n) ** 2).astype(np.float32)


def periodogram(image: np.ndarray, taper: str = "none") -> np.ndarray:
    """|DFT(N − mean)|² / (W·H) of an image (H×W, row 0 = top), on the docs/spec.md §1 grid.

    Its mean over all bins equals the image's sample variance (Parseval). With the image
    sampled every Δ noise px, it estimates the power spectral density S(f) / Δ².

    float32 throughout, through the real FFT: the half spectrum ``rfft2`` gives (columns
    0 … W/2) completes the rest by Hermitian symmetry, P[k, l] = P[−k mod H, −l mod W];
    about PERIODOGRAM_BYTES bytes per pixel at the peak (complex128 ``fft2`` took ~60).

    `taper` ``hann`` multiplies N − mean by hann(H) ⊗ hann(W) and divides the power by the
    taper's mean square (9/64), so its mean still estimates the variance: the leakage of
    the image's edges (the "+" through DC) falls from 1/f² to 1/f⁶.
    """
    values = np.asarray(image, dtype=np.float32)[::-1]  # row index = y up
    height, width = values.shape
    centred = values - np.float32(values.mean(dtype=np.float64))
    scale = np.float32(values.size)
    if taper == "hann":
        window = hann(height)[:, None] * hann(width)[None, :]
        centred *= window
        scale *= np.float32(np.mean(window.astype(np.float64) ** 2))
        del window
    half = np.fft.rfft2(centred)
    del centred
    power = np.empty((height, width), dtype=np.float32)
    columns = width // 2 + 1
    power[:, :columns] = np.abs(half) ** 2 / scale
    del half
    mirrored = np.arange(columns, width)
    power[:, mirrored] = power[(-np.arange(height)) % height][:, width - mirrored]
    return np.fft.fftshift(power)[::-1]  # back to row 0 = top = highest fy


def expected_spectrum(params: GaborParams, fx: np.ndarray, fy: np.ndarray,
                      limit: int = BAND_SAMPLES_TOTAL) -> np.ndarray:
    """Closed-form power spectral density of the noise, px² (paper eqs. 10–13).

    anisotropic: S(f) = λ E[w²] |G(f)|²;
    isotropic:   S(ρ) = λ E[w²] K²/(2a⁴) exp(−2π(ρ² + F0²)/a²) [1 + I0(4π F0 ρ / a²)],
    evaluated in log space (the Bessel factor overflows float64 for large F0 ρ / a²);
    spectrum-table: S(f) = λ E[w²] Σ_j p_j |G(f; F⃗_j)|², p_j = w_j / Σ w (table_power).
    band-limited: band_kernel_power with at most `limit` carrier samples.
    """
    scale = params.density * WEIGHT_ENERGY
    if params.spectrum_table:
        return scale * table_power(params, fx, fy)
    if params.band_limited:
        return scale * band_kernel_power(params, fx, fy, limit)
    if not params.isotropic:
        return scale * kernel_spectrum(params, fx, fy, params.omega0) ** 2
    rho2 = np.asarray(fx, np.float64) ** 2 + np.asarray(fy, np.float64) ** 2
    if params.smooth:
        return scale * isotropic_power(params, rho2)
    a2 = params.a**2
    log_s = (np.log(scale * params.K**2 / (2.0 * a2 * a2)) - 2.0 * np.pi * (rho2 + params.F0**2) / a2
             + np.logaddexp(0.0, log_i0(4.0 * np.pi * params.F0 * np.sqrt(rho2) / a2)))
    return np.exp(log_s)


def isotropic_power(params: GaborParams, rho2: np.ndarray) -> np.ndarray:
    """E_ω |G(f; F0, ω)|² of the smooth window's kernel at |f|² = rho2, px⁴ (isotropic noise):
    the midpoint rule over ω in [0, π) (the integrand is even and periodic: exact to rounding
    with 16 points per a/(|f| + F0) of the side lobes' swing, 64 … 2048), once per distinct
    |f|, ISOTROPIC_CHUNK radii at a time."""
    rho2 = np.asarray(rho2, np.float64)
    radii, inverse = np.unique(rho2, return_inverse=True)
    rho = np.sqrt(radii)
    count = int(np.clip(16 * np.ceil((rho[-1] + params.F0) / params.a), 64, 2048))
    cosines = np.cos(np.pi * (np.arange(count) + 0.5) / count)
    power = np.empty(len(radii))
    for start in range(0, len(radii), ISOTROPIC_CHUNK):
        part = slice(start, start + ISOTROPIC_CHUNK)
        cross = 2.0 * params.F0 * rho[part, None] * cosines[None]
        base = (radii[part] + params.F0**2)[:, None]
        power[part] = np.mean(kernel_spectrum_radial(params, base - cross, base + cross) ** 2,
                              axis=1)
    return power[inverse].reshape(rho2.shape)


def table_power(params: GaborParams, fx: np.ndarray, fy: np.ndarray) -> np.ndarray:
    """Σ_j p_j |G(f; F⃗_j)|² over a spectrum table's atoms, px⁴, shape of the broadcast fx, fy."""
    total = np.zeros(np.broadcast(fx, fy).shape)
    for (Fx, Fy, _), p in zip(params.atoms, probabilities(params.atoms)):
        total += p * kernel_spectrum(params, fx, fy, np.arctan2(Fy, Fx), np.hypot(Fx, Fy)) ** 2
    return total


def band_samples(params: GaborParams, spacing: float = BAND_SPACING,
                 limit: int | None = None) -> tuple:
    """Midpoint samples of the band-limited carrier: F uniform on [F0_min, F0_max], ω on
    [omega_min, omega_max], at most `spacing`·a cycles/px apart (in F, and along the arc at
    F0_max), at most BAND_SAMPLES_MAX per range and, given a `limit`, that many in all (the
    spacing then grows).

    Returns ``(F, omega)``, flat float64 arrays of equal length; each sample has weight 1/n.
    """
    step = spacing * params.a
    spans = (params.F0_max - params.F0_min,
             (params.omega_max - params.omega_min) * params.F0_max)
    counts = [min(BAND_SAMPLES_MAX, max(1, int(np.ceil(span / step)))) for span in spans]
    if limit is not None and counts[0] * counts[1] > limit:
        shrink = np.sqrt(limit / (counts[0] * counts[1]))
        counts = [max(1, int(count * shrink)) for count in counts]
    F = params.F0_min + (params.F0_max - params.F0_min) * (np.arange(counts[0]) + 0.5) / counts[0]
    omega = params.omega_min + (params.omega_max - params.omega_min) \
        * (np.arange(counts[1]) + 0.5) / counts[1]
    F, omega = np.meshgrid(F, omega)
    return F.ravel(), omega.ravel()


def band_kernel_power(params: GaborParams, fx: np.ndarray, fy: np.ndarray,
                      limit: int = BAND_SAMPLES_TOTAL) -> np.ndarray:
    """E |G(f; F, ω)|² over the band-limited carrier, px⁴, shape of the broadcast fx, fy.

    |G|² = K²/(4a⁴) [e(f − F) + e(f + F) + 2 exp(−2π(|f|² + F²)/a²)], e(v) = exp(−2π|v|²/a²):
    the cross term does not depend on ω, and its mean over F is closed (mean_carrier_energy).
    The two Gaussians are averaged over ``band_samples`` (exact to ~0.5 % with samples a/8
    apart; ranges spanning more than ~128 × a/8 per axis get coarser samples); each is
    separable in fx and fy, so the average over n samples on a grid of X × Y distinct
    frequencies is two (n × X), (n × Y) tables and one matrix product.
    """
    fx, fy = np.broadcast_arrays(np.asarray(fx, np.float64), np.asarray(fy, np.float64))
    if params.smooth:
        return band_window_power(params, fx, fy)
    ux, ix = np.unique(fx, return_inverse=True)
    uy, iy = np.unique(fy, return_inverse=True)
    F, omega = band_samples(params, limit=limit)
    c = 2.0 * np.pi / params.a**2
    table = np.zeros((len(uy), len(ux)))
    for sign in (1.0, -1.0):
        ex = np.exp(-c * (ux[None] - sign * F[:, None] * np.cos(omega)[:, None]) ** 2)
        ey = np.exp(-c * (uy[None] - sign * F[:, None] * np.sin(omega)[:, None]) ** 2)
        table += ey.T @ ex / len(F)
    shifted = table[iy.reshape(fx.shape), ix.reshape(fx.shape)]
    cross = 2.0 * np.exp(-c * (fx * fx + fy * fy)) \
        * mean_carrier_energy(params.F0_min, params.F0_max, params.a)
    return params.K**2 / (4.0 * params.a**4) * (shifted + cross)


def band_window_power(params: GaborParams, fx: np.ndarray, fy: np.ndarray) -> np.ndarray:
    """E |G(f; F, ω)|² of the smooth window's kernel over the band-limited carrier, px⁴: the
    mean over ``band_samples`` of |G|² through the window's table (kernel_spectrum_radial; the
    cross term 2 T(|f − F⃗|/a) T(|f + F⃗|/a) included, since it is not closed), BAND_CHUNK
    samples at a time (not separable in fx and fy)."""
    F, omega = band_samples(params, limit=BAND_SAMPLES_TOTAL)
    Fx, Fy = F * np.cos(omega), F * np.sin(omega)
    flat_x, flat_y = fx.ravel()[:, None], fy.ravel()[:, None]
    base = flat_x * flat_x + flat_y * flat_y
    total = np.zeros(fx.size)
    for start in range(0, len(F), BAND_CHUNK):
        part = slice(start, start + BAND_CHUNK)
        cross = 2.0 * (flat_x * Fx[None, part] + flat_y * Fy[None, part])
        square = base + F[None, part] ** 2
        total += np.sum(kernel_spectrum_radial(params, square - cross, square + cross) ** 2,
                        axis=1)
    return (total / len(F)).reshape(fx.shape)


def log_i0(z: np.ndarray) -> np.ndarray:
    """log I0(z) for z ≥ 0 without overflow.

    Below 700 numpy's i0 is exact enough; above, the asymptotic series
    I0(z) ≈ e^z / sqrt(2π z) · (1 + 1/(8z) + 9/(128 z²) + 225/(3072 z³)), error < 1e-12.
    """
    z = np.asarray(z, dtype=np.float64)
    small = np.minimum(z, 700.0)
    large = np.maximum(z, 700.0)
    series = 1.0 + 1.0 / (8 * large) + 9.0 / (128 * large**2) + 225.0 / (3072 * large**3)
    asymptotic = large - 0.5 * np.log(2.0 * np.pi * large) + np.log(series)
    return np.where(z < 700.0, np.log(np.i0(small)), asymptotic)


def expected_on_grid(scene: Scene) -> np.ndarray:
    """The expected spectrum on the scene's spectrum grid, H×W, px²; Σ weight² Sᵢ for layers;
    the slice's closed form at dim 3;
    a filtered scene's times the pixel filter's |H(f)|² at the scene's zoom (a periodogram's
    noise is drawn at zoom 2·fmax: pass that scene)."""
    fx, fy = np.meshgrid(*scene.frequencies())
    if scene.dim == 3:  # the slice of solid noise (docs/spec.md §12)
        from ..solid.spectrum import slice_spectrum

        expected = slice_spectrum(scene.solid, fx, fy)
    else:
        expected = sum(w * w * expected_spectrum(p, fx, fy) for w, p in scene.noises)
    return expected * transfer(fx, fy, scene.footprint) if scene.filter else expected


def expected_periodogram(scene: Scene, orientations: int = 64) -> np.ndarray:
    """The exact expectation of ``periodogram`` for noise rendered as the scene's periodogram
    view (W×H samples Δ = 1/(2 fmax) px apart), H×W on the spectrum grid.

    Two effects separate it from ``expected_spectrum`` / Δ²: the kernels are truncated at the
    radius r (their spectrum is G convolved with a disk's), and the finite window multiplies
    the autocovariance C(τ) by the triangle (1 − |τx|/W)(1 − |τy|/H). Both are computed
    here: |DFT of the sampled, truncated kernel|² (averaged over `orientations` angles for
    isotropic noise, over ``band_samples`` for band-limited noise) gives λ E[w²] |G_t|²; its
    inverse DFT is C(τ), which is tapered and transformed back. At 10 % of the peak the
    truncation and the window each add ~10–30 %. Tileable noise is periodic over the window:
    its periodogram sees the wrapped C(τ) untapered, so there is no window effect. Layered
    scenes sum weight² times their layers' expectations.
    """
    return sum(w * w * _expected_periodogram(scene, p, orientations) for w, p in scene.noises)


def _expected_periodogram(scene: Scene, p: GaborParams, orientations: int) -> np.ndarray:
    width, height = scene.width, scene.height
    step = 1.0 / (2.0 * scene.fmax)
    x = (np.arange(width) - width // 2) * step
    y = (np.arange(height) - height // 2) * step
    X, Y = np.meshgrid(x, y)
    inside = X * X + Y * Y < p.radius**2
    frequencies, angles, shares = _carrier_samples(p, orientations)
    power = np.zeros((height, width))
    for F, omega, share in zip(frequencies, angles, shares):
        sampled = np.where(inside, windowed(p, kernel(p, X, Y, omega, F),
                                            (X * X + Y * Y) / p.radius**2), 0.0)
        power += share * np.abs(np.fft.fft2(np.fft.ifftshift(sampled))) ** 2
    power *= p.density * WEIGHT_ENERGY * step**2  # λ E[w²] |G_t|² / Δ²
    if scene.tileable:
        return np.fft.fftshift(power)[::-1]
    autocovariance = np.fft.ifft2(power).real
    lag_x, lag_y = np.fft.fftfreq(width) * width, np.fft.fftfreq(height) * height
    triangle = np.outer(1 - np.abs(lag_y) / height, 1 - np.abs(lag_x) / width)
    return np.fft.fftshift(np.fft.fft2(autocovariance * triangle).real)[::-1]


def _carrier_samples(p: GaborParams, orientations: int) -> tuple:
    """(F, ω, share) samples the expected periodogram averages over, the shares summing to 1:
    equal, or a spectrum table's atom probabilities."""
    if p.spectrum_table:
        F = np.array(p.atoms)
        return np.hypot(F[:, 0], F[:, 1]), np.arctan2(F[:, 1], F[:, 0]), probabilities(p.atoms)
    if p.band_limited:
        F, omega = band_samples(p, limit=PERIODOGRAM_KERNELS_MAX)
    elif p.isotropic:
        omega = 2 * np.pi * (np.arange(orientations) + 0.5) / orientations
        F = np.full(orientations, p.F0)
    else:
        F, omega = np.array([p.F0]), np.array([p.omega0])
    return F, omega, np.full(len(F), 1.0 / len(F))


def polar_grid(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """Radius ρ (cycles/px) and angle θ (rad, counter-clockwise from +fx) of every bin, H×W."""
    fx, fy = np.meshgrid(*scene.frequencies())
    return np.hypot(fx, fy), np.arctan2(fy, fx)


def radial_profile(spectrum: np.ndarray, scene: Scene, bins: int = 64) -> tuple:
    """Mean of `spectrum` in `bins` rings out to fmax.

    Returns ``(radius, mean)``: ring centres (cycles/px), shape (bins,), and the mean value
    of the bins in each ring (NaN for an empty ring).
    """
    rho, _ = polar_grid(scene)
    edges = np.linspace(0.0, scene.fmax, bins + 1)
    ring = np.digitize(rho.ravel(), edges) - 1
    inside = ring < bins
    total = np.bincount(ring[inside], weights=spectrum.ravel()[inside], minlength=bins)
    count = np.bincount(ring[inside], minlength=bins)
    with np.errstate(invalid="ignore", divide="ignore"):
        return 0.5 * (edges[1:] + edges[:-1]), total / count


def sector_energy(spectrum: np.ndarray, scene: Scene, sectors: int = 8) -> np.ndarray:
    """Sum of `spectrum` in `sectors` equal angular sectors of the half plane, shape (sectors,).

    Power spectra of real images are even (S(f) = S(−f)), so angles are taken modulo π.
    """
    _, theta = polar_grid(scene)
    index = np.floor((theta % np.pi) / np.pi * sectors).astype(int) % sectors
    return np.bincount(index.ravel(), weights=spectrum.ravel(), minlength=sectors)


def mean_radius(spectrum: np.ndarray, scene: Scene) -> float:
    """Power-weighted mean radius Σ ρ S / Σ S, cycles/px."""
    rho, _ = polar_grid(scene)
    return float(np.sum(rho * spectrum) / np.sum(spectrum))
