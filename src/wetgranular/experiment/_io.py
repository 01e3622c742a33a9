"""Atomic output files: write to a temporary name in the same folder, then rename."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from ..errors import InputError

__all__ = ["atomic_path", "one_line", "check_outputs"]


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(final: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``final``; rename it to ``final`` on success.

    The temporary name keeps the suffix of ``final`` so that writers which infer the format
    from the name (matplotlib, xarray) behave the same.  On any exception the temporary file
    is removed and nothing appears under ``final``.

    Parameters
    ----------
    final : str or os.PathLike
        The output file name.

    Yields
    ------
    pathlib.Path
        The temporary file to write.
    """
    final = Path(final)
    folder = final.parent if str(final.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(
            f"out={str(final)!r} is not allowed: the folder {str(folder)!r} does not exist"
        )
    fd, tmp = tempfile.mkstemp(prefix=f".{final.name}.", suffix=final.suffix or ".tmp", dir=folder)
    os.close(fd)
    tmp_path = Path(tmp)
    os.chmod(tmp_path, 0o666 & ~_umask())  # mkstemp makes 0600; outputs follow the umask
    try:
        yield tmp_path
        os.replace(tmp_path, final)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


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
