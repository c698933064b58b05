"""The window's big-texture exports by real X input under Xvfb (docs/spec.md §6): a
MIP-mapped EXR and a UDIM set, rendered in a child process while the window keeps drawing,
byte-identical to ``gabor render --mipmap`` / ``--udim`` of the same scene; a refusal is a
message in the window."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from conftest import gabor_here
from test_window import Window, display  # noqa: F401  (the Xvfb fixture)

pytestmark = pytest.mark.skipif(shutil.which("Xvfb") is None or shutil.which("xdotool") is None,
                                reason="Xvfb or xdotool missing (.ci/run installs them)")


def type_into(window: Window, rect, text: str):
    window.click(rect)
    window.xdotool("key", "ctrl+a", "type", text)


@pytest.mark.slow
def test_window_exports_a_mipmap_and_a_udim_set_as_gabor_render_does(display, tmp_path):
    window = Window(display, tmp_path, "--size", 64, "--impulses", 8, "--view", "noise",
                    "--frames", 100000)
    try:
        layout = window.wait_for("ready")["layout"]
        assert {"export_path", "mipmap", "udim", "export"} <= set(layout)
        window.wait_for("complete")
        window.click(layout["mipmap"])  # ticked: a PNG cannot hold MIP levels
        window.click(layout["export"])
        refused = window.wait_for("export-refused")
        type_into(window, layout["export_path"], "tex.exr")
        window.click(layout["export"])
        mipmapped = window.wait_for("export")
        window.click(layout["mipmap"])  # unticked; a UDIM set of 2 × 1 tiles
        type_into(window, layout["udim"], "2x1")
        type_into(window, layout["export_path"], "set.exr")
        window.click(layout["export"])
        udim = window.wait_for("export", lambda e: e["udim"] == [2, 1])
        type_into(window, layout["udim"], "0x1")
        window.click(layout["export"])
        bad = window.wait_for("export-refused")
        assert window.stop() == 0
    finally:
        window.kill()
    assert "--mipmap" in refused["message"] and ".png" in refused["message"]
    assert "--udim" in bad["message"]
    assert mipmapped["mipmap"] is True and mipmapped["view"] == "noise"
    assert Path(mipmapped["path"]) == tmp_path / "tex.exr"
    # the command, with the scene the window stored in its MIP-mapped file (the whole
    # scene; a UDIM tile holds its own part), writes the same bytes
    here = tmp_path / "cli"
    here.mkdir()
    assert gabor_here("render", "--params-from", tmp_path / "tex.exr", "--mipmap",
                       "--out", here / "tex.exr").returncode == 0
    assert (here / "tex.exr").read_bytes() == (tmp_path / "tex.exr").read_bytes()
    assert gabor_here("render", "--params-from", tmp_path / "tex.exr", "--udim", "2x1",
                       "--out", here / "set.exr").returncode == 0
    for number in (1001, 1002):
        name = f"set.{number}.exr"
        assert (here / name).read_bytes() == (tmp_path / name).read_bytes()
    assert not (tmp_path / "set.1003.exr").exists()
