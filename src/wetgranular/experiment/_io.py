"""Output helpers of the experiment side: the package's one atomic writer, one-line messages."""

from __future__ import annotations

import os
from pathlib import Path

from .._io import atomic_path, umask
from ..errors import InputError

__all__ = ["atomic_path", "one_line", "umask", "check_outputs"]

_umask = umask


def one_line(exc: BaseException, limit: int = 200) -> str:
    """First non-empty line of an exception's message, shortened to ``limit`` characters."""
    text = str(exc).strip() or type(exc).__name__
    line = next((x.strip() for x in text.splitlines() if x.strip()), text)
    return line if len(line) <= limit else line[: limit - 3] + "..."


def check_outputs(*outs: tuple[str, str | os.PathLike | None, tuple[str, ...]]) -> None:
    """Check output names before any work is done: suffix and an existing folder.

    Parameters
    ----------
    *outs : tuple
        ``(option name, path or None, allowed suffixes)``; None entries are skipped.

    Raises
    ------
    InputError
        A suffix outside the allowed ones, a missing folder, or a name that is a folder.
    """
    for opt, value, suffixes in outs:
        if value is None:
            continue
        p = Path(value)
        if p.suffix.lower() not in suffixes:
            raise InputError(
                f"{opt}={str(value)!r} is not allowed: a file name ending in "
                + " or ".join(suffixes)
            )
        folder = p.parent if str(p.parent) else Path(".")
        if not folder.is_dir():
            raise InputError(
                f"{opt}={str(value)!r} is not allowed: the folder {str(folder)!r} does not exist"
            )
        if p.is_dir():
            raise InputError(f"{opt}={str(value)!r} is not allowed: it is a folder")
