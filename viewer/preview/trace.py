"""The preview window's trace: JSON lines of events (ready, reload, complete, export, exit)
appended to a file, for tests and automation, and the "complete" event's payload. Imports
only viewer.core and numpy — never imgui or moderngl: it reads finished images."""

from __future__ import annotations

import json
import time
import zlib
from pathlib import Path

import numpy as np

from ..core.model.scene import Scene


class Trace:
    """JSON lines of events, appended to a file (nothing without one)."""

    def __init__(self, path: Path | None):
        self.file = open(path, "a", buffering=1) if path else None

    def __call__(self, event: str, **fields):
        if self.file:
            self.file.write(json.dumps({"event": event, "time": time.time(), **fields}) + "\n")

    def close(self):
        if self.file:
            self.file.close()


def complete_fields(frame: int, scene: Scene, live_panels: dict, stats) -> dict:
    """The "complete" event's fields: the frame, the scene, each finished panel's mean,
    standard deviation and CRC-32 of its image, σ from the closed form and the measured std
    (`stats` is the readouts' (std, size, histogram), or None before the first)."""
    panels = {}
    for name, panel in live_panels.items():
        if panel.complete:
            image = panel.image
            panels[name] = {"mean": float(image.mean()), "std": float(image.std()),
                            "crc32": zlib.crc32(np.ascontiguousarray(image).tobytes())}
    return {"frame": frame, "scene": scene.to_dict(), "panels": panels,
            "sigma": scene.sigma, "std": stats[0] if stats else None}
