"""Public API of the bouncing model: one point -> periodicity result or trajectory.

The wrappers validate once, convert the parameters to the kernel's dimensionless form
(phase tau = 2 pi f t; lengths in g / omega^2), call :mod:`wetgranular.core` and wrap the
result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..base.errors import bad_value
from ..core import EVENT_NAMES, REASON_NAMES, STATE_CODES
from ..core.bridge import integrates, rupture_acc
from ..core.record import K_L, K_REST_B, K_REST_L
from .params import Params
from .record import drive_position, kernel_record, point_template

__all__ = [
    "PointResult",
    "orbit_class_of",
    "Trajectory",
    "Event",
    "periodicity",
    "trajectory",
    "kernel_constants",
    "kernel_args",
    "check_point",
]

TWO_PI = 2.0 * math.pi


def check_point(f: Any, gamma: Any) -> tuple[float, float]:
    """Validate a frequency (Hz, > 0) and an acceleration Gamma (>= 0); return floats.

    Examples
    --------
    >>> from wetgranular.base.errors import InputError
    >>> from wetgranular.model.point import check_point
    >>> check_point("60", 20)
    (60.0, 20.0)
    >>> try:
    ...     check_point(-1.0, 20.0)
    ... except InputError as err:
    ...     print(err)
    f=-1.0 is not allowed: a frequency: a number >= 0.001 and <= 10000 (Hz)
    """
    try:
        fv = float(f)
    except (TypeError, ValueError):
        raise bad_value("f", f, "a frequency > 0 Hz") from None
    try:
        gv = float(gamma)
    except (TypeError, ValueError):
        raise bad_value("gamma", gamma, "a number >= 0") from None
    from .params import DRIVE_RANGES, range_help

    fr, gr = DRIVE_RANGES["f"], DRIVE_RANGES["gamma"]
    if not math.isfinite(fv) or not fr["low"] <= fv <= fr["high"]:
        raise bad_value("f", f, "a frequency: " + range_help("f"))
    if not math.isfinite(gv) or not gr["low"] <= gv <= gr["high"]:
        raise bad_value("gamma", gamma, range_help("gamma") + " (0 means no drive)")
    return fv, gv


def kernel_constants(params: Params, f: Any) -> dict[str, Any]:
    """Dimensionless constants of the kernel at frequency ``f`` (Hz; scalar or array).

    Returns
    -------
    dict
        ``n`` (cohesion number), ``L`` = L omega^2/g, ``sc`` = s_c omega^2/g,
        ``kappa`` = (g/omega^2) sqrt(r/V_b)/2, ``instant`` (bool), ``rtol``, ``cap``,
        ``rectol``.

    Examples
    --------
    >>> import wetgranular as wg
    >>> from wetgranular.model.point import kernel_constants
    >>> p = wg.preset("A")
    >>> k = kernel_constants(p, 60.0)
    >>> round(k["n"], 3) == round(p.n, 3), k["instant"]
    (True, False)
    """
    g = params.gravity
    omega2 = (TWO_PI * np.asarray(f, dtype=float)) ** 2
    r = params.bead_diameter / 2.0
    return {
        "n": float(params.n),
        "L": params.L * omega2 / g,
        "sc": params.s_c * omega2 / g,
        "kappa": 0.5 * (g / omega2) * math.sqrt(r / params.V_b),
        "instant": params.rupture == "instant",
        "rtol": float(params.rupture_rtol),
        "cap": int(params.cycle_cap),
        "rectol": float(params.recurrence_tol),
    }


def kernel_args(params: Params, f: Any, gamma: Any) -> tuple[np.ndarray, np.ndarray]:
    """Positional arguments of :func:`wetgranular.core.classify_grid` for flat point arrays.

    Parameters
    ----------
    params : Params
        Parameter set.
    f, gamma : array_like
        Frequencies (Hz) and peak accelerations of the points, equal length.

    Returns
    -------
    tuple
        ``(K, ok)``: one prepared record of kernel constants per point (see
        :mod:`wetgranular.core.record`) and the mask of records that could be prepared.

    Examples
    --------
    >>> import wetgranular as wg
    >>> from wetgranular.model.point import kernel_args
    >>> record, instant = kernel_args(wg.preset("A"), 60.0, 20.0)
    >>> record.shape[0], record.dtype, instant.dtype
    (1, dtype('float64'), dtype('bool'))
    """
    return kernel_record(params, f, gamma)


def orbit_class_of(state: str, lid_contact: bool) -> str | None:
    """Orbit class: ``"II"`` with lid contact, ``"I"`` without, None without detachment.

    Examples
    --------
    >>> orbit_class_of("sticking", True), orbit_class_of("no_detachment", False)
    ('II', None)
    """
    if state == "no_detachment":
        return None
    return "II" if lid_contact else "I"


class OrbitLabels:
    """The labels every orbit result shares (``state``, periods, lid contact, Lyapunov).

    One ``orbit_class`` and one JSON form of the labels for :class:`PointResult`,
    :class:`~wetgranular.model.attractors.Attractor` and the others that carry them.

    Attributes
    ----------
    state : str
        ``no_detachment``, ``sticking``, ``periodic``, ``chaotic`` or ``unresolved`` (no unit;
        see :class:`PointResult`).
    stick_period : int or None
        Vibration cycles between consecutive departures from the bottom after sticking
        (cycles of the fundamental f); None unless ``sticking``.
    attractor_period : int or None
        Period of the asymptotic orbit (cycles of the fundamental f); None without one.
    lid_contact : bool
        Whether the orbit touches the lid.
    lyapunov : float or None
        Finite-time Lyapunov exponent of the impact map (1/cycle, natural log); None when
        not defined.
    orbit_class : str or None
        ``"I"`` (no lid contact) or ``"II"`` (lid contact); None without motion (derived
        from ``state`` and ``lid_contact``).
    """

    @property
    def orbit_class(self) -> str | None:
        """``"I"`` (no lid contact) or ``"II"`` (lid contact); None without motion."""
        return orbit_class_of(self.state, self.lid_contact)

    def labels_dict(self) -> dict[str, Any]:
        """The labels as a JSON-ready dictionary (the first keys of ``to_dict``)."""
        return {
            "state": self.state,
            "stick_period": self.stick_period,
            "attractor_period": self.attractor_period,
            "lid_contact": bool(self.lid_contact),
            "orbit_class": self.orbit_class,
            "lyapunov": self.lyapunov,
        }


@dataclass(frozen=True)
class PointResult(OrbitLabels):
    """Periodicity of the bouncing model at one (f, Gamma) point.

    Attributes
    ----------
    state : str
        ``no_detachment`` (Gamma <= n + 1, or the bridges never break), ``sticking`` (the
        layer sticks to the bottom once per orbit), ``periodic`` (a non-sticking periodic
        orbit of the impact map), ``chaotic`` (no recurrence within the cycle cap; a
        finite-time Lyapunov exponent is given), ``unresolved`` (the orbit could not be
        followed or no Lyapunov estimate exists: see ``reason``).
    stick_period : int or None
        Vibration periods between consecutive departures from the bottom after sticking
        (the original definition; cycles of f); None unless ``sticking``.
    attractor_period : int or None
        Period of the asymptotic orbit (cycles of f); None for ``no_detachment`` and
        ``chaotic``.
    lid_contact : bool
        Whether the orbit touches the lid (class II) or not (class I).
    lyapunov : float or None
        Finite-time Lyapunov exponent of the impact map (1/cycle, natural log); None when
        the orbit is superstable (a stick resets the phase) or there is no motion.
    orbit_class : str or None
        ``"I"`` or ``"II"`` (from ``lid_contact``); None for ``no_detachment``.
    f : float
        Frequency (Hz).
    gamma : float
        Peak acceleration of the container over g (dimensionless, 1).
    n : float
        Cohesion number (1).
    gamma_tilde : float
        f^2 (H - h) / g (1).
    cycles : float
        Vibration cycles simulated (cycles of f).
    gamma_fundamental : float or None
        Peak acceleration of the fundamental term alone, z0 omega^2 / g (1; equals ``gamma``
        for a pure sine; ``gamma`` is the peak of ``|z''|/g`` over a drive period).
    reason : str
        Why an ``unresolved`` point is unresolved: ``rupture_undecided`` (a rupture not decided
        within one drive period), ``flight_too_long`` (no impact within the longest flight
        searched), ``cap_without_lyapunov`` (cycle cap reached without a finite-time Lyapunov
        estimate); empty otherwise.

    Examples
    --------
    >>> import wetgranular as wg
    >>> r = wg.periodicity(wg.preset("A"), 60.0, 20.0)
    >>> r.state, r.stick_period, r.attractor_period, r.lid_contact
    ('sticking', 4, 4, True)
    """

    state: str
    stick_period: int | None
    attractor_period: int | None
    lid_contact: bool
    lyapunov: float | None
    f: float
    gamma: float
    n: float
    gamma_tilde: float
    cycles: float = 0.0
    reason: str = ""
    gamma_fundamental: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (the CLI's ``point --json`` object)."""
        return {
            **self.labels_dict(),
            "n": self.n,
            "gamma_tilde": self.gamma_tilde,
            "f": self.f,
            "gamma": self.gamma,
            "cycles": self.cycles,
            "reason": self.reason,
            "gamma_fundamental": self.gamma
            if self.gamma_fundamental is None
            else self.gamma_fundamental,
        }


def periodicity(params: Params, f: float, gamma: float) -> PointResult:
    """Periodicity and orbit class of the bouncing model at one point.

    Parameters
    ----------
    params : Params
        Parameter set (see :func:`wetgranular.preset`).
    f : float
        Vibration frequency (Hz).
    gamma : float
        Dimensionless peak acceleration Gamma = 4 pi^2 f^2 z0 / g (>= 0).

    Returns
    -------
    PointResult

    Raises
    ------
    InputError
        ``f`` not a frequency > 0 Hz or ``gamma`` not a number >= 0 (or outside the
        ranges of :func:`~wetgranular.model.params.range_help`).

    Examples
    --------
    >>> import wetgranular as wg
    >>> r = wg.periodicity(wg.preset("A", rupture="instant"), 60.0, 10.0)
    >>> r.state, r.stick_period
    ('sticking', 3)
    """
    fv, gv = check_point(f, gamma)
    from ..core.grid import classify_point

    # one compiled call from the parameter set's template: no parallel region, no per-call
    # arrays beyond the record (benchmarks/bench_point_call.py)
    T, peak, g = point_template(params)
    s, sp, ap, lc, ly, cyc, why = classify_point(T, fv, gv, gv if peak == 1.0 else gv / peak, g)
    return PointResult(
        state=STATE_CODES[s],
        stick_period=None if sp < 0 else int(sp),
        attractor_period=None if ap < 0 else int(ap),
        lid_contact=bool(lc),
        lyapunov=None if not math.isfinite(ly) else float(ly),
        f=fv,
        gamma=gv,
        n=float(params.n),
        gamma_tilde=fv**2 * float(T[K_L]) / g,
        cycles=float(cyc),
        reason=REASON_NAMES[why],
        gamma_fundamental=gv / peak,
    )


@dataclass(frozen=True)
class Event:
    """One event of a trajectory.

    Attributes
    ----------
    kind : str
        ``rupture_bottom``/``rupture_lid`` (bridges start to stretch), ``flight`` (bridges
        broke, free flight starts), ``impact_bottom``/``impact_lid``, ``stick_bottom``/
        ``stick_lid``, ``fail_bottom``/``fail_lid`` (rupture failed, back on the wall),
        ``chatter_bottom``/``chatter_lid`` (restitution e > 0: the end of the summed series of
        ever smaller bounces after an impact; the particle then rests on the wall).
    time : float
        Time since the start of cycle 0 (s).
    phase : float
        Drive phase 2 pi f t mod 2 pi (rad).
    velocity : float
        Particle velocity in the lab frame (m/s).
    position : float
        Particle position in the lab frame, relative to the bottom's rest position (m).

    Examples
    --------
    >>> import wetgranular as wg
    >>> tr = wg.trajectory(wg.preset("A"), 60.0, 20.0, cycles=4)
    >>> [e.kind for e in tr.events[:4]]
    ['rupture_bottom', 'flight', 'impact_lid', 'stick_lid']
    """

    kind: str
    time: float
    phase: float
    velocity: float
    position: float


@dataclass(frozen=True)
class Trajectory:
    """Time series of the particle, the bottom and the lid, plus the event list.

    Attributes
    ----------
    t : ndarray
        Time (s).
    z, bottom, lid : ndarray
        Positions of particle, bottom and lid in the lab frame, relative to the bottom's
        rest position (m).
    events : list of Event
        Ruptures, flights, impacts and sticks in time order (see :class:`Event`).
    f : float
        Frequency (Hz).
    gamma : float
        Peak acceleration over g (1).
    params : Params
        The parameter set simulated.

    Examples
    --------
    >>> import wetgranular as wg
    >>> tr = wg.trajectory(wg.preset("A"), 60.0, 20.0, cycles=8)
    >>> tr.t.shape == tr.z.shape == tr.bottom.shape == tr.lid.shape
    True
    >>> bool((tr.z >= tr.bottom - 1e-12).all() and (tr.z <= tr.lid + 1e-12).all())
    True
    >>> tr.stick_intervals()[0][0]
    'lid'
    """

    t: np.ndarray
    z: np.ndarray
    bottom: np.ndarray
    lid: np.ndarray
    events: list[Event] = field(default_factory=list)
    f: float = 0.0
    gamma: float = 0.0
    params: Params | None = None

    def __repr__(self) -> str:
        span = float(self.t[-1] - self.t[0]) if len(self.t) else 0.0
        return (
            f"Trajectory(f={self.f:.6g} Hz, gamma={self.gamma:.6g}, {len(self.t)} samples over "
            f"{span:.4g} s, {len(self.events)} events)"
        )

    @property
    def periods(self) -> np.ndarray:
        """Time in vibration periods, t f."""
        return self.t * self.f

    def stick_intervals(self) -> list[tuple[str, float, float]]:
        """(wall, t_start, t_end) of every interval spent stuck on a wall (s)."""
        out = []
        start: tuple[str, float] | None = None
        for ev in self.events:
            if ev.kind in ("stick_bottom", "fail_bottom", "stick_lid", "fail_lid"):
                start = (ev.kind.split("_")[1], ev.time)
            elif ev.kind.startswith("rupture_") and start is not None:
                out.append((start[0], start[1], ev.time))
                start = None
        if start is not None:
            out.append((start[0], start[1], float(self.t[-1])))
        return out


def trajectory(
    params: Params, f: float, gamma: float, cycles: float = 6, *, samples_per_cycle: int = 400
) -> Trajectory:
    """Trajectory of the bouncing model from the first departure, for ``cycles`` periods.

    Parameters
    ----------
    params : Params
        Parameter set.
    f : float
        Frequency (Hz).
    gamma : float
        Peak acceleration Gamma (>= 0).
    cycles : float
        Number of vibration periods to follow (> 0).
    samples_per_cycle : int
        Time samples per period of the returned series.

    Returns
    -------
    Trajectory

    Raises
    ------
    InputError
        A bad ``f`` or ``gamma`` (as :func:`periodicity`), or ``cycles`` not in (0, 10000].

    Examples
    --------
    >>> import wetgranular as wg
    >>> tr = wg.trajectory(wg.preset("A"), 60.0, 20.0, cycles=8)
    >>> round(float(tr.periods[-1] - tr.periods[0]), 6)
    8.0
    >>> sorted({e.kind for e in tr.events})  # doctest: +NORMALIZE_WHITESPACE
    ['flight', 'impact_bottom', 'impact_lid', 'rupture_bottom', 'rupture_lid',
     'stick_bottom', 'stick_lid']
    """
    from scipy.integrate import solve_ivp

    fv, gv = check_point(f, gamma)
    try:
        cyc = float(cycles)
    except (TypeError, ValueError):
        raise bad_value("cycles", cycles, "a number of periods > 0") from None
    if not math.isfinite(cyc) or cyc <= 0 or cyc > 10000:
        raise bad_value("cycles", cycles, "a number of periods in (0, 10000]")
    K, _ = kernel_record(params, fv, gv)
    k = K[0]
    L = float(k[K_L])
    from ..core.bounce import STUCK, simulate_events_c
    from ..core.drive import head
    from ..core.drive import velocity as wall_velocity
    from ..core.laws import DRIVE_SINE
    from ..core.record import K_DRIVE

    # the record goes down the kernel only for a non-sine drive: a sine trajectory compiles
    # the sine branch alone (half the first call after an install)
    kt = None if k[K_DRIVE] == DRIVE_SINE else k
    kinds, taus, zs, vs = simulate_events_c(head(k), kt, STUCK, 0, 0.0, 0.0, 0.0, cyc, 100000)
    omega = TWO_PI * fv
    ls = params.gravity / omega**2  # length scale (m)
    vsc = params.gravity / omega  # velocity scale (m/s)
    tau = np.linspace(0.0, cyc * TWO_PI, int(samples_per_cycle * cyc) + 1)
    bottom = drive_position(k, tau)
    zt = bottom.copy()  # stuck on the bottom before the first departure
    bridged = bool(integrates(k))  # rupture segments follow the bridge force
    bouncy = bool(k[K_REST_B] > 0.0 or k[K_REST_L] > 0.0)  # ruptures may start with a rate
    # piecewise evaluation between events
    for i in range(len(kinds)):
        t_a = taus[i]
        t_b = taus[i + 1] if i + 1 < len(kinds) else tau[-1] + 1.0
        sel = (tau >= t_a) & (tau < t_b)
        if not sel.any():
            continue
        kind = EVENT_NAMES[kinds[i]]
        if kind == "flight":
            d = tau[sel] - t_a
            zt[sel] = zs[i] + vs[i] * d - 0.5 * d * d
        elif kind in ("rupture_bottom", "rupture_lid") and bridged:
            sig = 1.0 if kind == "rupture_bottom" else -1.0
            lid_off = 0.0 if sig > 0 else L

            def rhs(t, y, sig=sig):
                return [y[1], rupture_acc(t, y[0], sig, k)]

            t_end = max(t_b, t_a + 1e-12)
            u0 = 0.0
            if bouncy:  # after a rebound: the rebound's gap rate
                u0 = max(0.0, sig * (vs[i] - float(wall_velocity(t_a, k))))
            sol = solve_ivp(
                rhs, (t_a, t_end), [0.0, u0], dense_output=True, rtol=1e-10, atol=1e-14
            )
            s = np.clip(sol.sol(tau[sel])[0], 0.0, None)
            zt[sel] = bottom[sel] + lid_off + sig * s
        elif kind in ("stick_lid", "fail_lid", "impact_lid", "rupture_lid", "chatter_lid"):
            zt[sel] = bottom[sel] + L
        else:
            zt[sel] = bottom[sel]
    events = [
        Event(
            kind=EVENT_NAMES[kinds[i]],
            time=float(taus[i] / omega),
            phase=float(taus[i] % TWO_PI),
            velocity=float(vs[i] * vsc),
            position=float(zs[i] * ls),
        )
        for i in range(len(kinds))
    ]
    return Trajectory(
        t=tau / omega,
        z=zt * ls,
        bottom=bottom * ls,
        lid=(bottom + L) * ls,
        events=events,
        f=fv,
        gamma=gv,
        params=params,
    )
