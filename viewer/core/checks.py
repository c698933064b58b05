"""Validation of user-facing values: each check returns the value as its type, or raises
ParamError naming the command-line flag and the valid range. Imports nothing of the project.
"""

from __future__ import annotations

import math

class ParamError(ValueError):
    """A parameter outside its valid range; `flag` names the command-line flag."""

    def __init__(self, flag: str, message: str):
        super().__init__(f"--{flag}: {message}")
        self.flag = flag
        self.detail = message


def finite(flag: str, value, valid: str = "") -> float:
    """`value` as a finite float, or ParamError naming `flag` and the `valid` range."""
    expected = f"a finite number{' ' + valid if valid else ''}"
    if isinstance(value, bool):
        raise ParamError(flag, f"expected {expected}, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParamError(flag, f"expected {expected}, got {value!r}") from None
    if not math.isfinite(number):
        raise ParamError(flag, f"must be {expected}, got {value!r}")
    return number


def in_range(flag: str, value, low: float, high: float, *, open_low=False) -> float:
    bracket = "(" if open_low else "["
    valid = f"> {low:g}" if math.isinf(high) else f"in {bracket}{low:g}, {high:g}]"
    x = finite(flag, value, valid)
    too_low = x <= low if open_low else x < low
    if too_low or x > high:
        raise ParamError(flag, f"must be {valid}, got {value!r}")
    return x


def integer(flag: str, value, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ParamError(flag, f"expected an integer {low} … {high}, got {value!r}")
    try:
        number = int(value) if not isinstance(value, float) else value
    except ValueError:
        raise ParamError(flag, f"expected an integer {low} … {high}, got {value!r}") from None
    if isinstance(number, float) and not number.is_integer() or not low <= number <= high:
        raise ParamError(flag, f"expected an integer {low} … {high}, got {value!r}")
    return int(number)


def choice(flag: str, value, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise ParamError(flag, f"must be one of {', '.join(choices)}, got {value!r}")
    return value


def ordered(name: str, low: float, high: float, valid: str):
    """ParamError naming --NAME-min unless low ≤ high."""
    if low > high:
        raise ParamError(f"{name}-min", f"must be ≤ --{name}-max ({high:g}) and {valid}, "
                                        f"got {low:g}")

