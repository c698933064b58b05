"""The duration a big texture's render announces (docs/spec.md §5, Duration): in process, the
calibration draw scaled by every pixel it will render (a MIP pyramid's levels, a UDIM set's
tiles); on a Dask cluster, from its first tiles, since the command's process may have no GL
and does not know the workers' speed: the rate at which tiles finish once the first has
(the workers' start-up left out) says how long the rest take."""

from __future__ import annotations

import sys
import time

MEASURE_SECONDS = 1.0  # tiles finishing over this long after the first say the cluster's rate


def pixel_factor(scene, mipmap: bool, udim) -> float:
    """Pixels rendered over the scene's pixels: the MIP levels' sum (about 4/3), times a UDIM
    set's tiles."""
    factor = 1.0
    if mipmap:
        from ..pipeline import bigtex

        levels = bigtex.mip_levels(scene)
        factor = sum(level.width * level.height for level in levels) / (scene.width * scene.height)
    if udim:
        factor *= udim[0] * udim[1]
    return factor


class FirstTiles:
    """A cluster render's progress: passed on to `bar` (the command's bar, or None), and once
    tiles have finished for MEASURE_SECONDS after the first, the render's duration —
    the time so far plus the tiles left at the rate since the first — to `announce` when it
    is over `threshold` seconds."""

    def __init__(self, bar, announce, threshold: float, clock=time.perf_counter):
        self.bar, self.announce, self.threshold, self.clock = bar, announce, threshold, clock
        self.start, self.first, self.said = clock(), None, False

    def tiles(self, done: int, total: int):
        if self.bar is not None:
            self.bar.tiles(done, total)
        if self.said or done < 1:
            return
        now = self.clock()
        if self.first is None:
            self.first = (now, done)
            return
        since, first = now - self.first[0], self.first[1]
        if since < MEASURE_SECONDS or done <= first:
            return
        self.said = True
        seconds = now - self.start + (total - done) * since / (done - first)
        if seconds > self.threshold:
            if self.bar is not None and self.bar.drawn is not None:
                self.bar.stream.write("\n")  # the bar goes on below the line
                self.bar.stream.flush()
            self.announce(seconds, f"timed from its first {done} of {total} tiles")

    def __call__(self, fraction: float):
        if self.bar is not None:
            self.bar(fraction)


def say_duration(seconds: float, how: str):
    """``gabor: this render should take about N s (…)`` on stdout."""
    minutes = f"{seconds / 60:.1f} min, " if seconds >= 60 else ""
    print(f"gabor: this render should take about {seconds:.0f} s ({minutes}{how})", flush=True,
          file=sys.stdout)
