"""The numpy twin of shaders/lib/gabor.glsl: the same impulse stream, evaluated in float64.

Each function here mirrors the GLSL function of the same name (``gaborMorton`` ↔ ``morton``
and so on). The integer parts (Morton code, seed, LCG, Poisson count) are bit-identical to the
shader; the kernel sums run in float64. Vectorised across cells and pixels, never a Python loop
per pixel. No OpenGL here: this backend works on any machine.
"""

from __future__ import annotations

import numpy as np

from . import filtering
from ..surface import plane
from ..model.grid import CELL_PERIOD, CellGrid
from ..model.params import GaborParams
from ..model.scene import Scene, is_complex
from .table import pick, table_rows
from .window import envelope_spectrum, window

LCG_MULTIPLIER = np.uint64(3039177861)
UINT32_MASK = np.uint64(0xFFFFFFFF)
POISSON_CHUNK = np.float32(64.0)  # Poisson means above this are split (docs/spec.md §2 step 4)
INV_2_32 = np.float32(1.0 / 4294967296.0)  # exact in float32


def spread_bits(v: np.ndarray) -> np.ndarray:
    """The 16 low bits of `v` moved to the even bit positions (bit k → bit 2k), uint32."""
    v = np.asarray(v, dtype=np.uint32) & np.uint32(0xFFFF)
    v = (v | (v << np.uint32(8))) & np.uint32(0x00FF00FF)
    v = (v | (v << np.uint32(4))) & np.uint32(0x0F0F0F0F)
    v = (v | (v << np.uint32(2))) & np.uint32(0x33333333)
    v = (v | (v << np.uint32(1))) & np.uint32(0x55555555)
    return v


def morton(i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Morton code of cell (i mod 2**16, j mod 2**16): bit k of i → 2k, of j → 2k+1."""
    i = np.asarray(i, dtype=np.int64) % CELL_PERIOD
    j = np.asarray(j, dtype=np.int64) % CELL_PERIOD
    return spread_bits(i) | (spread_bits(j) << np.uint32(1))


def periodic_index(i: np.ndarray, j: np.ndarray, period: tuple[int, int]) -> np.ndarray:
    """Row-major index (j mod Py) · Px + (i mod Px) of cell (i, j), floor modulo (eq. 16)."""
    px, py = period
    i = np.asarray(i, dtype=np.int64) % px
    j = np.asarray(j, dtype=np.int64) % py
    return (j * px + i).astype(np.uint64)


def cell_seed(i: np.ndarray, j: np.ndarray, offset: int,
              period: tuple[int, int] | None = None) -> np.ndarray:
    """Seed of cell (i, j): morton + offset (mod 2**32), with 0 replaced by 1. uint32.

    With a `period` (tileable noise) the paper's eq. 16 replaces the Morton code: the
    row-major cell index modulo the period (``periodic_index``).
    """
    code = morton(i, j).astype(np.uint64) if period is None else periodic_index(i, j, period)
    s = (code + np.uint64(offset)) & UINT32_MASK
    return np.where(s == 0, np.uint64(1), s).astype(np.uint32)


class Lcg:
    """One multiplicative LCG per cell, x ← x · 3039177861 (mod 2**32), advanced in lockstep.

    ``uniform(active)`` advances only the generators selected by the boolean mask `active`,
    so each cell consumes its own stream exactly as the shader's per-cell loop does.
    """

    def __init__(self, seeds: np.ndarray):
        self.state = np.asarray(seeds, dtype=np.uint32).copy()

    def next(self, active: np.ndarray | None = None) -> np.ndarray:
        stepped = ((self.state.astype(np.uint64) * LCG_MULTIPLIER) & UINT32_MASK).astype(np.uint32)
        self.state = stepped if active is None else np.where(active, stepped, self.state)
        return self.state

    def uniform(self, active: np.ndarray | None = None) -> np.ndarray:
        """u = float32(next()) / 2**32, float32 in [0, 1]."""
        return self.next(active).astype(np.float32) * INV_2_32


def poisson(lcg: Lcg, mean: float) -> np.ndarray:
    """Poisson counts of the given mean, one per generator, by Knuth's product in float32.

    Means above 64 are split into c = ceil(m/64) variates of mean m/c drawn one after the
    other from the same stream and added. Returns int64 counts, shape of `lcg.state`.
    """
    m = np.float32(mean)
    chunks = int(np.ceil(m / POISSON_CHUNK))
    threshold = np.exp(-(m / np.float32(chunks)), dtype=np.float32)  # g = exp(−m/c)
    count = np.zeros(lcg.state.shape, dtype=np.int64)
    for _ in range(chunks):
        t = lcg.uniform()
        active = t > threshold
        while active.any():  # while (t > g) { k++; t *= u(); }
            count += active
            t = np.where(active, t * lcg.uniform(active), t)
            active = t > threshold
    return count


def cell_impulses(params: GaborParams, i: np.ndarray, j: np.ndarray,
                  grid: CellGrid | None = None) -> dict:
    """The impulses of cells (i, j), shape (C,), as padded arrays of shape (C, n_max).

    Draw order per impulse (docs/spec.md §2 step 5): ξx, ξy, w = −1 + 2u, ωi = 2πu, and in
    band-limited mode a fifth, F = F0_min + (F0_max − F0_min) u, with the orientation
    omega_min + (omega_max − omega_min) u from the fourth; in spectrum-table mode a fifth
    picks the atom (viewer/core/l09/table.py) whose F⃗ = |F| (cos ω, sin ω) the kernel uses. Returns a dict with ``x, y``
    (position inside the cell, cell units, float64), ``w`` (weight), ``omega`` (orientation
    used, radians), ``F`` (frequency used, cycles/px) and ``valid`` (bool mask of real
    impulses). `grid` (default: the params' own) sets the seeds and the mean count per cell.
    """
    grid = grid or params.grid
    lcg = Lcg(cell_seed(i, j, params.seed, grid.period))
    count = poisson(lcg, grid.impulses)
    n_max = int(count.max(initial=0))
    fifth = params.band_limited or params.spectrum_table
    draws = np.zeros((5 if fifth else 4, len(count), n_max), dtype=np.float32)
    for k in range(n_max):
        active = k < count
        for d in range(len(draws)):
            draws[d, :, k] = lcg.uniform(active)
    xi, yi, uw, uo = draws[:4].astype(np.float64)
    omega, F = _carriers(params, uo, draws[4] if fifth else None)
    valid = np.arange(n_max) < count[:, None]
    return {"x": xi, "y": yi, "w": -1.0 + 2.0 * uw, "omega": omega, "F": F, "valid": valid}


def _carriers(params: GaborParams, uo: np.ndarray, uf: np.ndarray | None) -> tuple:
    """Orientation and frequency of each impulse's kernel from its 4th (and 5th) draws."""
    if params.spectrum_table:  # the 5th draw picks an atom, float32 u against float32 c
        rows = table_rows(params.atoms)
        atom = rows[pick(rows, uf)].astype(np.float64)
        return np.arctan2(atom[..., 1], atom[..., 0]), np.hypot(atom[..., 0], atom[..., 1])
    uf = None if uf is None else uf.astype(np.float64)
    if params.band_limited:
        _, low, high = params.angles
        omega = low + (high - low) * uo
        return omega, params.F0_min + (params.F0_max - params.F0_min) * uf
    omega = 2.0 * np.pi * uo if params.isotropic else np.full_like(uo, params.angles[0])
    return omega, np.full_like(uo, params.F0)


def kernel(params: GaborParams, x: np.ndarray, y: np.ndarray, omega,
           frequency=None, imag: bool = False) -> np.ndarray:
    """Gabor kernel, report eq. 1: g = K exp(−π a² (x² + y²)) cos(2π F0 (x cos ω + y sin ω)).

    x, y in px (any broadcastable shapes); omega in radians; `frequency` replaces F0
    (band-limited kernels each have their own). Returns float64; with `imag` the complex
    kernel K exp(−π a² |x|²) exp(i 2π F0 x·ω) (complex128, docs/spec.md §10).
    """
    F = params.F0 if frequency is None else frequency
    envelope = params.K * np.exp(-np.pi * params.a**2 * (x * x + y * y))
    return envelope * carrier(2.0 * np.pi * F * (x * np.cos(omega) + y * np.sin(omega)), imag)


def carrier(argument: np.ndarray, imag: bool) -> np.ndarray:
    """cos(argument), or with `imag` exp(i · argument) (cos and sin: the complex sum)."""
    return np.cos(argument) + (1j * np.sin(argument) if imag else 0.0)


def summed(point: np.ndarray, values: np.ndarray, count: int) -> np.ndarray:
    """Σ values per point (np.bincount), complex values part by part."""
    if not np.iscomplexobj(values):
        return np.bincount(point, weights=values, minlength=count)
    return (np.bincount(point, weights=values.real, minlength=count)
            + 1j * np.bincount(point, weights=values.imag, minlength=count))


def noise(params: GaborParams, qx: np.ndarray, qy: np.ndarray, cell=(0, 0),
          grid: CellGrid | None = None, imag: bool = False) -> np.ndarray:
    """Gabor noise N at cell-local points (docs/spec.md §2 steps 1–6).

    Parameters
    ----------
    qx, qy : ndarray of float64, same shape
        Positions in cell units (px / cell size) relative to the integer cell `cell`.
    cell : (int, int)
        The anchor cell; only its value modulo 2**16 (or the grid's period) matters.
    grid : CellGrid, optional
        The cells, their seeds and mean counts; default the params' own (docs/spec.md §2), or a
        tileable grid (GaborParams.periodic_grid).

    imag : bool
        The complex sum S (cos and sin of each carrier; complex128, Re S = N), gaborComplex.

    Returns
    -------
    ndarray of float64, shape of `qx`: the sum over the 3×3 cells around each point of
    w · g(d · r; ω) for every impulse with |d| < 1 (d in cell units).
    """
    qx, qy = np.broadcast_arrays(np.asarray(qx, np.float64), np.asarray(qy, np.float64))
    shape = qx.shape
    qx, qy = qx.ravel(), qy.ravel()
    own_i, own_j = np.floor(qx).astype(np.int64), np.floor(qy).astype(np.int64)
    cells, owner = np.unique(np.stack([own_i, own_j], axis=1), axis=0, return_inverse=True)
    owner = owner.ravel()
    around = np.array([(di, dj) for dj in (-1, 0, 1) for di in (-1, 0, 1)])
    needed = np.unique((cells[:, None, :] + around[None]).reshape(-1, 2), axis=0)
    grid = grid or params.grid
    impulses = cell_impulses(params, needed[:, 0] + cell[0], needed[:, 1] + cell[1], grid)
    index = {tuple(c): n for n, c in enumerate(needed)}
    out = np.zeros(qx.shape, dtype=np.complex128 if imag else np.float64)
    order = np.argsort(owner, kind="stable")
    bounds = np.searchsorted(owner[order], np.arange(len(cells) + 1))
    for c, (ci, cj) in enumerate(cells):
        members = order[bounds[c]:bounds[c + 1]]
        rows = [index[(ci + di, cj + dj)] for di, dj in around]
        out[members] = _sum_cells(params, qx[members], qy[members], needed[rows], impulses, rows,
                                  grid.reach, imag)
    return out.reshape(shape)


def _sum_cells(params, qx, qy, cells, impulses, rows, reach, imag=False) -> np.ndarray:
    """Σ w g(d r; ω) over the impulses of `cells` (rows of `impulses`) at points (qx, qy)."""
    ix = (cells[:, 0:1] + impulses["x"][rows]).ravel()  # impulse positions, cell units
    iy = (cells[:, 1:2] + impulses["y"][rows]).ravel()
    keep = impulses["valid"][rows].ravel()
    ix, iy = ix[keep], iy[keep]
    w, omega = impulses["w"][rows].ravel()[keep], impulses["omega"][rows].ravel()[keep]
    F = impulses["F"][rows].ravel()[keep]
    dx = (qx[:, None] - ix[None]) * reach[0]  # radius units
    dy = (qy[:, None] - iy[None]) * reach[1]
    point, impulse = np.nonzero(dx * dx + dy * dy < 1.0)  # truncation test |d|² < 1
    r = params.radius
    x, y = dx[point, impulse], dy[point, impulse]
    g = kernel(params, x * r, y * r, omega[impulse], F[impulse], imag)
    return summed(point, w[impulse] * windowed(params, g, x * x + y * y), len(qx))


def windowed(params: GaborParams, g: np.ndarray, d2: np.ndarray) -> np.ndarray:
    """Kernel values g at d2 = |d|² (radius units) through the kernels' window: as they are
    where truncated (the cut is the sums' test d2 < 1), times window(d2) where smooth."""
    return g * window(d2) if params.smooth else g


def noise_filtered(params: GaborParams, qx: np.ndarray, qy: np.ndarray, S, cell=(0, 0),
                   grid: CellGrid | None = None, imag: bool = False) -> np.ndarray:
    """Gabor noise averaged over a Gaussian pixel footprint (gaborNoiseFootprint), float64.

    Parameters
    ----------
    qx, qy : ndarray of float64, same shape
        Positions in cell units relative to the integer cell `cell` (as ``noise``).
    S : array (2, 2) or qx.shape + (2, 2)
        Footprint covariance, noise px² (viewer.core.l09.filtering.footprint).

    Each kernel becomes its filtered kernel (viewer.core.l09.filtering), truncated where
    dᵀ B⁻¹ d = 1 (d in radius units); a point sums the cells up to ``Filter.cells`` each side
    of its own whose nearest point lies within ``reach``; where the filtered σ is certainly
    below FILTER_FLOOR · σ the value is the mean, 0. `imag`: the filtered complex sum
    (gaborComplexFootprint; complex128).
    """
    qx, qy = np.broadcast_arrays(np.asarray(qx, np.float64), np.asarray(qy, np.float64))
    shape = qx.shape
    S = np.broadcast_to(np.asarray(S, np.float64), shape + (2, 2)).reshape(-1, 2, 2)
    qx, qy = qx.ravel(), qy.ravel()
    h = filtering.Filter.of(S, params)
    live = filtering.share_bound(h, params) >= filtering.FILTER_FLOOR ** 2
    out = np.zeros(qx.shape, dtype=np.complex128 if imag else np.float64)
    if not live.any():
        return out.reshape(shape)
    reach = int(h.cells[live].max())
    own_i, own_j = np.floor(qx).astype(np.int64), np.floor(qy).astype(np.int64)
    cells, owner = np.unique(np.stack([own_i, own_j], axis=1)[live], axis=0, return_inverse=True)
    owner = owner.ravel()
    span = range(-reach, reach + 1)
    around = np.array([(di, dj) for dj in span for di in span])
    needed = np.unique((cells[:, None, :] + around[None]).reshape(-1, 2), axis=0)
    grid = grid or params.grid
    impulses = cell_impulses(params, needed[:, 0] + cell[0], needed[:, 1] + cell[1], grid)
    index = {tuple(c): n for n, c in enumerate(needed)}
    points = np.flatnonzero(live)
    order = np.argsort(owner, kind="stable")
    bounds = np.searchsorted(owner[order], np.arange(len(cells) + 1))
    for c, (ci, cj) in enumerate(cells):
        members = points[order[bounds[c]:bounds[c + 1]]]
        rows = [index[(ci + di, cj + dj)] for di, dj in around]
        visit = _visited(qx[members] - ci, qy[members] - cj, around, h, members, grid.reach)
        out[members] = _sum_filtered(params, qx[members], qy[members], needed[rows], impulses,
                                     rows, visit, h, members, grid.reach, imag)
    return out.reshape(shape)


def _visited(fx, fy, around, h, members, reach) -> np.ndarray:
    """(points, cells) mask of the cells a point visits: within its ``cells`` each side and
    nearer than its ``reach`` (gaborCellDistance2, radius units)."""
    ox, oy = around[None, :, 0], around[None, :, 1]
    gx = np.maximum(np.maximum(ox - fx[:, None], fx[:, None] - ox - 1.0), 0.0) * reach[0]
    gy = np.maximum(np.maximum(oy - fy[:, None], fy[:, None] - oy - 1.0), 0.0) * reach[1]
    limit = h.cells[members][:, None]
    inside = (np.abs(ox) <= limit) & (np.abs(oy) <= limit)
    return inside & (gx * gx + gy * gy < h.reach[members][:, None] ** 2)


def _sum_filtered(params, qx, qy, cells, impulses, rows, visit, h, members, reach, imag=False):
    """Σ w · g_f(d r) over the impulses of the visited `cells` at points (qx, qy)."""
    n = impulses["valid"].shape[1]
    ix = (cells[:, 0:1] + impulses["x"][rows]).ravel()
    iy = (cells[:, 1:2] + impulses["y"][rows]).ravel()
    keep = impulses["valid"][rows].ravel()
    visit = np.repeat(visit, n, axis=1)[:, keep]  # cells → their impulses
    ix, iy = ix[keep], iy[keep]
    w, omega = impulses["w"][rows].ravel()[keep], impulses["omega"][rows].ravel()[keep]
    F = impulses["F"][rows].ravel()[keep]
    dx = (qx[:, None] - ix[None]) * reach[0]  # radius units
    dy = (qy[:, None] - iy[None]) * reach[1]
    binv, M = h.binv[members], h.M[members]
    b00, b01, b11 = binv[:, 0, 0, None], binv[:, 0, 1, None], binv[:, 1, 1, None]
    d2 = b00 * dx * dx + 2.0 * b01 * dx * dy + b11 * dy * dy
    point, impulse = np.nonzero(visit & (d2 < 1.0))  # truncated where dᵀB⁻¹d = 1
    ux, uy = np.cos(omega[impulse]), np.sin(omega[impulse])
    Fi = F[impulse]
    weight = h.scale[members][point] * filtering.filtered_weight(Fi, ux, uy, M[point])
    r = params.radius
    x, y = dx[point, impulse] * r, dy[point, impulse] * r
    fx = Fi * (binv[point, 0, 0] * ux + binv[point, 0, 1] * uy)  # B⁻¹ f, cycles/px
    fy = Fi * (binv[point, 1, 0] * ux + binv[point, 1, 1] * uy)
    g = params.K * np.exp(-np.pi * params.a**2 * r * r * d2[point, impulse]) \
        * carrier(2.0 * np.pi * (fx * x + fy * y), imag)
    return summed(point, w[impulse] * weight * windowed(params, g, d2[point, impulse]), len(qx))


def kernel_spectrum(params: GaborParams, fx: np.ndarray, fy: np.ndarray, omega,
                    frequency=None) -> np.ndarray:
    """Kernel spectrum, report eq. 2: G(f) = K/(2a²) [exp(−π|f − F|²/a²) + exp(−π|f + F|²/a²)];
    the smooth window's: K/(2a²) [T(|f − F|/a) + T(|f + F|/a)], T from its table
    (viewer.core.l09.window, gaborKernelSpectrum).

    fx, fy in cycles/px (broadcastable); F = F0 (cos ω, sin ω), `frequency` replacing F0.
    Returns float64 (G is real).
    """
    F0 = params.F0 if frequency is None else frequency
    Fx, Fy = F0 * np.cos(omega), F0 * np.sin(omega)
    if params.smooth:
        return kernel_spectrum_radial(params, (fx - Fx) ** 2 + (fy - Fy) ** 2,
                                      (fx + Fx) ** 2 + (fy + Fy) ** 2)
    s = np.pi / params.a**2
    minus = np.exp(-s * ((fx - Fx) ** 2 + (fy - Fy) ** 2))
    plus = np.exp(-s * ((fx + Fx) ** 2 + (fy + Fy) ** 2))
    return params.K / (2.0 * params.a**2) * (minus + plus)


def kernel_spectrum_radial(params: GaborParams, minus2, plus2) -> np.ndarray:
    """The smooth window's G from |f − F|² and |f + F|²: K/(2a²) [T(|f − F|/a) + T(|f + F|/a)]
    (gaborKernelSpectrum's GABOR_WINDOWED_SPECTRA branch)."""
    b = 1.0 / params.a**2
    return params.K * 0.5 * b * (envelope_spectrum(minus2 * b) + envelope_spectrum(plus2 * b))


def noise_spectrum(params: GaborParams, fx: np.ndarray, fy: np.ndarray, cell=(0, 0),
                   window: int = 1, grid: CellGrid | None = None) -> np.ndarray:
    """Noise power spectrum by spectral Gabor sums (docs/spec.md §3), float64, shape of fx·fy.

    P(f) = (1/A) Σᵢ wᵢ² |G(f; ωᵢ)|² over every impulse of the (2M+1)² cells around `cell`
    (M = `window`), A = (2M+1)² · cell area. Its expectation is λ E[w²] E |G(f; ω, F)|², px².
    """
    grid = grid or params.grid
    span = np.arange(-window, window + 1)
    dj, di = np.meshgrid(span, span, indexing="ij")
    impulses = cell_impulses(params, di.ravel() + cell[0], dj.ravel() + cell[1], grid)
    valid = impulses["valid"]
    w, omega, F = impulses["w"][valid], impulses["omega"][valid], impulses["F"][valid]
    fx, fy = np.broadcast_arrays(fx, fy)
    total = np.zeros(fx.shape)
    shared = params.mode == "anisotropic"
    carriers = [(params.angles[0], params.F0)] if shared else zip(omega, F)
    weights = [np.sum(w * w)] if shared else w * w
    for weight, (om, f0) in zip(weights, carriers):  # anisotropic: one shared |G|²
        total += weight * kernel_spectrum(params, fx, fy, om, f0) ** 2
    side = (2 * window + 1) * np.array(grid.size)
    return total / (side[0] * side[1])


def render(scene: Scene, rows: tuple[int, int] | None = None,
           cols: tuple[int, int] | None = None) -> np.ndarray:
    """The scene's raw values, float32, H×W, row 0 = top; `rows` = (top, count) for a band,
    `cols` = (left, count) for a tile of it.

    N for ``noise``, g for ``kernel``, G(f) for ``kernel-spectrum``, P(f) for
    ``noise-spectrum`` (the composite views are built in viewer.api).
    """
    band, span = pixel_slice(rows), pixel_slice(cols)
    if scene.view in ("kernel-spectrum", "noise-spectrum"):
        fx, fy = scene.frequencies()
        fx, fy = np.meshgrid(fx[span], fy[band])
        F0, omega0 = scene.params.carrier
        if scene.view == "kernel-spectrum":  # the filtered kernel's: G H, H = |H|^(1/2)
            spectrum = kernel_spectrum(scene.params, fx, fy, omega0, F0)
            power = 0.5
        else:
            spectrum = noise_spectrum(scene.params, fx, fy, scene.anchor().cell,
                                      scene.spectrum_window, scene.grid())
            power = 1.0
        if scene.filter:
            spectrum = spectrum * filtering.transfer(fx, fy, scene.footprint) ** power
        return spectrum.astype(np.float32)
    px, py = scene.pixel_offsets()
    px, py = px[span], py[band]
    if scene.view == "kernel":
        x, y = np.meshgrid(px / scene.zoom, py / scene.zoom)
        F0, omega0 = scene.params.carrier
        g = kernel(scene.params, x, y, omega0, F0)
        return windowed(scene.params, g, (x * x + y * y) / scene.params.radius**2) \
            .astype(np.float32)
    if scene.view == "plane":
        return _plane(scene, *np.meshgrid(px, py))
    if scene.view != "noise":
        raise NotImplementedError(f"view {scene.view!r} is not yet supported")
    anchor = scene.anchor()
    step_x, step_y = anchor.steps
    qx, qy = np.meshgrid(anchor.frac[0] + px * step_x, anchor.frac[1] + py * step_y)
    imag = is_complex(scene)
    if scene.filter:
        values = noise_filtered(scene.params, qx, qy, scene.footprint, anchor.cell,
                                scene.grid(), imag)
    else:
        values = noise(scene.params, qx, qy, anchor.cell, scene.grid(), imag)
    return parts(values)


def pixel_slice(part: tuple[int, int] | None) -> slice:
    """The slice of rows or columns (first, count); all of them for None."""
    return slice(None) if part is None else slice(part[0], part[0] + part[1])


def parts(values: np.ndarray) -> np.ndarray:
    """Raw values as float32: real as they are (H×W), complex as (Re, Im) (H×W×2, the GL
    renderer's two channels)."""
    if not np.iscomplexobj(values):
        return values.astype(np.float32)
    return np.stack([values.real, values.imag], axis=-1).astype(np.float32)


def _plane(scene: Scene, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The plane view (viewer.core.surface.plane) at output px offsets (u, v): the noise where the
    pixel sees the ground, filtered with its own footprint s² J Jᵀ where the scene filters;
    the mean 0 in the sky."""
    hit, ox, oy, J = plane.ground(scene, u, v)
    anchor, r = scene.anchor(), scene.params.radius
    qx, qy = anchor.frac[0] + ox / r, anchor.frac[1] + oy / r
    imag = is_complex(scene)
    if scene.filter:
        S = filtering.footprint(J, scene.filter_width)
        values = noise_filtered(scene.params, qx[hit], qy[hit], S[hit], anchor.cell, imag=imag)
    else:
        values = noise(scene.params, qx[hit], qy[hit], anchor.cell, imag=imag)
    out = np.zeros(u.shape, dtype=values.dtype)
    out[hit] = values
    return parts(out)
