"""Every error line is one short line (issue 30, docs/spec.md §5): a bad value is quoted to at
most 80 characters, a library's multi-line message is folded into one, whatever the input —
long paths, long lists, long strings in params files and in an image's metadata, damaged
images. One parametrised in-process run per case."""

from __future__ import annotations

import json
import struct
import zlib

import numpy as np
import OpenImageIO as oiio
import pytest

from conftest import gabor_here
from viewer.core.model.scene import Scene

LONG = "d" * 500
LINE_MAX = 300  # characters of the whole line: an 80-character quote, the valid choices, the file


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def _png_header(width: int, height: int, depth: int, colour: int) -> bytes:
    """A PNG signature and IHDR, nothing after: what OpenImageIO meets in a truncated file."""
    return b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, depth,
                                                            colour, 0, 0, 0))


def _forged(path, **changes):
    """An 8×8 PNG whose gabor:params holds the scene with `changes` (None drops nothing)."""
    scene = Scene().to_dict()
    scene.update(changes)
    record = {"version": "x", "scene": scene, "raw": False, "bit_depth": 8}
    spec = oiio.ImageSpec(8, 8, 1, "uint8")
    spec.attribute("gabor:params", json.dumps(record))
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), spec)
    out.write_image(np.zeros((8, 8, 1), np.float32))
    out.close()


def _files(folder):
    """The inputs the cases name, made in `folder`."""
    (folder / "colormap.toml").write_text(f'colormap = "{LONG}"\n')
    (folder / "key.toml").write_text(f"{LONG} = 1\n")
    (folder / "colormap.json").write_text(json.dumps({"colormap": LONG}))
    (folder / "key.json").write_text(json.dumps({LONG: 1}))
    (folder / "view.json").write_text(json.dumps({"view": [LONG]}))
    _forged(folder / "forged-colormap.png", colormap=LONG)
    _forged(folder / "forged-key.png", **{LONG: 1})
    _forged(folder / "forged-view.png", view=LONG)
    _forged(folder / "forged-params-key.png", params={**Scene().to_dict()["params"], LONG: 1})
    (folder / "cut.png").write_bytes(_png_header(16, 16, 8, 2))
    (folder / "huge.png").write_bytes(_png_header(65535, 65535, 16, 6) + _chunk(b"IEND", b""))
    deep = folder / ("f" * 250)
    deep.mkdir()
    for name in ("cut.png", "huge.png"):
        (deep / name).write_bytes((folder / name).read_bytes())


R = ("render", "--size", "8")
CASES = {  # name → (arguments, X/ standing for the test's folder; the exit code)
    "render --out in a missing long folder": ((*R, "--out", f"X/{LONG}/x.png"), 2),
    "render --out a long name": ((*R, "--out", f"X/{LONG}.png"), 2),
    "render --out a long folder's name": ((*R, "--out", f"X/{LONG}/"), 2),
    "snippet --out in a missing long folder": (("snippet", "--target", "glsl330", "--out",
                                               f"X/{LONG}/s.glsl"), 2),
    "materialx --out in a missing long folder": (("snippet", "--target", "materialx", "--out",
                                                 f"X/{LONG}/lib"), 2),
    "fit a long missing path": (("fit", f"X/{LONG}.png", "--out", "X/d.toml"), 2),
    "fit --out a long name": (("fit", "X/cut.png", "--out", f"X/{LONG}.toml"), 2),
    "fit 100 bandwidths": (("fit", "X/cut.png", "--out", "X/d.toml", "--bandwidths",
                            ",".join(["0.1"] * 100)), 2),
    "200 direction values": ((*R, "--dim", "3", "--direction", ",".join(["1"] * 200),
                              "--out", "X/x.png"), 2),
    "a long --colormap": ((*R, "--colormap", LONG, "--out", "X/x.png"), 2),
    "a long --mesh path": ((*R, "--view", "mesh", "--mesh", f"X/{LONG}.obj",
                            "--out", "X/x.png"), 2),
    "a long --params path": ((*R, "--params", f"X/{LONG}.toml", "--out", "X/x.png"), 2),
    "a long --params-from path": ((*R, "--params-from", f"X/{LONG}.png", "--out", "X/x.png"), 2),
    "toml colormap string": ((*R, "--params", "X/colormap.toml", "--out", "X/x.png"), 2),
    "toml long key": ((*R, "--params", "X/key.toml", "--out", "X/x.png"), 2),
    "json colormap string": ((*R, "--params", "X/colormap.json", "--out", "X/x.png"), 2),
    "json long key": ((*R, "--params", "X/key.json", "--out", "X/x.png"), 2),
    "json view list": ((*R, "--params", "X/view.json", "--out", "X/x.png"), 2),
    "metadata colormap name": ((*R, "--params-from", "X/forged-colormap.png",
                                "--out", "X/x.png"), 2),
    "metadata long key": ((*R, "--params-from", "X/forged-key.png", "--out", "X/x.png"), 2),
    "metadata long params key": ((*R, "--params-from", "X/forged-params-key.png",
                                  "--out", "X/x.png"), 2),
    "metadata long view": ((*R, "--params-from", "X/forged-view.png", "--out", "X/x.png"), 2),
    "params-from a PNG cut after IHDR": ((*R, "--params-from", "X/cut.png",
                                          "--out", "X/x.png"), 2),
    "fit a PNG cut after IHDR": (("fit", "X/cut.png", "--out", "X/d.toml"), 2),
    "params-from a 65535² RGBA16 header": ((*R, "--params-from", "X/huge.png",
                                            "--out", "X/x.png"), 2),
    "fit a 65535² RGBA16 header": (("fit", "X/huge.png", "--out", "X/d.toml"), 2),
    "fit a cut PNG in a long folder": (("fit", f"X/{'f' * 250}/cut.png", "--out", "X/d.toml"), 2),
    "params-from a 65535² header in a long folder": ((*R, "--params-from",
                                                      f"X/{'f' * 250}/huge.png",
                                                      "--out", "X/x.png"), 2),
}


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("inputs")
    _files(folder)
    return folder


@pytest.mark.parametrize("case", list(CASES))
def test_every_error_is_one_short_line(case, inputs):
    args, code = CASES[case]
    proc = gabor_here(*(a.replace("X/", f"{inputs}/") for a in args))
    lines = proc.stderr.splitlines()
    assert proc.returncode == code, (proc.returncode, proc.stderr[:600])
    assert len(lines) == 1 and lines[0].startswith("gabor: error: "), proc.stderr[:600]
    shown = lines[0].replace(str(inputs), "X")  # the test's own folder is no value of the case
    assert len(shown) <= LINE_MAX, shown
