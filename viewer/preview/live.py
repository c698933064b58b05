"""Live images for the preview window: they follow the controls at reduced resolution while
the user interacts, and refine to full resolution, a few rows per frame, once they stop.

Every frame the window calls ``Live.step(scene, interacting, focus)``. Panels whose image
depends on something that changed are drawn whole at the coarsest resolution divisor k that
fits PREVIEW_BUDGET (W/k × H/k pixels covering the same frame); panels whose key did not
change keep their image. While a control is held, the `focus` panel (the one under the
pointer, else the noise's place) gets FOCUS_SHARE of the budget and the other changed
panels share the rest; one that cannot fit it even at MAX_FACTOR keeps its previous image
until the control is let go (docs/spec.md §14). Spectral panels are only drawn at full
resolution, whole or by refinement (faithful_factors): a coarse grid would miss a one-bin peak.
Otherwise — unless a control is still held and moved within SETTLE seconds — the next rows
of the full-resolution images are drawn within REFINE_BUDGET, over the preview scaled up.
A finishing source (the mesh: its edge pass) draws its previews without its final pass and
is refined even where its preview was at full resolution, so the pass waits for a still view.
A cost model (kernel evaluations per pixel, as the renderer counts them, times each panel's
measured seconds per evaluation) sizes both. No UI and no GL context here: panels draw
through their sources (viewer.preview.sources: what each panel draws and what its image
depends on).
"""

from __future__ import annotations

import dataclasses
import math
import statistics
import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ..core.model.scene import SPECTRAL_VIEWS, Scene

PREVIEW_BUDGET = 0.022  # seconds of drawing per frame while the scene changes
REFINE_BUDGET = 0.022  # seconds of drawing per frame while refining
TARGET_FRAME = 0.045  # while the scene changes the window aims at 22 frames per second
REFINE_TARGET = 0.100  # while nothing arrives it refines in frames of ~100 ms (10 fps),
REFINE_SHARE = 2.0  # giving refinement at least twice the rest of a frame: 2/3 of it, loaded
BUDGET_RANGE = (0.006, 0.035)  # drawing budgets frame_budget may give
REFINE_RANGE = (0.006, 0.250)  # refinement's budgets: a frame is never held past ~1/4 s more
SETTLE = 0.15  # seconds a held control must rest before refinement starts
MAX_FACTOR = 16  # previews are at least 1/16 of the full resolution
FOCUS_SHARE = 0.75  # of the preview budget for the focus panel while a control is held
DEFAULT_RATE = 2.5e-9  # seconds per kernel evaluation before the first measurement
DRAW_OVERHEAD = 3e-4  # seconds per draw besides the evaluations (set-up, read-back)
MEASURABLE = 1e-3  # draws at least this long update the cost model
RATE_HISTORY = 5  # the cost model uses the median of this many measurements


def frame_budget(overheads, target: float = TARGET_FRAME, share: float = 0.0,
                 span: tuple[float, float] = BUDGET_RANGE) -> float:
    """Seconds of drawing for the next frame so that a frame takes about `target` in all.

    `overheads` are recent frames' seconds outside drawing (UI, present, other processes);
    their median is taken off the target, but the drawing gets at least `share` of the
    overhead (on a loaded machine refinement would otherwise crawl), within `span`.
    """
    overhead = statistics.median(overheads) if overheads else target - PREVIEW_BUDGET
    return min(span[1], max(span[0], target - overhead, share * overhead))


def refine_budget(overheads) -> float:
    """Refinement's drawing budget while no input arrives: frames of REFINE_TARGET, and at
    least REFINE_SHARE × the rest of the frame however loaded the machine (within
    REFINE_RANGE): refinement gets most of every frame."""
    return frame_budget(overheads, REFINE_TARGET, REFINE_SHARE, REFINE_RANGE)


def preview_scene(scene: Scene, factor: int) -> Scene:
    """The frame of `scene` at 1/`factor` of its resolution: same centre, extent and fmax."""
    if factor == 1:
        return scene
    return dataclasses.replace(scene, width=math.ceil(scene.width / factor),
                               height=math.ceil(scene.height / factor),
                               zoom=scene.zoom / factor, period=pinned_period(scene))


def preview_factors(costs: list[float], budget: float,
                    overhead: float = DRAW_OVERHEAD) -> list[int]:
    """The resolution divisor of each panel so that their previews cost about `budget`.

    `costs` are the seconds of evaluation of each full-resolution image; every draw also
    costs `overhead`. Panels whose whole image costs at most budget/(2n) are drawn whole;
    the others share the smallest k with Σ (overhead + cost/k²) within the budget left,
    capped at MAX_FACTOR.
    """
    cheap = [overhead + cost <= budget / (2 * len(costs)) for cost in costs]
    heavy = sum(cost for cost, c in zip(costs, cheap) if not c)
    left = budget - sum(overhead + cost for cost, c in zip(costs, cheap) if c) \
        - overhead * cheap.count(False)
    if not heavy:
        return [1] * len(costs)
    k = MAX_FACTOR if left <= 0 else min(MAX_FACTOR, max(1, math.ceil(math.sqrt(heavy / left))))
    return [1 if c else k for c in cheap]


def focused_factors(costs: list[float], budget: float, focus: int | None,
                    overhead: float = DRAW_OVERHEAD) -> list[int | None]:
    """preview_factors with the focus panel (index `focus`; None: no focus) given
    FOCUS_SHARE of `budget` and the others the rest. A panel other than the focus whose
    share cannot hold it at MAX_FACTOR gets None: it keeps its previous image this frame."""
    if focus is None or len(costs) == 1:
        return preview_factors(costs, budget, overhead)
    factors: list[int | None] = preview_factors([costs[focus]], FOCUS_SHARE * budget, overhead)
    others = [cost for i, cost in enumerate(costs) if i != focus]
    rest = (1 - FOCUS_SHARE) * budget
    shared = preview_factors(others, rest, overhead)
    fits = [overhead + cost / k ** 2 <= rest for cost, k in zip(others, shared)]
    if not all(fits):  # the heaviest wait; the ones that fit alone share the rest
        kept = [cost for cost, ok in zip(others, fits) if ok]
        again = iter(preview_factors(kept, rest, overhead) if kept else [])
        shared = [next(again) if ok else None for ok in fits]
    shared.insert(focus, factors[0])
    return shared


def faithful_factors(costs: list[float], spectral: list[bool], budget: float,
                     focus: int | None = None, held: bool = False, drawn: list[bool] | None = None,
                     overhead: float = DRAW_OVERHEAD) -> list[int | None]:
    """focused_factors for panels of which the `spectral` ones are never drawn coarse.

    A spectrum's peaks can be a bin wide, so a coarser grid misses them. A spectral panel
    that fits its share of the budget (FOCUS_SHARE for the focus, else an equal share) is
    drawn whole at full resolution (1); one that does not keeps its previous image (None)
    while a control is `held` and it has one (`drawn`), else it is drawn at full resolution
    by refinement, row block by row block over its previous image (0). The other panels
    share what the whole spectra leave, as focused_factors gives it.
    """
    drawn = drawn if drawn is not None else [True] * len(costs)
    share = [FOCUS_SHARE * budget if i == focus else budget / len(costs)
             for i in range(len(costs))]
    fits = [overhead + cost <= part for cost, part in zip(costs, share)]
    spent = sum(overhead + cost for cost, s, f in zip(costs, spectral, fits) if s and f)
    rest = focused_factors([0.0 if s else cost for cost, s in zip(costs, spectral)],
                           max(0.0, budget - spent), focus, overhead)
    return [(1 if f else None if held and had else 0) if s else k
            for k, s, f, had in zip(rest, spectral, fits, drawn)]


def upscale(preview: np.ndarray, width: int, height: int, factor: int) -> np.ndarray:
    """A preview image scaled by `factor` (nearest pixel) and cropped to height × width."""
    def index(n: int, full: int) -> np.ndarray:
        return np.clip((np.arange(full) + (n * factor - full) // 2) // factor, 0, n - 1)
    return preview[index(preview.shape[0], height)][:, index(preview.shape[1], width)]


def pinned_period(scene: Scene):
    """The tileable period to keep while the frame changes (None when not tileable)."""
    return scene.tile_period if scene.tileable else None


@dataclass
class Panel:
    """The live image of one source.

    `scene` is the panel's full-resolution scene; `preview` the latest reduced image (of
    `preview_scene`); `image` the full-resolution image, final in rows ``0 … rows − 1`` and
    the preview scaled up below. `version` grows with every change of what `current` gives.
    """

    source: object
    key: tuple | None = None
    scene: Scene | None = None
    preview: np.ndarray | None = None
    preview_scene: Scene | None = None
    factor: int = 1
    image: np.ndarray | None = None
    rows: int = 0
    version: int = 0
    rates: deque = field(default_factory=lambda: deque([DEFAULT_RATE], maxlen=RATE_HISTORY))

    @property
    def complete(self) -> bool:
        return self.scene is not None and self.rows >= self.scene.height

    def current(self) -> tuple[np.ndarray, Scene] | None:
        """The best image so far and the scene it samples, or None before the first draw."""
        if self.image is not None:
            return self.image, self.scene
        if self.preview is not None:
            return self.preview, self.preview_scene
        return None

    def rate(self) -> float:
        return statistics.median(self.rates)


class Live:
    """The scheduler: which panels to draw each frame, at which resolution.

    Parameters
    ----------
    sources : list
        Panel sources (ViewSource, ShaderSource), in refinement order.
    preview_budget, refine_budget : float
        Seconds of drawing per frame while the scene changes / while refining.
    settle : float
        Seconds a held control must rest before refinement starts.
    clock : callable
        Seconds, monotonic (tests pass a fake one).
    """

    def __init__(self, sources, preview_budget: float = PREVIEW_BUDGET,
                 refine_budget: float = REFINE_BUDGET, settle: float = SETTLE,
                 clock=time.perf_counter):
        self.panels = {source.name: Panel(source) for source in sources}
        self.preview_budget, self.refine_budget, self.settle = preview_budget, refine_budget, settle
        self.clock = clock
        self.last_change = -math.inf
        self.factor = 1  # of the latest preview
        self.drawing = 0.0  # seconds spent drawing in the latest step
        self.action = "idle"  # what the latest step did (step's return value)

    def step(self, scene: Scene, interacting: bool = False, focus: str | None = None) -> str:
        """Draw this frame's share. Returns ``preview``, ``hold``, ``refine`` or ``idle``.

        `focus` names the panel the budget goes to first while `interacting`."""
        start = self.clock()
        stale = [p for p in self.panels.values()
                 if p.source.available() and p.source.key(scene) != p.key]
        if stale:
            self.last_change = start
            names = [p.source.name for p in stale]
            self._preview(stale, scene, names.index(focus) if interacting and focus in names
                          else None, interacting)
            action = "preview"
        elif interacting and start - self.last_change < self.settle:
            action = "hold"
        else:
            action = "refine" if self._refine(start) else "idle"
        self.drawing = self.clock() - start
        self.action = action
        return action

    def _cost(self, panel: Panel, scene: Scene, rows: int | None = None) -> float:
        """Predicted seconds of evaluation for `rows` rows (default all) of `scene` for
        `panel`; each draw costs DRAW_OVERHEAD on top."""
        pixels = scene.width * (scene.height if rows is None else rows)
        return pixels * panel.source.work(scene) * panel.rate()

    def _draw(self, panel: Panel, scene: Scene, first: int, stop: int,
              final: bool = True) -> np.ndarray:
        """Draw rows and learn the panel's seconds per unit of work from draws long enough
        to tell (shorter ones are mostly DRAW_OVERHEAD). A finishing source's previews
        (`final` false) leave out its final pass, and only they are measured."""
        finishing = getattr(panel.source, "finishing", False)
        start = self.clock()
        values = panel.source.draw(scene, first, stop, final=False) if finishing and not final \
            else panel.source.draw(scene, first, stop)
        seconds = self.clock() - start
        if seconds >= MEASURABLE and not (finishing and final):
            work = scene.width * (stop - first) * panel.source.work(scene)
            panel.rates.append((seconds - DRAW_OVERHEAD) / work)
        return values

    def _preview(self, stale: list[Panel], scene: Scene, focus: int | None = None,
                 held: bool = False):
        frames = [p.source.frame(scene) for p in stale]
        factors = faithful_factors([self._cost(p, f) for p, f in zip(stale, frames)],
                                   [f.view in SPECTRAL_VIEWS for f in frames],
                                   self.preview_budget, focus, held,
                                   [p.current() is not None for p in stale])
        drawn = [k for k in factors if k] or [1]
        self.factor = factors[focus] if focus is not None and factors[focus] else max(drawn)
        for panel, frame, factor in zip(stale, frames, factors):
            if factor is None:  # kept as it was: drawn once the control is let go
                continue
            if factor == 0:  # a spectrum refined at full resolution over its previous image
                same = panel.image is not None and panel.image.shape[:2] == frame.size[::-1]
                panel.key, panel.scene, panel.preview_scene, panel.factor = (
                    panel.source.key(scene), frame, frame, 1)
                panel.image = panel.image.copy() if same else None
                panel.preview, panel.rows = None, 0
                panel.version += 1
                continue
            small = preview_scene(frame, factor)
            panel.preview = self._draw(panel, small, 0, small.height, final=False)
            panel.key, panel.scene, panel.preview_scene, panel.factor = (
                panel.source.key(scene), frame, small, factor)
            panel.image, panel.rows = (None, 0) if factor != 1 else \
                (panel.preview.copy(), 0) if getattr(panel.source, "finishing", False) else \
                (panel.preview, frame.height)
            panel.version += 1

    def _refine(self, start: float) -> bool:
        """Draw full-resolution rows until the budget is spent; False if all are complete."""
        worked = False
        for panel in self.panels.values():
            while panel.scene is not None and not panel.complete:
                left = self.refine_budget - (self.clock() - start)
                if left <= 0:
                    return True
                self._refine_rows(panel, left)
                worked = True
        return worked

    def _refine_rows(self, panel: Panel, seconds: float):
        scene = panel.scene
        per_row = self._cost(panel, scene, 1)
        rows = max(1, min(scene.height - panel.rows,
                          math.floor((seconds - DRAW_OVERHEAD) / per_row)))
        block = self._draw(panel, scene, panel.rows, panel.rows + rows)
        if panel.image is None:  # over the preview scaled up, or blank (a spectrum's first)
            panel.image = upscale(panel.preview, scene.width, scene.height, panel.factor).copy() \
                if panel.preview is not None else \
                np.zeros((scene.height, scene.width, *block.shape[2:]), block.dtype)
        panel.image[panel.rows:panel.rows + rows] = block
        panel.rows += rows
        panel.version += 1

    def progress(self) -> float:
        """Fraction of the full-resolution pixels drawn, over all panels with an image."""
        panels = [p for p in self.panels.values() if p.scene is not None]
        total = sum(p.scene.width * p.scene.height for p in panels)
        done = sum(p.scene.width * min(p.rows, p.scene.height) for p in panels)
        return done / total if total else 1.0

    def complete(self) -> bool:
        return all(p.complete for p in self.panels.values() if p.source.available())
