"""Hand-written observations of a Gamma sweep: the CSV schema and its validating loader.

Schema (one row per Gamma step of a sweep; header required, column order free, extra columns
ignored, ``#`` starts a comment line)::

    run,direction,f_Hz,gamma,states
    1,down,40,6.0,gas
    1,down,40,5.5,gas;gas_bubbles
    1,down,40,5.0,spirals;gas_bubbles

``run``
    Label of the run (any text without commas).  A *sweep* is the sequence of rows with the
    same ``run``, ``direction`` and ``f_Hz``, in file order.
``direction``
    ``down`` (Gamma decreases along the sweep) or ``up`` (Gamma increases).
``f_Hz``
    Drive frequency in Hz (> 0).
``gamma``
    Dimensionless peak acceleration Gamma = 4 pi^2 f^2 z0 / g (>= 0).
``states``
    ``;``-separated subset of :data:`STATES` present at that step (coexistence allowed, order
    free, at least one).
``preset`` (optional)
    Name of the parameter set (A-D or a TOML file) of the experiment, used by ``compare``.
"""

from __future__ import annotations

import csv
import logging
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, parse_number
from ._io import one_line

__all__ = [
    "STATES",
    "DIRECTIONS",
    "Observations",
    "Sweep",
    "load_observations",
    "write_observations",
]

log = logging.getLogger(__name__)

#: Vocabulary of observed states, from the most solid to the most gas-like.
STATES: tuple[str, ...] = ("solid", "liquid", "standing_waves", "spirals", "gas_bubbles", "gas")
#: Sweep directions.
DIRECTIONS: tuple[str, ...] = ("down", "up")
REQUIRED = ("run", "direction", "f_Hz", "gamma", "states")


@dataclass(frozen=True)
class Sweep:
    """One Gamma sweep at fixed frequency.

    Attributes
    ----------
    run : str
        Run label.
    direction : str
        ``"down"`` or ``"up"``.
    f : float
        Drive frequency (Hz).
    gamma : numpy.ndarray
        Gamma of the steps in sweep order (dimensionless).
    states : tuple of frozenset of str
        States present at each step.
    lines : tuple of int
        Line number of each step in the CSV file (1-based, header is line 1).
    preset : str or None
        Parameter set of the experiment, if given.
    """

    run: str
    direction: str
    f: float
    gamma: np.ndarray
    states: tuple[frozenset[str], ...]
    lines: tuple[int, ...] = ()
    preset: str | None = None

    @property
    def step(self) -> float:
        """Typical Gamma step of the sweep: median absolute difference (dimensionless)."""
        if len(self.gamma) < 2:
            return math.nan
        return float(np.median(np.abs(np.diff(self.gamma))))

    def present(self, state: str) -> np.ndarray:
        """Boolean array: is ``state`` present at each step."""
        return np.array([state in s for s in self.states], dtype=bool)


@dataclass(frozen=True)
class Observations:
    """All sweeps of an observation table.

    Attributes
    ----------
    sweeps : list of Sweep
        In order of first appearance in the file.
    source : str
        File name (or ``"<memory>"``).
    """

    sweeps: list[Sweep] = field(default_factory=list)
    source: str = "<memory>"

    @property
    def frequencies(self) -> np.ndarray:
        """Sorted distinct frequencies (Hz)."""
        return np.unique([s.f for s in self.sweeps])

    @property
    def presets(self) -> list[str | None]:
        """Distinct parameter-set names in order of appearance (``[None]`` if no column)."""
        out: list[str | None] = []
        for s in self.sweeps:
            if s.preset not in out:
                out.append(s.preset)
        return out

    def select(self, *, preset: str | None = None) -> Observations:
        """Sweeps of one parameter set."""
        return Observations([s for s in self.sweeps if s.preset == preset], self.source)


def parse_states(where: str, text: str) -> frozenset[str]:
    """Parse a ``;``-separated state list, rejecting unknown or repeated states."""
    items = [t.strip().lower() for t in text.split(";")]
    items = [t for t in items if t]
    if not items:
        raise InputError(
            f"{where}: states={text!r} is not allowed: at least one of " + ", ".join(STATES)
        )
    for t in items:
        if t not in STATES:
            raise InputError(f"{where}: unknown state {t!r}; allowed: " + ", ".join(STATES))
    if len(set(items)) != len(items):
        raise InputError(f"{where}: states={text!r} is not allowed: a state is repeated")
    return frozenset(items)


def load_observations(path: str | os.PathLike) -> Observations:
    """Load and validate an observation table (CSV, schema in the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        CSV file.

    Returns
    -------
    Observations
        The sweeps of the file.

    Raises
    ------
    InputError
        Unreadable file, missing columns, bad numbers, unknown directions or states, a sweep
        whose Gamma is not strictly monotonic in its direction, or a duplicate row; the
        message names the file line.
    """
    from .._io import check_input

    path = Path(path)
    check_input(path, "observations")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError(f"observations={str(path)!r} is not allowed: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"observations={str(path)!r} cannot be read: {one_line(exc)}") from None
    return parse_observations(text, source=str(path))


def parse_observations(text: str, *, source: str = "<memory>") -> Observations:
    """Parse an observation table from CSV text (see :func:`load_observations`)."""
    numbered = [
        (i + 1, line)
        for i, line in enumerate(text.splitlines())
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not numbered:
        raise InputError(f"{source}: the file is empty; expected the header " + ",".join(REQUIRED))
    reader = csv.reader([line for _, line in numbered])
    rows = list(reader)
    header = [h.strip() for h in rows[0]]
    hline = numbered[0][0]
    missing = [c for c in REQUIRED if c not in header]
    if missing:
        raise InputError(
            f"{source} line {hline}: missing column(s) "
            + ", ".join(missing)
            + "; required: "
            + ",".join(REQUIRED)
        )
    col = {name: header.index(name) for name in header}
    has_preset = "preset" in col

    groups: dict[tuple, dict] = {}
    seen: dict[tuple, int] = {}
    for (lineno, _), row in zip(numbered[1:], rows[1:], strict=True):
        where = f"{source} line {lineno}"
        if len(row) < len(header):
            raise InputError(
                f"{where}: {len(row)} fields, expected {len(header)} (" + ",".join(header) + ")"
            )
        run = row[col["run"]].strip()
        if not run:
            raise InputError(f"{where}: run='' is not allowed: a non-empty label")
        direction = row[col["direction"]].strip().lower()
        if direction not in DIRECTIONS:
            raise InputError(
                f"{where}: direction={row[col['direction']]!r} is not allowed: down or up"
            )
        f = parse_number(where + ": ", "f_Hz", row[col["f_Hz"]].strip(), low=0.0, low_open=True)
        gamma = parse_number(
            where + ": ", "gamma", row[col["gamma"]].strip(), low=0.0, low_open=False
        )
        states = parse_states(where, row[col["states"]])
        preset = (row[col["preset"]].strip() or None) if has_preset else None
        key = (preset, run, direction, f)
        dkey = key + (gamma,)
        if dkey in seen:
            raise InputError(
                f"{where}: duplicate row (run={run}, direction={direction}, "
                f"f_Hz={f:g}, gamma={gamma:g}) already on line {seen[dkey]}"
            )
        seen[dkey] = lineno
        g = groups.setdefault(key, {"gamma": [], "states": [], "lines": []})
        if g["gamma"]:
            last = g["gamma"][-1]
            ok = gamma < last if direction == "down" else gamma > last
            if not ok:
                word = "decrease" if direction == "down" else "increase"
                raise InputError(
                    f"{where}: gamma={gamma:g} does not {word} along the {direction} sweep "
                    f"(run={run}, f_Hz={f:g}; previous step gamma={last:g} on line "
                    f"{g['lines'][-1]})"
                )
        g["gamma"].append(gamma)
        g["states"].append(states)
        g["lines"].append(lineno)
    if not groups:
        raise InputError(f"{source}: no observation rows after the header")
    sweeps = [
        Sweep(
            run=k[1],
            direction=k[2],
            f=k[3],
            gamma=np.array(v["gamma"], dtype=float),
            states=tuple(v["states"]),
            lines=tuple(v["lines"]),
            preset=k[0],
        )
        for k, v in groups.items()
    ]
    log.info("loaded %d sweeps from %s", len(sweeps), source)
    return Observations(sweeps, source)


def write_observations(obs: Observations, path: str | os.PathLike) -> None:
    """Write observations as CSV in the documented schema (atomically).

    Parameters
    ----------
    obs : Observations
        The sweeps to write.
    path : str or os.PathLike
        Output CSV file.
    """
    from ._io import atomic_path

    has_preset = any(s.preset is not None for s in obs.sweeps)
    cols = list(REQUIRED) + (["preset"] if has_preset else [])
    with atomic_path(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for s in obs.sweeps:
            for g, st in zip(s.gamma, s.states, strict=True):
                ordered = [x for x in STATES if x in st]
                row = [s.run, s.direction, f"{s.f:g}", f"{g:.6g}", ";".join(ordered)]
                if has_preset:
                    row.append(s.preset or "")
                w.writerow(row)
