"""Shader sources: ``#include`` resolution and compile errors mapped to files; where they live
(shaders/lib and shaders/app) is viewer.gl.shaderdir, whose functions this module re-exports.

Includes are expanded with ``#line LINE FILE_INDEX`` markers, so the driver's messages
(``FILE_INDEX:LINE(COL): error: …``) can be rewritten as ``path:LINE: error: …``.
"""

from __future__ import annotations

import os
import re

from ..core.critical import deferred
from .shaderdir import find, shader_dir, shader_file, shader_folders  # noqa: F401 (re-exported)

INCLUDE = re.compile(r'^\s*#\s*include\s+[<"]([^">]+)[>"]\s*$')
DRIVER_LOCATION = r"\b(\d+):(\d+)(?:\((\d+)\))?"  # compiled on use, by a failed compile


def generated() -> dict[str, str]:
    """Include files made from tables rather than stored: name → GLSL text."""
    from .uniforms import DECLARATIONS_FILE, declarations

    return {DECLARATIONS_FILE: declarations()}


class ShaderError(RuntimeError):
    """A shader failed to load or compile; the message names file and line."""


class Source:
    """Expanded GLSL text and the files its ``#line`` indices refer to (`files`: paths, or
    <name> for a generated include). A plain class: a dataclass compiles three methods at
    every start (docs/spec.md §14)."""

    def __init__(self, text: str, files: list[str]):
        self.text, self.files = text, files

    def locate(self, message: str) -> str:
        """The driver's message with ``INDEX:LINE(COL)`` rewritten as ``file:LINE``."""
        def rewrite(match: re.Match) -> str:
            index, line = int(match.group(1)), match.group(2)
            if index >= len(self.files):
                return match.group(0)
            return f"{os.path.basename(self.files[index])}:{line}"
        return re.sub(DRIVER_LOCATION, rewrite, message)


def expand(path, search: list | None = None) -> Source:
    """`path` (str or os.PathLike) with every ``#include "name"`` replaced by that file,
    recursively.

    Names resolve against the including file's folder, then the folders of `search`
    (default: shader_folders(), the application's and the library's).
    """
    search = list(search) if search is not None else shader_folders()
    files: list[str] = []
    text = _expand(os.fspath(path), search, files, stack=(), made=generated())
    return Source(text=text, files=files)


def _expand(path: str, search, files, stack, made: dict) -> str:
    here, base = os.path.realpath(path), os.path.basename(path)
    if here in stack:
        raise ShaderError(f"{base}: #include cycle")
    try:
        with open(path, "rb") as file:
            data = file.read()
        lines = data.decode("utf-8").splitlines()
    except OSError as error:
        raise ShaderError(f"{path}: cannot read ({error.strerror})") from None
    except UnicodeDecodeError as error:  # e.g. a Latin-1 é in a comment: shown like a compile error
        line = data.count(b"\n", 0, error.start) + 1
        raise ShaderError(f"{base}:{line}: not UTF-8 text (byte 0x{data[error.start]:02x}); "
                          "save the file as UTF-8") from None
    index = len(files)
    files.append(path)
    out, done = [], 0
    for row, match in _includes(lines):  # the lines between includes go over as slices
        out.extend(lines[done:row])
        done, number, name = row + 1, row + 1, match.group(1)
        if name in made:
            out.append(_virtual(name, made[name], files))
        else:
            target = find(name, [os.path.dirname(path), *search])
            if target is None:
                raise ShaderError(f"{base}:{number}: #include \"{name}\" not found")
            out.append(_expand(target, search, files, stack + (here,), made))
        out.append(f"#line {number + 1} {index}")
    out.extend(lines[done:])
    if lines and lines[0].lstrip().startswith("#version"):
        out.insert(1, f"#line 2 {index}")
    else:
        out.insert(0, f"#line 1 {index}")
    return "\n".join(out)


def _includes(lines: list[str]) -> list[tuple[int, re.Match]]:
    """(row, match) of each ``#include`` line, rows from 0: the pattern runs only on lines
    that mention it (a program is ~3000 lines, a dozen of them includes)."""
    return [(row, match) for row, line in enumerate(lines)
            if "include" in line and (match := INCLUDE.match(line))]


def inline(name: str, seen: set | None = None) -> str:
    """Shader file `name` (shader_file) as one self-contained text: each ``#include "x"``
    replaced by x, inlined in turn, the first time; again (or a name in `seen`, which this
    fills) it becomes the comment ``// (x: above)``. No ``#line`` markers: the text other
    engines get (``gabor snippet``, docs/snippet.md)."""
    seen = set() if seen is None else seen
    seen.add(name)
    out = []
    with open(shader_file(name)) as file:
        text = file.read()
    for line in text.rstrip("\n").split("\n"):
        match = INCLUDE.match(line)
        if not match:
            out.append(line)
        elif match.group(1) in seen:
            out.append(f"// ({match.group(1)}: above)")
        else:
            out.append(inline(match.group(1), seen))
    return "\n".join(out)


def _virtual(name: str, text: str, files: list[str]) -> str:
    """A generated include as expanded text, with a file index of its own."""
    files.append(f"<{name}>")
    return f"#line 1 {len(files) - 1}\n{text}"


def program(ctx, vertex, fragment, defines: dict | None = None):
    """A linked moderngl program from two files; ShaderError with file:line on failure."""
    return link(ctx, expand(vertex), with_defines(expand(fragment), defines))


def with_defines(source: Source, defines: dict | None) -> Source:
    """`source` with ``#define NAME VALUE`` lines after its ``#version`` line."""
    return Source(_define(source.text, defines), source.files)


def link(ctx, vs: Source, fs: Source):
    """A linked moderngl program from expanded sources; ShaderError with file:line on failure."""
    import moderngl  # only where a program is made: the snippet generator needs no GL

    try:
        with deferred():  # the driver's compile and link are not to be unwound half-way
            return ctx.program(vertex_shader=vs.text, fragment_shader=fs.text)
    except moderngl.Error as error:
        raise ShaderError(_compile_message(str(error), {"vertex_shader": vs,
                                                        "fragment_shader": fs})) from None


def _compile_message(message: str, sources: dict[str, Source]) -> str:
    """The driver's error lines, each as ``file:LINE: error: …`` for the stage that failed."""
    source = next((src for stage, src in sources.items() if stage in message), None)
    lines = [line for line in message.splitlines() if re.search(r"error|warning", line, re.I)
             and "Compiler failed" not in line]
    if source is None or not lines:
        return message.strip()
    return "\n".join(source.locate(line) for line in lines)


def _define(text: str, defines: dict | None) -> str:
    """Insert ``#define NAME VALUE`` lines right after the ``#version`` line."""
    if not defines:
        return text
    head, _, rest = text.partition("\n")
    block = "\n".join(f"#define {k} {v}" for k, v in defines.items())
    return f"{head}\n{block}\n{rest}"


def main(argv: list[str]) -> int:
    """``python -m viewer.gl.shaders NAME``: NAME inlined on stdout (docs/snippet.md); no name
    or an unknown one: one line on stderr, exit 2."""
    import sys

    if len(argv) != 1:
        print("usage: python -m viewer.gl.shaders NAME (a file of shaders/app or shaders/lib, "
              "e.g. gabor.glsl)", file=sys.stderr)
        return 2
    try:
        text = inline(argv[0])
    except (FileNotFoundError, IsADirectoryError):
        names = sorted(n for folder in shader_folders() for n in os.listdir(folder)
                       if n.endswith((".glsl", ".frag", ".vert")))
        print(f"error: no shader {argv[0][:80]!r} in shaders/app or shaders/lib (e.g. "
              f"{', '.join(names[:4])}, …)", file=sys.stderr)
        return 2
    print(text)
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main(sys.argv[1:]))
