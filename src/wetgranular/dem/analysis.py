"""What a DEM trajectory says, in the model's terms: phases, stick periodicity, class, spread.

Definitions (:doc:`/guide/dem` gives the reasons):

* A wall **holds** the layer while the normal force between them exceeds ``free`` x m g in
  magnitude (compressive, or tensile through the liquid bridges); the layer is **free** of
  it once that force has stayed below ``free`` m g for ``quiet`` cycles.  A force, not a
  contact count: the layer lands dilated and tilted, a few stray beads stay behind on a wall,
  and neither must count as "on the wall".
* Events: ``flight_<wall>`` (held -> free, the model's ``flight``), ``impact_<wall>``
  (free -> a compressive force above ``on`` m g), ``depart_<wall>`` (the model's
  ``rupture_<wall>``: the last moment before the flight at which the centre of mass was
  s_c closer to the wall than at the flight, since the model's rupture runs from s = 0 to
  s = s_c; the impact itself if it never was).
* **Periodicity**: flights from the bottom shorter than ``min_flight`` cycles are rattling and
  ignored; the period P is the integer number of cycles after which the flight times recur,
  u_(k+m) - u_k = P, for the smallest m (1-4) for which at least 75 % of the sums of m
  consecutive intervals lie within ``tol`` cycles of one integer (the DEM's orbits jitter
  by a tenth of a cycle, the model's do not).  It equals the model's stick periodicity
  for sticking orbits (one departure per orbit) and its attractor period otherwise.  The
  orbit is **sticking** if the layer stays on the bottom at least ``min_stick`` cycles from
  every impact to the next departure.  No flight: ``no_detachment``; no recurrence:
  ``irregular``.
* **Class**: II if the layer hits the lid in the analysis window, else I.
* **Spread**: the standard deviation of the bead heights (minus its rest value) and the
  spread of the centre-of-mass heights of the lateral patches (bending, splitting: kinks).

Examples
--------
>>> import numpy as np
>>> from wetgranular.dem.analysis import synthetic, analyse
>>> tr = synthetic(f=50.0, period=2, cycles=12, lid=False)
>>> a = analyse(tr)
>>> a.state, a.stick_period, a.attractor_period, a.orbit_class
('sticking', 2, 2, 'I')
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..base.errors import InputError, bad_value
from ..model.point import orbit_class_of

__all__ = [
    "DemTrajectory",
    "align_model",
    "DemAnalysis",
    "analyse",
    "detect_events",
    "model_events",
    "phase_stats",
    "period_evidence",
    "describe_period",
    "synthetic",
    "EVENT_KINDS",
]

TWO_PI = 2.0 * math.pi
EVENT_KINDS = (
    "depart_bottom",
    "flight_bottom",
    "impact_bottom",
    "depart_lid",
    "flight_lid",
    "impact_lid",
)
_SERIES = (
    "t",
    "bottom",
    "lid",
    "com",
    "com_v",
    "force_bottom",
    "force_lid",
    "bridges_bottom",
    "contacts_bottom",
    "bridges_lid",
    "contacts_lid",
    "z_std",
    "z_min",
    "z_max",
)


@dataclass
class DemTrajectory:
    """Sampled time series of a DEM run (SI units, lab frame, z up).

    Attributes
    ----------
    t : ndarray
        Drive time (s): the drive phase is 2 pi f t.
    bottom, lid : ndarray
        Displacement of the bottom's top face and of the lid's lower face from rest (m).
    com : ndarray
        Centre-of-mass height of the beads above the bottom's rest position (m).
    com_v : ndarray
        Centre-of-mass velocity (m/s).
    force_bottom, force_lid : ndarray
        Normal force of the beads on the bottom and on the lid (N), compressive positive,
        bridges pulling negative.
    bridges_bottom, contacts_bottom, bridges_lid, contacts_lid : ndarray
        Liquid bridges (touching or stretched) and touching contacts with each wall.
    z_std : ndarray
        Standard deviation of the bead heights (m).
    z_min, z_max : ndarray
        Lowest and highest bead surface above the bottom's rest position (m).
    patch_com : ndarray
        Centre-of-mass height of each lateral patch (samples x P x P, m).
    meta : dict
        ``mass`` (kg), ``com_rest`` (centre of mass above the bottom at rest, m), ``h``
        (settled thickness, m), ``cell_side`` (m), ``H`` (m), ``beads``, ``f`` (Hz), ...
    """

    t: np.ndarray
    bottom: np.ndarray
    lid: np.ndarray
    com: np.ndarray
    com_v: np.ndarray
    force_bottom: np.ndarray
    force_lid: np.ndarray
    bridges_bottom: np.ndarray
    contacts_bottom: np.ndarray
    bridges_lid: np.ndarray
    contacts_lid: np.ndarray
    z_std: np.ndarray
    z_min: np.ndarray
    z_max: np.ndarray
    patch_com: np.ndarray
    meta: dict = field(default_factory=dict)

    @classmethod
    def load(cls, path: Any) -> DemTrajectory:
        """Read the ``.npz`` a DEM run wrote.

        Raises
        ------
        InputError
            ``trajectory='PATH' is not allowed: not a DEM trajectory (...)`` for a file that
            is not one (garbage, a folder, missing arrays), instead of a traceback.
        """
        import zipfile

        try:
            with np.load(path, allow_pickle=False) as d:
                kw = {k: np.asarray(d[k], dtype=float) for k in _SERIES}
                kw["patch_com"] = np.asarray(d["patch_com"], dtype=float)
                meta = json.loads(str(d["meta_json"]))
            if not isinstance(meta, dict):
                raise ValueError("its meta_json is not an object")
        except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile) as exc:
            why = getattr(exc, "strerror", None) or str(exc).split("\n")[0][:120]
            raise InputError(
                f"trajectory={str(path)!r} is not allowed: not a DEM trajectory ({why}); "
                "remove it and rerun"
            ) from None
        return cls(**kw, meta=meta)

    @property
    def f(self) -> float:
        """Drive frequency (Hz)."""
        return float(self.meta["f"])

    @property
    def cycles(self) -> np.ndarray:
        """Time in drive cycles, f t."""
        return self.t * self.f

    @property
    def gap(self) -> np.ndarray:
        """Centre of mass above its rest height relative to the bottom (m): the model's s."""
        return self.com - self.bottom - float(self.meta["com_rest"])


def _crossing(t: np.ndarray, y: np.ndarray, i: int, level: float) -> float:
    """Time where y crosses ``level`` between samples i-1 and i (linear interpolation)."""
    y0, y1 = y[i - 1], y[i]
    if y1 == y0:
        return float(t[i])
    u = (level - y0) / (y1 - y0)
    return float(t[i - 1] + min(max(u, 0.0), 1.0) * (t[i] - t[i - 1]))


def detect_events(
    tr: DemTrajectory,
    *,
    free: float = 0.2,
    on: float = 0.5,
    quiet: float = 0.03,
    s_c: float | None = None,
) -> list[tuple[str, float]]:
    """Wall events of a trajectory as (kind, time in s), in time order.

    A wall holds the layer while the normal force between them exceeds ``free`` m g in
    magnitude (compressive or, through the bridges, tensile); the layer is free of it once
    the force stays below that for ``quiet`` cycles and the centre of mass then moves more
    than ``s_c`` away from the wall before it comes back (``flight_<wall>``, timed at the first
    quiet sample), and hits it again when the compressive force exceeds ``on`` m g
    (``impact_<wall>``, interpolated).  ``depart_<wall>`` (the contacts open and the bridges
    start to stretch: the model's rupture) is the last moment before the flight at which the
    centre of mass was ``s_c`` closer to that wall than when the flight began (the model's
    rupture runs from s = 0 to s = s_c), or the impact itself if it never was.

    Parameters
    ----------
    tr : DemTrajectory
    free, on : float
        Force thresholds in units of the layer's weight m g (0 < free <= on).
    quiet : float
        Cycles the force must stay below ``free`` for a flight.
    s_c : float, optional
        Rupture distance (m); default ``tr.meta['s_c']`` (or one tenth of a bead diameter
        for trajectories without it).
    """
    if not (0.0 < free <= on):
        raise bad_value("free", free, f"a force fraction with 0 < free <= on={on}")
    mg = float(tr.meta["mass"]) * float(tr.meta.get("gravity", 9.81))
    if s_c is None:
        s_c = float(tr.meta.get("s_c", 0.1 * tr.meta.get("d", 7.8e-4)))
    dtc = float(np.median(np.diff(tr.cycles))) if tr.t.size > 1 else 1.0
    n_quiet = max(2, int(math.ceil(quiet / dtc)))
    events: list[tuple[str, float]] = []
    for wall in ("bottom", "lid"):
        F = getattr(tr, f"force_{wall}") / mg
        dist = tr.com - tr.bottom if wall == "bottom" else tr.lid - tr.com
        held = wall == "bottom" or F[0] > on
        last_impact = 0
        run = 0
        for i in range(1, len(tr.t)):
            if held:
                run = run + 1 if abs(F[i]) < free else 0
                if run >= n_quiet:
                    i_fl = i - run + 1
                    # a flight separates the layer from the wall by more than the rupture
                    # distance before it comes back: a force that only passes through zero
                    # (the container's acceleration near -g at a low Gamma) is no flight
                    k = i
                    while k + 1 < len(tr.t) and F[k + 1] <= on:
                        k += 1
                    if np.max(dist[i_fl : k + 1]) - np.min(dist[last_impact : i_fl + 1]) < s_c:
                        run = 0
                        continue
                    held = False
                    run = 0
                    target = dist[i_fl] - s_c + 1e-6 * s_c  # rounding of synthetic data
                    j = i_fl
                    while j > last_impact and dist[j] > target:
                        j -= 1
                    t_dep = (
                        _crossing(tr.t, dist, j + 1, target)
                        if j > last_impact
                        else float(tr.t[last_impact])
                    )
                    events.append((f"depart_{wall}", t_dep))
                    events.append((f"flight_{wall}", float(tr.t[i_fl])))
            elif F[i] > on:
                held = True
                last_impact = i
                events.append((f"impact_{wall}", _crossing(tr.t, F, i, on)))
    events.sort(key=lambda e: e[1])
    return events


def phase_stats(times: np.ndarray, f: float) -> tuple[float | None, float | None]:
    """Circular mean (rad, in [0, 2 pi)) and circular spread (rad) of event phases."""
    times = np.asarray(times, dtype=float)
    if times.size == 0:
        return None, None
    z = np.exp(1j * TWO_PI * f * times).mean()
    mean = float(np.angle(z) % TWO_PI)
    r = min(abs(z), 1.0)
    spread = float(math.sqrt(-2.0 * math.log(r))) if r > 0 else math.inf
    return mean, spread


def _recurrence(
    u: np.ndarray, tol: float, max_m: int = 4, share: float = 0.75
) -> tuple[int, int, float] | None:
    """(P, m, share) of the recurrence of departure times ``u`` (cycles), or None.

    The smallest m (flights per orbit, 1 to ``max_m``) such that at least ``share`` of the
    sums of m consecutive intervals lie within ``tol`` of one integer P >= 1 (the most
    common one); the returned share is the fraction of those sums that do.
    """
    iv = np.diff(np.asarray(u, dtype=float))
    for m in range(1, max_m + 1):
        if iv.size < m:
            break
        sums = np.convolve(iv, np.ones(m), mode="valid")
        cand = np.round(sums).astype(int)
        cand = cand[cand >= 1]
        if cand.size == 0:
            continue
        p = int(np.bincount(cand).argmax())
        got = float(np.mean(np.abs(sums - p) <= tol))
        if got >= share:
            return p, m, got
    return None


def _period(u: np.ndarray, tol: float, max_m: int = 4, share: float = 0.75) -> int | None:
    """Period (cycles) of departure times ``u`` (cycles), robust to the DEM's jitter.

    The P of :func:`_recurrence`, or None.
    """
    rec = _recurrence(u, tol, max_m, share)
    return None if rec is None else rec[0]


#: Whole orbits a period must be seen recurring for before it is stated at all (fewer:
#: ``too_short``), and for a ``high`` confidence (with :data:`HIGH_SHARE` of the recurrences
#: within the tolerance).
MIN_PERIODS = 3
HIGH_PERIODS = 5
HIGH_SHARE = 0.9


def period_evidence(
    u: np.ndarray,
    tol: float = 0.25,
    *,
    max_m: int = 4,
    share: float = 0.75,
) -> dict[str, Any]:
    """How well a run shows the period of its departure times: P, orbits seen, confidence.

    Parameters
    ----------
    u : ndarray
        Departure (flight) times in drive cycles, in the analysed window.
    tol : float
        Tolerance (cycles) of a recurrence.
    max_m, share : int, float
        As in the recurrence search: up to ``max_m`` flights per orbit, ``share`` of the
        sums of m intervals within ``tol`` of P.

    Returns
    -------
    dict
        ``attractor_period`` (P or None), ``flights_per_period`` (m), ``periods_seen``
        (consecutive, non-overlapping orbits of m flights that took P cycles within ``tol``),
        ``period_share`` (fraction of all m-flight sums within ``tol`` of P) and
        ``period_confidence``: ``high`` (>= :data:`HIGH_PERIODS` orbits seen, share >=
        :data:`HIGH_SHARE`), ``low`` (>= :data:`MIN_PERIODS` orbits seen), ``too_short``
        (a run too short to tell: fewer orbits, or, without a period, too few flights for
        :data:`MIN_PERIODS` orbits of ``max_m`` flights).

    Examples
    --------
    >>> import numpy as np
    >>> period_evidence(np.arange(8) * 2.0)["periods_seen"]
    7
    >>> period_evidence(np.array([0.0, 3.0, 6.0]))["period_confidence"]
    'too_short'
    """
    u = np.asarray(u, dtype=float)
    rec = _recurrence(u, tol, max_m, share) if u.size >= 3 else None
    if rec is None:
        # an irregular verdict needs room for MIN_PERIODS orbits of max_m flights each
        enough = u.size > MIN_PERIODS * max_m
        return {
            "attractor_period": None,
            "flights_per_period": None,
            "periods_seen": 0,
            "period_share": None,
            "period_confidence": "low" if enough else "too_short",
        }
    p, m, got = rec
    seen = sum(abs(u[k + m] - u[k] - p) <= tol for k in range(0, u.size - m, m))
    if seen >= HIGH_PERIODS and got >= HIGH_SHARE:
        conf = "high"
    elif seen >= MIN_PERIODS:
        conf = "low"
    else:
        conf = "too_short"
    return {
        "attractor_period": p,
        "flights_per_period": m,
        "periods_seen": int(seen),
        "period_share": got,
        "period_confidence": conf,
    }


def describe_period(period: int | None, seen: int, confidence: str | None) -> str:
    """The period as a phrase with its evidence, e.g. ``"3 (seen 6 times, high)"``.

    Examples
    --------
    >>> describe_period(3, 6, "high")
    '3 (seen 6 times, high)'
    >>> describe_period(6, 1, "too_short")
    '6? (seen once: run too short to tell)'
    >>> describe_period(None, 0, "too_short")
    'none (run too short to tell)'
    """
    if confidence == "too_short":
        if period is None:
            return "none (run too short to tell)"
        times = "once" if seen == 1 else f"{seen} times"
        return f"{period}? (seen {times}: run too short to tell)"
    if period is None:
        return "none"
    times = "once" if seen == 1 else f"{seen} times"
    return f"{period} (seen {times}, {confidence})"


@dataclass(frozen=True)
class DemAnalysis:
    """The DEM run in the model's terms (see the module docstring for the definitions).

    Attributes
    ----------
    state : str
        ``no_detachment``, ``sticking``, ``periodic`` (non-sticking) or ``irregular``.
    attractor_period : int or None
        Period of the orbit in drive cycles (the flight times recur after it), None for
        ``no_detachment`` and ``irregular``; :attr:`stick_period` for sticking orbits.
    periods_seen : int
        Consecutive orbits of ``attractor_period`` cycles seen in the window
        (:func:`period_evidence`).
    period_confidence : str or None
        ``high``, ``low`` or ``too_short`` (a run too short to tell); None without
        detachment.
    period_share : float or None
        Fraction of the orbits that recurred within the tolerance.
    lid_contact : bool
        Whether the layer hit the lid in the analysis window (class II).
    phases : dict
        For each event kind: circular mean phase (rad) in the window, or None.
    spreads : dict
        For each event kind: circular spread of its phases (rad), or None.
    n_ref : float
        Bead-bottom contacts at rest.
    height_spread : float
        Mean over the window of the bead-height standard deviation minus its rest value (m).
    patch_spread : float
        Largest spread (max - min) of the lateral patches' centre-of-mass heights in the
        window (m): a bending or splitting layer.
    window : tuple of float
        First and last drive cycle analysed.
    events : list of (str, float)
        All events (kind, time s).
    """

    state: str
    attractor_period: int | None
    lid_contact: bool
    phases: dict
    spreads: dict
    n_ref: float
    height_spread: float
    patch_spread: float
    window: tuple[float, float]
    events: list = field(default_factory=list, repr=False)
    periods_seen: int = 0
    period_confidence: str | None = None
    period_share: float | None = None

    @property
    def orbit_class(self) -> str | None:
        """``"I"``, ``"II"``, or None without detachment."""
        return orbit_class_of(self.state, self.lid_contact)

    @property
    def stick_period(self) -> int | None:
        """Drive cycles between departures after sticking (None unless ``sticking``)."""
        return self.attractor_period if self.state == "sticking" else None

    @property
    def period(self) -> int | None:
        """The old name of :attr:`attractor_period` (kept for one release)."""
        return self.attractor_period

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary.

        The keys of the model's results (``orbit_class``, ``stick_period``,
        ``attractor_period``, ``lid_contact``); ``period`` and ``class`` repeat
        ``attractor_period`` and ``orbit_class`` under their old names for one release.
        """
        return {
            "state": self.state,
            "stick_period": self.stick_period,
            "attractor_period": self.attractor_period,
            "orbit_class": self.orbit_class,
            "lid_contact": bool(self.lid_contact),
            "periods_seen": int(self.periods_seen),
            "period_confidence": self.period_confidence,
            "period_share": self.period_share,
            "period_text": describe_period(
                self.attractor_period, self.periods_seen, self.period_confidence
            )
            if self.period_confidence is not None
            else "",
            "period": self.attractor_period,  # old name, removed in the next release
            "class": self.orbit_class,  # old name, removed in the next release
            "phases": self.phases,
            "spreads": self.spreads,
            "n_ref": self.n_ref,
            "height_spread": self.height_spread,
            "patch_spread": self.patch_spread,
            "window": list(self.window),
        }


def analyse(
    tr: DemTrajectory,
    *,
    skip: float | None = None,
    tol: float = 0.25,
    min_stick: float = 0.03,
    min_flight: float = 0.1,
    free: float = 0.2,
    on: float = 0.5,
) -> DemAnalysis:
    """Periodicity, class, event phases and spread of a DEM trajectory.

    Parameters
    ----------
    tr : DemTrajectory
    skip : float, optional
        Drive cycles of transient left out (default: a third of the run, at least 1 cycle
        for runs longer than 3).
    tol : float
        Tolerance (cycles) of the departure recurrence (the DEM's orbits jitter).
    min_flight : float
        Flights shorter than this (cycles) are rattling, not a departure of the layer.
    min_stick : float
        Minimal time on the bottom (cycles) before a departure for a sticking orbit.
    free, on : float
        Force thresholds (in m g), see :func:`detect_events`.

    Returns
    -------
    DemAnalysis
    """
    u_all = tr.cycles
    total = float(u_all[-1] - u_all[0])
    if skip is None:
        skip = max(1.0, total / 3.0) if total > 3.0 else total / 3.0
    if not (0.0 <= skip < total):
        raise bad_value("skip", skip, f"a number of cycles in [0, {total:g})")
    start = float(u_all[0]) + skip
    events = detect_events(tr, free=free, on=on)
    f = tr.f
    win = [(k, t) for k, t in events if t * f >= start]
    phases, spreads = {}, {}
    for kind in EVENT_KINDS:
        m, s = phase_stats(np.array([t for k, t in win if k == kind]), f)
        phases[kind], spreads[kind] = m, s
    # flights from the bottom that last (free until the next impact) >= min_flight cycles
    dep_l = []
    for i, (k, t) in enumerate(win):
        if k != "flight_bottom":
            continue
        t_next = next((t2 for k2, t2 in win[i + 1 :] if k2 == "impact_bottom"), None)
        if t_next is None or (t_next - t) * f >= min_flight:
            dep_l.append(t * f)
    dep = np.array(dep_l)
    lid_contact = any(k == "impact_lid" for k, _ in win)
    evidence = {"periods_seen": 0, "period_confidence": None, "period_share": None}
    if dep.size == 0:
        state, period = "no_detachment", None
    else:
        ev = period_evidence(dep, tol)
        period = ev["attractor_period"]
        evidence = {k: ev[k] for k in evidence}
        # sticking: on the bottom >= min_stick cycles from each impact to the next departure
        sticking = True
        for td in dep:
            before = [(k, t * f) for k, t in events if t * f < td]
            t_dep = next((u for k, u in reversed(before) if k == "depart_bottom"), None)
            t_imp = next((u for k, u in reversed(before) if k == "impact_bottom"), None)
            if t_dep is not None and t_imp is not None and t_dep - t_imp < min_stick:
                sticking = False
        if period is None:
            state = "irregular"
        else:
            state = "sticking" if sticking else "periodic"
    sel = u_all >= start
    rest_std = float(tr.z_std[0])
    hs = float(np.mean(tr.z_std[sel]) - rest_std)
    pc = tr.patch_com.reshape(tr.patch_com.shape[0], -1)[sel]
    ps = float(np.nanmax(np.nanmax(pc, axis=1) - np.nanmin(pc, axis=1))) if pc.size else 0.0
    return DemAnalysis(
        state=state,
        attractor_period=period,
        lid_contact=bool(lid_contact),
        phases=phases,
        spreads=spreads,
        n_ref=float(tr.contacts_bottom[0]),
        height_spread=hs,
        patch_spread=ps,
        window=(start, float(u_all[-1])),
        events=events,
        **evidence,
    )


def model_events(traj) -> list[tuple[str, float]]:
    """The model trajectory's events renamed like the DEM's (kind, time s).

    ``rupture_<wall>`` -> ``depart_<wall>``, ``flight`` -> ``flight_<wall>`` of the wall
    the preceding rupture left, ``impact_<wall>`` as it is (failed ruptures are dropped: the
    DEM analysis sees them as no flight).
    """
    out = []
    last = "bottom"
    for ev in traj.events:
        if ev.kind.startswith("rupture_"):
            last = ev.kind.split("_")[1]
            out.append((f"depart_{last}", ev.time))
        elif ev.kind == "flight":
            out.append((f"flight_{last}", ev.time))
        elif ev.kind.startswith("impact_"):
            out.append((ev.kind, ev.time))
    return out


def synthetic(
    *,
    f: float,
    period: int,
    cycles: float,
    lid: bool,
    samples_per_cycle: int = 100,
    depart_phase: float = 0.2,
    flight_after: float = 0.08,
    impact_after: float | None = None,
    stray: float = 0.05,
    s_c: float = 1e-4,
) -> DemTrajectory:
    """A synthetic trajectory with a known periodic orbit (for tests and examples).

    The layer leaves the bottom every ``period`` cycles at ``depart_phase`` (fraction of a
    cycle): its centre of mass rises by ``s_c`` while the bridges pull (tensile force m g)
    until the flight ``flight_after`` cycles later, hits the lid half way through the flight
    if ``lid`` (0.1 cycle on it), and lands ``impact_after`` cycles after the departure
    (default: period - 0.3).  A residual force of ``stray`` m g (beads left on the bottom)
    stays during the flight and must not count as contact.
    """
    if impact_after is None:
        impact_after = period - 0.3
    n = int(round(cycles * samples_per_cycle)) + 1
    u = np.arange(n) / samples_per_cycle
    t = u / f
    mg = 1e-3
    fb = np.full(n, mg)
    fl = np.zeros(n)
    ph = (u - depart_phase) % period
    started = u >= depart_phase
    rupt = started & (ph < flight_after)
    fly = started & (ph >= flight_after) & (ph < impact_after)
    fb[rupt] = -mg
    fb[fly] = stray * mg
    gap = np.zeros(n)
    gap[rupt] = s_c * ph[rupt] / flight_after
    span = impact_after - flight_after
    x = (ph[fly] - flight_after) / span
    gap[fly] = s_c + 4e-3 * x * (1.0 - x) - s_c * x
    if lid:
        mid = flight_after + 0.5 * span
        on_lid = fly & (ph >= mid) & (ph < mid + 0.1)
        fl[on_lid] = 2.0 * mg
        fb[on_lid] = 0.0
    zb = 1e-3 * np.sin(TWO_PI * u)
    zeros = np.zeros(n)
    nb = np.where(fb > 0.5 * mg, 40.0, 0.0)
    return DemTrajectory(
        t=t,
        bottom=zb,
        lid=zb + 5e-3,
        com=zb + gap + 1e-3,
        com_v=zeros.copy(),
        force_bottom=fb,
        force_lid=fl,
        bridges_bottom=nb,
        contacts_bottom=nb,
        bridges_lid=zeros.copy(),
        contacts_lid=zeros.copy(),
        z_std=np.full(n, 1e-3),
        z_min=zeros.copy(),
        z_max=zeros.copy(),
        patch_com=np.zeros((n, 2, 2)),
        meta={
            "f": f,
            "com_rest": 1e-3,
            "mass": mg / 9.81,
            "gravity": 9.81,
            "h": 3e-3,
            "cell_side": 5e-3,
            "s_c": s_c,
        },
    )


def align_model(params: Any, dem_tr, period: int | None):
    """The model trajectory shifted by the whole cycles that best match the DEM's.

    Returns
    -------
    (t, z_model, shift) : ndarray, ndarray, int
        Model layer position (m, lab frame) at the DEM sample times, and the shift in cycles.
    """
    from ..model.point import trajectory

    f = dem_tr.f
    gamma = float(dem_tr.meta.get("gamma", 0.0))
    p = int(period or 1)
    n_cyc = float(math.ceil(dem_tr.cycles[-1]) + p + 1)
    mt = trajectory(params, f, gamma, n_cyc)
    z_dem = dem_tr.com - float(dem_tr.meta["com_rest"])
    sel = dem_tr.cycles >= dem_tr.cycles[-1] / 3.0
    best = (math.inf, 0, None)
    for k in range(p):
        zm = np.interp(dem_tr.t + k / f, mt.t, mt.z)
        err = float(np.mean(np.abs(zm[sel] - z_dem[sel])))
        if err < best[0]:
            best = (err, k, zm)
    return dem_tr.t, best[2], best[1]
