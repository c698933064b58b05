"""Several GL contexts in one process (docs/spec.md §5): backends of their own contexts and
the API's headless one take turns, each drawing in its own context, byte-identical to a
render with no other context in between."""

from __future__ import annotations

import numpy as np

from viewer import api
from viewer.core.model.scene import Scene
from viewer.gl.renderer import GLRenderer
from viewer.pipeline.glbackend import GLBackend

SCENES = {"mesh": Scene(view="mesh", mesh="sphere", width=48, height=40, filter=True,
                        colormap="viridis"),
          "noise": Scene(width=48, height=40, filter=True),
          "kernel": Scene(width=48, height=40, view="kernel")}


def test_contexts_take_turns(gl, tmp_path):
    """A backend of its own EGL context draws the views; a second one, made after it (and
    current from then on), draws them in the other order (its programs, buffers and
    framebuffers numbered otherwise); api.save of the mesh view draws its shade and colours
    in the headless context; then each backend in turn: every render the first one's bytes,
    and the file the same."""
    backends = [GLBackend(GLRenderer("egl"))]
    try:
        first = {name: api.render_scene(scene, backends[0]) for name, scene in SCENES.items()}
        api.save(tmp_path / "first.png", first["mesh"], SCENES["mesh"])
        backends.append(GLBackend(GLRenderer("egl")))
        for name in reversed(SCENES):
            assert api.render_scene(SCENES[name], backends[1]).tobytes() == \
                first[name].tobytes(), name
        api.save(tmp_path / "again.png", first["mesh"], SCENES["mesh"])
        for name, scene in SCENES.items():
            for backend in (backends[0], "gl", backends[1], backends[0]):
                assert api.render_scene(scene, backend).tobytes() == first[name].tobytes(), \
                    (name, backend)
    finally:
        for backend in backends:
            backend.release()
            backend.renderer.release()
    assert np.count_nonzero(first["mesh"]) > 400  # the sphere is drawn (468 pixels)
    assert (tmp_path / "first.png").read_bytes() == (tmp_path / "again.png").read_bytes()
