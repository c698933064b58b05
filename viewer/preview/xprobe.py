"""Whether the X server that DISPLAY names answers, asked before GLFW starts (which would only
fail an assert in imgui-bundle or wait forever). A connection, the X protocol's 12-byte setup
request and the first byte of the server's reply (0 failed, 1 success, 2 authenticate: any is
an answer), each with a timeout, so that a socket that accepts and never answers is no X
server; no X library. Imports nothing of the project.
"""

from __future__ import annotations

import os
import socket
import stat

PROBE_SECONDS = 2.0  # how long an X server may take to accept the connection, and to reply
X_TCP_BASE = 6000    # display N listens on TCP port 6000 + N
# the connection setup: byte order 'l' (little-endian), protocol 11.0, no authorisation
SETUP_REQUEST = b"l\0" + (11).to_bytes(2, "little") + bytes(8)


def x_server_answers(display: str, timeout: float = PROBE_SECONDS) -> bool:
    """True when an X server answers at the X display `display` (``:N``, ``:N.S``,
    ``unix:N``, ``host:N``); False for a name of no such form (``nonsense``, ``:abc``); True
    for a socket path's form (``/path/to/socket:0``: GLFW decides)."""
    host, colon, rest = display.rpartition(":")
    number = rest.split(".", 1)[0]
    if "/" in host:
        return True
    if not colon or not (number.isascii() and number.isdigit()):
        return False
    if host in ("", "unix"):
        path = f"/tmp/.X11-unix/X{number}"
        return any(_connects(socket.AF_UNIX, address, timeout) for address in ("\0" + path, path))
    return _connects(socket.AF_INET6 if ":" in host else socket.AF_INET,
                     (host.strip("[]"), X_TCP_BASE + int(number)), timeout)


def wayland_socket_exists(name: str) -> bool:
    """Whether WAYLAND_DISPLAY `name` (a path, or a name in XDG_RUNTIME_DIR) is a socket."""
    folder = os.environ.get("XDG_RUNTIME_DIR", "")
    path = name if name.startswith("/") else os.path.join(folder, name)
    try:
        return stat.S_ISSOCK(os.stat(path).st_mode) if folder or name.startswith("/") else False
    except OSError:
        return False


def _connects(family, address, timeout: float) -> bool:
    try:
        with socket.socket(family, socket.SOCK_STREAM) as probe:
            probe.settimeout(timeout)  # for the connection, the request and the reply each
            probe.connect(address)
            probe.sendall(SETUP_REQUEST)
            return probe.recv(1)[:1] in (b"\0", b"\1", b"\2")
    except OSError:  # refused, no such socket, or the timeout passed
        return False
