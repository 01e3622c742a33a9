"""Output helpers of the experiment side: the package's one atomic writer, one-line messages."""

from __future__ import annotations

import os

from ..base.io import atomic_path, umask

__all__ = ["atomic_path", "one_line", "umask", "check_outputs"]

umask = umask


def one_line(exc: BaseException, limit: int = 200) -> str:
    """First non-empty line of an exception's message, shortened to ``limit`` characters."""
    text = str(exc).strip() or type(exc).__name__
    line = next((x.strip() for x in text.splitlines() if x.strip()), text)
    return line if len(line) <= limit else line[: limit - 3] + "..."


def check_outputs(
    *outs: tuple[str, str | os.PathLike | None, tuple[str, ...]], inputs=None
) -> None:
    """Check output names before any work is done (the shared checks of ``wetgranular.base.io``).

    Parameters
    ----------
    *outs : tuple
        ``(option name, path or None, allowed suffixes)``; None entries are skipped.
    inputs : dict, optional
        Input paths that no output may coincide with.

    Raises
    ------
    InputError
        A bad suffix, a missing or unwritable folder, a name that is too long, a folder or a
        special file, or an output that coincides with another output or an input.
    """
    from ..base.io import check_outputs as shared

    shared([o for o in outs if o[1] is not None], inputs=inputs)
