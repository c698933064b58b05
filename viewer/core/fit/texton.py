"""The random-phase texton of a fitted design (docs/spec.md §7, `gabor fit --texton-out`):
the design's closed-form power spectrum with random phases, one period of a periodic
texture for engines that prefer a texture lookup to evaluating the noise. numpy only.

A channel's texton is n = DFT⁻¹(√S · e^{iφ}) / std, S the design's spectrum Σ w² S_i on the
image's DFT grid (noise space: columns fx = l/W, rows fy = −k/H, y up; not folded) with its
DC bin zeroed, e^{iφ} the phases of a white noise's DFT (Hermitian: n is real), so that
|DFT(n)|²/(W·H) = S / mean(S) exactly: a grey design's texton m + c·n has the exemplar's
mean m and contrast c and the periodogram c² S / mean(S). A colour design's channels each
get their own phases and go through their quantile maps and the basis as its noise view's
(viewer.core.image.channels).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..image.channels import mix
from ..l09.spectrum import expected_spectrum
from ..model.scene import Scene

WHAT = "random-phase texton"


def design_spectrum(scene: Scene) -> np.ndarray:
    """Σ w² S_i of the scene's layers on its W×H DFT grid (unshifted, y up), px², DC zeroed."""
    fy, fx = np.meshgrid(-np.fft.fftfreq(scene.height), np.fft.fftfreq(scene.width),
                         indexing="ij")
    power = sum(w * w * expected_spectrum(p, fx, fy) for w, p in scene.noises)
    power[0, 0] = 0.0
    return power


def random_phase(power: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """DFT⁻¹(√power · e^{iφ}) at unit std, φ the phases of a white noise's DFT."""
    white = np.fft.fft2(rng.standard_normal(power.shape))
    phase = white / np.maximum(np.abs(white), 1e-300)
    values = np.fft.ifft2(np.sqrt(power) * phase).real
    return values / values.std()


def texton(scene: Scene, seed: int = 0) -> tuple[np.ndarray, dict]:
    """The texton of a design at its size: float64 H×W (grey: m + c·n with the display key,
    else the default mapping 0.5 + n/6, not clamped) or H×W×3 (a colour design, clamped as
    its picture); and what the file's metadata says of it."""
    if scene.colour is None:
        mean, contrast = scene.display or (0.5, 1.0 / 6.0)
        pixels = mean + contrast * random_phase(design_spectrum(scene),
                                                np.random.default_rng([seed, 0]))
        note = (f"periodogram |DFT(t - mean)|^2/(W*H) = contrast^2 * S/mean(S), S the "
                f"design's closed-form spectrum on this grid (DC 0); mean {mean:.9g}, "
                f"contrast {contrast:.9g}; periodic, not clamped; grey: a colour map "
                f"in the design is not applied")
        return pixels, {"what": WHAT, "normalisation": note, "seed": seed}
    noise = dataclasses.replace(scene, view="noise")
    raw = np.stack([part.sigma * random_phase(design_spectrum(part),
                                              np.random.default_rng([seed, k]))
                    for k, part in enumerate(noise.channels)], axis=-1)
    note = ("each channel k: n_k = the design's channel spectrum with random phases, unit "
            "std; RGB = clamp(mean + sum_k Q_k(n_k) basis_k, 0, 1) as the colour design's "
            "picture; periodic")
    return mix(raw, noise).astype(np.float64), {"what": WHAT, "normalisation": note,
                                                "seed": seed}
