"""`gabor snippet --target materialx --out FOLDER`: a MaterialX node library that the
`materialx` package loads beside its standard library and validates; its GLSL, OSL and MSL
generators produce shaders for a material using each node; the generated GLSL (both stages),
drawn by moderngl, is `gabor render`'s picture within 1/255; the folder is written all or
nothing."""

from __future__ import annotations

import json
import os
import shutil
import subprocess

import moderngl
import numpy as np
import pytest

from conftest import gabor_here
from viewer.api import picture, render_scene
from viewer.core import GaborParams, Scene
from viewer.core.model.presets import PRESETS
from viewer.engines import materialx
from viewer.gl.quad import Target

mx = pytest.importorskip("MaterialX", reason="materialx not installed (pip install materialx)")
from MaterialX import PyMaterialXGenShader as genshader  # noqa: E402

BAND = GaborParams(**{**PRESETS["report-iso-1"].to_dict(), "mode": "band-limited",
                      "F0_min": 0.08, "F0_max": 0.25, "omega_min": -0.4, "omega_max": 1.1,
                      "seed": 3_000_000_000})
UGLY = GaborParams(K=1.7320508075688772, a=0.04432178321, F0=0.1234567891,
                   omega0=0.7853981633974483, impulses=40.123456789, mode="isotropic",
                   seed=123456789)  # values that 6 decimals do not hold
CASES = {  # name → scene; every node of the example is drawn for each (3-D: the slice z)
    "anisotropic-zoom2.5": Scene(params=PRESETS["report-aniso-2"], width=64, height=48,
                                 center=(37.0, -12.0), zoom=2.5),  # pixelsize, offset
    "band-limited-square": Scene(params=BAND, width=64, height=48, center=(-20.0, 30.0),
                                 signal="phasor", profile="square", duty=0.3),
    "tileable": Scene(params=PRESETS["report-iso-1"], width=64, height=48, center=(10.0, -5.0),
                      tileable=True),
    "solid": Scene(params=BAND, width=48, height=48, center=(3.0, 40.0), dim=3, z=7.25,
                   elevation_min=-0.3, elevation_max=0.9, zoom=1.25),
    "digits": Scene(params=UGLY, width=48, height=48, center=(123.456789012, -98.7654321),
                    dim=3, z=-3.14159265358979, direction=(0.3, -0.2, 0.9)),
}
NODES = ("gabor_noise2d", "phasor_noise2d", "gabor_noise3d")
GENERATORS = ("glsl", "osl", "msl")


def write(folder, scene: Scene):
    for name, text in materialx.generate(scene).items():
        path = os.path.join(folder, name)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as file:
            file.write(text)


def load(folder):
    """The example document with MaterialX's standard library and the folder's definitions
    and implementations, and the source search path (the folder, then MaterialX's)."""
    search = mx.FileSearchPath(os.path.dirname(mx.__file__))
    search.append(str(folder))
    library = mx.createDocument()
    mx.loadLibraries(mx.getDefaultDataLibraryFolders(), search, library)
    for name in ("gabor_defs.mtlx", "genglsl/gabor_genglsl_impl.mtlx",
                 "genosl/gabor_genosl_impl.mtlx", "genmsl/gabor_genmsl_impl.mtlx"):
        mx.readFromXmlFile(library, os.path.join(folder, name))
    doc = mx.createDocument()
    doc.importLibrary(library)
    mx.readFromXmlFile(doc, os.path.join(folder, "gabor_example.mtlx"))
    return doc, search


def generator(kind: str):
    module = {"glsl": "PyMaterialXGenGlsl", "osl": "PyMaterialXGenOsl",
              "msl": "PyMaterialXGenMsl"}[kind]
    name = {"glsl": "GlslShaderGenerator", "osl": "OslShaderGenerator",
            "msl": "MslShaderGenerator"}[kind]
    return getattr(__import__(f"MaterialX.{module}", fromlist=[name]), name).create()


def shaders(doc, search, kind: str) -> dict:
    """Each example output's generated shader by the `kind` generator."""
    made = {}
    gen = generator(kind)
    context = genshader.GenContext(gen)
    context.registerSourceCodeSearchPath(search)
    for output in doc.getNodeGraph("NG_gabor_example").getOutputs():
        made[output.getName()] = gen.generate(output.getName(), output, context)
    return made


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    folders = {}
    for name, scene in CASES.items():
        folder = tmp_path_factory.mktemp(name)
        write(folder, scene)
        folders[name] = load(folder)
    return folders


def test_the_library_validates_and_defines_the_nodes(library):
    doc, _ = library["anisotropic-zoom2.5"]
    assert doc.validate() == (True, "")
    nodedefs = {d.getName(): d for d in doc.getNodeDefs()}
    for node in (f"ND_{node}_float" for node in NODES):
        inputs = {i.getName(): i for i in nodedefs[node].getInputs()}
        assert inputs["a"].getValueString() == str(PRESETS["report-aniso-2"].a)
        assert inputs["a"].getAttribute("uimin") == "0.001"
        coordinate, stream = ("position", "Pobject") if "3d" in node else ("texcoord", "UV0")
        assert inputs[coordinate].getDefaultGeomPropString() == stream
        if "3d" not in node:
            assert inputs["omega0"].getValueString() == str(PRESETS["report-aniso-2"].omega0)
            assert inputs["periodx"].getValueString() == "0"  # not tileable: the Morton grid
        targets = {i.getTarget() for i in doc.getImplementations() if i.getNodeDefString() == node}
        assert targets == {"genglsl", "genosl", "genmsl"}
    broken = mx.createDocument()
    broken.importLibrary(doc)
    graph = broken.addNodeGraph("NG_broken")
    node = graph.addNode("gabor_noise2d", "g1", "float")
    node.setInputValue("K", 1, "integer")  # a float input given an integer: invalid
    assert not broken.validate()[0]


@pytest.mark.parametrize("kind", GENERATORS)
def test_every_generator_makes_every_node(library, kind):
    doc, search = library["band-limited-square"]
    made = shaders(doc, search, kind)
    assert set(made) == {f"{node}_out" for node in NODES}
    for name, shader in made.items():
        code = shader.getSourceCode(genshader.PIXEL_STAGE)
        function = "mx_" + name.replace("_out", "_float")
        assert code.count(function + "(") >= 2, (kind, name)  # defined and called


def test_generated_glsl_compiles(library, tmp_path):
    if shutil.which("glslangValidator") is None:
        pytest.skip("glslangValidator missing (apt-get install glslang-tools)")
    doc, search = library["anisotropic-zoom2.5"]
    for name, shader in shaders(doc, search, "glsl").items():
        for stage, suffix in ((genshader.PIXEL_STAGE, "frag"), (genshader.VERTEX_STAGE, "vert")):
            path = tmp_path / f"{name}.{suffix}"
            path.write_text(shader.getSourceCode(stage))
            done = subprocess.run(["glslangValidator", str(path)], capture_output=True,
                                  text=True, timeout=60)
            assert done.returncode == 0, done.stdout[-2000:]


def draw(gl, shader, scene: Scene, values: dict | None = None) -> np.ndarray:
    """MaterialX's generated GLSL, both stages, over scene.size: a quad with position and
    texcoord (0, 0) … (1, 1) (u_viewProjectionMatrix mapping it onto the viewport), the
    node's inputs at their defaults in the shader or set to `values` (exact) where given;
    red channel, row 0 = top."""
    ctx = gl.ctx
    program = ctx.program(vertex_shader=shader.getSourceCode(genshader.VERTEX_STAGE),
                          fragment_shader=shader.getSourceCode(genshader.PIXEL_STAGE))
    onto = np.array([[2, 0, 0, -1], [0, 2, 0, -1], [0, 0, 1, 0], [0, 0, 0, 1]], "f4")
    program["u_viewProjectionMatrix"].write(onto.T.tobytes())  # column-major
    for name in program:
        key = name.split("1_", 1)[-1]
        if values and name.startswith(tuple(f"{node}1_" for node in NODES)) and key in values:
            kind = int if key in ("mode", "seed", "profile", "periodx", "periody") else float
            value = [kind(v) for v in values[key].split(",")]
            program[name] = value[0] if len(value) == 1 else tuple(value)
    quad = np.array([0, 0, 0, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 1, 1, 0, 1, 1], "f4")
    buffer = ctx.buffer(quad.tobytes())
    attributes = (buffer, "3f 2f", "i_position", "i_texcoord_0") if "i_texcoord_0" in program \
        else (buffer, "3f 8x", "i_position")  # the 3-D node reads the position only
    vao = ctx.vertex_array(program, [attributes])
    target = Target(ctx, scene.size)
    try:
        target.framebuffer.use()
        vao.render(mode=moderngl.TRIANGLE_STRIP)
        rgba = np.frombuffer(target.read((0, 0, *scene.size)), np.float32)
    finally:
        for thing in (target, vao, buffer, program):
            thing.release()
    return rgba.reshape(scene.height, scene.width, 4)[::-1, :, 0]


def truths(scene: Scene) -> dict:
    """What each node draws, by `gabor render`: the 2-D value and phasor noise of the scene's
    parameters (tileable as it is), the 3-D node the slice z of its solid noise."""
    flat = {key: getattr(scene, key) for key in ("params", "width", "height", "center",
                                                 "zoom", "profile", "duty", "tileable")}
    solid = {key: getattr(scene, key) for key in ("params", "width", "height", "center", "zoom",
                                                  "z", "direction", "elevation_min",
                                                  "elevation_max")}
    return {"gabor_noise2d": Scene(**flat, signal="value"),
            "phasor_noise2d": Scene(**flat, signal="phasor"),
            "gabor_noise3d": Scene(**solid, dim=3)}


def node_values(scene: Scene, node: str) -> dict:
    if node == "gabor_noise3d":
        solid = truths(scene)[node].solid
        return materialx.defaults3(solid, scene.size, scene.center, scene.z, scene.zoom)
    return materialx.defaults(scene.params, scene.size, scene.center,
                              (scene.signal, scene.profile, scene.duty), scene.zoom,
                              scene.grid() if scene.tileable else None)


@pytest.mark.parametrize("case", CASES)
def test_generated_glsl_draws_gabor_render(library, gl, case):
    """Each node's generated GLSL, its inputs set to the document's values, is `gabor render`'s
    picture within 1/255 on ≥ 99.9 % of pixels. Its uniforms' defaults, as MaterialX's
    generator prints them (6 decimals), draw the same picture within 1e-4 where the flags'
    values have 6 decimals or fewer; where not ("digits") within 1/255 on ≥ 99 %: the shifted
    parameters move a few kernels' truncation edges across pixel centres."""
    scene = CASES[case]
    doc, search = library[case]
    made = shaders(doc, search, "glsl")
    for node, want_scene in truths(scene).items():
        want = picture(render_scene(want_scene, "gl", "egl"), want_scene)
        assert want.std() > 0.05
        got = draw(gl, made[f"{node}_out"], scene, node_values(scene, node))
        error = np.abs(got.astype(np.float64) - want)
        assert np.mean(error <= 1.0 / 255.0) >= 0.999, (node, error.max())
        as_printed = draw(gl, made[f"{node}_out"], scene)
        if case == "digits":
            error = np.abs(as_printed.astype(np.float64) - want)
            assert np.mean(error <= 1.0 / 255.0) >= 0.99, (node, error.max())
        else:  # derived values (the direction (cos, sin, 0) of omega0) lose a few digits
            assert np.mean(np.abs(as_printed - got) <= 1e-4) >= 0.999, node


def test_cli_writes_the_folder_all_or_nothing(tmp_path):
    out = tmp_path / "gabor-mtlx"
    assert gabor_here("snippet", "--target", "materialx", "--out", out).returncode == 0
    names = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    assert names == sorted(materialx.generate(Scene()))
    (out / "stale.txt").write_text("from before")
    again = gabor_here("snippet", "--target", "materialx", "--F0", "0.1", "--out", out)
    assert again.returncode == 0, again.stderr
    assert not (out / "stale.txt").exists()  # replaced whole
    assert 'name="F0" type="float" value="0.1"' in (out / "gabor_defs.mtlx").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["gabor-mtlx"]  # no debris
    for args, flag in ((["--generator", "blender"], "--target"), ([], "--out")):
        where = [] if flag == "--out" else ["--out", tmp_path / "other"]
        refused = gabor_here("snippet", "--target", "materialx", *args, *where)
        assert refused.returncode == 2 and refused.stderr.startswith(f"gabor: error: {flag}:")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["gabor-mtlx"]


def test_a_failed_folder_write_leaves_the_old_folder_and_no_debris(tmp_path):
    from viewer.io.atomic import WriteError, write_folder

    out = tmp_path / "lib"
    write_folder(out, {"a.txt": "old", "sub/b.txt": "old"})
    with pytest.raises(WriteError, match="cannot write"):  # the second file cannot be made
        write_folder(out, {"a.txt": "new", "x" * 300 + ".txt": "new"})
    assert (out / "a.txt").read_text() == "old" and (out / "sub" / "b.txt").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lib"]


@pytest.mark.slow
def test_generated_osl_compiles_in_cycles(library, tmp_path):
    """MaterialX's OSL of every node, with its include files beside it, compiles in Blender's
    Cycles and renders: the 3-D node (position = Pobject, the plane's 0 … 1) is `gabor render
    --dim 3`'s picture within 1e-3 on ≥ 99 % of pixels; the 2-D nodes' texcoord is OSL's u, v
    (Cycles' per-triangle parameters), so their pictures are not compared."""
    import importlib.util
    import sys

    from conftest import REPO

    spec = importlib.util.spec_from_file_location("blender_compare",
                                                  REPO / "bench" / "blender_compare.py")
    compare = sys.modules.setdefault("blender_compare", importlib.util.module_from_spec(spec))
    if not hasattr(compare, "why_no_blender"):
        spec.loader.exec_module(compare)
    if compare.why_no_blender():
        pytest.skip(compare.why_no_blender())
    includes = os.path.join(os.path.dirname(mx.__file__), "libraries", "stdlib", "genosl",
                            "include")
    for name in os.listdir(includes):
        shutil.copy(os.path.join(includes, name), tmp_path / name)
    doc, search = library["solid"]  # square: the plane 0 … 1 is its view
    jobs = []
    for name, shader in shaders(doc, search, "osl").items():  # its output: NAME1
        source = tmp_path / f"{name}.osl"
        source.write_text(shader.getSourceCode(genshader.PIXEL_STAGE))
        jobs.append({"osl": str(source), "out": str(tmp_path / f"{name}.exr"),
                     "region": [0, 0, 1, 1], "output": f"{name}1"})
    (tmp_path / "jobs.json").write_text(json.dumps(jobs))
    done = subprocess.run([str(compare.blender_python()), str(compare.HARNESS), "--osl-jobs",
                           str(tmp_path / "jobs.json"), "--size", "48"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, (done.stdout + done.stderr)[-1500:]
    for name in ("gabor_noise2d_out", "phasor_noise2d_out"):
        assert compare.read_exr(tmp_path / f"{name}.exr").std() > 0.01
    got = compare.read_exr(tmp_path / "gabor_noise3d_out.exr")[..., 0].astype(np.float64)
    want_scene = truths(CASES["solid"])["gabor_noise3d"]
    want = picture(render_scene(want_scene, "gl", "egl"), want_scene)
    error = np.abs(got - want)
    assert want.std() > 0.05 and np.mean(error <= 1e-3) >= 0.99, (error.max(), np.mean(error <= 1e-3))
