"""The preview window under Xvfb: it opens, shows four panels and the controls, real X input
(xdotool) drives it, shaders hot-reload, and the examples render. Every window runs in a
subprocess with a timeout, on a display of its own; the window's --trace file tells the test
what happened (widget rectangles, images completed, reloads)."""

from __future__ import annotations

import json
import os
import select
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from viewer.io.images import read
from viewer.preview.style import BACKGROUND, ERROR_COLOUR, WINDOW_SIZE
from conftest import REPO

TIMEOUT = 60  # seconds for any one wait on a window
pytestmark = pytest.mark.skipif(shutil.which("Xvfb") is None,
                                reason="Xvfb missing (apt-get install xvfb; .ci/run does)")


@pytest.fixture(scope="module")
def display():
    """A fresh Xvfb on a display number it picks itself (-displayfd); killed afterwards."""
    read_end, write_end = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write_end), "-screen", "0",
                               "1600x1000x24", "-nolisten", "tcp"], pass_fds=(write_end,),
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write_end)
    try:
        ready, _, _ = select.select([read_end], [], [], 20)
        if not ready:
            raise RuntimeError("Xvfb did not start within 20 s")
        number = os.read(read_end, 32).decode().strip()
        yield f":{number}"
    finally:
        os.close(read_end)
        server.terminate()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()


class Window:
    """A `gabor preview` subprocess and its trace of events."""

    def __init__(self, display: str, folder: Path, *args):
        self.trace, self.screenshot = folder / "trace.jsonl", folder / "window.png"
        self.display, self.seen = display, 0
        self.process = subprocess.Popen(
            [sys.executable, "-m", "viewer.cli", "preview", "--trace", str(self.trace),
             "--screenshot", str(self.screenshot), *map(str, args)],
            env={**os.environ, "DISPLAY": display, "PYTHONPATH": str(REPO)}, cwd=folder,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def wait_for(self, event: str, check=lambda e: True, timeout: float = TIMEOUT) -> dict:
        """The next `event` (after those already returned) for which `check` holds."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            lines = self.trace.read_text().splitlines() if self.trace.exists() else []
            for index in range(self.seen, len(lines)):
                record = json.loads(lines[index])
                if record["event"] == event and check(record):
                    self.seen = index + 1
                    return record
            if self.process.poll() is not None:
                raise AssertionError(f"the window exited ({self.process.returncode}) "
                                     f"before {event}: {self.process.stderr.read()}")
            time.sleep(0.05)
        raise AssertionError(f"no {event} within {timeout} s")

    def settle(self, event: str, seconds: float = 1.5) -> dict | None:
        """The last `event` after waiting `seconds` (a drag's last moves complete in their
        own time); later waits start after it."""
        time.sleep(seconds)
        lines = self.trace.read_text().splitlines()
        found = [(i, json.loads(line)) for i, line in enumerate(lines) if i >= self.seen
                 and json.loads(line)["event"] == event]
        if not found:
            return None
        self.seen = found[-1][0] + 1
        return found[-1][1]

    def stop(self) -> int:
        """SIGTERM: the window finishes its frame, saves the screenshot and exits."""
        self.process.send_signal(signal.SIGTERM)
        return self.wait()

    def wait(self) -> int:
        try:
            self.process.wait(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            self.process.kill()
            raise
        return self.process.returncode

    def kill(self):
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait(timeout=10)

    def export_and_stop(self, layout) -> tuple[dict, dict]:
        """Click Export, wait for its event, stop the window: the event, the file's metadata."""
        self.click(layout["export"])
        event = self.wait_for("export")
        assert self.stop() == 0
        return event, read(Path(event["path"]))[1]

    def xdotool(self, *args):
        subprocess.run(["xdotool", *map(str, args)], env={**os.environ, "DISPLAY": self.display},
                       check=True, timeout=10, capture_output=True)

    def click(self, rect, fraction: float = 0.5):
        x, y = rect[0] + fraction * (rect[2] - rect[0]), (rect[1] + rect[3]) / 2
        self.xdotool("mousemove", int(x), int(y))
        time.sleep(0.15)  # a few frames: imgui sees the pointer arrive, then the click
        self.xdotool("click", 1)

    def drag(self, rect, start: float, stop: float, steps: int = 8, vertical: bool = False):
        """Press, move from `start` to `stop` (fractions of the width, or of the height
        when `vertical`) across the middle of `rect`, release."""
        low, high = (rect[1], rect[3]) if vertical else (rect[0], rect[2])
        middle = int((rect[0] + rect[2]) / 2 if vertical else (rect[1] + rect[3]) / 2)
        path = np.linspace(low + start * (high - low), low + stop * (high - low), steps)
        points = [(middle, int(p)) if vertical else (int(p), middle) for p in path]
        self.xdotool("mousemove", *points[0])
        time.sleep(0.15)
        self.xdotool("mousedown", 1)
        for point in points[1:]:
            time.sleep(0.05)
            self.xdotool("mousemove", *point)
        time.sleep(0.1)
        self.xdotool("mouseup", 1)


def crop(image: np.ndarray, rect) -> np.ndarray:
    x0, y0, x1, y1 = (int(round(v)) for v in rect)
    return image[y0 + 1:y1 - 1, x0 + 1:x1 - 1]


def screenshot(window: Window) -> np.ndarray:
    pixels, _ = read(window.screenshot)
    assert pixels.shape == (WINDOW_SIZE[1], WINDOW_SIZE[0], 3)
    return pixels * 255.0


def error_pixels(image: np.ndarray) -> int:
    """Pixels of the error text's colour in the controls column: window.ERROR_COLOUR
    blended (anti-aliasing) over window.BACKGROUND, and bright."""
    text, background = (np.array(c[:3]) * 255 for c in (ERROR_COLOUR, BACKGROUND))
    left = image[:, :400] - background
    t = left[..., 0] / (text[0] - background[0])
    off = np.abs(left - t[..., None] * (text - background)).max(axis=-1)
    return int(np.sum((t > 0.6) & (off < 14)))


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("xdotool") is None, reason="xdotool missing (apt-get install "
                    "xdotool; .ci/run does)")
def test_window_shows_four_panels_and_real_input_drives_it(display, tmp_path):
    window = Window(display, tmp_path, "--size", 160, "--impulses", 16, "--frames", 100000)
    try:
        layout = window.wait_for("ready")["layout"]
        first = window.wait_for("complete")
        assert {"K", "generate", "kernel", "noise", "kernel-spectrum",
                "noise-spectrum"} <= set(layout)
        window.click(layout["generate"])  # Generate: a new random offset, as in the report
        seeded = window.wait_for("complete", lambda e: e["scene"]["params"]["seed"] != 0)
        assert seeded["panels"]["noise"]["crc32"] != first["panels"]["noise"]["crc32"]
        assert seeded["panels"]["kernel"]["crc32"] == first["panels"]["kernel"]["crc32"]
        window.drag(layout["K"], 0.2, 0.7)  # the K slider, by hand
        dragged = window.wait_for("complete", lambda e: e["scene"]["params"]["K"] > 2.0)
        assert dragged["panels"]["kernel"]["crc32"] != first["panels"]["kernel"]["crc32"]
        assert dragged["std"] == pytest.approx(dragged["sigma"], rel=0.25)
        window.click(layout["a-typed"])  # typed entry
        window.xdotool("key", "ctrl+a", "type", "0.03")
        window.xdotool("key", "Return")
        typed = window.wait_for("complete", lambda e: e["scene"]["params"]["a"] == 0.03)
        window.drag(layout["fmax"], 0.4, 0.1)  # the spectra's reach: they redraw, the noise not
        reached = window.wait_for("complete", lambda e: e["scene"]["fmax"] < 0.2)
        assert reached["panels"]["noise"]["crc32"] == typed["panels"]["noise"]["crc32"]
        assert reached["panels"]["kernel-spectrum"]["crc32"] != \
            typed["panels"]["kernel-spectrum"]["crc32"]
        window.drag(layout["noise"], 0.3, 0.6)  # pan: the image follows the pointer
        panned = window.wait_for("complete", lambda e: e["scene"]["center"][0] < 0)
        assert panned["scene"]["center"][1] == 0.0 and panned["scene"]["zoom"] == 1.0
        window.click(layout["noise"])
        window.xdotool("click", 4)  # the wheel zooms in
        zoomed = window.wait_for("complete", lambda e: e["scene"]["zoom"] > 1.1)
        _, record = window.export_and_stop(layout)
    finally:
        window.kill()
    assert record["scene"] == {**zoomed["scene"], "view": "panels"}
    image = screenshot(window)
    panels = [crop(image, layout[name])
              for name in ("kernel", "noise", "kernel-spectrum", "noise-spectrum")]
    assert all(panel.std() > 3 for panel in panels)  # four non-constant panels
    assert not np.allclose(panels[1], panels[3])
    controls = crop(image, [0, 0, layout["K"][2], layout["generate"][3]])
    assert controls.std() > 10 and error_pixels(image) == 0


def break_line(text: str, marker: str) -> tuple[str, int]:
    """`text` with an undeclared name on the line holding `marker`, and that line's number."""
    lines = text.splitlines(keepends=True)
    number = next(i for i, line in enumerate(lines) if marker in line)
    lines[number] = lines[number].replace("1.6 * n", "1.6 * undefined_n")
    return "".join(lines), number + 1


@pytest.mark.slow
def test_hot_reload_broken_then_fixed_shader(display, tmp_path):
    shader = tmp_path / "marble.frag"
    good = (REPO / "examples" / "marble.frag").read_text()
    broken, line = break_line(good, "float vein")
    shader.write_text(good)
    window = Window(display, tmp_path, "--shader", shader, "--size", 160, "--impulses", 16,
                    "--frames", 100000)
    try:
        window.wait_for("ready")
        before = window.wait_for("complete")["panels"]["user"]
        shader.write_text(broken)
        failed = window.wait_for("reload", timeout=30)
        assert not failed["ok"] and failed["seconds"] < 5.0
        assert f"marble.frag:{line}:" in failed["errors"]["user"]
        assert "undefined_n" in failed["errors"]["user"]
        shader.write_text(good)
        fixed = window.wait_for("reload", timeout=30)
        assert fixed["ok"] and fixed["rebuilt"] == ["user"] and fixed["seconds"] < 5.0
        back = window.wait_for("complete")["panels"]["user"]
        assert back["crc32"] == before["crc32"]  # the same image again
        shader.write_text(broken)
        assert not window.wait_for("reload", timeout=30)["ok"]
        time.sleep(0.5)  # a few frames with the error on screen
        assert window.stop() == 0
    finally:
        window.kill()
    lines = window.trace.read_text().splitlines()
    layout = next(json.loads(x) for x in lines if '"ready"' in x)["layout"]
    image = screenshot(window)
    assert crop(image, layout["user"]).std() > 10  # the last good image stays
    assert error_pixels(image) > 50  # the error, in red, in the window


@pytest.mark.slow
def test_example_shader_renders_and_exits_after_its_frames(display, tmp_path):
    window = Window(display, tmp_path, "--shader", REPO / "examples" / "wood.frag",
                    "--size", 128, "--frames", 40)
    try:
        assert window.wait() == 0, window.process.stderr.read()
    finally:
        window.kill()
    events = [json.loads(x) for x in window.trace.read_text().splitlines()]
    assert events[-1]["event"] == "exit" and events[-1]["frames"] >= 40
    assert events[-1]["complete"]  # --screenshot-when complete: refined before the shot
    layout = next(e for e in events if e["event"] == "ready")["layout"]
    wood = crop(screenshot(window), layout["user"])
    assert wood.std() > 5 and (wood[..., 0] - wood[..., 2]).mean() > 40  # brown grain


@pytest.mark.parametrize("sig, delay", [(signal.SIGHUP, 0.0), (signal.SIGHUP, 1.0),
                                        (signal.SIGINT, 0.5)])
def test_a_stop_signal_closes_the_window_cleanly(sig, delay, display, tmp_path):
    """SIGHUP, SIGINT (SIGTERM: Window.stop, everywhere) while the window runs its imgui
    callbacks: it finishes the frame, saves the screenshot, exits 0 saying nothing."""
    window = Window(display, tmp_path, "--size", 64, "--frames", 100000)
    try:
        window.wait_for("ready")
        time.sleep(delay)
        window.process.send_signal(sig)
        code = window.wait()
        stderr = window.process.stderr.read()
    finally:
        window.kill()
    assert code == 0 and stderr == "", stderr
    assert json.loads(window.trace.read_text().splitlines()[-1])["event"] == "exit"
    assert screenshot(window).shape[2] == 3


def panel_pixels(path: Path) -> np.ndarray:
    pixels, _ = read(path)
    return np.round(pixels * 255).astype(np.uint8)


def panel_and_render(display, tmp_path, flags) -> tuple[np.ndarray, np.ndarray, list]:
    """The noise panel of a window run with `flags` for 3 frames (read back 1:1, after every
    panel is complete) and gabor render's PNG of the same flags, as 8-bit pixels; the trace."""
    window = Window(display, tmp_path, *flags, "--frames", 3,
                    "--panel-screenshot", tmp_path / "panel.png")
    try:
        assert window.wait() == 0, window.process.stderr.read()
        assert f"gabor: wrote {tmp_path / 'panel.png'}" in window.process.stdout.read()
    finally:
        window.kill()
    events = [json.loads(x) for x in window.trace.read_text().splitlines()]
    assert events[-1]["event"] == "exit" and events[-1]["complete"]  # waited for full size
    result = subprocess.run([sys.executable, "-m", "viewer.cli", "render", *map(str, flags),
                             "--out", str(tmp_path / "render.png")], cwd=REPO,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return panel_pixels(tmp_path / "panel.png"), panel_pixels(tmp_path / "render.png"), events


@pytest.mark.slow
def test_noise_panel_draws_what_gabor_render_draws(display, tmp_path):
    """A layered, colour-mapped (a params file's gradient), tileable design: the noise
    panel's texture, read back 1:1, equals gabor render's PNG for the same flags."""
    flags = ["--params", REPO / "examples" / "layers-woven.toml", "--size", 128, "--tileable",
             "--center", "40,-25", "--filter"]  # the window's default, stated for the render
    panel, rendered, _ = panel_and_render(display, tmp_path, flags)
    assert panel.shape == rendered.shape == (128, 128, 3)
    assert np.array_equal(panel, rendered)
    assert panel[..., 2].mean() > panel[..., 0].mean() + 20  # indigo, not grey


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("xdotool") is None, reason="xdotool missing")
def test_layer_weight_and_repeat_view_by_hand(display, tmp_path):
    window = Window(display, tmp_path, "--params", REPO / "examples" / "layers-woven.toml",
                    "--size", 128, "--tileable", "--frames", 100000,
                    "--panel-screenshot", tmp_path / "panel.png")
    try:
        layout = window.wait_for("ready")["layout"]
        first = window.wait_for("complete")
        assert {"layer", "weight", "mode", "colormap", "tileable", "repeat"} <= set(layout)
        window.drag(layout["weight"], 0.5, 0.8)  # the first layer's weight
        weighted = window.wait_for("complete",
                                   lambda e: e["scene"]["layers"][0]["weight"] > 1.5)
        assert weighted["scene"]["layers"][1] == first["scene"]["layers"][1]
        assert weighted["panels"]["noise"]["crc32"] != first["panels"]["noise"]["crc32"]
        window.click(layout["repeat"])
        window.wait_for("complete", lambda e: "repeat" in e["panels"])
        window.click(layout["export"])  # Export writes the design on screen
        exported = window.wait_for("export")
        assert window.stop() == 0
    finally:
        window.kill()
    _, record = read(Path(exported["path"]))
    assert record["scene"] == {**weighted["scene"], "view": "panels"}
    tiled = panel_pixels(tmp_path / "panel.png")
    assert tiled.shape == (128, 128, 3)
    assert np.array_equal(tiled[:64, :64], tiled[64:, 64:])  # one period, 2×2
    assert np.array_equal(tiled[:64, :64], tiled[:64, 64:])
    period = tiled[:64, :64].astype(int)  # seams: the period continues across its edges
    seam = np.abs(np.diff(tiled.astype(int), axis=1))[:, 63].mean()
    inside = np.abs(np.diff(period, axis=1)).mean()
    assert seam < 2 * inside


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("xdotool") is None, reason="xdotool missing")
def test_window_filters_by_default_and_the_toggle_reaches_the_export(display, tmp_path):
    """Zoomed out at F0 = 0.2 the filtered noise panel is nearly the mean grey; unticking
    'filter' brings the moiré back; Export stores the setting either way."""
    window = Window(display, tmp_path, "--size", 128, "--zoom", 0.25, "--F0", 0.2,
                    "--frames", 100000)
    try:
        layout = window.wait_for("ready")["layout"]
        filtered = window.wait_for("complete", lambda e: e["scene"].get("filter") is True)
        window.click(layout["export"])
        first = window.wait_for("export")
        window.click(layout["filter"])
        plain = window.wait_for("complete", lambda e: "filter" not in e["scene"])
        window.click(layout["export"])
        second = window.wait_for("export", lambda e: e["path"] == first["path"])
        assert window.stop() == 0
    finally:
        window.kill()
    assert filtered["std"] < 0.1 * filtered["sigma"] < plain["std"]
    _, record = read(Path(second["path"]))
    assert "filter" not in record["scene"]
    assert filtered["scene"]["filter_width"] == 0.5


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("xdotool") is None, reason="xdotool missing")
def test_plane_panel_turns_with_the_drag_and_export_stores_the_camera(display, tmp_path):
    """--view plane opens the window with the plane panel in the noise's place, filtered;
    a drag on it turns the camera (yaw), the wheel lowers it; Export (view plane) writes the
    camera and the picture the panel shows."""
    window = Window(display, tmp_path, "--size", 128, "--impulses", 8, "--view", "plane",
                    "--frames", 100000, "--panel-screenshot", tmp_path / "panel.png")
    try:
        layout = window.wait_for("ready")["layout"]
        assert {"plane", "plane-box", "camera_height", "pitch", "fov", "yaw"} <= set(layout)
        first = window.wait_for("complete")
        assert first["scene"]["view"] == "plane" and first["scene"]["filter"] is True
        window.drag(layout["plane"], 0.3, 0.7)  # right: the camera turns right (yaw down)
        turned = window.wait_for("complete", lambda e: e["scene"]["yaw"] < -5)
        turned = window.settle("complete") or turned  # the image of the drag's end
        assert turned["scene"]["pitch"] == first["scene"]["pitch"]
        assert turned["panels"]["plane"]["crc32"] != first["panels"]["plane"]["crc32"]
        window.drag(layout["plane"], 0.3, 0.6, vertical=True)  # down: the camera looks down
        tilted = window.wait_for("complete", lambda e: e["scene"]["pitch"] > 25)
        assert tilted["scene"]["yaw"] == turned["scene"]["yaw"]
        window.xdotool("click", 4)  # the wheel (the pointer is still over the panel)
        lowered = window.wait_for("complete", lambda e: e["scene"]["camera_height"] < 100)
        exported, record = window.export_and_stop(layout)
    finally:
        window.kill()
    assert exported["view"] == "plane" and record["scene"] == lowered["scene"]
    panel = panel_pixels(tmp_path / "panel.png")
    assert np.array_equal(panel, panel_pixels(exported["path"])) and panel.std() > 10


@pytest.mark.skipif(shutil.which("xdotool") is None, reason="xdotool missing")
def test_export_with_a_shader_writes_the_shaders_pixels(display, tmp_path):
    """With --shader, Export's default is what the panel shows: the shader's pixels at the
    panel's size (the panel's own texture, read back 1:1, is the same picture)."""
    window = Window(display, tmp_path, "--shader", REPO / "examples" / "marble.frag",
                    "--size", 96, "--impulses", 8, "--frames", 100000,
                    "--panel-screenshot", tmp_path / "panel.png")
    try:
        layout = window.wait_for("ready")["layout"]
        window.wait_for("complete")
        window.click(layout["export"])
        exported = window.wait_for("export")
        assert window.stop() == 0
    finally:
        window.kill()
    assert exported["view"] == "shader"
    written = panel_pixels(Path(exported["path"]))
    assert written.shape == (96, 96, 3) and written.std() > 10
    assert np.array_equal(written, panel_pixels(tmp_path / "panel.png"))


def test_a_screenshot_of_a_shader_that_did_not_compile_exits_5(display, tmp_path):
    shader = tmp_path / "broken.frag"
    shader.write_text(break_line((REPO / "examples" / "marble.frag").read_text(),
                                 "float vein")[0])
    window = Window(display, tmp_path, "--shader", shader, "--size", 64, "--frames", 3)
    try:
        assert window.wait() == 5
    finally:
        window.kill()
    error = window.process.stderr.read().splitlines()
    assert window.screenshot.exists() and len(error) == 1
    assert error[0].startswith("gabor: error: --shader:") and "undefined_n" in error[0]


def test_a_screenshot_saved_before_full_resolution_exits_4(display, tmp_path):
    """The wait for full resolution is bounded (--screenshot-wait): past it the picture is
    saved, one line says it is unfinished, and the exit code says so too."""
    window = Window(display, tmp_path, "--size", 1024, "--impulses", 64, "--frames", 1,
                    "--screenshot-wait", 0)
    try:
        assert window.wait() == 4
    finally:
        window.kill()
    error = window.process.stderr.read().splitlines()
    assert window.screenshot.exists() and len(error) == 1
    assert error[0].startswith("gabor: error: --screenshot-wait: saved before full resolution")
    events = [json.loads(x) for x in window.trace.read_text().splitlines()]
    assert events[-1]["event"] == "exit" and not events[-1]["complete"]
