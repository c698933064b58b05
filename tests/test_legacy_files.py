"""Files written before the restructuring of issue 24 still load and reproduce their pixels.

tests/fixtures/legacy holds small images rendered by the code of d7430de (the last commit
before the restructuring) with `bench/compare_versions.py --make-fixtures`; manifest.json
names the command that made each. They cover every view, signal and phasor profile, both
generators, dims 2 and 3, the pixel filter, tiles, layers, a spectrum-table design with a
display key, colour maps (names and stops), both backends, raw and display EXR, raw TIFF and
8/16-bit PNG. Their metadata has no format version: they stand for every file written before
one existed, so they are never rendered again with newer code.

For each file, ``gabor render --params-from FILE`` and the manifest's own command, run by
the current code, give its pixels (8-bit: within one code value on < 0.1 % of pixels; raw
floats within 1e-5 σ) and its metadata record (the same scene, raw, bit depth and backend;
new keys beside them allowed), which reads back into the Scene the old file reads into. The
mesh view's edge pixels are left out: its silhouettes and occlusion edges are anti-aliased
since issue 26, the old files' have one sample per pixel.

Colour is made in linear light since issue 26 (docs/spec.md §4): the files of LINEAR_LIGHT no
longer reproduce their pixels. For them the old rule is checked instead, on the current code's
display values v (the same numbers: raw values and grey files are unchanged): the old pixels
are shade · map(v) in display codes, where the map is a user gradient's stops interpolated in
their sRGB codes (within one code value), grey (within one code value: the shaded grey mesh,
whose Lambert shade multiplied the display code), or a named map, whose reduction to 32 stops
was re-chosen for linear light: two reductions of the same matplotlib table, the old within
0.65/255 and the new within 1.01/255 of it, so within 1.66 + 1 (two roundings) < 3, i.e. 2 code
values (measured on 10⁵ values: at most 1.2/255 apart, 0.3/255 on average).
"""

from __future__ import annotations

import json
import shlex

import numpy as np
import pytest

from conftest import REPO, gabor_here

FIXTURES = REPO / "tests" / "fixtures" / "legacy"
MANIFEST = json.loads((FIXTURES / "manifest.json").read_text())["files"]
INPUTS = ("spectrum-table.toml", "layers.toml")  # the fixtures' params files
LEGACY_KEYS = {"version", "scene", "raw", "bit_depth", "backend"}  # a d7430de record's keys

RAW_TOLERANCE = 1e-5  # raw floats: in units of σ (or the file's peak, raw_unit)
DISPLAY_TOLERANCE = 1e-5  # display floats (EXR without --raw), in [0, 1]
CODE_SHARE = 1e-3  # integer files: pixels off by one 8-bit code value, at most this share
NOISE_VIEWS = ("noise", "plane", "mesh", "mesh-uv")  # raw value: the noise N itself
LINEAR_LIGHT = {  # the files whose pixels changed with linear light (issue 26), and why
    "viridis-png.png": "named map", "magma-png16.png": "named map",
    "inferno-png.png": "named map", "plasma-png.png": "named map",
    "cividis-exr.exr": "named map", "layers-png.png": "gradient", "layers-exr.exr": "gradient",
    "mesh-png.png": "shade", "mesh-orbit-png.png": "shade", "mesh-viridis-png.png": "named map",
}
OLD_RULE_CODES = {"named map": 2, "gradient": 1, "shade": 1}  # 8-bit code values (see above)


def stored(path):
    """An image's pixels as stored (8/16-bit files as their integer codes, float64), its
    pixel type ('uint8', 'uint16', 'float') and its gabor:params record, parsed."""
    import OpenImageIO as oiio

    image = oiio.ImageInput.open(str(path))
    assert image is not None, oiio.geterror()
    try:
        spec = image.spec()
        pixels = image.read_image(format="float").astype(np.float64)
        text = spec.get_string_attribute("gabor:params") or \
            spec.get_string_attribute("ImageDescription")
    finally:
        image.close()
    kind = str(spec.format)
    codes = {"uint8": 255, "uint16": 65535}
    if kind in codes:
        pixels = np.rint(pixels * codes[kind])
    return pixels, kind, json.loads(text)


def scene_of(path):
    """The Scene and output settings the current code reads from an image's metadata."""
    from viewer.io.images import read_metadata

    return read_metadata(path)


def raw_unit(path, record: dict, old: np.ndarray) -> float:
    """The unit of raw differences: the scene's σ where the raw value is the noise (L09's
    value or imaginary part in the noise, plane and mesh views), else the old file's peak
    |value| (kernels, spectra, phases, intensities, phasors, the Blender node's outputs)."""
    scene = record["scene"]
    if (scene["view"] in NOISE_VIEWS and scene.get("signal", "value") in ("value", "imag")
            and scene.get("generator", "l09") == "l09"):
        return float(scene_of(path)[0].sigma)
    return float(np.abs(old).max())


def assert_same_pixels(fixture, again):
    """`again` holds `fixture`'s pixels, within the tolerances of issue 24 (module docstring);
    a file of LINEAR_LIGHT the old rule's instead (assert_old_rule)."""
    if fixture.name in LINEAR_LIGHT:
        return assert_old_rule(fixture, again)
    old, kind, record = stored(fixture)
    new, new_kind, _ = stored(again)
    assert (new_kind, new.shape) == (kind, old.shape)
    delta = np.abs(new - old)
    if kind == "float":
        unit = raw_unit(fixture, record, old) if record["raw"] else 1.0
        tolerance = RAW_TOLERANCE if record["raw"] else DISPLAY_TOLERANCE
        assert unit > 0
        assert delta.max() <= tolerance * unit, f"max |Δ| {delta.max() / unit:.3g} × {unit:.3g}"
        return
    if record["scene"]["view"] == "mesh":  # anti-aliased edges since issue 26:
        delta = np.where(edge_pixels(fixture)[..., None], 0.0, delta)  # edge pixels may differ
    one_code = 257 if kind == "uint16" else 1  # one 8-bit code value in the file's codes
    off = np.count_nonzero(delta.max(axis=-1) > (1 if kind == "uint16" else 0))
    assert delta.max() <= one_code, f"max |Δ| {delta.max():.0f} codes"
    assert off < CODE_SHARE * old.shape[0] * old.shape[1], f"{off} pixels differ"


def assert_old_rule(fixture, again):
    """A file of LINEAR_LIGHT: its old pixels are the old rule's on the current display
    values, within OLD_RULE_CODES (module docstring); the new file has its shape and differs
    from it (the change is real), its interior mesh pixels the new rule's."""
    from viewer import api
    from viewer.core.image import colormap
    from viewer.core.image.display import display_value
    from viewer.pipeline.choose import headless

    old, kind, record = stored(fixture)
    new, new_kind, _ = stored(again)
    assert (new_kind, new.shape) == (kind, old.shape)
    scene = scene_of(fixture)[0]
    shown = display_value(api.render_scene(scene, record["backend"]), scene).astype(np.float64)
    why = LINEAR_LIGHT[fixture.name]
    if why == "gradient":
        values, colors = colormap.stops(scene.colormap)
        shown = np.stack([np.interp(shown, values, colors[:, k]) for k in range(3)], -1)
    elif why == "named map":
        shown = colormap.apply(shown, scene.colormap).astype(np.float64)
    else:
        shown = shown[..., None]
    inside = np.ones(old.shape[:2], bool)
    if scene.view == "mesh":
        shade, coverage = headless("egl").shading(scene)
        shown = shown * (shade if scene.shading else coverage)[..., None]
        inside = ~edge_pixels(fixture)
    codes = {"uint8": 255.0, "uint16": 65535.0}.get(kind, 1.0)
    level = codes / 255.0 if kind != "float" else 1.0 / 255.0
    delta = np.abs(old - shown * codes)[inside]
    assert delta.max() <= (OLD_RULE_CODES[why] + 0.5) * level, \
        f"max |Δ| {delta.max() / level:.2f} code values"
    changed = level if kind != "float" else 10 * DISPLAY_TOLERANCE
    assert np.abs(new - old)[inside].max() >= changed, "unchanged: drop it from LINEAR_LIGHT"


def edge_pixels(fixture) -> np.ndarray:
    """The mesh view's edge pixels (silhouettes, occlusion edges, creases:
    viewer.core.surface.edges): supersampled since issue 26, where the old files have one
    sample per pixel."""
    from viewer.pipeline.choose import headless

    backend = headless("egl")
    scene = scene_of(fixture)[0]
    edge = np.zeros(scene.width * scene.height, bool)
    edge[backend.edge_samples(scene)["pixels"]] = True
    return edge.reshape(scene.height, scene.width)


def assert_same_file(fixture, again):
    """`again`, written by the current code, has `fixture`'s pixels (assert_same_pixels), the
    same scene record and output settings in its metadata (keys added beside them, such as a
    format version, are allowed), and reads back into an equal Scene."""
    assert_same_pixels(fixture, again)
    old, new = stored(fixture)[2], stored(again)[2]
    assert {key: new.get(key) for key in LEGACY_KEYS - {"version"}} == \
        {key: old[key] for key in LEGACY_KEYS - {"version"}}
    assert scene_of(again) == scene_of(fixture)  # the Scene, raw, bit depth and backend


def manifest_argv(name: str, out) -> list[str]:
    """The manifest's command for fixture `name`, writing to `out` instead."""
    words = shlex.split(MANIFEST[name])
    assert words[:2] == ["gabor", "render"]
    return [str(out) if word == name else word for word in words[1:]] + ["--quiet"]


@pytest.mark.parametrize("name", sorted(MANIFEST))
def test_params_from_reproduces_legacy_file(name, tmp_path):
    fixture = FIXTURES / name
    again = tmp_path / f"again{fixture.suffix}"
    done = gabor_here("render", "--params-from", fixture, "--out", again, "--quiet")
    assert done.returncode == 0, done.stderr
    assert_same_file(fixture, again)


@pytest.mark.parametrize("name", sorted(MANIFEST))
def test_legacy_command_gives_the_same_file(name, tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)  # the manifest's paths are relative to the repository root
    fixture = FIXTURES / name
    again = tmp_path / f"again{fixture.suffix}"
    done = gabor_here(*manifest_argv(name, again))
    assert done.returncode == 0, done.stderr
    assert_same_file(fixture, again)


def test_manifest_lists_every_fixture():
    files = {path.name for path in FIXTURES.iterdir()} - {"manifest.json", *INPUTS}
    assert files == set(MANIFEST)
    assert all(f" {name}" in command for name, command in MANIFEST.items())


def test_linear_light_lists_only_colour_and_shaded_files():
    """LINEAR_LIGHT names colour files and shaded grey meshes only: raw values, unshaded and
    flat grey pictures keep their pixels."""
    for name in LINEAR_LIGHT:
        record = stored(FIXTURES / name)[2]
        scene = record["scene"]
        assert not record["raw"], name
        assert scene["colormap"] != "grey" or (scene["view"] == "mesh"
                                              and scene.get("shading", True)), name
    assert set(LINEAR_LIGHT) <= set(MANIFEST)


def test_fixtures_are_legacy_files():
    """Written by d7430de's code: its record's keys only, so a fixture rendered again by
    newer code (a format version, new keys) shows here."""
    for name in MANIFEST:
        record = stored(FIXTURES / name)[2]
        assert set(record) == LEGACY_KEYS, name
        assert record["version"] == "0.1.0", name


def test_fixtures_cover_every_setting():
    """Every view, signal, profile, generator, dim, mode, colour map, backend and file kind
    of d7430de has a fixture, and so do the filter, tiles, layers, a design's display key and
    the mesh views' options."""
    seen: dict[str, set] = {}

    def saw(key, value):
        seen.setdefault(key, set()).add(json.dumps(value, sort_keys=True))

    for name in MANIFEST:
        _, kind, record = stored(FIXTURES / name)
        scene = record["scene"]
        saw("view", scene["view"])
        saw("signal", scene.get("signal", "value"))
        saw("profile", scene.get("profile", "sine"))
        saw("generator", scene.get("generator", "l09"))
        saw(f"dim of {scene.get('generator', 'l09')}", scene.get("dim", 2))
        saw("mode", scene["params"]["mode"])
        saw("colormap", scene["colormap"] if isinstance(scene["colormap"], str) else "stops")
        saw("backend", record["backend"])
        saw("file", (name.rsplit(".", 1)[1], kind, record["raw"]))
        for key in ("filter", "tileable", "display", "surface_noise", "shading", "taper"):
            saw(key, scene.get(key))
        saw("layers", bool(scene["layers"]))
    expected = {
        "view": {"noise", "kernel", "kernel-spectrum", "noise-spectrum", "periodogram", "panels",
                 "plane", "mesh", "mesh-uv"},
        "signal": {"value", "imag", "phase", "intensity", "phasor"},
        "profile": {"sine", "sawtooth", "square"},
        "generator": {"l09", "blender"}, "dim of l09": {2, 3}, "dim of blender": {2, 3},
        "mode": {"anisotropic", "isotropic", "band-limited", "spectrum-table"},
        "colormap": {"grey", "viridis", "magma", "inferno", "plasma", "cividis", "stops"},
        "backend": {"gl", "numpy"}, "layers": {False, True}, "tileable": {False, True},
        "filter": {None, True}, "surface_noise": {None, "surface", "solid"},
        "shading": {None, True, False}, "taper": {None, "hann"},
        "file": {("exr", "float", True), ("exr", "float", False), ("png", "uint8", False),
                 ("png", "uint16", False), ("tif", "float", True)},
    }
    for key, values in expected.items():
        assert {json.dumps(value) for value in values} <= seen[key], key
    assert len(seen["display"]) == 2  # none, and a design's
