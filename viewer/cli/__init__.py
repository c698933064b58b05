"""The ``gabor`` command (docs/spec.md §5): ``main`` runs it.

Modules: ``commands`` (the commands, their messages and exit codes), ``flags`` (the argparse tree).
Started as the command (the ``gabor`` script, ``python -m viewer.cli``), the stop signals are
held from here on, before anything else loads: one that arrives while the command's modules
load acts when ``main`` starts (viewer.core.critical), never as a traceback from an import.
"""

import _signal  # the C module: `signal` would import enum first, a window of its own
import sys

_early: list = []  # signals that came before viewer.core.critical took over
_COMMAND = sys.argv[0] == "-m" or sys.argv[0].rpartition("/")[2] == "gabor"
if _COMMAND:
    for _sig in (_signal.SIGINT, _signal.SIGTERM, _signal.SIGHUP):
        _signal.signal(_sig, lambda signum, frame: _early.append(signum))

from .commands import main  # noqa: E402

if _COMMAND:
    from ..core import critical

    critical.install(held=True)
    if _early:
        critical.record(_early[0])

__all__ = ["main"]
