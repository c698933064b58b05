"""The views built from a backend's draws, the same way on every backend: ``periodogram``
from the noise rendered at zoom 2·fmax (so its FFT bins are the spectrum grid of
docs/spec.md §1), ``panels`` from the four views of the report's figure, a layered scene from
its layers (viewer.core.image.layers), the complex sum's signals (§10), and the blender
generator from its bands (§11). Only the single-noise views reach a backend's ``draw`` and
``draw_bands``; the periodogram's FFT (viewer.core.l09.spectrum) loads with the first
periodogram (§14).
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from ..core.image import layers, signals
from ..core.model.scene import Scene
from ..core.model.views import PANEL_LAYOUT

STREAMED_VIEWS = ("noise", "kernel", "kernel-spectrum", "noise-spectrum", "plane")


def whole(backend, scene: Scene, tile: int | None = None, progress=None) -> np.ndarray:
    """Raw values of `scene` by `backend`: float32 (H, W) — (2H, 2W) for ``panels``."""
    if scene.model.node:
        return np.vstack([rows for _, rows in backend.blender_bands(scene, progress)])
    if scene.view == "periodogram":
        return periodogram(backend, scene, tile, progress)
    if scene.view == "panels":
        return panels(backend, scene, tile, progress)
    if scene.coloured:  # a colour design: its channels' noises, H×W×3 (§7)
        return np.stack([whole(backend, part, tile, report) for part, report
                         in zip(scene.channels, _thirds(progress))], axis=-1)
    if scene.layers:
        raw = layers.combine(scene, functools.partial(backend.draw, tile=tile), progress)
    else:
        raw = backend.draw(scene, progress, tile=tile)
    return signals.apply(raw, scene)  # the complex sum's signal (docs/spec.md §10)


def periodogram(backend, scene: Scene, tile: int | None = None, progress=None) -> np.ndarray:
    """|DFT(N − mean)|²/(W·H) of the noise rendered at zoom 2·fmax."""
    from ..core.l09.spectrum import periodogram as of_noise

    spatial = dataclasses.replace(scene, view="noise", zoom=2.0 * scene.fmax, colour=None)
    return of_noise(backend.render_scene(spatial, tile, progress), scene.taper).astype(np.float32)


def panels(backend, scene: Scene, tile: int | None = None, progress=None) -> np.ndarray:
    """The report's figure: the views of PANEL_LAYOUT, each W×H, in a 2×2 grid; `progress`
    hears each panel's fraction as a quarter of the whole."""
    if scene.coloured:  # a colour design: each channel's panels, 2H×2W×3 (§7)
        return np.stack([panels(backend, part, tile, report) for part, report
                         in zip(scene.channels, _thirds(progress))], axis=-1)
    views = [view for row in PANEL_LAYOUT for view in row]

    def draw(index, view):
        report = (lambda done: progress((index + done) / len(views))) if progress else None
        return backend.render_scene(dataclasses.replace(scene, view=view), tile, report)

    drawn = [draw(index, view) for index, view in enumerate(views)]
    width = len(PANEL_LAYOUT[0])
    return np.vstack([np.hstack(drawn[top:top + width]) for top in range(0, len(drawn), width)])


def bands(backend, scene: Scene, tile: int | None = None, progress=None, rows=None,
          cols=None):
    """``(top, rows)`` bands of the raw values of a view of STREAMED_VIEWS, by `backend`;
    `rows` and `cols` = (first, stop) limit them to those image rows and columns."""
    if scene.view not in STREAMED_VIEWS:
        raise ValueError(f"view {scene.view!r} needs the whole image; use render_scene")
    if scene.model.node:
        return backend.blender_bands(scene, progress, rows=rows, cols=cols)
    if scene.coloured:
        streams = [bands(backend, part, tile, report, rows, cols)
                   for part, report in zip(scene.channels, _thirds(progress))]
        return ((step[0][0], np.stack([band for _, band in step], axis=-1))
                for step in zip(*streams))
    if scene.layers:
        drawn = layers.combine_bands(scene, functools.partial(backend.draw_bands, tile=tile,
                                                              rows=rows, cols=cols),
                                     progress)
    else:
        drawn = backend.draw_bands(scene, progress, tile=tile, rows=rows, cols=cols)
    left = cols[0] if cols else 0
    return ((top, signals.apply(band, scene, top, left)) for top, band in drawn)


def _thirds(progress):
    """Three progress callbacks, one per channel, that report a third of the whole each."""
    if progress is None:
        return [None] * 3
    return [lambda done, k=k: progress((k + done) / 3.0) for k in range(3)]
