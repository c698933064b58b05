"""The preview window's slider row: a slider and, beside it, typed entry applied on Enter
(docs/spec.md §8), the one form of every numeric control that typed values may take past
the slider's span. Imports imgui; used by viewer.preview.controls and the panels it draws
(blenderpanel, solidcontrols); it must not import viewer.preview.app.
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
