"""The preview window's widget rows (docs/spec.md §8), each drawn one way everywhere: the
slider with typed entry applied on Enter (typed values may go past the slider's span), the
labelled slider, and the combo of names. Imports imgui; used by viewer.preview.controls and
the parts it draws (design, signalcontrols, blenderpanel, solidcontrols); it must not import
viewer.preview.app (the App comes as an argument).
"""

from __future__ import annotations

from imgui_bundle import imgui


def slider_row(app, name: str, label: str, value: float, span: tuple,
               typed_name: str | None = None):
    """Draw the row for `value`: a slider over `span` = (low, high, logarithmic) with imgui id
    ``##name`` and a typed entry labelled `label`; each widget's rectangle is remembered as
    `name` and (when given) `typed_name`. Returns the new value, slid or entered, or None."""
    low, high, logarithmic = span
    flags = imgui.SliderFlags_.logarithmic if logarithmic else 0
    imgui.set_next_item_width(230)
    moved, slid = imgui.slider_float(f"##{name}", value, low, high, "%.4g", flags)
    app.remember(name)
    imgui.same_line()
    imgui.set_next_item_width(90)
    typed, entered = imgui.input_double(f"{label}##typed", value, 0.0, 0.0, "%.6g",
                                       imgui.InputTextFlags_.enter_returns_true)
    if typed_name:
        app.remember(typed_name)
    return slid if moved else entered if typed else None


def labelled_slider(app, name: str, label: str, value: float, span: tuple, width: int = 230):
    """A slider alone, `width` px, labelled `label` (imgui id ``label##name``), over `span` =
    (low, high, logarithmic), remembered as `name`. Returns the new value, or None."""
    low, high, logarithmic = span
    flags = imgui.SliderFlags_.logarithmic if logarithmic else 0
    imgui.set_next_item_width(width)
    moved, slid = imgui.slider_float(f"{label}##{name}", value, low, high, "%.4g", flags)
    app.remember(name)
    return slid if moved else None


def combo(app, label: str, current: str | None, names, width: float, name: str | None = None,
          shown: str | None = None) -> str | None:
    """A combo labelled `label`, `width` px wide, showing `shown` (default `current`), one
    entry per name, `current`'s highlighted; remembered as `name` when given. Returns the
    name picked this frame (possibly `current` again), or None."""
    imgui.set_next_item_width(width)
    picked = None
    if imgui.begin_combo(label, current if shown is None else shown):
        for entry in names:
            if imgui.selectable(entry, entry == current)[0]:
                picked = entry
        imgui.end_combo()
    if name:
        app.remember(name)
    return picked
