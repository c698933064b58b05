"""Validation of user-facing values: each check returns the value as its type, or raises
ParamError naming the command-line flag and the valid range. Imports nothing of the project.
"""

from __future__ import annotations

import json
import math

QUOTE_MAX = 80  # characters of a bad value an error line quotes
INT_DIGITS_MAX = 4000  # longer integers in JSON are read as floats (±inf): Python's limit is 4300


def quoted(value) -> str:
    """``repr(value)`` cut to at most QUOTE_MAX characters: error lines stay short whatever
    was given (a huge integer is described by its length: Python will not print it)."""
    if isinstance(value, int) and value.bit_length() > 256:
        return f"an integer of about {int(value.bit_length() * 0.30103) + 1} digits"
    text = " ".join(repr(value[:QUOTE_MAX + 1] if isinstance(value, str) else value).split())
    return text if len(text) <= QUOTE_MAX else text[:QUOTE_MAX - 1] + "…"


def parse_json(text: str):
    """``json.loads(text)``, but an integer of more than INT_DIGITS_MAX digits becomes a
    float (±inf), so that the range checks name its key, and nesting too deep for the
    parser is a ValueError (not a RecursionError)."""
    try:
        return json.loads(text, parse_int=lambda s: int(s) if len(s) <= INT_DIGITS_MAX
                          else float(s))
    except RecursionError:
        raise ValueError("nested too deeply") from None


FLAG_MAX = 40  # characters of a flag an error line names (an unknown key of a file is one)


class ParamError(ValueError):
    """A parameter outside its valid range; `flag` names the command-line flag."""

    def __init__(self, flag: str, message: str):
        shown = flag if len(flag) <= FLAG_MAX else flag[:FLAG_MAX - 1] + "…"  # a forged key
        super().__init__(f"--{shown}: {message}")
        self.flag = flag
        self.detail = message


class TaskFailed(RuntimeError):
    """A cluster's task failed on its worker: the message names the worker and the cause
    (viewer.pipeline.cluster.naming_worker)."""


def finite(flag: str, value, valid: str = "") -> float:
    """`value` as a finite float, or ParamError naming `flag` and the `valid` range."""
    expected = f"a finite number{' ' + valid if valid else ''}"
    if isinstance(value, bool):
        raise ParamError(flag, f"expected {expected}, got {quoted(value)}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParamError(flag, f"expected {expected}, got {quoted(value)}") from None
    except OverflowError:  # an integer beyond float64
        raise ParamError(flag, f"must be {expected}, got {quoted(value)}") from None
    if not math.isfinite(number):
        raise ParamError(flag, f"must be {expected}, got {quoted(value)}")
    return number


def number(value: float) -> str:
    """A bound as messages and docs write it: 0.05, 1e6, 1e-10."""
    return f"{value:g}".replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")


def in_range(flag: str, value, low: float, high: float, *, open_low=False) -> float:
    bracket = "(" if open_low else "["
    valid = f"> {number(low)}" if math.isinf(high) else \
        f"in {bracket}{number(low)}, {number(high)}]"
    x = finite(flag, value, valid)
    too_low = x <= low if open_low else x < low
    if too_low or x > high:
        raise ParamError(flag, f"must be {valid}, got {quoted(value)}")
    return x


DIGITS_MAX = 30  # digits of an integer on the command line: more is exit 2, long before
# Python's own limit (4300 digits, a ValueError naming no flag)


def digits(flag: str, text, valid: str) -> int:
    """`text`, decimal digits with spaces around them allowed, as an int; ParamError naming
    `flag` ("expected `valid`") for anything else or more than DIGITS_MAX digits."""
    stripped = str(text).strip()
    if not (stripped.isascii() and stripped.isdigit()) or len(stripped) > DIGITS_MAX:
        raise ParamError(flag, f"expected {valid}, got {quoted(text)}")
    return int(stripped)


def integer(flag: str, value, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ParamError(flag, f"expected an integer {low} … {high}, got {quoted(value)}")
    if isinstance(value, str) and len(value.strip().lstrip("+-")) > DIGITS_MAX:
        raise ParamError(flag, f"expected an integer {low} … {high}, got {quoted(value)}")
    try:
        number = int(value) if not isinstance(value, float) else value
    except ValueError:
        raise ParamError(flag, f"expected an integer {low} … {high}, got {quoted(value)}") from None
    if isinstance(number, float) and not number.is_integer() or not low <= number <= high:
        raise ParamError(flag, f"expected an integer {low} … {high}, got {quoted(value)}")
    return int(number)


def choice(flag: str, value, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise ParamError(flag, f"must be one of {', '.join(choices)}, got {quoted(value)}"
                               + suggestion(value, choices))
    return value


def suggestion(value, choices) -> str:
    """`` (did you mean X?)`` for a misspelt or shortened choice (``iso`` → isotropic,
    ``virdis`` → viridis, ``report-iso`` → report-iso-1 or report-iso-2), else ''."""
    text = str(value).strip()
    near = [c for c in choices if text and c.startswith(text)]
    if not near:
        import difflib  # only for a wrong value

        near = difflib.get_close_matches(text, choices, n=1, cutoff=0.6)
    return f" (did you mean {' or '.join(near[:3])}?)" if near and len(text) <= 80 else ""


def ordered(name: str, low: float, high: float, valid: str):
    """ParamError naming --NAME-min unless low ≤ high."""
    if low > high:
        raise ParamError(f"{name}-min", f"must be ≤ --{name}-max ({high:g}) and {valid}, "
                                        f"got {low:g}")

