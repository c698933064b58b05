"""Rendering on a Dask cluster (docs/spec.md §4, Big textures): an embedded local cluster of N
worker processes, or an existing scheduler by its address. Each task renders one square
tile (viewer.pipeline.bigtex.tiles) on its worker's backend (the headless GL context is made
once per worker process, by viewer.pipeline.choose's cache, or the numpy twin) and returns
its pixels; the writing process takes them in order with a bounded number in flight and
joins a row of tiles at a time. Before a GL render every worker is asked whether it makes a
context (probe): a render is all GL or all numpy twin, never a mix of the two's floats. A
UDIM tile's task writes its own file. Dask and distributed load only here.
"""

from __future__ import annotations

import contextlib
import logging
import os

import numpy as np

from ..core.model.checks import ParamError, TaskFailed, quoted
from ..gl.context import GLUnavailable
from .choose import choose
from . import picture as pictures

CONNECT_SECONDS = 10  # for a scheduler to answer, and for its first worker
IN_FLIGHT = 8  # tasks queued per worker: keeps it busy across the scheduler's round trips


def render_tile(scene, backend: str, gl: str, fast_path: str, raw: bool, tile: int | None,
                rect: tuple[int, int, int, int], progress=None) -> np.ndarray:
    """Pixels ``rect`` = (top, stop, left, end) of the picture (or raw values) of `scene`:
    the task each worker runs, bit-identical to the same pixels of an in-process render."""
    top, stop, left, end = rect
    with naming_worker():
        chosen = choose(backend, gl, fast_path)
        return np.concatenate([rows for _, rows in
                               pictures.bands(scene, chosen, raw, tile, progress,
                                              rows=(top, stop), cols=(left, end))])


@contextlib.contextmanager
def naming_worker():
    """On a worker, a task's failure names the worker: a GL backend it cannot make is a
    GLUnavailable (a task that lands on a worker without GL fails with that line, it does not
    hang), a refusal a ParamError of the same flag, anything else a TaskFailed with the
    cause's type and message — the one line the command prints. Off a worker, errors pass
    as they are."""
    try:
        yield
    except Exception as error:
        address = _worker_address()
        if address is None:
            raise
        if isinstance(error, GLUnavailable):
            raise GLUnavailable(f"worker {address}: {error}") from None
        if isinstance(error, ParamError):
            raise ParamError(error.flag, f"worker {address}: {error.detail}") from None
        raise TaskFailed(f"worker {address}: {type(error).__name__}: {error}") from None


def _worker_address() -> str | None:
    """The address of the Dask worker running this task, None off a worker."""
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return None


def gl_here(gl: str) -> str | None:
    """None where this process makes its headless GL context (kept for its tasks), else why
    not (one line): what every worker is asked before a GL render (probe)."""
    try:
        choose("gl", gl)
    except GLUnavailable as error:
        return str(error)
    return None


def probe(connected, gl: str) -> dict:
    """{worker address: why it has no GL} of the workers of `connected` that cannot make a
    GL context (empty where every one can). The question is a task pinned to each worker, not
    ``Client.run`` (the event loop's thread): a context is current in the thread that made
    it, and the worker keeps it for the tasks that follow in its task thread."""
    addresses = sorted(connected.scheduler_info(n_workers=-1)["workers"])
    futures = [connected.submit(gl_here, gl, workers=[address], allow_other_workers=False,
                                pure=False) for address in addresses]
    answers = connected.gather(futures)
    return {address: why for address, why in zip(addresses, answers) if why}


def resolve(connected, backend: str, gl: str, tell=None) -> str:
    """The backend the cluster's tasks use: ``numpy`` as named; ``gl`` where every worker
    makes a GL context, else ParamError (--backend) naming the first that cannot; ``auto``:
    gl, or the numpy twin for the whole render where any worker lacks GL (`tell` hears one
    line). A render never mixes the twin's float64 tiles into GL's."""
    if backend == "numpy":
        return backend
    workers = connected.scheduler_info(n_workers=-1)["workers"]
    threaded = sorted(address for address, worker in workers.items()
                      if worker.get("nthreads", 1) > 1)
    if threaded:  # one process's GL context is current in one thread: its tasks must share it
        raise ParamError("scheduler", f"worker {threaded[0]} runs "
                                      f"{workers[threaded[0]]['nthreads']} threads: GL needs "
                                      "one per worker (dask worker ADDRESS --nthreads 1)")
    missing = probe(connected, gl)
    if not missing:
        return "gl"
    address = next(iter(missing))
    if backend == "gl":
        raise ParamError("backend", f"gl: worker {address} has no OpenGL (give --backend "
                                    "numpy, or none: then every worker renders the twin)")
    if tell:
        tell(f"{len(missing)} of {workers_of(connected)} workers have no OpenGL (worker "
             f"{address}): the whole render uses the numpy twin")
    return "numpy"


@contextlib.contextmanager
def client(workers: int | None = None, scheduler: str | None = None):
    """A distributed.Client: of an embedded LocalCluster of `workers` processes (one thread
    each), or of the scheduler at `scheduler`; closed (the cluster too) on leaving."""
    import distributed

    if scheduler:
        try:
            connected = distributed.Client(scheduler, timeout=CONNECT_SECONDS)
        except (OSError, ValueError, TypeError) as error:
            raise ParamError("scheduler", f"cannot reach a Dask scheduler at "
                                          f"{quoted(scheduler)} ({error})") from None
        with connected:
            try:
                connected.wait_for_workers(1, timeout=CONNECT_SECONDS)
            except (TimeoutError, OSError):
                raise ParamError("scheduler", f"the Dask cluster at {quoted(scheduler)} has no "
                                              "workers (start some: dask worker ADDRESS)") from None
            yield connected
        return
    # CRITICAL: a worker whose heartbeat meets the scheduler already closed (SIGTERM, Ctrl-C)
    # logs that at ERROR with a traceback; a task's failure reaches the client as its error
    with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                  dashboard_address=":0", silence_logs=logging.CRITICAL,
                                  env=worker_env(workers)) as local, \
            distributed.Client(local) as connected:
        yield connected


def worker_env(workers: int) -> dict:
    """The environment of an embedded cluster's workers: llvmpipe's threads shared out,
    cores / workers each (LP_NUM_THREADS, unless set), so N workers do not run N × cores
    threads; a GPU driver ignores it."""
    if "LP_NUM_THREADS" in os.environ:
        return {}
    return {"LP_NUM_THREADS": str(max(1, (os.cpu_count() or 1) // workers))}


def workers_of(connected) -> int:
    """How many workers the client's cluster has now (at least 1)."""
    return max(1, len(connected.scheduler_info(n_workers=-1)["workers"]))


def ordered(connected, function, calls: list[tuple], progress=None):
    """``function(*call)`` for every call, on the cluster, yielded in order; at most
    IN_FLIGHT tasks per worker are queued or held. `progress` hears tiles done / tiles (and
    its ``tiles(done, total)``, where it has one). Leaving early (an error, Ctrl-C) cancels
    what is still queued."""
    window = IN_FLIGHT * workers_of(connected)
    futures, submitted, done = [], 0, 0
    try:
        for index in range(len(calls)):
            while submitted < len(calls) and submitted < index + window:
                futures.append(connected.submit(function, *calls[submitted], pure=False))
                submitted += 1
            result = futures[index].result()
            futures[index] = None  # the writer holds only what it has not written
            done += 1
            count(progress, done, len(calls))
            yield result
    finally:
        pending = [future for future in futures if future is not None and not future.done()]
        if pending:
            connected.cancel(pending)


def here(function, calls: list[tuple], progress=None):
    """``function(*call, told)`` for every call, in this process, yielded in order: as
    ordered's, `progress` hears tiles done / tiles (and its ``tiles(done, total)``), and
    within a call ``told`` passes on that call's own fraction as its share of the whole."""
    for done, call in enumerate(calls):
        told = (lambda f, d=done: count(progress, d, len(calls), (d + f) / len(calls))) \
            if progress else None
        result = function(*call, told)
        count(progress, done + 1, len(calls))
        yield result


def count(progress, done: int, total: int, fraction: float | None = None):
    """Tell `progress` the fraction done (`fraction`, else done / total) and, where it
    counts them (a ``tiles`` method, as the command's bar), the tiles done of total."""
    if progress is None:
        return
    if hasattr(progress, "tiles"):
        progress.tiles(done, total)
    progress(done / total if fraction is None else fraction)
