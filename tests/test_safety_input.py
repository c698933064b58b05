"""Never crash on input (issue 11): extreme values, hostile params files and metadata, huge
values in error lines, the Python API's errors, argparse's messages. Bad input → exit 2 with
one line naming the flag or key; valid extremes render finite images."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading

import numpy as np
import OpenImageIO as oiio
import pytest

import viewer
from conftest import REPO, gabor_here
from viewer.core.model.checks import ParamError
from viewer.core.model.params import K_RANGE, GaborParams
from viewer.core.model.scene import MESH_VIEWS, VIEWS, Scene
from viewer.io.images import read
from viewer.io.paramsfile import PARAMS_FILE_MAX

WAIT = 60


def error_line(proc, code: int = 2, *needles) -> str:
    assert proc.returncode == code, (proc.returncode, proc.stdout, proc.stderr[:500])
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("gabor: error: "), proc.stderr[:500]
    assert "Traceback" not in proc.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


def render(tmp_path, *args):
    return gabor_here("render", "--size", "16", *args, "--out", tmp_path / "x.png")


# --------------------------------------------------------------------------- 4. extreme values

@pytest.mark.parametrize("value", ["1e200", "1e-308", "1e39", "1e11", "9e-11", "1e308"])
def test_K_outside_its_range_exits_2_naming_it(value, tmp_path):
    error_line(render(tmp_path, "--K", value), 2, "--K", "1e-10", "1e10")


FLAT_VIEWS = [v for v in VIEWS if v not in ("panels", *MESH_VIEWS)]  # the mesh views need a
# mesh and GL: tests/test_mesh_render.py


@pytest.mark.parametrize("K", K_RANGE)
@pytest.mark.parametrize("view", FLAT_VIEWS)
def test_extreme_K_renders_finite_values_on_both_backends(K, view):
    """Both ends of K's range in every view: finite, and GL = numpy up to float32 rounding
    (K only scales: values over K are those of K = 1)."""
    params = GaborParams(K=K, a=0.02, F0=0.1, impulses=16)
    scene = Scene(params=params, width=24, height=16, view=view)
    gl, ref = (viewer.render_scene(scene, backend) for backend in ("gl", "numpy"))
    unit = viewer.render_scene(Scene(params=GaborParams(a=0.02, F0=0.1, impulses=16), width=24,
                                     height=16, view=view), "numpy")
    power = 2 if view in ("noise-spectrum", "periodogram") else 1
    assert np.isfinite(gl).all() and np.isfinite(ref).all()
    scale = float(np.abs(unit).max()) * K**power
    np.testing.assert_allclose(gl, ref, rtol=0, atol=2e-4 * scale)
    np.testing.assert_allclose(ref / K**power, unit, rtol=1e-5, atol=1e-5 * float(np.abs(unit).max()))


@pytest.mark.parametrize("K", K_RANGE)
def test_extreme_K_with_the_largest_spectra_stays_finite(K):
    """a = 0.001 with 1024 impulses gives the largest K²-scaled spectra; a = 1 the smallest."""
    for a in (0.001, 1.0):
        params = GaborParams(K=K, a=a, F0=0.0, impulses=1024)
        for view in FLAT_VIEWS:
            scene = Scene(params=params, width=16, height=16, view=view)
            for backend in ("gl", "numpy"):
                assert np.isfinite(viewer.render_scene(scene, backend)).all(), (a, view, backend)


@pytest.mark.parametrize("omega", [1e308, -1e300, 1e10, 2 * np.pi + 1e-3])
def test_huge_orientations_agree_between_gl_and_numpy(omega):
    """ω0 reduced modulo 2π in float64 on the host: GL sees a small angle, as numpy does."""
    for params in (GaborParams(omega0=omega, impulses=16),
                   GaborParams(mode="band-limited", omega_min=omega, omega_max=omega + 1.0,
                               impulses=16) if abs(omega) < 1e15 else
                   GaborParams(mode="band-limited", omega_min=omega, omega_max=omega,
                               impulses=16)):
        for view in ("noise", "kernel"):
            scene = Scene(params=params, width=32, height=24, view=view)
            gl, ref = (viewer.render_scene(scene, b) for b in ("gl", "numpy"))
            assert np.isfinite(gl).all() and np.isfinite(ref).all()
            np.testing.assert_allclose(gl, ref, atol=2e-3 * float(np.abs(ref).max()))


def test_orientation_span_beyond_a_turn_exits_2(tmp_path):
    error_line(render(tmp_path, "--mode", "band-limited", "--omega-min", "-1e308",
                      "--omega-max", "1e308"), 2, "--omega-max", "2π")


def test_angles_in_range_reach_the_renderers_unchanged():
    """Values in [−2π, 2π] are not touched: normal renders keep their bytes."""
    p = GaborParams(omega0=-2.5, mode="band-limited", omega_min=-6.0, omega_max=0.2)
    assert p.angles == (-2.5, -6.0, -6.0 + 6.2)
    assert GaborParams(omega0=1e10).angles[0] == pytest.approx(np.fmod(1e10, 2 * np.pi), abs=0)


# --------------------------------------------------------------------------- 6. numbers, nesting

DEEP = 3000


def _tamper(path, attribute: str):
    spec = oiio.ImageSpec(8, 8, 1, "uint8")
    spec.attribute("gabor:params", attribute)
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), spec)
    out.write_image(np.zeros((8, 8, 1), np.float32))
    out.close()


def _record(**changes) -> str:
    scene = Scene().to_dict()
    scene["params"].update(changes.pop("params", {}))
    return json.dumps({"version": "x", "scene": scene, "raw": False, "bit_depth": 8, **changes})


PARAMS_FILES = {  # name → (file name, text, words the error line must hold)
    "toml 400 digits": ("p.toml", "K = " + "9" * 400, ("--K",)),
    "json 400 digits": ("p.json", '{"zoom": ' + "9" * 400 + "}", ("--zoom",)),
    "toml 5000 digits": ("p.toml", "K = " + "9" * 5000, ("--params", "'K'", "digits")),
    "json 5000 digits": ("p.json", '{"K": ' + "9" * 5000 + "}", ("--K",)),
    "toml deep": ("p.toml", "K = " + "[" * DEEP + "]" * DEEP, ("--params", "nested")),
    "json deep": ("p.json", "[" * DEEP + "]" * DEEP, ("--params", "nested")),
    "json 1e999": ("p.json", '{"a": 1e999}', ("--a", "finite")),
}


@pytest.mark.parametrize("case", list(PARAMS_FILES))
def test_hostile_params_files_exit_2_naming_the_key(case, tmp_path):
    name, text, needles = PARAMS_FILES[case]
    (tmp_path / name).write_text(text)
    error_line(render(tmp_path, "--params", tmp_path / name), 2, *needles)


METADATA = {  # name → (gabor:params attribute, words the error line must hold)
    "400 digits": (_record(params={"K": 10**400}), ("--K",)),
    "5000 digits": (_record().replace('"K": 1.0', '"K": ' + "9" * 5000), ("--K",)),
    "deep": ('{"scene": ' + "[" * DEEP + "]" * DEEP + "}", ("--params-from", "nested")),
    "bit_depth Infinity": (_record().replace('"bit_depth": 8', '"bit_depth": Infinity'),
                           ("--params-from", "bit_depth")),
}


@pytest.mark.parametrize("case", list(METADATA))
def test_tampered_metadata_exits_2_naming_the_key(case, tmp_path):
    attribute, needles = METADATA[case]
    _tamper(tmp_path / "in.png", attribute)
    error_line(render(tmp_path, "--params-from", tmp_path / "in.png"), 2, *needles)


# --------------------------------------------------------------------------- 9. short lines

def test_error_lines_quote_at_most_80_characters_of_a_value(tmp_path):
    huge = "9x" * 60000  # 120 kB: near the kernel's limit for one argument
    for args in (("--size", huge), ("--K", huge), ("--center", huge), ("--bit-depth", huge),
                 ("--colormap", huge), ("--seed", huge)):
        line = error_line(render(tmp_path, *args), 2, args[0])
        assert len(line) < 300, (args[0], len(line))
    (tmp_path / "p.json").write_text(json.dumps({"view": "x" * 500_000}))
    assert len(error_line(render(tmp_path, "--params", tmp_path / "p.json"), 2, "--view")) < 300


# --------------------------------------------------------------------------- 10. params size

def test_params_file_reads_at_most_1_mib(tmp_path):
    link = tmp_path / "zero.toml"
    link.symlink_to("/dev/zero")
    error_line(render(tmp_path, "--params", link), 2, "--params", str(PARAMS_FILE_MAX))
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * PARAMS_FILE_MAX + "\nK = 2\n")
    error_line(render(tmp_path, "--params", big), 2, "--params", "1 MiB")


def test_params_from_a_fifo_and_a_process_substitution(tmp_path):
    fifo = tmp_path / "p.toml"
    os.mkfifo(fifo)
    writer = threading.Thread(target=lambda: fifo.write_text('K = 2.5\nsize = "8"\n'))
    writer.start()
    proc = gabor_here("render", "--params", fifo, "--out", tmp_path / "a.exr", "--raw")
    writer.join(timeout=WAIT)
    assert proc.returncode == 0, proc.stderr
    assert read(tmp_path / "a.exr")[1]["scene"]["params"]["K"] == 2.5
    command = (f"{sys.executable} -m viewer.cli render --params <(printf 'K = 3.5\\nsize = \"8\"') "
               f"--raw --out {tmp_path / 'b.exr'}")
    proc = subprocess.run(["bash", "-c", command], capture_output=True, text=True, cwd=REPO,
                          timeout=WAIT)
    assert proc.returncode == 0, proc.stderr
    assert read(tmp_path / "b.exr")[1]["scene"]["params"]["K"] == 3.5


# --------------------------------------------------------------------------- 11. Python API

API_CASES = {
    "no layers": (lambda: viewer.render([]), "--params"),
    "size (8,)": (lambda: viewer.render(GaborParams(), size=(8,)), "--size"),
    "center 5": (lambda: viewer.render(GaborParams(), center=5), "--center"),
    "4-D size": (lambda: viewer.render(GaborParams(), size=np.zeros((2, 2, 2, 2))), "--size"),
    "4-D center": (lambda: viewer.render(GaborParams(), center=np.zeros((2, 2, 2, 2))),
                   "--center"),
    "K 1e308": (lambda: GaborParams(K=1e308).sigma, "--K"),
    "4-D array saved": (lambda: viewer.save("/tmp/never.png", np.zeros((2, 2, 2, 2)),
                                            GaborParams()), "--array"),
}


@pytest.mark.parametrize("case", list(API_CASES))
def test_api_bad_arguments_raise_param_error(case):
    call, flag = API_CASES[case]
    with pytest.raises(ParamError) as caught:
        call()
    assert str(caught.value).startswith(f"{flag}: ") and "\n" not in str(caught.value)


@pytest.mark.parametrize("api, cli", [
    (lambda: viewer.render(GaborParams(), size=(8,)), None),
    (lambda: viewer.render(GaborParams(), center="5"), ("--center", "5")),
    (lambda: GaborParams(K=0.0), ("--K", "0")),
    (lambda: viewer.render(GaborParams(), size="70000"), ("--size", "70000"))])
def test_api_messages_are_the_command_lines(api, cli, tmp_path):
    with pytest.raises(ParamError) as caught:
        api()
    if cli:
        assert error_line(render(tmp_path, *cli)) == f"gabor: error: {caught.value}"


# --------------------------------------------------------------------------- 12. messages

@pytest.mark.parametrize("args, needles", [
    (("--bit-depth", "x"), ("--bit-depth:", "8, 16", "'x'")),
    (("--bit-depth", "12"), ("--bit-depth:", "8, 16")),
    (("--F0-min", "x", "--mode", "band-limited"), ("--F0-min:", "[0, 1]")),
    (("--sizee", "5"), ("--sizee", "did you mean --size?")),
    (("--frames", "3"), ("--frames:", "not a flag of this command", "gabor preview")),
    (("--gl", "vulkan"), ("--gl:", "auto, egl, osmesa")),
    (("--backend",), ("--backend:", "expected a value")),
])
def test_argparse_errors_read_like_the_others(args, needles, tmp_path):
    error_line(render(tmp_path, *args), 2, *needles)


@pytest.mark.parametrize("source, words", [("folder", "not a regular file"),
                                           ("/dev/null", "not a regular file"),
                                           ("truncated", "is damaged")])
def test_params_from_names_what_is_wrong(source, words, tmp_path):
    if source == "folder":
        source = tmp_path
    elif source == "truncated":
        good = tmp_path / "good.png"
        assert render(tmp_path, "--quiet").returncode == 0
        good.write_bytes((tmp_path / "x.png").read_bytes()[:40])  # the header cut short
        source = good
    line = error_line(render(tmp_path, "--params-from", source), 2, "--params-from", words)
    assert "no such file" not in line


# ------------------------------------------------------------------ issue 30: numbers

HUGE = "1" + "0" * 4999  # beyond Python's 4300-digit limit for int()


@pytest.mark.parametrize("args, flag", [
    (("render", "--size", "8", "--seed", HUGE, "--out", "X.png"), "--seed"),
    (("render", "--size", "8", "--tile", HUGE, "--out", "X.png"), "--tile"),
    (("render", "--size", "8", "--seed", "1" * 31, "--out", "X.png"), "--seed"),
    (("snippet", "--target", "glsl330", "--seed", HUGE), "--seed"),
    (("fit", "E.png", "--out", "X.toml", "--seed", HUGE), "--seed"),
    (("fit", "E.png", "--out", "X.toml", "--max-atoms", HUGE), "--max-atoms"),
    (("preview", "--frames", HUGE), "--frames"),
])
def test_integers_of_thousands_of_digits_exit_2_naming_the_flag(args, flag, tmp_path):
    args = [str(tmp_path / a) if a[0] in "XE" else a for a in args]
    line = error_line(gabor_here(*args), 2, flag)
    assert len(line) < 200 and "4300" not in line


@pytest.mark.parametrize("args, flag", [
    (("--bit-depth=",), "--bit-depth"), (("--preset=",), "--preset"),
    (("--bit-depth", "8", "--out", "X.exr"), "--bit-depth"),
    (("--bit-depth", "8", "--out", "X.tif"), "--bit-depth"),
    (("--impulses", "5e-324"), "--impulses"),
])
def test_empty_and_moot_values_exit_2(args, flag, tmp_path):
    args = [str(tmp_path / a) if a.startswith("X.") else a for a in args]
    out = [] if "--out" in args else ["--out", str(tmp_path / "x.png")]
    error_line(gabor_here("render", "--size", "8", *args, *out), 2, flag)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("direction", ["1e308,0,0", "1e-300,0,0", "5e-324,0,0"])
def test_directions_of_any_magnitude_are_normalised_without_overflow(direction, tmp_path):
    from viewer.core.solid.params import normalised

    assert normalised((1e154, 1e154, 1e154)) == pytest.approx((3 ** -0.5,) * 3, rel=1e-15)
    paths = [tmp_path / f"{name}.exr" for name in ("given", "unit")]
    for path, given in zip(paths, (direction, "1,0,0")):
        proc = gabor_here("render", "--dim", "3", "--direction", given, "--size", "16",
                          "--raw", "--out", path, "--quiet")
        assert proc.returncode == 0, proc.stderr
    assert np.array_equal(read(paths[0])[0], read(paths[1])[0])


@pytest.mark.parametrize("flags", [("--omega0", "1e308"), ("--omega0", "-7e15"),
                                   ("--mode", "band-limited", "--omega-min", "1e300",
                                    "--omega-max", "1e300")])
def test_snippet_angles_are_reduced_as_the_renderer_reduces_them(flags):
    from viewer.core.model.params import GaborParams

    proc = gabor_here("snippet", "--target", "glsl330", *flags)
    assert proc.returncode == 0, proc.stderr
    values = dict(zip(flags[::2], flags[1::2]))
    params = GaborParams(**{k[2:].replace("-", "_"): (v if k == "--mode" else float(v))
                            for k, v in values.items()})
    defines = dict(line.split()[1:3] for line in proc.stdout.splitlines()
                   if line.startswith("#define GABOR_OMEGA"))
    for name, want in zip(("GABOR_OMEGA0", "GABOR_OMEGA_MIN", "GABOR_OMEGA_MAX"), params.angles):
        if name in defines:
            assert float(defines[name]) == pytest.approx(want, abs=1e-12)
            assert abs(float(defines[name])) <= 2 * np.pi + 1e-9


def test_help_into_a_closed_pipe_exits_141():
    proc = subprocess.Popen([sys.executable, "-m", "viewer.cli", "render", "--help"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=REPO)
    proc.stdout.close()
    assert proc.wait(timeout=WAIT) == 141 and proc.stderr.read() == b""


# ------------------------------------------------------------------ issue 30: fit on valid extremes

def _texture(shape, seed=3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    noise = rng.standard_normal(shape)
    return 0.5 + 0.1 * (noise + np.roll(noise, 1, 1)) / 2 ** 0.5  # a little correlated


def test_fit_of_an_elongated_exemplar_gives_a_design():
    """1024×32: the fit grid has 8 bins on its short side, too few for the narrowest atom
    (the default bandwidths were empty: max() of an empty sequence)."""
    from viewer.core.fit.decompose import fit

    result = fit(_texture((32, 1024)))
    assert result.scene.layers and np.isfinite(result.gap)


def test_fit_of_huge_values_is_scaled_or_refused():
    """Values to 5e6 are fitted scaled (the periodogram's squares would overflow), the
    display carries the scale; a contrast beyond a design's 1e6 is exit 2 naming the
    exemplar (an EXR to 3e38 gave RuntimeWarnings, then ZeroDivisionError)."""
    import warnings

    from viewer.core.fit.decompose import fit

    plain = _texture((64, 64))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        small, big = fit(plain), fit(plain * 5e6)
    assert big.scene.display == pytest.approx(tuple(5e6 * v for v in small.scene.display),
                                              rel=1e-6)
    assert len(big.scene.layers) == len(small.scene.layers)
    with pytest.raises(ParamError, match="exemplar.*contrast"):
        fit(plain * 3e38)


# ------------------------------------------------------------------ issue 30: damaged inputs

def test_a_png_cut_before_its_iend_is_refused_by_params_from(tmp_path):
    good = tmp_path / "good.png"
    assert gabor_here("render", "--size", "16", "--out", good, "--quiet").returncode == 0
    cut = tmp_path / "cut.png"
    cut.write_bytes(good.read_bytes()[:-12])  # the IEND chunk gone, the pixels all there
    error_line(gabor_here("render", "--params-from", cut, "--out", tmp_path / "x.png"), 2,
               "--params-from", "IEND")


@pytest.mark.parametrize("face, refused", [("f 0 1 2", True), ("f 1 2 0", True),
                                          ("f 1/0 2/0 3/0", False), ("f 1 2 3 # 0", False),
                                          ("f -3 -2 -1", False)])
def test_obj_faces_with_vertex_index_0_are_refused(face, refused, tmp_path):
    from viewer.io.mesh import _check_obj_indices

    path = tmp_path / "m.obj"
    path.write_text(f"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n{face}\n")
    if refused:
        with pytest.raises(ParamError, match="index 0"):
            _check_obj_indices(str(path), "m.obj")
    else:
        _check_obj_indices(str(path), "m.obj")


def test_an_inf_vertex_is_one_line(tmp_path):
    path = tmp_path / "inf.obj"
    path.write_text("v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n")
    proc = subprocess.run([sys.executable, "-m", "viewer.cli", "render", "--mesh", str(path),
                           "--view", "mesh", "--size", "8", "--out", str(tmp_path / "x.png")],
                          capture_output=True, text=True, cwd=REPO, timeout=WAIT)
    error_line(proc, 2, "--mesh", "finite")


def test_params_from_a_device_names_the_size_limit(tmp_path):
    error_line(gabor_here("render", "--params", "/dev/zero", "--out", tmp_path / "x.png"), 2,
               "--params", "1 MiB")


# ------------------------------------------------------------------ issue 30: unused flags

UNUSED = [  # (the flag and its value, the flags under which the scene uses it)
    (("--camera-height", "5"), ("--view", "plane")),
    (("--pitch", "30"), ("--view", "plane")),
    (("--fov", "40"), ("--view", "plane")),
    (("--yaw", "10"), ("--view", "plane")),
    (("--fmax", "0.3"), ("--view", "kernel-spectrum")),
    (("--spectrum-window", "2"), ("--view", "noise-spectrum")),
    (("--spectrum-scale", "log"), ("--view", "periodogram")),
    (("--taper", "hann"), ("--view", "periodogram")),
    (("--filter-width", "1"), ("--filter",)),
    (("--F0-min", "0.02"), ("--mode", "band-limited")),
    (("--F0-max", "0.2"), ("--mode", "band-limited")),
    (("--omega-min", "0.1"), ("--mode", "band-limited")),
    (("--omega-max", "1"), ("--mode", "band-limited")),
    (("--zoom", "2", "--view", "plane"), ()),
    (("--tile", "32", "--backend", "numpy"), ()),
    (("--fast-path", "on", "--backend", "numpy"), ()),
]


@pytest.mark.parametrize("flags, using", UNUSED)
def test_a_flag_the_scene_does_not_use_exits_2_naming_it(flags, using, tmp_path):
    error_line(render(tmp_path, *flags), 2, flags[0], "applies to" if flags[0] != "--zoom"
               else "not --zoom")
    if using:
        proc = render(tmp_path, *flags, *using)
        assert proc.returncode == 0, proc.stderr


def test_snippet_size_needs_tileable():
    error_line(gabor_here("snippet", "--target", "glsl330", "--size", "64"), 2, "--size",
               "--tileable")
    assert gabor_here("snippet", "--target", "glsl330", "--size", "64",
                      "--tileable").returncode == 0


LONG = "d" * 300


@pytest.mark.parametrize("args", [
    ("fit", f"/nowhere/{LONG}.png", "--out", "X/d.toml"),
    ("fit", "X/e.png", "--out", f"X/{LONG}.txt"),
    ("fit", "X/e.png", "--out", "X/d.toml", "--bandwidths", ",".join(["0.1"] * 100)),
    ("render", "--dim", "3", "--direction", ",".join(["1"] * 200), "--out", "X/x.png"),
    ("render", "--size", "8", "--colormap", f"[{LONG}]", "--out", "X/x.png"),
])
def test_a_long_bad_value_is_quoted_to_80_characters(args, tmp_path):
    args = [a.replace("X/", f"{tmp_path}/") for a in args]
    (tmp_path / "e.png").write_bytes(b"")
    line = error_line(gabor_here(*args), 2)
    quoted_part = line[line.index("'"):]
    assert len(quoted_part) <= 81 and quoted_part.endswith("…"), line


def test_openimageio_messages_of_a_png_cut_after_its_header_are_one_line(tmp_path):
    good = tmp_path / "good.png"
    assert gabor_here("render", "--size", "16", "--out", good, "--quiet").returncode == 0
    cut = tmp_path / "cut.png"
    cut.write_bytes(good.read_bytes()[:33])  # the signature and IHDR only
    error_line(gabor_here("fit", cut, "--out", tmp_path / "d.toml"), 2, "--exemplar")
