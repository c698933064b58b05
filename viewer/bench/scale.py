"""``gabor bench --scale``: big textures (docs/spec.md §4). An N² export of raw noise to EXR in
this process and on an embedded Dask cluster of 2 workers (its start timed apart), the
writer's rate into a tiled EXR (strips already in memory, so the time is the writer's), and
the bytes one task moves (its call there, its pixels back)."""

from __future__ import annotations

import json
import os
import pickle
import tempfile
import time

import numpy as np

from ..api import export
from ..core.model.params import GaborParams
from ..core.model.scene import Scene
from ..io.atomic import Reservation
from ..io.images import Output
from ..io.texture import write_mipmap
from ..pipeline import bigtex
from ..pipeline.choose import headless

SCALE_SIZE = 8192
SCALE_WORKERS = 2


def scale_case(size: int = SCALE_SIZE, workers: int = SCALE_WORKERS, gl: str = "auto") -> dict:
    """Seconds of the in-process and the distributed export, their ratio, the writer's MB/s
    into a tiled EXR, and the bytes per task, for an N² raw noise export."""
    import logging

    import distributed

    from ..pipeline import cluster

    scene = Scene(params=GaborParams(), width=size, height=size)
    renderer = headless(gl).renderer.info["renderer"]
    with tempfile.TemporaryDirectory() as folder:
        here, there = os.path.join(folder, "here.exr"), os.path.join(folder, "there.exr")
        start = time.perf_counter()
        export(scene, Output(here, raw=True), "gl", gl)
        in_process = time.perf_counter() - start
        start = time.perf_counter()
        with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                      dashboard_address=":0", silence_logs=logging.ERROR,
                                      env=cluster.worker_env(workers)) as local:
            with distributed.Client(local) as connected:  # each worker's GL context, made in
                addresses = connected.scheduler_info(n_workers=-1)["workers"]  # its task thread
                connected.gather([connected.submit(_warm, gl, workers=[address], pure=False)
                                  for address in addresses])
            started = time.perf_counter() - start
            begin = time.perf_counter()
            export(scene, Output(there, raw=True), "gl", gl, scheduler=local.scheduler_address)
            spread = time.perf_counter() - begin
        identical = _same_bytes(here, there)
        writer = _writer_rate(size, os.path.join(folder, "tiled.exr"))
    first, stop = bigtex.strips(size)[0]
    call = (scene, "gl", gl, "auto", True, None, first, stop)
    return {"size": size, "workers": workers, "renderer": renderer,
            "in_process_s": round(in_process, 2), "cluster_start_s": round(started, 2),
            "distributed_s": round(spread, 2),
            "speedup": round(in_process / spread, 2), "identical": identical,
            "writer_mb_per_s": round(writer, 1), "task_rows": stop - first,
            "bytes_to_worker": len(pickle.dumps(call)),
            "bytes_from_worker": (stop - first) * size * 4,
            "cpus": os.cpu_count()}


def _warm(gl: str) -> str:
    """Make this worker's headless GL context; its renderer's name."""
    return headless(gl).renderer.info["renderer"]


def _same_bytes(a: str, b: str) -> bool:
    with open(a, "rb") as left, open(b, "rb") as right:
        while True:
            x, y = left.read(1 << 24), right.read(1 << 24)
            if x != y:
                return False
            if not x:
                return True


def _writer_rate(size: int, path: str) -> float:
    """MB/s of write_mipmap's base level: strips of a ready array, tiled 64², no compression."""
    scene = Scene(width=size, height=size)
    strip = np.random.default_rng(0).standard_normal((bigtex.TASK_ROWS, size)).astype(np.float32)
    bands = ((first, strip[:stop - first]) for first, stop in bigtex.strips(size))
    start = time.perf_counter()
    with Reservation(path) as reservation:
        write_mipmap(Output(path, raw=True), [(scene, (size, size), bands)], reservation, False)
    return size * size * 4 / 1e6 / (time.perf_counter() - start)


def run_scale_bench(json_output: bool = False, gl: str = "auto", size: int = SCALE_SIZE) -> int:
    case = scale_case(size, gl=gl)
    if json_output:
        print(json.dumps(case, indent=1))
        return 0
    print(f"big textures, {size}² raw noise to EXR ({case['renderer']}, {case['cpus']} CPUs)")
    print(f"in process        {case['in_process_s']:>8} s")
    print(f"{case['workers']} Dask workers    {case['distributed_s']:>8} s  (cluster start "
          f"{case['cluster_start_s']} s apart)  speed-up {case['speedup']}×, "
          f"bytes identical: {case['identical']}")
    print(f"writer, tiled EXR {case['writer_mb_per_s']:>8} MB/s")
    print(f"per task          {case['task_rows']} rows: {case['bytes_to_worker']} B there, "
          f"{case['bytes_from_worker']} B back")
    return 0
