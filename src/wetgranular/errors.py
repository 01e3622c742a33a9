"""Exceptions raised for bad user input.

Every validation failure in the package raises :class:`InputError` (a ``ValueError``) with a
one-line message that names the parameter, the value and what is allowed.  The CLI turns it
into that single line on stderr and exit code 2.
"""

from __future__ import annotations

import math

__all__ = ["InputError", "bad_value", "check_number", "parse_number"]


class InputError(ValueError):
    """A user-supplied value is not allowed; the message is one self-contained line."""


def bad_value(name: str, value: object, allowed: str) -> InputError:
    """Build the standard one-line error for a bad parameter value.

    Parameters
    ----------
    name : str
        Parameter name as the user wrote it (Python keyword / CLI option without dashes).
    value : object
        The offending value.
    allowed : str
        Human-readable description of the allowed values.

    Returns
    -------
    InputError
        The exception to raise.
    """
    return InputError(f"{name}={value!r} is not allowed: {allowed}")


def check_number(
    where: str, name: str, x: float, *, low: float, low_open: bool, shown: object = None
) -> float:
    """Return ``x`` if it is finite and above ``low``, else raise the one-line error.

    Parameters
    ----------
    where : str
        Prefix locating the value (e.g. ``"obs.csv line 3: "``), may be empty.
    name : str
        Parameter or column name.
    x : float
        The value.
    low : float
        Lower bound.
    low_open : bool
        Whether ``low`` itself is excluded.
    shown : object, optional
        What to quote as the value (default ``x``), e.g. the raw text of a CSV field.
    """
    if not math.isfinite(x) or x < low or (low_open and x == low):
        rel = ">" if low_open else ">="
        quoted = x if shown is None else shown
        raise InputError(f"{where}{name}={quoted!r} is not allowed: a finite number {rel} {low:g}")
    return x


def parse_number(where: str, name: str, text: str, *, low: float, low_open: bool) -> float:
    """Parse a text field (a CSV cell) as a finite number above ``low``."""
    try:
        x = float(text)
    except ValueError:
        raise InputError(f"{where}{name}={text!r} is not allowed: a number") from None
    return check_number(where, name, x, low=low, low_open=low_open, shown=text)
