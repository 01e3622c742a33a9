"""The least-squares fit of one model parameter to observed edges, in named steps.

:func:`calibrate` chains four functions, each tested on its own:

1. :func:`scan`: the sum of squares S on ``n_scan`` points evenly spaced in ln(parameter);
2. :func:`brent`: bounded Brent minimisation within the two scan intervals around the best
   scan point;
3. :func:`smooth`: the vertex of a parabola through S on a five-point stencil around Brent's
   result (S is rough on small scales because edges flicker);
4. :func:`uncertainty`: the standard uncertainty in ln(parameter) from Theil-Sen slopes of
   the edges over the stencil.

:class:`Objective` holds the cached model edges as a function of t = ln(parameter).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError, bad_value
from ..model.params import Params
from .observed import ObservedEdges, read_observed_edges
from .result import CalibrationResult

__all__ = [
    "CALIBRATION_PARAMETERS",
    "Objective",
    "scan",
    "brent",
    "smooth",
    "uncertainty",
    "calibrate",
    "gamma_grid",
    "model_edge",
]

log = logging.getLogger(__name__)

#: Parameters :func:`calibrate` can fit, with their units.
CALIBRATION_PARAMETERS: dict[str, str] = {"bridge_volume": "m^3", "bridges_per_bead": "1"}

EdgesFn = Callable[[float], np.ndarray]
SseFn = Callable[[float], float]


class Objective:
    """Model edges and weighted residuals of observed points as functions of ln(parameter).

    Parameters
    ----------
    params : Params
        Parameter set; ``parameter`` is replaced by exp(t).
    parameter : str
        Name of the fitted parameter (a key of :data:`CALIBRATION_PARAMETERS`).
    observed : ObservedEdges
        The observations.
    nan_penalty : float
        Weighted residual (sigmas) counted for a point without a model edge.
    **edge_options
        ``gamma_range``, ``step``, ``tol`` of :func:`~wetgranular.calibration.fit.model_edge`.

    Notes
    -----
    Every distinct t is evaluated once (a cache); a t at which the parameter set is invalid
    gives NaN edges for every point.

    Examples
    --------
    >>> import numpy as np
    >>> import wetgranular as wg
    >>> from wetgranular.calibration import ObservedEdges
    >>> from wetgranular.calibration.fit import Objective
    >>> p = wg.preset("A")
    >>> obs = ObservedEdges.from_arrays([60.0], [11.79], [2], ["upper"])
    >>> objective = Objective(p, "bridge_volume", obs)
    >>> t0 = np.log(p.V_b)
    >>> round(float(objective.edges(t0)[0]), 2)
    11.79
    >>> objective.sse(t0) < objective.sse(t0 + 0.5)
    True
    """

    def __init__(
        self,
        params: Params,
        parameter: str,
        observed: ObservedEdges,
        *,
        nan_penalty: float = 10.0,
        **edge_options: Any,
    ) -> None:
        self.params = params
        self.parameter = parameter
        self.observed = observed
        self.nan_penalty = nan_penalty
        self.edge_options = edge_options
        self.cache: dict[float, np.ndarray] = {}

    @property
    def n_evaluations(self) -> int:
        """Number of distinct model evaluations so far."""
        return len(self.cache)

    def edges(self, t: float) -> np.ndarray:
        """Model edge of every point at ln(parameter) = t (Gamma; NaN: no such edge)."""
        t = float(t)
        if t not in self.cache:
            o = self.observed
            try:
                p = self.params.replace(**{self.parameter: math.exp(t)})
            except InputError as exc:
                log.debug("calibrate: %s=%g invalid (%s)", self.parameter, math.exp(t), exc)
                self.cache[t] = np.full(len(o), np.nan)
            else:
                self.cache[t] = model_edge(
                    p,
                    o.f,
                    o.periodicity,
                    o.edge,
                    o.gamma,
                    edge_class=o.orbit_class,
                    **self.edge_options,
                )
            log.debug(
                "calibrate: %s=%.6g -> %d NaN edges",
                self.parameter,
                math.exp(t),
                int(np.isnan(self.cache[t]).sum()),
            )
        return self.cache[t]

    def weighted(self, t: float) -> np.ndarray:
        """Weighted residuals (model edge - observed) / sigma, ``nan_penalty`` for no edge."""
        o = self.observed
        w = (self.edges(t) - o.gamma) / o.sigma
        return np.where(np.isnan(w), self.nan_penalty, w)

    def sse(self, t: float) -> float:
        """Sum of squares of :meth:`weighted` at t (dimensionless)."""
        return float(np.sum(self.weighted(t) ** 2))


def scan(sse: SseFn, ln_lo: float, ln_hi: float, n_scan: int) -> tuple[np.ndarray, np.ndarray]:
    """Sum of squares on ``n_scan`` points evenly spaced in [ln_lo, ln_hi].

    Parameters
    ----------
    sse : callable
        S(t), t = ln(parameter).
    ln_lo, ln_hi : float
        Bounds of t.
    n_scan : int
        Number of points (>= 2).

    Returns
    -------
    t, s : ndarray
        The scan points and S there.

    Examples
    --------
    >>> t, s = scan(lambda t: (t - 1.0) ** 2, 0.0, 2.0, 5)
    >>> t.tolist(), s.tolist()
    ([0.0, 0.5, 1.0, 1.5, 2.0], [1.0, 0.25, 0.0, 0.25, 1.0])
    """
    ts = np.linspace(ln_lo, ln_hi, int(n_scan))
    return ts, np.array([sse(t) for t in ts])


def brent(sse: SseFn, scan_t: np.ndarray, scan_s: np.ndarray, tol: float) -> float:
    """Bounded Brent minimisation of S around the best scan point.

    The search interval is the two scan intervals next to the best scan point (one at an end
    of the scan); Brent's result replaces the scan point only if S is not larger there.

    Parameters
    ----------
    sse : callable
        S(t).
    scan_t, scan_s : ndarray
        Result of :func:`scan`.
    tol : float
        Absolute tolerance in t (``xatol`` of :func:`scipy.optimize.minimize_scalar`).

    Returns
    -------
    float
        The minimiser t.

    Examples
    --------
    >>> t, s = scan(lambda t: (t - 0.3) ** 2, -1.0, 1.0, 5)
    >>> round(brent(lambda t: (t - 0.3) ** 2, t, s, 1e-6), 5)
    0.3
    """
    from scipy.optimize import minimize_scalar

    i = int(np.argmin(scan_s))
    a, b = scan_t[max(i - 1, 0)], scan_t[min(i + 1, scan_t.size - 1)]
    opt = minimize_scalar(
        sse, bounds=(a, b), method="bounded", options={"xatol": tol, "maxiter": 200}
    )
    return float(opt.x) if float(opt.fun) <= scan_s[i] else float(scan_t[i])


def smooth(
    sse: SseFn,
    edges: EdgesFn,
    t_best: float,
    diff_step: float,
    ln_lo: float,
    ln_hi: float,
    n_points: int,
) -> tuple[float, np.ndarray, np.ndarray]:
    """Smoothing step: the vertex of a parabola through S on a five-point stencil.

    S is evaluated on t_best + j ``diff_step`` (j = -2..2, clipped to the bounds); the vertex
    of the least-squares parabola through these values replaces t_best when the parabola
    opens upwards, the vertex lies within the stencil (2 ``diff_step`` of t_best), no point
    gains or loses its edge on the stencil, and S(vertex) <= S(t_best) + S(t_best) / (N - 1)
    (worse by at most the residual variance, the change of S over one standard deviation).

    Parameters
    ----------
    sse : callable
        S(t).
    edges : callable
        Model edges at t (NaN: no edge).
    t_best : float
        Brent's result.
    diff_step : float
        Stencil spacing in t.
    ln_lo, ln_hi : float
        Bounds of t.
    n_points : int
        Number of observed points N.

    Returns
    -------
    t_fit : float
        The smoothed minimiser.
    ts : ndarray
        The stencil.
    stencil : ndarray
        Model edges on the stencil, shape (len(ts), n_points).

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.calibration.fit import smooth
    >>> def sse(t):
    ...     return (t - 1.0) ** 2 + 1.0
    ...
    >>> def edges(t):
    ...     return np.array([t, 2.0 * t])
    ...
    >>> t_fit, ts, stencil = smooth(sse, edges, 1.05, 0.05, 0.0, 2.0, 2)
    >>> round(t_fit, 6), ts.round(2).tolist(), stencil.shape
    (1.0, [0.95, 1.0, 1.05, 1.1, 1.15], (5, 2))
    """
    ts = np.unique(np.clip(t_best + diff_step * np.arange(-2, 3), ln_lo, ln_hi))
    stencil = np.array([edges(t) for t in ts])
    t_fit = t_best
    same_nan = bool(np.all(np.isnan(stencil) == np.isnan(stencil[0])))
    if ts.size >= 3 and same_nan:
        c2, c1, _ = np.polyfit(ts - t_best, [sse(t) for t in ts], 2)
        if c2 > 0 and abs(c1 / (2 * c2)) <= 2 * diff_step:
            t_v = float(np.clip(t_best - c1 / (2 * c2), ln_lo, ln_hi))
            s_best = sse(t_best)
            if sse(t_v) <= s_best + s_best / max(n_points - 1, 1):
                t_fit = t_v
    return t_fit, ts, stencil


def uncertainty(
    ts: np.ndarray,
    stencil: np.ndarray,
    e0: np.ndarray,
    gamma: np.ndarray,
    sigma: np.ndarray,
    *,
    absolute_sigma: bool = False,
) -> tuple[float, np.ndarray]:
    """Standard uncertainty of t = ln(parameter) from the edges on the stencil.

    Per point, J_i = the median of the pairwise slopes (edge_b - edge_a) / (t_b - t_a) over
    the stencil (Theil-Sen: a jump or flicker of an edge does not pass for sensitivity),
    divided by sigma_i; over the N points whose edge is finite at the fit and on the whole
    stencil, var(t) = s^2 / sum(J_i^2) with s^2 = sum(r_i^2) / (N - 1), r_i the weighted
    residual at the fit (s^2 = 1 with ``absolute_sigma``).

    Parameters
    ----------
    ts : ndarray
        Stencil points t.
    stencil : ndarray
        Model edges on the stencil, shape (len(ts), n_points).
    e0 : ndarray
        Model edges at the fit.
    gamma, sigma : ndarray
        Observed Gamma and its standard uncertainty.
    absolute_sigma : bool
        Take sigma as absolute (do not scale by the residual variance).

    Returns
    -------
    sigma_t : float
        Standard uncertainty of t; inf if the edges do not depend on t, no point is usable,
        or (without ``absolute_sigma``) only one point is.
    use : ndarray of bool
        The points used.

    Examples
    --------
    Edges 2 t + 5 at three points, residuals (-1, 0, 1) / sigma = 1: s^2 = 2 / 2 = 1 and
    sum(J^2) = 3 * 4, so sigma_t = 1 / sqrt(12).

    >>> ts = np.array([-0.1, 0.0, 0.1])
    >>> stencil = 2 * ts[:, None] + np.array([5.0, 5.0, 5.0])
    >>> s, use = uncertainty(ts, stencil, stencil[1], np.array([6.0, 5.0, 4.0]), np.ones(3))
    >>> round(s * 12**0.5, 12), use.tolist()
    (1.0, [True, True, True])
    """
    use = np.isfinite(e0) & np.all(np.isfinite(stencil), axis=0)
    n_used = int(use.sum())
    if ts.size >= 2 and n_used:
        pa, pb = np.triu_indices(ts.size, k=1)
        pair = (stencil[pb] - stencil[pa]) / (ts[pb] - ts[pa])[:, None]
        slope = np.median(pair[:, use], axis=0)
    else:  # no usable point, or degenerate bounds
        slope = np.zeros(n_used)
    jac = slope / sigma[use]
    r_used = (e0[use] - gamma[use]) / sigma[use]
    jtj = float(np.sum(jac**2))
    if n_used == 0 or jtj == 0.0:
        return math.inf, use
    if absolute_sigma:
        s2 = 1.0
    elif n_used > 1:
        s2 = float(np.sum(r_used**2)) / (n_used - 1)
    else:
        return math.inf, use
    return math.sqrt(s2 / jtj), use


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
        Gamma step of the scan (see :func:`~wetgranular.calibration.fit.model_edge`).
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

    Examples
    --------
    >>> import wetgranular as wg
    >>> from wetgranular.calibration import ObservedEdges, calibrate, model_edge
    >>> p = wg.preset("A")
    >>> truth = p.replace(bridge_volume=1.6 * p.V_b)
    >>> f, k, edge = [60.0, 60.0, 100.0, 100.0], [2, 2, 2, 2], ["lower", "upper"] * 2
    >>> gamma = model_edge(truth, f, k, edge, [10.0, 12.0, 11.0, 13.0])
    >>> result = calibrate(p, ObservedEdges.from_arrays(f, gamma, k, edge), n_scan=7, tol=1e-2)
    >>> round(result.value / truth.V_b, 2)
    1.0
    """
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
    gamma_grid(gamma_range, step)  # validate once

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
    obj = Objective(
        params,
        parameter,
        o,
        nan_penalty=nan_penalty,
        gamma_range=gamma_range,
        step=step,
        tol=edge_tol,
    )
    scan_t, scan_s = scan(obj.sse, ln_lo, ln_hi, int(n_scan))
    t_best = brent(obj.sse, scan_t, scan_s, tol)
    t_fit, ts, stencil = smooth(obj.sse, obj.edges, t_best, diff_step, ln_lo, ln_hi, len(o))
    value = math.exp(t_fit)
    at_bound = (t_fit - ln_lo) < 2 * tol or (ln_hi - t_fit) < 2 * tol

    e0 = obj.edges(t_fit)
    sigma_t, use = uncertainty(ts, stencil, e0, o.gamma, o.sigma, absolute_sigma=absolute_sigma)
    n_used = int(use.sum())
    uncertainty_ = value * sigma_t if math.isfinite(sigma_t) else math.inf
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
        uncertainty_,
        CALIBRATION_PARAMETERS[parameter],
        rms,
        obj.n_evaluations,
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
        uncertainty=uncertainty_,
        initial_value=x0,
        bounds=(lo, hi),
        params=fitted,
        observed=o,
        model_gamma=e0,
        residuals=residuals,
        rms=rms,
        n_points=len(o),
        n_used=n_used,
        n_evaluations=obj.n_evaluations,
        at_bound=bool(at_bound),
        options=options,
    )


def gamma_grid(gamma_range: Sequence[float], step: float) -> np.ndarray:
    """The Gamma grid ``low, low + step, low + 2 step, ...`` up to ``high`` of a 1-D scan.

    Parameters
    ----------
    gamma_range : (float, float)
        Scanned interval (dimensionless), 0 <= low < high.
    step : float
        Grid step (> 0); the grid has 3 to 200001 values.

    Returns
    -------
    ndarray
        The grid (dimensionless).

    Raises
    ------
    InputError
        For a bad interval or step.

    Examples
    --------
    >>> gamma_grid((0.0, 1.0), 0.25)
    array([0.  , 0.25, 0.5 , 0.75, 1.  ])
    """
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

    Examples
    --------
    >>> import wetgranular as wg
    >>> from wetgranular.calibration.fit import model_edge
    >>> p = wg.preset("A")
    >>> edges = model_edge(p, [60.0, 60.0], [2, 2], ["lower", "upper"], [10.0, 12.0])
    >>> [round(float(g), 3) for g in edges]
    [9.623, 11.787]
    """
    from ..sweep.blocks import compute_points
    from ..sweep.regions import refine_edges

    if not (math.isfinite(tol) and tol > 0):
        raise bad_value("tol", tol, "a number > 0")
    grid = gamma_grid(gamma_range, step)

    obs = ObservedEdges.from_arrays(f, near_gamma, periodicity, edge, edge_class=edge_class)
    fv, near, k = obs.f, obs.gamma, obs.periodicity
    upper = obs.edge == "upper"
    want_lid = obs.orbit_class == "II"
    any_cls = obs.orbit_class == ""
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

    result[idx] = refine_edges(fv[idx], inside, outside, inside_region, tol)
    return result
