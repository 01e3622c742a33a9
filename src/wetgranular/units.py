"""Unit handling at the package boundary (pint).

Everything inside the package is SI floats; this module turns user input (plain numbers,
strings such as ``"113 g"`` or pint Quantities) into SI floats once, at the boundary.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

from .errors import bad_value

__all__ = ["ureg", "to_si"]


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
        reg = ureg()
        try:
            if isinstance(value, str):
                text = value.strip()
                try:
                    out = float(text)
                except ValueError:
                    q = reg.Quantity(text)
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
