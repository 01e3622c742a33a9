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
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..base.errors import InputError, parse_number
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
    planted: dict = field(default_factory=dict, compare=False)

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

    @property
    def states(self) -> list[str]:
        """States recorded at least once: the known ones in vocabulary order, then user states."""
        seen = set().union(*[st for s in self.sweeps for st in s.states]) if self.sweeps else set()
        return [x for x in STATES if x in seen] + sorted(seen - set(STATES))

    def to_dataframe(self):
        """The table as a :class:`pandas.DataFrame`, one row per Gamma step.

        Columns ``run``, ``direction``, ``f_Hz``, ``gamma``, ``states`` (``;``-joined),
        ``preset`` and one boolean column per recorded state.
        """
        import pandas as pd

        rows = []
        names = self.states
        for s in self.sweeps:
            for g, st in zip(s.gamma, s.states, strict=True):
                row = {
                    "run": s.run,
                    "direction": s.direction,
                    "f_Hz": s.f,
                    "gamma": float(g),
                    "states": ";".join(x for x in names if x in st),
                    "preset": s.preset,
                }
                row.update({x: x in st for x in names})
                rows.append(row)
        return pd.DataFrame(rows)

    def onset_edges(self):
        """Onset edges of the pattern states as calibration points (class II edges).

        Standing waves lock at period 2 and spirals at period 3 (:doc:`/guide/experiment`,
        :doc:`/guide/patterns`), both on lid-touching (class II) orbits.  For every sweep the onset
        of a pattern is taken midway between the lowest Gamma step at which it is recorded and the
        step below it (an unbiased estimate for a boundary anywhere between the two); the onsets
        are averaged over the runs of each frequency and direction, with the mean Gamma step as
        ``sigma``.  An onset at the lowest step of a sweep (the boundary lies outside the swept
        range) is left out.

        Returns
        -------
        wetgranular.calibration.ObservedEdges
            Lower edges, periodicity 2 or 3, class II, one per (frequency, direction,
            pattern).

        Raises
        ------
        InputError
            If no sweep shows standing waves or spirals with a resolved onset.
        """
        from ..calibration import ObservedEdges

        acc: dict[tuple, list[tuple[float, float]]] = {}
        for s in self.sweeps:
            order = np.argsort(s.gamma)
            g = s.gamma[order]
            for state, k in (("standing_waves", 2), ("spirals", 3)):
                mask = np.array([state in s.states[i] for i in order])
                if not mask.any():
                    continue
                j = int(np.flatnonzero(mask)[0])
                if j == 0:
                    continue  # censored: the onset is below the swept range
                onset = 0.5 * (g[j] + g[j - 1])
                acc.setdefault((s.f, s.direction, k), []).append((onset, g[j] - g[j - 1]))
        if not acc:
            raise InputError(
                f"{self.source}: no sweep records the onset of standing_waves or spirals "
                "inside its Gamma range: nothing to calibrate against"
            )
        keys = sorted(acc)
        return ObservedEdges.from_arrays(
            f=[k[0] for k in keys],
            gamma=[float(np.mean([v for v, _ in acc[k]])) for k in keys],
            periodicity=[k[2] for k in keys],
            edge="lower",
            edge_class="II",
            sigma=[float(np.mean([d for _, d in acc[k]])) for k in keys],
        )

    def __repr__(self) -> str:
        n = sum(len(s.gamma) for s in self.sweeps)
        f = ", ".join(f"{x:g}" for x in self.frequencies)
        return (
            f"Observations({self.source!r}: {len(self.sweeps)} sweeps, {n} steps, "
            f"f = {f} Hz, states = {self.states})"
        )


#: Other spellings of the known states (after lower-casing and joining words with "_").
STATE_ALIASES: dict[str, str] = {
    "solid_like": "solid",
    "solidlike": "solid",
    "static": "solid",
    "liquid_like": "liquid",
    "liquidlike": "liquid",
    "fluid": "liquid",
    "standing_wave": "standing_waves",
    "standingwaves": "standing_waves",
    "standing": "standing_waves",
    "period_doubling": "standing_waves",
    "kinks": "standing_waves",
    "spiral": "spirals",
    "spiral_waves": "spirals",
    "rotating_spirals": "spirals",
    "period_tripling": "spirals",
    "gas_bubble": "gas_bubbles",
    "bubbles": "gas_bubbles",
    "bubble": "gas_bubbles",
    "gaslike": "gas",
    "gas_like": "gas",
    "gaseous": "gas",
}
#: Other spellings of the directions.
DIRECTION_ALIASES: dict[str, str] = {
    "down": "down",
    "dn": "down",
    "decreasing": "down",
    "decrease": "down",
    "descending": "down",
    "dec": "down",
    "-": "down",
    "\u2193": "down",
    "up": "up",
    "increasing": "up",
    "increase": "up",
    "ascending": "up",
    "inc": "up",
    "+": "up",
    "\u2191": "up",
}
#: Other names of the columns (compared after lower-casing, units in brackets removed and
#: spaces, hyphens and dots turned into "_").
COLUMN_ALIASES: dict[str, tuple[str, ...]] = {
    "run": ("run", "run_id", "runs", "sweep", "sweep_id", "series", "run_no", "run_nr", "id"),
    "direction": ("direction", "dir", "sweep_direction", "ramp", "sense"),
    "f_Hz": ("f_hz", "f", "freq", "frequency", "drive_frequency", "f_drive"),
    "gamma": (
        "gamma",
        "\u03b3",
        "\u0393",
        "gamma_peak",
        "acceleration",
        "a_g",
        "peak_acceleration",
    ),
    "states": ("states", "state", "phases", "phase", "observed", "observation", "patterns"),
    "preset": ("preset", "parameter_set", "set"),
}
_STATE_SPLIT = re.compile(r"[;,|+&/]")


def normalise_state(text: str) -> str:
    """A state name as written ("Standing-Waves", "standing waves") in the vocabulary form.

    Lower case, words joined by ``_``; known aliases (``spiral``, ``bubbles``, ...) map to
    :data:`STATES`; anything else is returned normalised (a user state).

    Examples
    --------
    >>> [normalise_state(x) for x in ("Standing-Waves", " gas  bubbles ", "Spiral")]
    ['standing_waves', 'gas_bubbles', 'spirals']
    """
    key = re.sub(r"[\s\-_.]+", "_", text.strip().lower()).strip("_")
    return STATE_ALIASES.get(key, key)


def _normalise_column(name: str) -> tuple[str, str]:
    """(normalised name, unit in brackets or "") of a header cell."""
    text = name.strip().lower()
    unit = ""
    m = re.search(r"[\[(]\s*([^\])]*)\s*[\])]", text)
    if m:
        unit = m.group(1).strip()
        text = (text[: m.start()] + text[m.end() :]).strip()
    text = re.sub(r"[\s\-.]+", "_", text)
    text = re.sub(r"[^0-9a-z_\u0370-\u03ff]", "", text).strip("_")
    if text.endswith("_hz") and text != "f_hz":
        text, unit = text[:-3], unit or "hz"
    return text, unit


def parse_states(where: str, text: str, unknown: set | None = None) -> frozenset[str]:
    """Parse a state list (``;``, ``,``, ``+``, ``|``, ``&`` or ``/`` separated).

    Names are matched case-insensitively with spaces, hyphens or underscores
    (:func:`normalise_state`); names outside :data:`STATES` are kept as user states and added
    to ``unknown`` (the caller warns once).
    """
    items = [normalise_state(t) for t in _STATE_SPLIT.split(text)]
    items = [t for t in items if t]
    if not items:
        raise InputError(
            f"{where}: states={text!r} is not allowed: at least one of " + ", ".join(STATES)
        )
    for t in items:
        if t not in STATES and unknown is not None:
            unknown.add(t)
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
    from ..base.io import check_input

    path = Path(path)
    check_input(path, "observations")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError(f"observations={str(path)!r} is not allowed: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"observations={str(path)!r} cannot be read: {one_line(exc)}") from None
    return parse_observations(text, source=str(path))


def _sniff(header: str) -> str:
    """The delimiter of a header line: the one of , ; tab that yields most known columns."""
    best, score = ",", -1
    for d in (",", ";", "\t"):
        names = {_normalise_column(c)[0] for c in next(csv.reader([header], delimiter=d))}
        hits = sum(bool(names & set(al)) for al in COLUMN_ALIASES.values())
        n = len(names)
        if (hits, n) > (score, 0) and (hits > score or n > 1):
            best, score = d, hits
    return best


_DELIM_NAMES = {",": "comma", ";": "semicolon", "\t": "tab"}


def _number(where: str, name: str, text: str, decimal_comma: bool, **kw) -> float:
    t = text.strip()
    if decimal_comma and "," in t and "." not in t:
        t = t.replace(",", ".")
    return parse_number(where + ": ", name, t, **kw)


def parse_observations(text: str, *, source: str = "<memory>") -> Observations:
    """Parse a states table from CSV text (see :func:`load_observations`).

    The delimiter (comma, semicolon or tab) is found from the header; column names may be
    any of :data:`COLUMN_ALIASES` (``Gamma``, ``f``, ``f [Hz]``, ``Frequency (kHz)``, ...);
    with a semicolon or tab delimiter numbers may use a decimal comma.

    Raises
    ------
    InputError
        An empty table, a missing column, or a row with a bad run, direction, f, Gamma
        or state (the message names the row).
    """
    numbered = [
        (i + 1, line)
        for i, line in enumerate(text.splitlines())
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not numbered:
        raise InputError(f"{source}: the file is empty; expected the header " + ",".join(REQUIRED))
    delim = _sniff(numbered[0][1])
    reader = csv.reader([line for _, line in numbered], delimiter=delim)
    rows = list(reader)
    header = [h.strip() for h in rows[0]]
    hline = numbered[0][0]
    col: dict[str, int] = {}
    f_scale = 1.0
    for i, h in enumerate(header):
        name, unit = _normalise_column(h)
        for canon, aliases in COLUMN_ALIASES.items():
            if (name in aliases or name == canon.lower()) and canon not in col:
                col[canon] = i
                if canon == "f_Hz":
                    if unit in ("", "hz", "1/s"):
                        f_scale = 1.0
                    elif unit == "khz":
                        f_scale = 1e3
                    else:
                        raise InputError(
                            f"{source} line {hline}: column {h!r}: unit {unit!r} is not "
                            "allowed: Hz or kHz"
                        )
                break
    missing = [c for c in REQUIRED if c not in col]
    if missing:
        raise InputError(
            f"{source} line {hline}: missing column(s) "
            + ", ".join(missing)
            + "; required: "
            + ",".join(REQUIRED)
            + f" (the header was read with the {_DELIM_NAMES[delim]} delimiter as "
            + repr(header)
            + ")"
        )
    has_preset = "preset" in col
    decimal_comma = delim != ","
    unknown: set[str] = set()

    groups: dict[tuple, dict] = {}
    seen: dict[tuple, int] = {}
    need = max(col.values()) + 1
    for (lineno, _), row in zip(numbered[1:], rows[1:], strict=True):
        where = f"{source} line {lineno}"
        if len(row) < need:
            raise InputError(
                f"{where}: {len(row)} fields, expected {len(header)} ("
                + delim.join(header)
                + f"; {_DELIM_NAMES[delim]}-delimited)"
            )
        if len(row) > len(header) and delim == ",":
            # "24,5" in a comma-delimited table: a Gamma of 24 and a state "5", or 24.5?
            raise InputError(
                f"{where}: {len(row)} fields, expected {len(header)}: a decimal comma or an "
                "unquoted list in a comma-delimited table is ambiguous; use the ';' delimiter "
                "(decimal commas are then read), a decimal point, or quote the field"
            )
        if len(row) > len(header) and col["states"] == len(header) - 1:
            # a state list written with the delimiter itself ("gas; gas bubbles" in a
            # semicolon-delimited file): the extra fields belong to the last column
            row = row[: len(header) - 1] + [";".join(row[len(header) - 1 :])]
        run = row[col["run"]].strip()
        if not run:
            raise InputError(f"{where}: run='' is not allowed: a non-empty label")
        raw_dir = row[col["direction"]]
        direction = DIRECTION_ALIASES.get(raw_dir.strip().lower())
        if direction is None:
            raise InputError(f"{where}: direction={raw_dir!r} is not allowed: down or up")
        f = f_scale * _number(
            where, "f_Hz", row[col["f_Hz"]], decimal_comma, low=0.0, low_open=True
        )
        gamma = _number(where, "gamma", row[col["gamma"]], decimal_comma, low=0.0, low_open=False)
        states = parse_states(where, row[col["states"]], unknown)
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
    if unknown:
        log.warning(
            "%s: states outside the vocabulary kept as user states: %s (known: %s)",
            source,
            ", ".join(sorted(unknown)),
            ", ".join(STATES),
        )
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
                ordered = [x for x in STATES if x in st] + sorted(st - set(STATES))
                row = [s.run, s.direction, f"{s.f:g}", f"{g:.6g}", ";".join(ordered)]
                if has_preset:
                    row.append(s.preset or "")
                w.writerow(row)


def is_states_table(path: str | os.PathLike) -> bool:
    """True if the CSV file's header has a states column (any alias, any delimiter)."""
    try:
        with open(path, encoding="utf-8-sig") as fh:
            for line in fh:
                if line.strip() and not line.lstrip().startswith("#"):
                    delim = _sniff(line)
                    names = {
                        _normalise_column(c)[0] for c in next(csv.reader([line], delimiter=delim))
                    }
                    return bool(names & set(COLUMN_ALIASES["states"]))
    except (OSError, UnicodeDecodeError):
        return False
    return False


def read_calibration_table(path: str | os.PathLike):
    """Observed edges for :func:`wetgranular.calibration.calibrate` from either table.

    A states table (``run,direction,f_Hz,gamma,states``) gives its pattern onsets
    (:meth:`Observations.onset_edges`); any other CSV is read as an edge table
    (:func:`wetgranular.calibration.read_observed_edges`).
    """
    from ..calibration import read_observed_edges

    if is_states_table(path):
        return load_observations(path).onset_edges()
    return read_observed_edges(path)
