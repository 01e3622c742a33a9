"""Exceptions raised for bad user input.

Every validation failure in the package raises :class:`InputError` (a ``ValueError``) with a
one-line message that names the parameter, the value and what is allowed.  The CLI turns it
into that single line on stderr and exit code 2.
"""

from __future__ import annotations

import math

__all__ = [
    "InputError",
    "bad_value",
    "check_number",
    "parse_number",
    "range_text",
    "to_number",
    "to_int",
    "check_choice",
    "check_values",
    "grid_count",
    "interruption",
]


class InputError(ValueError):
    """A user-supplied value is not allowed; the message is one self-contained line."""


def interruption(exc: BaseException | None) -> KeyboardInterrupt | None:
    """The ``KeyboardInterrupt`` behind ``exc``, or None if ``exc`` is no interruption.

    Ctrl-C inside a compiled parallel kernel does not arrive as a ``KeyboardInterrupt``: the
    kernel returns with the interrupt pending and Python raises ``SystemError("... returned a
    result with an exception set")`` whose ``__cause__`` (or ``__context__``) is the
    ``KeyboardInterrupt``.  Other libraries wrap it likewise, and a clean-up that fails while
    the interrupt unwinds raises with the interrupt as its context: the chain is followed.

    Parameters
    ----------
    exc : BaseException or None
        The exception caught.

    Returns
    -------
    KeyboardInterrupt or None

    Examples
    --------
    >>> try:
    ...     try:
    ...         raise KeyboardInterrupt
    ...     except KeyboardInterrupt as ki:
    ...         raise SystemError("f returned a result with an exception set") from ki
    ... except SystemError as err:
    ...     print(type(interruption(err)).__name__)
    KeyboardInterrupt
    >>> interruption(ValueError("x")) is None
    True
    """
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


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
    where: str,
    name: str,
    x: float,
    *,
    low: float,
    low_open: bool,
    shown: object = None,
    high: float | None = None,
    high_open: bool = False,
) -> float:
    """Return ``x`` if it is finite and inside the range, else raise the one-line error.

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
    high, high_open : float, bool, optional
        Upper bound and whether it is excluded.
    """
    if not math.isfinite(x) or not _in_range(x, low, low_open, high, high_open):
        quoted = x if shown is None else shown
        allowed = range_text(low=low, low_open=low_open, high=high, high_open=high_open)
        raise InputError(f"{where}{name}={quoted!r} is not allowed: {allowed}")
    return x


def parse_number(where: str, name: str, text: str, *, low: float, low_open: bool) -> float:
    """Parse a text field (a CSV cell) as a finite number above ``low``."""
    try:
        x = float(text)
    except ValueError:
        raise InputError(f"{where}{name}={text!r} is not allowed: a number") from None
    return check_number(where, name, x, low=low, low_open=low_open, shown=text)


# ------------------------------------------------------------------------------ validation layer
def range_text(
    *,
    low: float | None = None,
    low_open: bool = False,
    high: float | None = None,
    high_open: bool = False,
    integer: bool = False,
    unit: str = "",
) -> str:
    """Describe an allowed range in words; the same text goes into help and error messages.

    >>> range_text(low=0, low_open=True, high=1)
    'a finite number > 0 and <= 1'
    >>> range_text(low=1, integer=True)
    'an integer >= 1'
    """
    parts = []
    if low is not None:
        parts.append(("> " if low_open else ">= ") + f"{low:g}")
    if high is not None:
        parts.append(("< " if high_open else "<= ") + f"{high:g}")
    what = "an integer" if integer else "a finite number"
    text = what + (" " + " and ".join(parts) if parts else "")
    return text + (f" ({unit})" if unit else "")


def _in_range(x: float, low, low_open, high, high_open) -> bool:
    if low is not None and (x < low or (low_open and x == low)):
        return False
    return not (high is not None and (x > high or (high_open and x == high)))


def to_number(
    name: str,
    value: object,
    *,
    low: float | None = None,
    low_open: bool = False,
    high: float | None = None,
    high_open: bool = False,
    unit: str = "",
    where: str = "",
) -> float:
    """Convert ``value`` (number or text) to a finite float inside the range, or raise.

    Parameters
    ----------
    name : str
        Parameter name quoted in the message.
    value : object
        Number or text (``"1.5"``); text with a unit goes through :mod:`wetgranular.base.units`
        first (see :func:`wetgranular.base.units.to_si`).
    low, high : float, optional
        Bounds; ``low_open``/``high_open`` exclude them.
    unit : str
        Unit named in the message.
    where : str
        Prefix locating the value (``"obs.csv line 3: "``).

    Raises
    ------
    InputError
        ``name=value is not allowed: a finite number ...`` for text that is not a number,
        NaN, infinity or a value outside the range.
    """
    allowed = range_text(low=low, low_open=low_open, high=high, high_open=high_open, unit=unit)
    if isinstance(value, bool):
        raise InputError(f"{where}{name}={value!r} is not allowed: {allowed}")
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{where}{name}={value!r} is not allowed: {allowed}") from None
    if not math.isfinite(x) or not _in_range(x, low, low_open, high, high_open):
        raise InputError(f"{where}{name}={value!r} is not allowed: {allowed}")
    return x


def to_int(
    name: str,
    value: object,
    *,
    low: int | None = None,
    high: int | None = None,
    where: str = "",
) -> int:
    """Convert ``value`` to an integer inside ``[low, high]``, or raise the one-line error.

    ``3``, ``3.0`` and ``"3"`` are accepted; ``3.5``, ``"nan"``, ``True`` are refused.
    """
    allowed = range_text(low=low, high=high, integer=True)
    try:
        if isinstance(value, bool):
            raise TypeError
        if isinstance(value, str):
            text = value.strip()
            x = int(text) if text.lstrip("+-").isdigit() else float(text)
        else:
            x = value  # type: ignore[assignment]
        xf = float(x)  # type: ignore[arg-type]
        if not math.isfinite(xf) or xf != int(xf):
            raise TypeError
        i = int(x)  # type: ignore[call-overload]
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{where}{name}={value!r} is not allowed: {allowed}") from None
    if (low is not None and i < low) or (high is not None and i > high):
        raise InputError(f"{where}{name}={value!r} is not allowed: {allowed}")
    return i


def check_choice(name: str, value: object, choices: tuple[str, ...] | list[str]) -> str:
    """Return ``value`` lower-cased if it is one of ``choices``, else raise."""
    if not isinstance(value, str) or value.strip().lower() not in choices:
        raise InputError(f"{name}={value!r} is not allowed: one of " + ", ".join(choices))
    return value.strip().lower()


#: Largest number of values in one grid axis (800 MB as float64); commands that combine axes
#: check the memory of the product as well (:func:`wetgranular.base.limits.check_memory`).
MAX_GRID_VALUES = 100_000_000


def grid_count(
    name: str,
    start: float,
    stop: float,
    step: float,
    *,
    shown: object = None,
    max_values: float = MAX_GRID_VALUES,
) -> int:
    """Number of values of the inclusive grid ``start:stop:step``, checked before allocating.

    Raises
    ------
    InputError
        For a step <= 0 or not finite, stop < start, or more than ``max_values``
        (default :data:`MAX_GRID_VALUES`).
    """
    quoted = shown if shown is not None else f"{start:g}:{stop:g}:{step:g}"
    for x in (start, stop, step):
        if not math.isfinite(x):
            raise InputError(f"{name}={quoted!r} is not allowed: finite start, stop and step")
    if step <= 0:
        raise InputError(f"{name}={quoted!r} is not allowed: the step must be > 0")
    if stop < start:
        raise InputError(f"{name}={quoted!r} is not allowed: stop must be >= start")
    count = math.floor((stop - start) / step + 1e-9) + 1
    if count > max_values:
        raise InputError(
            f"{name}={quoted!r} is not allowed: {count:.3g} values, more than "
            f"{max_values:.3g} per axis (use a larger step)"
        )
    return int(count)


def check_values(
    name: str,
    values,
    *,
    low: float | None = None,
    low_open: bool = False,
    high: float | None = None,
    high_open: bool = False,
    unique: bool = False,
    increasing: bool = False,
    min_size: int = 1,
    shown: object = None,
):
    """Check a 1-D list of numbers (a grid or a list of steps); return a float array.

    Refuses non-numbers, NaN/inf, values outside the range, fewer than ``min_size`` values,
    duplicates (``unique``) and values that do not strictly increase (``increasing``).
    """
    import numpy as np

    quoted = values if shown is None else shown
    try:
        arr = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise InputError(f"{name}={quoted!r} is not allowed: a list of numbers") from None
    if arr.ndim != 1 or arr.size < min_size:
        raise InputError(
            f"{name}={quoted!r} is not allowed: a 1-D list of at least {min_size} value(s)"
        )
    allowed = range_text(low=low, low_open=low_open, high=high, high_open=high_open)
    for x in arr:
        if not math.isfinite(x) or not _in_range(float(x), low, low_open, high, high_open):
            raise InputError(f"{name}={quoted!r} is not allowed: every value {allowed[2:]}")
    if unique and np.unique(arr).size != arr.size:
        raise InputError(f"{name}={quoted!r} is not allowed: duplicate values")
    if increasing and arr.size > 1 and not np.all(np.diff(arr) > 0):
        raise InputError(f"{name}={quoted!r} is not allowed: values must strictly increase")
    return arr
