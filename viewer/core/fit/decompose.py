"""Gabor noise by example (Galerne, Lagae, Lefebvre, Drettakis 2012; docs/spec.md §7): the
exemplar's power spectrum as a sparse non-negative sum of Gabor kernel spectra, and the
layered spectrum-table design that synthesises it. numpy only.

The spectrum S (px², ``exemplar.spectrum_estimate``) is sampled on a grid of at most
GRID_MAX² bins (every b-th bin of the smoothed periodogram). The dictionary holds, for
octave-spaced bandwidths a, the spectra Φ(f; F⃗, a) = |G(f; F⃗)|² (K = 1) of kernels whose
frequency vectors F⃗ sit on the grid thinned to every t ≈ a/(2δ) bins (δ the bin width; atoms
of one bandwidth then overlap by at most exp(−π/4) ≈ 0.46). Each Gaussian is separable in fx
and fy, so the dictionary acts on a bandwidth's coefficient matrix U as Eʸ U Eˣᵀ (two matrix
products), plus the rank-one cross term of |G|² at DC. The non-negative basis pursuit
denoising problem

    min_c  ½‖W(Φ̃c − S)‖² + λ Σ c,  c ≥ 0   (columns Φ̃ normalised to unit norm in W)

with W = P(ρ)^−½, P the target's mean per radial ring (`radial_weight`): without it the
strongest band dominates the residual and the weak high bands (gravel's 0.35–0.5 cycles/px)
are dropped by the penalty; with it each band's relative error counts. No atom sits beyond
Nyquist (|F⃗| > ½, the grid's corners). The exemplar is first offered to select.py: when one
closed-form noise explains its spectrum, that noise is the design and no atoms are fitted.

is solved by FISTA and stopped when the relative duality gap (P − D)/P falls below `gap`
(dual point: the residual scaled into {θ : Φ̃ᵀθ ≤ λ}). λ = `sparsity` · λ_max, λ_max =
max Φ̃ᵀS being the smallest λ with the empty solution: a scale-free choice (it does not
depend on the exemplar's units or size), 0.3 % by default, which drops the atoms whose
correlation with the residual stays below 0.3 % of the best single atom's correlation with
the spectrum. Measured on scikit-image's brick and grass (docs/by-example.md): 1 % keeps
fewer atoms and fits grass worse (D/D(RPN) 1.28 against 1.20), 0.1 % fits no better and
takes longer; weighting the residual by 1/S (a log-like fit) converged slower and fitted
worse within the iteration cap. Each bandwidth keeps its `max_atoms` largest atoms, and the kept atoms are
refitted without the penalty (debiasing). One spectrum-table layer per bandwidth follows:
weight² · λ_l/3 · p_j = c_j (K = 1), then all weights scaled so that σ equals the exemplar's
standard deviation.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .exemplar import check_exemplar, luminance, quantile_colormap, spectrum_estimate
from ..image.channels import bin_means
from .select import single_noise
from ..model.checks import ParamError
from ..model.params import TABLE_MAX, GaborParams, Layer, seeded
from ..model.records import CONTRAST_MAX, Colour
from ..model.scene import LAYERS_MAX, Scene

GRID_MAX = 256  # the fit's frequency grid: at most this many bins per axis
A_MIN_BINS = 3.5  # the narrowest atom: a ≥ 3.5 δ (its Gaussian's std 0.28 a ≈ one bin)
A_MAX = 0.4  # the widest: kernels of radius 2.4 px
VALUE_MAX = 1e6  # exemplars with larger values are fitted scaled down to it
SPACING = 0.5  # atoms of bandwidth a sit every ≈ a/2 cycles/px
IMPULSES = 32.0  # impulses per cell of every layer
WHITENING = 0.5  # the residual is weighted by P(ρ)^−½ (radial_weight) …
WEIGHT_FLOOR = 1e-3  # … P floored at 1e-3 of its maximum
NYQUIST = 0.5  # no atom, and no weight, beyond |f| = ½ cycles/px (the corners of the grid)
SMOOTHING = 0.5  # the periodogram is smoothed by a Gaussian of SMOOTHING fit bins (std)
COLOUR_STOPS = 64  # a colour design's quantile maps: 64 values (32 lose 1.5 % of the std)


@dataclass(frozen=True)
class FitOptions:
    """Choices of the fit: atoms per layer, bandwidths (None: octaves from the grid's
    finest to A_MAX), λ relative to λ_max, the duality-gap tolerance, iteration cap."""

    max_atoms: int = TABLE_MAX
    bandwidths: tuple | None = None
    sparsity: float = 0.003
    gap: float = 1e-3
    iterations: int = 600
    impulses: float = IMPULSES
    select: bool = True  # try one closed-form noise first (select.py); off with bandwidths
    colour: str = "pca"  # a colour exemplar: "pca" channels, or "luminance" and a colour map


@dataclass(frozen=True)
class Fit:
    """A fitted design and how the fit went: the scene (layers of the spectrum-table mode,
    the exemplar's size, display mean and contrast, colour map), the target spectrum and the
    model on the fit grid (px², unshifted FFT order), the relative gap and iterations."""

    scene: Scene
    mean: float
    contrast: float
    target: np.ndarray
    model: np.ndarray
    gap: float
    iterations: int
    single: object = None  # select.Candidate when the exemplar is one Gabor noise
    channels: tuple = ()  # a colour design: the Fit of each decorrelated channel


class Dictionary:
    """The Gabor atoms of one bandwidth on the thinned grid, as two separable factors."""

    def __init__(self, a: float, fx: np.ndarray, fy: np.ndarray, step: int):
        self.a = a
        self.sx, self.sy = _thinned(len(fx), step), _thinned(len(fy), step)
        self.Fx, self.Fy = fx[self.sx], fy[self.sy]
        dc_x, dc_y = _gauss(fx, a), _gauss(fy, a)
        scale = 1.0 / (4.0 * a**4)  # |G|² = [e(f − F⃗) + e(f + F⃗) + 2 e(f) e(F⃗)] / (4a⁴)
        self.norm = math.sqrt(2.0) * scale * np.linalg.norm(dc_x) * np.linalg.norm(dc_y)
        factor = 2.0 * scale / self.norm  # F⃗ and −F⃗ of a symmetric U blur alike: 2 e(f − F⃗)
        self.ex = (factor * _gauss(fx[:, None] - self.Fx[None], a)).astype(np.float32)
        self.ey = _gauss(fy[:, None] - self.Fy[None], a).astype(np.float32)  # (Ny, my)
        self.dc = np.outer(dc_y, dc_x).astype(np.float32)  # e(f), the cross term's shape
        self.at = (factor * np.outer(_gauss(self.Fy, a), _gauss(self.Fx, a))).astype(np.float32)
        self.allowed = np.hypot(*np.meshgrid(self.Fy, self.Fx, indexing="ij")) <= NYQUIST

    @property
    def shape(self) -> tuple[int, int]:
        return (len(self.Fy), len(self.Fx))

    def apply(self, U: np.ndarray) -> np.ndarray:
        """Σ_j U_j Φ(f; F⃗_j)/norm on the grid (float32), U symmetric (F⃗ and −F⃗ alike)."""
        return self.ey @ U @ self.ex.T + np.sum(U * self.at) * self.dc

    def adjoint(self, R: np.ndarray) -> np.ndarray:
        """⟨Φ(·; F⃗_j)/norm, R⟩ per atom (float32), R symmetric."""
        return self.ey.T @ R @ self.ex + np.sum(R * self.dc) * self.at


def _thinned(n: int, step: int) -> np.ndarray:
    """Indices of the bins of an n-bin FFT axis whose signed index is a multiple of step."""
    signed = np.round(np.fft.fftfreq(n) * n).astype(int)
    return np.nonzero(signed % step == 0)[0]


def _gauss(delta: np.ndarray, a: float) -> np.ndarray:
    """exp(−2π d²/a²) of frequency differences d folded into [−½, ½) (the sampled grid
    is periodic in frequency: aliasing as the rendered noise has it)."""
    d = (delta + 0.5) % 1.0 - 0.5
    return np.exp(-2.0 * np.pi * d * d / (a * a))


def radial_weight(target: np.ndarray, power: float) -> np.ndarray:
    """The residual's weight P(ρ)^−power, P the target's mean per radial ring of one bin
    (floored at WEIGHT_FLOOR of its maximum; zero beyond NYQUIST): every band's relative error counts, not only the
    strongest band's."""
    radius = np.hypot(*np.meshgrid(np.fft.fftfreq(target.shape[0]) * target.shape[0],
                                   np.fft.fftfreq(target.shape[1]) * target.shape[1],
                                   indexing="ij"))
    ring = np.round(radius).astype(int)
    mean = np.bincount(ring.ravel(), target.ravel()) / np.maximum(np.bincount(ring.ravel()), 1)
    mean = np.maximum(mean, WEIGHT_FLOOR * mean.max())
    weight = mean[ring] ** -power
    weight[radius > NYQUIST * min(target.shape)] = 0.0
    return weight / weight.max()


def grid_step(shape: tuple[int, int]) -> int:
    """The periodogram bins per fit bin, b: the fit grid has ≤ GRID_MAX bins per axis."""
    return max(1, math.ceil(max(shape) / GRID_MAX))


def default_bandwidths(bins: int) -> tuple:
    """Octaves a = a_min · 2^k ≤ A_MAX from a_min = A_MIN_BINS / bins (the fit grid's bins)."""
    a = A_MIN_BINS / bins
    out = []
    while a <= A_MAX * 1.0001:
        out.append(a)
        a *= 2.0
    return tuple(out) or (A_MAX,)  # a grid of few bins on its short side (1024×32): the widest


def solve(dictionaries, target: np.ndarray, sparsity: float, gap: float, iterations: int,
          masks=None, weight=None) -> tuple[list, float, int]:
    """Non-negative BPDN by FISTA with a relative duality-gap stop (module docstring).

    Returns the coefficient matrices (one per dictionary), the final relative gap and the
    iterations run. `masks` (bool, per dictionary) fixes a support and drops the penalty
    (the debiasing refit: then `iterations` steps, or until the gap stop).
    """
    w = np.ones(target.shape, np.float32) if weight is None else weight.astype(np.float32)
    scale = [1.0 / np.sqrt(np.maximum((d.ey**2).T @ (w * w) @ (d.ex**2), 1e-30)) for d in dictionaries]
    A = lambda X: w * sum(d.apply(x * n) for d, x, n in zip(dictionaries, X, scale))
    At = lambda R: [d.adjoint(w * R) * n for d, n in zip(dictionaries, scale)]
    target = (w * target).astype(np.float32)
    L = 1.05 * _lipschitz(A, At, [np.ones(d.shape, np.float32) for d in dictionaries])
    lam = 0.0 if masks is not None else sparsity * max(g.max() for g in At(target))
    keep = masks or [d.allowed for d in dictionaries]
    x = [np.zeros(d.shape, np.float32) for d in dictionaries]
    y, t, relative = [v.copy() for v in x], 1.0, math.inf
    for k in range(1, iterations + 1):
        grads = At(A(y) - target)
        new = [np.where(m, np.maximum(0.0, v - (g + lam) / L), 0.0)
               for v, g, m in zip(y, grads, keep)]
        t_next = 0.5 * (1.0 + math.sqrt(1.0 + 4.0 * t * t))
        y = [n + (t - 1.0) / t_next * (n - o) for n, o in zip(new, x)]
        x, t = new, t_next
        if k % 10 == 0:
            relative = _relative_gap(A, At, x, target, lam, keep)
            if relative < gap:
                break
    return [v * n for v, n in zip(x, scale)], relative, k


def _relative_gap(A, At, x, target, lam, keep) -> float:
    """(P − D)/P with the dual point θ = r · min(1, λ / max Φ̃ᵀr) (r the residual)."""
    r = target - A(x)
    primal = 0.5 * np.sum(r * r) + lam * sum(v.sum() for v in x)
    top = max(np.max(np.where(m, g, -np.inf)) for g, m in zip(At(r), keep))
    theta = r * (min(1.0, lam / top) if top > 0 and lam > 0 else 1.0)
    dual = np.sum(target * theta) - 0.5 * np.sum(theta * theta)
    return float((primal - dual) / max(primal, 1e-300))


def _lipschitz(A, At, x, steps: int = 20) -> float:
    """‖Φ̃‖² by power iteration."""
    value = 0.0
    for _ in range(steps):
        norm = math.sqrt(sum(np.sum(v * v) for v in x))
        x = [v / norm for v in x]
        x = At(A(x))
        value = math.sqrt(sum(np.sum(v * v) for v in x))
    return value


def _cap(x: list, max_atoms: int) -> list:
    """Masks of the `max_atoms` largest atoms of each bandwidth, F⃗ and −F⃗ together (the
    coefficients are symmetric, so a pair counts as one atom of the table)."""
    masks = []
    for U in x:
        folded = np.sort(U[U > 0])[::-1]
        threshold = folded[min(len(folded), 2 * max_atoms) - 1] if len(folded) else np.inf
        masks.append((U >= threshold) & (U > 1e-6 * max(U.max(), 1e-300)))
    return masks


def atoms_of(d: Dictionary, U: np.ndarray) -> list:
    """(Fx, Fy, c) of the atoms of one bandwidth in noise space (y up: the image's rows run
    down, so Fy = −f_row), F⃗ and −F⃗ folded onto the half plane; c = U/norm, px⁴ · px²."""
    out = {}
    for iy, ix in zip(*np.nonzero(U > 0)):
        fx, fy = float(d.Fx[ix]), -float(d.Fy[iy])
        if fy < 0 or (fy == 0 and fx < 0):
            fx, fy = -fx, -fy
        key = (round(fx, 12), round(fy, 12))
        out[key] = out.get(key, 0.0) + float(U[iy, ix]) / d.norm
    return [(fx, fy, c) for (fx, fy), c in out.items()]


def layers_of(dictionaries, x, impulses: float, variance: float, max_atoms: int) -> tuple:
    """The spectrum-table layers, each of its `max_atoms` largest atoms: weight² λ/3 p_j =
    c_j, then σ² scaled to `variance`."""
    layers = []
    for d, U in zip(dictionaries, x):
        atoms = sorted(atoms_of(d, U), key=lambda atom: -atom[2])[:max_atoms]
        if not atoms:
            continue
        total = sum(c for _, _, c in atoms)
        params = GaborParams(mode="spectrum-table", a=d.a, K=1.0, impulses=impulses,
                             atoms=tuple((fx, fy, c / total) for fx, fy, c in atoms))
        layers.append(Layer(params, weight=math.sqrt(3.0 * total / params.density)))
    model = sum(layer.weight**2 * layer.params.variance for layer in layers)
    factor = math.sqrt(variance / model)
    return tuple(Layer(layer.params, weight=layer.weight * factor) for layer in layers)


def fit(pixels: np.ndarray, options: FitOptions = FitOptions()) -> Fit:
    """The spectrum-table design of an exemplar (H×W grey or H×W×3 colour, file units)."""
    pixels = check_exemplar(pixels)
    # values far from file units (an EXR up to 3e38) are fitted scaled: their squares, the
    # periodogram's, would overflow; the display's mean and contrast carry the scale back
    scale = max(1.0, float(np.abs(pixels).max()) / VALUE_MAX)
    pixels = pixels / scale if scale > 1.0 else pixels
    grey = luminance(pixels)
    if float(grey.std()) * scale > CONTRAST_MAX:
        raise ParamError("exemplar", f"its contrast (std {float(grey.std()) * scale:.3g}) is "
                                     f"beyond a design's (0, {CONTRAST_MAX:g}]: scale its values")
    coloured = pixels.ndim == 3 and pixels.shape[2] >= 3 and \
        np.ptp(pixels[:, :, :3], axis=2).max() > 1e-6
    if coloured and options.colour == "pca":
        return fit_colour(pixels[:, :, :3] * scale, options)
    mean, contrast = float(grey.mean()), float(grey.std())
    colormap = quantile_colormap(pixels, mean, contrast) if coloured else "grey"
    found = fit_grey(grey, options)
    mean, contrast = mean * scale, contrast * scale  # the display carries the scale back
    scene = Scene(layers=found.scene.layers, width=grey.shape[1], height=grey.shape[0],
                  display=(mean, contrast), colormap=colormap)
    return dataclasses.replace(found, scene=scene, mean=mean, contrast=contrast)


def fit_grey(grey: np.ndarray, options: FitOptions) -> Fit:
    """The design of a grey image (any mean): its layers, σ = its standard deviation."""
    contrast = float(grey.std())
    size = {"width": grey.shape[1], "height": grey.shape[0]}
    if options.select and options.bandwidths is None:
        found = single_noise(grey, options.impulses)
        if found is not None:
            layer = Layer(found.params, weight=contrast / found.params.sigma)
            return Fit(Scene(layers=(layer,), **size), float(grey.mean()), contrast,
                       found.estimate, found.model, 0.0, 0, found)
    b = grid_step(grey.shape)
    h, w = (grey.shape[0] // b) * b, (grey.shape[1] // b) * b
    target = spectrum_estimate(grey[:h, :w], smoothing=SMOOTHING * b)[::b, ::b]
    fy, fx = np.fft.fftfreq(h // b), np.fft.fftfreq(w // b)
    bins = min(len(fx), len(fy))
    bandwidths = options.bandwidths or default_bandwidths(bins)
    dictionaries = [Dictionary(a, fx, fy, max(1, round(SPACING * a * bins)))
                    for a in bandwidths]
    weight = radial_weight(target, WHITENING)
    x, relative, count = solve(dictionaries, target, options.sparsity, options.gap,
                               options.iterations, weight=weight)
    cap = min(options.max_atoms, TABLE_MAX)
    x, _, _ = solve(dictionaries, target, 0.0, options.gap, options.iterations // 4,
                    _cap(x, cap), weight)
    layers = layers_of(dictionaries, x, options.impulses, contrast**2, cap)[:LAYERS_MAX]
    model = sum(d.apply(U) for d, U in zip(dictionaries, x))
    return Fit(Scene(layers=layers, **size), float(grey.mean()), contrast, target, model,
               relative, count)


def principal_axes(rgb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The mean colour and the principal axes of the pixels' colours (N×3): rows, the
    largest variance first, each with its largest component positive."""
    mean = rgb.mean(axis=0)
    centred = rgb - mean
    values, vectors = np.linalg.eigh(centred.T @ centred / len(rgb))
    basis = vectors[:, np.argsort(values)[::-1]].T
    return mean, basis * np.sign(basis[np.arange(3), np.argmax(np.abs(basis), axis=1)])[:, None]


def fit_colour(rgb: np.ndarray, options: FitOptions) -> Fit:
    """A colour design (records.Colour): the pixels' principal axes, each decorrelated
    channel fitted as a grey image with its own design and kept as its quantile map."""
    height, width = rgb.shape[:2]
    mean, basis = principal_axes(rgb.reshape(-1, 3))
    planes = (rgb - mean) @ basis.T
    fits, quantiles = [], []
    for k in range(3):
        plane = planes[:, :, k]
        if np.ptp(plane) <= 1e-9 * max(1.0, float(np.abs(rgb).max())):  # a flat channel:
            fits.append(fits[0])  # its noise is drawn, its quantile map holds it at 0
            quantiles.append((0.0,) * COLOUR_STOPS)
            continue
        fits.append(fit_grey(plane, options))
        quantiles.append(tuple(float(q) for q in bin_means(plane, COLOUR_STOPS)))
    parts = [fit.scene.layers for fit in fits]
    parts = [seeded(part, 0, sum(map(len, parts[:k]))) for k, part in enumerate(parts)]
    colour = Colour(tuple(map(float, mean)), tuple(tuple(map(float, row)) for row in basis),
                    tuple(quantiles), tuple(parts[1:]))
    scene = Scene(layers=parts[0], width=width, height=height, colour=colour)
    grey = luminance(rgb)
    first = fits[0]
    return Fit(scene, float(grey.mean()), float(grey.std()), first.target, first.model,
               max(fit.gap for fit in fits), sum(fit.iterations for fit in fits), first.single,
               tuple(fits))
