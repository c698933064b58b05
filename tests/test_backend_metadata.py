"""The backend is stored in the ``gabor:params`` record (docs/spec.md §4), so that
``gabor render --params-from`` re-renders a ``--backend numpy`` image with numpy and writes
the same bytes; an explicit ``--backend`` wins; files from before the key re-render with GL."""

from __future__ import annotations

import json

import numpy as np
import OpenImageIO as oiio
import pytest

from conftest import gabor_here
from viewer.io.images import METADATA_KEY, read

SCENE = ("--preset", "report-iso-2", "--seed", "1234", "--center", "100,-50", "--zoom", "2",
         "--size", "96x64")


def write_record(path, pixels, record: dict):
    """A float image carrying `record` as its metadata, written with OpenImageIO directly."""
    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], "float")
    spec.attribute(METADATA_KEY, json.dumps(record, sort_keys=True))
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), spec) and out.write_image(pixels) and out.close()


def render(*args):
    result = gabor_here("render", "--quiet", *args)
    assert result.returncode == 0, result.stderr
    return result


@pytest.mark.parametrize("name, extra", [("a.png", ("--bit-depth", "16")),
                                         ("a.exr", ("--raw",))], ids=["png16", "exr-raw"])
def test_numpy_image_reproduces_byte_for_byte(name, extra, tmp_path):
    first, second, gl = (tmp_path / (prefix + name[1:]) for prefix in "abg")
    render(*SCENE, *extra, "--backend", "numpy", "--out", first)
    render("--params-from", first, "--out", second)
    render(*SCENE, *extra, "--out", gl)
    assert read(first)[1]["backend"] == "numpy"
    assert first.read_bytes() == second.read_bytes()
    assert not np.array_equal(read(first)[0], read(gl)[0])  # GL would not reproduce it


def test_explicit_backend_overrides_the_stored_one(tmp_path):
    first, second = tmp_path / "a.exr", tmp_path / "b.exr"
    render(*SCENE, "--raw", "--backend", "numpy", "--out", first)
    render("--params-from", first, "--backend", "gl", "--out", second)
    (numpy_values, _), (gl_values, record) = read(first), read(second)
    assert record["backend"] == "gl"
    assert not np.array_equal(numpy_values, gl_values)  # float32 GLSL ≠ float64 numpy …
    assert np.abs(numpy_values - gl_values).max() < 1e-3  # … yet the same noise


def test_a_file_without_the_key_renders_with_gl(tmp_path):
    first, old, second, gl = (tmp_path / f"{n}.exr" for n in ("a", "old", "b", "gl"))
    render(*SCENE, "--raw", "--backend", "numpy", "--out", first)
    render(*SCENE, "--raw", "--out", gl)
    pixels, record = read(first)
    del record["backend"]  # as written before the backend was stored
    write_record(old, pixels, record)
    render("--params-from", old, "--out", second)
    assert read(second)[1]["backend"] == "gl"
    assert np.array_equal(read(second)[0], read(gl)[0])


def test_unknown_stored_backend_is_refused(tmp_path):
    first, bad = tmp_path / "a.exr", tmp_path / "bad.exr"
    render(*SCENE, "--raw", "--out", first)
    pixels, record = read(first)
    write_record(bad, pixels, {**record, "backend": "vulkan"})
    result = gabor_here("render", "--params-from", bad, "--out", tmp_path / "c.exr")
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1
    assert lines[0].startswith("gabor: error: --params-from") and "vulkan" in lines[0]


def test_metadata_carries_its_format_and_a_newer_one_is_refused(tmp_path):
    """Files record the metadata format (2); a record without one (format 1, as every file
    before it) still loads; one from a newer gabor is refused with one line."""
    from viewer.io.images import METADATA_FORMAT

    first, old, newer = tmp_path / "a.exr", tmp_path / "old.exr", tmp_path / "new.exr"
    render(*SCENE, "--raw", "--out", first)
    pixels, record = read(first)
    assert record["format"] == METADATA_FORMAT == 2
    write_record(old, pixels, {key: value for key, value in record.items() if key != "format"})
    render("--params-from", old, "--out", tmp_path / "b.exr")
    assert np.array_equal(read(tmp_path / "b.exr")[0], pixels)
    write_record(newer, pixels, {**record, "format": METADATA_FORMAT + 1})
    result = gabor_here("render", "--params-from", newer, "--out", tmp_path / "c.exr")
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1 and "format 3" in lines[0]
