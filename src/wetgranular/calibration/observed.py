"""Observed boundary points of periodicity regions, and their CSV reader.

Both ways in, :meth:`ObservedEdges.from_arrays` and :func:`read_observed_edges`, build the
raw columns and hand them to one validator, :func:`validate_columns`, so that an array and a
CSV file are refused for the same reasons with the same one-line messages (the reader's
messages also name the file and the line).
"""

from __future__ import annotations

import csv
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError, bad_value, check_number, parse_number
from ..model.params import DRIVE_RANGES

__all__ = [
    "REQUIRED_COLUMNS",
    "OPTIONAL_COLUMNS",
    "EDGES",
    "ORBIT_CLASSES",
    "ObservedEdges",
    "validate_columns",
    "read_observed_edges",
]

log = logging.getLogger(__name__)

#: Columns every observation CSV must have.
REQUIRED_COLUMNS: tuple[str, ...] = ("f_Hz", "gamma", "periodicity", "edge")
#: Optional columns: ``class`` (I / II, restricts the region to that lid class) and ``sigma``
#: (standard uncertainty of the observed Gamma, > 0; weights the residuals by 1/sigma).
OPTIONAL_COLUMNS: tuple[str, ...] = ("class", "sigma")
#: Allowed values of the ``edge`` column.
EDGES: tuple[str, ...] = ("lower", "upper")
#: Allowed values of the ``class`` column (``""``: any class).
ORBIT_CLASSES: tuple[str, ...] = ("I", "II")


@dataclass(frozen=True)
class ObservedEdges:
    """Observed boundary points of periodicity regions.

    Attributes
    ----------
    f : ndarray of float
        Drive frequency of each point (Hz).
    gamma : ndarray of float
        Observed Gamma of the boundary (dimensionless peak acceleration).
    periodicity : ndarray of int
        Attractor periodicity k of the region (vibration cycles), >= 1.
    edge : ndarray of str
        ``"lower"`` (the region begins at this Gamma) or ``"upper"`` (it ends).
    orbit_class : ndarray of str
        ``"I"``, ``"II"`` or ``""`` (class not given: any lid contact); the CSV column is
        ``class``.
    sigma : ndarray of float
        Standard uncertainty of each observed Gamma (1 where not given).
    line : ndarray of int
        Line number in the source file (1-based, the header is line 1; 0 for arrays).
    source : str
        File the points were read from (``""`` for arrays).
    has_sigma : bool
        Whether a ``sigma`` column was given.

    Examples
    --------
    >>> from wetgranular.calibration import ObservedEdges
    >>> obs = ObservedEdges.from_arrays([60.0, 60.0], [9.8, 12.0], [2, 2], ["lower", "upper"],
    ...                                 edge_class=["I", "I"], sigma=[0.05, 0.05])
    >>> len(obs), obs.periodicity.tolist(), obs.has_sigma
    (2, [2, 2], True)
    >>> obs.to_records()[0]["edge"]
    'lower'
    """

    f: np.ndarray
    gamma: np.ndarray
    periodicity: np.ndarray
    edge: np.ndarray
    orbit_class: np.ndarray
    sigma: np.ndarray
    line: np.ndarray
    source: str = ""
    has_sigma: bool = False

    def __repr__(self) -> str:
        src = f", from {self.source!r}" if self.source else ""
        return f"ObservedEdges({self.f.size} edges{src})"

    def __len__(self) -> int:
        return int(self.f.size)

    @classmethod
    def from_arrays(
        cls,
        f: Any,
        gamma: Any,
        periodicity: Any,
        edge: Any,
        *,
        edge_class: Any = None,
        sigma: Any = None,
    ) -> ObservedEdges:
        """Build and validate observations from arrays (broadcast to a common length).

        Parameters
        ----------
        f : array_like
            Frequencies (Hz), > 0.
        gamma : array_like
            Observed Gamma, >= 0.
        periodicity : array_like
            Positive integer periodicities (cycles).
        edge : array_like of str
            ``"lower"`` or ``"upper"``.
        edge_class : array_like of str, optional
            ``"I"``, ``"II"`` or ``""`` / None (any class).
        sigma : array_like, optional
            Standard uncertainty of gamma, > 0.

        Returns
        -------
        ObservedEdges

        Raises
        ------
        InputError
            For an empty set or an impossible value (naming the point's index).

        Examples
        --------
        >>> obs = ObservedEdges.from_arrays([60.0, 80.0], [9.8, 12.5], 2, ["lower", "UPPER"])
        >>> len(obs), obs.edge.tolist(), obs.periodicity.tolist()
        (2, ['lower', 'upper'], [2, 2])
        """
        f = np.atleast_1d(np.asarray(f, dtype=object)).ravel()
        n = f.size
        if n == 0:
            raise InputError("observed edges are not allowed to be empty: give at least one point")

        def column(x: Any, name: str) -> np.ndarray | None:
            if x is None:
                return None
            a = np.atleast_1d(np.asarray(x, dtype=object)).ravel()
            if a.size == 1 and n > 1:
                a = np.repeat(a, n)
            if a.size != n:
                raise bad_value(name, f"{a.size} values", f"{n} values, one per point")
            return a

        cols = validate_columns(
            [f"point {i}: " for i in range(n)],
            f=f,
            gamma=column(gamma, "gamma"),
            periodicity=column(periodicity, "periodicity"),
            edge=column(edge, "edge"),
            orbit_class=column(edge_class, "class"),
            sigma=column(sigma, "sigma"),
        )
        return cls(
            **cols, line=np.zeros(n, dtype=np.int64), source="", has_sigma=sigma is not None
        )

    def to_records(self) -> list[dict[str, Any]]:
        """One JSON-ready dictionary per point (keys: the attribute names, ``f`` as ``f_Hz``)."""
        out = []
        for i in range(len(self)):
            rec: dict[str, Any] = {
                "f_Hz": float(self.f[i]),
                "gamma": float(self.gamma[i]),
                "periodicity": int(self.periodicity[i]),
                "edge": str(self.edge[i]),
                "orbit_class": str(self.orbit_class[i]) or None,
                "class": str(self.orbit_class[i]) or None,  # old name, kept for one release
                "sigma": float(self.sigma[i]) if self.has_sigma else None,
            }
            if self.line[i]:
                rec["line"] = int(self.line[i])
            out.append(rec)
        return out


def _number(where: str, name: str, value: Any, *, low: float, low_open: bool) -> float:
    """A raw field (text from a CSV cell or a number) as a checked float."""
    if isinstance(value, str):
        return parse_number(where, name, value.strip(), low=low, low_open=low_open)
    try:
        if isinstance(value, bool):
            raise TypeError
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{where}{name}={value!r} is not allowed: a number") from None
    return check_number(where, name, x, low=low, low_open=low_open, shown=value)


def _periodicity(where: str, value: Any) -> int:
    try:
        if isinstance(value, bool):
            raise TypeError
        p = float(value.strip() if isinstance(value, str) else value)
        ok = math.isfinite(p) and p == int(p) and p >= 1
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise InputError(f"{where}periodicity={value!r} is not allowed: a positive integer")
    return int(p)


def validate_columns(
    where: Sequence[str],
    *,
    f: Sequence[Any],
    gamma: Sequence[Any],
    periodicity: Sequence[Any],
    edge: Sequence[Any],
    orbit_class: Sequence[Any] | None = None,
    sigma: Sequence[Any] | None = None,
) -> dict[str, np.ndarray]:
    """Check and convert the raw columns of observed edges (the one validator).

    Parameters
    ----------
    where : sequence of str
        Per point, the prefix that locates it in an error message (e.g.
        ``"obs.csv line 3: "`` or ``"point 0: "``).
    f, gamma, periodicity, edge : sequence
        Raw values (numbers, or text as read from a CSV file), one per point: frequency (Hz,
        > 0), observed Gamma (>= 0), periodicity (a positive integer, ``2`` or ``2.0``), edge
        (``lower`` / ``upper``, case and surrounding blanks ignored).
    orbit_class : sequence, optional
        ``I`` / ``II`` (case-insensitive) or empty / None for any class; absent: any class.
    sigma : sequence, optional
        Standard uncertainty of Gamma (> 0); absent: 1 for every point.

    Returns
    -------
    dict of ndarray
        ``f``, ``gamma``, ``periodicity`` (int64), ``edge``, ``orbit_class``, ``sigma``.

    Raises
    ------
    InputError
        One line: the point's prefix, the column, the raw value and what is allowed.

    Examples
    --------
    >>> from wetgranular.calibration.observed import validate_columns
    >>> from wetgranular.base.errors import InputError
    >>> cols = validate_columns(["point 0: "], f=["60"], gamma=["9.8"], periodicity=["2.0"],
    ...                         edge=[" Lower "])
    >>> cols["f"].tolist(), cols["periodicity"].tolist(), cols["edge"].tolist()
    ([60.0], [2], ['lower'])
    >>> try:
    ...     validate_columns(["point 0: "], f=[60], gamma=[9.8], periodicity=[0], edge=["lower"])
    ... except InputError as err:
    ...     print(err)
    point 0: periodicity=0 is not allowed: a positive integer
    """
    n = len(where)
    out_f = np.empty(n)
    out_g = np.empty(n)
    out_p = np.empty(n, dtype=np.int64)
    out_e = np.empty(n, dtype="<U5")
    out_c = np.full(n, "", dtype="<U2")
    out_s = np.ones(n)
    for i, at in enumerate(where):
        out_f[i] = _number(at, "f_Hz", f[i], low=0.0, low_open=True)
        out_g[i] = _number(at, "gamma", gamma[i], low=0.0, low_open=False)
        for name, x, key in (("f_Hz", out_f[i], "f"), ("gamma", out_g[i], "gamma")):
            r = DRIVE_RANGES[key]  # above the model's range: f = 1e300 is not fitted
            if x > r["high"]:
                shown = f[i] if key == "f" else gamma[i]
                raise InputError(
                    f"{at}{name}={shown!r} is not allowed: a number up to {r['high']:g}"
                    + (" Hz" if key == "f" else "")
                    + " (the model's range)"
                )
        out_p[i] = _periodicity(at, periodicity[i])
        e = str(edge[i]).strip().lower()
        if e not in EDGES:
            raise InputError(f"{at}edge={edge[i]!r} is not allowed: lower or upper")
        out_e[i] = e
        if orbit_class is not None:
            raw = orbit_class[i]
            c = "" if raw is None else str(raw).strip().upper()
            if c not in ("",) + ORBIT_CLASSES:
                raise InputError(f"{at}class={raw!r} is not allowed: I, II or empty")
            out_c[i] = c
        if sigma is not None:
            out_s[i] = _number(at, "sigma", sigma[i], low=0.0, low_open=True)
    return dict(
        f=out_f, gamma=out_g, periodicity=out_p, edge=out_e, orbit_class=out_c, sigma=out_s
    )


def read_observed_edges(path: str | Path) -> ObservedEdges:
    r"""Read observed region boundaries from a CSV file.

    The header must contain ``f_Hz,gamma,periodicity,edge`` (any order); optional columns are
    ``class`` (``I``/``II``, case-insensitive, may be empty for "any class") and ``sigma``
    (standard uncertainty of gamma, > 0).  Other columns are ignored (with a warning in the
    log).  Blank lines and lines starting with ``#`` are skipped.

    Parameters
    ----------
    path : str or Path
        CSV file.

    Returns
    -------
    ObservedEdges
        The points, with their line numbers in the file.

    Raises
    ------
    InputError
        One line naming the file, the line number and the column: unreadable or empty file,
        missing or duplicated columns, wrong field count, a non-numeric value, f_Hz <= 0,
        gamma < 0, periodicity not a positive integer, edge not lower/upper, class not I/II,
        sigma <= 0, no data rows.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from wetgranular.calibration import read_observed_edges
    >>> path = Path(tempfile.mkdtemp()) / "observed.csv"
    >>> rows = ["# set A", "f_Hz,gamma,periodicity,edge,class,sigma", "60,9.77,2,lower,I,0.05"]
    >>> _ = path.write_text("\n".join(rows))
    >>> obs = read_observed_edges(path)
    >>> len(obs), obs.f.tolist(), obs.gamma.tolist(), obs.line.tolist()
    (1, [60.0], [9.77], [3])
    """
    path = Path(path)
    name = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "strerror", None) or type(exc).__name__
        raise InputError(f"{name}: cannot read the file ({reason})") from None
    rows: list[tuple[int, list[str]]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        try:
            fields_ = next(csv.reader([line]))
        except csv.Error as exc:
            raise InputError(f"{name} line {lineno}: not valid CSV ({exc})") from None
        rows.append((lineno, [c.strip() for c in fields_]))
    if not rows:
        raise InputError(
            f"{name}: the file is empty; expected a header {','.join(REQUIRED_COLUMNS)}"
        )
    head_line, header = rows[0]
    seen: dict[str, int] = {}
    for j, col in enumerate(header):
        if col in seen:
            raise InputError(f"{name} line {head_line}: column {col!r} appears twice")
        seen[col] = j
    missing = [c for c in REQUIRED_COLUMNS if c not in seen]
    if missing:
        raise InputError(
            f"{name} line {head_line}: missing column(s) {', '.join(missing)} "
            f"(the header must contain {','.join(REQUIRED_COLUMNS)}; optional: "
            f"{','.join(OPTIONAL_COLUMNS)})"
        )
    extra = [c for c in header if c not in REQUIRED_COLUMNS + OPTIONAL_COLUMNS]
    if extra:
        log.warning("%s: ignoring unknown column(s) %s", name, ", ".join(extra))
    data = rows[1:]
    if not data:
        raise InputError(f"{name}: no data rows after the header (line {head_line})")
    for lineno, vals in data:
        if len(vals) != len(header):
            raise InputError(
                f"{name} line {lineno}: {len(vals)} fields, the header has {len(header)}"
            )

    def col(key: str) -> list[str] | None:
        return [vals[seen[key]] for _, vals in data] if key in seen else None

    cols = validate_columns(
        [f"{name} line {lineno}: " for lineno, _ in data],
        f=col("f_Hz"),
        gamma=col("gamma"),
        periodicity=col("periodicity"),
        edge=col("edge"),
        orbit_class=col("class"),
        sigma=col("sigma"),
    )
    log.info("%s: %d observed edge(s)", name, len(data))
    return ObservedEdges(
        **cols,
        line=np.array([lineno for lineno, _ in data], dtype=np.int64),
        source=name,
        has_sigma="sigma" in seen,
    )
