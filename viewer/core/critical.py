"""Stop signals (SIGINT, SIGTERM, SIGHUP) at any instant (docs/spec.md §5).

The command's handler only raises between Python statements of the main thread, where
unwinding is safe (temporary files go with their ``with`` blocks). Native work that must not
be unwound or interrupted — a module's initialisation (OpenImageIO's nanobind enums), a GL
context's creation, a shader's link — runs inside ``deferred()``: the signals are blocked in
the calling thread (``pthread_sigmask``; threads started there, llvmpipe's among them,
inherit the mask and never see one), a signal that arrives anyway is recorded, and it acts
as soon as the section ends. Standard library only.
"""

from __future__ import annotations

import signal
import threading

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived: unwinds like KeyboardInterrupt, so temporary files go."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


_state = {"depth": 0, "pending": None, "previous": None}


def stop(signum: int) -> BaseException:
    """The exception signal `signum` unwinds with: KeyboardInterrupt for SIGINT."""
    return KeyboardInterrupt() if signum == signal.SIGINT else Terminated(signum)


def _handler(signum, frame):
    if _state["depth"]:
        record(signum)
        return
    raise stop(signum)


def record(signum: int):
    """Keep signal `signum` for the end of the section (the first one kept wins)."""
    _state["pending"] = _state["pending"] or signum


def install(held: bool = False):
    """Route the stop signals to the handler (main thread only; idempotent). `held`: record
    them until ``release()`` (a command's imports, before it can act on one)."""
    if _state["previous"] is None:
        _state["previous"] = {sig: signal.signal(sig, _handler) for sig in STOP_SIGNALS}
    if held:
        _state["depth"] += 1


def held() -> bool:
    """Whether the handler is installed and holding the signals it receives."""
    return _state["previous"] is not None and _state["depth"] > 0


def release():
    """End what ``install(held=True)`` began; a signal recorded meanwhile acts now."""
    _state["depth"] = max(0, _state["depth"] - 1)
    _act()


def uninstall():
    """Give the stop signals back to the handlers ``install`` found."""
    previous, _state["previous"] = _state["previous"], None
    _state["depth"], _state["pending"] = 0, None
    for sig, handler in (previous or {}).items():
        signal.signal(sig, handler)


def _act():
    if not _state["depth"] and _state["pending"]:
        signum, _state["pending"] = _state["pending"], None
        raise stop(signum)


class deferred:
    """``with deferred():`` runs its body with the stop signals blocked and recorded; the
    first one that arrived acts when the outermost section ends. Outside the main thread it
    only blocks them in that thread."""

    __slots__ = ("mask", "main")

    def __enter__(self):
        self.main = threading.current_thread() is threading.main_thread()
        self.mask = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
        if self.main:
            _state["depth"] += 1
        return self

    def __exit__(self, *exc):
        if self.main:
            _state["depth"] -= 1
        signal.pthread_sigmask(signal.SIG_SETMASK, self.mask)  # a blocked one is handled here
        if self.main:
            _act()
        return False
