"""Output helpers of the experiment side: the package's one atomic writer, one-line messages."""

from __future__ import annotations

from .._io import atomic_path, umask

__all__ = ["atomic_path", "one_line", "umask"]


def one_line(exc: BaseException, limit: int = 200) -> str:
    """First non-empty line of an exception's message, shortened to ``limit`` characters."""
    text = str(exc).strip() or type(exc).__name__
    line = next((x.strip() for x in text.splitlines() if x.strip()), text)
    return line if len(line) <= limit else line[: limit - 3] + "..."
