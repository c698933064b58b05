"""The preview window's plane panel without a window: its key follows the camera (and
equal keys give equal images), the live refinement equals render_scene bit for bit, the
drag and the wheel move the camera within its ranges; the histogram's reference curve of a
filtered image is N(0, σ_f²)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from viewer.core.image import readouts
from viewer.core.model.params import GaborParams
from viewer.core.model.scene import Scene
from viewer.preview import sources
from viewer.preview.live import Live
from viewer.preview.sources import PlaneSource
from viewer.preview.panels import ORBIT_STEP, PITCH_MIN, ZOOM_STEP, lift, orbit
from test_preview import assert_refines_to_render_scene

PLANE = Scene(params=GaborParams(impulses=8, seed=3), width=96, height=72, view="plane",
              camera_height=60.0, pitch=35.0, center=(20.0, -7.5))
CAMERA = {"camera_height": 90.0, "pitch": 50.0, "fov": 45.0, "yaw": 30.0}


@pytest.mark.parametrize("filtered", [False, True])
def test_plane_key_follows_the_camera_and_equal_keys_mean_equal_images(gl, filtered):
    base = dataclasses.replace(PLANE, filter=filtered)
    image = gl.render(base)
    variants = [dataclasses.replace(base, **{k: v}) for k, v in CAMERA.items()]
    variants += [dataclasses.replace(base, center=(21.0, -7.5)),
                 dataclasses.replace(base, spectrum_scale="log")]
    for variant in variants:
        same_key = sources.view_key(variant, "plane") == sources.view_key(base, "plane")
        assert same_key == np.array_equal(gl.render(variant), image), variant
    assert all(sources.view_key(v, "plane") != sources.view_key(base, "plane") for v in variants[:4])


@pytest.mark.parametrize("filtered", [False, True])
def test_plane_panel_refines_to_render_scene(gl, filtered):
    programs = type("Programs", (), {"renderer": gl, "generations": {"previewer": 0}})()
    source = PlaneSource(programs)
    assert not source.available()  # off until the window's plane box is ticked
    source.enabled = True
    scheduler = Live([source], preview_budget=0.002, refine_budget=0.01)
    scene = dataclasses.replace(PLANE, view="noise", filter=filtered, width=160, height=120)
    assert_refines_to_render_scene(gl, scheduler, scene, ["plane"])


def test_drag_turns_and_the_wheel_lifts_the_camera():
    turned = orbit(PLANE, (40.0, -20.0))
    assert turned.yaw == pytest.approx(-40.0 * ORBIT_STEP)
    assert turned.pitch == pytest.approx(PLANE.pitch - 20.0 * ORBIT_STEP)
    assert orbit(PLANE, (0.0, 1e4)).pitch == 90.0 and orbit(PLANE, (0.0, -1e4)).pitch == PITCH_MIN
    around = orbit(dataclasses.replace(PLANE, yaw=179.0), (-8.0 / ORBIT_STEP, 0.0))
    assert around.yaw == pytest.approx(-173.0)  # wrapped into [−180, 180)
    assert lift(PLANE, 2).camera_height == pytest.approx(PLANE.camera_height / ZOOM_STEP**2)
    assert lift(lift(PLANE, 3), -3).camera_height == pytest.approx(PLANE.camera_height)
    assert lift(PLANE, -1e4).camera_height == 1e6


def test_histogram_of_a_filtered_scene_is_against_the_filtered_sigma():
    scene = Scene(params=GaborParams(F0=0.3), zoom=0.5, filter=True)
    assert scene.filtered_sigma < 0.5 * scene.sigma
    values = np.random.default_rng(2).normal(0.0, scene.filtered_sigma, 100_000)
    hist = readouts.histogram(values, scene)
    assert hist.centres[-1] < 4 * scene.filtered_sigma < hist.centres[-1] + 0.2 * scene.sigma
    assert np.allclose(hist.normal, readouts.normal_density(hist.centres, scene.filtered_sigma))
    assert np.abs(hist.density - hist.normal).max() < 0.05 * hist.normal.max()
    plain = readouts.histogram(values, dataclasses.replace(scene, filter=False))
    assert np.allclose(plain.normal, readouts.normal_density(plain.centres, scene.sigma))
