"""The documentation's structure holds: docs/spec.md's table of contents lists its sections in
order, every pointer into the spec names a section that exists, docs/architecture.md's module
list is the package's, and the Markdown files' relative links and anchors resolve."""

from __future__ import annotations

import re

import pytest

from conftest import REPO

SPEC = REPO / "docs" / "spec.md"
ARCHITECTURE = REPO / "docs" / "architecture.md"
PACKAGE = REPO / "viewer"
SKIP_DIRS = {".git", "__pycache__", "build", "dist", "node_modules"}
TEXT_SUFFIXES = {".py", ".md", ".glsl", ".frag", ".vert", ".comp", ".toml", ".txt", ".html",
                 ".js", ".gd", ".cfg", ".sh"}
# `docs/spec.md §5`, `spec.md §8, §14`, `spec §2–4`, `docs/spec.md) §6`: the numbers after it
POINTER = re.compile(r"spec(?:\.md)?\)?,? ?(§ ?\d+(?:–\d+)?(?:(?:, | and | or |/)§ ?\d+(?:–\d+)?)*)")
TITLED = re.compile(r"spec(?:\.md)?\)? \"([^\"]+)\"")  # `docs/spec.md "Anti-aliasing"`


def headings(text: str) -> list[tuple[int, str]]:
    """The spec's `## ` headings as (level, title)."""
    return [(len(m.group(1)), m.group(2).strip())
            for m in re.finditer(r"^(#{2,3}) (.+)$", text, flags=re.MULTILINE)]


def sections(text: str) -> list[tuple[int, str]]:
    """The numbered sections, (N, title), in the order the file has them."""
    out = []
    for level, title in headings(text):
        if level == 2:
            m = re.fullmatch(r"(\d+)\. (.+)", title)
            assert m, f"docs/spec.md: an unnumbered section {title!r}"
            out.append((int(m.group(1)), m.group(2)))
    return out


def contents(text: str) -> list[tuple[int, str]]:
    """The table of contents' rows, (N, name)."""
    start = text.index("| § | section | contents |")
    table = text[start:text.index("\n## ", start)]
    return [(int(m.group(1)), m.group(2).strip())
            for m in re.finditer(r"^\| (\d+) \| ([^|]+) \|", table, flags=re.MULTILINE)]


def subsections(text: str) -> dict[int, list[str]]:
    """Each section's `### ` titles."""
    out: dict[int, list[str]] = {}
    current = 0
    for level, title in headings(text):
        if level == 2:
            current = int(title.split(".")[0])
            out[current] = []
        else:
            out[current].append(title)
    return out


def test_table_of_contents_lists_every_section_in_order():
    text = SPEC.read_text()
    found, listed = sections(text), contents(text)
    numbers = [n for n, _ in found]
    assert numbers == list(range(1, len(found) + 1)), f"sections out of order: {numbers}"
    assert [n for n, _ in listed] == numbers, "the table of contents' rows are not the sections"
    for (n, name), (_, title) in zip(listed, found):
        assert title.startswith(name), f"§{n}: the contents say {name!r}, the heading {title!r}"


def test_the_checks_see_a_wrong_table_of_contents():
    text = SPEC.read_text()
    swapped = text.replace("| 12 | Solid noise", "| 99 | Solid noise")
    assert [n for n, _ in contents(swapped)] != [n for n, _ in sections(swapped)]
    assert numbers_of("docs/spec.md §8, §14 and the spec §2–4") == [8, 14, 2, 4]


def numbers_of(text: str) -> list[int]:
    return [int(n) for group in POINTER.findall(text) for n in re.findall(r"\d+", group)]


def text_files():
    for path in sorted(REPO.rglob("*")):
        parts = path.relative_to(REPO).parts
        if any(p in SKIP_DIRS or p.startswith(".venv") or p.endswith(".egg-info")
               for p in parts):
            continue
        if path.is_file() and (path.suffix in TEXT_SUFFIXES or path.name in {"Makefile", "run"}):
            yield path


def test_every_pointer_into_the_spec_names_a_section():
    text = SPEC.read_text()
    numbers = {n for n, _ in sections(text)}
    titles = [t for _, t in headings(text)]
    sub = subsections(text)
    wrong, seen = [], 0
    for path in text_files():
        if path == SPEC:
            continue
        body = path.read_text(errors="replace")
        where = path.relative_to(REPO)
        for n in numbers_of(body):
            seen += 1
            if n not in numbers:
                wrong.append(f"{where}: §{n}")
        for title in TITLED.findall(body):
            seen += 1
            if not any(t.startswith(title) for t in titles):
                wrong.append(f"{where}: {title!r}")
        # `docs/spec.md §2 Anti-aliasing`: a sub-section of that section
        for n, word in re.findall(r"spec(?:\.md)? §(\d+) ([A-Z][\w-]+)", body):
            known = [t for ts in sub.values() for t in ts]
            if any(t.startswith(word) for t in known) and int(n) in sub:
                if not any(t.startswith(word) for t in sub[int(n)]):
                    wrong.append(f"{where}: §{n} {word}")
    assert seen > 100, seen  # the pointers were found at all
    assert not wrong, wrong


def package_modules() -> set[str]:
    out = set()
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(REPO).with_suffix("").parts
        out.add(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return out


def table_names(text: str, heading: str) -> list[str]:
    """The dotted names in the first column of the table under `heading`."""
    start = text.index(f"\n## {heading}\n")
    end = text.find("\n## ", start + 1)
    section = text[start:end if end > 0 else len(text)]
    return re.findall(r"^\| `(viewer[\w.]*)` \|", section, flags=re.MULTILINE)


def test_architecture_lists_exactly_the_modules():
    listed = table_names(ARCHITECTURE.read_text(), "Modules")
    duplicated = {m for m in listed if listed.count(m) > 1}
    assert not duplicated, duplicated
    real = package_modules()
    assert real - set(listed) == set(), "modules missing from docs/architecture.md"
    assert set(listed) - real == set(), "docs/architecture.md lists modules that do not exist"


def test_architecture_lists_exactly_the_packages():
    listed = set(table_names(ARCHITECTURE.read_text(), "Packages"))
    real = {".".join(p.parent.relative_to(REPO).parts) for p in PACKAGE.rglob("__init__.py")}
    assert listed == real


def test_architecture_states_the_tested_import_rules():
    """Its layer table is test_structure's ALLOWED, row for row."""
    from test_structure import ALLOWED

    text = ARCHITECTURE.read_text()
    section = text[text.index("## Layers and import rules"):text.index("## Packages")]
    rows = re.findall(r"^\| `viewer\.(\w+)` \|[^|]*\| ([^|]*) \|$", section, flags=re.MULTILINE)
    stated = {layer: set() if may.strip() == "—" else {x.strip() for x in may.split(",")}
              for layer, may in rows}
    assert stated == ALLOWED


def slug(title: str) -> str:
    """GitHub's anchor of a heading."""
    return re.sub(r"[^\w\- ]", "", title.strip().lower()).replace(" ", "-")


MARKDOWN = [REPO / "README.md", REPO / "bench" / "README.md", *sorted((REPO / "docs").glob("*.md"))]


@pytest.mark.parametrize("path", MARKDOWN, ids=lambda p: str(p.relative_to(REPO)))
def test_relative_links_and_anchors_resolve(path):
    text = path.read_text()
    anchors = {slug(t) for t in re.findall(r"^#+ (.+)$", text, flags=re.MULTILINE)}
    wrong = []
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"[a-z]+:", target):
            continue
        file, _, anchor = target.partition("#")
        if file and not (path.parent / file).exists():
            wrong.append(target)
        elif not file and anchor not in anchors:
            wrong.append(target)
    assert not wrong, wrong


def test_readme_links_the_architecture():
    assert "](docs/architecture.md)" in (REPO / "README.md").read_text()
