"""Captions on a fit's panels (docs/spec.md §7): text drawn by OpenImageIO's render_text in
its own font, white on a dark band, so the panels say which is which."""

from __future__ import annotations

import numpy as np

from ..core.fit.exemplar import comparison_panels
from .images import openimageio

CAPTIONS = ("exemplar", "synthesis", "exemplar spectrum", "synthesis spectrum")


def caption(picture: np.ndarray, x: int, y: int, text: str) -> None:
    """Draw `text` in place at (x, y) (top-left) on an H×W×3 float picture, on a dark band."""
    size = max(9, min(16, picture.shape[0] // 20))
    band = picture[y: y + size + 4, x: x + int(0.62 * size * len(text)) + 6]
    band *= 0.35
    oiio = openimageio()
    buf = oiio.ImageBuf(oiio.ImageSpec(band.shape[1], band.shape[0], 3, oiio.FLOAT))
    buf.set_pixels(oiio.ROI(), np.ascontiguousarray(band, np.float32))
    if oiio.ImageBufAlgo.render_text(buf, 3, size, text, size, "", (1.0, 1.0, 1.0)):
        band[...] = buf.get_pixels(oiio.FLOAT)[:, :, :3]


def labelled_panels(exemplar: np.ndarray, synthesis: np.ndarray, colormap) -> np.ndarray:
    """comparison_panels with each panel's caption (float RGB, (2H, 2W, 3))."""
    picture = np.array(comparison_panels(exemplar, synthesis, colormap), np.float32)
    h, w = picture.shape[0] // 2, picture.shape[1] // 2
    for (row, col), text in zip(((0, 0), (0, 1), (1, 0), (1, 1)), CAPTIONS):
        caption(picture, col * w + 2, row * h + 2, text)
    return picture
