"""``gabor bench --scale``: big textures (docs/spec.md §4). An N² export of raw noise to EXR in
this process and on an embedded Dask cluster of 2 workers (its start timed apart), the
writer's rate into a tiled EXR (rows of tiles already in memory, so the time is the
writer's), the bytes one task moves (its call there, its pixels back), and the peak memory
of the writing process and of a worker for a wide image (16384 × 512) on the cluster."""

from __future__ import annotations

import dataclasses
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
SCALE_TILES = (512, 256)  # the default task side first, then the one weighed against it
WIDE = (16384, 512)  # the memory case: wider than tall, so a strip of rows would be 16384 wide


def scale_case(size: int = SCALE_SIZE, workers: int = SCALE_WORKERS, gl: str = "auto",
               tiles: tuple[int, ...] = SCALE_TILES) -> dict:
    """Seconds of the in-process and the distributed export (in square tasks of each side of
    `tiles`, the first the default), their ratio, how busy the workers were (their tasks'
    compute time over workers × wall time), the writer's MB/s into a tiled EXR, and the
    bytes per task, for an N² raw noise export."""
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
                                      dashboard_address=":0", silence_logs=logging.CRITICAL,
                                      env=cluster.worker_env(workers)) as local:
            with distributed.Client(local) as connected:  # each worker's GL context, made in
                addresses = connected.scheduler_info(n_workers=-1)["workers"]  # its task thread
                connected.gather([connected.submit(_warm, gl, workers=[address], pure=False)
                                  for address in addresses])
                started = time.perf_counter() - start
                by_tile = {}
                for tile in tiles:
                    with distributed.get_task_stream(client=connected) as stream:
                        begin = time.perf_counter()
                        export(scene, Output(there, raw=True), "gl", gl, tile,
                               scheduler=local.scheduler_address)
                        seconds = time.perf_counter() - begin
                    computing = sum(part["stop"] - part["start"] for task in stream.data
                                    for part in task["startstops"] if part["action"] == "compute")
                    by_tile[tile] = {"seconds": round(seconds, 2),
                                     "busy": round(computing / (workers * seconds), 2),
                                     "identical": _same_bytes(here, there)}
        spread, identical = by_tile[tiles[0]]["seconds"], by_tile[tiles[0]]["identical"]
        writer = _writer_rate(size, os.path.join(folder, "tiled.exr"))
    rect = bigtex.tiles(size, size)[0]
    call = (scene, "gl", gl, "auto", True, None, rect)
    return {"size": size, "workers": workers, "renderer": renderer,
            "in_process_s": round(in_process, 2), "cluster_start_s": round(started, 2),
            "distributed_s": round(spread, 2),
            "speedup": round(in_process / spread, 2), "identical": identical,
            "tiles": {str(tile): {**case, "speedup": round(in_process / case["seconds"], 2)}
                      for tile, case in by_tile.items()},
            "writer_mb_per_s": round(writer, 1), "task_side": rect[1] - rect[0],
            "bytes_to_worker": len(pickle.dumps(call)),
            "bytes_from_worker": (rect[1] - rect[0]) * (rect[3] - rect[2]) * 4,
            "cpus": os.cpu_count(), "load": round(os.getloadavg()[0], 1)}


def memory_case(size: tuple[int, int] = WIDE, workers: int = SCALE_WORKERS,
                gl: str = "auto") -> dict:
    """Peak resident memory (MB) of the writing process and of the busiest worker while a
    W × H raw noise export runs on an embedded cluster: each process's peak is reset first
    (Linux's clear_refs), once a 64² export of the same scene has made the workers' GL
    contexts and programs and loaded the writer's libraries, so the figure is what the render
    adds to a warm process; its resident size then is given too."""
    import logging

    import distributed

    from ..pipeline import cluster

    scene = Scene(params=GaborParams(), width=size[0], height=size[1])
    with tempfile.TemporaryDirectory() as folder, \
            distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                     dashboard_address=":0", silence_logs=logging.CRITICAL,
                                     env=cluster.worker_env(workers)) as local, \
            distributed.Client(local) as connected:
        small = dataclasses.replace(scene, width=64, height=64)
        for address in connected.scheduler_info(n_workers=-1)["workers"]:
            connected.submit(cluster.render_tile, small, "gl", gl, "auto", True, None,
                             (0, 64, 0, 64), workers=[address], pure=False).result()
        export(small, Output(os.path.join(folder, "small.exr"), raw=True), "gl", gl,
               scheduler=local.scheduler_address)
        warm = connected.run(_reset_peak)
        here = _reset_peak()
        export(scene, Output(os.path.join(folder, "wide.exr"), raw=True), "gl", gl,
               scheduler=local.scheduler_address)
        writer = _peak() - here
        peaks = {address: _peak_of(connected, address) - warm[address] for address in warm}
    busiest = max(peaks, key=peaks.get)
    return {"width": size[0], "height": size[1], "workers": workers,
            "writer_added_mb": round(writer, 1), "writer_warm_mb": round(here, 1),
            "worker_added_mb": round(peaks[busiest], 1),
            "worker_warm_mb": round(warm[busiest], 1),
            "row_of_tiles_mb": round(bigtex.TASK_TILE * size[0] * 4 / 1e6, 1),
            "tile_mb": round(bigtex.TASK_TILE ** 2 * 4 / 1e6, 2)}


def _reset_peak() -> float:
    """Reset this process's peak resident size to its present one (MB)."""
    with open("/proc/self/clear_refs", "w") as refs:
        refs.write("5")
    return _status("VmRSS")


def _peak() -> float:
    """This process's peak resident size since the last reset (MB)."""
    return _status("VmHWM")


def _peak_of(connected, address: str) -> float:
    return connected.run(_peak, workers=[address])[address]


def _status(key: str) -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024
    return float("nan")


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
    """MB/s of write_mipmap's base level: rows of tiles of a ready array, tiled 64², no
    compression."""
    scene = Scene(width=size, height=size)
    side = bigtex.TASK_TILE
    row = np.random.default_rng(0).standard_normal((side, size)).astype(np.float32)
    bands = ((top, row[:min(side, size - top)]) for top in range(0, size, side))
    start = time.perf_counter()
    with Reservation(path) as reservation:
        write_mipmap(Output(path, raw=True), [(scene, (size, size), bands)], reservation, False)
    return size * size * 4 / 1e6 / (time.perf_counter() - start)


def run_scale_bench(json_output: bool = False, gl: str = "auto", size: int = SCALE_SIZE) -> int:
    case = scale_case(size, gl=gl)
    memory = memory_case(gl=gl)
    if json_output:
        print(json.dumps({**case, "memory": memory}, indent=1))
        return 0
    print(f"big textures, {size}² raw noise to EXR ({case['renderer']}, {case['cpus']} CPUs)")
    print(f"in process        {case['in_process_s']:>8} s")
    print(f"{case['workers']} Dask workers    {case['distributed_s']:>8} s  (cluster start "
          f"{case['cluster_start_s']} s apart)  speed-up {case['speedup']}×, "
          f"bytes identical: {case['identical']}")
    for tile, timed in case["tiles"].items():
        print(f"  --tile {tile:<4}      {timed['seconds']:>8} s  speed-up {timed['speedup']}×, "
              f"workers busy {timed['busy']:.0%}, bytes identical: {timed['identical']}")
    print(f"writer, tiled EXR {case['writer_mb_per_s']:>8} MB/s")
    print(f"per task          a {case['task_side']}² tile: {case['bytes_to_worker']} B there, "
          f"{case['bytes_from_worker']} B back (load average {case['load']})")
    print(f"peak memory, {memory['width']}×{memory['height']} on {memory['workers']} workers: "
          f"writer +{memory['writer_added_mb']} MB (warm {memory['writer_warm_mb']} MB; a row "
          f"of tiles is {memory['row_of_tiles_mb']} MB), a worker +"
          f"{memory['worker_added_mb']} MB (warm {memory['worker_warm_mb']} MB; a tile is "
          f"{memory['tile_mb']} MB)")
    return 0
