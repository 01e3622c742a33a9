"""The event-driven single-particle bouncing model and its orbit classification (numba).

Dimensionless units throughout: phase tau = omega t (rad), lengths in g/omega^2, velocities
in g/omega.  The bottom sits at Gamma sin(tau), the lid at Gamma sin(tau) + L.

The motion is a sequence of events produced by :func:`step` from a mode:

======================  ===============================================================
mode                    next event
======================  ===============================================================
STUCK on wall w         rupture from w at the next start of w's release window
RUPTURE from wall w     ``flight`` (bridges broke) or ``fail_w`` (back on the wall)
FLIGHT                  ``impact_bottom`` / ``impact_lid`` (first crossing, see flight.py)
AFTER_IMPACT on w       rupture from w at once if inside w's release window, else stick_w
======================  ===============================================================

Release windows: bottom a(t) <= a_b  <=>  Gamma sin(tau) >= n + 1;
lid a(t) >= a_l  <=>  Gamma sin(tau) <= 1 - n.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit
from .flight import first_impact
from .rupture import rupture

__all__ = ["classify", "simulate_events", "STATE_CODES", "EVENT_NAMES"]

TWO_PI = 2.0 * math.pi

# modes
STUCK = 0
RUPTURING = 1
FLYING = 2
AFTER_IMPACT = 3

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
)

# classification
NO_DETACHMENT = 0
STICKING = 1
PERIODIC = 2
CHAOTIC = 3
STATE_CODES = ("no_detachment", "sticking", "periodic", "chaotic")

RING = 256  # impacts kept for recurrence and Lyapunov
PMAX = 32  # longest period searched, in impacts
LYAP_WINDOW = 128  # impacts used for the FTLE of unresolved points
FD_STEP = 1e-6  # phase step of the central difference of the impact map (rad)
MAX_FLIGHT = 400.0  # longest flight searched (rad); a flight is never longer than ~2 Gamma


@jit
def _window(wall, gam, n):
    """Start phase and length (rad) of the release window of ``wall``."""
    if wall == 0:
        td = math.asin(min(1.0, (n + 1.0) / gam))
        return td, math.pi - 2.0 * td
    q = math.asin(max(-1.0, min(1.0, (1.0 - n) / gam)))
    return math.pi - q, math.pi + 2.0 * q


@jit
def _in_window(tau, start, length):
    return (tau - start) % TWO_PI <= length


@jit
def _next_start(tau, start, length):
    if _in_window(tau, start, length):
        return tau
    ph = tau % TWO_PI
    base = tau - ph
    if ph < start:
        return base + start
    return base + TWO_PI + start


@jit
def _wall_state(wall, tau, gam, L):
    z = gam * math.sin(tau)
    if wall == 1:
        z = z + L
    return z, gam * math.cos(tau)


@jit
def step(mode, wall, tau, z, v, gam, n, L, sc, kappa, instant, rtol):
    """Advance from ``mode`` to the next event.

    Returns
    -------
    event, mode, wall, tau, z, v
        The event code, the new mode and wall, and the phase, position and velocity at it.
    """
    if mode == STUCK:
        start, length = _window(wall, gam, n)
        t = _next_start(tau, start, length)
        z, v = _wall_state(wall, t, gam, L)
        return EV_RUPTURE_BOTTOM + wall, RUPTURING, wall, t, z, v
    if mode == RUPTURING:
        if instant or n == 0.0:
            z, v = _wall_state(wall, tau, gam, L)
            return EV_FLIGHT, FLYING, wall, tau, z, v
        sig = 1.0 if wall == 0 else -1.0
        status, t, s, u = rupture(sig, tau, gam, n, kappa, sc, rtol)
        zw, vw = _wall_state(wall, t, gam, L)
        if status == 1:
            if wall == 0:
                return EV_FLIGHT, FLYING, wall, t, zw + s, vw + u
            return EV_FLIGHT, FLYING, wall, t, zw - s, vw - u
        if status == 0:
            return EV_FAIL_BOTTOM + wall, STUCK, wall, t, zw, vw
        return EV_UNRESOLVED, STUCK, wall, t, zw, vw
    if mode == FLYING:
        w, t = first_impact(tau, z, v, gam, L, MAX_FLIGHT)
        if w < 0:
            return EV_UNRESOLVED, STUCK, 0, t, z, v
        zw, vw = _wall_state(w, t, gam, L)
        return EV_IMPACT_BOTTOM + w, AFTER_IMPACT, w, t, zw, vw
    # AFTER_IMPACT
    start, length = _window(wall, gam, n)
    if _in_window(tau, start, length):
        return EV_RUPTURE_BOTTOM + wall, RUPTURING, wall, tau, z, v
    return EV_STICK_BOTTOM + wall, STUCK, wall, tau, z, v


@jit
def _advance(mode, wall, tau, z, v, off, gam, n, L, sc, kappa, instant, rtol):
    """:func:`step`, then fold the phase back into [0, 2 pi) and carry whole cycles in ``off``.

    Returns (event, mode, wall, tau, z, v, off); the absolute phase is ``off + tau``.
    """
    ev, mode, wall, tau, z, v = step(mode, wall, tau, z, v, gam, n, L, sc, kappa, instant, rtol)
    k = math.floor(tau / TWO_PI)
    if k != 0.0:
        tau -= k * TWO_PI
        off += k * TWO_PI
    return ev, mode, wall, tau, z, v, off


@jit
def impact_map(wall, tau, gam, n, L, sc, kappa, instant, rtol):
    """From the state just after an impact on ``wall`` at ``tau``, the next impact.

    Returns (status, wall, tau): status 0 ok; 1 a stick or failed rupture happened in between
    (the map is locally constant: derivative 0); 2 unresolved.
    """
    mode = AFTER_IMPACT
    z, v = _wall_state(wall, tau, gam, L)
    status = 0
    for _ in range(16):
        ev, mode, wall, tau, z, v = step(
            mode, wall, tau, z, v, gam, n, L, sc, kappa, instant, rtol
        )
        if ev == EV_IMPACT_BOTTOM or ev == EV_IMPACT_LID:
            return status, wall, tau
        if ev == EV_UNRESOLVED:
            return 2, wall, tau
        if ev >= EV_STICK_BOTTOM:
            status = 1
    return 2, wall, tau


@jit
def _log_derivative(wall, tau, gam, n, L, sc, kappa, instant, rtol):
    s1, w1, t1 = impact_map(wall, tau + FD_STEP, gam, n, L, sc, kappa, instant, rtol)
    s2, w2, t2 = impact_map(wall, tau - FD_STEP, gam, n, L, sc, kappa, instant, rtol)
    if s1 != 0 or s2 != 0 or w1 != w2:
        return -math.inf
    d = abs(t1 - t2) / (2.0 * FD_STEP)
    if d == 0.0:
        return -math.inf
    return math.log(d)


@jit
def classify(gam, n, L, sc, kappa, instant, rtol, cap, rectol):
    """Classify the motion at one point.

    Parameters
    ----------
    gam : float
        Peak acceleration Gamma (dimensionless).
    n : float
        Cohesion number.
    L : float
        Lid height L omega^2 / g.
    sc : float
        Rupture distance s_c omega^2 / g.
    kappa : float
        Willett scale: S = kappa s, kappa = (g / omega^2) sqrt(r / V_b) / 2.
    instant : bool
        Instant rupture (no bridge force once separated).
    rtol : float
        Rupture integration tolerance.
    cap : int
        Cycle cap.
    rectol : float
        Phase tolerance of recurrence (rad).

    Returns
    -------
    state, stick_period, attractor_period, lid_contact, lyapunov, cycles
        ``state`` code (see STATE_CODES); periods in cycles (-1 if none); lid contact of the
        orbit (class II); finite-time Lyapunov exponent of the impact map per cycle (NaN if
        superstable or not applicable); cycles simulated.
    """
    if gam <= n + 1.0:
        return NO_DETACHMENT, -1, -1, False, math.nan, 0.0
    rw = np.zeros(RING, dtype=np.int8)
    rph = np.zeros(RING)
    rT = np.zeros(RING)
    match = np.zeros(PMAX + 1, dtype=np.int64)
    count = 0
    mode = STUCK
    wall = 0
    tau = 0.0
    z = 0.0
    v = 0.0
    off = 0.0
    T0 = -1.0
    flown = False
    lid_excursion = False
    T_lid_release = -1.0
    tcap = cap * TWO_PI
    while True:
        prev_mode = mode
        ev, mode, wall, tau, z, v, off = _advance(
            mode, wall, tau, z, v, off, gam, n, L, sc, kappa, instant, rtol
        )
        T = off + tau
        if ev == EV_RUPTURE_BOTTOM:
            if T0 < 0.0:
                T0 = T
            elif prev_mode == STUCK:
                per = int(round((T - T0) / TWO_PI))
                return STICKING, per, per, lid_excursion, math.nan, (T - T0) / TWO_PI
        elif ev == EV_RUPTURE_LID and prev_mode == STUCK:
            # a release after sticking to the lid always happens at the same phase: the
            # second such release closes a (superstable) periodic orbit exactly
            if T_lid_release >= 0.0:
                per = int(round((T - T_lid_release) / TWO_PI))
                return PERIODIC, -1, per, True, math.nan, (T - T0) / TWO_PI
            T_lid_release = T
        elif ev == EV_FLIGHT:
            flown = True
        elif ev == EV_FAIL_BOTTOM:
            if not flown:
                return NO_DETACHMENT, -1, -1, False, math.nan, (T - T0) / TWO_PI
        elif ev == EV_IMPACT_BOTTOM or ev == EV_IMPACT_LID:
            iw = ev - EV_IMPACT_BOTTOM
            if iw == 1:
                lid_excursion = True
            j = count % RING
            rw[j] = iw
            rph[j] = tau
            rT[j] = T
            count += 1
            pmax = min(PMAX, count - 1)
            for p in range(1, pmax + 1):
                i = (count - 1 - p) % RING
                dph = abs(tau - rph[i])
                dph = min(dph, TWO_PI - dph)
                if rw[i] == iw and dph < rectol:
                    match[p] += 1
                else:
                    match[p] = 0
            for p in range(1, pmax + 1):
                if match[p] >= max(3 * p, 8):
                    i0 = (count - 1 - p) % RING
                    per = int(round((T - rT[i0]) / TWO_PI))
                    lid = False
                    lsum = 0.0
                    for q in range(p):
                        iq = (count - 1 - p + q) % RING
                        if rw[iq] == 1:
                            lid = True
                        lsum += _log_derivative(
                            rw[iq], rph[iq], gam, n, L, sc, kappa, instant, rtol
                        )
                    lyap = lsum / per if per > 0 else math.nan
                    if not math.isfinite(lyap):
                        lyap = math.nan
                    return PERIODIC, -1, per, lid, lyap, (T - T0) / TWO_PI
        elif ev == EV_UNRESOLVED:
            return CHAOTIC, -1, -1, lid_excursion, math.nan, (T - T0) / TWO_PI
        if T0 >= 0.0 and T - T0 > tcap:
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
            lsum += _log_derivative(rw[iq], rph[iq], gam, n, L, sc, kappa, instant, rtol)
        i0 = (count - 1 - w) % RING
        span = (rT[(count - 1) % RING] - rT[i0]) / TWO_PI
        if span > 0.0 and math.isfinite(lsum):
            lyap = lsum / span
    return CHAOTIC, -1, -1, lid, lyap, (T - T0) / TWO_PI


@jit
def simulate_events(gam, n, L, sc, kappa, instant, rtol, cycles, max_events):
    """Event list of the motion from the first departure for ``cycles`` periods.

    Returns
    -------
    kinds : int8 array
    taus, zs, vs : float arrays
        Absolute phase (rad, 0 = start of cycle 0), position and velocity at each event.
    """
    kinds = np.full(max_events, -1, dtype=np.int8)
    taus = np.zeros(max_events)
    zs = np.zeros(max_events)
    vs = np.zeros(max_events)
    if gam <= n + 1.0:
        return kinds[:0], taus[:0], zs[:0], vs[:0]
    mode = STUCK
    wall = 0
    tau = 0.0
    z = 0.0
    v = 0.0
    off = 0.0
    count = 0
    tend = cycles * TWO_PI
    while count < max_events:
        ev, mode, wall, tau, z, v, off = _advance(
            mode, wall, tau, z, v, off, gam, n, L, sc, kappa, instant, rtol
        )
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
