"""Exceptions raised for bad user input.

Every validation failure in the package raises :class:`InputError` (a ``ValueError``) with a
one-line message that names the parameter, the value and what is allowed.  The CLI turns it
into that single line on stderr and exit code 2.
"""

from __future__ import annotations

__all__ = ["InputError", "bad_value"]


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
