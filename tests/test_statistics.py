"""Statistics of rendered noise against the closed forms of docs/spec.md §2, pooled over seeds."""

from __future__ import annotations

import numpy as np
import pytest

from viewer.core.model.presets import PRESETS
from viewer.core import GaborParams, Scene

SEEDS = [1000003 * k + 17 for k in range(8)]
SIZE = 512


def renders(gl, base: GaborParams):
    for seed in SEEDS:
        p = GaborParams(**{**base.to_dict(), "seed": seed})
        yield p, gl.render(Scene(params=p, width=SIZE, height=SIZE)).astype(np.float64)


@pytest.mark.slow
@pytest.mark.parametrize("base", [GaborParams(), GaborParams(mode="isotropic"),
                                  PRESETS["report-aniso-2"]], ids=["aniso", "iso", "aniso-2"])
def test_mean_and_variance_match_closed_form(gl, base):
    """Per image the variance ratio has a spread of ~4 %; pooled over 8 seeds, ~1.4 %.

    The closed form ignores the truncation at the radius, which removes 0.25 % of the energy
    (exp(−2πa²r²) = 0.05² ), well inside the 5 % tolerance.
    """
    ratios, means = [], []
    for p, image in renders(gl, base):
        ratios.append(image.var() / p.variance)
        means.append(image.mean() / p.sigma)
    assert abs(np.mean(ratios) - 1.0) < 0.05
    assert abs(np.mean(means)) < 0.02


@pytest.mark.slow
def test_anisotropic_energy_sits_at_plus_minus_F(gl):
    base = PRESETS["report-aniso-1"]  # F0 0.2, ω0 0.8, a 0.05
    f = np.fft.fftshift(np.fft.fftfreq(SIZE))
    fy, fx = np.meshgrid(f[::-1], f, indexing="ij")  # row 0 = top = highest fy (y up)
    power = sum(np.abs(np.fft.fftshift(np.fft.fft2(image[::-1] - image.mean())))[::-1] ** 2
                for _, image in renders(gl, base))
    F = base.F0 * np.array([np.cos(base.omega0), np.sin(base.omega0)])
    row, col = np.unravel_index(np.argmax(power), power.shape)
    peak = np.array([fx[row, col], fy[row, col]])
    nearest = min(np.linalg.norm(peak - F), np.linalg.norm(peak + F))
    assert nearest <= 1.5 / SIZE  # within one bin (diagonally)
    near = np.minimum(np.hypot(fx - F[0], fy - F[1]), np.hypot(fx + F[0], fy + F[1])) < 2 * base.a
    assert power[near].sum() / power.sum() > 0.95
    mirrored = np.minimum(np.hypot(fx - F[0], fy + F[1]), np.hypot(fx + F[0], fy - F[1])) < base.a
    assert power[mirrored].sum() / power.sum() < 0.01
