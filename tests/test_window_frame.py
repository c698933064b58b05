"""The window's controls of the frame flags by real X input (xdotool) under Xvfb: the
spectral sums' reach (--spectrum-window), the periodogram's taper (--taper) and the panel
size (--size) change what they should and reach the Export."""

from __future__ import annotations

import shutil

import pytest

from test_window import Window, display  # noqa: F401  (the Xvfb fixture)

pytestmark = pytest.mark.skipif(shutil.which("Xvfb") is None or shutil.which("xdotool") is None,
                                reason="Xvfb or xdotool missing (.ci/run installs them)")


def pick(window: Window, rect, index: int):
    """Open the combo at `rect` and click its entry `index` (the list opens below it: about
    one combo height per entry, after 5 px of the popup's padding)."""
    window.click(rect)
    y = rect[3] + 5 + (index + 0.5) * (rect[3] - rect[1])
    window.click([rect[0], y, rect[2], y], 0.3)


@pytest.mark.slow
def test_spectrum_window_taper_and_size_by_hand(display, tmp_path):
    window = Window(display, tmp_path, "--size", 96, "--impulses", 4, "--frames", 100000)
    try:
        layout = window.wait_for("ready")["layout"]
        first = window.wait_for("complete")
        assert {"spectrum_window", "taper", "size"} <= set(layout)
        window.drag(layout["spectrum_window"], 0.05, 0.3)  # M from 1 to about 5
        widened = window.wait_for("complete", lambda e: e["scene"]["spectrum_window"] > 2)
        widened = window.settle("complete") or widened  # the image of the drag's end
        assert widened["panels"]["noise"]["crc32"] == first["panels"]["noise"]["crc32"]
        assert widened["panels"]["noise-spectrum"]["crc32"] != \
            first["panels"]["noise-spectrum"]["crc32"]
        pick(window, layout["taper"], 1)  # none, hann: no panel shows the periodogram, so
        pick(window, layout["size"], 0)  # the next complete (128×128, 256×256, …, 96×96)
        resized = window.wait_for("complete", lambda e: e["scene"]["width"] == 128)
        _, record = window.export_and_stop(layout)
    finally:
        window.kill()
    assert resized["scene"]["spectrum_window"] == widened["scene"]["spectrum_window"]
    assert resized["scene"]["height"] == 128 and resized["scene"]["taper"] == "hann"
    assert resized["panels"]["noise"]["crc32"] != first["panels"]["noise"]["crc32"]
    assert record["scene"] == {**resized["scene"], "view": "panels"}
