"""Big textures (docs/spec.md §4): MIP-mapped files whose levels are the filtered noise at their
own pixel (against the supersampled truth), read by OpenImageIO's TextureSystem; UDIM sets
that are one noise; renders on a Dask cluster byte-identical to the in-process ones, also
when a worker is killed; signals leave nothing behind."""

from __future__ import annotations

import dataclasses
import math
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import REPO, gabor_here
from viewer.api import export, render_scene
from viewer.core.model.params import GaborParams
from viewer.core.model.scene import Scene
from viewer.io.images import Output
from viewer.pipeline import bigtex

TRUTH_RMS = 0.03  # RMS(level − truth) / σ, the bound
P = GaborParams(a=0.05, F0=0.0625, seed=5)
BASE = Scene(params=P, width=64, height=64, zoom=1.0, filter=True, center=(9.0, -4.0))


def oiio():
    import OpenImageIO

    return OpenImageIO


def levels_of(path) -> list[np.ndarray]:
    """Every MIP level of a file, H×W float32."""
    image = oiio().ImageInput.open(str(path))
    out, level = [], 0
    while image.seek_subimage(0, level):
        out.append(image.read_image(format="float")[:, :, 0])
        level += 1
    image.close()
    return out


def truth(scene: Scene, n: int = 7, margin: int = 3) -> np.ndarray:
    """The unfiltered noise n×n per pixel of `scene` (with a margin of `margin` pixels),
    convolved with the same Gaussian pixel filter and sampled at the pixel centres."""
    fine = dataclasses.replace(scene, filter=False, width=(scene.width + 2 * margin) * n,
                               height=(scene.height + 2 * margin) * n, zoom=scene.zoom * n)
    values = render_scene(fine, "gl").astype(np.float64)
    k = np.arange(-4 * n, 4 * n + 1)
    taps = np.exp(-0.5 * (k / (scene.filter_width * n)) ** 2)
    taps /= taps.sum()
    rows = np.apply_along_axis(lambda r: np.convolve(r, taps, "same"), 1, values)
    both = np.apply_along_axis(lambda c: np.convolve(c, taps, "same"), 0, rows)
    centres = margin * n + n // 2 + np.arange(scene.height) * n
    columns = margin * n + n // 2 + np.arange(scene.width) * n
    return both[np.ix_(centres, columns)]


@pytest.fixture(scope="module")
def mipmapped(tmp_path_factory, gl):
    path = tmp_path_factory.mktemp("mip") / "noise.exr"
    export(BASE, Output(path, raw=True), "gl", mipmap=True)
    return path


def test_levels_are_the_filtered_noise_at_their_own_pixel(mipmapped):
    levels = levels_of(mipmapped)
    assert [level.shape for level in levels] == [(64 >> k, 64 >> k) for k in range(7)]
    scenes = [dataclasses.replace(BASE, width=64 >> k, height=64 >> k, zoom=BASE.zoom / 2**k)
              for k in range(3)]  # the definition, independent of bigtex
    for k in (1, 2):
        level = levels[k].astype(np.float64)
        expected = truth(scenes[k])
        rms = math.sqrt(np.mean((level - expected) ** 2)) / P.sigma
        assert rms <= TRUTH_RMS, f"level {k}: {rms:.4f} σ from the truth"
        assert np.array_equal(levels[k], render_scene(scenes[k], "gl"))  # rendered, not reduced
    box = levels[0].reshape(32, 2, 32, 2).mean(axis=(1, 3))  # what maketx would have made
    assert math.sqrt(np.mean((box - truth(scenes[1])) ** 2)) / P.sigma > TRUTH_RMS


def test_odd_sizes_round_up_to_one_pixel():
    assert bigtex.mip_levels(dataclasses.replace(BASE, width=100, height=60))[-1].size == (1, 1)
    from viewer.io.texture import mip_sizes

    assert mip_sizes(100, 60) == [(100, 60), (50, 30), (25, 15), (13, 8), (7, 4), (4, 2),
                                  (2, 1), (1, 1)]


def test_texture_system_reads_the_levels(mipmapped):
    """The TextureSystem, asked for one level without interpolation, returns its texels; the
    file says what a texture system needs (oiiotool --info -v)."""
    OpenImageIO = oiio()
    levels = levels_of(mipmapped)
    system = OpenImageIO.TextureSystem()
    options = OpenImageIO.TextureOpt()
    options.mipmode = OpenImageIO.MipMode.OneLevel
    options.interpmode = OpenImageIO.InterpMode.Closest
    for k in (0, 2):
        texel = 1.0 / (64 >> k)
        row, col = 3, 5
        s, t = (col + 0.5) * texel, (row + 0.5) * texel
        got = system.texture(str(mipmapped), options, s, t, texel, 0, 0, texel, 1)[0]
        assert got == pytest.approx(levels[k][row, col], abs=1e-6)
    tool = os.path.join(os.path.dirname(OpenImageIO.__file__), "bin", "oiiotool")
    info = subprocess.run([tool, "--info", "-v", str(mipmapped)], capture_output=True,
                          text=True).stdout
    assert "MIP-map levels: 64x64 32x32 16x16 8x8 4x4 2x2 1x1" in info
    assert 'textureformat: "Plain Texture"' in info and "tile size: 64 x 64" in info
    assert 'wrapmodes: "black,black"' in info and "gabor:params" in info


MAKETX_ONLY = {  # what maketx writes and a --mipmap file leaves out, on purpose
    "oiio:SHA-1", "oiio:AverageColor",  # of the pixels: our header is written before them
    "DateTime", "Exif:ImageHistory",  # a timestamp and a history: the file is deterministic
}


def test_the_texture_attributes_are_those_maketx_writes(tmp_path, gl):
    """maketx, given our base level, writes the same texture attributes (tile size, format,
    wrap modes, fovcot, levels) but its pixels' hash and average and its history; its levels
    ≥ 1 are reduced from the base, ours rendered."""
    OpenImageIO = oiio()
    scene = dataclasses.replace(BASE, width=128, height=64, tileable=True)
    ours, base, theirs = (tmp_path / name for name in ("ours.exr", "base.exr", "tx.exr"))
    export(scene, Output(ours, raw=True), "gl", mipmap=True)
    export(scene, Output(base, raw=True), "gl")
    tool = os.path.join(os.path.dirname(OpenImageIO.__file__), "bin", "maketx")
    subprocess.run([tool, "--wrap", "periodic", "--compression", "none", "--tile", "64", "64",
                    str(base), "-o", str(theirs)], check=True, capture_output=True)

    def attributes(path):
        image = OpenImageIO.ImageInput.open(str(path))
        spec, count = image.spec(), image.spec().get_int_attribute("oiio:miplevels")
        image.close()
        return {a.name: a.value for a in spec.extra_attribs}, (spec.tile_width, count)

    (mine, layout), (made, tx_layout) = attributes(ours), attributes(theirs)
    assert layout == tx_layout == (64, 8)
    assert set(made) - set(mine) == MAKETX_ONLY
    for name in ("textureformat", "wrapmodes", "fovcot", "compression", "oiio:ColorSpace"):
        assert mine[name] == made[name], name
    levels, reduced = levels_of(ours), levels_of(theirs)
    assert np.array_equal(levels[0], reduced[0]) and not np.array_equal(levels[1], reduced[1])


def test_periodic_levels_continue_across_their_edges(tmp_path, gl):
    scene = dataclasses.replace(BASE, tileable=True)
    path = tmp_path / "p.tif"
    export(scene, Output(path, raw=True), "gl", mipmap=True)
    image = oiio().ImageInput.open(str(path))
    assert image.spec().get_string_attribute("wrapmodes") == "periodic,periodic"
    image.close()
    levels = levels_of(path)
    assert len(levels) == 7  # TIFF: its levels are subimages
    for k in (1, 3):
        level_scene = dataclasses.replace(scene, width=64 >> k, height=64 >> k,
                                          zoom=scene.zoom / 2**k)
        k_px = 4 >> (k // 2)
        moved = dataclasses.replace(level_scene, center=(scene.center[0] + k_px / level_scene.zoom,
                                                          scene.center[1]))
        right = render_scene(moved, "gl")
        assert np.abs(right[:, -k_px:] - levels[k][:, :k_px]).max() <= 2e-5 * P.sigma


def test_a_failed_mipmap_write_leaves_the_old_file(tmp_path, gl, monkeypatch):
    from viewer.io import texture

    target = tmp_path / "t.exr"
    target.write_bytes(b"old")

    original = texture.tile_rows

    def broken(bands, rows):
        yield next(original(bands, rows))
        raise OSError("disk on fire")

    monkeypatch.setattr(texture, "tile_rows", broken)
    with pytest.raises(OSError, match="disk on fire"):
        export(BASE, Output(target, raw=True), "gl", mipmap=True)
    assert target.read_bytes() == b"old" and os.listdir(tmp_path) == ["t.exr"]


@pytest.mark.parametrize("tileable", [False, True])
def test_udim_tiles_are_one_noise(tmp_path, gl, tileable):
    scene = dataclasses.replace(BASE, filter=False, width=32, height=24, tileable=tileable)
    export(scene, Output(tmp_path / "set.exr", raw=True), "gl", udim=(2, 2))
    names = sorted(os.listdir(tmp_path))
    assert names == ["set.1001.exr", "set.1002.exr", "set.1011.exr", "set.1012.exr"]
    tiles = {name: levels_of(tmp_path / name)[0] for name in names}
    mosaic = np.vstack([np.hstack([tiles["set.1011.exr"], tiles["set.1012.exr"]]),  # v up
                        np.hstack([tiles["set.1001.exr"], tiles["set.1002.exr"]])])
    whole = render_scene(dataclasses.replace(scene, width=64, height=48), "gl")
    assert np.abs(mosaic - whole).max() <= 2e-5 * P.sigma  # seamless: the set is one image
    image = oiio().ImageInput.open(str(tmp_path / "set.1002.exr"))
    assert image.spec().get_string_attribute("gabor:udim") == "1002 of 2x2 (u 1, v 0)"
    image.close()
    OpenImageIO = oiio()  # a texture system finds the tile of s = 1.2 in the set's name
    system, options = OpenImageIO.TextureSystem(), OpenImageIO.TextureOpt()
    options.mipmode = OpenImageIO.MipMode.OneLevel
    options.interpmode = OpenImageIO.InterpMode.Closest
    got = system.texture(str(tmp_path / "set.<UDIM>.exr"), options, 1 + 5.5 / 32, 3.5 / 24,
                         1 / 32, 0, 0, 1 / 24, 1)[0]
    assert got == pytest.approx(tiles["set.1002.exr"][3, 5], abs=1e-6)


@pytest.mark.parametrize("argv, flag", [
    (["--mipmap", "--filter", "--out", "x.png"], "--mipmap"),
    (["--mipmap", "--out", "x.exr"], "--mipmap"),
    (["--mipmap", "--filter", "--view", "panels", "--out", "x.exr"], "--mipmap"),
    (["--mipmap", "--filter", "--view", "noise-spectrum", "--out", "x.exr"], "--mipmap"),
    (["--workers", "2", "--view", "kernel-spectrum", "--out", "x.exr"], "--workers"),
    (["--udim", "3y2", "--out", "x.exr"], "--udim"),
    (["--udim", "11x1", "--out", "x.exr"], "--udim"),
    (["--workers", "0", "--out", "x.exr"], "--workers"),
    (["--workers", "2", "--scheduler", "tcp://h:1", "--out", "x.exr"], "--scheduler"),
    (["--scheduler", "nowhere", "--out", "x.exr"], "--scheduler"),
])
def test_bad_big_texture_flags_exit_2(tmp_path, argv, flag):
    argv = [str(tmp_path / a) if a.startswith("x.") else a for a in argv]
    proc = gabor_here("render", "--size", "16", *argv)
    assert proc.returncode == 2 and proc.stderr.startswith(f"gabor: error: {flag}"), proc.stderr
    assert len(proc.stderr.splitlines()) == 1 and os.listdir(tmp_path) == []


def cli_scene(*argv) -> Scene:
    from viewer.cli.commands import scene_from_args
    from viewer.cli.flags import build_parser

    return scene_from_args(build_parser().parse_args(["render", "--out", "x.exr", *argv]))[0]


@pytest.mark.parametrize("backend, argv", [  # the parts that depend on a pixel's place
    ("gl", ["--view", "plane", "--filter", "--signal", "phasor", "--colormap", "viridis"]),
    ("numpy", ["--view", "plane", "--filter", "--colormap", "viridis"]),
    ("numpy", ["--filter", "--signal", "phasor"]),
    ("gl", ["--view", "noise-spectrum"]),
    ("numpy", ["--view", "kernel-spectrum", "--filter"]),
    ("gl", ["--generator", "blender"]),
    ("numpy", ["--generator", "blender"]),
    ("gl", ["--dim", "3", "--filter", "--colormap", "magma"]),
    ("numpy", ["--dim", "3", "--view", "kernel"]),
])
def test_a_task_tile_is_the_same_pixels_as_the_whole(gl, backend, argv):
    """What a cluster's task renders (rows and columns of the image, the picture where it
    streams) is bit-identical to those pixels of the whole image, on either backend."""
    from viewer.pipeline import picture as pictures
    from viewer.pipeline.choose import choose
    from viewer.pipeline.cluster import render_tile

    scene = cli_scene("--size", "70x52", *argv)
    chosen = choose(backend)
    raw = not pictures.streams(scene, False)
    whole = np.concatenate([rows for _, rows in pictures.bands(scene, chosen, raw, 32)])
    part = render_tile(scene, chosen, "auto", "auto", raw, 32, (10, 34, 20, 52))
    assert part.shape[:2] == (24, 32)
    assert np.array_equal(part, whole[10:34, 20:52])


def test_task_tiles_are_whole_tiles_of_the_file():
    assert bigtex.tiles(300, 130, 100) == [(0, 128, 0, 128), (0, 128, 128, 256),
                                           (0, 128, 256, 300), (128, 130, 0, 128),
                                           (128, 130, 128, 256), (128, 130, 256, 300)]
    assert bigtex.task_side(None) == 512 and bigtex.task_side(16) == 64
    pixels = iter([np.full((stop - top, end - left), i, np.float32)
                   for i, (top, stop, left, end) in enumerate(bigtex.tiles(300, 130, 100))])
    bands = list(bigtex.rows_of_tiles(300, 130, 100, (130, 300), pixels))
    assert [(top, band.shape) for top, band in bands] == [(0, (128, 300)), (128, (2, 300))]
    assert bands[1][1][0].tolist() == [3] * 128 + [4] * 128 + [5] * 44


class Counted:
    """A progress callback that counts tiles, as the command's bar does."""

    def __init__(self):
        self.fractions, self.counts = [], []

    def __call__(self, fraction):
        self.fractions.append(fraction)

    def tiles(self, done, total):
        self.counts.append((done, total))


def test_progress_counts_the_tiles_in_process(tmp_path, gl):
    told = Counted()
    scene = dataclasses.replace(BASE, width=150, height=70)  # 3×2 tiles of 64, 2, then 1 each
    export(scene, Output(tmp_path / "m.exr", raw=True), "gl", tile=64, mipmap=True,
           progress=told)
    total = 6 + 2 + 7  # levels 150×70, 75×35, then 38×18 … 1×1
    assert told.counts[-1] == (total, total) and told.fractions[-1] == 1.0
    assert sorted(set(told.counts)) == [(k, total) for k in range(total + 1)]
    assert told.fractions == sorted(told.fractions)


def test_the_twin_takes_the_task_side_from_tile(tmp_path):
    """--tile sets the side of a big texture's tasks on either backend (no other use with
    --backend numpy): the file is the same bytes whatever it is."""
    argv = ("render", "--size", "72x40", "--filter", "--raw", "--backend", "numpy", "--mipmap",
            "--quiet")
    assert gabor_here(*argv, "--out", tmp_path / "a.exr").returncode == 0
    proc = gabor_here(*argv, "--tile", "16", "--out", tmp_path / "b.exr")
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "a.exr").read_bytes() == (tmp_path / "b.exr").read_bytes()


def test_the_bar_shows_the_tiles():
    import io

    from viewer.cli.commands import ProgressBar

    stream = io.StringIO()
    bar = ProgressBar(stream)
    bar.start -= 1.0  # past SHOW_AFTER
    bar.tiles(3, 12)
    bar(0.25)
    assert stream.getvalue().rstrip().endswith("3/12 tiles")


# ---- on a Dask cluster ----

@pytest.fixture(scope="module")
def cluster():
    import logging

    import distributed

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0", silence_logs=logging.ERROR) \
            as local:
        yield local


@pytest.mark.slow
def test_workers_write_the_same_bytes(tmp_path, gl, cluster):
    scene = dataclasses.replace(BASE, width=72, height=600, tileable=True)  # 2×5 tasks of 128²
    here, there, one = (tmp_path / name for name in ("here.exr", "there.exr", "one.exr"))
    export(scene, Output(here, raw=True), "gl", tile=64, mipmap=True)
    export(scene, Output(there, raw=True), "gl", tile=128, mipmap=True,
           scheduler=cluster.scheduler_address)
    assert here.read_bytes() == there.read_bytes()
    plain = dataclasses.replace(scene, tileable=False, filter=False)
    export(plain, Output(here), "gl")
    export(plain, Output(one), "gl", workers=1)
    assert here.read_bytes() == one.read_bytes()
    tiles = dataclasses.replace(plain, width=40, height=24)
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    export(tiles, Output(tmp_path / "a" / "set.exr"), "gl", udim=(2, 1))
    export(tiles, Output(tmp_path / "b" / "set.exr"), "gl", udim=(2, 1),
           scheduler=cluster.scheduler_address)  # the workers write the files
    for name in ("set.1001.exr", "set.1002.exr"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    assert sorted(os.listdir(tmp_path / "b")) == ["set.1001.exr", "set.1002.exr"]
    assert sorted(os.listdir(tmp_path)) == ["a", "b", "here.exr", "one.exr", "there.exr"]


@pytest.mark.slow
def test_a_killed_worker_is_replaced_and_the_bytes_are_the_same(tmp_path, gl, cluster):
    import distributed

    scene = dataclasses.replace(BASE, filter=False, width=96, height=1024)
    export(scene, Output(tmp_path / "here.exr", raw=True), "gl")
    with distributed.Client(cluster) as client:
        pids = list(client.run(os.getpid).values())
    killed = []

    def kill_one(fraction):
        if not killed:
            os.kill(pids[0], signal.SIGKILL)
            killed.append(fraction)

    export(scene, Output(tmp_path / "there.exr", raw=True), "gl", tile=64,
           scheduler=cluster.scheduler_address, progress=kill_one)
    assert killed and killed[0] < 1.0
    with distributed.Client(cluster) as client:
        client.wait_for_workers(2, timeout=30)  # the nanny started a new one
        assert pids[0] not in client.run(os.getpid).values()
    assert (tmp_path / "here.exr").read_bytes() == (tmp_path / "there.exr").read_bytes()


@pytest.mark.slow
def test_sigterm_cancels_the_cluster_and_leaves_nothing(tmp_path):
    target = tmp_path / "big.exr"
    target.write_bytes(b"old")
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen([sys.executable, "-m", "viewer.cli", "render", "--quiet",
                             "--workers", "1", "--size", "4096", "--impulses", "256",
                             "--out", str(target)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    try:
        start = time.monotonic()
        while len(os.listdir(tmp_path)) < 2:  # the reservation, before the cluster starts
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() - start < 60
            time.sleep(0.05)
        time.sleep(3.0)  # the cluster up, tasks running
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 143, stderr
    assert "Traceback" not in stderr, stderr
    assert target.read_bytes() == b"old" and os.listdir(tmp_path) == ["big.exr"]


@pytest.mark.slow
def test_four_workers_write_the_same_bytes(tmp_path, gl):
    """An embedded cluster of 4 workers, 64² tasks over a wide picture in colour (many tiles
    in flight, arriving out of order): the in-process file, byte for byte."""
    scene = dataclasses.replace(BASE, width=392, height=72, colormap="viridis")  # 7×2 tiles
    here, there = tmp_path / "here.tif", tmp_path / "there.tif"
    export(scene, Output(here), "gl", mipmap=True)
    told = Counted()
    export(scene, Output(there), "gl", tile=64, mipmap=True, workers=4, progress=told)
    assert here.read_bytes() == there.read_bytes()
    assert told.counts[-1] == (27, 27)  # 14 + 4 (196×36) + 2 (98×18) + 7 (49×9 … 1×1)


@pytest.mark.slow
def test_a_client_without_gl_renders_on_gl_workers(tmp_path, gl, cluster, monkeypatch):
    """The command's process makes no GL context for a cluster's render: its duration comes
    from the cluster's first tiles, not from a draw of its own."""
    from viewer import api
    from viewer.gl.context import GLUnavailable
    from viewer.pipeline import choose

    argv = ("render", "--size", "72x64", "--filter", "--mipmap", "--raw")
    assert gabor_here(*argv, "--out", tmp_path / "here.exr").returncode == 0

    def no_gl(*_):
        raise GLUnavailable("no usable OpenGL here (the test's client)")
    monkeypatch.setattr(api, "ESTIMATE_WORK", 0)  # every render would announce its duration
    monkeypatch.setattr(choose, "headless", no_gl)
    proc = gabor_here(*argv, "--scheduler", cluster.scheduler_address,
                      "--out", tmp_path / "there.exr")
    assert proc.returncode == 0 and ", gl, " in proc.stdout, proc.stderr
    assert (tmp_path / "here.exr").read_bytes() == (tmp_path / "there.exr").read_bytes()


@pytest.mark.slow
def test_a_failed_task_is_one_line_naming_its_worker(tmp_path):
    """A tile task that raises on its worker (injected by tests/fixtures/failing_worker):
    exit 1, one line with the worker and the cause, none of Dask's log, the old file kept."""
    target = tmp_path / "t.exr"
    target.write_bytes(b"old")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(REPO / "tests" / "fixtures" / "failing_worker"), str(REPO)])}
    proc = subprocess.run([sys.executable, "-m", "viewer.cli", "render", "--size", "128",
                           "--workers", "1", "--out", str(target)], capture_output=True,
                          text=True, env=env, timeout=120)
    assert proc.returncode == 1, proc.stderr
    assert re.fullmatch(r"gabor: error: worker tcp://[\d.]+:\d+: MemoryError: injected: no "
                        r"memory for the tile\n", proc.stderr), proc.stderr
    assert target.read_bytes() == b"old" and os.listdir(tmp_path) == ["t.exr"]


def test_a_cluster_render_is_timed_from_its_first_tiles():
    """After the first tile (the workers' start-up), the rate over MEASURE_SECONDS says how
    long the rest takes: once, and only when it is long."""
    from viewer.cli.estimate import FirstTiles, pixel_factor

    def run(times, threshold=2.0):
        clock, said = iter([0.0, *times]), []
        bar = Counted()
        bar.drawn = None
        first = FirstTiles(bar, lambda seconds, how: said.append((seconds, how)), threshold,
                           clock=lambda: next(clock))
        for done, _ in enumerate(times, 1):
            first.tiles(done, 20)
            first(done / 20)
        assert bar.counts == [(k, 20) for k in range(1, len(times) + 1)]
        return said
    # the first tile at 2 s; 4 more by 3 s: 4 tiles/s, 15 left: 3 + 3.75 s
    assert run([2.0, 2.2, 2.5, 2.8, 3.0, 3.1]) == [(6.75, "timed from its first 5 of 20 tiles")]
    assert run([2.0, 2.2, 2.5, 2.8, 3.0], threshold=10.0) == []
    assert run([2.0, 2.5, 2.9]) == []  # under MEASURE_SECONDS since the first: not yet
    scene = dataclasses.replace(BASE, width=64, height=64)
    assert pixel_factor(scene, True, None) == sum(4 ** k for k in range(7)) / 4096
    assert pixel_factor(scene, False, (3, 2)) == 6 and pixel_factor(scene, False, None) == 1


NO_GL = {"GLCONTEXT_LINUX_LIBEGL": "/nonexistent/libEGL.so.1",  # the library paths a worker
         "GABOR_LIBOSMESA": "/nonexistent/libOSMesa.so"}  # is told: it cannot make a context


@pytest.fixture(scope="module")
def mixed():
    """A cluster of one worker with GL and one without (its libraries point nowhere)."""
    import logging

    from distributed import Nanny, Scheduler, SpecCluster

    workers = {"gl": {"cls": Nanny, "options": {"nthreads": 1}},
               "bare": {"cls": Nanny, "options": {"nthreads": 1, "env": NO_GL}}}
    with SpecCluster(workers=workers, silence_logs=logging.CRITICAL,
                     scheduler={"cls": Scheduler, "options": {"dashboard_address": ":0"}}) \
            as local:
        yield local


@pytest.mark.slow
def test_a_worker_without_gl_makes_the_whole_render_the_twin(tmp_path, gl, mixed):
    import distributed

    from viewer.gl.context import GLUnavailable
    from viewer.pipeline.cluster import render_tile

    address = mixed.scheduler_address
    common = ("render", "--size", "136x72", "--raw", "--scheduler", address)
    twin = gabor_here("render", "--size", "136x72", "--raw", "--backend", "numpy",
                      "--out", tmp_path / "twin.exr")
    proc = gabor_here(*common, "--out", tmp_path / "auto.exr")
    assert proc.returncode == 0 and twin.returncode == 0, proc.stderr
    line, = proc.stderr.splitlines()  # one line, before the render
    assert line.startswith("gabor: 1 of 2 workers have no OpenGL (worker tcp://"), line
    assert ", numpy, " in proc.stdout
    assert (tmp_path / "auto.exr").read_bytes() == (tmp_path / "twin.exr").read_bytes()
    named = gabor_here(*common, "--backend", "gl", "--out", tmp_path / "gl.exr")
    assert named.returncode == 2 and len(named.stderr.splitlines()) == 1, named.stderr
    assert named.stderr.startswith("gabor: error: --backend: gl: worker tcp://")
    with distributed.Client(mixed) as client:  # a task that lands there anyway fails, at once
        bare, = [a for a, w in client.scheduler_info()["workers"].items() if w["name"] == "bare"]
        task = client.submit(render_tile, BASE, "gl", "auto", "auto", True, None, (0, 8, 0, 8),
                             workers=[bare], pure=False)
        with pytest.raises(GLUnavailable, match=f"^worker {bare}: no usable OpenGL"):
            task.result(timeout=30)
    assert sorted(os.listdir(tmp_path)) == ["auto.exr", "twin.exr"]


def test_a_gl_worker_of_several_threads_is_refused():
    """A GL context is current in one thread: a cluster whose worker runs two is refused
    before anything is submitted (the stand-in client fails any submission)."""
    from viewer.core.model.checks import ParamError
    from viewer.pipeline import cluster

    class Client:
        def scheduler_info(self, n_workers):
            return {"workers": {"tcp://a:1": {"nthreads": 1}, "tcp://b:2": {"nthreads": 2}}}

        def submit(self, *args, **kwargs):
            raise AssertionError("submitted")

    with pytest.raises(ParamError, match=r"^--scheduler: worker tcp://b:2 runs 2 threads"):
        cluster.resolve(Client(), "auto", "auto")
    assert cluster.resolve(Client(), "numpy", "auto") == "numpy"  # the twin runs in any thread
