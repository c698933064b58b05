"""Rendering on a Dask cluster (docs/spec.md §4, Big textures): an embedded local cluster of N
worker processes, or an existing scheduler by its address. Each task renders one strip of
rows on its worker's backend (the headless GL context is made once per worker process, by
viewer.pipeline.choose's cache, or the numpy twin) and returns its pixels; the writing
process takes them in order with a bounded number in flight, so its memory holds a few
strips. A UDIM tile's task writes its own file. Dask and distributed load only here.
"""

from __future__ import annotations

import contextlib
import logging
import os

import numpy as np

from ..core.model.checks import ParamError, quoted
from .choose import choose
from . import picture as pictures

CONNECT_SECONDS = 10  # for a scheduler to answer, and for its first worker
IN_FLIGHT = 2  # tasks queued per worker: keeps every worker busy, bounds the writer's memory


def render_strip(scene, backend: str, gl: str, fast_path: str, raw: bool,
                 tile: int | None, first: int, stop: int) -> np.ndarray:
    """Rows first … stop − 1 of the picture (or raw values) of `scene`: the task each worker
    runs, bit-identical to the same rows of an in-process render."""
    chosen = choose(backend, gl, fast_path)
    return np.concatenate([rows for _, rows in
                           pictures.bands(scene, chosen, raw, tile, rows=(first, stop))])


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
    IN_FLIGHT tasks per worker are queued or held. `progress` hears tiles done / tiles.
    Leaving early (an error, Ctrl-C) cancels what is still queued."""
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
            if progress:
                progress(done / len(calls))
            yield result
    finally:
        pending = [future for future in futures if future is not None and not future.done()]
        if pending:
            connected.cancel(pending)
