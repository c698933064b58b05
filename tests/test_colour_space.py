"""The colour spaces files declare (docs/spec.md §4 Colour): float files of display values
hold the PNG's sRGB-encoded codes and say so (OpenImageIO's srgb_rec709_scene, EXR
chromaticities Rec.709/D65), raw values are tagged as data, and a colour-managed reader
(OpenImageIO's OCIO) decodes the display values by the sRGB formula of IEC 61966-2-1."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import gabor_here

OIIO = pytest.importorskip("OpenImageIO")


def spec_of(path):
    image = OIIO.ImageInput.open(str(path))
    try:
        return image.spec()
    finally:
        image.close()


def srgb_to_linear(v):
    """IEC 61966-2-1's decoding."""
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def render(tmp_path, name, *args):
    out = tmp_path / name
    result = gabor_here("render", "--quiet", "--size", "24x16", "--colormap", "magma", *args,
                        "--out", str(out))
    assert result.returncode == 0, result.stderr
    return out


def test_float_display_values_are_the_pngs_codes_tagged_srgb(tmp_path):
    png, exr, tif = (render(tmp_path, name) for name in ("a.png", "a.exr", "a.tif"))
    codes = OIIO.ImageBuf(str(png)).get_pixels(OIIO.UINT8).astype(np.float64) / 255.0
    for path in (exr, tif):
        values = OIIO.ImageBuf(str(path)).get_pixels(OIIO.FLOAT)
        assert np.abs(values - codes).max() <= 0.5 / 255 + 1e-7  # the same numbers, unquantised
        assert spec_of(path).getattribute("oiio:ColorSpace") == "srgb_rec709_scene"
    assert np.allclose(spec_of(exr).getattribute("chromaticities"),
                       (0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290), atol=1e-6)
    assert b"sRGB" in png.read_bytes()[:200]  # the PNG's sRGB chunk, as before


def test_a_colour_managed_reader_decodes_srgb(tmp_path):
    exr = render(tmp_path, "a.exr")
    image = OIIO.ImageBuf(str(exr))
    linear = OIIO.ImageBufAlgo.colorconvert(image, "srgb_rec709_scene", "lin_rec709_scene")
    codes = image.get_pixels(OIIO.FLOAT).astype(np.float64)
    assert np.abs(linear.get_pixels(OIIO.FLOAT) - srgb_to_linear(codes)).max() < 1e-4


def test_raw_values_are_tagged_as_data(tmp_path):
    result = gabor_here("render", "--quiet", "--size", "8", "--raw", "--out",
                        str(tmp_path / "raw.exr"))
    assert result.returncode == 0, result.stderr
    assert spec_of(tmp_path / "raw.exr").getattribute("oiio:ColorSpace") == "data"
