"""Memory estimates checked before allocating (docs/io.md, "Memory caps").

Every command that allocates arrays whose size follows from its inputs (grids, frame stacks,
traces, fields) estimates their bytes first and calls :func:`check_memory`:

* the **hard cap** is 80 % of the memory available now (``MemAvailable`` of
  ``/proc/meminfo``, or the cgroup limit minus usage if lower); it is never lifted;
* a **soft cap** (for example the diagram's 25 million cells) may be set by a command and
  lifted with ``force=True`` / ``--force``, but never past the hard cap.

The message names the parameter, the estimate and the cap, e.g.
``f='20:120:1e-9' is not allowed: the diagram needs about 1.4 TiB, more than the 9.8 GiB of
memory available``.
"""

from __future__ import annotations

import os

from .errors import InputError

__all__ = ["available_memory", "check_memory", "format_bytes", "HARD_FRACTION"]

#: Fraction of the available memory a command may plan to use.
HARD_FRACTION = 0.8


def format_bytes(n: float) -> str:
    """``1536`` -> ``'1.5 KiB'``."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(n) < 1024 or unit == "PiB":
            return f"{n:.3g} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1024
    return f"{n:.3g} EiB"  # pragma: no cover


def _cgroup_free() -> float | None:
    try:
        limit = open("/sys/fs/cgroup/memory.max").read().strip()
        if limit == "max":
            return None
        used = int(open("/sys/fs/cgroup/memory.current").read().strip())
        return float(int(limit) - used)
    except (OSError, ValueError):
        return None


def available_memory() -> float:
    """Bytes of memory available to this process now (Linux; a sysconf estimate elsewhere)."""
    avail = None
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    avail = float(line.split()[1]) * 1024
                    break
    except OSError:  # pragma: no cover - not Linux
        pass
    if avail is None:  # pragma: no cover
        try:
            avail = float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            avail = float(8 << 30)
    cg = _cgroup_free()
    return min(avail, cg) if cg is not None else avail


def check_memory(
    name: str,
    nbytes: float,
    *,
    value: object = None,
    what: str = "the arrays",
    soft: float | None = None,
    force: bool = False,
) -> float:
    """Refuse an allocation of ``nbytes`` that exceeds the machine (or the soft cap).

    Parameters
    ----------
    name : str
        Parameter (or parameters) that set the size, named in the message.
    nbytes : float
        Estimated bytes.
    value : object, optional
        The value quoted in the message (default: none, ``name is not allowed: ...``).
    what : str
        What needs the memory (``"the diagram"``).
    soft : float, optional
        Soft cap in bytes, lifted by ``force``.
    force : bool
        Lift the soft cap (never the hard cap).

    Returns
    -------
    float
        ``nbytes``.

    Raises
    ------
    InputError
        If the estimate exceeds a cap.
    """
    head = f"{name}={value!r}" if value is not None else name
    hard = HARD_FRACTION * available_memory()
    if nbytes > hard:
        raise InputError(
            f"{head} is not allowed: {what} needs about {format_bytes(nbytes)}, more than the "
            f"{format_bytes(hard)} of memory available"
        )
    if soft is not None and nbytes > soft and not force:
        raise InputError(
            f"{head} is not allowed: {what} needs about {format_bytes(nbytes)}, above the cap "
            f"of {format_bytes(soft)} (use --force / force=True to lift it)"
        )
    return nbytes
