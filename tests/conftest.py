"""Shared fixtures: one GL renderer per session, and a runner for the `gabor` command."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

# One BLAS thread, for this process and the gabor commands it starts (set before numpy is
# first imported). OpenBLAS's threads spin while the other core is busy (llvmpipe, another
# process), which makes the fit's small float32 matrix products (viewer.core.fit.decompose)
# several times slower on a loaded machine; on an idle one a second thread gains nothing.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity, which a container's cpuset sets;
    os.cpu_count() counts the host's)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


# Under pytest-xdist (make test: -n auto) each worker's llvmpipe gets its share of the cores,
# for its own draws and the gabor commands it starts, so that the workers' draws do not
# oversubscribe the machine (set before the first GL context).
if "PYTEST_XDIST_WORKER_COUNT" in os.environ:
    os.environ.setdefault("LP_NUM_THREADS", str(max(1, usable_cores() //
                                                    int(os.environ["PYTEST_XDIST_WORKER_COUNT"]))))

import pytest  # noqa: E402


def pytest_xdist_auto_num_workers(config):
    """`-n auto`: one worker per usable core (xdist's own count ignores the CPU affinity)."""
    return usable_cores()


# Module fixtures that take half a second or more (Blender, Cycles, a Dask cluster, renders shared
# by several tests): under `--dist loadgroup` the tests that use one run on one worker, which
# makes the fixture once rather than once per worker.
SHARED_FIXTURES = {"test_blender": {"blender_renders"}, "test_osl": {"cycles"},
                   "test_cli": {"twice"}, "test_mesh_render": {"sphere_samples"},
                   "test_bigtex": {"mipmapped", "cluster"}, "test_wgsl": {"device"},
                   "test_fit_cli": {"fitted"}, "test_safety_files": {"sizes"},
                   "test_materialx": {"library"}}


def pytest_collection_modifyitems(items):
    for item in items:
        module = getattr(item, "module", None)
        shared = SHARED_FIXTURES.get(module.__name__ if module else "", set())
        if shared & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.xdist_group(item.module.__name__))


REPO = Path(__file__).resolve().parent.parent

# A suite started in the background of a non-interactive shell (`cmd &`, nohup) inherits
# SIGINT ignored, and so would every gabor it starts: the Ctrl-C tests would then wait for a
# render that never hears the signal. Catch it again here; exec gives the children SIG_DFL,
# under which Python installs its KeyboardInterrupt handler.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope="session")
def gl():
    """The EGL renderer, shared by all tests (OSMesa runs in subprocesses only)."""
    from viewer.pipeline.choose import headless

    return headless("egl").renderer


def osmesa_available() -> bool:
    from viewer.gl.context import availability

    return availability("osmesa").available


def run_gabor(*args, env=None, timeout=120, cwd=None) -> subprocess.CompletedProcess:
    """Run `gabor ARGS…` in a subprocess; returns the completed process (text output)."""
    full_env = {**os.environ, "PYTHONPATH": str(REPO), **(env or {})}
    return subprocess.run([sys.executable, "-m", "viewer.cli", *map(str, args)],
                          capture_output=True, text=True, env=full_env, timeout=timeout,
                          cwd=cwd)


def gabor_here(*args) -> subprocess.CompletedProcess:
    """`gabor ARGS…` in this process (viewer.cli.commands: the same parser, commands and error
    lines), for tests of what a command makes rather than of the process; its exit status,
    stdout and stderr as run_gabor gives them, without a new interpreter's start-up (~0.25 s).
    The render shares the process's one headless GL context, so never with --gl osmesa."""
    import contextlib
    import io

    from viewer import cli

    argv = [str(a) for a in args]
    assert "osmesa" not in argv, "OSMesa runs in a subprocess only (one GL dispatch per process)"
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(argv)
        except SystemExit as stop:  # argparse's --help and its own exits
            code = stop.code if isinstance(stop.code, int) else int(stop.code is not None)
    return subprocess.CompletedProcess(["gabor", *argv], code, out.getvalue(), err.getvalue())


def run_probe(gl, tmp_path, source: str, size: tuple[int, int], **uniforms):
    """Draw a probe fragment program (may #include the snippets) over `size` = (W, H) pixels.

    Returns its RGBA32F output, shape (H, W, 4), row 0 = the bottom row (gl_FragCoord.y 0.5).
    """
    import numpy as np
    from viewer.gl.quad import FullscreenPass, Target

    frag = tmp_path / "probe.frag"
    frag.write_text(source)
    probe = FullscreenPass(gl.ctx, frag)
    for name, value in uniforms.items():
        probe.program[name] = value
    target = Target(gl.ctx, size)
    try:
        probe.draw((0, 0, *size), target.framebuffer)
        data = target.read((0, 0, *size))
    finally:
        target.release()
        probe.release()
    return np.frombuffer(data, np.float32).reshape(size[1], size[0], 4)


def pairwise(rows, columns, cycled) -> list[tuple]:
    """Cases for a three-factor check: every (row, column) pair once, with the third factor's
    value at (i, j) cycled[(i + j) mod n], so each value of `cycled` also meets every row and
    every column (all pairs of the full grid, in len(rows)·len(columns) cases rather than
    that times len(cycled)). Needs n ≤ len(rows) and n ≤ len(columns)."""
    n = len(cycled)
    assert n <= len(rows) and n <= len(columns), "too few rows or columns to meet every value"
    return [(row, cycled[(i + j) % n], column)
            for i, row in enumerate(rows) for j, column in enumerate(columns)]


def coarse(params):
    """`params` (GaborParams) 4× larger in noise px (a, F0, the band and the atoms / 4): at
    zoom 1/4 the same frequencies per output px, where the pixel filter damps them by a
    visible share."""
    values = params.to_dict()
    for key in ("a", "F0", "F0_min", "F0_max"):
        if key in values:
            values[key] /= 4.0
    if params.spectrum_table:
        values["atoms"] = [(fx / 4.0, fy / 4.0, w) for fx, fy, w in params.atoms]
    return type(params)(**values)


def level_ratios(measured, levels, closed=None) -> tuple[float, list[float]]:
    """Spectrum checks: Σ measured / Σ levels over the region above 10 % of the peak of
    `closed` (default `levels`), and in four groups of that region of equal bin count,
    ordered by `closed` from the lowest (the region's edges) up. `levels` is what the
    measurement expects (for a periodogram: spectrum.expected_periodogram, which models the
    truncated kernels and the finite window), `closed` the untruncated spectrum.

    A single periodogram bin has a standard deviation equal to its mean, so pooled estimates
    are compared over regions, never bin by bin.
    """
    import numpy as np

    closed = levels if closed is None else closed
    region = closed > 0.1 * closed.max()
    groups = np.digitize(closed, np.quantile(closed[region], [0.25, 0.5, 0.75]))
    parts = [region & (groups == group) for group in range(4)]
    assert min(part.sum() for part in parts) >= 80
    total = measured[region].sum() / levels[region].sum()
    return total, [measured[part].sum() / levels[part].sum() for part in parts]


@pytest.fixture(autouse=True)
def no_gl_errors(request):
    """Every test leaves the process's GL context without an error pending, and starts so.

    Covers the tests that draw through the `gl` fixture or through viewer.api's headless
    backend (one context per process, viewer.pipeline.choose.headless); made current to be
    read (a test's own context may be current), it stays current for the next test.
    """
    def errors() -> list[str]:  # reading ctx.error clears it: read each context once
        from viewer.gl.context import current
        from viewer.pipeline import choose

        found = [(name, current(b.renderer.ctx).error) for name, b in choose._headless.items()]
        return [f"{name}: {error}" for name, error in found if error != "GL_NO_ERROR"]

    if "gl" in request.fixturenames:
        request.getfixturevalue("gl")
    before = errors()
    assert not before, f"GL error pending before the test: {before}"
    yield
    after = errors()
    assert not after, f"GL error left by the test: {after}"
