"""The docs' views of the settings table (viewer.core.model.settings): docs/settings.md and
README.md's Parameters table, generated; tests/test_docs_flags.py keeps both current.

``python -m viewer.core.model.settingsdocs > docs/settings.md`` writes the page,
``… --readme`` rewrites README.md's table in place.
"""

from __future__ import annotations

from .settings import SETTINGS

GROUP_TITLES = {"noise": "One noise's parameters (docs/spec.md §2)",
                "band": "Band-limited ranges (docs/spec.md §2)",
                "frame": "The design and the frame (docs/spec.md §1, §4)",
                "filter": "Anti-aliasing (docs/spec.md §2)",
                "camera": "The plane view's camera (docs/spec.md §4)",
                "spectrum": "The spectral views (docs/spec.md §3)",
                "signal": "What a pixel shows (docs/spec.md §10)",
                "generator": "The generator and Blender's node (docs/spec.md §11)",
                "mesh": "The mesh views (docs/spec.md §13)",
                "solid": "Solid noise (docs/spec.md §12)"}
README_GROUPS = ("noise", "band", "signal", "solid")  # README's Parameters table
README_MARKERS = ("<!-- settings table: generated, python -m viewer.core.model.settingsdocs "
                  "--readme -->", "<!-- end of the settings table -->")


def reference_page() -> str:
    """docs/settings.md: every scene setting, grouped, with its flag, meaning, unit, default
    and valid values, and the commands that take it."""
    parts = ["# Scene settings", "",
             "Generated from `viewer/core/model/settings.py` (`python -m viewer.core.model.settingsdocs "
             "> docs/settings.md`); the table there is the one source. A params file's key is "
             "the flag without its dashes (`F0-min` or `F0_min`). *commands*: which of "
             "`gabor render`, `preview` and `snippet` take the flag; render and snippet refuse "
             "an explicit flag the scene would not use (docs/spec.md §5).", ""]
    for group, title in GROUP_TITLES.items():
        parts += [f"## {title}", "", flag_table((group,), commands=True)]
    return "\n".join(parts)


def flag_table(groups: tuple[str, ...] = (), commands: bool = False) -> str:
    """The settings of `groups` (all without) as the docs' markdown table: flag, meaning,
    unit, default, valid values."""
    extra = (" commands |", "---|") if commands else ("", "")
    rows = ["| flag | meaning | unit | default | valid |" + extra[0],
            "|---|---|---|---|---|" + extra[1]]
    for s in SETTINGS:
        if groups and s.group not in groups:
            continue
        flag = f"`{s.flag}`" + (f", `--no-{s.name}`" if s.negatable else "")
        used = f" {', '.join(s.commands)} |" if commands else ""
        rows.append(f"| {flag} | {s.help} | {s.unit or '—'} | {s.default_text} | "
                    f"{s.range_text or '—'} |{used}")
    return "\n".join(rows) + "\n"


def with_readme_table(readme: str) -> str:
    """README.md with its Parameters table (between README_MARKERS) made anew."""
    start, end = (readme.index(marker) for marker in README_MARKERS)
    head = readme[:start + len(README_MARKERS[0])]
    return f"{head}\n{flag_table(README_GROUPS)}{readme[end:]}"


if __name__ == "__main__":
    import sys

    if sys.argv[1:] == ["--readme"]:
        with open("README.md", encoding="utf-8") as file:
            text = with_readme_table(file.read())
        with open("README.md", "w", encoding="utf-8") as file:
            file.write(text)
    else:
        sys.stdout.write(reference_page())
