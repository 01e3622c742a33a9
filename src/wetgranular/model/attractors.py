"""Beyond one orbit from one start: coexisting attractors, continuation, orbit diagrams.

Public API over the numba kernels of :mod:`wetgranular.core.orbits`:

* :func:`basins`: the distinct attractors at one point from many starts, with basin fractions;
* :func:`continuation`: a grid swept the way the experiment is run (each cell starts from
  the final state of the previous one, Gamma stepped up or down, or f);
* :func:`bifurcation`: the orbit (bifurcation) diagram against Gamma or f, with the
  period-doubling points located by bisection on the cycle multiplier;
* :func:`observables`: the energy the layer takes in and other averages over the attractor.

Units at this boundary are SI (m/s, J/kg, rad); the kernels work in g / omega units.
See :doc:`/guide/attractors` for the choices made.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..base.errors import InputError, bad_value
from ..core.record import K_PERIOD
from .params import Params
from .point import OrbitLabels
from .record import kernel_record

__all__ = [
    "Attractor",
    "BasinResult",
    "Bifurcation",
    "Doubling",
    "OBSERVABLES",
    "OBSERVABLE_UNITS",
    "start_table",
    "early_stop",
    "basin_confidence",
    "check_early_stop",
    "CONFIDENCE",
    "MIN_FRACTION",
    "basins",
    "basins_points",
    "continuation_points",
    "continuation_sweeps",
    "direction_view",
    "bifurcation",
    "observables",
    "observables_points",
    "observables_si",
]

TWO_PI = 2.0 * math.pi
INITIAL = ("grid", "random")
#: Default confidence of the early stop of :func:`basins` (see :func:`early_stop`).
CONFIDENCE = 0.95
#: Default smallest basin fraction the early stop answers for (see :func:`early_stop`).
MIN_FRACTION = 0.1
DIRECTIONS = ("up", "down")
#: Observables in SI, with units and long names (the order of the dataset variables).
OBSERVABLE_UNITS: dict[str, tuple[str, str]] = {
    "bottom_impact_velocity": ("m/s", "mean speed of bottom impacts relative to the bottom"),
    "lid_impact_velocity": ("m/s", "mean speed of lid impacts relative to the lid"),
    "dissipated_energy": (
        "J/kg",
        "kinetic energy dissipated per vibration cycle per unit mass (impacts + bridges)",
    ),
    "flight_fraction": ("1", "fraction of the cycle in free flight"),
    "stuck_bottom_fraction": ("1", "fraction of the cycle attached to the bottom"),
    "stuck_lid_fraction": ("1", "fraction of the cycle attached to the lid"),
    "lid_impact_phase": ("rad", "circular mean drive phase of lid impacts (mod 2 pi)"),
}
OBSERVABLES = tuple(OBSERVABLE_UNITS)
#: Period doublings: impacts per cycle searched, largest phase change of one Newton
#: continuation step (rad), smallest continuation step (relative to the value).
_MAX_CYCLE_IMPACTS = 256
_MAX_PHASE_JUMP = 0.5
_MIN_CONT_STEP = 1e-9


def check_starts(n: Any) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise bad_value("n", n, "an integer >= 1 (initial conditions per cell)")
    return int(n)


def start_table(n: int, *, initial: str = "grid", rng: Any = None) -> np.ndarray:
    """The ``n`` initial conditions used per cell by :func:`basins`.

    Row 0 is today's start (at rest on the bottom at phase 0); row 1 rests on the lid; the
    others are flights leaving the bottom at phases spread over the drive period with
    upward velocities relative to the bottom spread over (0, 2] x the drive's velocity
    amplitude (the range a particle takes off and lands with).  ``initial="grid"`` spreads
    them on the two-dimensional R2 low-discrepancy sequence (deterministic), ``"random"``
    draws them uniformly with ``rng`` (a Generator or a seed).

    Returns
    -------
    ndarray, shape (n, 5)
        Rows (mode, wall, phase / drive period, gap, u / amplitude) as read by
        :func:`wetgranular.core.orbits.start_state`.
    """
    n = check_starts(n)
    if initial not in INITIAL:
        raise bad_value("initial", initial, "one of " + ", ".join(INITIAL))
    from ..core.bounce import FLYING, STUCK

    rows = np.zeros((n, 5))
    rows[0] = (STUCK, 0, 0.0, 0.0, 0.0)
    if n >= 2:
        rows[1] = (STUCK, 1, 0.0, 0.0, 0.0)
    m = n - 2
    if m > 0:
        if initial == "grid":
            g = 1.32471795724474602596  # plastic number: the R2 sequence
            i = np.arange(1, m + 1)
            a = np.mod(0.5 + i / g, 1.0)
            b = np.mod(0.5 + i / g**2, 1.0)
        else:
            gen = np.random.default_rng(rng)
            a = gen.random(m)
            b = gen.random(m)
        rows[2:, 0] = FLYING
        rows[2:, 2] = a
        rows[2:, 4] = 2.0 * (1.0 - b)  # in (0, 2]
    return rows


@dataclass(frozen=True)
class Attractor(OrbitLabels):
    """One attractor found by :func:`basins`.

    Attributes
    ----------
    state : str
        As :class:`wetgranular.PointResult` (``sticking``, ``periodic``, ``chaotic``, ...).
    stick_period, attractor_period : int or None
        Periods (cycles of f; None if not defined).
    lid_contact : bool
        The orbit touches the lid (class II).
    lyapunov : float or None
        Finite-time Lyapunov exponent of the impact map (1/cycle, natural log).
    orbit_class : str or None
        ``"I"`` or ``"II"`` (from ``lid_contact``).
    basin_fraction : float
        Fraction of the starts that end on this attractor (1, in [0, 1]).
    reason : str
        Why an unresolved attractor is unresolved (empty otherwise).
    orbit_state : tuple
        A state (mode, wall, tau, z, v) on the attractor in kernel units (phase in rad,
        z in g / omega^2, v in g / omega): start :func:`wetgranular.core.bounce.classify_from`
        from it to re-simulate the attractor alone.
    """

    state: str
    stick_period: int | None
    attractor_period: int | None
    lid_contact: bool
    lyapunov: float | None
    basin_fraction: float
    reason: str = ""
    orbit_state: tuple = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            **self.labels_dict(),
            "basin_fraction": self.basin_fraction,
            "reason": self.reason,
        }


@dataclass(frozen=True)
class BasinResult:
    """The attractors at one point, largest basin first.

    Attributes
    ----------
    f : float
        Frequency (Hz).
    gamma : float
        Peak acceleration over g (1).
    n_starts : int
        Starts asked for (the most a point takes).
    attractors : list of Attractor
        The distinct attractors found, largest ``basin_fraction`` first; basin fractions are
        of the starts used.
    overflow : int
        Starts whose attractor did not fit the table of distinct attractors (not counted in
        any ``basin_fraction``).
    n_attractors : int
        ``len(attractors)``.
    starts_used : int
        Starts taken before the early stop (:func:`early_stop`; ``n_starts`` without it).
    confidence : float
        1 - (1 - ``min_fraction``)^r, r the starts after the last new attractor: the
        confidence that no attractor with a basin fraction >= ``min_fraction`` was missed
        (:func:`basin_confidence`).
    min_fraction : float
        The smallest basin fraction the confidence answers for.
    """

    f: float
    gamma: float
    n_starts: int
    attractors: list[Attractor] = field(default_factory=list)
    overflow: int = 0
    starts_used: int = 0
    confidence: float = math.nan
    min_fraction: float = MIN_FRACTION

    def __repr__(self) -> str:
        parts = ", ".join(
            f"{a.state} period {a.attractor_period} ({a.basin_fraction:.0%})"
            for a in self.attractors[:6]
        )
        more = " ..." if len(self.attractors) > 6 else ""
        return (
            f"BasinResult(f={self.f:.6g} Hz, gamma={self.gamma:.6g}, {self.starts_used} of "
            f"{self.n_starts} starts, confidence {self.confidence:.3g}, "
            f"{len(self.attractors)} attractors: {parts}{more})"
        )

    @property
    def n_attractors(self) -> int:
        """Number of distinct attractors found."""
        return len(self.attractors)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "f": self.f,
            "gamma": self.gamma,
            "n_starts": self.n_starts,
            "n_attractors": self.n_attractors,
            "attractors": [a.to_dict() for a in self.attractors],
            "starts_used": self.starts_used,
            "confidence": self.confidence,
            "min_basin_fraction": self.min_fraction,
        }


def _opt_int(x: int) -> int | None:
    return None if x < 0 else int(x)


def check_early_stop(confidence: Any, min_fraction: Any) -> tuple[float, float]:
    """Validate the early-stop options; return them as floats.

    ``confidence`` in (0, 1] (1: no early stop, every start is used), ``min_fraction`` in
    (0, 1).
    """
    try:
        c = float(confidence)
    except (TypeError, ValueError):
        c = math.nan
    if isinstance(confidence, bool) or not (0.0 < c <= 1.0):
        raise bad_value("confidence", confidence, "a probability in (0, 1] (1: every start)")
    try:
        q = float(min_fraction)
    except (TypeError, ValueError):
        q = math.nan
    if isinstance(min_fraction, bool) or not (0.0 < q < 1.0):
        raise bad_value("min_fraction", min_fraction, "a basin fraction in (0, 1)")
    return c, q


def early_stop(confidence: float = CONFIDENCE, min_fraction: float = MIN_FRACTION) -> int | None:
    """Starts in a row without a new attractor after which :func:`basins` stops a cell.

    The rule: after n independent starts in a row that all reached attractors already
    found, the probability that they all missed an attractor whose basin holds a fraction
    >= ``min_fraction`` of the starts is (1 - min_fraction)^n.  A cell stops at the first n
    with (1 - min_fraction)^n <= 1 - ``confidence``, that is
    n = ceil(ln(1 - confidence) / ln(1 - min_fraction)); the defaults (0.95, 0.1) give 29.
    None for ``confidence`` = 1 (every start is used).

    Examples
    --------
    >>> from wetgranular.model.attractors import early_stop
    >>> early_stop(), early_stop(0.99, 0.05), early_stop(1.0)
    (29, 90, None)
    """
    from ..core.orbits import early_stop_run

    c, q = check_early_stop(confidence, min_fraction)
    run = int(early_stop_run(c, q))
    return None if run < 0 else run


def basin_confidence(since: Any, min_fraction: float = MIN_FRACTION) -> np.ndarray:
    """Confidence that no attractor with basin fraction >= ``min_fraction`` was missed.

    ``since``: the starts after the last new attractor of a cell (all of them reached
    attractors already found); the confidence is 1 - (1 - min_fraction)^since (0 when the
    last start found a new attractor).
    """
    return 1.0 - (1.0 - float(min_fraction)) ** np.asarray(since, dtype=float)


def basins_points(
    params: Params,
    f: Any,
    gamma: Any,
    *,
    n: int = 64,
    initial: str = "grid",
    rng: Any = None,
    confidence: float = CONFIDENCE,
    min_fraction: float = MIN_FRACTION,
) -> dict[str, np.ndarray]:
    """Raw :func:`wetgranular.core.orbits.basins_grid` output for flat point arrays.

    Per-attractor arrays are sorted by basin size (largest first); ``basin_fraction`` is
    count / starts used.  Each cell takes at most ``n`` starts and stops early by the rule of
    :func:`early_stop` (``confidence`` 1: every start); ``starts_used`` and ``confidence``
    (:func:`basin_confidence`) report per cell how many starts were taken and the
    confidence reached.
    """
    from ..core.laws import DRIVE_SINE
    from ..core.orbits import basins_grid
    from ..core.record import K_DRIVE

    c, q = check_early_stop(confidence, min_fraction)
    run = early_stop(c, q)
    starts = start_table(n, initial=initial, rng=rng)
    K, ok = kernel_record(params, f, gamma)
    fourier = None if bool(np.all(K[:, K_DRIVE] == DRIVE_SINE)) else True
    n_attr, over, cnt, st, sp, ap, lc, ly, why, end, used, since = basins_grid(
        K, ok, starts, -1 if run is None else run, fourier
    )
    order = np.argsort(-cnt, axis=1, kind="stable")
    take = lambda a: np.take_along_axis(a, order, axis=1)  # noqa: E731
    return {
        "n_attractors": n_attr,
        "overflow": over,
        "basin_fraction": take(cnt) / np.maximum(used, 1)[:, None].astype(float),
        "state": take(st),
        "stick_period": take(sp),
        "attractor_period": take(ap),
        "lid_contact": take(lc),
        "lyapunov": take(ly),
        "reason": take(why),
        "end": np.take_along_axis(end, order[:, :, None], axis=1),
        "starts_used": used,
        "starts_since_new": since,
        "confidence": basin_confidence(since, q),
    }


def basins(
    params: Params,
    f: float,
    gamma: float,
    *,
    initial: str = "grid",
    n: int = 64,
    rng: Any = None,
    confidence: float = CONFIDENCE,
    min_fraction: float = MIN_FRACTION,
) -> BasinResult:
    """The distinct attractors at one point and the fraction of starts reaching each.

    Parameters
    ----------
    params : Params
        Parameter set.
    f : float
        Frequency (Hz).
    gamma : float
        Peak acceleration Gamma.
    initial : {"grid", "random"}
        How the flight starts are spread (see :func:`start_table`).
    n : int
        Initial conditions (>= 1); start 0 is today's (rest on the bottom).
    rng : Generator or int, optional
        For ``initial="random"``.
    confidence : float
        Early stop (:func:`early_stop`): the starts are taken in order and stop once so many
        in a row found no new attractor that the chance of having missed one whose basin
        holds a fraction >= ``min_fraction`` is at most 1 - ``confidence`` (default 0.95;
        1: every start is used).
    min_fraction : float
        The smallest basin fraction the confidence answers for (default 0.1); smaller
        basins may be missed.

    Returns
    -------
    BasinResult
        Attractors largest basin first (fractions of the starts used); the same orbit up to
        shifts by whole drive periods counts once (the same impacts, walls and phases, per
        period: :func:`wetgranular.core.orbits.same_attractor`).  ``starts_used`` and
        ``confidence`` say where the early stop ended.

    Raises
    ------
    InputError
        A bad ``f`` or ``gamma``, or ``n`` starts not an integer in the allowed range.

    Examples
    --------
    >>> import wetgranular as wg
    >>> r = wg.basins(wg.preset("A", rupture="instant"), 60.0, 10.0, n=8)
    >>> r.attractors[0].state, r.attractors[0].stick_period
    ('sticking', 3)
    """
    from ..core import REASON_NAMES, STATE_CODES
    from .point import check_point

    fv, gv = check_point(f, gamma)
    n = check_starts(n)
    conf, frac = check_early_stop(confidence, min_fraction)
    raw = basins_points(
        params, fv, gv, n=n, initial=initial, rng=rng, confidence=conf, min_fraction=frac
    )
    atts = []
    for a in range(int(raw["n_attractors"][0])):
        ly = float(raw["lyapunov"][0, a])
        atts.append(
            Attractor(
                state=STATE_CODES[int(raw["state"][0, a])],
                stick_period=_opt_int(int(raw["stick_period"][0, a])),
                attractor_period=_opt_int(int(raw["attractor_period"][0, a])),
                lid_contact=bool(raw["lid_contact"][0, a]),
                lyapunov=ly if math.isfinite(ly) else None,
                basin_fraction=float(raw["basin_fraction"][0, a]),
                reason=REASON_NAMES[int(raw["reason"][0, a])],
                orbit_state=tuple(
                    int(x) if j < 2 else float(x) for j, x in enumerate(raw["end"][0, a])
                ),
            )
        )
    return BasinResult(
        fv,
        gv,
        n,
        atts,
        int(raw["overflow"][0]),
        starts_used=int(raw["starts_used"][0]),
        confidence=float(raw["confidence"][0]),
        min_fraction=frac,
    )


# --- continuation ---------------------------------------------------------------------------


def _lines(nf: int, ng: int, direction: str, axis: str) -> np.ndarray:
    idx = np.arange(nf * ng).reshape(nf, ng)
    if axis == "none":  # every cell alone, from rest
        return idx.reshape(-1, 1)
    lines = idx if axis == "gamma" else idx.T
    if direction == "down":
        lines = lines[:, ::-1]
    return np.ascontiguousarray(lines)


def _check_direction(direction: str, axis: str) -> None:
    if direction not in DIRECTIONS:
        raise bad_value("continuation", direction, "one of up, down (or both for a diagram)")
    if axis not in ("gamma", "f", "none"):
        raise bad_value("continuation_axis", axis, "one of gamma, f")


def continuation_points(
    params: Params, f: np.ndarray, gamma: np.ndarray, *, direction: str = "up", axis: str = "gamma"
) -> dict[str, np.ndarray]:
    """Continuation on the (f, Gamma) grid ``f x gamma``: arrays of shape (nf, ng).

    Along ``axis`` (``"gamma"``: one line per frequency; ``"f"``: one line per Gamma),
    cells are classified in the order of ``direction`` (``"up"``: increasing values), each
    starting from the final state of the previous one; the first cell of every line starts at
    rest on the bottom (``axis="none"``: every cell from rest, as the default
    diagram).  Keys: ``state``, ``stick_period``, ``attractor_period``, ``lid_contact``,
    ``lyapunov`` and ``end`` (nf, ng, 5), the final state of each cell.
    """
    return continuation_sweeps(params, f, gamma, directions=(direction,), axis=axis)[0]


def continuation_sweeps(
    params: Params,
    f: np.ndarray,
    gamma: np.ndarray,
    *,
    directions: tuple[str, ...] = ("up", "down"),
    axis: str = "gamma",
    observables: bool = False,
) -> list[dict[str, np.ndarray]]:
    """Several continuations of the grid ``f x gamma`` in one compiled parallel loop.

    One dict per entry of ``directions``, with the keys of :func:`continuation_points`;
    with ``observables`` the first one also holds ``observables``: a dict of the
    :data:`OBSERVABLES` (SI, arrays (nf, ng)) accumulated inside the classifier along that
    sweep (no second simulation).  The lines
    of every sweep share the threads (one loop over all of them); the results are those of
    one :func:`continuation_points` call per direction.
    """
    from ..core.orbits import continuation_sweeps as sweeps_kernel

    for d in directions:
        _check_direction(d, axis)
    f = np.asarray(f, dtype=float)
    gamma = np.asarray(gamma, dtype=float)
    ff, gg = np.meshgrid(f, gamma, indexing="ij")
    # a sine needs only the records' scalar slots (see compute_points)
    K, ok = kernel_record(params, ff.ravel(), gg.ravel(), head_only=True)
    parts = [_lines(f.size, gamma.size, d, axis) for d in directions]
    lines = np.concatenate(parts)
    sweep = np.repeat(np.arange(len(parts)), [len(x) for x in parts])
    # a fixed shuffle of the lines balances the threads (chaotic cells cluster in strips)
    perm = np.random.default_rng(12345).permutation(len(lines))
    lines = np.ascontiguousarray(lines[perm])
    sweep = np.ascontiguousarray(sweep[perm])
    st, sp, ap, lc, ly, end, obs = sweeps_kernel(
        K, ok, lines, sweep, len(parts), ff.ravel().copy(), bool(observables)
    )
    shape = (f.size, gamma.size)
    out = []
    for o in range(len(parts)):
        d = {
            "state": st[o].reshape(shape),
            "stick_period": sp[o].reshape(shape),
            "attractor_period": ap[o].reshape(shape),
            "lid_contact": lc[o].reshape(shape),
            "lyapunov": ly[o].reshape(shape),
            "end": end[o].reshape(shape + (5,)),
        }
        if observables and o == 0:
            if bounces(params):  # the in-loop sums assume completely inelastic impacts
                si = observables_points(
                    params,
                    ff.ravel(),
                    gg.ravel(),
                    state=st[o],
                    period=ap[o],
                    end=end[o].reshape(-1, 5),
                )
            else:
                si = observables_si(obs, ff.ravel(), params.gravity)
            d["observables"] = {name: a.reshape(shape) for name, a in si.items()}
        out.append(d)
    return out


def bounces(params: Params) -> bool:
    """True when an impact of ``params`` rebounds (a restitution e > 0 at either wall).

    The observables accumulated inside the classifier
    (:func:`wetgranular.core.grid.classify_grid_obs`) count an impact's whole approach
    energy as dissipated; with a restitution the orbit is followed again from its end state
    by :func:`wetgranular.core.orbits.observables`, which counts (1 - e^2) of it and the
    summed chatter.
    """
    return any(float(e) > 0.0 for e in params.restitutions)


def direction_view(ds, direction: str):
    """The ``up`` or ``down`` sweep of a ``continuation="both"`` diagram as a plain diagram.

    ``down`` renames the ``*_down`` variables to the main names (so that
    :func:`wetgranular.boundaries` reports the edges of that direction).
    """
    if direction not in DIRECTIONS:
        raise bad_value("direction", direction, "one of up, down")
    if "state_down" not in ds:
        cont = __import__("json").loads(ds.attrs.get("options", "{}")).get("continuation")
        if cont in (None, "both") or cont != direction:
            raise InputError(
                f"direction={direction!r} is not allowed: the dataset holds no {direction} "
                "sweep (compute it with --continuation both)"
            )
        return ds
    if direction == "up":
        return ds
    names = ("state", "stick_period", "attractor_period", "lid_contact", "lyapunov")
    out = ds.drop_vars(list(names))
    return out.rename({n + "_down": n for n in names})


# --- observables ----------------------------------------------------------------------------


def observables_si(raw: np.ndarray, f: np.ndarray, g: float) -> dict[str, np.ndarray]:
    """Raw kernel observables ``raw`` (..., N_OBS) at frequencies ``f`` (Hz) in SI.

    Returns the :data:`OBSERVABLES` by name (m/s, J/kg, fractions, rad); ``g`` is gravity
    (m/s^2).
    """
    w = TWO_PI * np.asarray(f, dtype=float)
    vs = g / w
    out = {
        "bottom_impact_velocity": raw[..., 0] * vs,
        "lid_impact_velocity": raw[..., 1] * vs,
        "dissipated_energy": raw[..., 2] * vs * vs,
        "flight_fraction": raw[..., 3],
        "stuck_bottom_fraction": raw[..., 4],
        "stuck_lid_fraction": raw[..., 5],
        "lid_impact_phase": raw[..., 6],
    }
    return out


def observables_points(
    params: Params, f: Any, gamma: Any, *, state=None, period=None, end=None
) -> dict[str, np.ndarray]:
    """Observables (SI, see :data:`OBSERVABLE_UNITS`) of flat point arrays.

    Without ``state``, ``period``, ``end`` the points are classified from rest and the
    observables accumulated inside the classifier while it finds the orbit
    (:func:`wetgranular.core.grid.classify_grid_obs`: one simulation per point); with them
    (the attractor's state code, period and a state on it, e.g. from a continuation), the
    orbit through that state is followed again for the averages
    (:func:`wetgranular.core.orbits.observables_grid`).
    """
    f_arr, g_arr = np.broadcast_arrays(
        np.asarray(f, dtype=float).ravel(), np.asarray(gamma, dtype=float).ravel()
    )
    perm = np.random.default_rng(12345).permutation(f_arr.size)  # balances the threads
    if end is None and not bounces(params):
        from ..core.grid import classify_grid_obs

        K, ok = kernel_record(params, f_arr[perm], g_arr[perm], head_only=True)
        raw_p = classify_grid_obs(K, ok)[5]
    else:
        from ..core.orbits import observables_grid

        if end is None:  # with a restitution: classify from rest, then follow the orbit
            from ..core.orbits import continuation_lines

            K, ok = kernel_record(params, f_arr, g_arr)
            state, _, period, _, _, end = continuation_lines(
                K, ok, np.arange(f_arr.size).reshape(-1, 1), f_arr.copy()
            )
        else:
            K, ok = kernel_record(params, f_arr, g_arr)
        state = np.asarray(state, dtype=np.int8).ravel()[perm]
        period = np.asarray(period, dtype=np.int32).ravel()[perm]
        end = np.asarray(end, dtype=float).reshape(-1, 5)[perm]
        raw_p = observables_grid(np.ascontiguousarray(K[perm]), ok[perm], state, period, end)
    raw = np.empty_like(raw_p)
    raw[perm] = raw_p
    return observables_si(raw, f_arr, params.gravity)


def observables(params: Params, f: float, gamma: float) -> dict[str, float | None]:
    """Averages over the attractor reached from rest on the bottom at one point (SI).

    Returns
    -------
    dict
        ``bottom_impact_velocity``, ``lid_impact_velocity`` (m/s, relative to the wall;
        None without such impacts), ``dissipated_energy`` (J/kg per vibration cycle),
        ``flight_fraction``, ``stuck_bottom_fraction``, ``stuck_lid_fraction`` (attached:
        in contact or held by stretching bridges), ``lid_impact_phase`` (rad).

    Raises
    ------
    InputError
        A bad ``f`` or ``gamma`` (as :func:`wetgranular.periodicity`).

    Examples
    --------
    >>> import wetgranular as wg
    >>> o = wg.observables(wg.preset("A", rupture="instant"), 60.0, 10.0)
    >>> round(o["flight_fraction"] + o["stuck_bottom_fraction"] + o["stuck_lid_fraction"], 12)
    1.0
    """
    from .point import check_point

    fv, gv = check_point(f, gamma)
    out = observables_points(params, fv, gv)
    res: dict[str, float | None] = {}
    for name in OBSERVABLES:
        x = float(out[name][0])
        res[name] = x if math.isfinite(x) else None
    return res


def check_observables(names: Any) -> tuple[str, ...]:
    """Validate a list (or comma-separated string) of observable names; ``all`` = every one."""
    allowed = "all, or a comma-separated list of " + ", ".join(OBSERVABLES)
    if isinstance(names, str):
        items = [s.strip() for s in names.split(",") if s.strip()]
        if not items:  # '' and ',,' name nothing (neither none nor all)
            raise bad_value("observables", names, allowed)
    else:
        items = list(names)
    if items == ["all"] or items == []:
        return OBSERVABLES
    for x in items:
        if x not in OBSERVABLE_UNITS and x != "all":
            raise bad_value("observables", x, allowed)
    if "all" in items:
        raise bad_value("observables", names, "all alone, or a list of names without all")
    return tuple(items)


# --- bifurcation ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Doubling:
    """A period doubling located by bisection: at ``value`` period ``before`` -> ``after``.

    Attributes
    ----------
    parameter : str
        The swept parameter, ``"gamma"`` or ``"f"``.
    value : float
        Where the period changes (Gamma, 1; or f, Hz).
    before, after : int
        Attractor period below and above ``value`` (cycles of f).
    method : str
        How ``value`` was located: ``"period"`` (bisection on the period) or
        ``"multiplier"`` (bisection on the cycle multiplier crossing -1).
    """

    parameter: str
    value: float
    before: int
    after: int
    method: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "parameter": self.parameter,
            "value": self.value,
            "period_before": self.before,
            "period_after": self.after,
            "method": self.method,
        }


@dataclass(frozen=True)
class Bifurcation:
    """An orbit diagram: impact phases of the attractor against one swept parameter.

    Attributes
    ----------
    parameter : str
        ``"gamma"`` or ``"f"``.
    values : ndarray
        The swept values (Gamma, 1; or f, Hz).
    fixed : float
        The other coordinate (f in Hz, or Gamma).
    phase : ndarray (r, M)
        Impact phases modulo the drive period (rad; NaN where fewer impacts).
    wall : ndarray (r, M)
        0 bottom, 1 lid, -1 none.
    stuck : ndarray (r, M)
        The layer sticks after the impact (bool).
    state : ndarray (r,)
        State code of the attractor at each value (``wetgranular.core.STATE_CODES``).
    attractor_period : ndarray (r,)
        Attractor period (cycles of f; -1 where none).
    lyapunov : ndarray (r,)
        Finite-time Lyapunov exponent (1/cycle; NaN where none).
    doublings : list of Doubling
        The period doublings located.
    continuation : str or None
        ``"up"``, ``"down"`` or None (every value from rest).
    lid_line : float or None
        Model lid line (first Gamma with lid contact, Gamma sweeps; 1), or None.
    class_edges : list of float
        Where the class I sticking period changes (stick period of a class I orbit, or none),
        located by bisection from rest (grid midpoints with a continuation).
    """

    parameter: str
    values: np.ndarray
    fixed: float
    phase: np.ndarray
    wall: np.ndarray
    stuck: np.ndarray
    state: np.ndarray
    attractor_period: np.ndarray
    lyapunov: np.ndarray
    doublings: list[Doubling] = field(default_factory=list)
    continuation: str | None = None
    lid_line: float | None = None
    class_edges: list[float] = field(default_factory=list)

    def __repr__(self) -> str:
        v = np.asarray(self.values, dtype=float)
        span = f"{v.min():.6g}-{v.max():.6g}" if v.size else "-"
        lid = "none" if self.lid_line is None else f"{self.lid_line:.6g}"
        return (
            f"Bifurcation({self.parameter} {span} ({v.size} values), fixed {self.fixed:.6g}, "
            f"{len(self.doublings)} doublings, lid line {lid})"
        )

    def to_dataset(self, params: Params | None = None):
        """The diagram as an xarray Dataset (dimensions: the parameter and ``impact``)."""
        import json

        import xarray as xr

        from ..base.version import __version__

        p = self.parameter
        ds = xr.Dataset(
            {
                "phase": (
                    (p, "impact"),
                    self.phase,
                    {"units": "rad", "long_name": "impact phase"},
                ),
                "wall": ((p, "impact"), self.wall, {"units": "1", "long_name": "0 bottom 1 lid"}),
                "stuck": ((p, "impact"), self.stuck, {"units": "1", "long_name": "sticks after"}),
                "state": ((p,), self.state, {"units": "1", "long_name": "orbit state"}),
                "attractor_period": (
                    (p,),
                    self.attractor_period,
                    {"units": "cycles", "long_name": "attractor period (-1: none)"},
                ),
                "lyapunov": ((p,), self.lyapunov, {"units": "1/cycle", "long_name": "FTLE"}),
            },
            coords={p: (p, self.values, {"units": "Hz" if p == "f" else "1"})},
        )
        ds.attrs.update(
            {
                "title": "Orbit (bifurcation) diagram of the bouncing model",
                "source": f"wetgranular {__version__}",
                "fixed": self.fixed,
                "continuation": self.continuation or "none",
                "doublings": json.dumps([d.to_dict() for d in self.doublings]),
            }
        )
        if params is not None:
            ds.attrs["parameters"] = json.dumps(params.to_dict(), sort_keys=True)
        return ds

    def to_dict(self) -> dict[str, Any]:
        """Summary (no per-impact data): the doublings, the lid line, the class edges."""
        return {
            "parameter": self.parameter,
            "fixed": self.fixed,
            "n_values": int(self.values.size),
            "impacts": int(self.phase.shape[1]),
            "continuation": self.continuation,
            "doublings": [d.to_dict() for d in self.doublings],
            "lid_line": self.lid_line,
            "class_edges": list(self.class_edges),
        }


def _records(params: Params, parameter: str, values: np.ndarray, fixed: float):
    if parameter == "gamma":
        return kernel_record(params, np.full(values.size, fixed), values)
    return kernel_record(params, values, np.full(values.size, fixed))


def _kernel_form(k: np.ndarray):
    """The record as the event loop reads it: (scalars, None) for a sine, else (scalars, k).

    Calling the kernels' scalar forms from here compiles only the drive branch in use (the
    sine's alone for the presets: about half the first call after an install).
    """
    from ..core.drive import head
    from ..core.laws import DRIVE_SINE
    from ..core.record import K_DRIVE

    return head(k), (None if k[K_DRIVE] == DRIVE_SINE else k)


def _classify_at(params: Params, parameter: str, x: float, fixed: float):
    from ..core.bounce import STUCK, classify_from_c

    K, ok = _records(params, parameter, np.array([x]), fixed)
    if not ok[0]:
        return None
    c, kt = _kernel_form(K[0])
    return K[0], classify_from_c(c, kt, STUCK, 0, 0.0, 0.0, 0.0)


def _cycle_impacts(k, wall, tau, shift):
    """Impacts of one period of the non-sticking cycle through the impact (``wall``, ``tau``).

    The number n of impact-map iterates whose time of return to ``wall`` is nearest to
    ``tau + shift`` (within a quarter drive period: the orbit has converged to the recurrence
    tolerance); None if an impact sticks (a sticking orbit) or none returns.  Counted by the
    map itself, not over a window [tau, tau + shift), whose end the recurring impact of a
    cycle not yet exactly converged falls on either side of.
    """
    from ..core.bounce import impact_map_c

    quarter = 0.25 * float(k[K_PERIOD])
    best, best_d = None, quarter
    w, t = wall, tau
    c, kt = _kernel_form(k)
    for n in range(1, _MAX_CYCLE_IMPACTS + 1):
        s, w, t = impact_map_c(w, t, c, kt)
        if s != 0:
            return None
        d = t - tau - shift
        if d > quarter:
            break
        if w == wall and abs(d) < best_d:
            best, best_d = n, abs(d)
    return best


def _cycle_at(params, parameter, x, fixed, cyc, tau):
    """The cycle ``cyc`` = (wall, impacts, shift) at ``x`` by Newton's method from ``tau``.

    (tau, multiplier), or None where Newton fails, an impact sticks or it jumps off the branch.
    """
    from ..core.orbits import cycle_multiplier_c

    K, ok = _records(params, parameter, np.array([x]), fixed)
    if not ok[0]:
        return None
    c, kt = _kernel_form(K[0])
    good, t, m = cycle_multiplier_c(c, kt, cyc[0], tau, cyc[1], cyc[2], 30)
    if not good or not math.isfinite(m) or abs(t - tau) > _MAX_PHASE_JUMP:
        return None
    return t, m


def _continue_cycle(params, parameter, x0, x1, fixed, cyc, tau):
    """Continue the cycle from ``x0`` (phase ``tau``) to ``x1``.

    The step is halved where Newton cannot follow.  Returns (status, a, tau_a, b): ``"ok"``
    (``a`` = ``x1``, ``tau_a`` its phase), ``"flip"`` (multiplier > -1 at ``a``, <= -1 at
    ``b``) or ``"lost"`` (the cycle cannot be continued past ``a``).
    """
    a, ta = x0, tau
    step = x1 - x0
    while a < x1:
        b = min(a + step, x1)
        r = _cycle_at(params, parameter, b, fixed, cyc, ta)
        if r is None:
            if step < _MIN_CONT_STEP * max(1.0, abs(x1)):
                return "lost", a, ta, b
            step *= 0.5
            continue
        if not r[1] > -1.0:
            return "flip", a, ta, b
        a, ta = b, r[0]
        step = min(2.0 * step, x1 - x0)
    return "ok", a, ta, x1


def _bisect_multiplier(params, parameter, lo, hi, fixed, cyc, tau, tol):
    """Bisection on multiplier + 1 of the cycle continued by Newton.

    > 0 at ``lo`` (phase ``tau``), <= 0 at ``hi``; None where Newton cannot follow the cycle.
    """
    for _ in range(80):
        if hi - lo <= tol:
            break
        mid = 0.5 * (lo + hi)
        r = _cycle_at(params, parameter, mid, fixed, cyc, tau)
        if r is None:
            return None
        if r[1] > -1.0:
            lo, tau = mid, r[0]
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _bisect_period(params, parameter, lo, hi, fixed, p_lo, tol):
    for _ in range(80):
        if hi - lo <= tol:
            break
        mid = 0.5 * (lo + hi)
        r = _classify_at(params, parameter, mid, fixed)
        if r is not None and r[1][2] == p_lo:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _class1_key(r) -> int:
    from ..core.bounce import STICKING

    if r is None:
        return -2
    c = r[1]
    return int(c[2]) if (int(c[0]) == STICKING and not c[3]) else -1


def _bisect_key(params, parameter, lo, hi, fixed, key_lo, tol):
    """Bisection on the class I sticking key (stick period, -1 otherwise) from rest."""
    for _ in range(80):
        if hi - lo <= tol:
            break
        mid = 0.5 * (lo + hi)
        if _class1_key(_classify_at(params, parameter, mid, fixed)) == key_lo:
            lo = mid
        else:
            hi = mid
    return lo, hi


def _flip(params, parameter, values, i, j, fixed, p0, e, tol):
    """The flip of the period-``p0`` cycle through the impact state ``e`` at ``values[i]``.

    Returns None where the cycle is no continuable non-sticking cycle (the caller bisects
    on the period); ``False`` where no doubling of it follows (its multiplier at
    ``values[i]`` is not in (-1, 1), so the classified period there is false, or the cycle
    is continued stable past ``values[j]``, classified with period 2 ``p0``, and is then
    lost or the grid ends); otherwise (value, index): the flip located by bisection on
    multiplier + 1 and the first grid index at or after it.
    """
    k = _records(params, parameter, np.array([values[i]]), fixed)[0][0]
    shift = p0 * TWO_PI
    tau = float(e[2]) % float(k[K_PERIOD])  # a small phase: less rounding in the map
    n_imp = _cycle_impacts(k, int(e[1]), tau, shift)
    if n_imp is None:
        return None
    cyc = (int(e[1]), n_imp, shift)
    r = _cycle_at(params, parameter, float(values[i]), fixed, cyc, tau)
    if r is None:
        return None
    tau, mult = r
    if not -1.0 < mult < 1.0:
        return False
    for m in range(i + 1, values.size):
        status, a, tau, b = _continue_cycle(
            params, parameter, float(values[m - 1]), float(values[m]), fixed, cyc, tau
        )
        if status == "flip":
            x = _bisect_multiplier(params, parameter, a, b, fixed, cyc, tau, tol)
            return None if x is None else (x, int(np.searchsorted(values, b)))
        if status == "lost":
            return None if m <= j else False
    return False


def period_doublings(
    params: Params, parameter: str, values: np.ndarray, fixed: float, periods: np.ndarray,
    states: np.ndarray, *, tol: float = 1e-7,
) -> list[Doubling]:  # fmt: skip
    """Period doublings between neighbouring values: period p -> 2p, located by bisection.

    A bracket is a value classified with period p and the next value classified with a period
    (values left chaotic or unresolved in between are skipped: near a flip the multiplier is
    close to -1 and the orbit converges too slowly for the cycle cap) classified 2p.  Where the
    attractor at the lower end is a non-sticking cycle, the bracket must be confirmed by the
    flip condition: the cycle is continued by Newton's method on the impact map
    (:func:`wetgranular.core.orbits.cycle_multiplier`) across the following values until its
    multiplier + 1 changes sign, and the bisection is on that sign in the interval where it
    does (``method = "multiplier"``).  A classified period that contradicts a continued stable
    cycle (multiplier in (-1, 1)) is false and creates no doubling.  Where the cycle cannot
    be followed (a sticking orbit, whose doubling is a border collision, or a cycle lost within
    the bracket) the bisection is on the period classified from rest (``method = "period"``).
    """
    from ..core.bounce import AFTER_IMPACT, CHAOTIC, PERIODIC, UNRESOLVED

    out = []
    i = 0
    while i < values.size - 1:
        j = i + 1
        while j < values.size - 1 and int(states[j]) in (CHAOTIC, UNRESOLVED):
            j += 1
        p0, p1 = int(periods[i]), int(periods[j])
        if p0 < 1 or p1 != 2 * p0:
            i += 1
            continue
        flip = None
        if int(states[i]) == PERIODIC:
            r = _classify_at(params, parameter, float(values[i]), fixed)
            if r is not None and int(r[1][7][0]) == AFTER_IMPACT:
                # just after an impact: (wall, phase) is on the cycle
                flip = _flip(params, parameter, values, i, j, fixed, p0, r[1][7], tol)
        if flip is False:
            i += 1
        elif flip is None:
            lo, hi = float(values[i]), float(values[j])
            x = _bisect_period(params, parameter, lo, hi, fixed, p0, tol)
            out.append(Doubling(parameter, float(x), p0, p1, "period"))
            i += 1
        else:
            out.append(Doubling(parameter, float(flip[0]), p0, 2 * p0, "multiplier"))
            i = max(flip[1], i + 1)
    return out


def bifurcation(
    params: Params,
    f: Any,
    gamma: Any,
    *,
    impacts: int = 200,
    continuation: str | None = None,
    locate: bool = True,
    tol: float = 1e-7,
) -> Bifurcation:
    """Orbit (bifurcation) diagram: impact phases of the attractor against Gamma or f.

    Parameters
    ----------
    params : Params
        Parameter set (any drive).
    f, gamma : float or array_like
        Exactly one of them an array (strictly increasing): the swept parameter.
    impacts : int
        Impacts recorded per value after the transient (>= 1).
    continuation : {None, "up", "down"}
        None: every value starts at rest on the bottom (in parallel); otherwise each value
        starts from the final state of the previous one, in that direction.
    locate : bool
        Locate the period doublings by bisection.
    tol : float
        Bisection tolerance in the swept parameter.

    Returns
    -------
    Bifurcation

    Raises
    ------
    InputError
        ``f`` and ``gamma`` both ranges, a non-increasing range, ``impacts`` < 1,
        ``continuation`` not ``up``/``down``/None, or a bad point.
    """
    from ..core.bounce import STICKING
    from ..core.orbits import orbit_diagram
    from .point import check_point

    fa = np.atleast_1d(np.asarray(f, dtype=float))
    ga = np.atleast_1d(np.asarray(gamma, dtype=float))
    if fa.size > 1 and ga.size > 1:
        raise InputError("f and gamma are not allowed both as ranges: sweep one of them")
    if isinstance(impacts, bool) or int(impacts) != impacts or impacts < 1:
        raise bad_value("impacts", impacts, "an integer >= 1")
    if continuation not in (None, "up", "down"):
        raise bad_value("continuation", continuation, "one of up, down (or none)")
    parameter = "gamma" if ga.size > 1 or fa.size == 1 else "f"
    values = ga if parameter == "gamma" else fa
    fixed = float(fa[0] if parameter == "gamma" else ga[0])
    for x in values:
        check_point(fixed if parameter == "gamma" else x, x if parameter == "gamma" else fixed)
    if values.size > 1 and not np.all(np.diff(values) > 0):
        raise bad_value(parameter, "non-increasing range", "strictly increasing values")
    K, ok = _records(params, parameter, values, fixed)
    order = np.arange(values.size)
    if continuation == "down":
        order = order[::-1].copy()
    from ..core.laws import DRIVE_SINE
    from ..core.record import K_DRIVE

    fourier = None if bool(np.all(K[:, K_DRIVE] == DRIVE_SINE)) else True
    phase, wall, stuck, state, attr, lyap = orbit_diagram(
        K, ok, int(impacts), continuation is not None, order, fourier
    )
    doublings = []
    if locate:
        doublings = period_doublings(params, parameter, values, fixed, attr, state, tol=tol)
    lid = None
    edges = []
    lidc = (wall == 1).any(axis=1)
    if parameter == "gamma" and lidc.any():
        lid = float(values[int(np.argmax(lidc))])
    key = np.where((state == STICKING) & ~lidc, attr, -1)
    for i in range(values.size - 1):
        if key[i] != key[i + 1] and (key[i] > 0 or key[i + 1] > 0):
            lo, hi = float(values[i]), float(values[i + 1])
            if locate and continuation is None:
                lo, hi = _bisect_key(params, parameter, lo, hi, fixed, int(key[i]), tol)
            edges.append(0.5 * (lo + hi))
    return Bifurcation(
        parameter=parameter,
        values=values,
        fixed=fixed,
        phase=phase,
        wall=wall,
        stuck=stuck,
        state=state,
        attractor_period=attr,
        lyapunov=lyap,
        doublings=doublings,
        continuation=continuation,
        lid_line=lid,
        class_edges=edges,
    )
