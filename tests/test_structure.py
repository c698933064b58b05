"""The layers (docs/spec.md §6): what each may import, checked on the source and by running
imports with the heavy libraries blocked."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PACKAGE = REPO / "viewer"
# layer → the layers it may import (besides itself and the package face's __version__)
ALLOWED = {"core": set(), "gl": {"core"}, "io": {"core"}, "engines": {"core", "gl"},
           "pipeline": {"core", "gl", "io"}, "preview": {"core", "gl", "io", "engines", "pipeline"},
           "api": {"core", "gl", "io", "pipeline"},
           "cli": {"core", "gl", "io", "api", "preview", "bench", "engines", "pipeline"},
           "bench": {"core", "gl", "io", "api", "preview", "pipeline"}}
BLOCKER = """
import sys
class Blocked:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {blocked!r}:
            raise ImportError(f'{{name}} is blocked in this test')
sys.meta_path.insert(0, Blocked())
"""


def modules() -> dict[str, Path]:
    """Dotted module name → file, for every module of the package."""
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(REPO).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def imported(name: str, path: Path) -> set[str]:
    """The project modules that module `name` imports (anywhere in it, lazily too)."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = package
            for _ in range(node.level - 1):
                base = base.rsplit(".", 1)[0]
            target = (f"{base}.{node.module}" if node.module else base) if node.level \
                else node.module
            found.add(target)
            found.update(f"{target}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
    known = modules()
    return {m for m in found if m in known and m != name}


def layer(name: str) -> str:
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else "face"


def test_imports_run_one_way():
    wrong = []
    for name, path in modules().items():
        if layer(name) == "face":
            continue
        for target in imported(name, path):
            if layer(target) not in ALLOWED[layer(name)] | {layer(name), "face"}:
                wrong.append(f"{name} imports {target}")
            if layer(target) == "face" and layer(name) != "face" and target != "viewer":
                wrong.append(f"{name} imports {target}")
    assert not wrong, wrong


def test_no_import_cycle():
    graph = {name: imported(name, path) for name, path in modules().items()}
    graph = {n: {t for t in targets if t != "viewer"} for n, targets in graph.items()}
    state: dict[str, int] = {}

    def visit(node, stack):
        state[node] = 1
        for target in graph.get(node, ()):
            if state.get(target) == 1:
                raise AssertionError(f"import cycle: {' → '.join(stack + [node, target])}")
            if target not in state:
                visit(target, stack + [node])
        state[node] = 2

    for node in graph:
        if node not in state:
            visit(node, [])


def run_blocked(blocked: set[str], code: str) -> subprocess.CompletedProcess:
    program = BLOCKER.format(blocked=sorted(blocked)) + code
    return subprocess.run([sys.executable, "-c", program], capture_output=True, text=True,
                          timeout=120, cwd=REPO)


def test_core_imports_without_gl_images_or_imgui():
    code = """
import pkgutil, importlib, viewer.core as core
for info in pkgutil.walk_packages(core.__path__, "viewer.core."):
    importlib.import_module(info.name)
from viewer.core import GaborParams, Scene
from viewer.core.l09 import reference
assert reference.render(Scene(params=GaborParams(impulses=4), width=8, height=8)).std() > 0
import sys
assert not {"moderngl", "OpenImageIO", "imgui_bundle"} & set(sys.modules)
print("ok")
"""
    proc = run_blocked({"moderngl", "OpenImageIO", "imgui_bundle", "glcontext"}, code)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr


def test_io_and_a_numpy_export_work_without_gl(tmp_path):
    code = f"""
import pkgutil, importlib, viewer.io as io
for info in pkgutil.iter_modules(io.__path__):
    importlib.import_module(f"viewer.io.{{info.name}}")
from viewer.api import export
from viewer.core import Scene
from viewer.io.images import Output, read
export(Scene(width=16, height=8), Output({str(tmp_path / 'n.png')!r}), backend="numpy")
pixels, record = read({str(tmp_path / 'n.png')!r})
assert pixels.shape == (8, 16, 1) and record["scene"]["width"] == 16
import sys
assert not {{"moderngl", "glcontext"}} & set(sys.modules)
print("ok")
"""
    proc = run_blocked({"moderngl", "glcontext", "imgui_bundle"}, code)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr


@pytest.mark.parametrize("statement, absent", [
    ("import viewer", {"numpy", "moderngl", "OpenImageIO"}),
    ("import viewer.cli", {"moderngl", "OpenImageIO", "imgui_bundle"}),
    ("import viewer.preview", {"imgui_bundle", "moderngl"}),
])
def test_faces_import_lazily(statement, absent):
    code = f"import sys\n{statement}\nprint(sorted(set({sorted(absent)!r}) & set(sys.modules)))"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60, cwd=REPO)
    assert proc.returncode == 0 and proc.stdout.strip() == "[]", proc.stdout + proc.stderr


def test_uniform_reference_page_is_current():
    from viewer.gl.uniforms import reference_page

    assert (REPO / "docs" / "uniforms.md").read_text() == reference_page()


def test_uniform_declarations_come_from_the_table(gl):
    """render.frag and user shaders declare exactly the table's uniforms; the scene's values
    set every scene-fed uniform the program uses."""
    from viewer.core import Scene
    from viewer.gl import shaders
    from viewer.gl.uniforms import UNIFORMS, declarations, scene_uniforms

    text = shaders.expand(shaders.shader_file("render.frag")).text
    assert "uniform float u_K;" in text and text.count("uniform float u_K") == 1
    assert set(scene_uniforms(Scene())) == {u.name for u in UNIFORMS if u.feed == "scene"}
    user = declarations(user=True, skip={"iTime"})
    assert "float iTime;" not in user and "uniform vec3 iResolution;" in user
    assert "u_pixelOrigin" not in user and "u_pixelOrigin" in declarations()


# What each command may load (docs/spec.md §14, lazy imports). OpenImageIO itself imports
# subprocess; `gabor info` probes OSMesa, whose library search (ctypes.util) imports tempfile.
NEVER = {"imgui_bundle", "scipy", "trimesh", "secrets", "hmac", "hashlib", "tomllib", "socket",
         "difflib"}
# glcontext's own library search, argparse's terminal width (shutil, with bz2 and lzma)
SEARCHES = {"ctypes.util", "tempfile", "random", "shutil", "bz2", "lzma"}
# what a 2-D render of the noise view never needs: 3-D, meshes, the bake, the numpy twin, the
# periodogram's FFT, the pixel filter (docs/spec.md §14)
NOT_2D = {"viewer.core.solid.params", "viewer.core.solid.noise", "viewer.core.solid.views",
          "viewer.core.solid.spectrum", "viewer.core.surface.mesh", "viewer.io.mesh", "viewer.core.surface.bake",
          "viewer.core.l09.reference", "viewer.core.l09.spectrum", "viewer.core.l09.filtering"}
GENERATOR = {"viewer.engines.glsl"}  # gabor snippet's only: the parser's targets need it not
COMMAND_IMPORTS = [  # argv, modules that must not be loaded when it exits
    (["--help"], NEVER | SEARCHES | GENERATOR | {"OpenImageIO", "moderngl", "glcontext",
                                                 "subprocess"}),
    (["snippet", "--target", "glsl330"],
     NEVER | SEARCHES | {"OpenImageIO", "moderngl", "glcontext", "subprocess"}),
    (["info"], NEVER - {"socket"} | {"OpenImageIO"}),  # importlib.metadata's email loads socket
    (["render", "--size", "16", "--quiet", "--out", "{tmp}/n.png"],
     NEVER | SEARCHES | NOT_2D | GENERATOR),
]


@pytest.mark.parametrize("argv, absent", COMMAND_IMPORTS, ids=lambda v: " ".join(v)
                         if isinstance(v, list) else "")
def test_commands_import_only_what_they_need(argv, absent, tmp_path):
    import os

    from viewer.bench.startup import modules_of

    argv = [part.format(tmp=tmp_path) for part in argv]
    loaded = set(modules_of(argv, dict(os.environ), REPO, tmp_path))
    assert "viewer.cli" in loaded and "numpy" in loaded  # the record saw the run
    assert not absent & loaded, sorted(absent & loaded)


def test_a_random_seed_and_a_params_file_load_their_modules(tmp_path):
    """The lazily imported modules still load where they are needed (and the record sees
    them), so the test above can fail."""
    import os

    from viewer.bench.startup import modules_of

    params = tmp_path / "p.toml"
    params.write_text("impulses = 4\n")
    loaded = set(modules_of(["render", "--size", "16", "--quiet", "--seed", "random",
                             "--params", str(params), "--out", str(tmp_path / "n.png")],
                            dict(os.environ), REPO, tmp_path))
    assert {"secrets", "tomllib", "OpenImageIO", "moderngl"} <= loaded
    assert (tmp_path / "n.png").is_file()


@pytest.mark.parametrize("flags, needed", [
    (["--dim", "3", "--filter", "--backend", "numpy"],
     {"viewer.core.solid.params", "viewer.core.solid.views", "viewer.core.l09.filtering"}),
    (["--view", "periodogram", "--backend", "numpy"],
     {"viewer.core.l09.reference", "viewer.core.l09.spectrum"}),
    (["--view", "mesh", "--mesh", "sphere"], {"viewer.core.surface.mesh", "viewer.io.mesh"}),
    (["--view", "mesh-uv", "--mesh", "sphere"], {"viewer.core.surface.bake"}),
], ids=["3-D filtered", "periodogram", "mesh", "bake"])
def test_the_lazily_loaded_modules_load_where_needed(flags, needed, tmp_path):
    """The modules a 2-D render never loads (NOT_2D above) load with the scenes that need
    them, and the record sees them: the render case above can fail."""
    import os

    from viewer.bench.startup import modules_of

    out = tmp_path / "n.exr"
    loaded = set(modules_of(["render", "--size", "16", "--quiet", *flags, "--out", str(out)],
                            dict(os.environ), REPO, tmp_path))
    assert needed <= loaded and needed <= NOT_2D, sorted(needed - loaded)
    assert out.is_file()


def frozen_dataclasses(path: Path) -> list[str]:
    """The classes of a module made by ``@dataclass(frozen=True)`` (or ``dataclasses.…``)."""
    return [node.name for node in ast.walk(ast.parse(path.read_text()))
            if isinstance(node, ast.ClassDef)
            and any(map(is_frozen_dataclass, node.decorator_list))]


def is_frozen_dataclass(decorator: ast.expr) -> bool:
    """Whether a decorator is ``dataclass(…, frozen=True, …)``."""
    return (isinstance(decorator, ast.Call)
            and ast.unparse(decorator.func) in {"dataclass", "dataclasses.dataclass"}
            and any(k.arg == "frozen" and ast.literal_eval(k.value) for k in decorator.keywords))


def test_a_render_defines_no_frozen_dataclass(tmp_path):
    """The frozen value classes a render loads are @frozen (viewer.core.model.frozen: one compiled
    method each, not six; docs/spec.md §14); the check sees the ones that are not."""
    import os

    from viewer.bench.startup import modules_of

    assert frozen_dataclasses(PACKAGE / "core" / "surface" / "mesh.py") == ["Mesh"]  # the check sees them
    loaded = modules_of(["render", "--size", "16", "--quiet", "--out", str(tmp_path / "n.png")],
                        dict(os.environ), REPO, tmp_path)
    known = modules()
    found = {name: frozen_dataclasses(known[name]) for name in loaded if name in known}
    assert not {name: classes for name, classes in found.items() if classes}
    assert "viewer.core.model.frozen" in loaded


def module_level_imports(path: Path) -> set[str]:
    """The modules a file imports when it is imported: outside functions (not the lazy
    imports), class bodies and ``if``/``try`` blocks included; relative imports left out."""
    found, nodes = set(), list(ast.parse(path.read_text()).body)
    while nodes:
        node = nodes.pop()
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and not node.level:
            found.add(node.module)
        elif not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            nodes.extend(ast.iter_child_nodes(node))
    return found


@pytest.mark.parametrize("argv", [
    ["--help"], ["info"], ["snippet", "--target", "glsl330"],
    ["render", "--size", "16", "--quiet", "--out", "{tmp}/n.png"],
], ids=lambda argv: argv[0])
def test_the_commands_do_not_load_pathlib(argv, tmp_path):
    """No module of the package that these commands load imports pathlib (it brings
    urllib.parse, ipaddress, fnmatch and ntpath into every start, docs/spec.md §14): they work
    on str paths with os.path. Nothing else loads it, but for `gabor info`'s versions:
    importlib.metadata imports pathlib itself."""
    import os

    from viewer.bench.startup import modules_of

    assert "pathlib" in module_level_imports(PACKAGE / "bench" / "startup.py")  # the check sees it
    assert "tempfile" not in module_level_imports(PACKAGE / "engines" / "glsl.py")  # lazy: not
    argv = [part.format(tmp=tmp_path) for part in argv]
    loaded = modules_of(argv, dict(os.environ), REPO, tmp_path)
    known = modules()
    assert "viewer.cli" in loaded  # the record saw the run
    assert not [name for name in loaded
                if name in known and "pathlib" in module_level_imports(known[name])]
    # gabor info reads the versions through importlib.metadata, which imports pathlib itself
    if argv != ["info"] or "importlib.metadata" not in loaded:
        assert "pathlib" not in loaded, "pathlib is loaded (by a lazy import or a library)"


def test_no_subpackage_shadows_a_public_name():
    """Importing viewer.X sets the package's attribute X: a module named as one of the face's
    lazy public names (viewer.render, …) would replace that name once imported."""
    import viewer

    names = {name.split(".")[1] for name in modules() if name.count(".") >= 1}
    assert "core" in names and not names & set(viewer._PUBLIC), sorted(names & set(viewer._PUBLIC))
