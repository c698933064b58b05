"""Whether the X server that DISPLAY names answers, asked before GLFW starts (which would only
fail an assert in imgui-bundle). A short connection attempt; no X library. Imports nothing of
the project.
"""

from __future__ import annotations

import socket

PROBE_SECONDS = 2.0  # how long a remote X server may take to accept the connection
X_TCP_BASE = 6000    # display N listens on TCP port 6000 + N


def x_server_answers(display: str, timeout: float = PROBE_SECONDS) -> bool:
    """True when something accepts a connection at the X display `display` (``:N``,
    ``:N.S``, ``unix:N``, ``host:N``); True too for forms this does not know (GLFW decides)."""
    host, _, rest = display.rpartition(":")
    number = rest.split(".", 1)[0]
    if not number.isdigit() or "/" in host:
        return True
    if host in ("", "unix"):
        path = f"/tmp/.X11-unix/X{number}"
        return any(_connects(socket.AF_UNIX, address, timeout) for address in ("\0" + path, path))
    return _connects(socket.AF_INET6 if ":" in host else socket.AF_INET,
                     (host.strip("[]"), X_TCP_BASE + int(number)), timeout)


def _connects(family, address, timeout: float) -> bool:
    try:
        with socket.socket(family, socket.SOCK_STREAM) as probe:
            probe.settimeout(timeout)
            probe.connect(address)
        return True
    except OSError:
        return False
