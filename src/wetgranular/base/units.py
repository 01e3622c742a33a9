"""Unit handling at the package boundary (pint).

Everything inside the package is SI floats; this module turns user input (plain numbers,
strings such as ``"113 g"`` or pint Quantities) into SI floats once, at the boundary.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

from .errors import InputError, bad_value, grid_count

__all__ = ["ureg", "to_si", "FAST_UNITS"]

#: Conversion factors to the SI unit of the target, for the units that presets and everyday
#: CLI input use, so that building a preset does not load pint (about 0.35 s).  Each factor
#: is pint's own (``tests/test_units.py`` checks every entry and that the fast path gives the
#: same float as pint); anything else goes through pint.
FAST_UNITS: dict[tuple[str, str], float] = {
    ("kg", "kg"): 1.0,
    ("g", "kg"): 0.001,
    ("mg", "kg"): 1e-06,
    ("m", "m"): 1.0,
    ("cm", "m"): 0.01,
    ("mm", "m"): 0.001,
    ("um", "m"): 1e-06,
    ("g/cm^3", "kg/m^3"): 999.9999999999999,
    ("kg/m^3", "kg/m^3"): 1.0,
    ("N/m", "N/m"): 1.0,
    ("mN/m", "N/m"): 0.001,
    ("rad", "rad"): 1.0,
    ("deg", "rad"): 0.017453292519943295,
    ("Hz", "Hz"): 1.0,
    ("m/s^2", "m/s^2"): 1.0,
    ("m^3", "m^3"): 1.0,
}
_FAST_RE = None


def _fast(text: str, target: str) -> float | None:
    """``float * factor`` for ``"<number> <unit>"`` with a unit of :data:`FAST_UNITS`."""
    global _FAST_RE
    if _FAST_RE is None:
        import re

        _FAST_RE = re.compile(r"^([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z/^0-9]+)$")
    m = _FAST_RE.match(text)
    if m is None:
        return None
    factor = FAST_UNITS.get((m.group(2), target))
    if factor is None:
        return None
    return float(m.group(1)) * factor


@lru_cache(maxsize=1)
def _registry():
    import pint

    reg = pint.UnitRegistry()
    return reg


def ureg():
    """Return the package-wide pint ``UnitRegistry`` (created lazily)."""
    return _registry()


def to_si(name: str, value: Any, unit: str) -> float:
    """Convert a user value to a float in the SI unit ``unit``.

    Parameters
    ----------
    name : str
        Parameter name used in error messages.
    value : float, int, str or pint.Quantity
        Plain numbers are taken as already in ``unit``. Strings are parsed by pint
        (``"113 g"``, ``"10.6mm"``, ``"60Hz"``, ``"0 deg"``); a bare number string is SI.
    unit : str
        Target unit understood by pint, e.g. ``"kg"``, ``"m"``, ``"N/m"``, ``"rad"``, ``""``
        for dimensionless.

    Returns
    -------
    float
        The magnitude in ``unit``.

    Raises
    ------
    InputError
        When the value cannot be parsed, has the wrong dimension, or is NaN/inf.
    """
    target = unit or "dimensionless"
    if isinstance(value, bool):
        raise bad_value(name, value, f"a number in {target}")
    if isinstance(value, (int, float)):
        out = float(value)
    else:
        try:
            if isinstance(value, str):
                text = value.strip()
                try:
                    out = float(text)
                except ValueError:
                    fast = _fast(text, target)
                    if fast is not None:
                        out = fast
                    else:
                        q = ureg().Quantity(text)
                        out = _convert(q, target)
            elif hasattr(value, "to") and hasattr(value, "magnitude"):
                out = _convert(value, target)
            else:
                out = float(value)
        except Exception as exc:  # pint raises many types; normalise them
            from .errors import InputError

            if isinstance(exc, InputError):
                raise
            raise bad_value(name, value, f"a quantity convertible to {target}") from None
    if not math.isfinite(out):
        raise bad_value(name, value, "a finite number (not NaN or inf)")
    return out


def _convert(q, target: str) -> float:
    if not hasattr(q, "to"):
        return float(q)
    return float(q.to(target).magnitude)


def parse_float(name: str, text: str | float, unit: str = "") -> float:
    """Parse a CLI number that may carry a unit (``60``, ``60Hz``, ``10.6mm``) into SI."""
    return to_si(name, text, unit)


def parse_range(name: str, text: str, unit: str = "") -> Any:
    """Parse ``start:stop:step`` (stop inclusive) or a single value into a float array.

    Raises
    ------
    InputError
        For empty or inverted ranges, zero or negative steps, unparsable numbers.
    """
    import numpy as np

    parts = [p.strip() for p in str(text).split(":")]
    if len(parts) == 1:
        return np.array([parse_float(name, parts[0], unit)])
    if len(parts) != 3:
        raise InputError(f"{name}={text!r} is not allowed: use start:stop:step or one value")
    start, stop, step = (parse_float(name, p, unit) for p in parts)
    count = grid_count(name, start, stop, step, shown=text)
    return start + step * np.arange(count)


def range_size(name: str, text: str, unit: str = "") -> int:
    """Number of values :func:`parse_range` would return, without allocating them."""
    parts = [p.strip() for p in str(text).split(":")]
    if len(parts) != 3:
        parse_range(name, text, unit)  # one value, or the error message
        return 1
    start, stop, step = (parse_float(name, p, unit) for p in parts)
    return grid_count(name, start, stop, step, shown=text, max_values=math.inf)
