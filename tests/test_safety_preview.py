"""Never hang, never crash in the preview (issue 11): a user shader that would stall llvmpipe is
tried in a child process with memory and time limits and never reaches the window; a
non-UTF-8 shader is an error in the window like a compile error; a DISPLAY without an X server
is reported before GLFW starts. Windows run under Xvfb with bounded waits."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from conftest import REPO, run_gabor
from test_window import Window, crop, display, error_pixels, screenshot  # noqa: F401 (fixture)
from viewer.gl.trial import Trial
from viewer.preview.xprobe import x_server_answers

GOOD = '#include "gabor.glsl"\nvoid mainImage(out vec4 c, in vec2 p) {\n' \
       "    c = vec4(vec3(0.5 + 0.5 * gaborValueAt(p) / (3.0 * u_sigma)), 1.0);\n}\n"
HEAVY = ("void mainImage(out vec4 c, in vec2 p) {\n    float big[1000000];\n"
         "    for (int i = 0; i < 1000000; i++) big[i] = float(i) * p.x;\n"
         "    c = vec4(big[int(p.y) * 999]);\n}\n")
LATIN1 = "// caf\xe9, saved as Latin-1\n" + GOOD


@pytest.fixture
def this_copy(monkeypatch):
    """Windows start in their own folder: import this checkout's viewer there, not another."""
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(REPO),
                                                                   os.environ.get("PYTHONPATH")])))


def _write(path, text: str, encoding: str = "utf-8"):
    path.write_bytes(text.encode(encoding))
    return path


# --------------------------------------------------------------------------- the trial

def test_trial_passes_a_good_shader_and_reports_a_compile_error(tmp_path):
    assert Trial(_write(tmp_path / "good.frag", GOOD)).wait() == ""
    verdict = Trial(_write(tmp_path / "bad.frag", GOOD.replace("gaborValueAt", "nope"))).wait()
    assert "bad.frag:3:" in verdict and "nope" in verdict


@pytest.mark.slow
def test_trial_stops_a_stalling_shader_at_its_deadline(tmp_path):
    trial = Trial(_write(tmp_path / "heavy.frag", HEAVY), seconds=3)
    start = time.monotonic()
    verdict = trial.wait()
    assert "longer than 3 s" in verdict and time.monotonic() - start < 30
    assert trial.process.poll() is not None  # killed, with its process group
    with pytest.raises(ProcessLookupError):
        os.killpg(trial.process.pid, 0)


def _gone(pid: int, within: float) -> bool:
    """Whether process `pid` has ended (and been reaped, or is a zombie) within `within` s."""
    end = time.monotonic() + within
    while time.monotonic() < end:
        try:
            state = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0]
        except FileNotFoundError:
            return True
        if state == "Z":
            return True
        time.sleep(0.05)
    return False


def test_a_closing_window_ends_its_trial_at_once(tmp_path):
    """SIGTERM/SIGINT during the start-up trial: the window's stop request ends the wait
    within a second and kills the child (it waited out the 10 s trial before)."""
    trial = Trial(_write(tmp_path / "heavy.frag", HEAVY))
    start = time.monotonic()
    verdict = trial.wait(cancelled=lambda: time.monotonic() - start > 0.3)
    assert "not loaded" in verdict and time.monotonic() - start < 1.3
    assert _gone(trial.process.pid, 1.0)


def test_the_trial_child_never_outlives_its_window(tmp_path):
    """The window killed by SIGKILL mid-trial: the child's parent-death signal ends it."""
    heavy = _write(tmp_path / "heavy.frag", HEAVY)
    window = subprocess.Popen([sys.executable, "-c", "import sys, time\n"
                               "from viewer.gl.trial import Trial\n"
                               f"t = Trial({str(heavy)!r})\nprint(t.process.pid, flush=True)\n"
                               "time.sleep(60)"], stdout=subprocess.PIPE, text=True, cwd=REPO)
    try:
        child = int(window.stdout.readline())
        time.sleep(0.3)
        window.kill()
        window.wait(timeout=10)
        assert _gone(child, 2.0)
    finally:
        window.kill()
        window.stdout.close()


@pytest.mark.slow
def test_the_trial_child_has_its_own_time_limit(tmp_path):
    """Never polled (a window stuck in a native call): its alarm ends the child."""
    trial = Trial(_write(tmp_path / "heavy.frag", HEAVY), seconds=0.5)
    assert trial.process.wait(timeout=30) == -signal.SIGALRM
    trial.stop()


def test_trial_reports_the_memory_limit(tmp_path):
    verdict = Trial(_write(tmp_path / "good.frag", GOOD), memory=64 << 20).wait()
    assert "0.0625 GiB" in verdict and "memory" in verdict


def test_trial_without_headless_gl_lets_the_window_decide(tmp_path, monkeypatch):
    monkeypatch.setenv("GLCONTEXT_LINUX_LIBEGL", "libEGL_nope.so.1")
    monkeypatch.setenv("GABOR_LIBOSMESA", "libOSMesa_nope.so")
    trial = Trial(_write(tmp_path / "good.frag", GOOD))
    assert trial.wait() == "" and trial.process.returncode == 3


def test_non_utf8_shader_is_a_shader_error(tmp_path):
    verdict = Trial(_write(tmp_path / "latin.frag", LATIN1, "latin-1")).wait()
    assert verdict.startswith("latin.frag:1: not UTF-8 text (byte 0xe9)")


# --------------------------------------------------------------------------- the window

@pytest.mark.slow
def test_heavy_shader_saved_over_a_running_one_keeps_the_window(display, this_copy, tmp_path):
    shader = _write(tmp_path / "live.frag", GOOD)
    window = Window(display, tmp_path, "--shader", shader, "--size", 128, "--impulses", 16,
                    "--frames", 100000)
    try:
        window.wait_for("ready")
        before = window.wait_for("complete")["panels"]["user"]
        _write(shader, HEAVY)
        failed = window.wait_for("reload", timeout=60)
        assert not failed["ok"] and "not loaded" in failed["errors"]["user"]
        time.sleep(0.5)  # a few frames with the error on screen
        start = time.monotonic()
        assert window.stop() == 0 and time.monotonic() - start < 20  # SIGTERM is heard
    finally:
        window.kill()
    image = screenshot(window)
    layout = next(r for r in map(json.loads, window.trace.read_text().splitlines())
                  if r["event"] == "ready")["layout"]
    assert crop(image, layout["user"]).std() > 3 and before["crc32"]  # the last good image
    assert error_pixels(image) > 50  # why, in red


@pytest.mark.slow
def test_non_utf8_shader_at_start_and_saved_over_a_running_one(display, this_copy, tmp_path):
    shader = _write(tmp_path / "latin.frag", LATIN1, "latin-1")
    window = Window(display, tmp_path, "--shader", shader, "--size", 128, "--impulses", 16,
                    "--frames", 100000)
    try:
        window.wait_for("ready")  # the window opens, with the error in it
        _write(shader, GOOD)
        assert window.wait_for("reload", timeout=60)["ok"]
        _write(shader, LATIN1, "latin-1")
        failed = window.wait_for("reload", timeout=60)
        assert not failed["ok"] and "not UTF-8" in failed["errors"]["user"]
        time.sleep(0.5)
        assert window.stop() == 0
    finally:
        window.kill()
    assert error_pixels(screenshot(window)) > 50


def test_display_without_an_x_server_gets_the_hint(tmp_path):
    unused = next(f":{n}" for n in range(97, 200)
                  if not os.path.exists(f"/tmp/.X11-unix/X{n}") and not x_server_answers(f":{n}"))
    proc = run_gabor("preview", "--frames", "1", env={"DISPLAY": unused, "WAYLAND_DISPLAY": ""},
                     cwd=REPO, timeout=60)
    assert proc.returncode == 1 and "glfwInit" not in proc.stderr, proc.stderr
    assert proc.stderr.splitlines() == [proc.stderr.strip()]
    assert f"no X server answers at DISPLAY={unused}" in proc.stderr and "Xvfb" in proc.stderr


def test_x_probe_sees_a_running_server(display):
    assert x_server_answers(display)
    assert not x_server_answers("localhost:150", timeout=1.0)


def _silent_listener(family, candidates):
    """A listening socket that accepts connections (the kernel's backlog) and never answers,
    at the first free address of `candidates`: (socket, display number)."""
    import socket

    for number, address in candidates:
        listener = socket.socket(family, socket.SOCK_STREAM)
        try:
            listener.bind(address)
        except OSError:
            listener.close()
            continue
        listener.listen(4)
        return listener, number
    pytest.skip("no free address for a silent listener")


@pytest.mark.parametrize("kind", ["tcp", "unix"])
def test_x_probe_gives_up_on_a_socket_that_never_answers(kind):
    """It accepts and never replies: no X server, said within the timeout (it hung forever)."""
    import socket

    if kind == "tcp":
        listener, number = _silent_listener(socket.AF_INET, ((n, ("127.0.0.1", 6000 + n))
                                                             for n in range(600, 700)))
        display = f"127.0.0.1:{number}"
    else:
        listener, number = _silent_listener(socket.AF_UNIX, (
            (n, f"\0/tmp/.X11-unix/X{n}") for n in range(700, 800)
            if not os.path.exists(f"/tmp/.X11-unix/X{n}")))
        display = f":{number}"
    with listener:
        start = time.monotonic()
        assert not x_server_answers(display, timeout=0.3)
        assert time.monotonic() - start < 2.0


@pytest.mark.parametrize("name", ["nonsense", ":abc", "host:"])
def test_x_probe_refuses_names_of_no_display_form(name):
    assert not x_server_answers(name, timeout=0.3)


@pytest.mark.parametrize("display, wayland", [("nonsense", ""), (":abc", ""), ("", "bogus")])
def test_display_names_of_no_server_get_the_hint(display, wayland, monkeypatch):
    from conftest import gabor_here

    monkeypatch.setenv("DISPLAY", display)
    monkeypatch.setenv("WAYLAND_DISPLAY", wayland)
    proc = gabor_here("preview", "--frames", "1")
    assert proc.returncode == 1 and len(proc.stderr.splitlines()) == 1, proc.stderr
    assert "answers at" in proc.stderr and "Xvfb" in proc.stderr
