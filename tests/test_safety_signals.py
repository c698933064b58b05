"""Signals at any instant (issue 30, docs/spec.md §5): SIGINT, SIGTERM or SIGHUP sent at an
instant swept from the interpreter's start to well into the work — imports, the GL context,
the shader link, OpenImageIO's initialisation, the draw, the write — ends `render`, `snippet`,
`fit` and the UV bake with 128 + N, no traceback from the project's code, no core dump, the
old file byte-identical and nothing else in its folder. A bounded sweep runs always, the full
grid is marked slow."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from conftest import REPO, gabor_here

OLD = b"the previous file, which must survive\n"
STOPS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
WAIT = 60  # seconds any one run may take
PROMPT = 3.0  # seconds from the signal to the exit (spec: within a second; slack for load)

COMMANDS = {  # name → (the target's name, the arguments before --out, its last instant)
    "render": ("o.png", ("render", "--quiet", "--size", "4096", "--impulses", "64"), 0.9),
    "snippet": ("o.glsl", ("snippet", "--target", "glsl330"), 0.25),
    "fit": ("o.toml", ("fit", "EXEMPLAR", "--quiet"), 0.6),
    "bake": ("o.exr", ("render", "--quiet", "--mesh", "knot", "--size", "1024",
                       "--impulses", "8", "--bake-uv"), 1.8),
}


@pytest.fixture(scope="module")
def exemplar(tmp_path_factory):
    path = tmp_path_factory.mktemp("exemplar") / "e.png"
    assert gabor_here("render", "--size", "96", "--out", path, "--quiet").returncode == 0
    return path


def stop_at(folder, command: str, sig: int, instant: float, exemplar) -> str:
    """Run `command` with the old file as its target, send `sig` `instant` seconds after its
    start; assert what the signal must leave. Returns a description of the run."""
    name, args, _ = COMMANDS[command]
    target = folder / name
    for path in folder.iterdir():
        path.unlink()
    target.write_bytes(OLD)
    argv = [sys.executable, "-m", "viewer.cli", *(str(exemplar) if a == "EXEMPLAR" else a
                                                  for a in args)]
    if "--bake-uv" not in args:
        argv.append("--out")
    proc = subprocess.Popen([*argv, str(target)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=REPO)
    try:
        time.sleep(instant)
        finished_first = proc.poll() is not None
        proc.send_signal(sig)
        sent = time.monotonic()
        _, stderr = proc.communicate(timeout=WAIT)
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    seen = f"{command} {signal.Signals(sig).name} at {instant:.3f} s: exit {proc.returncode}, " \
           f"{took:.2f} s, {stderr[-300:]!r}"
    if finished_first:  # nothing to stop: the command's own outcome
        assert proc.returncode == 0, seen
        return seen
    if target.read_bytes() != OLD:  # it came after the rename: the new file stays, whole
        assert proc.returncode in (0, -sig, 128 + sig) and took < PROMPT, seen
        assert [p.name for p in folder.iterdir()] == [name], seen
        return seen
    # before the interpreter runs the command's first line Python's defaults apply: death by
    # the signal (-N), or for SIGINT a KeyboardInterrupt from its own start-up (exit 1)
    early_interrupt = sig == signal.SIGINT and proc.returncode == 1 and \
        stderr.rstrip().endswith("KeyboardInterrupt")
    assert proc.returncode in (128 + sig, -sig) or early_interrupt, seen
    assert took < PROMPT, seen
    if proc.returncode == 128 + sig:
        assert stderr.splitlines() == [{signal.SIGINT: "gabor: interrupted"}.get(
            sig, f"gabor: stopped by {signal.Signals(sig).name}")], seen
    assert "/viewer/" not in stderr, seen  # a traceback, if any, is the interpreter's start-up
    assert target.read_bytes() == OLD, seen
    assert [p.name for p in folder.iterdir()] == [name], seen
    return seen


BOUNDED = [(0.12 * i, STOPS[i % 3]) for i in range(6)]  # 0 … 0.6 s, each signal in turn


@pytest.mark.parametrize("instant, sig", BOUNDED)
def test_a_signal_at_any_instant_of_a_render_leaves_the_old_file(instant, sig, tmp_path,
                                                                  exemplar):
    stop_at(tmp_path, "render", sig, instant, exemplar)


@pytest.mark.parametrize("command", ["snippet", "fit", "bake"])
def test_a_signal_during_start_up_of_each_command_leaves_the_old_file(command, tmp_path,
                                                                       exemplar):
    last = COMMANDS[command][2]
    for i in range(2):  # each signal in turn across the three commands
        sig = STOPS[(list(COMMANDS).index(command) + i) % 3]
        stop_at(tmp_path, command, sig, last * (i + 1) / 2, exemplar)


# the slow sweep's instants per command and signal; GABOR_SWEEP_STEPS=30 for the long probe
STEPS = int(os.environ.get("GABOR_SWEEP_STEPS", "2"))


@pytest.mark.slow
@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("sig", STOPS)
def test_a_signal_at_every_instant_leaves_the_old_file(command, sig, tmp_path, exemplar):
    """STEPS + 1 instants from 0 to the command's last, offset by the signal so that the
    three signals together cover 3 · STEPS + 1 distinct instants."""
    last = COMMANDS[command][2]
    for step in range(STEPS + 1):
        instant = last * min(1.0, (step + STOPS.index(sig) / 3) / STEPS)
        stop_at(tmp_path, command, sig, instant, exemplar)


# ------------------------------------------------------------------ the deferred sections

@pytest.fixture
def handler():
    """The command's handler installed in this process, and put back afterwards."""
    from viewer.core import critical

    critical.install()
    yield critical
    critical.uninstall()


def test_a_signal_inside_a_deferred_section_acts_when_it_ends(handler):
    reached = []
    with pytest.raises(handler.Terminated):
        with handler.deferred():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.01)
            reached.append("the section's end")
    assert reached == ["the section's end"]
    with pytest.raises(KeyboardInterrupt):
        with handler.deferred(), handler.deferred():  # nested: the outermost acts
            os.kill(os.getpid(), signal.SIGINT)
            reached.append("nested")
    assert reached[-1] == "nested"


@pytest.mark.parametrize("section", ["context", "link", "openimageio"])
def test_native_sections_run_deferred(section, handler, monkeypatch):
    """A signal that comes during the GL context's creation, a shader's link or
    OpenImageIO's import waits for its end (these were the crashes and aborts)."""
    done = []

    def native(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGHUP)
        time.sleep(0.01)
        done.append(section)
        return "made"

    if section == "context":
        from viewer.gl import context

        monkeypatch.setitem(context._FACTORIES, "egl", native)
        monkeypatch.setattr(context, "availability", lambda name: context.Availability(name, True))
        call = lambda: context.create_context("egl")  # noqa: E731
    elif section == "link":
        from viewer.gl import shaders

        class Context:
            program = staticmethod(native)
        source = shaders.Source("void main() {}", ["x"])
        call = lambda: shaders.link(Context(), source, source)  # noqa: E731
    else:
        from viewer.io import images

        monkeypatch.delitem(sys.modules, "OpenImageIO", raising=False)
        monkeypatch.setattr("builtins.__import__", lambda *a, **k: native())
        call = images.openimageio
    with pytest.raises(handler.Terminated):
        call()
    assert done == [section]


def test_a_temporary_left_outside_its_with_block_is_removed_by_the_command(tmp_path,
                                                                           monkeypatch):
    """A signal between the temporary file's creation and its ``with`` block (the reservation
    made, __enter__ not yet run): the command's last act removes it."""
    from viewer import cli
    from viewer.cli import commands
    from viewer.io import atomic

    def interrupted(args):
        atomic.Reservation(tmp_path / "o.glsl")  # made, never entered
        raise KeyboardInterrupt

    monkeypatch.setitem(commands.COMMANDS, "snippet", interrupted)
    assert cli.main(["snippet", "--target", "glsl330"]) == 130
    assert list(tmp_path.iterdir()) == []
    with atomic.Reservation(tmp_path / "t.txt") as reservation:  # a finished one is forgotten
        with open(reservation.temporary, "w") as file:
            file.write("x")
        reservation.commit()
    atomic.remove_unfinished()
    assert [p.name for p in tmp_path.iterdir()] == ["t.txt"]
