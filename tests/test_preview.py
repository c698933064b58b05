"""The preview window's logic without a window: rows and previews, the live scheduler, user
shaders, hot reload, readouts, Export and the command line's checks (EGL, no display)."""

from __future__ import annotations

import dataclasses
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from viewer.preview import live, watch
from viewer.core.image import layers, readouts
from viewer.gl import shaderdir, shaders, usershader
from viewer.pipeline.glbackend import GLBackend
from viewer.api import export, render_scene
from viewer.io.images import Output, read, write_picture
from viewer.preview.live import Live
from viewer.preview.sources import RepeatSource, ShaderSource, ViewSource, repeat_scene, view_key
from viewer.core.model.presets import PRESETS
from viewer.preview.controls import SLIDER_RANGES, range_changes
from viewer.core import GaborParams, Layer, Scene
from viewer.gl.shaders import ShaderError
from viewer.gl.usershader import Inputs, UserShader, wrap
from viewer.preview.panels import pan, pixels_of, zoom_about
from conftest import REPO, gabor_here

EXAMPLES = REPO / "examples"
SMALL = Scene(params=GaborParams(impulses=16, seed=5), width=96, height=80,
              center=(123.25, -40.5), zoom=1.3)


# --- rows, previews, keys ------------------------------------------------------------------

@pytest.mark.parametrize("view", ["noise", "noise-spectrum", "kernel"])
def test_rows_are_bit_identical_to_the_whole_image(gl, view):
    scene = dataclasses.replace(SMALL, view=view)
    whole = gl.render(scene)
    parts = np.vstack([gl.render_rows(scene, a, b) for a, b in ((0, 7), (7, 50), (50, 80))])
    assert np.array_equal(parts, whole)


def test_preview_scene_keeps_the_frame():
    small = live.preview_scene(SMALL, 6)
    assert small.size == (16, 14) and small.zoom == pytest.approx(SMALL.zoom / 6)
    assert small.center == SMALL.center and small.fmax == SMALL.fmax
    assert live.preview_scene(SMALL, 1) is SMALL


def test_upscale_is_nearest_and_cropped():
    preview = np.arange(12.0).reshape(3, 4)
    big = live.upscale(preview, 11, 9, 3)
    assert big.shape == (9, 11)
    assert np.array_equal(big[:3, :3], np.zeros((3, 3))) and big[-1, -1] == 11


def test_preview_factors_fit_the_budget():
    costs = [1.0, 1.0, 1e-4, 2e-4]  # two heavy panels, two cheap ones
    factors = live.preview_factors(costs, 0.02, overhead=0.001)
    assert factors[2:] == [1, 1] and factors[0] == factors[1] > 1
    assert sum(0.001 + c / k**2 for c, k in zip(costs, factors)) <= 0.02
    finer = [k - 1 if k > 1 else 1 for k in factors]
    assert sum(0.001 + c / k**2 for c, k in zip(costs, finer)) > 0.02  # the finest that fits
    assert live.preview_factors([1e-4, 1e-4], 0.02) == [1, 1]
    assert live.preview_factors([1e6], 0.02) == [live.MAX_FACTOR]
    assert live.preview_factors([1.0], 0.02, overhead=0.03) == [live.MAX_FACTOR]


def test_frame_budget_leaves_the_target_to_the_ui():
    assert live.frame_budget([0.015, 0.016, 0.5]) == pytest.approx(live.TARGET_FRAME - 0.016)
    assert live.frame_budget([1.0]) == live.BUDGET_RANGE[0]
    assert live.frame_budget([0.0]) == live.BUDGET_RANGE[1]
    assert live.frame_budget([0.05], 0.05, share=0.5) == pytest.approx(0.025)  # a loaded machine


@pytest.mark.parametrize("overhead", [0.005, 0.02, 0.06, 0.14])
def test_refinement_gets_most_of_each_frame_however_loaded(overhead):
    """While nothing arrives the window spends most of each frame refining: frames of about
    100 ms on a quiet machine, and at least 3/5 of the frame drawing when the rest of the
    frame (the UI, other processes) takes long."""
    budget = live.refine_budget([overhead] * 5)
    assert budget / (budget + overhead) >= 0.6
    assert budget + overhead >= 0.099 and budget <= live.REFINE_RANGE[1]


def test_the_readout_says_what_the_budget_is_for():
    from types import SimpleNamespace

    from viewer.preview.plots import budget_words

    refining = SimpleNamespace(action="refine", drawing=0.08, refine_budget=0.09,
                               preview_budget=0.02)
    assert budget_words(refining).startswith("refining: drew 80 ms of its 90 ms (most of")
    previewing = SimpleNamespace(**{**vars(refining), "action": "preview", "drawing": 0.015})
    assert budget_words(previewing).startswith("previewing: drew 15 ms of its 20 ms")
    assert budget_words(SimpleNamespace(action="idle", drawing=0.0)) == "idle: nothing to draw"


CHANGES = {"K": 2.0, "a": 0.04, "F0": 0.1, "omega0": 1.0, "impulses": 20.0,
           "mode": "isotropic", "seed": 9}
FRAMES = {"center": (140.0, -40.5), "zoom": 2.0, "fmax": 0.4, "spectrum_scale": "log"}


@pytest.mark.parametrize("view", ["kernel", "noise", "kernel-spectrum", "noise-spectrum"])
def test_equal_keys_mean_equal_images(gl, view):
    """The scheduler skips a panel whose key did not change: its image must not change."""
    base = dataclasses.replace(SMALL, view=view)
    image = gl.render(base)
    variants = [dataclasses.replace(base, params=dataclasses.replace(base.params, **{k: v}))
                for k, v in CHANGES.items()]
    variants += [dataclasses.replace(base, **{k: v}) for k, v in FRAMES.items()]
    for variant in variants:
        same_key = view_key(variant, view) == view_key(base, view)
        assert same_key == np.array_equal(gl.render(variant), image), variant


@pytest.mark.parametrize("output", ["value", "phase", "intensity"])
def test_blender_panels_show_the_kernel_and_each_output_once(output):
    """--generator blender (docs/spec.md §11): the noise panel draws the chosen output, the
    kernel panel the node's kernel (viewer.core.blender.node.kernel, drawn in rows), the two
    spectrum panels the two other outputs; the kernel's image depends on the node, not on
    which output is chosen."""
    from viewer.core.blender import node as blender
    from viewer.core.blender.node import BlenderParams

    scene = Scene(generator="blender", signal=output, width=24, height=16, zoom=16.0)
    sources = {view: ViewSource(view, None) for view in ("kernel", "noise", "kernel-spectrum",
                                                         "noise-spectrum")}
    frames = {view: source.frame(scene) for view, source in sources.items()}
    shown = [frames[view].signal for view in ("noise", "kernel-spectrum", "noise-spectrum")]
    assert shown[0] == output and sorted(shown) == ["intensity", "phase", "value"]
    assert all(frame.view == "noise" for frame in frames.values())
    kernel = sources["kernel"].draw(frames["kernel"], 3, 11)
    np.testing.assert_array_equal(kernel, blender.kernel(scene)[3:11])
    other = dataclasses.replace(scene, signal="value" if output != "value" else "phase")
    assert view_key(other, "kernel") == view_key(scene, "kernel")
    assert view_key(other, "noise-spectrum") != view_key(scene, "noise-spectrum") or \
        view_key(other, "kernel-spectrum") != view_key(scene, "kernel-spectrum")
    scaled = dataclasses.replace(scene, blender=BlenderParams(scale=2.0))
    assert view_key(scaled, "kernel") != view_key(scene, "kernel")


# --- the scheduler, with a fake source and a fake clock ------------------------------------

class FakeClock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


class FakeSource:
    """Draws each pixel's global position; every draw costs 1 µs per pixel."""

    name = "fake"

    def __init__(self, clock):
        self.clock, self.draws = clock, []

    def available(self):
        return True

    def frame(self, scene):
        return scene

    def key(self, scene):
        return view_key(scene, "noise")

    def work(self, scene):
        return 1.0

    def draw(self, scene, first, stop):
        self.draws.append((scene.size, first, stop))
        self.clock.now += 1e-6 * scene.width * (stop - first)
        rows = np.arange(first, stop)[:, None] * 1000.0 / scene.zoom
        return (rows + np.arange(scene.width)[None, :] / scene.zoom).astype(np.float32)


def test_live_previews_holds_then_refines_to_the_full_image():
    clock = FakeClock()
    source = FakeSource(clock)
    scheduler = Live([source], preview_budget=0.002, refine_budget=0.01, settle=0.15,
                     clock=clock)
    panel = scheduler.panels["fake"]
    panel.rates.extend([1e-6] * live.RATE_HISTORY)  # the fake's true cost
    scene = Scene(width=200, height=100)
    assert scheduler.step(scene, interacting=True) == "preview"
    assert panel.factor == 4 and panel.preview.shape == (25, 50)  # 1/9 would cost 2.3 ms
    assert panel.current()[1].size == (50, 25) and not panel.complete
    clock.now += 0.05
    assert scheduler.step(scene, interacting=True) == "hold"  # held, moved 50 ms ago
    clock.now += 0.2
    assert scheduler.step(scene, interacting=True) == "refine" and 0 < panel.rows < 100
    while not scheduler.complete():
        assert scheduler.step(scene) == "refine"
    assert scheduler.step(scene) == "idle"
    assert np.array_equal(panel.image, source.draw(scene, 0, 100))
    assert scheduler.progress() == 1.0
    assert all(stop - first <= 50 for _, first, stop in source.draws[1:-1])  # ≤ 10 ms each


def test_live_redraws_only_what_changed(gl):
    programs = type("Programs", (), {"renderer": gl, "generations": {"previewer": 0}})()
    sources = [ViewSource(view, programs) for view in ("noise", "kernel")]
    scheduler = Live(sources, preview_budget=1.0)
    scheduler.step(SMALL)
    versions = {name: p.version for name, p in scheduler.panels.items()}
    scheduler.step(dataclasses.replace(SMALL, params=dataclasses.replace(SMALL.params, seed=6)))
    assert scheduler.panels["noise"].version > versions["noise"]
    assert scheduler.panels["kernel"].version == versions["kernel"]


def test_live_gl_refinement_matches_render_scene(gl):
    programs = type("Programs", (), {"renderer": gl, "generations": {"previewer": 0}})()
    views = ("noise", "noise-spectrum", "kernel", "kernel-spectrum")
    scheduler = Live([ViewSource(v, programs) for v in views], preview_budget=0.002,
                     refine_budget=0.01)
    scene = dataclasses.replace(SMALL, width=160, height=120)
    assert_refines_to_render_scene(gl, scheduler, scene, views)


def assert_refines_to_render_scene(gl, scheduler, scene, views):
    """Preview `scene`, refine it to the end; each view's image is render_scene's."""
    scheduler.step(scene, interacting=True)
    assert scheduler.factor > 1
    for _ in range(2000):
        if scheduler.step(scene) == "idle":
            break
    for view in views:
        expected = render_scene(dataclasses.replace(scene, view=view), GLBackend(gl))
        assert np.array_equal(scheduler.panels[view].image, expected), view


# --- user shaders ----------------------------------------------------------------------------

def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def test_wrap_adds_a_main_for_main_image_and_declares_the_uniforms(tmp_path):
    shader = write(tmp_path / "toy.frag", '#include "gabor.glsl"\nvoid mainImage(out vec4 c, '
                   "in vec2 p) { c = vec4(iTime); }\n")
    source = wrap(shader)
    assert source.text.startswith("#version 330 core") and source.animated
    assert "mainImage(color, gl_FragCoord.xy)" in source.text
    assert "uniform vec3 iResolution;" in source.text and "uniform float u_K;" in source.text


def test_wrap_leaves_declared_uniforms_and_main_alone(tmp_path):
    shader = write(tmp_path / "gv.frag", "#version 330 core\nuniform vec2 u_resolution;\n"
                   "uniform float u_time, u_K; // glslViewer style\nout vec4 c;\n"
                   "void main() { c = vec4(u_resolution, u_time, u_K); }\n")
    source = wrap(shader)
    assert source.text.count("uniform vec2 u_resolution") == 1
    assert "uniform float u_K;" not in source.text and "mainImage" not in source.text
    assert usershader.declared_uniforms("uniform vec2 a, b[2]; /* uniform int c; */") == {"a", "b"}


def test_wrap_needs_an_entry_point(tmp_path):
    with pytest.raises(ShaderError, match="neither main"):
        wrap(write(tmp_path / "none.frag", "float f() { return 1.0; }\n"))


def test_user_shader_errors_name_the_users_file_and_line(gl, tmp_path):
    shader = write(tmp_path / "bad.frag", '#include "gabor.glsl"\n// two\n'
                   "void mainImage(out vec4 c, in vec2 p) {\n    c = vec4(nope);\n}\n")
    with pytest.raises(ShaderError, match=r"bad\.frag:4: .*nope"):
        UserShader(gl.ctx, shader)


BAND_TILE = dataclasses.replace(SMALL, tileable=True, zoom=0.9, params=GaborParams(
    impulses=16, seed=5, mode="band-limited", a=0.06, F0_min=0.1, F0_max=0.2, omega_min=0.3,
    omega_max=1.2))


@pytest.mark.parametrize("scene", [SMALL, BAND_TILE], ids=["anisotropic", "band-tileable"])
def test_gabor_value_at_matches_the_noise_panel(gl, tmp_path, scene):
    """The helpers follow pan and zoom exactly as the noise panel does, band limits and the
    tileable grid included."""
    shader = write(tmp_path / "grey.frag", '#include "gabor.glsl"\nvoid mainImage(out vec4 c, '
                   "in vec2 p) { c = vec4(vec3(gaborValueAt(p)), 1.0); }\n")
    user = UserShader(gl.ctx, shader)
    rgb = user.render_rows(scene, 0, scene.height, Inputs())
    grey = pixels_of(gl.render(scene), scene)
    assert rgb.shape == (80, 96, 3)
    assert np.mean(np.abs(rgb[..., 0].astype(int) - grey) <= 1) > 0.995  # float32 radius
    parts = np.vstack([user.render_rows(scene, 0, 33, Inputs()),
                       user.render_rows(scene, 33, 80, Inputs())])
    assert np.array_equal(parts, rgb)


def test_previewer_uniforms_reach_the_shader(gl, tmp_path):
    shader = write(tmp_path / "uniforms.frag", '#include "gabor.glsl"\nvoid mainImage(out vec4 c,'
                   " in vec2 p) { c = vec4(iResolution.x / 255.0, iTime / 255.0, iMouse.z / 255.0,"
                   " 1.0); if (u_mouse != iMouse.xy || u_resolution != iResolution.xy) c = vec4(0);"
                   " }\n")
    user = UserShader(gl.ctx, shader)
    pixel = user.render_rows(Scene(width=40, height=2), 0, 1, Inputs(time=7.0, mouse=(3, 4, 5, 6)))
    assert tuple(pixel[0, 0]) == (40, 7, 5)


@pytest.mark.parametrize("example", ["marble.frag", "wood.frag"])
def test_examples_render_in_colour(gl, example):
    user = UserShader(gl.ctx, EXAMPLES / example)
    scene = Scene(params=PRESETS["paper"], width=96, height=96)
    rgb = user.render_rows(scene, 0, 96, Inputs(mouse=(40.0, 40.0, 40.0, 40.0))).astype(float)
    assert rgb.std(axis=(0, 1)).min() > 8  # not flat
    assert not user.animated
    if example == "wood.frag":
        assert (rgb[..., 0] - rgb[..., 2]).mean() > 50  # brown, not grey


# --- hot reload --------------------------------------------------------------------------------

def test_watcher_sees_contents_not_touches(tmp_path):
    clock = FakeClock()
    path = write(tmp_path / "a.glsl", "one")
    watcher = watch.Watcher([path], interval=0.2, clock=clock)
    assert watcher.poll() == []
    write(path, "two")
    assert watcher.poll() == []  # within the interval
    clock.now += 0.2
    assert watcher.poll() == [path]
    path.touch()
    clock.now += 0.2
    assert watcher.poll() == []
    path.unlink()
    clock.now += 0.2
    assert watcher.poll() == [path]


BROKEN_LINE = "    c = vec4(undefined_colour);\n"


def test_user_shader_hot_reload_keeps_the_last_good_build(gl, tmp_path):
    good = '#include "gabor.glsl"\nvoid mainImage(out vec4 c, in vec2 p) {\n' \
           "    c = vec4(gaborValueAt(p));\n}\n"
    shader = write(tmp_path / "live.frag", good)
    programs = watch.Programs(gl.ctx, shader, interval=0.05)
    first = programs.user
    assert programs.errors == {} and first is not None
    write(shader, good.replace("    c = vec4(gaborValueAt(p));\n", BROKEN_LINE))
    start = time.perf_counter()
    reload = _poll_until(programs)
    assert time.perf_counter() - start < 5.0 and not reload.ok and reload.seconds < 5.0
    assert "live.frag:3:" in reload.errors["user"] and "undefined_colour" in reload.errors["user"]
    assert programs.user is first and programs.generations["user"] == 0
    write(shader, good)
    reload = _poll_until(programs)
    assert reload.ok and reload.rebuilt == ["user"] and programs.generations["user"] == 1
    assert programs.user is not first and programs.errors == {}
    programs.release()


def test_builtin_shader_hot_reload(gl, tmp_path, monkeypatch):
    """A broken gabor.glsl is reported with its line; the previous renderer keeps drawing."""
    folder = tmp_path / "shaders"
    shutil.copytree(shaders.shader_dir(), folder)
    monkeypatch.setattr(shaderdir, "shader_dir", lambda: folder)  # the one place that knows
    programs = watch.Programs(gl.ctx, interval=0.05)
    old = programs.renderer
    source = (folder / "lib" / "gabor.glsl").read_text()
    head, guard_end = source.rstrip().rsplit("\n", 1)  # the include guard's #endif
    write(folder / "lib" / "gabor.glsl", f"{head}\nfloat broken() {{ return vec2(1.0); }}\n"
                                 f"{guard_end}\n")
    reload = _poll_until(programs)
    line = head.count("\n") + 2
    assert f"gabor.glsl:{line}:" in reload.errors["previewer"], reload.errors
    assert programs.renderer is old and old.render(SMALL).std() > 0
    write(folder / "lib" / "gabor.glsl", source)
    assert _poll_until(programs).rebuilt == ["previewer"] and programs.renderer is not old
    programs.release()


def _poll_until(programs, timeout: float = 20.0):
    deadline = time.perf_counter() + timeout
    while time.perf_counter() < deadline:
        reload = programs.poll()
        if reload:
            return reload
        time.sleep(0.01)
    raise AssertionError("no reload")


def test_shader_source_redraws_on_pointer_and_time_only_when_animated(gl, tmp_path):
    static = write(tmp_path / "s.frag", "void mainImage(out vec4 c, in vec2 p) { c = vec4(1); }")
    programs = watch.Programs(gl.ctx, static)
    source = ShaderSource(programs)
    key = source.key(SMALL)
    source.time = 3.0
    assert source.key(SMALL) == key
    source.pointer = (0.5, 0.5, 0.5, 0.5)
    assert source.key(SMALL) != key
    programs.release()


# --- readouts, view maths, files ---------------------------------------------------------------

def test_histogram_is_a_density_and_the_normal_matches():
    params = GaborParams()
    values = np.random.default_rng(1).normal(0.0, params.sigma, 200_000)
    hist = readouts.histogram(values, params)
    width = hist.centres[1] - hist.centres[0]
    assert hist.density.sum() * width == pytest.approx(1.0, abs=1e-3)
    assert np.abs(hist.density - hist.normal).max() < 0.05 * hist.normal.max()  # sampling


def test_spectrum_profile_follows_the_closed_form(gl):
    scene = Scene(params=PRESETS["report-iso-1"], width=256, height=256)
    profile = readouts.spectrum_profile(gl.render(scene), scene)
    peak = profile.expected > 0.3 * profile.expected.max()
    ratio = profile.measured[peak].sum() / profile.expected[peak].sum()
    assert 0.7 < ratio < 1.4
    assert profile.radius[np.argmax(profile.expected)] == pytest.approx(0.2, abs=0.02)
    assert readouts.spectrum_profile(np.zeros((4, 4)), dataclasses.replace(scene, zoom=1e5)) is None


def test_zoom_keeps_the_point_under_the_pointer_and_pan_follows_the_drag():
    scene = Scene(center=(10.0, -5.0), zoom=2.0)
    offset = (100.0, -40.0)
    before = [c + o / scene.zoom for c, o in zip(scene.center, offset)]
    zoomed = zoom_about(scene, offset, 3)
    after = [c + o / zoomed.zoom for c, o in zip(zoomed.center, offset)]
    assert zoomed.zoom == pytest.approx(2.0 * 1.15**3) and after == pytest.approx(before)
    assert pan(scene, (20.0, 10.0)).center == (0.0, 0.0)  # right and down: the image follows


def test_slider_ranges_are_valid_parameters():
    base = GaborParams(mode="band-limited")
    for name, (low, high, _) in SLIDER_RANGES.items():
        for value in (low, high):
            assert dataclasses.replace(base, **range_changes(base, name, value))
        assert low < high


def test_band_range_ends_push_each_other():
    base = GaborParams(mode="band-limited", F0_min=0.1, F0_max=0.2)
    assert range_changes(base, "F0_min", 0.3) == {"F0_min": 0.3, "F0_max": 0.3}
    assert range_changes(base, "F0_max", 0.05) == {"F0_max": 0.05, "F0_min": 0.05}
    assert range_changes(base, "F0_min", 0.15) == {"F0_min": 0.15}
    assert range_changes(base, "omega_max", -1.0) == {"omega_max": -1.0, "omega_min": -1.0}
    assert range_changes(base, "K", 3.0) == {"K": 3.0}


def test_export_writes_what_gabor_render_writes(gl, tmp_path):
    scene = dataclasses.replace(SMALL, view="panels")
    export(scene, Output(tmp_path / "window.png"), GLBackend(gl))
    result = gabor_here("render", "--params-from", tmp_path / "window.png", "--out",
                        tmp_path / "cli.png")
    assert result.returncode == 0, result.stderr
    (ours, record), (theirs, _) = read(tmp_path / "window.png"), read(tmp_path / "cli.png")
    assert np.array_equal(ours, theirs) and record["scene"]["view"] == "panels"


def test_screenshot_writer(tmp_path):
    pixels = np.random.default_rng(0).integers(0, 256, (20, 30, 3), dtype=np.uint8)
    write_picture(tmp_path / "shot.png", pixels)
    back, record = read(tmp_path / "shot.png")
    assert record is None and np.array_equal(np.round(back * 255).astype(np.uint8), pixels)


@pytest.mark.parametrize("args, flag", [
    (["--frames", "0"], "--frames"), (["--screenshot", "x.png"], "--screenshot"),
    (["--shader", "missing.frag"], "--shader"), (["--backend", "numpy"], "--backend"),
    (["--K", "-1"], "--K"), (["--mesh", "missing.obj"], "--mesh"),
    (["--view", "mesh", "--mesh", "cube"], "--mesh"),
    (["--trace", "nowhere/t.jsonl", "--frames", "1"], "--trace"), (["--trace", "."], "--trace")])
def test_preview_rejects_bad_input_before_opening_a_window(args, flag, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the relative paths above
    monkeypatch.setenv("DISPLAY", "")  # a window it tried to open would fail, not appear
    result = gabor_here("preview", *args)
    assert result.returncode == 2 and result.stderr.startswith(f"gabor: error: {flag}")


def test_gabor_uniforms_reach_the_shader(gl, tmp_path):
    """u_radius and u_sigma carry the derived quantities of viewer/core/model/params.py."""
    shader = write(tmp_path / "derived.frag", '#include "gabor.glsl"\nvoid mainImage(out vec4 c,'
                   " in vec2 p) { c = vec4(u_radius / 100.0, u_sigma / 10.0, u_K / 10.0, 1.0); }\n")
    scene = Scene(width=4, height=2)
    pixel = UserShader(gl.ctx, shader).render_rows(scene, 0, 1, Inputs())
    p = scene.params
    assert tuple(pixel[0, 0]) == tuple(round(v * 255) for v in (p.radius / 100, p.sigma / 10, 0.1))


# --- the whole design: layers, band limits, tileable, colour maps ---------------------------

LAYERED = dataclasses.replace(
    SMALL, tileable=True, colormap="magma",
    layers=(Layer(GaborParams(impulses=16, seed=5, a=0.04)),
            Layer(GaborParams(impulses=8, seed=77, mode="band-limited", a=0.08,
                              F0_min=0.1, F0_max=0.2), weight=0.5)))


def _second_layer(scene, **changes):
    first, second = scene.layers
    return dataclasses.replace(scene, layers=(
        first, Layer(dataclasses.replace(second.params, **changes), second.weight)))


@pytest.mark.parametrize("view", ["kernel", "noise", "kernel-spectrum", "noise-spectrum"])
def test_equal_keys_mean_equal_images_for_a_layered_design(gl, view):
    """Every layer, its weight, the band's midpoint and the grid are in the key."""
    base = dataclasses.replace(LAYERED, view=view)
    backend = GLBackend(gl)
    image = render_scene(base, backend)
    variants = [_second_layer(base, seed=78), _second_layer(base, F0_min=0.12, F0_max=0.22),
                _second_layer(base, impulses=9.0),
                dataclasses.replace(base, layers=(base.layers[0], Layer(base.layers[1].params,
                                                                        weight=0.7))),
                dataclasses.replace(base, tileable=False),
                dataclasses.replace(base, period=(40.0, 50.0)),
                dataclasses.replace(base, colormap="viridis")]
    for variant in variants:
        same_key = view_key(variant, view) == view_key(base, view)
        assert same_key == np.array_equal(render_scene(variant, backend), image), variant


def test_live_draws_the_whole_design_as_render_scene(gl):
    programs = type("Programs", (), {"renderer": gl, "generations": {"previewer": 0}})()
    views = ("noise", "noise-spectrum", "kernel", "kernel-spectrum")
    sources = [ViewSource(v, programs) for v in views] + [RepeatSource(programs)]
    sources[-1].enabled = True
    scheduler = Live(sources, preview_budget=0.002, refine_budget=0.01)
    assert_refines_to_render_scene(gl, scheduler, LAYERED, views)
    tile = scheduler.panels["repeat"].image
    assert tile.shape == (LAYERED.height // 2, LAYERED.width // 2)
    # one period: the tile continues across its own edges (eq. 16), as gabor render's does
    assert np.array_equal(tile, render_scene(repeat_scene(LAYERED), GLBackend(gl)))


def test_display_colours_as_gabor_render_writes(gl, tmp_path):
    scene = dataclasses.replace(LAYERED, view="noise")
    values = render_scene(scene, GLBackend(gl))
    export(scene, Output(tmp_path / "noise.png"), GLBackend(gl))
    written, _ = read(tmp_path / "noise.png")
    shown = pixels_of(values, scene, GLBackend(gl).colourize)
    assert shown.shape == written.shape
    assert np.array_equal(shown, np.round(written * 255).astype(np.uint8))


def test_zoom_pins_the_tileable_period_and_files_keep_it(gl, tmp_path):
    scene = dataclasses.replace(LAYERED, view="noise")
    assert scene.period is None and scene.tile_period == (96 / 1.3, 80 / 1.3)
    zoomed = zoom_about(scene, (10.0, 5.0), 2)
    assert zoomed.tile_period == scene.tile_period and zoomed.period is not None
    assert pan(zoomed, (5.0, 0.0)).tile_period == scene.tile_period
    assert zoom_about(zoomed, (0.0, 0.0), 0).period == zoomed.period
    assert dataclasses.replace(scene, period=scene.tile_period).period is None  # one spelling
    assert Scene.from_dict(zoomed.to_dict()) == zoomed
    export(zoomed, Output(tmp_path / "zoomed.png"), GLBackend(gl))
    result = gabor_here("render", "--params-from", tmp_path / "zoomed.png", "--out",
                        tmp_path / "again.png")
    assert result.returncode == 0, result.stderr
    assert np.array_equal(read(tmp_path / "zoomed.png")[0], read(tmp_path / "again.png")[0])
    # the pinned period: zooming in shows a part of the same periodic pattern
    whole = render_scene(dataclasses.replace(scene, colormap="grey", layers=()), GLBackend(gl))
    halfway = dataclasses.replace(scene, colormap="grey", layers=(), width=48, height=40,
                                  zoom=1.3, period=scene.tile_period, center=(123.25, -40.5))
    assert np.allclose(render_scene(halfway, GLBackend(gl)), whole[20:60, 24:72], atol=1e-3)


def test_focused_factors_give_the_focus_its_share():
    """The focus panel gets FOCUS_SHARE of the budget; the others share the rest, and one
    that cannot fit it at MAX_FACTOR waits (None)."""
    budget, overhead = 0.02, 0.001
    costs = [0.4, 0.4, 1e-5]
    factors = live.focused_factors(costs, budget, focus=0, overhead=overhead)
    k = factors[0]
    assert overhead + costs[0] / k ** 2 <= live.FOCUS_SHARE * budget  # it fits its share ...
    assert overhead + costs[0] / (k - 1) ** 2 > live.FOCUS_SHARE * budget  # ... as finely as it can
    assert k < live.preview_factors(costs, budget, overhead)[0]  # finer than the shared k
    rest = (1 - live.FOCUS_SHARE) * budget
    assert sum(overhead + c / f ** 2 for c, f in zip(costs[1:], factors[1:])) <= rest + 1e-12
    waiting = live.focused_factors([0.4, 1e9, 1e-5], budget, focus=0, overhead=overhead)
    assert waiting[0] == k and waiting[1] is None and waiting[2] == 1
    assert live.focused_factors(costs, budget, None, overhead) == \
        live.preview_factors(costs, budget, overhead)


class NamedSource(FakeSource):
    def __init__(self, clock, name, cost):
        super().__init__(clock)
        self.name, self.cost = name, cost

    def work(self, scene):
        return self.cost


def test_live_spends_the_budget_on_the_focus_and_keeps_a_waiting_panel():
    clock = FakeClock()
    sources = [NamedSource(clock, "noise", 1.0), NamedSource(clock, "spectrum", 1e6)]
    scheduler = Live(sources, preview_budget=0.004, clock=clock)
    for panel in scheduler.panels.values():
        panel.rates.extend([1e-6] * live.RATE_HISTORY)
    scene = Scene(width=200, height=100)
    scheduler.step(scene)  # not held: both drawn, the shared factor
    spectrum = scheduler.panels["spectrum"]
    before = (spectrum.version, spectrum.key)
    moved = dataclasses.replace(scene, center=(5.0, 0.0))
    assert scheduler.step(moved, interacting=True, focus="noise") == "preview"
    noise = scheduler.panels["noise"]
    assert noise.key == view_key(moved, "noise") and noise.factor < live.MAX_FACTOR
    assert (spectrum.version, spectrum.key) == before  # kept: drawn once let go
    scheduler.step(moved)  # let go: the waiting panel is drawn
    assert spectrum.key == view_key(moved, "noise")


def test_labels_and_controls_say_what_is_drawn():
    """The kernel panel's title names what it shows (a spectrum table: its heaviest atom's
    kernel; layers: their kernels' weighted sum), and a spectrum table's sliders leave out
    F0 and ω0, which its atoms hold."""
    from viewer.core import GaborParams, Scene
    from viewer.core.model.params import Layer
    from viewer.preview.controls import parameter_names
    from viewer.preview.panels import kernel_note

    table = GaborParams(mode="spectrum-table", atoms=((0.1, 0.0, 1.0), (0.0, 0.05, 2.0)))
    assert "heaviest atom" in kernel_note(Scene(params=table))
    assert not {"F0", "omega0"} & set(parameter_names(table))
    assert {"F0", "omega0"} <= set(parameter_names(GaborParams()))
    layered = Scene(layers=(Layer(GaborParams()), Layer(GaborParams(mode="band-limited")),
                            Layer(table)))
    assert kernel_note(layered) == " (the 3 layers' kernels, summed by weight)"
    assert kernel_note(Scene()) == "" and "ω0" in kernel_note(Scene(params=GaborParams(
        mode="isotropic")))


def woven_scene(size: int) -> Scene:
    """examples/layers-woven.toml, tileable, at size² (its spectrum: four one-bin peaks)."""
    from viewer.cli.commands import scene_from_args
    from viewer.cli.flags import build_parser

    args = build_parser().parse_args(["render", "--params", str(EXAMPLES / "layers-woven.toml"),
                                      "--size", str(size), "--tileable", "--out", "x.png"])
    return scene_from_args(args)[0]


def peaks(image: np.ndarray, floor: float = 0.1) -> list[tuple[int, int]]:
    """Local maxima (3×3) above `floor` of the image's maximum."""
    padded = np.pad(image, 1, constant_values=-np.inf)
    around = np.max([padded[1 + dy:padded.shape[0] - 1 + dy, 1 + dx:padded.shape[1] - 1 + dx]
                     for dy in (-1, 0, 1) for dx in (-1, 0, 1)], axis=0)
    return list(zip(*np.nonzero((image >= around) & (image > floor * image.max()))))


ANISOTROPIC = Scene(params=GaborParams(impulses=24, seed=3, a=0.03, F0=0.15, omega0=0.6),
                    width=96, height=96)


@pytest.mark.parametrize("design", ["woven", "woven-filtered", "anisotropic"])
def test_spectrum_previews_keep_every_peak(gl, design, monkeypatch):
    """What a spectral panel shows while the noise panel is at 1/2, 1/4, 1/8 has every peak
    of the full-resolution panel at ≥ half its height, held or not (drawn at 1/k, the woven
    design's peaks fell to 0.002 of their height at 120², to 0.099 and 0.0 with the window's
    filter at 128²: a coarse pixel's wider filter)."""
    scene = {"woven": woven_scene(120),  # 120²: its peaks off the 1/k grids
             "woven-filtered": dataclasses.replace(woven_scene(128), filter=True),  # × |H|²
             "anisotropic": ANISOTROPIC}[design]
    programs = type("Programs", (), {"renderer": gl, "generations": {"previewer": 0}})()
    views = ("noise", "noise-spectrum", "kernel-spectrum")
    full = {v: layers.combine(dataclasses.replace(scene, view=v),
                              lambda part, _: gl.render(part)) for v in views[1:]}
    found = {v: peaks(full[v]) for v in views[1:]}
    assert len(found["noise-spectrum"]) >= 2
    for k, held, focus in ((2, False, None), (4, False, None), (8, False, None),
                           (8, True, "noise"), (8, True, "noise-spectrum")):
        monkeypatch.setattr(live, "MAX_FACTOR", k)
        scheduler = Live([ViewSource(v, programs) for v in views], preview_budget=1e-6,
                         refine_budget=0.02)
        scheduler.step(scene, interacting=held, focus=focus)
        assert focus == "noise-spectrum" or scheduler.panels["noise"].factor == k
        for _ in range(1000):
            for view in views[1:]:  # a preview, or the rows above `rows` of the answer
                panel = scheduler.panels[view]
                if panel.current() is not None:
                    image, at = panel.current()
                    big = live.upscale(image, scene.width, scene.height, scene.width // at.width)
                    for row, col in found[view]:
                        if row < panel.rows or at.width < scene.width:
                            assert big[row, col] >= 0.5 * full[view][row, col], (k, view, row)
                assert panel.factor == 1, (k, held, view)  # never coarse
            if scheduler.step(scene) == "idle":
                break
        for view in views[1:]:
            assert np.array_equal(scheduler.panels[view].image, full[view]), (k, held, view)


def test_faithful_factors_draw_spectra_whole_or_keep_them():
    costs, spectral, overhead = [0.5, 0.5, 0.004], [False, True, True], 0.001
    assert live.faithful_factors(costs, spectral, 0.02, overhead=overhead)[1:] == [0, 1]
    held = live.faithful_factors(costs, spectral, 0.02, focus=0, held=True, overhead=overhead)
    assert held[1] is None and held[2] == 1  # too heavy while held: kept; the light one drawn
    assert held[0] == live.focused_factors([0.5, 0.0, 0.0], 0.02 - 0.005, 0, overhead)[0]
    fresh = live.faithful_factors(costs, spectral, 0.02, focus=0, held=True,
                                  drawn=[True, False, True], overhead=overhead)
    assert fresh[1] == 0  # nothing to keep: refined at full resolution
