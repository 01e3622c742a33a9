"""Memory estimates checked before allocating (:doc:`/guide/io`, "Memory caps").

Every command that allocates arrays whose size follows from its inputs (grids, frame stacks,
traces, fields) estimates their bytes first and calls :func:`check_memory`:

* the **hard cap** is 80 % of the memory available now (``MemAvailable`` of
  ``/proc/meminfo``, or the cgroup limit minus usage if lower); it is never lifted;
* a **soft cap** (for example the diagram's 25 million cells) may be set by a command and
  lifted with ``force=True`` / ``--force``, but never past the hard cap.

The message names the parameter, the estimate and the cap, e.g.
``f='20:120:1e-9' is not allowed: the diagram needs about 1.4 TiB, more than the 9.8 GiB of
memory available``.

Time is estimated the same way (:func:`check_time`, :func:`check_budget`): a run expected to
take longer than :data:`MAX_SECONDS` (one hour) on the cores available is refused unless
``--force`` is given, one longer than :data:`HARD_SECONDS` (a week) always.
"""

from __future__ import annotations

import os

from .errors import InputError

__all__ = [
    "available_memory",
    "check_memory",
    "check_time",
    "check_budget",
    "orbit_seconds",
    "cores",
    "format_bytes",
    "format_seconds",
    "HARD_FRACTION",
    "MAX_SECONDS",
]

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


# ------------------------------------------------------------------------------ time
#: Core-seconds one orbit classification takes (a diagram cell, one start of ``--basins``,
#: one value of a continuation or an orbit diagram): measured 4-7e-6 s on the default diagram
#: grid and ``--basins 64`` there, at the default cycle cap of 400 cycles; chaotic orbits run
#: to the cap, so the estimate scales with it.
ORBIT_SECONDS = 2.0e-5

#: Core-seconds of one macro step of one lattice column (``wetgranular lattice``): measured
#: 1.2-4e-6 s (Gamma 5 and 20, 64 x 64 columns).
COLUMN_STEP_SECONDS = 2.0e-6

#: Longest run (estimated wall time) a command starts without ``--force``: one hour.
MAX_SECONDS = 3600.0

#: Longest run (estimated wall time) a command starts even with ``--force``: one week.
HARD_SECONDS = 7 * 86400.0


def cores(workers: int | None = None) -> int:
    """Cores a run may use: ``workers``, else the CPUs this process may run on."""
    if workers is not None:
        return max(1, int(workers))
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def orbit_seconds(n_orbits: float, *, cycle_cap: int = 400, workers: int | None = None) -> float:
    """Estimated wall time of ``n_orbits`` orbit classifications (see :data:`ORBIT_SECONDS`)."""
    return float(n_orbits) * ORBIT_SECONDS * max(1.0, cycle_cap / 400.0) / cores(workers)


def format_seconds(s: float) -> str:
    """``5400`` -> ``'1.5 h'``."""
    for unit, size in (("years", 365.25 * 86400), ("days", 86400), ("h", 3600), ("min", 60)):
        if s >= size:
            return f"{s / size:.3g} {unit}"
    return f"{s:.3g} s"


def check_time(
    name: str,
    seconds: float,
    *,
    value: object = None,
    what: str = "the run",
    force: bool = False,
    hint: str = "",
) -> float:
    """Refuse a run whose estimated wall time exceeds :data:`MAX_SECONDS` (unless ``force``).

    Parameters
    ----------
    name : str
        Parameter (or parameters) that set the work, named in the message.
    seconds : float
        Estimated wall time (s).
    value : object, optional
        The value quoted in the message.
    what : str
        What takes the time (``"the basins of 1e+07 starts"``).
    force : bool
        Lift the one-hour cap (never the one-week :data:`HARD_SECONDS`).
    hint : str
        What to change instead (``"use a larger --step"``), added to the message.

    Returns
    -------
    float
        ``seconds``.

    Raises
    ------
    InputError
        If the estimate exceeds a cap.
    """
    head = f"{name}={value!r}" if value is not None else name
    tail = f"; {hint}" if hint else ""
    if seconds > HARD_SECONDS:
        raise InputError(
            f"{head} is not allowed: {what} would take about {format_seconds(seconds)} "
            f"(estimated on {cores()} cores), more than the {format_seconds(HARD_SECONDS)} "
            f"allowed{tail}"
        )
    if seconds > MAX_SECONDS and not force:
        raise InputError(
            f"{head} is not allowed: {what} would take about {format_seconds(seconds)} "
            f"(estimated on {cores()} cores), more than {format_seconds(MAX_SECONDS)}{tail} "
            "(or use --force / force=True to run it)"
        )
    return seconds


def check_budget(
    name: str,
    *,
    value: object = None,
    what: str = "the run",
    nbytes: float = 0.0,
    seconds: float = 0.0,
    soft: float | None = None,
    force: bool = False,
    hint: str = "",
) -> None:
    """Check the memory (:func:`check_memory`) and then the time (:func:`check_time`) of a run.

    The one check every command calls with its estimates before its first allocation.

    Examples
    --------
    >>> from wetgranular._limits import check_budget
    >>> from wetgranular.errors import InputError
    >>> check_budget("basins", value=64, what="the basins", nbytes=1e3, seconds=10.0)
    >>> try:
    ...     check_budget("basins", value=10**9, what="the basins", seconds=1e9)
    ... except InputError as err:
    ...     print(str(err).split(":")[0])
    basins=1000000000 is not allowed
    """
    check_memory(name, nbytes, value=value, what=what, soft=soft, force=force)
    check_time(name, seconds, value=value, what=what, force=force, hint=hint)
