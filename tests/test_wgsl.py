"""`gabor snippet --target wgsl`: the module is valid WGSL (naga, through wgpu's
create_shader_module) and, run by wgpu offscreen (lavapipe where there is no GPU), draws
`gabor render`'s picture within 1/255 on ≥ 99.9 % of pixels, for every mode, tileable noise,
every signal, the smooth kernel window, --zoom and solid noise's slices (--dim 3); its
override constants act; bad scenes are refused in one line."""

from __future__ import annotations

import base64
import functools
import html
import http.server
import json
import re
import shutil
import struct
import subprocess
import threading

import numpy as np
import pytest

from conftest import REPO, coarse, gabor_here
from viewer.api import picture, render_scene
from viewer.core import GaborParams, Scene
from viewer.core.model.presets import PRESETS
from viewer.core.blender.node import BlenderParams
from viewer.engines import registry, wgsl

wgpu = pytest.importorskip("wgpu", reason="wgpu not installed (pip install wgpu)")

ISO = GaborParams(**{**PRESETS["report-iso-1"].to_dict(), "seed": 2024})
ANISO = PRESETS["report-aniso-2"]
BAND = GaborParams(**{**ISO.to_dict(), "mode": "band-limited", "F0_min": 0.08, "F0_max": 0.25,
                      "omega_min": -0.4, "omega_max": 1.1})


TABLE = GaborParams(mode="spectrum-table", a=0.04, impulses=32, seed=5, atoms=(
    (0.1, 0.0, 1.0), (0.0, 0.08, 2.0), (-0.06, 0.05, 0.5), (0.03, -0.12, 1.5), (0.2, 0.1, 0.25)))


def smooth(params: GaborParams) -> GaborParams:
    """`params` with the smooth kernel window (--kernel-window smooth): the noise differs from
    the truncated one by more than 1/255 on most pixels, so a module ignoring it fails."""
    return GaborParams(**{**params.to_dict(), "kernel_window": "smooth"})


CASES = {  # widths multiples of 16: read_texture's rows are 256-byte aligned in RGBA32F
    "anisotropic-far": Scene(params=ANISO, width=96, height=64, center=(1e9, -1e9)),
    "isotropic": Scene(params=ISO, width=64, height=48, center=(10.0, 5.0)),
    "band-limited-far": Scene(params=BAND, width=64, height=48, center=(-3.5e9, 2.25e8)),
    "tileable": Scene(params=ISO, width=64, height=48, center=(1234.5, -777.0), tileable=True),
    "band-limited-tileable": Scene(params=BAND, width=80, height=72, center=(5e8, 3e8),
                                   tileable=True),
    "phasor-square": Scene(params=ISO, width=64, height=48, signal="phasor", profile="square",
                           duty=0.3),
    "phasor-sawtooth": Scene(params=BAND, width=64, height=48, signal="phasor",
                             profile="sawtooth"),
    "imag": Scene(params=BAND, width=64, height=48, signal="imag"),
    "intensity": Scene(params=ISO, width=64, height=48, signal="intensity"),
    "phase": Scene(params=ANISO, width=64, height=48, signal="phase", center=(-4e6, 7e5)),
    "anisotropic-omega0-1e308": Scene(params=GaborParams(**{**ANISO.to_dict(),
                                                            "omega0": 1e308}),
                                      width=64, height=48),  # reduced as gabor render does
    "smooth-isotropic": Scene(params=smooth(ISO), width=64, height=48, center=(10.0, 5.0)),
    "smooth-phasor-far": Scene(params=smooth(ANISO), width=64, height=48, center=(-4e6, 7e5),
                               signal="phasor"),
    "zoom4-anisotropic-far": Scene(params=ANISO, width=64, height=48, center=(1e9, -1e9),
                                   zoom=4.0),
    "zoom1/4-tileable": Scene(params=ISO, width=64, height=48, center=(33.0, -7.0), zoom=0.25,
                              tileable=True),
    # the spectrum table (shaders/lib/gabor_table.wgsl, the rows in a private array)
    "spectrum-table-far": Scene(params=TABLE, width=64, height=48, center=(1e9, -1e9)),
    "spectrum-table-phasor-tileable-zoom1/2": Scene(params=TABLE, width=64, height=48,
                                                    center=(77.0, 3.0), tileable=True,
                                                    zoom=0.5, signal="phasor"),
    # solid noise (--dim 3): the slice z, the direction, the elevations
    "solid-anisotropic-far": Scene(params=GaborParams(K=4.0, F0=0.2, seed=9), width=64,
                                   height=48, center=(-2.5e8, 4.5e7), dim=3, z=-321.25,
                                   direction=(0.3, -1.0, 0.6)),
    "solid-isotropic-zoom3": Scene(params=GaborParams(mode="isotropic", F0=0.15, seed=5),
                                   width=64, height=48, center=(1e9, 3e8), dim=3, z=7.0,
                                   zoom=3.0),
    "solid-band-limited": Scene(params=GaborParams(mode="band-limited", F0_min=0.08,
                                                   F0_max=0.2, omega_min=-0.4, omega_max=1.1,
                                                   seed=77),
                                width=64, height=48, center=(1234.5, -777.0), dim=3, z=55.5,
                                elevation_min=-0.2, elevation_max=0.8),
}


@pytest.fixture(scope="module")
def device():
    # Vulkan only: wgpu's GL backend would make an EGL context of its own current, and the
    # process's moderngl context (gabor render's) would then fail to create textures
    from wgpu.backends.wgpu_native.extras import set_instance_extras

    set_instance_extras(backends=["Vulkan"])
    try:
        adapter = wgpu.gpu.request_adapter_sync()
    except Exception as error:  # wgpu raises its own types for "no adapter"
        pytest.skip(f"no WebGPU adapter ({error}): apt-get install mesa-vulkan-drivers")
    if adapter is None:
        pytest.skip("no WebGPU adapter: apt-get install mesa-vulkan-drivers")
    return adapter.request_device_sync()


def module_of(scene: Scene) -> str:
    return registry.generate("wgsl", scene)


def view_block(scene: Scene) -> bytes:
    """GaborView: resolution, centerFrac, centerCell; the blender generator's BlenderView:
    resolution, center (Vector x, y), zoom."""
    if scene.generator == "blender":
        return struct.pack("<2f2ff12x", *scene.size, *scene.center, scene.zoom)
    anchor = scene.anchor()
    return struct.pack("<2f2f2i8x", *scene.size, *anchor.frac, *anchor.cell)


def draw(device, code: str, scene: Scene, constants: dict | None = None,
         table: bytes | None = None) -> np.ndarray:
    """The red channel of the module's fs_main over scene.size in RGBA32F, row 0 = top (WebGPU's
    framebuffer origin); `table`: the uniform buffer of binding 1."""
    width, height = scene.size
    module = device.create_shader_module(code=code)
    texture = device.create_texture(
        size=(width, height, 1), format=wgpu.TextureFormat.rgba32float,
        usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC)
    view = device.create_buffer_with_data(data=view_block(scene),
                                          usage=wgpu.BufferUsage.UNIFORM)
    pipeline = device.create_render_pipeline(
        layout="auto", vertex={"module": module, "entry_point": "vs_main"},
        fragment={"module": module, "entry_point": "fs_main", "constants": constants or {},
                  "targets": [{"format": wgpu.TextureFormat.rgba32float}]},
        primitive={"topology": wgpu.PrimitiveTopology.triangle_list})
    entries = [{"binding": 0, "resource": {"buffer": view}}]
    if table is not None:
        entries.append({"binding": 1, "resource": {"buffer": device.create_buffer_with_data(
            data=table, usage=wgpu.BufferUsage.UNIFORM)}})
    group = device.create_bind_group(layout=pipeline.get_bind_group_layout(0), entries=entries)
    encoder = device.create_command_encoder()
    rendering = encoder.begin_render_pass(color_attachments=[{
        "view": texture.create_view(), "load_op": wgpu.LoadOp.clear,
        "store_op": wgpu.StoreOp.store, "clear_value": (0, 0, 0, 0)}])
    rendering.set_pipeline(pipeline)
    rendering.set_bind_group(0, group)
    rendering.draw(3)
    rendering.end()
    device.queue.submit([encoder.finish()])
    data = device.queue.read_texture({"texture": texture}, {"bytes_per_row": width * 16},
                                     (width, height, 1))
    return np.frombuffer(data, np.float32).reshape(height, width, 4)[..., 0]


def assert_matches(got: np.ndarray, scene: Scene):
    """Within 1/255 of `gabor render`'s picture on ≥ 99.9 % of pixels; a real image."""
    want = picture(render_scene(scene, "gl", "egl"), scene)
    assert want.std() > 0.05
    error = np.abs(got.astype(np.float64) - want)
    assert np.mean(error <= 1.0 / 255.0) >= 0.999, (error.max(), np.mean(error <= 1 / 255))


@pytest.mark.parametrize("case", CASES)
def test_wgsl_module_draws_gabor_render(device, case):
    scene = CASES[case]
    assert_matches(draw(device, module_of(scene), scene), scene)


def test_table_from_a_host_binding_draws_gabor_render(device):
    """gabor_table.wgsl's gaborTable declared by the host as a uniform binding (1) and filled
    with viewer.core.l09.table's rows draws the same picture; other tables draw another."""
    from viewer.core.l09.table import table_rows
    from viewer.core.model.params import TABLE_MAX

    scene = CASES["spectrum-table-far"]
    code = module_of(scene)
    assert f"const GABOR_TABLE_SIZE: i32 = {TABLE_MAX};" in code
    start = code.index("var<private> gaborTable")
    code = code[:start] + ("@group(0) @binding(1) var<uniform> gaborTable: array<vec4<f32>, "
                           "GABOR_TABLE_SIZE>;") + code[code.index(");\n", start) + 2:]
    assert_matches(draw(device, code, scene, table=table_rows(TABLE.atoms).tobytes()), scene)
    other = table_rows(TABLE.atoms[::-1]).tobytes()
    want = picture(render_scene(scene, "gl", "egl"), scene)
    assert np.mean(np.abs(draw(device, code, scene, table=other) - want) > 1 / 255) > 0.5


FILTERED_CASES = {  # `gabor render --filter` (the analytic pixel filter) without the filter
    f"{name}-zoom{label}": dict(params=coarse(params) if zoom < 1 else params, width=64,
                                height=64, center=center, zoom=zoom)
    for name, params, center in (("anisotropic", ANISO, (1e9, -1e9)), ("isotropic", ISO,
                                 (10.0, 5.0)), ("band-limited", BAND, (-3.5e9, 2.25e8)),
                                 ("spectrum-table", TABLE, (4e8, -2e8)))
    for zoom, label in ((1.0, "1"), (0.25, "1/4"))}
# a table of low atoms beside a high F0 (unused by the table): the early exit's bound takes F = 0
FILTERED_CASES["spectrum-table-low-zoom1/16"] = dict(
    params=GaborParams(**{**TABLE.to_dict(), "F0": 0.5, "atoms": ((0.0, 0.004, 1.0),
                                                                 (0.003, -0.002, 2.0))}),
    width=48, height=32, center=(2e5, 1e5), zoom=1 / 16)
FILTERED_CASES["imag-zoom1/4"] = dict(params=coarse(BAND), width=64, height=64, zoom=0.25,
                                      signal="imag")
FILTERED_CASES["smooth-isotropic-zoom1/4"] = dict(params=smooth(coarse(ISO)), width=64,
                                                  height=48, zoom=0.25)
FILTERED_CASES.update({  # the slice of solid noise under an in-plane footprint
    "solid-isotropic-zoom1/4": dict(params=coarse(CASES["solid-isotropic-zoom3"].params),
                                    width=64, height=48, center=(1e9, 3e8), dim=3, z=7.0,
                                    zoom=0.25),
    "solid-anisotropic-zoom1/4": dict(params=coarse(CASES["solid-anisotropic-far"].params),
                                      width=64, height=48, center=(-2.5e8, 4.5e7), dim=3,
                                      z=-321.25, direction=(0.3, -1.0, 0.6), zoom=0.25)})


@pytest.mark.parametrize("case", FILTERED_CASES)
def test_filtered_module_draws_gabor_render_filter(device, case):
    """--filter: the module's analytically filtered noise (at the --zoom it bakes) is `gabor
    render --filter`'s within 1/255 on ≥ 99.9 % of pixels, and the filter shows: the
    unfiltered picture is off by more than that on most of them."""
    plain = Scene(**FILTERED_CASES[case])
    scene = Scene(**FILTERED_CASES[case], filter=True,
                  filter_width=0.8 if plain.signal == "imag" else 0.5)
    got = draw(device, registry.generate("wgsl", scene), scene)
    assert_matches(got, scene)
    unfiltered = picture(render_scene(plain, "gl", "egl"), plain)
    assert np.mean(np.abs(got - unfiltered) > 1.0 / 255.0) > 0.5


@pytest.mark.parametrize("params", [ANISO, ISO, BAND], ids=["anisotropic", "isotropic",
                                                              "band-limited"])
def test_filtered_variance_is_the_closed_form(device, params):
    """gaborVarianceFiltered(J, s, g) / gaborVariance(g), drawn by the module for a sheared,
    stretched J, is viewer.core.l09.filtering.variance's share within 1e-5 (f32)."""
    from viewer.core.l09 import filtering

    J, s = np.array([[2.5, 0.7], [-0.4, 1.3]]), 0.6
    scene = Scene(params=params, width=16, height=16, filter=True)
    matrix = ", ".join(repr(float(v)) for v in J.T.ravel())  # WGSL's columns
    code = registry.generate("wgsl", scene).replace(
        "    return vec4<f32>(v, v, v, 1.0);\n}",
        f"    let share = gaborVarianceFiltered(mat2x2<f32>({matrix}), {s!r}, g)"
        " / gaborVariance(g);\n    return vec4<f32>(share, v, v, 1.0);\n}")
    got = draw(device, code, scene)
    want = filtering.variance(params, filtering.footprint(J, s)) / params.variance
    assert 0.01 < want < 0.9
    assert np.allclose(got, want, rtol=1e-5, atol=0), (got[0, 0], want)


BLENDER_CASES = {  # the node's outputs over its Vector space (docs/spec.md §11)
    "2d-value": Scene(width=64, height=48, center=(0.5, 0.5), zoom=64.0, generator="blender"),
    "2d-a0.5-phase-far": Scene(width=64, height=48, center=(-310.2, 71.5), zoom=20.0,
                               generator="blender", signal="phase",
                               blender=BlenderParams(anisotropy=0.5, scale=3.0,
                                                     orientation=-2.0)),
    "3d-a0.5-intensity": Scene(width=48, height=48, center=(0.5, 0.5), zoom=48.0,
                               generator="blender", signal="intensity", dim=3, z=0.4,
                               direction=(0.2, -0.5, 0.7),
                               blender=BlenderParams(dim=3, anisotropy=0.5, z=0.4,
                                                     direction=(0.2, -0.5, 0.7))),
}


@pytest.mark.parametrize("case", BLENDER_CASES)
def test_blender_module_draws_gabor_render(device, case):
    """--generator blender: the node's output within 1e-4 of `gabor render`'s on ≥ 99.9 % of
    pixels (the phase where the intensity is ≥ 1e-3; its wrap at 0 ≡ 1 aside)."""
    scene = BLENDER_CASES[case]
    got = draw(device, registry.generate("wgsl", scene), scene).astype(np.float64)
    want = render_scene(scene, "gl", "egl").astype(np.float64)
    assert want.std() > 0.01
    error = np.abs(got - want)
    if scene.signal == "phase":
        error = np.minimum(error, 1.0 - error)  # modulo 1
    assert np.mean(error <= 1e-4) >= 0.999, (error.max(), np.mean(error <= 1e-4))


def test_naga_rejects_a_broken_module(device):
    """The validation is real: one wrong type in the library is an error naming it."""
    code = module_of(CASES["isotropic"]).replace("var k = 0;", "var k = 0.0;", 1)
    with pytest.raises(wgpu.GPUValidationError, match="k"):
        device.create_shader_module(code=code)


def test_override_constants_set_the_parameters(device):
    """A pipeline's constants replace the defaults: seed and mode set there draw the noise of
    those values."""
    scene = CASES["isotropic"]
    other = Scene(params=GaborParams(**{**ISO.to_dict(), "seed": 77, "mode": "anisotropic"}),
                  width=64, height=48, center=(10.0, 5.0))
    got = draw(device, module_of(scene), other, {"GABOR_SEED": 77, "GABOR_NOISE_MODE": 0})
    assert_matches(got, other)


def test_cli_writes_the_module_and_refuses_what_it_lacks(tmp_path):
    out = tmp_path / "gabor.wgsl"
    done = gabor_here("snippet", "--target", "wgsl", "--mode", "band-limited", "--out", out)
    assert done.returncode == 0, done.stderr
    text = out.read_text()
    assert text == wgsl.generate(BAND.__class__(**{**GaborParams().to_dict(),
                                                   "mode": "band-limited"}))
    assert "override GABOR_F0_MIN: f32" in text and "@fragment" in text
    solid = gabor_here("snippet", "--target", "wgsl", "--dim", "3", "--z", "12.5", "--zoom",
                       "4", "--mode", "isotropic", "--out", out)
    assert solid.returncode == 0, solid.stderr
    scene = Scene(params=GaborParams(mode="isotropic"), dim=3, z=12.5, zoom=4.0)
    assert out.read_text() == wgsl.generate3(scene.solid, 12.5, 4.0)
    assert "override GABOR_SLICE_Z: f32 = 12.5;" in out.read_text()
    assert "override GABOR_ZOOM: f32 = 4.0;" in out.read_text()
    table = gabor_here("snippet", "--target", "wgsl", "--params",
                       REPO / "tests" / "fixtures" / "legacy" / "spectrum-table.toml",
                       "--out", out)
    assert table.returncode == 0 and "var<private> gaborTable" in out.read_text(), table.stderr
    filtered = gabor_here("snippet", "--target", "wgsl", "--filter", "--params",
                          REPO / "tests" / "fixtures" / "legacy" / "spectrum-table.toml",
                          "--out", out)
    assert filtered.returncode == 0, filtered.stderr
    assert "gaborNoiseFiltered(" in out.read_text() and "gaborTable" in out.read_text()
    node = tmp_path / "node.toml"
    node.write_text('generator = "blender"\nzoom = 64.0\n')
    for flags, said in ((["--target", "glsl330", "--params", node], "set 64 there"),
                        (["--target", "wgsl", "--generator", "blender", "--zoom", "2"],
                         "BlenderView.zoom: set 2 there"),
                        (["--target", "shadertoy", "--generator", "blender", "--zoom", "2"],
                         "iResolution.y"),
                        (["--target", "osl", "--generator", "blender", "--zoom", "2"],
                         "scale the Coordinate"),
                        (["--target", "wgsl", "--dim", "3", "--signal", "phase"], "--dim")):
        refused = gabor_here("snippet", *flags, "--out", tmp_path / "x")
        assert refused.returncode == 2 and refused.stderr.count("\n") == 1, refused.stderr
        assert said in refused.stderr, refused.stderr
        assert not (tmp_path / "x").exists()
    assert gabor_here("snippet", "--target", "glsl330", "--params", node, "--zoom", "512",
                      "--out", out).returncode == 0  # the node's default frame: the unit square


def test_cli_filter_is_honoured_or_refused(tmp_path):
    """snippet --filter: wgsl draws the filtered noise (GABOR_FILTER_S the --filter-width; the
    slice of --dim 3 too), osl filters by default; the other targets (the GLSL ones at --dim
    3), --filter-width alone and Blender's node refuse in one line, exit 2, writing nothing."""
    out = tmp_path / "gabor.wgsl"
    done = gabor_here("snippet", "--target", "wgsl", "--filter", "--filter-width", "0.7",
                      "--out", out)
    assert done.returncode == 0, done.stderr
    text = out.read_text()
    assert "override GABOR_FILTER_S: f32 = 0.7;" in text and "gaborNoiseFiltered(view" in text
    solid = gabor_here("snippet", "--target", "wgsl", "--dim", "3", "--filter", "--out", out)
    assert solid.returncode == 0 and "gaborNoise3Footprint(vec3" in out.read_text(), solid.stderr
    osl = gabor_here("snippet", "--target", "osl", "--filter", "--filter-width", "0.7")
    assert osl.returncode == 0 and "int filtered = 1," in osl.stdout, osl.stderr
    assert "float filterWidth = 0.7," in osl.stdout
    for flags, named in ((["--target", "glsl330", "--dim", "3", "--filter"], "--filter"),
                         (["--target", "godot", "--filter"], "--filter"),
                         (["--target", "osl", "--dim", "3", "--filter"], "--filter"),
                         (["--target", "wgsl", "--filter-width", "0.7"], "--filter-width"),
                         (["--target", "wgsl", "--filter", "--generator", "blender"],
                          "--filter")):
        refused = gabor_here("snippet", *flags, "--out", tmp_path / "x")
        assert refused.returncode == 2 and refused.stderr.count("\n") == 1, refused.stderr
        assert refused.stderr.startswith(f"gabor: error: {named}:"), refused.stderr
        assert not (tmp_path / "x").exists()


# ---- examples/webgpu/ in headless Chromium: a second WGSL compiler (Tint, in Dawn) ----
CHROMIUM = shutil.which("chromium")
BROWSER = ["--headless", "--no-sandbox", "--no-first-run", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", "--enable-unsafe-webgpu",
           "--enable-features=Vulkan", "--virtual-time-budget=60000", "--dump-dom"]
PAGE_CASES = {  # shader flags, scene; 10⁹ px from the origin
    "anisotropic": ([], Scene(width=64, height=48, center=(1e9, -1e9))),
    "isotropic": (["--preset", "report-iso-2"],
                  Scene(params=PRESETS["report-iso-2"], width=64, height=48,
                        center=(1e9, -1e9))),
    "solid-anisotropic": (["--dim", "3", "--z", "-321.25", "--direction", "0.3,-1,0.6",
                           "--K", "4", "--F0", "0.2", "--seed", "9", "--zoom", "2"],
                          Scene(params=GaborParams(K=4.0, F0=0.2, seed=9), width=64,
                                height=48, center=(1e9, -1e9), dim=3, z=-321.25,
                                direction=(0.3, -1.0, 0.6), zoom=2.0)),
}


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (apt-get install chromium)")
@pytest.mark.parametrize("case", PAGE_CASES)
def test_webgpu_page_in_chromium_draws_gabor_render(tmp_path, case):
    from test_webgl import QuietHandler

    flags, scene = PAGE_CASES[case]
    for name in ("index.html", "gabor.js"):
        shutil.copy(REPO / "examples" / "webgpu" / name, tmp_path / name)
    made = gabor_here("snippet", "--target", "wgsl", *flags, "--out", tmp_path / "gabor.wgsl")
    assert made.returncode == 0, made.stderr
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(QuietHandler, directory=str(tmp_path)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        url = (f"http://127.0.0.1:{server.server_address[1]}/index.html?size="
               f"{scene.width}x{scene.height}&center={scene.center[0]!r},{scene.center[1]!r}"
               "&readback=1")
        done = subprocess.run([CHROMIUM, *BROWSER, f"--user-data-dir={tmp_path / 'profile'}",
                               url], capture_output=True, text=True, timeout=120)
    finally:
        server.shutdown()
        server.server_close()
    title = re.search(r"<title>(.*?)</title>", done.stdout, re.S)
    assert title, done.stderr[-1500:]
    page = json.loads(html.unescape(title.group(1)))
    if not page["ok"] and "adapter" in page["error"]:
        pytest.skip(f"Chromium has no WebGPU adapter here: {page['error']}")
    assert page["ok"], page["error"]
    text = re.search(r'<pre id="values"[^>]*>([^<]*)</pre>', done.stdout).group(1)
    got = np.frombuffer(base64.b64decode(text), np.float32).reshape(scene.height, scene.width)
    print(f"\n{case}: {page['adapter']}")
    assert_matches(got, scene)
