"""The event-driven single-particle bouncing model and its orbit classification (numba).

Dimensionless units throughout: phase tau = omega t (rad, omega = 2 pi f of the fundamental),
lengths in g/omega^2, velocities in g/omega.  The bottom sits at z_c(tau) (the drive piece,
:mod:`~wetgranular.core.drive`; Gamma sin(tau) for the sine), the lid at z_c(tau) + L.  Every
function takes the record ``k`` of kernel constants (:mod:`~wetgranular.core.record`)
instead of loose scalars.

The motion is a sequence of events produced by :func:`step` from a mode:

======================  ===============================================================
mode                    next event
======================  ===============================================================
STUCK on wall w         rupture from w at the next start of w's release window
RUPTURE from wall w     ``flight`` (bridges broke) or ``fail_w`` (back on the wall)
FLIGHT                  ``impact_bottom`` / ``impact_lid`` (first crossing, see flight.py)
AFTER_IMPACT on w       rupture from w at once if inside w's release window, else stick_w
REBOUND from w          (restitution e > 0 only, :mod:`.impact`) chatter_w (the summed
                        series of ever smaller bounces ends; then as AFTER_IMPACT), or
                        rupture_w with the rebound's gap rate (bridges act), or flight
======================  ===============================================================

With a restitution e > 0 at a wall (:mod:`.impact`) an impact there leaves the particle in
REBOUND with the rebound velocity (the event's velocity), and a rupture that brings it back to
the wall with a nonzero gap rate is an impact too (instead of ``fail_w``).  With e = 0 at both
walls none of this code runs: the event sequence is the original one, bit for bit.

Release windows (:mod:`~wetgranular.core.drive`): bottom z_c'' <= -(n + 1), lid z_c'' >= n - 1
(for the sine: Gamma sin(tau) >= n + 1 and Gamma sin(tau) <= 1 - n); a drive may have several per
period.  Phases are folded modulo the drive period ``K_PERIOD`` (2 pi for a sine); periods are
counted in cycles of the fundamental.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit, jit_inline
from .bridge import bridge_energy, integrates
from .drive import (
    has_window_c,
    head,
    in_window_c,
    next_start_after_c,
    next_start_c,
    position_c,
    velocity_c,
)
from .flight import first_impact_c
from .impact import chatter_end, floquet_log, rebound, restitution_c, restitutive
from .laws import DRIVE_SINE
from .record import (
    K_AMP,
    K_CAP,
    K_DRIVE,
    K_GAMMA,
    K_L,
    K_N,
    K_NWIN_B,
    K_PERIOD,
    K_RECTOL,
    K_RTOL,
    K_SINFL,
    K_WIN_B,
)
from .rupture import rupture_c

__all__ = [
    "classify",
    "classify_from",
    "simulate_events",
    "simulate_events_from",
    "simulate_events_c",
    "classify_obs_c",
    "classify_own_c",
    "step_u_c",
    "N_OBS",
    "CHAOS_CYCLES",
    "STATE_CODES",
    "EVENT_NAMES",
    "REASON_NAMES",
]

TWO_PI = 2.0 * math.pi

# modes
STUCK = 0
RUPTURING = 1
FLYING = 2
AFTER_IMPACT = 3
#: Back on a wall after a failed rupture.  Mathematically a failed rupture ends outside the
#: release window (inside it s'' >= 0 at every gap, so the gap cannot close), so the next
#: rupture starts at the next window start strictly after the failure: a stuck particle is
#: never restarted at the phase at which it just failed (which looped for ever when rounding
#: put the failure a hair inside the window).
STUCK_FAILED = 4
#: Just after an impact with restitution e > 0: ``v`` is the rebound velocity (:mod:`.impact`).
REBOUND = 5

# events
EV_RUPTURE_BOTTOM = 0
EV_RUPTURE_LID = 1
EV_FLIGHT = 2
EV_IMPACT_BOTTOM = 3
EV_IMPACT_LID = 4
EV_STICK_BOTTOM = 5
EV_STICK_LID = 6
EV_FAIL_BOTTOM = 7
EV_FAIL_LID = 8
EV_UNRESOLVED = 9
#: End of a chatter (restitution e > 0): the summed series of ever smaller bounces.
EV_CHATTER_BOTTOM = 10
EV_CHATTER_LID = 11
EVENT_NAMES = (
    "rupture_bottom",
    "rupture_lid",
    "flight",
    "impact_bottom",
    "impact_lid",
    "stick_bottom",
    "stick_lid",
    "fail_bottom",
    "fail_lid",
    "unresolved",
    "chatter_bottom",
    "chatter_lid",
)

# classification
NO_DETACHMENT = 0
STICKING = 1
PERIODIC = 2
CHAOTIC = 3
UNRESOLVED = 4
STATE_CODES = ("no_detachment", "sticking", "periodic", "chaotic", "unresolved")

# reasons of an unresolved point
REASON_NONE = 0
REASON_RUPTURE = 1  # a rupture was not decided within one drive period
REASON_FLIGHT = 2  # no impact within MAX_FLIGHT
REASON_NO_LYAPUNOV = 3  # cycle cap reached without a finite-time Lyapunov estimate
REASON_SLOW = 4  # cycle cap reached with a Lyapunov exponent <= 0: still converging
REASON_TOLERANCE = 5  # the period changes when the tolerances are tightened
REASON_NAMES = (
    "",
    "rupture_undecided",
    "flight_too_long",
    "cap_without_lyapunov",
    "slow_convergence",
    "tolerance_dependent",
)

RING = 256  # impacts kept for recurrence and Lyapunov
MAX_RELEASES = 16  # release phases after sticking remembered per wall
PMAX = 32  # longest period searched, in impacts
LYAP_WINDOW = 128  # impacts used for the FTLE of unresolved points
FD_STEP = 1e-6  # phase step of the central difference of the impact map (rad)
MAX_FLIGHT = 400.0  # longest flight searched (rad); a flight is never longer than ~2 Gamma
#: Attractor periods (cycles) above this are checked again at tightened tolerances.
LONG_PERIOD = 20
#: Factor applied to the rupture and recurrence tolerances for that check.
TIGHTEN = 0.01
#: Observables per point (:func:`classify_obs_c`; names in ``core.orbits.OBS_NAMES``).
N_OBS = 9
#: Cycles over which a chaotic or unresolved orbit is averaged by the observables.
CHAOS_CYCLES = 64
#: Running sums of the observables kept by the classifier (one row of its sums table):
#: time in flight / attached to the bottom / to the lid (rad), bottom impacts and the sum
#: of their speeds, lid impacts and theirs, sums of cos and sin of the lid impact phases,
#: impact and bridge dissipation ((g / omega)^2).
N_SUMS = 11
#: Rows of the classifier's sums table: one per impact of a ring of PMAX + 1, one per
#: release of the rings of MAX_RELEASES per wall, and the running sums (last row).
SUM_ROWS = PMAX + 1 + 2 * MAX_RELEASES + 1


@jit
def _wall_state(wall, tau, c, kt):
    z = position_c(tau, c, kt)
    if wall == 1:
        z = z + c[K_L]
    return z, velocity_c(tau, c, kt)


@jit
def step(mode, wall, tau, z, v, k):
    """Advance from ``mode`` to the next event.

    Returns
    -------
    event, mode, wall, tau, z, v
        The event code, the new mode and wall, and the phase, position and velocity at it.
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return step_c(mode, wall, tau, z, v, head(k), None)
    return step_c(mode, wall, tau, z, v, head(k), k)


@jit
def step_c(mode, wall, tau, z, v, c, kt):
    """:func:`step` from the record's scalars ``c`` (:func:`.drive.head`) and ``kt``.

    ``kt`` is None for the sine drive or the record for any other drive (see
    :func:`.drive.head`: the sine event loop then passes no array).
    """
    if mode == STUCK or mode == STUCK_FAILED:
        if mode == STUCK:
            t = next_start_c(wall, tau, c, kt)
        else:
            t = next_start_after_c(wall, tau, c, kt)
        if not math.isfinite(t):
            return EV_UNRESOLVED, STUCK, wall, tau, z, v
        z, v = _wall_state(wall, t, c, kt)
        return EV_RUPTURE_BOTTOM + wall, RUPTURING, wall, t, z, v
    if mode == RUPTURING:
        if not integrates(c):
            z, v = _wall_state(wall, tau, c, kt)
            return EV_FLIGHT, FLYING, wall, tau, z, v
        sig = 1.0 if wall == 0 else -1.0
        bouncy = restitutive(c)
        u0 = 0.0
        if bouncy:  # a rupture after a rebound starts with the rebound's gap rate
            u0 = max(0.0, sig * (v - velocity_c(tau, c, kt)))
        status, t, s, u = rupture_c(sig, tau, c, kt, u0)
        zw, vw = _wall_state(wall, t, c, kt)
        if status == 1:
            if wall == 0:
                return EV_FLIGHT, FLYING, wall, t, zw + s, vw + u
            return EV_FLIGHT, FLYING, wall, t, zw - s, vw - u
        if status == 0:
            if bouncy and u < 0.0 and restitution_c(wall, c) > 0.0:
                # back on the wall with a gap rate: an impact with its rebound
                vr, w = rebound(wall, restitution_c(wall, c), vw + sig * u, vw)
                return (
                    EV_IMPACT_BOTTOM + wall,
                    REBOUND if w > 0.0 else AFTER_IMPACT,
                    wall,
                    t,
                    zw,
                    vr,
                )
            return EV_FAIL_BOTTOM + wall, STUCK_FAILED, wall, t, zw, vw
        return EV_UNRESOLVED, STUCK, wall, t, zw, vw
    if mode == FLYING:
        w, t = first_impact_c(tau, z, v, c[K_AMP], c[K_L], c[K_SINFL], kt, MAX_FLIGHT)
        if w < 0:
            return EV_UNRESOLVED, STUCK, 0, t, z, v
        zw, vw = _wall_state(w, t, c, kt)
        e = restitution_c(w, c)
        if e > 0.0:
            vr, wr = rebound(w, e, v - (t - tau), vw)
            if wr > 0.0:
                return EV_IMPACT_BOTTOM + w, REBOUND, w, t, zw, vr
        return EV_IMPACT_BOTTOM + w, AFTER_IMPACT, w, t, zw, vw
    if mode == REBOUND:
        return _rebound_step(wall, tau, z, v, c, kt)
    # AFTER_IMPACT
    if in_window_c(wall, tau, c, kt):
        return EV_RUPTURE_BOTTOM + wall, RUPTURING, wall, tau, z, v
    return EV_STICK_BOTTOM + wall, STUCK, wall, tau, z, v


@jit
def _rebound_step(wall, tau, z, v, c, kt):
    """The step from REBOUND: the summed chatter, or the rebound followed explicitly."""
    sig = 1.0 if wall == 0 else -1.0
    vw = velocity_c(tau, c, kt)
    w = sig * (v - vw)
    t = chatter_end(wall, tau, w, restitution_c(wall, c), c, kt)
    if t > -math.inf:
        zw, vw = _wall_state(wall, t, c, kt)
        return EV_CHATTER_BOTTOM + wall, AFTER_IMPACT, wall, t, zw, vw
    if integrates(c):
        return EV_RUPTURE_BOTTOM + wall, RUPTURING, wall, tau, z, v
    return EV_FLIGHT, FLYING, wall, tau, z, v


@jit
def step_u_c(mode, wall, tau, z, v, c, kt):
    """:func:`step_c`, plus the gap rate ``u`` (g / omega) of a failed rupture's re-contact.

    Returns (event, mode, wall, tau, z, v, u), ``u`` 0 for every other event.  The same
    floating-point operations as :func:`step_c` (the rupture branch is the same code).
    """
    if mode == RUPTURING and integrates(c):
        sig = 1.0 if wall == 0 else -1.0
        bouncy = restitutive(c)
        u0 = 0.0
        if bouncy:  # a rupture after a rebound starts with the rebound's gap rate
            u0 = max(0.0, sig * (v - velocity_c(tau, c, kt)))
        status, t, s, u = rupture_c(sig, tau, c, kt, u0)
        zw, vw = _wall_state(wall, t, c, kt)
        if status == 1:
            if wall == 0:
                return EV_FLIGHT, FLYING, wall, t, zw + s, vw + u, 0.0
            return EV_FLIGHT, FLYING, wall, t, zw - s, vw - u, 0.0
        if status == 0:
            if bouncy and u < 0.0 and restitution_c(wall, c) > 0.0:  # as step_c
                vr, w = rebound(wall, restitution_c(wall, c), vw + sig * u, vw)
                mode = REBOUND if w > 0.0 else AFTER_IMPACT
                return EV_IMPACT_BOTTOM + wall, mode, wall, t, zw, vr, 0.0
            return EV_FAIL_BOTTOM + wall, STUCK_FAILED, wall, t, zw, vw, u
        return EV_UNRESOLVED, STUCK, wall, t, zw, vw, 0.0
    ev, mode, wall, tau, z, v = step_c(mode, wall, tau, z, v, c, kt)
    return ev, mode, wall, tau, z, v, 0.0


@jit
def _advance_u_c(mode, wall, tau, z, v, off, c, kt):
    """:func:`_advance_c` on :func:`step_u_c` (returns ``u`` last)."""
    ev, mode, wall, tau, z, v, u = step_u_c(mode, wall, tau, z, v, c, kt)
    P = c[K_PERIOD]
    m = math.floor(tau / P)
    if m != 0.0:
        tau -= m * P
        off += m * P
    return ev, mode, wall, tau, z, v, off, u


@jit
def _advance(mode, wall, tau, z, v, off, k):
    """:func:`step`, then fold the phase back into [0, period) and carry periods in ``off``.

    Returns (event, mode, wall, tau, z, v, off); the absolute phase is ``off + tau``.
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return _advance_c(mode, wall, tau, z, v, off, head(k), None)
    return _advance_c(mode, wall, tau, z, v, off, head(k), k)


@jit
def _advance_c(mode, wall, tau, z, v, off, c, kt):
    """:func:`_advance` from the scalars ``c`` and ``kt`` (see :func:`step_c`)."""
    ev, mode, wall, tau, z, v = step_c(mode, wall, tau, z, v, c, kt)
    P = c[K_PERIOD]
    m = math.floor(tau / P)
    if m != 0.0:
        tau -= m * P
        off += m * P
    return ev, mode, wall, tau, z, v, off


@jit
def impact_map(wall, tau, k):
    """From the state just after an impact on ``wall`` at ``tau``, the next impact.

    Returns (status, wall, tau): status 0 ok; 1 a stick or failed rupture happened in between
    (the map is locally constant: derivative 0); 2 unresolved.
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return impact_map_c(wall, tau, head(k), None)
    return impact_map_c(wall, tau, head(k), k)


@jit
def impact_map_c(wall, tau, c, kt):
    """:func:`impact_map` from the scalars ``c`` and ``kt`` (see :func:`step_c`)."""
    mode = np.int64(AFTER_IMPACT)  # not a literal: no specialisation of step_c of its own
    z, v = _wall_state(wall, tau, c, kt)
    status = 0
    for _ in range(16):
        ev, mode, wall, tau, z, v = step_c(mode, wall, tau, z, v, c, kt)
        if ev == EV_IMPACT_BOTTOM or ev == EV_IMPACT_LID:
            return status, wall, tau
        if ev == EV_UNRESOLVED:
            return 2, wall, tau
        if ev >= EV_STICK_BOTTOM:
            status = 1
    return 2, wall, tau


@jit
def impact_map_rest_c(wall, tau, v, c, kt):
    """:func:`impact_map_c` with restitution: the state after an impact is (tau, v).

    From the particle just after an impact on ``wall`` at ``tau`` with the lab velocity ``v``
    (the rebound's, :mod:`.impact`), the next impact: (status, wall, tau, v) with status as
    in :func:`impact_map` (1: a chatter, stick or failed rupture in between).
    """
    zw, vw = _wall_state(wall, tau, c, kt)
    sig = 1.0 if wall == 0 else -1.0
    mode = np.int64(REBOUND) if sig * (v - vw) > 0.0 else np.int64(AFTER_IMPACT)
    z = zw
    status = 0
    for _ in range(64):
        ev, mode, wall, tau, z, v = step_c(mode, wall, tau, z, v, c, kt)
        if ev == EV_IMPACT_BOTTOM or ev == EV_IMPACT_LID:
            return status, wall, tau, v
        if ev == EV_UNRESOLVED:
            return 2, wall, tau, v
        if ev >= EV_STICK_BOTTOM:
            status = 1
    return 2, wall, tau, v


@jit
def _jacobian_rest(wall, tau, v, c, kt):
    """Central-difference Jacobian of :func:`impact_map_rest_c` in (tau, v).

    Returns (ok, a11, a12, a21, a22): d tau' / d tau, d tau' / d v, d v' / d tau, d v' / d v;
    ok False when a perturbed step sticks or changes wall (the map is locally constant or
    not smooth there).
    """
    h = FD_STEP
    s1, w1, t1, v1 = impact_map_rest_c(wall, tau + h, v, c, kt)
    s2, w2, t2, v2 = impact_map_rest_c(wall, tau - h, v, c, kt)
    s3, w3, t3, v3 = impact_map_rest_c(wall, tau, v + h, c, kt)
    s4, w4, t4, v4 = impact_map_rest_c(wall, tau, v - h, c, kt)
    if s1 != 0 or s2 != 0 or s3 != 0 or s4 != 0 or w1 != w2 or w3 != w4 or w1 != w3:
        return False, 0.0, 0.0, 0.0, 0.0
    d = 0.5 / h
    return True, (t1 - t2) * d, (t3 - t4) * d, (v1 - v2) * d, (v3 - v4) * d


@jit
def lyapunov_rest(rw, rph, rv, count, steps, periodic, c, kt):
    """Log growth of the impact map with restitution over the last ``steps`` impacts.

    The product M of the 2 x 2 Jacobians (:func:`_jacobian_rest`) of impacts
    ``count-1-steps .. count-2`` of the rings (walls, phases, rebound velocities).  For a
    periodic orbit (``periodic``, ``steps`` its impacts) the log of the largest
    abs(eigenvalue) of M (the Floquet multiplier: exact for the cycle); otherwise the log of
    its largest
    singular value (the finite-time exponent).  -inf when the map is locally constant (a
    chatter or stick in a step).  The caller divides by the cycles spanned.
    """
    m11, m12, m21, m22 = 1.0, 0.0, 0.0, 1.0
    acc = 0.0
    for q in range(steps):
        iq = (count - 1 - steps + q) % RING
        ok, a11, a12, a21, a22 = _jacobian_rest(rw[iq], rph[iq], rv[iq], c, kt)
        if not ok:
            return -math.inf
        n11 = a11 * m11 + a12 * m21
        n12 = a11 * m12 + a12 * m22
        n21 = a21 * m11 + a22 * m21
        n22 = a21 * m12 + a22 * m22
        sc = max(abs(n11), abs(n12), abs(n21), abs(n22))
        if sc == 0.0 or not math.isfinite(sc):
            return -math.inf
        acc += math.log(sc)
        m11, m12, m21, m22 = n11 / sc, n12 / sc, n21 / sc, n22 / sc
    if periodic:
        return acc + floquet_log(m11, m12, m21, m22)
    S = m11 * m11 + m12 * m12 + m21 * m21 + m22 * m22
    det = m11 * m22 - m12 * m21
    smax = math.sqrt(0.5 * (S + math.sqrt(max(0.0, S * S - 4.0 * det * det))))
    return acc + math.log(smax)


@jit
def _log_derivative(wall, tau, c, kt):
    s1, w1, t1 = impact_map_c(wall, tau + FD_STEP, c, kt)
    s2, w2, t2 = impact_map_c(wall, tau - FD_STEP, c, kt)
    if s1 != 0 or s2 != 0 or w1 != w2:
        return -math.inf
    d = abs(t1 - t2) / (2.0 * FD_STEP)
    if d == 0.0:
        return -math.inf
    return math.log(d)


@jit
def _circ(a, b, P):
    """Circular distance of two phases folded into [0, P) (no modulo: the hot path)."""
    d = abs(a - b)
    return min(d, P - d)


@jit
def _lag_spread(rw, rph, count, lag, first, last, P):
    """Largest lag-``lag`` phase difference over impacts ``count-1-last .. count-1-first``.

    +inf when two impacts ``lag`` apart are on different walls (not a period).
    """
    e = 0.0
    for back in range(first, last + 1):
        i = (count - 1 - back) % RING
        j = (count - 1 - back - lag) % RING
        if rw[i] != rw[j]:
            return math.inf
        e = max(e, _circ(rph[i], rph[j], P))
    return e


@jit
def _minimal_period(rw, rph, count, p, rectol, P):
    """Smallest divisor d of ``p`` (in impacts) that is a period of the orbit.

    ``p`` recurs at the tolerance.  A divisor d counts when its lag-d differences are within
    the tolerance, or when they shrink geometrically towards zero over three consecutive
    blocks of p impacts (Aitken's extrapolated limit below 1 % of the last value): a stable
    orbit of period d with a negative multiplier approaches it from alternating sides, so that
    period 2d recurs first while the lag-d differences are still decaying.  A divisor is not
    counted without three whole blocks of history: fewer than ``3 p + d + 1`` impacts
    recorded, or more than the ring holds (:func:`classify_from_c` asks only after ``4 p``
    recurring impacts, so this never happens there).
    """
    for d in range(1, p):
        if p % d != 0:
            continue
        if count - 1 - 3 * p - d < 0 or 3 * p + d >= RING:
            continue
        e2 = _lag_spread(rw, rph, count, d, 0, p - 1, P)
        if not math.isfinite(e2):
            continue
        if e2 < rectol:
            return d
        e1 = _lag_spread(rw, rph, count, d, p, 2 * p - 1, P)
        e0 = _lag_spread(rw, rph, count, d, 2 * p, 3 * p - 1, P)
        if not (e0 > e1 > e2):
            continue
        den = e2 - 2.0 * e1 + e0
        if den <= 0.0:
            continue
        # (no separate test that the ratios r1 = e1/e0, r2 = e2/e1 agree: lim / e2 =
        # (r2 - r1) / (r2 (1 - 2 r1 + r1 r2)), so |lim| < 0.01 e2 already bounds |r2 - r1| by
        # 0.01 r2)
        lim = e2 - (e2 - e1) * (e2 - e1) / den
        if abs(lim) < 0.01 * e2:
            return d
    return p


@jit_inline
def _seen(phases, times, cnt, ph, P):
    """Index of a stored release phase equal to ``ph`` (mod P, within 1e-9 rad), or -1."""
    for i in range(cnt):
        if _circ(phases[i], ph, P) < 1e-9:
            return i
    return -1


@jit
def classify_from(k, mode, wall, tau, z, v):
    """Classify the motion at one point.

    Parameters
    ----------
    k : float array
        Record of kernel constants of the point (:mod:`~wetgranular.core.record`): Gamma,
        n, L, s_c, kappa, rupture tolerance, recurrence tolerance, cycle cap, bridge law and
        drive.

    mode, wall, tau, z, v
        Start: mode (STUCK, RUPTURING, FLYING, AFTER_IMPACT), wall (0 bottom, 1 lid), phase
        (rad), position and velocity (lab frame); ``classify`` starts STUCK on the bottom at
        phase 0.

    Returns
    -------
    state, stick_period, attractor_period, lid_contact, lyapunov, cycles, reason, end
        As :func:`classify`, plus ``end`` = (mode, wall, tau, z, v) the state at the last
        event (absolute phase), from which a continuation can start.

    Other returns
        ``state`` code (see STATE_CODES); periods in cycles of the fundamental (-1 if none,
        never 0); lid contact of the orbit (class II); finite-time Lyapunov exponent of the
        impact map per cycle (NaN if superstable or not applicable); cycles simulated;
        ``reason`` of an unresolved point (see REASON_NAMES, 0 otherwise).

    Notes
    -----
    A release from a stuck state happens at a window start, a deterministic phase: when a
    release phase (mod the drive period) repeats, the orbit is closed exactly (``sticking``
    for the bottom, a superstable ``periodic`` orbit for the lid).  Otherwise impacts are
    compared with the impacts 1..PMAX before them (same wall, phase within the recurrence
    tolerance); the reported period is the minimal one (:func:`_minimal_period`).
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return classify_from_c(head(k), None, mode, wall, tau, z, v)
    return classify_from_c(head(k), k, mode, wall, tau, z, v)


@jit
def classify_from_c(k, kt, mode, wall, tau, z, v):
    """:func:`classify_from` from the scalars ``k`` (:func:`.drive.head`) and ``kt``.

    ``kt`` is None for the sine drive or the record for any other drive (see
    :func:`step_c`).  An orbit whose attractor period exceeds :data:`LONG_PERIOD` cycles is
    classified again, from the same start, at rupture and recurrence tolerances tightened by
    :data:`TIGHTEN` (:func:`_tight`); when the state or the period differs there, the point
    is ``unresolved`` (reason ``tolerance_dependent``).  Long periods only: they are the
    ones that move with the tolerance, and the check costs 2-5 % of a diagram of set A at
    this threshold (about 13 % at 12 cycles).
    """
    return _classify_checked(k, kt, mode, wall, tau, z, v, None)


@jit
def classify_own_c(k, kt, mode, wall, tau, z, v):
    """:func:`classify_from_c` without the retry from the other window starts.

    The attractor reached from this very start, also when it is a rest start on the bottom
    that is held there while another window start leaves (:func:`_classify_checked`): the
    label of one start of ``core.orbits.basins``, not of the point.
    """
    return _classify_own(k, kt, mode, wall, tau, z, v, None, None)


@jit
def _classify_checked(k, kt, mode, wall, tau, z, v, acc):
    """:func:`classify_from_c` with the observables' array ``acc`` (None: none, pruned).

    A start from rest on the bottom (``STUCK``, wall 0) labelled ``no_detachment`` on a drive
    with more than one bottom release window per period is tried again from rest at each
    bottom window start of the period, in phase order (:func:`_from_leaving_start`): the
    first rupture of the start may fail and outlast the next window's start, so that the
    orbit from phase 0 never tries a rupture from there while a rest start just before it
    does.  Window starts are the only starts to try: inside a window the excess acceleration
    is >= 0 and the bridge pull decreases with the gap, so the rupture from a window's start
    dominates every rest start later in the same window, and a rest start outside the
    windows waits for the next start.  A sine (``kt`` None) has one window per period:
    pruned at compile time.
    """
    if kt is None:
        return _classify_own(k, kt, mode, wall, tau, z, v, acc, None)
    tried = np.zeros(MAX_RELEASES + 1)  # the release phases of a held cycle (count first)
    r = _classify_own(k, kt, mode, wall, tau, z, v, acc, tried)
    if r[0] == NO_DETACHMENT and mode == STUCK and wall == 0 and kt[K_NWIN_B] > 1.0:
        return _from_leaving_start(k, kt, r, acc, tried)
    return r


@jit
def _from_leaving_start(k, kt, r, acc, tried):
    """The label from rest at the first bottom window start (in phase order) that leaves.

    A start leaves when its rupture from rest reaches s_c; its orbit is classified from
    there, and the first whose label is not ``no_detachment`` is returned (a flight from a
    window start can be a transient that ends held on the bottom again: the attractor has
    no flight then, and the next leaving start is tried).  ``r`` (the label from the
    original start) when none leaves for good.  The starts of the held cycle the motion
    closed on (``tried``: count, then phases) failed there and are not tried again.
    """
    m = int(kt[K_NWIN_B])
    P = k[K_PERIOD]
    nt = int(tried[0])
    for i in range(m):
        t0 = kt[K_WIN_B + 2 * i]
        known = False
        for q in range(nt):
            if _circ(tried[1 + q], t0, P) < 1e-9:
                known = True
        if known:
            continue
        if integrates(k):
            status, _, _, _ = rupture_c(1.0, t0, k, kt, 0.0)
            if status != 1:
                continue
        r2 = _classify_own(k, kt, np.int64(STUCK), np.int64(0), t0, 0.0, 0.0, acc, None)
        if r2[0] != NO_DETACHMENT:
            return r2
    return r


@jit
def _classify_own(k, kt, mode, wall, tau, z, v, acc, tried):
    """The label from this start: :func:`_classify_from_c` and the tolerance check."""
    r = _classify_from_c(k, kt, mode, wall, tau, z, v, acc, tried)
    s = r[0]
    if (s == STICKING or s == PERIODIC) and r[2] > LONG_PERIOD:
        if kt is None:
            r2 = _classify_from_c(_tight(k), None, mode, wall, tau, z, v, None, None)
        else:
            kt2 = kt.copy()
            kt2[K_RTOL] = kt[K_RTOL] * TIGHTEN
            kt2[K_RECTOL] = kt[K_RECTOL] * TIGHTEN
            r2 = _classify_from_c(head(kt2), kt2, mode, wall, tau, z, v, None, None)
        same = r2[0] == s and r2[2] == r[2]
        if not same:
            return (
                UNRESOLVED, -1, -1, r[3], math.nan, r[5], REASON_TOLERANCE, r[7]
            )  # fmt: skip
    return r


@jit
def start_event(mode, wall):
    """The event whose aftermath is the state ``(mode, wall)``.

    just after an impact -> the impact; rupturing -> the rupture start; flying -> the flight
    start; stuck -> the stick; stuck after a failed rupture -> the failure.
    """
    if mode == AFTER_IMPACT or mode == REBOUND:
        return EV_IMPACT_BOTTOM + wall
    if mode == RUPTURING:
        return EV_RUPTURE_BOTTOM + wall
    if mode == FLYING:
        return EV_FLIGHT
    if mode == STUCK_FAILED:
        return EV_FAIL_BOTTOM + wall
    return EV_STICK_BOTTOM + wall


@jit
def _tight(c):
    """The scalar tuple ``c`` with the rupture and recurrence tolerances times TIGHTEN."""
    return (
        c[0], c[1], c[2], c[3], c[4], c[5] * TIGHTEN, c[6] * TIGHTEN, c[7], c[8], c[9],
        c[10], c[11], c[12], c[13], c[14], c[15], c[16], c[17], c[18], c[19],
    )  # fmt: skip


@jit
def _ev_wall(ev):
    """Wall (0 bottom, 1 lid) of an event other than a flight start."""
    if ev == EV_RUPTURE_BOTTOM or ev == EV_IMPACT_BOTTOM or ev == EV_STICK_BOTTOM:
        return 0
    if ev == EV_FAIL_BOTTOM:
        return 0
    return 1


@jit_inline
def _obs_clear(out):
    """``out`` as for no impact at all (zeros, NaN where a mean over impacts is undefined)."""
    for i in range(N_OBS):
        out[i] = 0.0
    out[0] = math.nan
    out[1] = math.nan
    out[6] = math.nan


@jit_inline
def obs_finish(out, tf, tb, tl, nb, sb, nl, sl, cs, sn, di, dbr):
    """Write the observables (``core.orbits.OBS_NAMES``) from sums over a stretch of motion.

    The sums as in :data:`N_SUMS`; shared by the in-loop observables and
    ``core.orbits.observables`` (one averaging).
    """
    span = tf + tb + tl
    if span <= 0.0:
        return
    ncyc = span / TWO_PI
    if nb > 0:
        out[0] = sb / nb
    if nl > 0:
        out[1] = sl / nl
        out[6] = math.atan2(sn, cs) % TWO_PI
    out[2] = (di + dbr) / ncyc
    out[3] = tf / span
    out[4] = tb / span
    out[5] = tl / span
    out[7] = di / ncyc
    out[8] = dbr / ncyc


@jit_inline
def _obs_period(out, S, row):
    """Observables over a closing period: the running sums (last row) minus row ``row``."""
    _obs_clear(out)
    now = SUM_ROWS - 1
    d0 = S[now, 0] - S[row, 0]
    d1 = S[now, 1] - S[row, 1]
    d2 = S[now, 2] - S[row, 2]
    d3 = S[now, 3] - S[row, 3]
    d4 = S[now, 4] - S[row, 4]
    d5 = S[now, 5] - S[row, 5]
    d6 = S[now, 6] - S[row, 6]
    d7 = S[now, 7] - S[row, 7]
    d8 = S[now, 8] - S[row, 8]
    d9 = S[now, 9] - S[row, 9]
    d10 = S[now, 10] - S[row, 10]
    obs_finish(out, d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10)


@jit_inline
def _obs_keep(S, row):
    """Keep the running sums (last row of ``S``) in row ``row``."""
    now = SUM_ROWS - 1
    for q in range(N_SUMS):
        S[row, q] = S[now, q]


@jit_inline
def _obs_event(S, ev, T, v, u, ub, fly, w, t_last, tfl, vf):
    """Add the stretch since the last event and the event ``ev`` at ``T`` to the sums.

    ``fly``, ``w``: flying / the wall attached to before the event; ``t_last`` the last
    event's phase; ``tfl``, ``vf`` the current flight's start and velocity; ``v`` the
    velocity after the event (the wall's at an impact), ``u`` the re-contact gap rate of a
    failed rupture, ``ub`` the bridge energy.  Returns the new (fly, w, tfl, vf).
    """
    now = SUM_ROWS - 1
    dt = T - t_last
    if fly:
        S[now, 0] += dt
    elif w == 0:
        S[now, 1] += dt
    else:
        S[now, 2] += dt
    if ev == EV_FLIGHT:
        S[now, 10] += ub
        return True, w, T, v
    if ev == EV_UNRESOLVED:
        return fly, w, tfl, vf
    if ev == EV_IMPACT_BOTTOM or ev == EV_IMPACT_LID:
        r = abs(vf - (T - tfl) - v)
        S[now, 9] += 0.5 * r * r
        if ev == EV_IMPACT_BOTTOM:
            S[now, 3] += 1.0
            S[now, 4] += r
        else:
            S[now, 5] += 1.0
            S[now, 6] += r
            S[now, 7] += math.cos(T)
            S[now, 8] += math.sin(T)
    elif ev == EV_FAIL_BOTTOM or ev == EV_FAIL_LID:
        S[now, 9] += 0.5 * u * u
    return False, _ev_wall(ev), tfl, vf


@jit
def _obs_tail_c(c, kt, mode, wall, tau, z, v, out):
    """Observables of a chaotic or unresolved orbit: CHAOS_CYCLES cycles from a state on it.

    The state is absolute (the classifier's end state); the events are followed at absolute
    phases with the operations of ``core.orbits.observables`` (its branch without a period,
    and ``fill_events``): the same values, without the event buffers.
    """
    _obs_clear(out)
    tend = tau + CHAOS_CYCLES * TWO_PI
    ub = bridge_energy(c)
    nmax = 1000 * CHAOS_CYCLES + 1000
    tfl = tau  # start of the current flight
    vf = v
    t = tau
    te = tau
    flying = mode == FLYING
    w = wall
    t_f = 0.0
    t_b = 0.0
    t_l = 0.0
    n_b = 0
    n_l = 0
    s_b = 0.0
    s_l = 0.0
    cs = 0.0
    sn = 0.0
    d_i = 0.0
    d_br = 0.0
    cnt = 0
    while cnt < nmax:
        ev, mode, wall, te, z, v, u = step_u_c(mode, wall, te, z, v, c, kt)
        if te > tend or ev == EV_UNRESOLVED:
            break
        r = 0.0
        if ev == EV_FLIGHT:
            tfl = te
            vf = v
        elif ev == EV_IMPACT_BOTTOM or ev == EV_IMPACT_LID:
            r = abs(vf - (te - tfl) - v)
        elif ev == EV_FAIL_BOTTOM or ev == EV_FAIL_LID:
            r = abs(u)
        cnt += 1
        dt = te - t
        if flying:
            t_f += dt
        elif w == 0:
            t_b += dt
        else:
            t_l += dt
        t = te
        if ev == EV_FLIGHT:
            flying = True
            d_br += ub
            continue
        flying = False
        w = _ev_wall(ev)
        if ev == EV_IMPACT_BOTTOM or ev == EV_IMPACT_LID:
            d_i += 0.5 * r * r
            if ev == EV_IMPACT_BOTTOM:
                n_b += 1
                s_b += r
            else:
                n_l += 1
                s_l += r
                cs += math.cos(te)
                sn += math.sin(te)
        elif ev == EV_FAIL_BOTTOM or ev == EV_FAIL_LID:
            d_i += 0.5 * r * r
    dt = tend - t
    if flying:
        t_f += dt
    elif w == 0:
        t_b += dt
    else:
        t_l += dt
    obs_finish(out, t_f, t_b, t_l, n_b, s_b, n_l, s_l, cs, sn, d_i, d_br)


@jit
def classify_obs_c(k, kt, mode, wall, tau, z, v, out):
    """:func:`classify_from_c` and the observables of the orbit found, written into ``out``.

    ``out`` (N_OBS floats, the order of ``core.orbits.OBS_NAMES``, dimensionless) receives
    the averages of ``core.orbits.observables`` over the attractor, accumulated inside the
    classifier's event loop while the orbit is found: for a periodic or sticking orbit over
    its closing period (the events after the previous occurrence of the closing event, up
    to and including the closing event: the window rule of ``core.orbits.period_events``,
    one period earlier); for ``no_detachment`` as there (attached to the bottom, nothing
    dissipated); a chaotic or unresolved orbit (no period) over CHAOS_CYCLES cycles followed
    from the end state, as there.  The classification is :func:`classify_from_c`'s (the
    same operations: the same labels, exponent and end state).
    """
    r = _classify_checked(k, kt, mode, wall, tau, z, v, out)
    s = r[0]
    if s == NO_DETACHMENT:
        _obs_clear(out)
        out[4] = 1.0
    elif not ((s == PERIODIC or s == STICKING) and r[2] > 0):
        e = r[7]
        _obs_tail_c(k, kt, e[0], e[1], e[2], e[3], e[4], out)
    return r


@jit
def _classify_from_c(k, kt, mode, wall, tau, z, v, acc, tried):
    """The classification itself (:func:`classify_from_c` without the tolerance check).

    ``tried`` None (pruned) or a float array of MAX_RELEASES + 1: when the motion closes on a
    held cycle of bottom releases (``no_detachment``), their count and phases (mod the drive
    period) are written there (:func:`_from_leaving_start`).

    The labels are read off the events of the closing period, the events in
    ``[T_prev, T_close)`` between the previous occurrence of the closing event (a release
    at the same phase, or the impact ``d`` impacts back) and the closing event itself (each
    event of the period counted once):

    * ``no_detachment``: a bottom release recurs with no flight in the period (the
      bridges never break from any release phase the motion reaches; a rest start inside a
      release window whose first rupture fails re-sticks and tries the next window), or a
      lid release does (a start in flight that reached the lid and is held there for ever:
      ``lid_contact`` True), or the particle is stuck on a wall that has no release window
      at all (:func:`.drive.has_window_c`; ``lid_contact`` True for the lid);
    * ``sticking``: the period holds a bottom stick (a landing outside the bottom's release
      window or a failed bottom rupture), whichever release or impact closed it;
    * ``lid_contact``: the period holds a lid impact.
    """
    gam = k[K_GAMMA]
    n = k[K_N]
    P = k[K_PERIOD]
    rectol = k[K_RECTOL]
    if (gam <= n + 1.0 or not has_window_c(0, k, kt)) and mode == STUCK and wall == 0:
        return NO_DETACHMENT, -1, -1, False, math.nan, 0.0, REASON_NONE, (mode, wall, tau, z, v)
    # ring of the last impacts: wall, phase, absolute phase (only entries < count are read)
    # two allocations per point: integers (impact walls, recurrence counters) and floats
    # (impact phases and times, release phases and times per wall)
    ibuf = np.empty(RING + PMAX + 1, dtype=np.int64)
    rw = ibuf[:RING]
    match = ibuf[RING:]
    match[:] = 0
    fbuf = np.empty(2 * RING + 4 * MAX_RELEASES)
    rph = fbuf[:RING]
    rT = fbuf[RING : 2 * RING]
    rel = fbuf[2 * RING :]
    bph = rel[:MAX_RELEASES]
    bT = rel[MAX_RELEASES : 2 * MAX_RELEASES]
    lph = rel[2 * MAX_RELEASES : 3 * MAX_RELEASES]
    lT = rel[3 * MAX_RELEASES :]
    bouncy = restitutive(k)  # restitution: the rebound velocities too (2-D impact map)
    rv = np.empty(RING if bouncy else 1)
    # release phases are kept in rings of MAX_RELEASES (the newest overwrite the oldest)
    nb = 0
    nl = 0
    count = 0
    P0 = k[K_PERIOD]
    off = tau - (tau % P0) if (tau < 0.0 or tau >= P0) else 0.0
    tau = tau - off
    tstart = off + tau
    T0 = -1.0
    T = tstart
    lid_excursion = False
    T_lid = -math.inf  # absolute phase of the last lid impact
    T_flight = -math.inf  # ... of the last flight start
    T_stick = -math.inf  # ... of the last bottom stick (landing or failed rupture)
    tcap = k[K_CAP] * TWO_PI
    # observables (acc not None; pruned otherwise): running sums from the start (last row of
    # S), kept at every impact (ring of PMAX + 1 rows) and release (MAX_RELEASES rows per
    # wall); a closing period's values are the sums at its end minus those at its start
    o_t = tstart
    o_fly = mode == FLYING
    o_w = wall
    o_tfl = tstart
    o_vf = v
    o_ub = 0.0
    if acc is not None:
        S = np.zeros((SUM_ROWS, N_SUMS))
        o_ub = bridge_energy(k)
    while True:
        if (mode == STUCK or mode == STUCK_FAILED) and not has_window_c(wall, k, kt):
            # stuck on a wall without a release window (its next start is +inf): held there
            # for ever, whatever the rupture law -- the layer can never leave again
            cyc = (T - (T0 if T0 >= 0.0 else tstart)) / TWO_PI
            end = (mode, wall, off + tau, z, v)
            return NO_DETACHMENT, -1, -1, wall == 1, math.nan, cyc, REASON_NONE, end
        prev_mode = mode
        if acc is None:
            ev, mode, wall, tau, z, v, off = _advance_c(mode, wall, tau, z, v, off, k, kt)
        else:
            ev, mode, wall, tau, z, v, off, o_u = _advance_u_c(mode, wall, tau, z, v, off, k, kt)
        T = off + tau
        if acc is not None:
            o_fly, o_w, o_tfl, o_vf = _obs_event(
                S, ev, T, v, o_u, o_ub, o_fly, o_w, o_t, o_tfl, o_vf
            )
            o_t = T
        released = prev_mode == STUCK or prev_mode == STUCK_FAILED
        if ev == EV_RUPTURE_BOTTOM and released:
            if T0 < 0.0:
                T0 = T
            i = _seen(bph, bT, min(nb, MAX_RELEASES), tau, P)
            if i >= 0:
                per = int(round((T - bT[i]) / TWO_PI))
                cyc = (T - (T0 if T0 >= 0.0 else tstart)) / TWO_PI
                end = (mode, wall, off + tau, z, v)
                if per >= 1 and T_flight < bT[i]:
                    # the same release phase again without a flight in between: the
                    # bridges never break from the phases this motion reaches
                    if tried is not None:
                        nt = 0
                        for q in range(min(nb, MAX_RELEASES)):
                            if bT[q] >= bT[i]:
                                tried[1 + nt] = bph[q]
                                nt += 1
                        tried[0] = nt
                    return NO_DETACHMENT, -1, -1, False, math.nan, cyc, REASON_NONE, end
                if per >= 1:
                    if acc is not None:
                        _obs_period(acc, S, PMAX + 1 + i)
                    return STICKING, per, per, T_lid > bT[i], math.nan, cyc, REASON_NONE, end
                return UNRESOLVED, -1, -1, lid_excursion, math.nan, 0.0, REASON_RUPTURE, end
            j = nb % MAX_RELEASES
            bph[j] = tau
            bT[j] = T
            nb += 1
            if acc is not None:
                _obs_keep(S, PMAX + 1 + j)
        elif ev == EV_RUPTURE_LID and released:
            # a release after sticking to the lid happens at a window start: a repeated
            # release phase closes a (superstable) periodic orbit exactly
            i = _seen(lph, lT, min(nl, MAX_RELEASES), tau, P)
            if i >= 0:
                per = int(round((T - lT[i]) / TWO_PI))
                if per >= 1:
                    cyc = (T - (T0 if T0 >= 0.0 else tstart)) / TWO_PI
                    end = (mode, wall, off + tau, z, v)
                    if T_flight < lT[i]:
                        # held on the lid for ever (a start in flight that reached it)
                        return NO_DETACHMENT, -1, -1, True, math.nan, cyc, REASON_NONE, end
                    if acc is not None:
                        _obs_period(acc, S, PMAX + 1 + MAX_RELEASES + i)
                    if T_stick >= lT[i]:
                        # it sticks to the bottom too in every period: 'sticking'
                        return STICKING, per, per, True, math.nan, cyc, REASON_NONE, end
                    return PERIODIC, -1, per, True, math.nan, cyc, REASON_NONE, end
            j = nl % MAX_RELEASES
            lph[j] = tau
            lT[j] = T
            nl += 1
            if acc is not None:
                _obs_keep(S, PMAX + 1 + MAX_RELEASES + j)
        elif ev == EV_FLIGHT:
            T_flight = T
        elif ev == EV_STICK_BOTTOM or ev == EV_FAIL_BOTTOM:
            T_stick = T
        elif ev == EV_IMPACT_BOTTOM or ev == EV_IMPACT_LID:
            iw = ev - EV_IMPACT_BOTTOM
            if iw == 1:
                lid_excursion = True
                T_lid = T
            j = count % RING
            rw[j] = iw
            rph[j] = tau
            rT[j] = T
            if bouncy:
                rv[j] = v
            if acc is not None:
                _obs_keep(S, count % (PMAX + 1))
            count += 1
            pmax = min(PMAX, count - 1)
            for p in range(1, pmax + 1):
                i = (count - 1 - p) % RING
                if rw[i] == iw and _circ(tau, rph[i], P) < rectol:
                    match[p] += 1
                else:
                    match[p] = 0
            for p in range(1, pmax + 1):
                if match[p] >= max(3 * p, 8):
                    d = _minimal_period(rw, rph, count, p, rectol, P)
                    i0 = (count - 1 - d) % RING
                    per = int(round((T - rT[i0]) / TWO_PI))
                    if per < 1:
                        continue
                    lid = False
                    lsum = 0.0
                    for q in range(d):
                        iq = (count - 1 - d + q) % RING
                        if rw[iq] == 1:
                            lid = True
                        if not bouncy:
                            lsum += _log_derivative(rw[iq], rph[iq], k, kt)
                    if bouncy:
                        lsum = lyapunov_rest(rw, rph, rv, count, d, True, k, kt)
                    lyap = lsum / per
                    if not math.isfinite(lyap):
                        lyap = math.nan
                    cyc = (T - (T0 if T0 >= 0.0 else tstart)) / TWO_PI
                    end = (mode, wall, off + tau, z, v)
                    if acc is not None:
                        _obs_period(acc, S, (count - 1 - d) % (PMAX + 1))
                    if T_stick >= rT[i0]:
                        # a bottom stick in the period (release phases overflowed the ring)
                        if T_flight < rT[i0]:
                            return NO_DETACHMENT, -1, -1, False, math.nan, cyc, REASON_NONE, end
                        return STICKING, per, per, lid, math.nan, cyc, REASON_NONE, end
                    return PERIODIC, -1, per, lid, lyap, cyc, REASON_NONE, end
        elif ev == EV_UNRESOLVED:
            reason = REASON_RUPTURE if prev_mode == RUPTURING else REASON_FLIGHT
            return (
                UNRESOLVED,
                -1,
                -1,
                lid_excursion,
                math.nan,
                (T - (T0 if T0 >= 0.0 else tstart)) / TWO_PI,
                reason,
                (mode, wall, off + tau, z, v),
            )
        if (T0 >= 0.0 and T - T0 > tcap) or T - tstart > tcap + TWO_PI:
            break
    # unresolved within the cap: finite-time Lyapunov exponent over the last impacts
    w = min(count - 1, LYAP_WINDOW, RING - 1)
    lyap = math.nan
    lid = False
    if w >= 1:
        lsum = 0.0
        for q in range(w):
            iq = (count - 1 - w + q) % RING
            if rw[iq] == 1:
                lid = True
            if not bouncy:
                lsum += _log_derivative(rw[iq], rph[iq], k, kt)
        if bouncy:
            lsum = lyapunov_rest(rw, rph, rv, count, w, False, k, kt)
        i0 = (count - 1 - w) % RING
        span = (rT[(count - 1) % RING] - rT[i0]) / TWO_PI
        if span > 0.0 and math.isfinite(lsum):
            lyap = lsum / span
    cyc = (T - (T0 if T0 >= 0.0 else tstart)) / TWO_PI
    end = (mode, wall, off + tau, z, v)
    if math.isfinite(lyap) and lyap > 0.0:
        return CHAOTIC, -1, -1, lid, lyap, cyc, REASON_NONE, end
    if math.isfinite(lyap):
        # contracting but not closed within the cap: slow convergence, not chaos
        return UNRESOLVED, -1, -1, lid or lid_excursion, lyap, cyc, REASON_SLOW, end
    return UNRESOLVED, -1, -1, lid or lid_excursion, math.nan, cyc, REASON_NO_LYAPUNOV, end


@jit
def classify(k):
    """Classify the motion at one point, from rest on the bottom (:doc:`/guide/model`).

    Parameters
    ----------
    k : float array
        Record of kernel constants of the point (:mod:`~wetgranular.core.record`): Gamma,
        n, L, s_c, kappa, rupture tolerance, recurrence tolerance, cycle cap, bridge law and
        drive.

    Returns
    -------
    state, stick_period, attractor_period, lid_contact, lyapunov, cycles, reason
        ``state`` code (see STATE_CODES); periods in cycles of the fundamental (-1 if none,
        never 0); lid contact of the orbit (class II); finite-time Lyapunov exponent of the
        impact map per cycle (NaN if superstable or not applicable); cycles simulated;
        ``reason`` of an unresolved point (see REASON_NAMES, 0 otherwise).
    """
    # np.int64: numba compiles a literal argument (STUCK, 0) as a specialisation of its own
    s, sp, ap, lc, ly, cyc, why, _ = classify_from(k, np.int64(STUCK), np.int64(0), 0.0, 0.0, 0.0)
    return s, sp, ap, lc, ly, cyc, why


@jit
def simulate_events(k, cycles, max_events):
    """Event list of the motion from rest on the bottom (see :func:`simulate_events_from`)."""
    return simulate_events_from(k, np.int64(STUCK), np.int64(0), 0.0, 0.0, 0.0, cycles, max_events)


@jit
def simulate_events_from(k, mode, wall, tau, z, v, cycles, max_events):
    """Event list of the motion from a given state for ``cycles`` periods.

    ``mode, wall, tau, z, v`` as in :func:`classify_from`.

    Returns
    -------
    kinds : int8 array
    taus, zs, vs : float arrays
        Absolute phase (rad, 0 = start of cycle 0), position and velocity at each event.
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return simulate_events_c(head(k), None, mode, wall, tau, z, v, cycles, max_events)
    return simulate_events_c(head(k), k, mode, wall, tau, z, v, cycles, max_events)


@jit
def simulate_events_c(k, kt, mode, wall, tau, z, v, cycles, max_events):
    """:func:`simulate_events_from` from the scalars ``k`` and ``kt`` (see :func:`step_c`)."""
    kinds = np.full(max_events, -1, dtype=np.int8)
    taus = np.zeros(max_events)
    zs = np.zeros(max_events)
    vs = np.zeros(max_events)
    if (k[K_GAMMA] <= k[K_N] + 1.0 or not has_window_c(0, k, kt)) and mode == STUCK and wall == 0:
        return kinds[:0], taus[:0], zs[:0], vs[:0]
    P0 = k[K_PERIOD]
    off = tau - (tau % P0) if (tau < 0.0 or tau >= P0) else 0.0
    tau = tau - off
    count = 0
    tend = off + tau + cycles * TWO_PI
    while count < max_events:
        if (mode == STUCK or mode == STUCK_FAILED) and not has_window_c(wall, k, kt):
            break  # held on a wall without a release window for ever: no further event
        ev, mode, wall, tau, z, v, off = _advance_c(mode, wall, tau, z, v, off, k, kt)
        T = off + tau
        if T > tend:
            break
        kinds[count] = ev
        taus[count] = T
        zs[count] = z
        vs[count] = v
        count += 1
        if ev == EV_UNRESOLVED:
            break
    return kinds[:count], taus[:count], zs[:count], vs[:count]
