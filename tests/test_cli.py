"""The `gabor` command (docs/spec.md §4, §5): exit codes, one-line errors, metadata, atomic writes.

The commands run at small sizes in this process (conftest.gabor_here: the same parser,
commands, exit codes and error lines); a subprocess (`python -m viewer.cli`) where the process
itself is under test: the environment read at start-up (no OpenGL), signals (Ctrl-C,
SIGPIPE), byte-identical files from two runs of the command (one in a new interpreter),
OSMesa and `gabor info`'s probe of it, and a Python without imgui-bundle.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest

from conftest import REPO, gabor_here, osmesa_available, run_gabor
from viewer.core.image.display import display_value
from viewer.io.images import read
from viewer.core import ParamError, Scene

NO_GL_ENV = {
    "GLCONTEXT_LINUX_LIBEGL": "/nonexistent/libEGL_nope.so.1",
    "GLCONTEXT_LINUX_LIBGL": "/nonexistent/libGL_nope.so.1",
    "GABOR_LIBOSMESA": "/nonexistent/libOSMesa_nope.so",
}
OLD_MTIME_NS = 1_000_000_000 * 10**9  # 2001-09-09: any rewrite of the file shows in its mtime
PREVIOUS = b"previous file contents, must survive a failed render\n"


# --------------------------------------------------------------------------- helpers

def render(*args) -> subprocess.CompletedProcess:
    return gabor_here("render", *args)


def assert_ok(proc: subprocess.CompletedProcess):
    assert proc.returncode == 0, f"rc={proc.returncode}\nstdout={proc.stdout}\nstderr={proc.stderr}"


def assert_one_error_line(proc: subprocess.CompletedProcess, code: int, patterns=()) -> str:
    """Exit `code`, stderr exactly one line `gabor: error: …` matching every regex in `patterns`."""
    assert proc.returncode == code, (f"expected exit {code}, got {proc.returncode}\n"
                                     f"stdout={proc.stdout!r}\nstderr={proc.stderr!r}")
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, f"stderr must be one line, got {len(lines)}: {proc.stderr!r}"
    line = lines[0]
    assert line.startswith("gabor: error: "), line
    for pattern in patterns:
        assert re.search(pattern, line), f"{pattern!r} not in {line!r}"
    return line


def make_previous(path: Path) -> os.stat_result:
    path.write_bytes(PREVIOUS)
    os.utime(path, ns=(OLD_MTIME_NS, OLD_MTIME_NS))
    return path.stat()


def assert_untouched(path: Path, before: os.stat_result):
    after = path.stat()
    assert path.read_bytes() == PREVIOUS
    assert after.st_mtime_ns == before.st_mtime_ns == OLD_MTIME_NS
    assert after.st_ino == before.st_ino, "the file was replaced"


def metadata(path: Path) -> dict:
    _, record = read(path)
    assert record is not None, f"{path} carries no gabor:params"
    return record


def pixels(path: Path) -> np.ndarray:
    return read(path)[0]


def write_plain_png(path: Path, attribute: str | None = None):
    """An 8×8 grey PNG written with OpenImageIO directly (H×W×C), gabor:params = `attribute`."""
    spec = oiio.ImageSpec(8, 8, 1, "uint8")
    if attribute is not None:
        spec.attribute("gabor:params", attribute)
    out = oiio.ImageOutput.create(str(path))
    assert out is not None and out.open(str(path), spec), oiio.geterror()
    assert out.write_image(np.full((8, 8, 1), 0.5, dtype=np.float32))
    out.close()


# --------------------------------------------------------------------------- 1. bad input

# gabor:params attributes that are valid JSON but not a record this program wrote
MALFORMED_METADATA = {"empty-scene": '{"scene": {}}', "null-scene": '{"scene": null}',
                      "string": '"scene"'}


@dataclass(frozen=True)
class Case:
    id: str
    args: tuple
    patterns: tuple      # regexes the error line must match (flag, valid range)
    out: str = "x.png"   # file name of --out inside the output folder
    existing: bool = True  # also run with a previous file at --out


def _cases() -> list[Case]:
    cases = [
        Case("K=0", ("--K", "0"), (r"--K\b", r"1e-10")),
        Case("K=-1", ("--K", "-1"), (r"--K\b", r"1e-10")),
        Case("a=0.0009", ("--a", "0.0009"), (r"--a\b", r"0\.001", r"\b1\b")),
        Case("a=1.5", ("--a", "1.5"), (r"--a\b", r"0\.001", r"\b1\b")),
        Case("F0=-0.01", ("--F0", "-0.01"), (r"--F0\b", r"\b0\b", r"\b1\b")),
        Case("F0=1.01", ("--F0", "1.01"), (r"--F0\b", r"\b0\b", r"\b1\b")),
        Case("impulses=0", ("--impulses", "0"), (r"--impulses\b", r"\b0\b", r"1024")),
        Case("impulses=1025", ("--impulses", "1025"), (r"--impulses\b", r"1024")),
        Case("mode=bad", ("--mode", "sideways"), (r"--mode\b", "anisotropic", "isotropic")),
        Case("seed=-1", ("--seed", "-1"), (r"--seed\b", r"\b0\b", "4294967295")),
        Case("seed=2**32", ("--seed", str(2**32)), (r"--seed\b", "4294967295")),
        Case("seed=abc", ("--seed", "abc"), (r"--seed\b", "4294967295")),
        Case("size=0", ("--size", "0"), (r"--size\b", "65536")),
        Case("size=abc", ("--size", "abc"), (r"--size\b", "65536")),
        Case("size=12x", ("--size", "12x"), (r"--size\b", "65536")),
        Case("size=70000", ("--size", "70000"), (r"--size\b", "65536")),
        Case("center=1", ("--center", "1"), (r"--center\b",)),
        Case("center=a,b", ("--center", "a,b"), (r"--center\b",)),
        Case("center=1,2,3", ("--center", "1,2,3"), (r"--center\b",)),
        Case("center=nan,0", ("--center", "nan,0"), (r"--center\b", "finite")),
        Case("zoom=0", ("--zoom", "0"), (r"--zoom\b", r"\b0\b")),
        Case("zoom=-1", ("--zoom", "-1"), (r"--zoom\b", r"\b0\b")),
        Case("unknown-flag", ("--bogus", "1"), (r"--bogus\b",)),
        Case("K-without-value", ("--K",), (r"--K\b",)),
        Case("unknown-preset", ("--preset", "nope"), (r"--preset\b", r"\bpaper\b", "report-iso-2")),
        Case("params-missing", ("--params", "{in}/missing.toml"), (r"--params(?!-)",)),
        Case("params-invalid-toml", ("--params", "{in}/invalid.toml"), (r"--params(?!-)",)),
        Case("params-json-unknown-key", ("--params", "{in}/unknown.json"),
             (r"--params(?!-)", "bogus")),
        Case("params-txt", ("--params", "{in}/params.txt"), (r"--params(?!-)", r"\.toml", r"\.json")),
        Case("params-not-utf8", ("--params", "{in}/latin1.toml"), (r"--params(?!-)",)),
        Case("params-from-missing", ("--params-from", "{in}/missing.png"), (r"--params-from\b",)),
        Case("params-from-no-metadata", ("--params-from", "{in}/plain.png"), (r"--params-from\b",)),
        Case("params-from-not-an-image", ("--params-from", "{in}/text.png"), (r"--params-from\b",)),
        Case("out-folder-missing", (), (r"--out\b",), out="no/such/folder/x.png", existing=False),
        Case("out-jpg", (), (r"--out\b", r"\.png", r"\.exr"), out="x.jpg"),
        Case("raw-png", ("--raw",), (r"--raw\b", r"\.exr")),
        Case("bit-depth=12", ("--bit-depth", "12"), (r"--bit-depth\b", r"\b8\b", r"\b16\b")),
        Case("tile=3", ("--tile", "3"), (r"--tile\b", r"\b16\b", "16384")),
        Case("tile=odd", ("--tile", "101"), (r"--tile\b", "even")),
        Case("view=bogus", ("--view", "bogus"), (r"--view\b", r"\bnoise\b")),
    ]
    for name in MALFORMED_METADATA:
        cases.append(Case(f"params-from-metadata-{name}", ("--params-from", f"{{in}}/{name}.png"),
                          (r"--params-from\b",)))
    for flag in ("K", "a", "F0", "omega0", "impulses"):
        for value in ("nan", "inf", "-inf"):
            cases.append(Case(f"{flag}={value}", (f"--{flag}", value), (rf"--{flag}\b", "finite")))
    return cases


CASES = _cases()


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    """Input files for the bad-input cases, in a folder of their own."""
    folder = tmp_path_factory.mktemp("inputs")
    (folder / "invalid.toml").write_text("K = \n[[[\n")
    (folder / "unknown.json").write_text(json.dumps({"K": 2.0, "bogus": 1}))
    (folder / "params.txt").write_text("K = 2.0\n")
    (folder / "latin1.toml").write_bytes("mode = 'isotrópico'\n".encode("latin-1"))
    (folder / "text.png").write_text("not a PNG\n")
    write_plain_png(folder / "plain.png")
    assert read(folder / "plain.png")[1] is None  # really no metadata
    for name, attribute in MALFORMED_METADATA.items():
        write_plain_png(folder / f"{name}.png", attribute)
        assert read(folder / f"{name}.png")[1] == json.loads(attribute)
    return folder


def _case_argv(case: Case, inputs: Path, out: Path) -> list[str]:
    args = [str(a).replace("{in}", str(inputs)) for a in case.args]
    # --out first: a flag that lacks its value (case K-without-value) must stay last
    return ["--size", "64", "--out", str(out), *args]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input_exits_2_and_writes_nothing(case, inputs, tmp_path):
    folder = tmp_path / "out"
    folder.mkdir()
    proc = render(*_case_argv(case, inputs, folder / case.out))
    assert_one_error_line(proc, 2, case.patterns)
    assert list(folder.rglob("*")) == [], "a failed render left files behind"


@pytest.mark.parametrize("case", [c for c in CASES if c.existing],
                         ids=[c.id for c in CASES if c.existing])
def test_bad_input_leaves_existing_file_untouched(case, inputs, tmp_path):
    target = tmp_path / case.out
    before = make_previous(target)
    proc = render(*_case_argv(case, inputs, target))
    assert_one_error_line(proc, 2, case.patterns)
    assert_untouched(target, before)
    assert sorted(p.name for p in tmp_path.iterdir()) == [case.out]


RANGES = {"K": (r"1e-10", r"1e10"), "a": (r"0\.001", r"\b1\b"), "F0": (r"\b0\b", r"\b1\b"),
          "impulses": (r"1e-6", r"1024")}


@pytest.mark.parametrize("value", ["nan", "inf"])
@pytest.mark.parametrize("flag", sorted(RANGES))
def test_non_finite_value_error_names_the_valid_range(flag, value, tmp_path):
    # docs/spec.md §5: a bad-input line names the flag *and the valid range*; for these four the range
    # is more than "finite" (docs/spec.md §2 table: finite, > 0; finite, 0.001 ≤ a ≤ 1; …).
    proc = render("--size", "64", f"--{flag}", value, "--out", tmp_path / "x.png")
    assert_one_error_line(proc, 2, (rf"--{flag}\b", *RANGES[flag]))
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("existing", [False, True], ids=["new", "existing"])
def test_out_in_read_only_folder(existing, tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    target = folder / "x.png"
    before = make_previous(target) if existing else None
    folder.chmod(0o555)
    try:
        probe = folder / "probe"
        try:
            probe.write_bytes(b"")
        except PermissionError:
            pass  # the folder really is read-only for this process: the case is testable
        else:
            probe.unlink()
            # Root (CAP_DAC_OVERRIDE) writes into a 0o555 folder regardless of mode bits, and
            # os.access (which Output.check_writable uses) says so too: for root the folder is
            # not read-only, the render would succeed, and there is nothing to test.
            assert os.geteuid() == 0, "a non-root process could write into a 0o555 folder"
            pytest.skip("running as root: a 0o555 folder is writable, the case is untestable")
        proc = render("--size", "64", "--out", target)
        assert_one_error_line(proc, 2, (r"--out\b",))
        if existing:
            assert_untouched(target, before)
            assert [p.name for p in folder.iterdir()] == ["x.png"]
        else:
            assert list(folder.iterdir()) == []
    finally:
        folder.chmod(0o755)


# --------------------------------------------------------------------------- 2. no OpenGL

@pytest.mark.parametrize("existing", [False, True], ids=["new", "existing"])
def test_no_opengl_exits_3_with_install_hint(existing, tmp_path):
    target = tmp_path / "x.png"
    before = make_previous(target) if existing else None
    proc = run_gabor("render", "--size", "64", "--out", target, env=NO_GL_ENV)
    assert_one_error_line(proc, 3, (r"libegl1 libgl1", r"libosmesa6", r"--backend numpy"))
    if existing:
        assert_untouched(target, before)
    assert sorted(p.name for p in tmp_path.iterdir()) == (["x.png"] if existing else [])


def test_no_opengl_numpy_backend_still_renders(tmp_path):
    numpy_png, gl_png = tmp_path / "numpy.png", tmp_path / "gl.png"
    assert_ok(run_gabor("render", "--size", "64", "--seed", "9", "--backend", "numpy",
                        "--out", numpy_png, env=NO_GL_ENV))
    record = metadata(numpy_png)
    assert record["scene"]["width"] == 64 and record["scene"]["params"]["seed"] == 9
    # and it is the same noise as the GL backend's (docs/spec.md §2: ≤ 1e-3 σ on ≥ 99.9 % of pixels,
    # i.e. 8-bit codes a level apart at most, bar the rare threshold pixel)
    assert_ok(render("--size", "64", "--seed", "9", "--out", gl_png))
    a, b = np.round(pixels(numpy_png) * 255), np.round(pixels(gl_png) * 255)
    assert a.std() > 10
    assert np.mean(np.abs(a - b) > 1) <= 0.001


# --------------------------------------------------------------------------- 3. negative values

@pytest.mark.parametrize("argv", [
    ("--center=-1e6,2.5", "--omega0=-1.5"),
    ("--center", "-1e6,2.5", "--omega0", "-1.5"),
], ids=["equals", "space"])
def test_negative_values_in_both_spellings(argv, tmp_path):
    out = tmp_path / "n.png"
    assert_ok(render("--size", "32", *argv, "--out", out))
    scene = metadata(out)["scene"]
    assert scene["center"] == [-1e6, 2.5]
    assert scene["params"]["omega0"] == -1.5


def test_only_negative_numbers_join_their_flag():
    from viewer.cli.flags import join_negative_values

    values = ["-1", "-.5", "-1e6,2.5", "-inf", "-NaN", "-5x", "--out", "-h", "-x", "-", "-.",
              "--1", "5", "", "nan"]
    for value in values:
        joined = join_negative_values(["--zoom", value])
        number = re.match(r"^-(\d|\.\d|inf|nan)", value, re.IGNORECASE) is not None
        assert joined == ([f"--zoom={value}"] if number else ["--zoom", value]), value


def test_negative_values_both_spellings_same_image(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert_ok(render("--size", "32", "--center=-1e6,-2.5", "--out", a))
    assert_ok(render("--size", "32", "--center", "-1e6,-2.5", "--out", b))
    assert metadata(b)["scene"]["center"] == [-1e6, -2.5]
    assert a.read_bytes() == b.read_bytes()


# --------------------------------------------------------------------------- 4. metadata

SOURCE_ARGS = ("--preset", "report-iso-2", "--seed", "1234", "--center", "100,-50",
               "--zoom", "2", "--size", "96x64")


def assert_source_scene(record: dict):
    scene = record["scene"]
    assert scene["params"] == {"K": 4.3, "a": 0.049, "F0": 0.2365, "omega0": 2.36,
                               "impulses": 64.0, "mode": "isotropic", "seed": 1234}
    assert (scene["width"], scene["height"]) == (96, 64)
    assert scene["center"] == [100.0, -50.0] and scene["zoom"] == 2.0
    assert scene["view"] == "noise"


@pytest.mark.parametrize("name, extra, raw, depth", [
    ("a.png", (), False, 8),
    ("a.png", ("--bit-depth", "16"), False, 16),
    ("a.exr", ("--raw",), True, 8),
    ("a.tif", ("--raw",), True, 8),
], ids=["png8", "png16", "exr-raw", "tif-raw"])
def test_params_from_round_trip(name, extra, raw, depth, tmp_path):
    first, second = tmp_path / name, tmp_path / ("b" + name[1:])
    assert_ok(render(*SOURCE_ARGS, *extra, "--out", first))
    assert_ok(render("--params-from", first, "--out", second))
    (p1, m1), (p2, m2) = read(first), read(second)
    assert_source_scene(m1)
    assert m1["raw"] is raw and m1["bit_depth"] == depth
    assert m2 == m1  # raw flag and bit depth restored too
    assert p1.shape == (64, 96, 1) and p1.std() > 0
    assert np.array_equal(p1, p2)
    if raw:  # really raw noise values, not display values in [0, 1]
        assert p1.min() < -0.05 and p1.max() > 1.05


def test_flags_override_params_from(tmp_path):
    source, out = tmp_path / "a.png", tmp_path / "b.png"
    assert_ok(render(*SOURCE_ARGS, "--out", source))
    assert_ok(render("--params-from", source, "--seed", "99", "--K", "2.5", "--size", "40x30",
                     "--out", out))
    scene = metadata(out)["scene"]
    assert scene["params"] == {"K": 2.5, "a": 0.049, "F0": 0.2365, "omega0": 2.36,
                               "impulses": 64.0, "mode": "isotropic", "seed": 99}
    assert (scene["width"], scene["height"]) == (40, 30)
    assert scene["center"] == [100.0, -50.0] and scene["zoom"] == 2.0


def test_params_from_overrides_preset(tmp_path):
    source, out = tmp_path / "a.png", tmp_path / "b.png"
    assert_ok(render(*SOURCE_ARGS, "--out", source))
    assert_ok(render("--preset", "report-aniso-1", "--params-from", source, "--out", out))
    assert_source_scene(metadata(out))
    assert np.array_equal(pixels(source), pixels(out))


PARAMS_FILE = {"K": 2.0, "a": 0.03, "F0": 0.1, "seed": 7, "size": "48x32",
               "center": [10.0, -20.0], "zoom": 1.5}


def _toml(values: dict) -> str:
    def value(v):
        return json.dumps(v)  # JSON scalars, strings and arrays of numbers are valid TOML
    return "".join(f"{k} = {value(v)}\n" for k, v in values.items())


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_flags_override_params_file_which_overrides_preset(suffix, tmp_path):
    params = tmp_path / f"p{suffix}"
    params.write_text(_toml(PARAMS_FILE) if suffix == ".toml" else json.dumps(PARAMS_FILE))
    out = tmp_path / "x.png"
    assert_ok(render("--preset", "report-aniso-1", "--params", params, "--F0", "0.3", "--out", out))
    scene = metadata(out)["scene"]
    assert scene["params"] == {
        "K": 2.0, "a": 0.03, "seed": 7,        # file over preset
        "F0": 0.3,                             # flag over file
        "omega0": 0.8, "impulses": 64.0, "mode": "anisotropic",  # preset over defaults
    }
    assert (scene["width"], scene["height"]) == (48, 32)
    assert scene["center"] == [10.0, -20.0] and scene["zoom"] == 1.5


# --------------------------------------------------------------------------- 5. random seed

def test_seed_random_is_reported_and_stored(tmp_path):
    seeds = []
    for name in ("r1.png", "r2.png"):
        proc = render("--size", "16", "--seed", "random", "--out", tmp_path / name)
        assert_ok(proc)
        numbers = re.findall(r"seed\D{0,3}(\d+)", proc.stdout)
        assert len(numbers) == 1, proc.stdout
        seed = int(numbers[0])
        assert 0 <= seed < 2**32
        assert metadata(tmp_path / name)["scene"]["params"]["seed"] == seed
        seeds.append(seed)
    assert seeds[0] != seeds[1]  # fails with probability 2**-32


# --------------------------------------------------------------------------- 6. determinism

FORMATS = {
    "png8": ("x.png", ()),
    "png16": ("x.png", ("--bit-depth", "16")),
    "exr": ("x.exr", ()),
    "exr-raw": ("x.exr", ("--raw",)),
    "tif-raw": ("x.tif", ("--raw",)),
}
SCENE_ARGS = ("--preset", "report-aniso-1", "--seed", "3", "--center", "17,-5", "--size", "96x64")


@pytest.fixture(scope="module")
def twice(tmp_path_factory) -> dict:
    """Each format rendered twice by the same command, the runs a wall-clock second apart
    and in two processes (a new interpreter, then this one).

    The second round starts in a later second than the first round ended, so a timestamp
    written into a file (EXR capDate, TIFF DateTime) shows as a byte difference.
    """
    root = tmp_path_factory.mktemp("twice")
    paths = {}
    for round_, gabor in (("1", run_gabor), ("2", gabor_here)):
        for key, (name, extra) in FORMATS.items():
            folder = root / key / round_
            folder.mkdir(parents=True)
            assert_ok(gabor("render", *SCENE_ARGS, *extra, "--out", folder / name))
            paths.setdefault(key, []).append(folder / name)
        if round_ == "1":
            time.sleep(1.0 - time.time() % 1.0 + 0.05)
    return paths


@pytest.mark.parametrize("key", list(FORMATS))
def test_same_command_gives_byte_identical_file(key, twice):
    first, second = twice[key]
    assert pixels(first).std() > 0
    a, b = first.read_bytes(), second.read_bytes()
    if a != b:
        at = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
        pytest.fail(f"{key}: the two files differ from byte {at} (sizes {len(a)}, {len(b)}): "
                    f"{a[max(0, at - 24):at + 8]!r} vs {b[max(0, at - 24):at + 8]!r}")


def _codes(path: Path, fmt) -> np.ndarray:
    """The stored integer grey codes of a PNG, read in its own pixel type."""
    image = oiio.ImageInput.open(str(path))
    assert image is not None, oiio.geterror()
    try:
        spec = image.spec()
        assert spec.format == fmt and spec.nchannels == 1, (str(spec.format), spec.nchannels)
        return image.read_image(format=fmt)[:, :, 0].astype(np.float64)
    finally:
        image.close()


def test_png_quantisation_matches_float_render(tmp_path):
    raw_exr, disp_exr = tmp_path / "raw.exr", tmp_path / "disp.exr"
    png8, png16 = tmp_path / "8.png", tmp_path / "16.png"
    for out, extra in ((raw_exr, ("--raw",)), (disp_exr, ()), (png8, ()),
                       (png16, ("--bit-depth", "16"))):
        assert_ok(render(*SCENE_ARGS, *extra, "--out", out))
    raw, record = read(raw_exr)
    assert record["raw"] is True
    scene = Scene.from_dict(record["scene"])
    display = display_value(raw[:, :, 0], scene)
    assert 0.0 < display.mean() < 1.0 and display.std() > 0.05
    # the display EXR holds exactly the display mapping of the raw values
    assert np.array_equal(pixels(disp_exr)[:, :, 0], display)

    for path, levels, fmt in ((png8, 255, oiio.UINT8), (png16, 65535, oiio.UINT16)):
        codes = _codes(path, fmt)
        # what image_io.read gives is the same codes over the level count
        assert np.allclose(pixels(path)[:, :, 0], codes / levels, rtol=0, atol=1e-6)
        exact = display.astype(np.float64) * levels
        # round to nearest; float32 products may tip an exact-half case either way
        tolerance = levels * 2.0**-24  # ≥ half an ulp of a float32 below `levels`
        assert np.abs(codes - exact).max() <= 0.5 + tolerance
        clear = np.abs(exact - np.floor(exact) - 0.5) > tolerance
        assert clear.mean() > 0.98
        assert np.array_equal(codes[clear], np.round(exact[clear]))
    assert len(np.unique(_codes(png16, oiio.UINT16))) > 256


# --------------------------------------------------------------------------- 7. Ctrl-C

def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime + stime


@pytest.mark.parametrize("existing", [False, True], ids=["new", "existing"])
def test_ctrl_c_leaves_nothing_behind(existing, tmp_path):
    target = tmp_path / "X.png"
    before = make_previous(target) if existing else None
    proc = subprocess.Popen(
        [sys.executable, "-m", "viewer.cli", "render", "--size", "2048", "--impulses", "512",
         "--out", str(target)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO)
    try:
        start = time.monotonic()
        # really rendering: ≥ 1.5 s in, and more CPU spent than imports and context creation
        while time.monotonic() - start < 1.5 or _cpu_seconds(proc.pid) < 1.0:
            assert proc.poll() is None, f"ended before the interrupt: {proc.communicate()}"
            assert time.monotonic() - start < 30, "never started rendering"
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        sent = time.monotonic()
        _, stderr = proc.communicate(timeout=10)
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert took < 5, f"took {took:.1f} s to stop"
    assert proc.returncode not in (0, None), stderr
    assert "Traceback" not in stderr
    if existing:
        assert_untouched(target, before)
    assert sorted(p.name for p in tmp_path.iterdir()) == (["X.png"] if existing else [])


# --------------------------------------------------------------------------- 8. info

def test_info_names_the_renderers_their_fast_path_and_the_optional_parts():
    """Each context's renderer and the fast path auto takes on it (llvmpipe keeps the quads:
    §14; a real GPU may take the table, so the suite passes there too), then whether the
    window and the hlsl/msl compilers are here."""
    from viewer.gl.fastpath import keeps_quads

    proc = run_gabor("info")
    assert_ok(proc)
    lines = proc.stdout.splitlines()
    for backend in ("egl", "osmesa"):
        matching = [line for line in lines if line.lower().startswith(backend)]
        assert len(matching) == 1, proc.stdout
        assert "unavailable" not in matching[0], matching[0]
        renderer, version = matching[0].split(": ", 1)[1].split(" | ")[:2]
        if keeps_quads(renderer) or float(version.split()[1]) < 4.3:
            assert matching[0].endswith("--fast-path auto: quads"), matching[0]
        else:
            assert matching[0].endswith("--fast-path auto: impulse table"), matching[0]
    assert "llvmpipe" in next(line for line in lines if line.startswith("osmesa"))
    parts = lines[-1]
    assert parts.startswith("window (gabor preview): imgui-bundle ")
    for tool in ("glslangValidator", "spirv-cross"):
        assert f"{tool} {'found' if shutil.which(tool) else 'missing'}" in parts


@pytest.mark.parametrize("unbuffered", ["1", ""])
def test_a_reader_that_leaves_ends_the_command_quietly(unbuffered):
    """`gabor info | head -1`: the reader closes the pipe before the command writes; exit
    141 (128 + SIGPIPE) without a word on stderr, whether stdout is buffered or not."""
    env = {**os.environ, "PYTHONPATH": str(REPO), "PYTHONUNBUFFERED": unbuffered}
    proc = subprocess.Popen([sys.executable, "-m", "viewer.cli", "info"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # gone before the first line (info writes after probing GL)
    stderr = proc.stderr.read()
    assert proc.wait(timeout=60) == 128 + signal.SIGPIPE
    assert stderr == ""


# --------------------------------------------------------------------------- 9. EGL = OSMesa

@pytest.mark.skipif(not osmesa_available(), reason="libOSMesa not installed (apt-get install libosmesa6)")
def test_osmesa_and_egl_give_identical_png(tmp_path):
    files = {}
    for backend in ("osmesa", "egl"):
        files[backend] = tmp_path / f"{backend}.png"
        assert_ok(run_gabor("render", "--preset", "report-iso-1", "--seed", "5", "--size",
                            "96x64", "--gl", backend, "--out", files[backend]))
    assert pixels(files["egl"]).std() > 0
    assert files["osmesa"].read_bytes() == files["egl"].read_bytes()


# --------------------------------------------------------------------------- 10. kernel view

@pytest.mark.parametrize("center", ["0,0", "1000.25,-37.5"])
def test_kernel_view_peaks_at_image_centre(center, tmp_path):
    exr, png = tmp_path / "k.exr", tmp_path / "k.png"
    common = ("--preset", "report-aniso-1", "--view", "kernel", "--size", "65",
              "--center", center)
    assert_ok(render(*common, "--raw", "--out", exr))
    assert_ok(render(*common, "--out", png))
    for path in (exr, png):
        record = metadata(path)
        assert record["scene"]["view"] == "kernel"
        image = pixels(path)[:, :, 0]
        assert image.shape == (65, 65)
        peak = np.unravel_index(np.argmax(image), image.shape)
        assert peak == (32, 32)
        assert np.sum(image == image.max()) == 1
    raw = pixels(exr)[:, :, 0]
    assert raw[32, 32] == pytest.approx(4.0, rel=1e-5)  # g(0) = K
    assert np.allclose(raw, raw[::-1, ::-1], atol=1e-5)  # g(−x, −y) = g(x, y)
    assert raw.min() < -0.5  # the carrier's negative lobes, so it is not a plain Gaussian
    assert pixels(png)[32, 32, 0] == 1.0


def test_every_flag_has_a_help_line():
    from viewer.cli.commands import build_parser

    parser = build_parser()
    commands = next(a for a in parser._actions if a.dest == "command").choices
    for name, sub in commands.items():
        for action in sub._actions:
            if action.option_strings and action.dest != "help":
                assert action.help, f"gabor {name} {action.option_strings[0]} has no help"


def test_presets_are_listed_with_their_values():
    from viewer.core.model.presets import PRESETS

    result = gabor_here("info", "--presets")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert [line.split()[0] for line in lines] == list(PRESETS)
    for line, params in zip(lines, PRESETS.values()):
        assert f"K {params.K:.4g}," in line and f"impulses {params.impulses:.4g}," in line
        assert line.endswith(params.mode)
    help_text = gabor_here("render", "--help").stdout
    assert "iso-2: K 4.3, a 0.049" in " ".join(help_text.split())


def test_gray_is_grey(tmp_path):
    assert_ok(gabor_here("render", "--colormap", "gray", "--size", "8", "--backend", "numpy",
                        "--out", tmp_path / "g.png"))
    _, record = read(tmp_path / "g.png")
    assert record["scene"]["colormap"] == "grey"


def test_readme_preset_table_is_the_presets():
    from viewer.core.model.presets import PRESETS

    rows = re.findall(r"^\s*\| `([\w-]+)` \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|",
                      (REPO / "README.md").read_text(), flags=re.MULTILINE)
    assert [name for name, *_ in rows] == list(PRESETS)
    for name, K, a, F0 in rows:
        assert (float(K), float(a), float(F0)) == (PRESETS[name].K, PRESETS[name].a,
                                                   PRESETS[name].F0)


def test_bit_depth_with_a_float_format_is_refused(tmp_path):
    result = gabor_here("render", "--bit-depth", "16", "--size", "8", "--out", tmp_path / "a.exr")
    assert result.returncode == 2 and result.stderr.startswith("gabor: error: --bit-depth:")
    assert "float32" in result.stderr and not (tmp_path / "a.exr").exists()


def test_long_renders_announce_their_time(tmp_path, monkeypatch, capsys):
    """The wiring: with the thresholds at zero every render is timed and announced, on
    stdout, with no terminal; --quiet says nothing."""
    from viewer import api
    from viewer.cli import commands as cli

    monkeypatch.setattr(api, "ESTIMATE_WORK", 0)
    monkeypatch.setattr(cli, "ANNOUNCE_SECONDS", 0.0)
    out = tmp_path / "a.png"
    assert cli.main(["render", "--size", "16", "--backend", "numpy", "--impulses", "4",
                     "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert re.fullmatch(r"gabor: this render should take about \d+ s \(.*\)", lines[0])
    assert lines[1].startswith("gabor: wrote")
    assert cli.main(["render", "--size", "16", "--backend", "numpy", "--impulses", "4",
                     "--quiet", "--out", str(tmp_path / "b.png")]) == 0
    assert capsys.readouterr().out == ""


def _stderr_on_a_terminal(argv, tmp_path) -> tuple[int, str, str]:
    """`gabor ARGV` in a new interpreter with stderr on a pseudo-terminal (stdout a pipe) and
    the bar drawn from the first call: its exit status, stdout and what the terminal got."""
    import pty

    master, slave = pty.openpty()
    code = ("import sys; from viewer.cli import commands; commands.ProgressBar.SHOW_AFTER = 0; "
            f"sys.exit(commands.main({[str(a) for a in argv]!r}))")
    child = subprocess.Popen([sys.executable, "-c", code], cwd=REPO, stdin=subprocess.DEVNULL,
                             stdout=subprocess.PIPE, stderr=slave, text=True)
    os.close(slave)
    seen = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # EIO: the child closed its end
            break
        if not chunk:
            break
        seen += chunk
    os.close(master)
    out = child.stdout.read()
    return child.wait(timeout=60), out, seen.decode("utf-8", "replace")


def test_the_progress_bar_reaches_a_terminal_through_the_quieted_writer(tmp_path):
    """A streamed export writes its bands while OpenImageIO's fd 2 points at /dev/null; the
    bar still reaches the terminal, and ends at 100 % on a line of its own."""
    target = tmp_path / "a.png"
    code, out, terminal = _stderr_on_a_terminal(
        ["render", "--size", "32", "--backend", "numpy", "--impulses", "4", "--out", target],
        tmp_path)
    assert code == 0 and out.startswith("gabor: wrote") and target.exists()
    assert "gabor: [" in terminal and "100.0 %" in terminal and "s left" in terminal
    assert terminal.endswith("s left \r\n")


def test_panels_report_their_progress_panel_by_panel():
    """The whole-image `panels` export feeds the bar too: fractions rise to 1 over its four
    panels."""
    from viewer.api import render_scene

    heard = []
    render_scene(Scene(width=16, height=16, view="panels"), backend="numpy", progress=heard.append)
    assert heard == sorted(heard) and heard[-1] == 1.0 and len({int(4 * f) for f in heard}) >= 4


def test_a_spectrum_too_big_to_map_whole_is_told_its_raw_values_stream():
    """noise-spectrum's raw values stream, its display mapping does not: the refusal says
    --raw, and does not offer noise-spectrum as a streamed view."""
    from viewer.api import check_memory
    from viewer.io.images import Output

    for view, advice in (("noise-spectrum", "--raw"), ("periodogram", "(noise, kernel, plane")):
        with pytest.raises(ParamError, match="not streamed") as refused:
            check_memory(Scene(width=64, height=64, view=view), Output("a.png"), available=1)
        assert advice in str(refused.value) and "noise-spectrum, " not in str(refused.value)


def test_fast_path_help_names_llvmpipe():
    result = gabor_here("render", "--help")
    assert "llvmpipe" in " ".join(result.stdout.split())


def test_whole_image_views_that_cannot_fit_are_refused_at_once(tmp_path):
    result = gabor_here("render", "--size", "65536", "--view", "periodogram",
                        "--out", tmp_path / "p.png")
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert re.match(r"gabor: error: --size: .*needs about 224\.0 GiB", result.stderr)
    assert not (tmp_path / "p.png").exists()


def test_memory_estimate_counts_what_is_not_streamed():
    from viewer.api import check_memory, memory_needed
    from viewer.core.model.checks import ParamError
    from viewer.io.images import Output

    png, exr = Output("x.png"), Output("x.exr", raw=True)
    assert memory_needed(Scene(width=100, height=50), png) == 0  # streamed
    assert memory_needed(Scene(width=100, height=50, view="periodogram"), exr) == 28 * 5000
    assert memory_needed(Scene(width=100, height=50, view="panels"), png) == 32 * 4 * 5000
    assert memory_needed(Scene(width=10, height=10, view="noise-spectrum",
                               colormap="magma"), png) == 44 * 100
    with pytest.raises(ParamError, match="needs about"):
        check_memory(Scene(width=100, height=50, view="panels"), png, available=1000)
    check_memory(Scene(width=100, height=50, view="panels"), png, available=10**9)


def test_taper_is_stored_and_reproduced(tmp_path):
    first, second = tmp_path / "a.exr", tmp_path / "b.exr"
    assert_ok(render("--size", "64", "--view", "periodogram", "--taper", "hann", "--raw",
                     "--out", first))
    assert_ok(render("--params-from", first, "--out", second))
    (ours, record), (theirs, _) = read(first), read(second)
    assert record["scene"]["taper"] == "hann" and np.array_equal(ours, theirs)
    bad = render("--taper", "hamming", "--out", tmp_path / "c.png")
    assert bad.returncode == 2 and bad.stderr.startswith("gabor: error: --taper:")


@pytest.mark.parametrize("args, words", [
    (("--window", "--out", "OUT"), "--out: does not apply to gabor bench --window"),
    (("--mesh", "--quick"), "--quick: does not apply to gabor bench --mesh"),
    (("--fit", "--mesh"), "--mesh: does not apply to gabor bench --fit"),
    (("--window", "--fit"), "--fit: does not apply to gabor bench --window"),
    (("--scale", "100"), "--scale: expected an integer 512 … 65536, got '100'"),
    (("--scale", "4096", "--quick"), "--quick: does not apply to gabor bench --scale"),
    (("--quick", "--out", "NOWHERE"), "--out: folder")])
def test_bench_refuses_at_once_what_it_cannot_do(args, words, tmp_path):
    """--window, --fit and --mesh each run alone (--quick, --out or another of them is exit
    2), and --out is checked before minutes of timing; nothing written."""
    places = {"OUT": tmp_path / "b.json", "NOWHERE": tmp_path / "no" / "b.json"}
    result = gabor_here("bench", *[str(places.get(a, a)) for a in args])
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith(f"gabor: error: {words}"), result.stderr
    assert len(result.stderr.splitlines()) == 1 and list(tmp_path.iterdir()) == []


WITHOUT_IMGUI = """
import sys
class NotInstalled:  # as after `pip install .` without the window's extra
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] == "imgui_bundle":
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
sys.meta_path.insert(0, NotInstalled())
from viewer.cli import main
sys.exit(main(["preview", "--frames", "1", "--screenshot", sys.argv[1]]))
"""


def test_preview_without_the_window_extra_says_what_to_install(tmp_path):
    """No imgui-bundle: one line naming the extra to install, exit 1, no traceback, nothing
    written (not `ModuleNotFoundError: No module named 'imgui_bundle'`)."""
    proc = subprocess.run([sys.executable, "-c", WITHOUT_IMGUI, str(tmp_path / "s.png")],
                          capture_output=True, text=True, timeout=60, cwd=REPO)
    assert proc.returncode == 1 and proc.stdout == "", proc.stderr
    assert proc.stderr.startswith("gabor: error: the preview window needs imgui-bundle")
    assert "pip install '.[window]'" in proc.stderr and len(proc.stderr.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("flag, value, meant", [
    ("--mode", "iso", "isotropic"), ("--colormap", "virdis", "viridis"),
    ("--preset", "report-iso", "report-iso-1 or report-iso-2")])
def test_wrong_values_get_a_suggestion(tmp_path, flag, value, meant):
    result = gabor_here("render", flag, value, "--size", 8, "--out", tmp_path / "a.png")
    assert result.returncode == 2 and len(result.stderr.splitlines()) == 1
    assert result.stderr.rstrip().endswith(f"got {value!r} (did you mean {meant}?)")


def test_gabor_alone_prints_a_usage_line():
    result = gabor_here()
    assert result.returncode == 2 and result.stdout == ""
    assert re.fullmatch(r"usage: gabor \{render,preview,snippet,fit,bench,info\} .*--help\)\n",
                        result.stderr)


@pytest.mark.parametrize("argv", [[], ["no-such.glsl"], ["a.glsl", "b.glsl"]])
def test_the_shader_inliner_refuses_in_one_line(argv, capsys):
    from viewer.gl.shaders import main

    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.splitlines()) == 1
    assert main(["gabor.glsl"]) == 0 and "#define FNC_" in capsys.readouterr().out
