"""Layered noise (the 2009 paper's §3.3): the image is the weighted sum of independent noises.

A view of a layered scene is computed layer by layer and summed on the host, which is exact
and lets each layer run its own compiled program. Linear views (the noise, the kernel and the
kernel spectrum) add weight · value; the power spectrum of the spectral sums adds
weight² · value, the power spectrum of a weighted sum of independent noises. The periodogram
and the panels are built from these views, so they follow.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..model.scene import Scene

POWER_VIEWS = ("noise-spectrum",)


def components(scene: Scene) -> list[tuple[float, Scene]]:
    """(factor, single-noise scene) per layer: weight, or weight² for power views (a colour
    design's noise view: every channel's layers; its other views show channel 0)."""
    power = scene.view in POWER_VIEWS
    parts = scene.channels if scene.coloured else [scene]
    return [(w * w if power else w, dataclasses.replace(part, params=p, layers=(), colour=None))
            for part in parts for w, p in part.noises]


class _Progress:
    """One overall progress callback fed by the layers' own: the mean of their fractions."""

    def __init__(self, progress, count: int):
        self.progress, self.done = progress, [0.0] * count

    def part(self, index: int):
        if self.progress is None:
            return None

        def report(fraction: float):
            self.done[index] = fraction
            self.progress(sum(self.done) / len(self.done))
        return report


def combine(scene: Scene, render, progress=None) -> np.ndarray:
    """Σ factor · render(layer scene, progress) over the layers, float32."""
    parts = components(scene)
    tracker = _Progress(progress, len(parts))
    total = None
    for index, (factor, part) in enumerate(parts):
        values = factor * render(part, tracker.part(index)).astype(np.float64)
        total = values if total is None else total + values
    return total.astype(np.float32)


def combine_bands(scene: Scene, bands, progress=None):
    """Bands ``(top, rows)`` of the layers' sum; `bands(layer scene, progress)` yields each
    layer's bands, all with the same tops. Every layer's stream is opened here, at once (a GL
    context is made before anything is written), and read in step."""
    parts = components(scene)
    tracker = _Progress(progress, len(parts))
    streams = [(factor, bands(part, tracker.part(index)))
               for index, (factor, part) in enumerate(parts)]
    return _summed(streams)


def _summed(streams):
    for step in zip(*(stream for _, stream in streams)):
        top = step[0][0]
        rows = sum(factor * band.astype(np.float64)
                   for (factor, _), (_, band) in zip(streams, step))
        yield top, rows.astype(np.float32)
