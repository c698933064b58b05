"""docs/spec.md §5 and the README's command line list the real flags: every flag of every
command is documented there, and every flag they show exists (argparse is the truth)."""

from __future__ import annotations

import re

import pytest

from conftest import REPO

FLAG = re.compile(r"--[A-Za-z](?:[\w-]*\w)?")
SCENE_COMMANDS = ("render", "preview", "snippet")  # the spec's scene-flags table covers these


def commands() -> dict:
    from viewer.cli.flags import build_parser

    parser = build_parser()
    subs = next(a for a in parser._actions if a.dest == "command").choices
    return {name: {flag for action in sub._actions for flag in action.option_strings
                   if flag.startswith("--") and flag != "--help"} for name, sub in subs.items()}


def usage_lines(text: str) -> dict:
    """The flags of each `gabor NAME …` entry of the first fenced block of `text`."""
    block = text.split("```")[1]
    entries = re.split(r"\ngabor ", "\n" + block)
    return {entry.split()[0]: set(FLAG.findall(entry)) for entry in entries if entry.strip()}


def spec_section() -> tuple[dict, set]:
    spec = (REPO / "docs" / "spec.md").read_text()
    section = spec[spec.index("## 5. Command line"):spec.index("### Params files")]
    table = section[section.index("**Scene flags**"):section.index("A negative value")]
    return usage_lines(section), set(FLAG.findall(table))


@pytest.mark.parametrize("name", ["render", "preview", "snippet", "bench", "info", "fit"])
def test_spec_section_5_documents_every_flag(name):
    usage, table = spec_section()
    real = commands()[name]
    documented = usage.get(name, set()) | (table if name in SCENE_COMMANDS else set())
    assert real - documented == set(), f"gabor {name}: flags missing from docs/spec.md §5"
    assert usage.get(name, set()) - real == set(), f"gabor {name}: §5 shows flags it lacks"


def test_readme_command_line_shows_only_real_flags():
    readme = (REPO / "README.md").read_text()
    usage = usage_lines(readme[readme.index("## Command line"):])
    real = commands()
    assert set(usage) == set(real)
    for name, flags in usage.items():
        assert flags - real[name] == set(), f"README: gabor {name} shows flags it lacks"
    assert real["render"] - usage["render"] == set(), "README: render flags missing"
