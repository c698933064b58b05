"""The shader folders (docs/spec.md §6): shaders/lib, the portable library, follows LYGIA's
conventions; shaders/app holds the previewer's programs; the enum codes Python uses are the
ones the GLSL defines. Text checks only: no OpenGL."""

import os
import re
from types import SimpleNamespace

import pytest

from viewer.core.model.params import MODES
from viewer.core.model.scene import PROFILES, SIGNALS
from viewer.core.model.views import SURFACE_NOISES
from viewer.gl import codes, shaders

LIB, APP = shaders.shader_folders()[1], shaders.shader_folders()[0]
LIBRARY = sorted(os.listdir(LIB))
GLSL_LIBRARY = [name for name in LIBRARY if name.endswith(".glsl")]  # .wgsl: no preprocessor
HEADER = re.compile(r"^/\*\n(.*?)\n\*/\n", re.S | re.M)


def read(folder, name):
    with open(os.path.join(folder, name)) as file:
        return file.read()


def test_the_folders_split_the_sources():
    """Every source is in exactly one of lib/ and app/, the library's main files among lib/,
    and shader_file finds a name in either (FileNotFoundError for neither)."""
    app = set(os.listdir(APP))
    assert not app & set(LIBRARY)
    assert {"gabor.glsl", "gabor3.glsl", "blender_gabor.glsl", "colormap.glsl"} <= set(LIBRARY)
    assert {"render.frag", "user_prelude.glsl", "scene_params.glsl"} <= app
    assert shaders.shader_file("gabor.glsl") == os.path.join(LIB, "gabor.glsl")
    assert shaders.shader_file("render.frag") == os.path.join(APP, "render.frag")
    with pytest.raises(FileNotFoundError, match="nowhere.glsl"):
        shaders.shader_file("nowhere.glsl")


@pytest.mark.parametrize("name", LIBRARY)
def test_a_library_file_is_portable(name):
    """A lib/ file expands from lib/ alone (it includes no application file) and declares no
    #version, uniform, layout or stage input/output: pure functions and options."""
    text = shaders.expand(os.path.join(LIB, name), search=[LIB]).text
    code = re.sub(r"/\*.*?\*/|//[^\n]*", "", text, flags=re.S)
    for pattern in (r"^\s*#\s*version", r"^\s*uniform\b", r"^\s*layout\b",
                    r"^\s*(in|out)\s+\w+\s+\w+\s*;"):
        assert not re.search(pattern, code, re.M), (name, pattern)


@pytest.mark.parametrize("name", GLSL_LIBRARY)
def test_a_library_file_has_the_header_and_the_guard_of_its_name(name):
    """LYGIA's conventions: a header with description, use, examples and license (options
    where the file has any), every overridable ``#ifndef X / #define X`` named among the
    options, and the include guard FNC_ + the file's name."""
    text = read(LIB, name)
    header = HEADER.search(text)
    assert header, name
    keys = re.findall(r"^(\w+):", header[1], re.M)
    assert keys[0] == "contributors" and keys[-1] == "license", (name, keys)
    assert {"description", "use", "examples"} <= set(keys), (name, keys)
    guard = "FNC_" + name.split(".")[0].upper()
    assert re.search(rf"^#ifndef {guard}\n#define {guard}\n", text, re.M), name
    assert text.rstrip().endswith("#endif"), name
    options = header[1].split("\noptions:\n", 1)[1] if "\noptions:\n" in header[1] else ""
    overridable = set(re.findall(r"^#ifndef (\w+)\n#define \1\b", text, re.M)) - {guard}
    for option in overridable:
        assert re.search(rf"^    - {option}\b", options, re.M), (name, option)


@pytest.mark.parametrize("name", [name for name in LIBRARY if name.endswith(".wgsl")])
def test_the_wgsl_port_has_the_header_and_no_preprocessor(name):
    """gabor.wgsl, gabor3.wgsl, gabor_table.wgsl, blender_gabor.wgsl: LYGIA's header, and no # directive (WGSL
    has none)."""
    text = read(LIB, name)
    header = HEADER.search(text)
    assert header and re.findall(r"^(\w+):", header[1], re.M) == [
        "contributors", "description", "use", "options", "examples", "license"]
    assert not re.search(r"^\s*#", text, re.M)


def test_the_scene_parameters_are_defined_once():
    """render.frag, the fast path and user shaders share one gaborUniformParams."""
    definitions = [(folder, name) for folder in (LIB, APP) for name in os.listdir(folder)
                   if "GaborParams gaborUniformParams() {" in read(folder, name)]
    assert definitions == [(APP, "scene_params.glsl")]
    for name in ("render.frag", "table_noise.frag", "table_build.comp", "user_helpers.glsl"):
        assert '#include "scene_params.glsl"' in read(APP, name), name


@pytest.mark.parametrize("file, prefix, names", [
    ("gabor_params.glsl", "GABOR_", MODES),
    ("gabor_surface.glsl", "GABOR_", SURFACE_NOISES),
    ("gabor_signal.glsl", "GABOR_SIGNAL_", SIGNALS),
    ("gabor_signal.glsl", "GABOR_PROFILE_", PROFILES),
    ("render.frag", "VIEW_", codes.VIEWS),
])
def test_the_codes_python_names_are_the_glsl_defines(file, prefix, names):
    """Each of Python's names has its #define (the numbers Python uses come from there) and
    the codes are distinct; for the prefixes that hold only codes, every such #define is one
    of Python's names."""
    found = codes.codes(file, prefix, names)
    assert list(found) == list(names) and len(set(found.values())) == len(names)
    if prefix != "GABOR_":
        assert {m for m in codes.defines(file) if m.startswith(prefix)} \
            == {codes.macro(prefix, n) for n in names}


def test_the_python_tables_use_the_glsl_codes():
    """The renderer's layouts, the u_mode uniform and the mesh pass's kind are the GLSL's."""
    from viewer.gl import renderer, uniforms

    views = codes.view_codes()
    assert renderer.VIEW_CODES == {v: views[v] for v in renderer.VIEW_CODES}
    assert (renderer.QUAD_VIEW, renderer.FILTERED_VIEW, renderer.FILTERED_QUAD_VIEW,
            renderer.TABLE_VIEW) == (4, 5, 8, 7) == tuple(
        views[v] for v in ("noise-quads", "noise-filtered", "noise-filtered-quads", "table"))
    u_mode = next(u for u in uniforms.UNIFORMS if u.name == "u_mode")
    for mode, code in codes.mode_codes().items():
        derived = SimpleNamespace(scene=SimpleNamespace(params=SimpleNamespace(mode=mode)))
        assert u_mode.value(derived) == code

def test_a_missing_code_is_an_error_naming_the_file():
    with pytest.raises(KeyError, match=r"gabor_signal.glsl: no #define GABOR_SIGNAL_NONE"):
        codes.codes("gabor_signal.glsl", "GABOR_SIGNAL_", ("value", "none"))
