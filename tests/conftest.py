"""Shared fixtures: one GL renderer per session, and a runner for the `gabor` command."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def gl():
    """The EGL renderer, shared by all tests (OSMesa runs in subprocesses only)."""
    from viewer.api import gl_renderer

    return gl_renderer("egl")


def osmesa_available() -> bool:
    import ctypes.util

    return ctypes.util.find_library("OSMesa") is not None


def run_gabor(*args, env=None, timeout=120, cwd=None) -> subprocess.CompletedProcess:
    """Run `gabor ARGS…` in a subprocess; returns the completed process (text output)."""
    full_env = {**os.environ, **(env or {})}
    return subprocess.run([sys.executable, "-m", "viewer.cli", *map(str, args)],
                          capture_output=True, text=True, env=full_env, timeout=timeout,
                          cwd=cwd)
