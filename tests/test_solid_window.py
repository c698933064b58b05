"""The preview window at dim 3 (docs/spec.md §12, §8) under Xvfb: the noise panel is
`gabor render --dim 3`'s slice pixel for pixel, and real input on the z slider and the
solid box reaches the scene."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from test_window import Window, display, panel_and_render  # noqa: F401 (the display fixture)

FLAGS = ["--dim", "3", "--z", "37.5", "--direction", "1,-0.5,0.8", "--size", 96,
         "--impulses", 16, "--center", "1e7,-3e7", "--filter"]  # the window's default filter


def test_noise_panel_draws_the_slice_gabor_render_draws(display, tmp_path):
    panel, rendered, events = panel_and_render(display, tmp_path, FLAGS)
    assert [e for e in events if e["event"] == "complete"][-1]["scene"]["dim"] == 3
    assert np.array_equal(panel[..., :1] if panel.ndim == 3 else panel,
                          rendered[..., :1] if rendered.ndim == 3 else rendered)
    assert panel.std() > 10  # noise, not a flat grey


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("xdotool") is None, reason="xdotool missing")
def test_z_slider_and_solid_box_drive_the_scene(display, tmp_path):
    """Dragging the z slider moves the slice (the noise panel changes); unticking the solid
    box returns to 2-D noise."""
    window = Window(display, tmp_path, "--dim", "3", "--size", 96, "--impulses", 8,
                    "--frames", 100000)
    try:
        layout = window.wait_for("ready")["layout"]
        assert {"dim", "z", "z-typed", "azimuth", "elevation"} <= set(layout)
        first = window.wait_for("complete")
        assert first["scene"]["dim"] == 3 and first["scene"]["z"] == 0.0
        window.drag(layout["z"], 0.5, 0.6)
        moved = window.wait_for("complete", lambda e: e["scene"].get("z", 0.0) > 10.0)
        assert moved["panels"]["noise"]["crc32"] != first["panels"]["noise"]["crc32"]
        window.click(layout["dim"], 0.05)  # the box, at the row's left
        flat = window.wait_for("complete", lambda e: "dim" not in e["scene"])
        assert flat["panels"]["noise"]["crc32"] != moved["panels"]["noise"]["crc32"]
        assert window.stop() == 0
    finally:
        window.kill()
