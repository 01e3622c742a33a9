"""Calibration of a model parameter against observed periodicity boundaries.

The liquid bridge volume V_b is not known from experiment.  Given observed boundary points
of the periodicity regions (a CSV, see :func:`read_observed_edges` and docs/calibration.md),
:func:`calibrate` fits one model parameter (``bridge_volume`` by default, or
``bridges_per_bead``) by least squares over the model-computed edges of
:func:`model_edge`, and reports the fitted value with a standard uncertainty and the
residuals.

Definitions chosen here (documented in docs/calibration.md):

* The **model edge** of an observed point (f, Gamma_obs, k, lower/upper [, class]) is found
  on a 1-D Gamma grid at f: the maximal runs of consecutive cells whose attractor periodicity
  is k (and, when the class is given, whose lid contact matches it) are located, the run whose
  lower (upper) grid boundary is closest to Gamma_obs is chosen, and its boundary is refined by
  bisection on the model.  No such run, or a chosen run that reaches the end of the Gamma
  range, gives NaN.
* **Residual** = model edge - observed Gamma, divided by the point's ``sigma`` (1 when the
  column is absent).  A NaN model edge counts as a residual of ``nan_penalty`` sigmas.
* The fit is done in log space of the parameter: a coarse scan over the bounds, a bounded
  Brent minimisation of the sum of squares around the best scan point, then a parabola over a
  five-point stencil that smooths the small-scale roughness of the sum of squares.
* The **standard uncertainty** is sqrt(s^2 / sum(J^2)) in log space (J: derivative of the
  weighted residuals, per point the median of the pairwise slopes over the stencil;
  s^2 = sum(r^2) / (N - 1), the residual variance), propagated to the parameter as
  value * sigma_log.
"""

from __future__ import annotations

import csv
import json
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError, bad_value, check_number, parse_number
from .params import Params

__all__ = [
    "CALIBRATION_PARAMETERS",
    "REQUIRED_COLUMNS",
    "OPTIONAL_COLUMNS",
    "ObservedEdges",
    "CalibrationResult",
    "read_observed_edges",
    "model_edge",
    "calibrate",
]

log = logging.getLogger(__name__)

#: Columns every observation CSV must have.
REQUIRED_COLUMNS: tuple[str, ...] = ("f_Hz", "gamma", "periodicity", "edge")
#: Optional columns: ``class`` (I / II, restricts the region to that lid class) and ``sigma``
#: (standard uncertainty of the observed Gamma, > 0; weights the residuals by 1/sigma).
OPTIONAL_COLUMNS: tuple[str, ...] = ("class", "sigma")
#: Parameters :func:`calibrate` can fit, with their units.
CALIBRATION_PARAMETERS: dict[str, str] = {"bridge_volume": "m^3", "bridges_per_bead": "1"}

_EDGES = ("lower", "upper")
_CLASSES = ("I", "II")


# --------------------------------------------------------------------------- observations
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
    cls : ndarray of str
        ``"I"``, ``"II"`` or ``""`` (class not given: any lid contact).
    sigma : ndarray of float
        Standard uncertainty of each observed Gamma (1 where not given).
    line : ndarray of int
        Line number in the source file (1-based, the header is line 1; 0 for arrays).
    source : str
        File the points were read from (``""`` for arrays).
    has_sigma : bool
        Whether a ``sigma`` column was given.
    """

    f: np.ndarray
    gamma: np.ndarray
    periodicity: np.ndarray
    edge: np.ndarray
    cls: np.ndarray
    sigma: np.ndarray
    line: np.ndarray
    source: str = ""
    has_sigma: bool = False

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
        """
        f = np.atleast_1d(np.asarray(f, dtype=float))
        n = f.size
        if n == 0:
            raise InputError("observed edges are not allowed to be empty: give at least one point")

        def arr(x: Any, dtype: Any, name: str) -> np.ndarray:
            a = np.atleast_1d(np.asarray(x, dtype=dtype))
            if a.size == 1 and n > 1:
                a = np.repeat(a, n)
            if a.size != n:
                raise bad_value(name, f"{a.size} values", f"{n} values, one per point")
            return a

        gamma = arr(gamma, float, "gamma")
        per_raw = arr(periodicity, float, "periodicity")
        edges = np.array([str(e).strip().lower() for e in arr(edge, object, "edge")])
        if edge_class is None:
            classes = np.full(n, "", dtype="<U2")
        else:
            classes = np.array(
                [
                    "" if c is None else str(c).strip().upper()
                    for c in arr(edge_class, object, "class")
                ],
                dtype="<U2",
            )
        sig = np.ones(n) if sigma is None else arr(sigma, float, "sigma")
        for i in range(n):
            where = f"point {i}: "
            check_number(where, "f_Hz", f[i], low=0.0, low_open=True)
            check_number(where, "gamma", gamma[i], low=0.0, low_open=False)
            p = per_raw[i]
            if not (math.isfinite(p) and p == int(p) and p >= 1):
                raise InputError(f"{where}periodicity={p!r} is not allowed: a positive integer")
            if edges[i] not in _EDGES:
                raise InputError(f"{where}edge={edges[i]!r} is not allowed: lower or upper")
            if classes[i] not in ("",) + _CLASSES:
                raise InputError(f"{where}class={classes[i]!r} is not allowed: I or II")
            if sigma is not None:
                check_number(where, "sigma", sig[i], low=0.0, low_open=True)
        return cls(
            f=f,
            gamma=gamma,
            periodicity=per_raw.astype(np.int64),
            edge=edges,
            cls=classes,
            sigma=sig,
            line=np.zeros(n, dtype=np.int64),
            source="",
            has_sigma=sigma is not None,
        )

    def to_records(self) -> list[dict[str, Any]]:
        """One JSON-ready dictionary per point."""
        out = []
        for i in range(len(self)):
            rec: dict[str, Any] = {
                "f_Hz": float(self.f[i]),
                "gamma": float(self.gamma[i]),
                "periodicity": int(self.periodicity[i]),
                "edge": str(self.edge[i]),
                "class": str(self.cls[i]) or None,
                "sigma": float(self.sigma[i]) if self.has_sigma else None,
            }
            if self.line[i]:
                rec["line"] = int(self.line[i])
            out.append(rec)
        return out


def read_observed_edges(path: str | Path) -> ObservedEdges:
    """Read observed region boundaries from a CSV file.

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
    has_class = "class" in seen
    has_sigma = "sigma" in seen
    n = len(data)
    f = np.empty(n)
    gamma = np.empty(n)
    per = np.empty(n, dtype=np.int64)
    edge = np.empty(n, dtype="<U5")
    classes = np.full(n, "", dtype="<U2")
    sigma = np.ones(n)
    lines = np.empty(n, dtype=np.int64)
    for i, (lineno, vals) in enumerate(data):
        where = f"{name} line {lineno}: "
        if len(vals) != len(header):
            raise InputError(f"{where}{len(vals)} fields, the header has {len(header)}")

        f[i] = parse_number(where, "f_Hz", vals[seen["f_Hz"]], low=0.0, low_open=True)
        gamma[i] = parse_number(where, "gamma", vals[seen["gamma"]], low=0.0, low_open=False)
        raw = vals[seen["periodicity"]]
        try:
            p = float(raw)
            ok = math.isfinite(p) and p == int(p) and p >= 1
        except ValueError:
            ok = False
        if not ok:
            raise InputError(f"{where}periodicity={raw!r} is not allowed: a positive integer")
        per[i] = int(p)
        e = vals[seen["edge"]].lower()
        if e not in _EDGES:
            raise InputError(f"{where}edge={vals[seen['edge']]!r} is not allowed: lower or upper")
        edge[i] = e
        if has_class:
            c = vals[seen["class"]].upper()
            if c not in ("",) + _CLASSES:
                raise InputError(
                    f"{where}class={vals[seen['class']]!r} is not allowed: I, II or empty"
                )
            classes[i] = c
        if has_sigma:
            sigma[i] = parse_number(where, "sigma", vals[seen["sigma"]], low=0.0, low_open=True)
        lines[i] = lineno
    log.info("%s: %d observed edge(s)", name, n)
    return ObservedEdges(
        f=f,
        gamma=gamma,
        periodicity=per,
        edge=edge,
        cls=classes,
        sigma=sigma,
        line=lines,
        source=name,
        has_sigma=has_sigma,
    )


# --------------------------------------------------------------------------- model edges
def _gamma_grid(gamma_range: Sequence[float], step: float) -> np.ndarray:
    try:
        lo, hi = (float(x) for x in gamma_range)
    except (TypeError, ValueError):
        raise bad_value("gamma_range", gamma_range, "two numbers (low, high)") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi):
        raise bad_value("gamma_range", gamma_range, "finite numbers with 0 <= low < high")
    if not (math.isfinite(step) and step > 0):
        raise bad_value("step", step, "a number > 0")
    n = int(math.floor((hi - lo) / step + 1e-9)) + 1
    if n < 3:
        raise bad_value("step", step, f"a step giving at least 3 Gamma values in {lo:g}..{hi:g}")
    if n > 200_001:
        raise bad_value("step", step, "a step giving at most 200001 Gamma values")
    return lo + step * np.arange(n)


def model_edge(
    params: Params,
    f: Any,
    periodicity: Any,
    edge: Any,
    near_gamma: Any,
    *,
    edge_class: Any = None,
    gamma_range: tuple[float, float] = (0.0, 40.0),
    step: float = 0.05,
    tol: float = 1e-4,
) -> np.ndarray:
    """Model Gamma at which the region of attractor periodicity k begins or ends.

    For each point, the attractor periodicity is computed on the Gamma grid
    ``gamma_range[0], gamma_range[0] + step, ... <= gamma_range[1]`` at its frequency (one
    :func:`~wetgranular.sweep.blocks.compute_points` call over all distinct frequencies);
    among the maximal runs of consecutive cells with periodicity k (and lid contact matching
    ``edge_class`` when given), the run whose lower (``edge="lower"``) or upper
    (``edge="upper"``) grid boundary is closest to ``near_gamma`` is chosen, and that
    boundary is refined by bisection on the model to ``tol`` (all points at once).

    Parameters
    ----------
    params : Params
        Parameter set.
    f : array_like
        Frequencies (Hz), > 0.
    periodicity : array_like of int
        Attractor periodicities k (cycles), >= 1.
    edge : array_like of str
        ``"lower"`` or ``"upper"``.
    near_gamma : array_like
        Gamma near which the edge is sought (e.g. the observed one).
    edge_class : array_like of str, optional
        ``"I"`` (no lid contact), ``"II"`` (lid contact), or ``""``/None for any class.
    gamma_range : (float, float)
        Gamma interval scanned (dimensionless), 0 <= low < high.
    step : float
        Grid step in Gamma of the scan (> 0).
    tol : float
        Width of the final bisection bracket in Gamma (> 0); the edge is within tol/2 of a
        change of the model's classification.

    Returns
    -------
    ndarray of float
        Model edge of each point (broadcast shape of the inputs, flattened to 1-D); NaN where
        no run of periodicity k exists at that frequency, or where the chosen run reaches the
        end of the Gamma range (the edge lies outside it).

    Raises
    ------
    InputError
        For a bad grid, tolerance or point.
    """
    from .sweep.blocks import compute_points

    if not (math.isfinite(tol) and tol > 0):
        raise bad_value("tol", tol, "a number > 0")
    grid = _gamma_grid(gamma_range, step)
    obs = ObservedEdges.from_arrays(f, near_gamma, periodicity, edge, edge_class=edge_class)
    fv, near, k = obs.f, obs.gamma, obs.periodicity
    upper = obs.edge == "upper"
    want_lid = obs.cls == "II"
    any_cls = obs.cls == ""
    n_g = grid.size

    uf, row = np.unique(fv, return_inverse=True)
    scan = compute_points(params, np.repeat(uf, n_g), np.tile(grid, uf.size))
    per = scan["attractor_period"].reshape(uf.size, n_g)[row]
    lid = scan["lid_contact"].reshape(uf.size, n_g)[row].astype(bool)
    match = (per == k[:, None]) & (any_cls[:, None] | (lid == want_lid[:, None]))

    pad = np.zeros((fv.size, n_g + 2), dtype=bool)
    pad[:, 1:-1] = match
    starts = pad[:, 1:-1] & ~pad[:, :-2]  # cell j begins a run
    ends = pad[:, 1:-1] & ~pad[:, 2:]  # cell j ends a run
    half = 0.5 * step
    bnd = np.where(upper[:, None], grid[None, :] + half, grid[None, :] - half)
    cand = np.where(upper[:, None], ends, starts)
    dist = np.where(cand, np.abs(bnd - near[:, None]), np.inf)
    j = np.argmin(dist, axis=1)
    found = np.isfinite(dist[np.arange(fv.size), j])
    interior = np.where(upper, j < n_g - 1, j > 0)
    ok = found & interior
    result = np.full(fv.size, np.nan)
    if not ok.any():
        return result
    idx = np.nonzero(ok)[0]
    inside = grid[j[idx]]
    outside = np.where(
        upper[idx], grid[np.minimum(j[idx] + 1, n_g - 1)], grid[np.maximum(j[idx] - 1, 0)]
    )
    k_sel, lid_sel, any_sel = k[idx], want_lid[idx], any_cls[idx]

    def inside_region(fq: np.ndarray, gq: np.ndarray) -> np.ndarray:
        out = compute_points(params, fq, gq)
        return (out["attractor_period"] == k_sel) & (
            any_sel | (out["lid_contact"].astype(bool) == lid_sel)
        )

    from .regions import refine_edges

    result[idx] = refine_edges(fv[idx], inside, outside, inside_region, tol)
    return result


# --------------------------------------------------------------------------- calibration
def _json_float(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass
class CalibrationResult:
    """Outcome of :func:`calibrate`.

    Attributes
    ----------
    parameter : str
        Fitted parameter name (``bridge_volume`` or ``bridges_per_bead``).
    unit : str
        Its unit (``m^3`` or ``1``).
    value : float
        Fitted value (SI).
    uncertainty : float
        Standard uncertainty of ``value`` (SI); inf if the residuals do not depend on it.
    initial_value : float
        Value of the starting parameter set (SI).
    bounds : (float, float)
        Search interval (SI).
    params : Params
        The starting parameter set with the fitted value.
    observed : ObservedEdges
        The observations fitted.
    model_gamma : ndarray
        Model edge of each observed point at the fitted value (NaN: no such edge).
    residuals : ndarray
        ``model_gamma - observed gamma`` (Gamma, not divided by sigma; NaN where the model
        edge is NaN).
    rms : float
        Root mean square of the finite residuals (Gamma).
    n_points : int
        Number of observed points.
    n_used : int
        Points with a finite model edge at the fitted value and its two neighbours used for
        the derivative (they define the uncertainty).
    n_evaluations : int
        Model evaluations (one scan + bisection over all points each).
    at_bound : bool
        The fitted value lies at a bound of the search interval (the fit is not trustworthy;
        widen ``bounds``).
    options : dict
        Options of the fit (grid, tolerances, penalty).
    """

    parameter: str
    unit: str
    value: float
    uncertainty: float
    initial_value: float
    bounds: tuple[float, float]
    params: Params
    observed: ObservedEdges
    model_gamma: np.ndarray
    residuals: np.ndarray
    rms: float
    n_points: int
    n_used: int
    n_evaluations: int
    at_bound: bool
    options: dict[str, Any] = field(default_factory=dict)

    @property
    def relative_uncertainty(self) -> float:
        """Uncertainty over value (dimensionless)."""
        return self.uncertainty / self.value if self.value else math.inf

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (non-finite numbers become ``null``)."""
        points = self.observed.to_records()
        for rec, mg, r in zip(points, self.model_gamma, self.residuals, strict=True):
            rec["model_gamma"] = _json_float(mg)
            rec["residual"] = _json_float(r)
        return {
            "parameter": self.parameter,
            "unit": self.unit,
            "value": self.value,
            "uncertainty": _json_float(self.uncertainty),
            "relative_uncertainty": _json_float(self.relative_uncertainty),
            "initial_value": self.initial_value,
            "bounds": [self.bounds[0], self.bounds[1]],
            "rms": _json_float(self.rms),
            "n_points": self.n_points,
            "n_used": self.n_used,
            "n_evaluations": self.n_evaluations,
            "at_bound": self.at_bound,
            "derived": {"V_b": self.params.V_b, "s_c": self.params.s_c},
            "options": dict(self.options),
            "source": self.observed.source or None,
            "points": points,
        }

    def to_json(self, indent: int | None = 2) -> str:
        """:meth:`to_dict` as a JSON string."""
        return json.dumps(self.to_dict(), indent=indent)

    def summary(self) -> str:
        """Human-readable multi-line report (value, uncertainty, residuals)."""
        lines = [
            f"{self.parameter} = {self.value:.6g} +- {self.uncertainty:.3g} {self.unit} "
            f"(initial {self.initial_value:.6g}, ratio {self.value / self.initial_value:.4g})",
            f"V_b = {self.params.V_b:.6g} m^3, s_c = {self.params.s_c:.6g} m",
            f"rms residual = {self.rms:.4g} (Gamma), {self.n_used}/{self.n_points} points used, "
            f"{self.n_evaluations} model evaluations",
        ]
        if self.at_bound:
            lines.append("warning: the fitted value is at a bound of the search interval")
        lines.append(
            f"{'line':>5} {'f_Hz':>8} {'k':>3} {'edge':>5} {'class':>5} {'gamma_obs':>10} "
            f"{'gamma_model':>11} {'residual':>9}"
        )
        o = self.observed
        for i in range(len(o)):
            lines.append(
                f"{o.line[i] or i:>5} {o.f[i]:>8.4g} {o.periodicity[i]:>3} {o.edge[i]:>5} "
                f"{o.cls[i] or '-':>5} {o.gamma[i]:>10.4f} {self.model_gamma[i]:>11.4f} "
                f"{self.residuals[i]:>+9.4f}"
            )
        return "\n".join(lines)

    def write_preset(
        self, path: str | Path, *, name: str | None = None, description: str | None = None
    ) -> Path:
        """Write the fitted parameter set as a preset TOML file (atomically).

        Parameters
        ----------
        path : str or Path
            Destination ``.toml`` file (its folder must exist).
        name : str, optional
            Preset name written in the file (default: the file stem).
        description : str, optional
            Description (default: the fitted value, uncertainty and source).

        Returns
        -------
        Path
            The written file.

        Raises
        ------
        InputError
            If the folder does not exist, the path is a folder, or the file cannot be written.
        """
        from .presets import write_preset

        path = Path(path)
        if description is None:
            src = f" from {Path(self.observed.source).name}" if self.observed.source else ""
            description = (
                f"calibrated{src}: {self.parameter} = {self.value:.6g} +- "
                f"{self.uncertainty:.3g} {self.unit}, rms {self.rms:.3g}"
            )
        if path.is_dir():
            raise bad_value("write_preset", str(path), "a file path, not a folder")
        try:
            write_preset(
                path,
                self.params,
                name=(name or path.stem).replace('"', "'"),
                description=description.replace('"', "'"),
            )
        except OSError as exc:
            raise bad_value(
                "write_preset", str(path), f"a writable file ({exc.strerror})"
            ) from None
        log.info("wrote fitted preset %s", path)
        return path


def calibrate(
    params: Params,
    observed: ObservedEdges | str | Path,
    *,
    parameter: str = "bridge_volume",
    bounds: tuple[float, float] | None = None,
    tol: float = 1e-3,
    gamma_range: tuple[float, float] = (0.0, 40.0),
    step: float = 0.05,
    edge_tol: float = 1e-4,
    n_scan: int = 17,
    diff_step: float = 0.02,
    nan_penalty: float = 10.0,
    absolute_sigma: bool = False,
) -> CalibrationResult:
    """Fit one model parameter to observed region edges by least squares.

    The objective is S(x) = sum_i w_i^2, with w_i = (model_edge_i(x) - gamma_i) / sigma_i and
    w_i = ``nan_penalty`` where the model has no such edge.  It is minimised over
    x = ln(parameter) within ``bounds``: S is evaluated on ``n_scan`` points evenly spaced in
    ln(parameter) (residuals are only piecewise smooth, so this finds the right basin), then
    :func:`scipy.optimize.minimize_scalar` (bounded Brent) refines within the two neighbouring
    scan intervals of the best scan point to ``tol`` in ln(parameter).

    Parameters
    ----------
    params : Params
        Starting parameter set (all other parameters stay fixed); its ``rupture`` must be
        ``willett`` (with ``instant`` the bridge volume has no effect).
    observed : ObservedEdges or str or Path
        Observed points (see :func:`read_observed_edges`; a path is read with it).
    parameter : {'bridge_volume', 'bridges_per_bead'}
        Parameter fitted: the liquid bridge volume V_b (m^3) or the number of bridges per
        bead N_b (V_b = 2 W V_p / N_b; requires ``bridge_volume`` unset).
    bounds : (float, float), optional
        Search interval in SI units; default [x0/20, 20 x0] around the starting value x0.
    tol : float
        Relative tolerance of the fitted value (tolerance in ln(parameter)), > 0.
    gamma_range : (float, float)
        Gamma interval scanned for the model edges.
    step : float
        Gamma step of the scan (see :func:`model_edge`).
    edge_tol : float
        Bisection tolerance of the model edges in Gamma.
    n_scan : int
        Number of coarse scan points (>= 3).
    diff_step : float
        Spacing in ln(parameter) of the five-point stencil of the smoothing step and of the
        slopes for the uncertainty (0 < step < 1).
    nan_penalty : float
        Residual (in units of sigma) counted for an observed point without a model edge.
    absolute_sigma : bool
        If True, the ``sigma`` column is taken as absolute standard uncertainty and the
        parameter uncertainty is not scaled by the residual variance.

    Returns
    -------
    CalibrationResult

    Raises
    ------
    InputError
        For an unknown parameter, bad bounds or options, or a model without bridge force.

    Notes
    -----
    Smoothing step: S is evaluated on the stencil t_B + j ``diff_step`` (j = -2..2) around
    Brent's result t_B; the vertex of a parabola fitted to it becomes the fit if it lies in the
    stencil, no point gains or loses its edge there and S(vertex) <= S(t_B) + s^2 (some edges
    flicker by a few 0.01 in Gamma as the parameter changes, which makes S rough on small
    scales).

    Uncertainty: with J_i = d w_i / d ln(parameter) the median of the pairwise slopes over the
    stencil (Theil-Sen, robust to a jump or flicker of an edge), over the N points whose model
    edge is finite at the fit and on the whole stencil, var(ln x) = s^2 / sum(J_i^2) with
    s^2 = sum(w_i^2) / (N - 1) (or s^2 = 1 with ``absolute_sigma``), and the reported standard
    uncertainty is x * sqrt(var(ln x)).  It is inf when the residuals do not depend on the
    parameter or N < 2.
    """
    from scipy.optimize import minimize_scalar

    if parameter not in CALIBRATION_PARAMETERS:
        raise bad_value("parameter", parameter, "one of " + ", ".join(CALIBRATION_PARAMETERS))
    if isinstance(observed, (str, Path)):
        observed = read_observed_edges(observed)
    if not isinstance(observed, ObservedEdges) or len(observed) == 0:
        raise bad_value("observed", type(observed).__name__, "a non-empty ObservedEdges")
    if params.rupture != "willett" or params.n == 0:
        raise InputError(
            f"parameter={parameter!r} cannot be calibrated with rupture={params.rupture!r} "
            f"and n={params.n:.3g}: the bridge volume has no effect (use rupture=willett with "
            "a liquid)"
        )
    if parameter == "bridges_per_bead" and params.bridge_volume is not None:
        raise InputError(
            "parameter='bridges_per_bead' is not allowed: the parameter set fixes "
            "bridge_volume, so N_b has no effect (fit bridge_volume instead)"
        )
    for name, val, ok in (
        ("tol", tol, math.isfinite(tol) and 0 < tol < 1),
        ("edge_tol", edge_tol, math.isfinite(edge_tol) and edge_tol > 0),
        ("diff_step", diff_step, math.isfinite(diff_step) and 0 < diff_step < 1),
        ("nan_penalty", nan_penalty, math.isfinite(nan_penalty) and nan_penalty > 0),
    ):
        if not ok:
            raise bad_value(
                name,
                val,
                "a positive finite number" + (" < 1" if name in ("tol", "diff_step") else ""),
            )
    if isinstance(n_scan, bool) or not isinstance(n_scan, (int, np.integer)) or n_scan < 3:
        raise bad_value("n_scan", n_scan, "an integer >= 3")
    _gamma_grid(gamma_range, step)  # validate once

    x0 = params.V_b if parameter == "bridge_volume" else float(params.bridges_per_bead)
    if bounds is None:
        bounds = (x0 / 20.0, 20.0 * x0)
    try:
        lo, hi = (float(b) for b in bounds)
    except (TypeError, ValueError):
        raise bad_value("bounds", bounds, "two numbers (low, high)") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise bad_value("bounds", bounds, "finite numbers with 0 < low < high")
    ln_lo, ln_hi = math.log(lo), math.log(hi)

    o = observed
    cache: dict[float, np.ndarray] = {}

    def edges_at(t: float) -> np.ndarray:
        """Model edges at ln(parameter) = t (NaN for every point if the set is invalid)."""
        t = float(t)
        if t not in cache:
            try:
                p = params.replace(**{parameter: math.exp(t)})
            except InputError as exc:
                log.debug("calibrate: %s=%g invalid (%s)", parameter, math.exp(t), exc)
                cache[t] = np.full(len(o), np.nan)
            else:
                cache[t] = model_edge(
                    p,
                    o.f,
                    o.periodicity,
                    o.edge,
                    o.gamma,
                    edge_class=o.cls,
                    gamma_range=gamma_range,
                    step=step,
                    tol=edge_tol,
                )
            log.debug(
                "calibrate: %s=%.6g -> %d NaN edges",
                parameter,
                math.exp(t),
                int(np.isnan(cache[t]).sum()),
            )
        return cache[t]

    def weighted(t: float) -> np.ndarray:
        w = (edges_at(t) - o.gamma) / o.sigma
        return np.where(np.isnan(w), nan_penalty, w)

    def sse(t: float) -> float:
        return float(np.sum(weighted(t) ** 2))

    scan_t = np.linspace(ln_lo, ln_hi, int(n_scan))
    scan_s = np.array([sse(t) for t in scan_t])
    i = int(np.argmin(scan_s))
    a, b = scan_t[max(i - 1, 0)], scan_t[min(i + 1, scan_t.size - 1)]
    opt = minimize_scalar(
        sse, bounds=(a, b), method="bounded", options={"xatol": tol, "maxiter": 200}
    )
    t_best = float(opt.x) if float(opt.fun) <= scan_s[i] else float(scan_t[i])

    # smoothing step: S on t_best + j * diff_step (j = -2..2); the vertex of a parabola fitted
    # to these five values replaces t_best when it lies inside them, no point loses or gains
    # its edge on the stencil and S(vertex) <= S(t_best) + s^2 (the edges are only piecewise
    # smooth, so S is rough on small scales and Brent may stop in a tiny dip).
    ts = np.unique(np.clip(t_best + diff_step * np.arange(-2, 3), ln_lo, ln_hi))
    stencil = np.array([edges_at(t) for t in ts])
    t_fit = t_best
    same_nan = bool(np.all(np.isnan(stencil) == np.isnan(stencil[0])))
    if ts.size >= 3 and same_nan:
        c2, c1, _ = np.polyfit(ts - t_best, [sse(t) for t in ts], 2)
        if c2 > 0 and abs(c1 / (2 * c2)) <= 2 * diff_step:
            t_v = float(np.clip(t_best - c1 / (2 * c2), ln_lo, ln_hi))
            s_best = sse(t_best)
            # keep the vertex unless it is worse than t_best by more than the residual
            # variance (one standard deviation of ln x corresponds to dS = s^2)
            if sse(t_v) <= s_best + s_best / max(len(o) - 1, 1):
                t_fit = t_v
    value = math.exp(t_fit)
    at_bound = (t_fit - ln_lo) < 2 * tol or (ln_hi - t_fit) < 2 * tol

    # uncertainty: per point, the median of the pairwise slopes d(edge)/d(ln x) over the
    # stencil (Theil-Sen: a jump of an edge within the stencil, a run appearing or vanishing
    # or a flickering boundary, does not pass for sensitivity); points with a NaN edge at the
    # fit or anywhere on the stencil are left out.
    e0 = edges_at(t_fit)
    use = np.isfinite(e0) & np.all(np.isfinite(stencil), axis=0)
    n_used = int(use.sum())
    if ts.size >= 2 and n_used:
        pa, pb = np.triu_indices(ts.size, k=1)
        pair = (stencil[pb] - stencil[pa]) / (ts[pb] - ts[pa])[:, None]
        slope = np.median(pair[:, use], axis=0)
    else:  # no usable point, or degenerate bounds
        slope = np.zeros(n_used)
    jac = slope / o.sigma[use]
    r_used = (e0[use] - o.gamma[use]) / o.sigma[use]
    jtj = float(np.sum(jac**2))
    if n_used == 0 or jtj == 0.0:
        sigma_t = math.inf
    else:
        if absolute_sigma:
            s2 = 1.0
        else:
            s2 = float(np.sum(r_used**2)) / (n_used - 1) if n_used > 1 else math.inf
        sigma_t = math.sqrt(s2 / jtj)
    uncertainty = value * sigma_t if math.isfinite(sigma_t) else math.inf
    if n_used < len(o):
        log.warning(
            "calibrate: %d of %d observed point(s) have no model edge at the fit",
            len(o) - n_used,
            len(o),
        )
    if at_bound:
        log.warning(
            "calibrate: %s=%.6g is at a bound of [%g, %g]; widen bounds", parameter, value, lo, hi
        )

    residuals = e0 - o.gamma
    fin = np.isfinite(residuals)
    rms = float(np.sqrt(np.mean(residuals[fin] ** 2))) if fin.any() else math.nan
    fitted = params.replace(**{parameter: value})
    log.info(
        "calibrate: %s = %.6g +- %.3g %s (rms %.4g, %d evaluations)",
        parameter,
        value,
        uncertainty,
        CALIBRATION_PARAMETERS[parameter],
        rms,
        len(cache),
    )
    options = {
        "tol": tol,
        "gamma_range": [float(gamma_range[0]), float(gamma_range[1])],
        "step": step,
        "edge_tol": edge_tol,
        "n_scan": int(n_scan),
        "diff_step": diff_step,
        "nan_penalty": nan_penalty,
        "absolute_sigma": bool(absolute_sigma),
        "fit_space": "log",
    }
    return CalibrationResult(
        parameter=parameter,
        unit=CALIBRATION_PARAMETERS[parameter],
        value=value,
        uncertainty=uncertainty,
        initial_value=x0,
        bounds=(lo, hi),
        params=fitted,
        observed=o,
        model_gamma=e0,
        residuals=residuals,
        rms=rms,
        n_points=len(o),
        n_used=n_used,
        n_evaluations=len(cache),
        at_bound=bool(at_bound),
        options=options,
    )
