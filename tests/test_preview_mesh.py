"""The preview window's mesh panel (docs/spec.md §13): its key, its pixels = gabor render's
PNG, the drag and the wheel, hot reload of the mesh shaders; and in a real window under
Xvfb: the panel equals the render, a drag orbits the camera and Export stores it."""

from __future__ import annotations

import dataclasses
import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO
from test_window import Window, display, panel_pixels  # noqa: F401  (the Xvfb fixture)
from viewer.core.model.params import GaborParams
from viewer.core.model.scene import Scene
from viewer.pipeline.glbackend import GLBackend
from viewer.io.mesh import load_mesh
from viewer.preview import sources
from viewer.preview.live import Live
from viewer.preview.sources import MeshSource, mesh_pixels
from viewer.preview.panels import DISTANCE_RANGE, ORBIT_STEP, ZOOM_STEP, approach, turn
from viewer.preview.watch import Programs

MESH = Scene(params=GaborParams(impulses=4, seed=3), width=64, height=48, view="mesh",
             mesh="torus", pitch=25.0, filter=True)


def test_mesh_key_follows_the_mesh_settings_and_the_camera():
    base = sources.view_key(MESH, "mesh")
    for change in ({"mesh": "knot"}, {"surface_noise": "solid"}, {"mesh_scale": 50.0},
                   {"distance": 2.0}, {"shading": False}, {"yaw": 10.0}, {"pitch": -5.0},
                   {"fov": 40.0}, {"colormap": "viridis"}, {"direction": (0.0, 0.0, 1.0)}):
        assert sources.view_key(dataclasses.replace(MESH, **change), "mesh") != base, change
    assert sources.view_key(dataclasses.replace(MESH, center=(5.0, 1.0)), "mesh") == base


def test_mesh_panel_refines_to_gabor_renders_pixels(gl, tmp_path):
    """The scheduler's full-resolution image is the PNG `gabor render` writes."""
    backend = GLBackend(gl)
    programs = type("Programs", (), {"backend": backend, "generations": {"previewer": 0}})()
    source = MeshSource(programs, load_mesh)
    assert not source.available()
    source.enabled = True
    scheduler = Live([source], preview_budget=0.002, refine_budget=0.01)
    scheduler.step(MESH, interacting=True)
    for _ in range(500):
        if scheduler.step(MESH) == "idle":
            break
    image = scheduler.panels["mesh"].image
    assert np.array_equal(image, mesh_pixels(backend, MESH, load_mesh))
    from viewer.api import export
    from viewer.io.images import Output, read

    export(MESH, Output(str(tmp_path / "m.png")), "gl")
    pixels, _ = read(tmp_path / "m.png")
    assert np.array_equal(np.rint(pixels[..., 0] * 255).astype(np.uint8), image)
    assert image.std() > 10


def test_drag_orbits_and_the_wheel_approaches():
    turned = turn(MESH, (40.0, -20.0))
    assert turned.yaw == pytest.approx(-40.0 * ORBIT_STEP)
    assert turned.pitch == pytest.approx(MESH.pitch - 20.0 * ORBIT_STEP)
    assert turn(MESH, (0.0, 1e4)).pitch == 90.0 and turn(MESH, (0.0, -1e4)).pitch == -90.0
    assert approach(MESH, 2).distance == pytest.approx(MESH.distance / ZOOM_STEP ** 2)
    assert approach(MESH, 100).distance == DISTANCE_RANGE[0]


def test_a_broken_mesh_shader_keeps_the_last_good_build(gl, tmp_path, monkeypatch):
    """Hot reload: a syntax error in gabor_surface.glsl is reported with its file and line
    and the previewer keeps its programs; the fixed file builds again."""
    from viewer.gl import shaderdir, shaders

    folder = tmp_path / "shaders"
    shutil.copytree(shaders.shader_dir(), folder)
    monkeypatch.setattr(shaderdir, "shader_dir", lambda: folder)
    programs = Programs(gl.ctx, interval=0.0)
    try:
        renderer = programs.renderer
        path = folder / "lib" / "gabor_surface.glsl"
        good = path.read_text()
        path.write_text(good.replace("e2 = cross(n, e1);", "e2 = cross(n, e1)", 1))
        reload = programs.poll()
        assert "gabor_surface.glsl:" in reload.errors["previewer"]
        assert programs.renderer is renderer
        path.write_text(good)
        assert programs.poll().ok and programs.renderer is not renderer
    finally:
        programs.release()


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("xdotool") is None, reason="xdotool missing")
def test_mesh_panel_orbits_with_the_drag_and_export_stores_the_camera(display, tmp_path):  # noqa: F811
    """--view mesh opens the window with the mesh panel in the noise's place; the panel is
    gabor render's PNG; a drag turns the camera (yaw); Export (view mesh) stores it."""
    flags = ["--size", 128, "--impulses", 8, "--view", "mesh", "--mesh", "knot", "--filter"]
    window = Window(display, tmp_path, *flags, "--frames", 100000,
                    "--panel-screenshot", tmp_path / "panel.png")
    try:
        layout = window.wait_for("ready")["layout"]
        assert {"mesh", "mesh-box", "mesh-chooser", "mesh_scale", "distance", "mesh-fov",
                "mesh-yaw", "mesh-pitch", "azimuth", "elevation"} <= set(layout)  # the direction: anisotropic noise
        first = window.wait_for("complete")
        assert first["scene"]["view"] == "mesh" and first["scene"]["mesh"] == "knot"
        window.drag(layout["mesh"], 0.3, 0.7)
        turned = window.wait_for("complete", lambda e: e["scene"]["yaw"] < -5)
        turned = window.settle("complete") or turned
        assert turned["panels"]["mesh"]["crc32"] != first["panels"]["mesh"]["crc32"]
        window.drag(layout["mesh-pitch"], 0.5, 0.8)  # the orbit's elevation, by its slider
        turned = window.wait_for("complete", lambda e: e["scene"]["pitch"] > 35)
        turned = window.settle("complete") or turned
        exported, record = window.export_and_stop(layout)
    finally:
        window.kill()
    assert exported["view"] == "mesh" and record["scene"]["yaw"] == turned["scene"]["yaw"]
    assert record["scene"]["pitch"] == turned["scene"]["pitch"]
    panel = panel_pixels(tmp_path / "panel.png")
    assert np.array_equal(panel, panel_pixels(exported["path"])) and panel.std() > 10
    again = subprocess.run([sys.executable, "-m", "viewer.cli", "render", "--params-from",
                            exported["path"], "--out", str(tmp_path / "again.png")], cwd=REPO,
                           capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr
    assert np.array_equal(panel_pixels(tmp_path / "again.png"), panel)
    assert json.loads(json.dumps(record["scene"]))["mesh"] == "knot"


def test_mesh_previews_leave_out_the_edge_pass_until_the_view_is_still(gl):
    """While the camera moves the panel is the one-sample picture (no edge pass, ~1 s at
    512²); once still, refinement draws it with the edge pass: gabor render's pixels."""
    backend = GLBackend(gl)
    programs = type("Programs", (), {"backend": backend, "generations": {"previewer": 0}})()
    source = MeshSource(programs, load_mesh)
    source.enabled = True
    scheduler = Live([source], preview_budget=10.0, refine_budget=10.0)  # previews whole
    turned = dataclasses.replace(MESH, yaw=30.0)
    assert scheduler.step(turned, interacting=True) == "preview"
    panel = scheduler.panels["mesh"]
    plain = mesh_pixels(backend, turned, load_mesh, edges=False)
    final = mesh_pixels(backend, turned, load_mesh)
    assert panel.factor == 1 and not panel.complete
    assert np.array_equal(panel.image, plain) and not np.array_equal(plain, final)
    assert scheduler.step(turned) == "refine" and panel.complete
    assert np.array_equal(panel.image, final)
