"""A user shader's trial: compiled and drawn first in a child process with a memory limit
(RLIMIT_AS) and a wall-time limit, before the preview window loads it.

A running llvmpipe compile or draw cannot be interrupted and Python's signal handlers do not
run inside it, so a hostile shader (``float big[1000000];``) would freeze the window for
minutes and grow to many GB. Only a shader that passes its trial is loaded; the child is
killed at its deadline, and never outlives the window: it has its own alarm (SIGALRM at the
wall time plus a margin, which ends it in any native call) and a parent-death signal
(``prctl(PR_SET_PDEATHSIG, SIGKILL)``: the window's death, SIGKILL included, ends it). Run as ``python -m viewer.gl.trial FILE.frag`` it is the child: exit
0 when the shader compiled and drew TRIAL_SIZE pixels, 1 with the compile error on stdout,
NO_HEADLESS_GL where this machine has no headless OpenGL (then the shader is loaded untried).
"""

from __future__ import annotations

import ctypes
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

TRIAL_MEMORY = 4 << 30  # bytes of address space the child may map (llvmpipe itself needs ~1 GiB)
TRIAL_SECONDS = 10.0    # wall time for starting, compiling and drawing
TRIAL_SIZE = (64, 64)   # pixels drawn
NO_HEADLESS_GL = 3      # the child's exit status when it finds neither EGL nor OSMesa
ALARM_MARGIN = 2        # seconds past its wall time at which the child's own alarm ends it
PR_SET_PDEATHSIG = 1    # prctl(2): the signal the child gets when its parent dies


class Trial:
    """One trial of the user shader at `path`, running from construction.

    ``result()`` is None while it runs, then ``""`` if the shader passed, else why not (one
    compile error, the memory limit, the time limit).
    """

    def __init__(self, path: Path, memory: int = TRIAL_MEMORY, seconds: float = TRIAL_SECONDS):
        self.memory, self.seconds = memory, seconds
        self.deadline = time.monotonic() + seconds
        self.parent = os.getpid()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "viewer.gl.trial", str(path)], stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, preexec_fn=self._limit,
            env=importable_env(), start_new_session=True)
        self.outcome: str | None = None

    def _limit(self):  # in the child, before exec (the alarm and the death signal survive it)
        resource.setrlimit(resource.RLIMIT_AS, (self.memory, self.memory))
        signal.alarm(int(self.seconds) + ALARM_MARGIN)
        try:
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # not Linux: the alarm still ends it
            pass
        if os.getppid() != self.parent:  # the window died before the death signal was set
            os._exit(1)

    def result(self) -> str | None:
        if self.outcome is None:
            if self.process.poll() is None and time.monotonic() >= self.deadline:
                self.stop()
                self.outcome = (f"not loaded: compiling and drawing it took longer than "
                                f"{self.seconds:g} s (the window keeps the last good image)")
            elif self.process.returncode is not None:
                self.outcome = self._verdict()
        return self.outcome

    def wait(self, cancelled=lambda: False) -> str:
        """Block until the trial ends (at most its wall time), or until `cancelled()` (the
        window is closing: SIGTERM, SIGINT): then the child is killed and the shader is not
        loaded."""
        while self.result() is None:
            if cancelled():
                self.stop()
                self.outcome = "not loaded: the window closed during its trial"
                break
            time.sleep(0.02)
        return self.outcome

    def _verdict(self) -> str:
        output = self.process.stdout.read().decode("utf-8", "replace").strip()
        self.process.stdout.close()
        code = self.process.returncode
        if code in (0, NO_HEADLESS_GL):  # no headless GL here: the window's context decides
            return ""
        if code == 1 and output:
            return output
        return (f"not loaded: its trial ended with {_ending(code)}; the likely cause is more "
                f"memory than the limit of {self.memory / 2**30:g} GiB (the window keeps the "
                "last good image)")

    def stop(self):
        if self.process.poll() is None:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait(timeout=10)
        if not self.process.stdout.closed:
            self.process.stdout.close()


def importable_env() -> dict:
    """The environment with this copy of the package first on the child's import path."""
    root = str(Path(__file__).resolve().parents[2])
    paths = [root, *filter(None, os.environ.get("PYTHONPATH", "").split(os.pathsep))]
    return {**os.environ, "PYTHONPATH": os.pathsep.join(paths)}


def _ending(code: int) -> str:
    return f"signal {signal.Signals(-code).name}" if code < 0 else f"exit status {code}"


def _child(path: str) -> int:
    from ..core.model.scene import Scene
    from .context import GLUnavailable, create_context
    from .shaders import ShaderError
    from .uniforms import Inputs
    from .usershader import UserShader

    try:
        ctx, _ = create_context("auto")
    except GLUnavailable:
        return NO_HEADLESS_GL
    try:
        shader = UserShader(ctx, Path(path))
    except ShaderError as error:
        print(error)
        return 1
    width, height = TRIAL_SIZE
    shader.render_rows(Scene(width=width, height=height), 0, height, Inputs())
    ctx.finish()
    return 0


if __name__ == "__main__":
    sys.exit(_child(sys.argv[1]))
