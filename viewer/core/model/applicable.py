"""Flags a scene would silently ignore (docs/spec.md §5): the one-shot commands refuse them.

`gabor render` and `gabor snippet` draw one scene once, so an explicit flag that this scene
does not use (``--profile`` without ``--signal phasor``, ``--z`` without ``--dim 3``,
``--blender-scale`` without ``--generator blender``, ``--mesh`` outside the mesh views, …) is
a mistake to name, not a setting to drop. The preview window keeps such settings: its
controls can switch to the view, signal, generator or dimension that uses them. Only the
explicit flags count; settings from a preset, a params file or an image stay as they are.
Each setting's rule is its ``unused`` column in viewer.core.model.settings.
"""

from __future__ import annotations

from .checks import ParamError
from .settings import SETTINGS


def refusals(given: set, scene) -> list[tuple[str, bool, str]]:
    """(key, refused, why) for each setting with a rule; `given` the keys of the explicit
    flags."""
    out = []
    for setting in SETTINGS:
        if setting.unused is not None:
            why = setting.unused(scene)
            out.append((setting.key, setting.key in given and why is not None, why or ""))
    return out


def check_applicable(flags: dict, scene) -> None:
    """ParamError naming the first explicit flag (`flags`: key → value, None = not given)
    that `scene` does not use; the message says what it applies to."""
    given = {key for key, value in flags.items() if value is not None}
    for key, refused, why in refusals(given, scene):
        if refused:
            flag = "no-shading" if key == "shading" and not flags[key] else key
            raise ParamError(flag.replace("_", "-"), why)
