"""The window's big-texture exports by real X input under Xvfb (docs/spec.md §6): a
MIP-mapped EXR and a UDIM set, rendered in a child process while the window keeps drawing,
byte-identical to ``gabor render --mipmap`` / ``--udim`` of the same scene; a refusal is a
message in the window."""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import pytest

from conftest import gabor_here
from viewer.io.texture import udim_path
from test_window import Window, display  # noqa: F401  (the Xvfb fixture)

pytestmark = pytest.mark.skipif(shutil.which("Xvfb") is None or shutil.which("xdotool") is None,
                                reason="Xvfb or xdotool missing (.ci/run installs them)")


def type_into(window: Window, rect, text: str):
    """Click the text field at `rect`, replace its text; a few frames for imgui to take it."""
    window.click(rect)
    time.sleep(0.3)  # the field active before the keys (export_as types again if not)
    window.xdotool("key", "ctrl+a", "type", text)
    time.sleep(0.1)


def next_export(window: Window) -> dict:
    """The next export or export-refused event."""
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        lines = window.trace.read_text().splitlines()
        for index in range(window.seen, len(lines)):
            record = json.loads(lines[index])
            if record["event"] in ("export", "export-refused"):
                window.seen = index + 1
                return record
        assert window.process.poll() is None, window.process.stderr.read()
        time.sleep(0.05)
    raise AssertionError("no export within 60 s")


def export_as(window: Window, layout, fields: dict, check) -> dict:
    """Type `fields` ({layout name: text}) and click Export until its event passes `check`
    (at most three times: on a busy machine a frame can miss a field's activation and the
    keys go astray): the last event."""
    for _ in range(3):
        for name, text in fields.items():
            type_into(window, layout[name], text)
        window.click(layout["export"])
        event = next_export(window)
        if check(event):
            break
    return event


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
        mipmapped = export_as(window, layout, {"export_path": "tex.exr"},
                              lambda e: e["event"] == "export")
        window.click(layout["mipmap"])  # unticked; a UDIM set of 2 × 1 tiles
        udim = export_as(window, layout, {"udim": "2x1", "export_path": "set.exr"},
                         lambda e: e.get("udim") == [2, 1])
        bad = export_as(window, layout, {"udim": "0x1"},
                        lambda e: e["event"] == "export-refused")
        assert window.stop() == 0
    finally:
        window.kill()
    assert "--mipmap" in refused["message"] and ".png" in refused["message"]
    assert "--udim" in bad["message"]
    assert mipmapped["event"] == "export" and mipmapped["mipmap"] is True
    assert mipmapped["view"] == "noise"
    assert udim["event"] == "export" and udim["udim"] == [2, 1] and udim["mipmap"] is False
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
    names = [Path(udim_path(udim["path"], u, 0)) for u in (0, 1)]  # set.1001.exr, set.1002.exr
    for name in names:
        assert (here / f"set{name.name[-9:]}").read_bytes() == name.read_bytes()
    assert not Path(udim_path(udim["path"], 2, 0)).exists()
