"""Never lose a file (issue 11): a full disk, a write failing at any byte, signals, stale
temporary files, long names, targets that cannot be replaced. Every case asserts the old file
byte-identical, no temporary file left and one error line with the cause."""

from __future__ import annotations

import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import REPO, gabor_here, run_gabor
from viewer.core.model.checks import quoted
from viewer.io import atomic
from viewer.io.images import PNG_END

OLD = b"the previous file, which must survive\n"
# each output format, with the flags that make it (size kept small: many runs)
FORMATS = {"png8": ("x.png", ()), "png16": ("x.png", ("--bit-depth", "16")),
           "exr": ("x.exr", ("--raw",)), "tif": ("x.tif", ()),
           "panels": ("x.png", ("--view", "panels")), "colour": ("x.png", ("--colormap", "viridis"))}
WAIT = 60  # seconds any one subprocess may take


def gabor_argv(*args) -> list[str]:
    return [sys.executable, "-m", "viewer.cli", *map(str, args)]


def one_error_line(proc, code: int, *needles) -> str:
    assert proc.returncode == code, (proc.returncode, proc.stdout, proc.stderr)
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("gabor: error: "), proc.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


def assert_intact(folder: Path, target: Path, *others: str):
    """The old file byte-identical at `target`, and nothing else in `folder` but `others`."""
    assert target.read_bytes() == OLD
    assert sorted(p.name for p in folder.iterdir()) == sorted([target.name, *others])


# --------------------------------------------------------------------------- a full disk

@pytest.fixture
def small_disk(tmp_path):
    """A 256 KiB tmpfs (root only; skipped where mounting is not permitted)."""
    folder = tmp_path / "small"
    folder.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(folder)],
                             capture_output=True, timeout=WAIT)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.decode().strip()}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], capture_output=True, timeout=WAIT)


@pytest.mark.parametrize("fill", ["overflowing", "full"])
@pytest.mark.parametrize("kind", list(FORMATS))
def test_full_disk_keeps_the_old_file_and_exits_1(kind, fill, small_disk):
    name, flags = FORMATS[kind]
    target = small_disk / name
    target.write_bytes(OLD)
    others = []
    if fill == "full":  # 100 % full: not one more block
        fd = os.open(small_disk / "filler", os.O_WRONLY | os.O_CREAT)
        try:
            with pytest.raises(OSError):
                while True:
                    os.write(fd, b"\0" * 4096)
        finally:
            os.close(fd)
        others.append("filler")
    # 1024²: more than 256 KiB in every format (png8 470 kB, the least; the panels 521 kB).
    # Were a file to fit, the render would succeed and the exit-status check fail: no silent
    # pass.
    size = "1024" if fill == "overflowing" else "64"
    proc = gabor_here("render", "--size", size, *flags, "--out", target)
    one_error_line(proc, 1, "no space left on device", quoted(str(target)))
    assert_intact(small_disk, target, *others)


# --------------------------------------------------------------------------- fault injection

@pytest.fixture(scope="module")
def sizes(tmp_path_factory) -> dict:
    """The size in bytes of each format's complete file (256×192)."""
    folder = tmp_path_factory.mktemp("complete")
    out = {}
    for kind, (name, flags) in FORMATS.items():
        path = folder / f"{kind}-{name}"
        proc = gabor_here("render", "--size", "256x192", *flags, "--out", path)
        assert proc.returncode == 0, proc.stderr
        out[kind] = path.stat().st_size
    return out


def _limited(limit: int):
    def start():  # in the child: a file may grow to `limit` bytes; SIGXFSZ → EFBIG
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return start


@pytest.mark.parametrize("point", ["start", "middle", "close"])
@pytest.mark.parametrize("kind", list(FORMATS))
def test_write_failing_at_any_point_keeps_the_old_file(kind, point, sizes, tmp_path):
    """RLIMIT_FSIZE makes the write fail at byte 1, in the middle, or at the last byte."""
    name, flags = FORMATS[kind]
    limit = {"start": 1, "middle": sizes[kind] // 2, "close": sizes[kind] - 1}[point]
    target = tmp_path / name
    target.write_bytes(OLD)
    proc = subprocess.run(gabor_argv("render", "--size", "256x192", *flags, "--out", target),
                          capture_output=True, text=True, timeout=WAIT, cwd=REPO,
                          preexec_fn=_limited(limit))
    one_error_line(proc, 1, "file too large", quoted(str(target)))
    assert_intact(tmp_path, target)


def test_snippet_write_failure_keeps_the_old_file(tmp_path):
    target = tmp_path / "noise.glsl"
    target.write_bytes(OLD)
    proc = subprocess.run(gabor_argv("snippet", "--target", "glsl330", "--out", target),
                          capture_output=True, text=True, timeout=WAIT, cwd=REPO,
                          preexec_fn=_limited(100))
    one_error_line(proc, 1, "file too large")
    assert_intact(tmp_path, target)


def test_complete_png_ends_with_iend(tmp_path):
    """The completeness check's truth: a file OpenImageIO wrote ends with IEND; cut, it does not."""
    path = tmp_path / "x.png"
    assert gabor_here("render", "--size", "16", "--out", path).returncode == 0
    data = path.read_bytes()
    assert data.endswith(PNG_END)
    from viewer.io.images import _complete_png
    path.write_bytes(data[:-1])
    assert not _complete_png(path)


# --------------------------------------------------------------------------- signals

def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGHUP, 129),
                                       (signal.SIGINT, 130)])
def test_signals_end_the_render_and_leave_nothing(sig, code, tmp_path):
    target = tmp_path / "big.png"
    target.write_bytes(OLD)
    proc = subprocess.Popen(gabor_argv("render", "--quiet", "--size", "4096", "--impulses", "512",
                                       "--out", target),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO)
    try:
        start = time.monotonic()
        while len(list(tmp_path.iterdir())) < 2 or _cpu_seconds(proc.pid) < 1.0:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() - start < WAIT, "never started rendering"
            time.sleep(0.05)
        proc.send_signal(sig)
        _, stderr = proc.communicate(timeout=WAIT)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == code, stderr
    assert "Traceback" not in stderr and len(stderr.splitlines()) == 1, stderr
    assert_intact(tmp_path, target)


def test_stale_temporaries_of_dead_processes_are_removed(tmp_path):
    """Only this host's temporaries whose process is gone; never another host's or a live one."""
    dead = subprocess.Popen(["true"])
    dead.wait(timeout=WAIT)
    other_host = "0" * 8 if atomic.host() != "0" * 8 else "1" * 8
    names = {"stale": f".gabor-{atomic.host()}-{dead.pid}-0.png",
             "live": f".gabor-{atomic.host()}-{os.getpid()}-7.png",
             "other host": f".gabor-{other_host}-{dead.pid}-0.png",
             "not ours": ".gabor-notes.png"}
    for name in names.values():
        (tmp_path / name).write_bytes(OLD)
    proc = run_gabor("render", "--size", "16", "--out", tmp_path / "x.png")
    assert proc.returncode == 0, proc.stderr
    left = {p.name for p in tmp_path.iterdir()}
    assert left == {"x.png", names["live"], names["other host"], names["not ours"]}


def test_stale_entries_that_are_no_files_of_ours_are_skipped_and_every_name_is_cleaned(tmp_path):
    """A folder, a file of another user, under a dead writer's temporary name: skipped, the
    write goes on; a dead writer's temporary of any suffix this version makes is removed."""
    dead = subprocess.Popen(["true"])
    dead.wait(timeout=WAIT)
    stale = f".gabor-{atomic.host()}-{dead.pid}"
    (tmp_path / f"{stale}-0.png").mkdir()
    (tmp_path / f"{stale}-1.glsl-x").write_bytes(OLD)
    foreign = tmp_path / f"{stale}-2.png"
    foreign.write_bytes(OLD)
    if os.geteuid() == 0:
        os.chown(foreign, 4321, 4321)
    else:
        foreign.unlink()
    proc = gabor_here("snippet", "--target", "glsl330", "--out", tmp_path / "s.glsl")
    assert proc.returncode == 0, proc.stderr
    left = {p.name for p in tmp_path.iterdir()}
    assert left == {"s.glsl", f"{stale}-0.png"} | ({foreign.name} if foreign.exists() else set())


def test_a_dead_writers_temporary_folder_is_removed_and_no_other_folder(tmp_path):
    """What a SIGKILLed folder write (snippet --target materialx --out FOLDER) left: removed
    with what it holds, never through a link; a live writer's, another user's, a moved-aside
    old folder and a link of that name stay."""
    dead = subprocess.Popen(["true"])
    dead.wait(timeout=WAIT)
    stem = f".gabor-{atomic.host()}-{dead.pid}"
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "keep.txt").write_bytes(OLD)
    stale = tmp_path / f"{stem}-0"
    (stale / "sub").mkdir(parents=True)
    (stale / "sub" / "a.mtlx").write_bytes(OLD)
    (stale / "link").symlink_to(outside, target_is_directory=True)
    kept = {f".gabor-{atomic.host()}-{os.getpid()}-9", f"{stem}-1.aside"}
    for name in kept:
        (tmp_path / name).mkdir()
    (tmp_path / f"{stem}-3").symlink_to(outside, target_is_directory=True)
    kept |= {f"{stem}-3", "outside"}
    if os.geteuid() == 0:
        foreign = tmp_path / f"{stem}-2"
        foreign.mkdir()
        os.chown(foreign, 4321, 4321)
        kept.add(foreign.name)
    proc = gabor_here("snippet", "--target", "materialx", "--out", tmp_path / "lib")
    assert proc.returncode == 0, proc.stderr
    assert {p.name for p in tmp_path.iterdir()} == kept | {"lib"}
    assert (outside / "keep.txt").read_bytes() == OLD


@pytest.mark.parametrize("swap", [True, False])
def test_a_folder_target_is_swapped_whole(swap, tmp_path, monkeypatch):
    """Replacing a folder leaves no temporary name and only the new files, by the atomic swap
    or, where the file system has none, by moving the old folder aside."""
    if not swap:
        monkeypatch.setattr(atomic, "_exchange", lambda first, second: False)
    out = tmp_path / "lib"
    atomic.write_folder(out, {"a.txt": "old", "sub/b.txt": "old"})
    atomic.write_folder(out, {"a.txt": "new"})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lib"]
    assert sorted(p.name for p in out.iterdir()) == ["a.txt"] and (out / "a.txt").read_text() == "new"


@pytest.mark.parametrize("kind", ["fifo", "device", "link to a device"])
@pytest.mark.parametrize("command", ["render", "snippet"])
def test_targets_that_are_no_regular_files_exit_2(kind, command, tmp_path):
    target = tmp_path / ("x.png" if command == "render" else "x.glsl")
    if kind == "fifo":
        os.mkfifo(target)
    elif kind == "device":
        if os.geteuid() != 0:
            pytest.skip("making a device node needs root")
        os.mknod(target, 0o666 | 0o020000, os.makedev(1, 3))  # a character device: /dev/null
    else:
        target.symlink_to("/dev/null")
    args = ("render", "--size", "8") if command == "render" else ("snippet", "--target", "glsl330")
    one_error_line(gabor_here(*args, "--out", target), 2, "not a regular file", "--out")
    assert not target.is_file() and [p.name for p in tmp_path.iterdir()] == [target.name]


def test_a_link_to_a_regular_file_is_replaced_and_the_file_it_named_stays(tmp_path):
    kept = tmp_path / "kept.glsl"
    kept.write_bytes(OLD)
    link = tmp_path / "link.glsl"
    link.symlink_to(kept)
    assert gabor_here("snippet", "--target", "glsl330", "--out", link).returncode == 0
    assert kept.read_bytes() == OLD and not link.is_symlink() and b"gabor" in link.read_bytes()


@pytest.mark.parametrize("name, tag", [("", "811c9dc5"), ("a", "e40c292c"),
                                       ("foobar", "bf9cf968")])
def test_the_host_tag_is_fnv1a_of_the_host_name(name, tag, monkeypatch):
    """The temporaries' host tag: FNV-1a (32 bits) of the node name, against the published
    test vectors; the same in every process of a host (the record above relies on it)."""
    monkeypatch.setattr(os, "uname", lambda: os.uname_result(("Linux", name, "", "", "")))
    assert atomic.host.__wrapped__() == tag


# --------------------------------------------------------------------------- names, targets

def test_names_up_to_255_bytes_are_written_and_longer_ones_exit_2(tmp_path):
    longest = tmp_path / ("n" * 251 + ".png")  # 255 bytes: the file system's limit
    assert gabor_here("render", "--size", "8", "--quiet", "--out", longest).returncode == 0
    assert longest.is_file()
    too_long = tmp_path / ("n" * 252 + ".png")
    one_error_line(gabor_here("render", "--size", "8", "--out", too_long), 2, "--out",
                   "too long", "255")
    assert sorted(p.name for p in tmp_path.iterdir()) == [longest.name]


@pytest.mark.parametrize("attribute", ["+i", "+a"])
def test_immutable_target_exits_2_before_rendering(attribute, tmp_path):
    target = tmp_path / "x.png"
    target.write_bytes(OLD)
    if shutil.which("chattr") is None or subprocess.run(
            ["chattr", attribute, str(target)], capture_output=True).returncode != 0:
        pytest.skip("chattr is not available or not permitted here")
    try:
        proc = gabor_here("render", "--size", "2048", "--impulses", "1024", "--out", target)
    finally:
        subprocess.run(["chattr", attribute.replace("+", "-"), str(target)], check=True)
    one_error_line(proc, 2, "--out", "immutable or append-only")
    assert_intact(tmp_path, target)


def test_folder_where_no_file_can_be_made_exits_2():
    one_error_line(gabor_here("render", "--size", "8", "--out", "/sys/x.png"), 2, "--out",
                   "cannot create a file")


def test_failed_rename_exits_1_with_one_line_and_keeps_the_old_file(tmp_path, monkeypatch,
                                                                    capsys):
    from viewer import cli

    target = tmp_path / "x.png"
    target.write_bytes(OLD)

    def refuse(source, destination):
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(atomic.os, "replace", refuse)
    code = cli.main(["render", "--backend", "numpy", "--size", "8", "--out", str(target)])
    lines = capsys.readouterr().err.splitlines()
    assert code == 1 and lines == [f"gabor: error: cannot write {str(target)!r}: "
                                   "operation not permitted"]
    assert_intact(tmp_path, target)


def test_temporary_exists_before_the_render_and_is_fsynced(tmp_path, monkeypatch):
    """The reservation makes the temporary file first; commit fsyncs file and folder."""
    synced = []
    real_fsync = os.fsync
    monkeypatch.setattr(atomic.os, "fsync", lambda fd: (synced.append(fd), real_fsync(fd)))
    target = tmp_path / "t.txt"
    with atomic.Reservation(target) as reservation:
        temporary = Path(reservation.temporary)
        assert temporary.is_file() and not target.exists()
        assert len(temporary.name) < 40
        temporary.write_text("new")
        reservation.commit()
    assert target.read_text() == "new" and len(synced) == 2
    assert [p.name for p in tmp_path.iterdir()] == ["t.txt"]


def test_bench_results_file_survives_a_failed_write(tmp_path, monkeypatch):
    """gabor bench --out: a write that fails half-way (the disk full after half the text)
    leaves the old results file byte for byte and no temporary file; a good write replaces
    it whole."""
    from viewer.bench import main as bench

    target = tmp_path / "results.json"
    target.write_bytes(OLD)

    class HalfThenFull:
        """The file write_text opens: it takes half the text, then the disk is full."""

        def __init__(self, path, mode="r"):
            self.file = open(path, mode)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.file.close()

        def write(self, text):
            self.file.write(text[: len(text) // 2])
            raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic, "open", HalfThenFull, raising=False)  # the module's open()
    with pytest.raises(OSError, match="no space left"):
        bench.save({"cases": list(range(1000))}, target)
    assert_intact(tmp_path, target)
    monkeypatch.delattr(atomic, "open")
    bench.save({"cases": [1, 2]}, target)
    assert target.read_text() == '{\n "cases": [\n  1,\n  2\n ]\n}\n'
    assert [p.name for p in tmp_path.iterdir()] == ["results.json"]
