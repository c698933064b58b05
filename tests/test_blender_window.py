"""The preview window with --generator blender (docs/spec.md §11): the noise panel draws
what `gabor render` draws, and its Scale slider, moved by real X input, reaches the node."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from test_window import Window, display, panel_and_render  # noqa: F401 (display: the fixture)

pytestmark = pytest.mark.skipif(shutil.which("Xvfb") is None,
                                reason="Xvfb missing (apt-get install xvfb; .ci/run does)")
FLAGS = ["--generator", "blender", "--blender-anisotropy", 0.3, "--signal", "phase",
         "--size", 96]


def test_noise_panel_is_the_render(display, tmp_path):  # noqa: F811
    panel, rendered, _ = panel_and_render(display, tmp_path, FLAGS)
    assert panel.shape[:2] == rendered.shape[:2] == (96, 96)
    assert np.array_equal(panel[..., 0], rendered[..., 0]) and rendered.std() > 20


@pytest.mark.skipif(shutil.which("xdotool") is None, reason="xdotool missing")
def test_scale_slider_drives_the_node(display, tmp_path):  # noqa: F811
    window = Window(display, tmp_path, *FLAGS, "--frames", 100000)
    try:
        layout = window.wait_for("ready")["layout"]
        assert {"generator", "blender-scale", "blender-output"} <= set(layout)
        assert "generate" not in layout and "filter" not in layout  # the l09 controls are gone
        first = window.wait_for("complete")
        assert first["scene"]["generator"] == "blender"
        window.drag(layout["blender-scale"], 0.3, 0.8)
        moved = window.wait_for("complete", lambda e: e["scene"]["blender"]["scale"] > 10)
        assert moved["panels"]["noise"]["crc32"] != first["panels"]["noise"]["crc32"]
        assert moved["panels"]["kernel"]["crc32"] != first["panels"]["kernel"]["crc32"]
        assert window.stop() == 0
    finally:
        window.kill()


@pytest.mark.skipif(shutil.which("xdotool") is None, reason="xdotool missing")
def test_export_offers_what_the_node_draws_and_keeps_the_window(display, tmp_path):  # noqa: F811
    """The export view defaulted to panels, which a blender scene refuses: Export closed the
    window (exit 2). It offers the views the scene draws, and writes the noise."""
    window = Window(display, tmp_path, *FLAGS, "--frames", 100000)
    try:
        layout = window.wait_for("ready")["layout"]
        window.wait_for("complete")
        window.click(layout["export"])
        exported = window.wait_for("export")
        assert exported["view"] == "noise" and window.process.poll() is None
        assert window.stop() == 0
    finally:
        window.kill()
