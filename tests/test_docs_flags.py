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


def test_settings_page_and_readme_table_are_current():
    """docs/settings.md and README's Parameters table are the settings table's
    (regenerate: python -m viewer.core.model.settingsdocs > docs/settings.md; … --readme)."""
    from viewer.core.model.settingsdocs import reference_page, with_readme_table

    assert (REPO / "docs" / "settings.md").read_text() == reference_page()
    readme = (REPO / "README.md").read_text()
    assert readme == with_readme_table(readme)


def test_every_setting_is_a_flag_of_its_commands_with_its_help():
    """Each row of the settings table is a flag of exactly the commands it names, and its
    --help line carries the row's valid values and default."""
    import argparse

    from viewer.cli.flags import build_parser
    from viewer.core.model.settings import SETTINGS

    parser = build_parser()
    subs = next(a for a in parser._actions if a.dest == "command").choices
    for setting in SETTINGS:
        for name in ("render", "preview", "snippet"):
            action = subs[name]._option_string_actions.get(setting.flag)
            if name not in setting.commands:
                if name != "snippet" or setting.key not in ("tileable", "size"):
                    assert action is None, (name, setting.flag)
                continue
            assert action is not None, (name, setting.flag)
            assert action.help == setting.help_text(), setting.flag
            assert f"(default {setting.default_text})" in action.help
            negatable = isinstance(action, argparse.BooleanOptionalAction)
            assert negatable == setting.negatable, setting.flag


def test_settings_checks_name_the_flag_and_range():
    """A number outside its row's range is refused naming the row's flag and its range, at
    the scene and at the command line alike."""
    from viewer.core import ParamError, Scene
    from viewer.core.model.settings import BY_KEY

    for key, bad in (("zoom", 0), ("fmax", 2e3), ("filter_width", -1), ("mesh_scale", 0),
                     ("camera_height", 2e6), ("fov", 0.5), ("distance", 1.0)):
        setting = BY_KEY[key]
        with pytest.raises(ParamError) as error:
            Scene(**{key: bad})
        assert error.value.flag == setting.name
        assert setting.range_text in str(error.value)
    for key, bad in (("spectrum_window", 17), ("dim", 4)):
        with pytest.raises(ParamError, match=BY_KEY[key].range_text):
            Scene(**{key: bad})
    with pytest.raises(ParamError, match="one of linear, log"):
        Scene(spectrum_scale="lin")
