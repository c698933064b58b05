"""The window's big-texture exports (a MIP-mapped EXR/TIFF, a UDIM set) in a child process,
so that the window stays responsive while they render (docs/spec.md §4, §6).

The window's own GL context draws its panels; a headless context in a thread of the same
process would compete with it for the GL dispatch (viewer.pipeline.choose makes one per
process), and a render holds the GIL between its tiles. So the export runs where ``gabor
render`` runs it: in a process of its own, through the exporter the window was given
(viewer.api.export) with the command's arguments (backend ``gl``, ``gl=auto``, the default
tile), so the file is the command's, byte for byte. Run as ``python -m
viewer.preview.background`` it is the child: it reads the pickled job on stdin and writes
JSON lines on stdout — ``{"tiles": [k, n]}`` as tiles finish, then ``{"done": [h, w]}``,
``{"error": "one line"}`` (a refusal: ParamError, OSError) or ``{"cancelled": true}``.
SIGTERM (Cancel, or the window closing) unwinds it like the command: its temporary file
goes, the old target stays.
"""

from __future__ import annotations

import ctypes
import json
import os
import pickle
import signal
import subprocess
import sys
import threading
import time

from ..gl.trial import PR_SET_PDEATHSIG, importable_env


class BackgroundExport:
    """A big-texture export running in a child process from construction.

    ``poll()`` says where it stands: None while it runs (``tiles`` is the last (k, n)), else
    the child's last record (``done``, ``error`` or ``cancelled``)."""

    def __init__(self, exporter, scene, output, mipmap: bool, udim, fast_path: str = "auto"):
        self.output, self.mipmap, self.udim = output, mipmap, udim
        self.tiles, self.outcome, self.started = None, None, time.perf_counter()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "viewer.preview.background"], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, env=importable_env(), start_new_session=True,
            preexec_fn=_ends_with_the_window)
        job = (exporter, scene, output, {"mipmap": mipmap, "udim": udim, "fast_path": fast_path})
        self.process.stdin.write(pickle.dumps(job))
        self.process.stdin.close()
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.process.stdout:
            record = json.loads(line)
            if "tiles" in record:
                self.tiles = tuple(record["tiles"])
            else:
                self.outcome = record
        self.process.stdout.close()

    def poll(self) -> dict | None:
        if self.process.poll() is None or self.reader.is_alive():
            return None
        if self.outcome is None:  # it died without a word: a signal, a crash
            code = self.process.returncode
            ending = f"signal {signal.Signals(-code).name}" if code < 0 else f"exit status {code}"
            self.outcome = {"error": f"the export's process ended with {ending}"}
        return self.outcome

    @property
    def seconds(self) -> float:
        return time.perf_counter() - self.started

    def cancel(self):
        """SIGTERM, and wait for the child to remove its temporary files."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait(timeout=10)
        self.reader.join(timeout=10)


def _ends_with_the_window():
    """In the child, before exec: the window's death (SIGKILL included) sends it SIGTERM,
    which unwinds it as Cancel does (the death signal survives exec)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    except (OSError, AttributeError):  # not Linux: closing the window still cancels it
        pass


class _Progress:
    """The exporter's progress: each change of the tiles done, one JSON line."""

    def __init__(self, send):
        self.send, self.last = send, None

    def tiles(self, done: int, total: int):
        if (done, total) != self.last:
            self.last = (done, total)
            self.send(tiles=[done, total])

    def __call__(self, fraction: float):
        pass


def main() -> int:
    from ..core import critical
    from ..core.model.checks import ParamError

    critical.install(held=True)  # a SIGTERM during the imports acts once the job runs

    def send(**record):
        print(json.dumps(record), flush=True)
    try:
        exporter, scene, output, options = pickle.load(sys.stdin.buffer)
        critical.release()
        height, width = exporter(scene, output, "gl", "auto", None, _Progress(send),
                                 options["fast_path"], mipmap=options["mipmap"],
                                 udim=options["udim"])
    except (ParamError, OSError, ValueError) as error:
        send(error=str(error))
        return 2
    except (KeyboardInterrupt, critical.Terminated):
        send(cancelled=True)
        return 3
    send(done=[height, width])
    return 0


if __name__ == "__main__":
    sys.exit(main())
