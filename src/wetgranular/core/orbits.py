"""Beyond one orbit from one start: basins, continuation, orbit diagrams, observables (numba).

Built only from the pieces of :mod:`.bounce` (``classify_from``, ``step``, ``impact_map``),
:mod:`~wetgranular.core.drive` and :mod:`.rupture`; nothing there is changed.  Units as everywhere
in ``core``: phase tau = omega t (rad of the fundamental), lengths in g / omega^2, velocities in
g / omega, energies per unit mass in (g / omega)^2.

States of the motion are the 5-tuples ``(mode, wall, tau, z, v)`` of :mod:`.bounce` (modes
STUCK 0, RUPTURING 1, FLYING 2, AFTER_IMPACT 3, STUCK_FAILED 4; wall 0 bottom, 1 lid; tau
absolute phase; z, v lab frame).

Attractor identity (:func:`same_attractor`)
-------------------------------------------
Two orbits are the same attractor when they have the same state code, attractor period and
lid contact and, for a periodic or sticking orbit, the same impacts over one period: the same
number on each wall and every impact phase of one (modulo the drive period ``K_PERIOD``, so
copies shifted by whole drive periods count once) within :data:`SIG_TOL` of an impact phase of
the other on the same wall.  Chaotic orbits are identified by their lid contact only (one
chaotic attractor with and one without lid contact at most), unresolved ones by their reason.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit, pjit, prange
from .bounce import (
    AFTER_IMPACT,
    CHAOS_CYCLES,
    CHAOTIC,
    EV_CHATTER_BOTTOM,
    EV_CHATTER_LID,
    EV_FAIL_BOTTOM,
    EV_FAIL_LID,
    EV_FLIGHT,
    EV_IMPACT_BOTTOM,
    EV_IMPACT_LID,
    EV_RUPTURE_BOTTOM,
    EV_RUPTURE_LID,
    EV_STICK_BOTTOM,
    EV_STICK_LID,
    EV_UNRESOLVED,
    FLYING,
    N_OBS,
    NO_DETACHMENT,
    PERIODIC,
    REBOUND,
    RUPTURING,
    STICKING,
    STUCK,
    STUCK_FAILED,
    UNRESOLVED,
    classify_from,
    classify_from_c,
    classify_obs_c,
    classify_own_c,
    impact_map_c,
    obs_finish,
    start_event,
    step_c,
)
from .bridge import bridge_energy, integrates
from .drive import (
    has_window_c,
    head,
    head_row,
    next_start_after_c,
    next_start_c,
    position,
    position_c,
    velocity,
    velocity_c,
)
from .laws import DRIVE_SINE
from .record import (
    K_AMP,
    K_DRIVE,
    K_L,
    K_PERIOD,
    K_REST_B,
    K_REST_L,
)
from .rupture import rupture_c

__all__ = [
    "MAX_ATTRACTORS",
    "MAX_SIG",
    "SIG_TOL",
    "N_OBS",
    "OBS_NAMES",
    "wall_state",
    "start_state",
    "classify_start",
    "carry_state",
    "carry_state_c",
    "orbit_signature",
    "same_attractor",
    "early_stop_run",
    "basins_grid",
    "continuation_lines",
    "continuation_sweeps",
    "observables",
    "observables_grid",
    "orbit_points",
    "orbit_diagram",
    "cycle_multiplier",
    "bridge_energy",
]

TWO_PI = 2.0 * math.pi
#: Distinct attractors kept per cell (further ones are counted in ``overflow``).
MAX_ATTRACTORS = 16
#: Impacts per period kept in an attractor signature.
MAX_SIG = 64
#: Phase tolerance (rad) of two impacts of the same attractor.
SIG_TOL = 1e-5
#: Release keys (wall, next release phase) remembered per cell by the basin shortcut.
MAX_KEYS = 64
#: Events a flight start is followed before its full classification, waiting for a stick.
PRE_EVENTS = 64
#: Cycles over which a chaotic or unresolved orbit is averaged by :func:`observables`
#: (:data:`.bounce.CHAOS_CYCLES`, shared with the classifier's observables).
#: Observables per cell, in this order (see :func:`observables`).
OBS_NAMES = (
    "bottom_impact_velocity",
    "lid_impact_velocity",
    "dissipated_energy",
    "flight_fraction",
    "stuck_bottom_fraction",
    "stuck_lid_fraction",
    "lid_impact_phase",
    "impact_dissipation",
    "bridge_dissipation",
)
assert N_OBS == len(OBS_NAMES)


@jit
def wall_state(wall, tau, k):
    """Position and velocity of ``wall`` (0 bottom, 1 lid) at phase ``tau``."""
    z = position(tau, k)
    if wall == 1:
        z = z + k[K_L]
    return z, velocity(tau, k)


@jit
def wall_state_c(wall, tau, c, kt):
    """:func:`wall_state` from the record's scalars ``c`` and ``kt`` (:func:`.bounce.step_c`)."""
    z = position_c(tau, c, kt)
    if wall == 1:
        z = z + c[K_L]
    return z, velocity_c(tau, c, kt)


@jit
def start_state(k, start):
    """Absolute start state from one row of a start table.

    ``start`` = (mode, wall, phase, gap, u): mode and wall as in :mod:`.bounce`, the phase as
    a fraction of the drive period ``K_PERIOD`` (so that one table serves every drive), and
    for a flight the gap above the bottom (g / omega^2) and the velocity relative
    to the bottom in units of the fundamental's velocity amplitude ``K_AMP`` (so that one
    table serves every Gamma).  On a wall the gap and velocity are ignored.
    """
    mode = int(start[0])
    wall = int(start[1])
    tau = start[2] * k[K_PERIOD]
    if mode == FLYING:
        zb, vb = wall_state(0, tau, k)
        z = zb + start[3]
        v = vb + start[4] * abs(k[K_AMP])
        if z >= zb + k[K_L]:
            z, v = wall_state(1, tau, k)
            return AFTER_IMPACT, 1, tau, z, v
        return FLYING, 0, tau, z, v
    z, v = wall_state(wall, tau, k)
    return mode, wall, tau, z, v


@jit
def start_state_c(c, kt, start):
    """:func:`start_state` from the record's scalars ``c`` and ``kt`` (same operations)."""
    mode = int(start[0])
    wall = int(start[1])
    tau = start[2] * c[K_PERIOD]
    if mode == FLYING:
        zb, vb = wall_state_c(0, tau, c, kt)
        z = zb + start[3]
        v = vb + start[4] * abs(c[K_AMP])
        if z >= zb + c[K_L]:
            z, v = wall_state_c(1, tau, c, kt)
            return AFTER_IMPACT, 1, tau, z, v
        return FLYING, 0, tau, z, v
    z, v = wall_state_c(wall, tau, c, kt)
    return mode, wall, tau, z, v


@jit
def carry_state(mode, wall, tau, z, v, scale, k):
    """Map the final state of one cell onto the next cell's record (continuation).

    The phase is folded modulo the drive period (the drive is periodic in it).  On a wall
    (stuck, rupturing, just after an impact) the particle is put on the new record's wall at
    the same phase: stuck stays stuck, a rupture or an impact becomes ``AFTER_IMPACT`` (the
    new release window decides whether it leaves at once).  In flight the lab position and
    velocity are kept, rescaled by ``scale`` = omega_new / omega_old (lengths in g / omega^2
    scale by its square, velocities by it); a particle that the new walls would enclose
    is put on the nearer wall as just after an impact.
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return carry_state_c(mode, wall, tau, z, v, scale, head(k), None)
    return carry_state_c(mode, wall, tau, z, v, scale, head(k), k)


@jit
def carry_state_c(mode, wall, tau, z, v, scale, c, kt):
    """:func:`carry_state` from the record's scalars ``c`` and ``kt`` (same operations)."""
    P = c[K_PERIOD]
    tau = tau % P
    if mode == STUCK or mode == STUCK_FAILED:
        zw, vw = wall_state_c(wall, tau, c, kt)
        return mode, wall, tau, zw, vw
    if mode == FLYING:
        z = z * scale * scale
        v = v * scale
        zb, vb = wall_state_c(0, tau, c, kt)
        if z <= zb:
            return AFTER_IMPACT, 0, tau, zb, vb
        if z >= zb + c[K_L]:
            zl, vl = wall_state_c(1, tau, c, kt)
            return AFTER_IMPACT, 1, tau, zl, vl
        return FLYING, 0, tau, z, v
    zw, vw = wall_state_c(wall, tau, c, kt)
    return AFTER_IMPACT, wall, tau, zw, vw


@jit
def classify_start(k, mode, wall, tau, z, v):
    """:func:`.bounce.classify_from` for any start (continuation, basin, attractor state).

    The classifier reads its labels off the events of the closing period (see
    :func:`.bounce._classify_from_c`), so that a start whose first rupture fails, or an orbit
    that sticks to both walls, is labelled the same from every start; this wrapper is kept
    for the callers that name it.
    """
    return classify_from(k, mode, wall, tau, z, v)


@jit
def _step_obs(mode, wall, tau, z, v, k):
    """:func:`.bounce.step`, plus the gap rate at a failed rupture's re-contact.

    Returns (event, mode, wall, tau, z, v, u): ``u`` the gap rate (g / omega) with which the
    particle hits the wall again when a rupture fails (0 otherwise).
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return _step_obs_c(mode, wall, tau, z, v, head(k), None)
    return _step_obs_c(mode, wall, tau, z, v, head(k), k)


@jit
def _step_obs_c(mode, wall, tau, z, v, c, kt):
    """:func:`_step_obs` from the record's scalars ``c`` and ``kt`` (:func:`.bounce.step_c`)."""
    if mode == RUPTURING and integrates(c):
        sig = 1.0 if wall == 0 else -1.0
        bouncy = c[K_REST_B] > 0.0 or c[K_REST_L] > 0.0
        u0 = 0.0
        if bouncy:  # a rupture after a rebound starts with the rebound's gap rate
            u0 = max(0.0, sig * (v - velocity_c(tau, c, kt)))
        status, t, s, u = rupture_c(sig, tau, c, kt, u0)
        zw, vw = wall_state_c(wall, t, c, kt)
        if status == 1:
            if wall == 0:
                return EV_FLIGHT, FLYING, wall, t, zw + s, vw + u, 0.0
            return EV_FLIGHT, FLYING, wall, t, zw - s, vw - u, 0.0
        if status == 0:
            e = c[K_REST_B] if wall == 0 else c[K_REST_L]
            if bouncy and e > 0.0 and u < 0.0:  # back with a gap rate: an impact (bounce.step)
                w = -e * u
                if w > 0.0:
                    return EV_IMPACT_BOTTOM + wall, REBOUND, wall, t, zw, vw + sig * w, 0.0
                return EV_IMPACT_BOTTOM + wall, AFTER_IMPACT, wall, t, zw, vw, 0.0
            return EV_FAIL_BOTTOM + wall, STUCK_FAILED, wall, t, zw, vw, u
        return EV_UNRESOLVED, STUCK, wall, t, zw, vw, 0.0
    ev, mode, wall, tau, z, v = step_c(mode, wall, tau, z, v, c, kt)
    return ev, mode, wall, tau, z, v, 0.0


#: Half-width (rad) of the search for the recurrence of the start event around one period.
RECUR_WINDOW = 0.5


@jit
def period_events(k, period, mode, wall, tau, z, v, kinds, times, rel):
    """The events of one period of the orbit through a state: the one window rule.

    :doc:`/guide/model`: the events of one period are those in ``[tau, tau + period)`` from
    any point of the orbit, the recurring event counted once.  Here the window starts just
    after the state's own event (:func:`start_event`) and ends with that event's recurrence:
    the first event of the same kind after the state whose absolute phase is nearest to
    ``tau + 2 pi period`` (within :data:`RECUR_WINDOW`).  Events at the same phase as the
    state but after it in the sequence (a rupture right after an impact) are inside; their
    recurrences after the closing event are outside.  Every event of the period is therefore
    counted exactly once, whatever kind of event the state follows (an impact on the lid at
    the end of a window included).

    Parameters
    ----------
    k : float array
        Record of the point.
    period : int
        Period of the orbit (cycles of the fundamental, >= 1).
    mode, wall, tau, z, v
        A state on the orbit (absolute phase).
    kinds : int8 array
    times, rel : float arrays
        Filled with the events: code, absolute phase (rad) and, for an impact, the speed
        relative to the wall just before it (g / omega; for a failed rupture the gap rate at
        re-contact; 0 otherwise).  Their length bounds the events followed.

    Returns
    -------
    n : int
        Number of events of the period (``kinds[:n]``).
    closed : bool
        The start event recurred; if not (the state is not on a period-``period`` orbit,
        or the buffer was too short) ``n`` counts the events in ``(tau, tau + 2 pi period]``.
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return period_events_c(head(k), None, period, mode, wall, tau, z, v, kinds, times, rel)
    return period_events_c(head(k), k, period, mode, wall, tau, z, v, kinds, times, rel)


@jit
def period_events_c(c, kt, period, mode, wall, tau, z, v, kinds, times, rel):
    """:func:`period_events` from the record's scalars ``c`` and ``kt`` (the rule itself)."""
    e0 = start_event(mode, wall)
    tend = tau + period * TWO_PI
    cnt = fill_events_c(c, kt, mode, wall, tau, z, v, tend + RECUR_WINDOW, kinds, times, rel)
    best = -1
    dbest = RECUR_WINDOW
    for i in range(cnt):
        if kinds[i] == e0 and abs(times[i] - tend) < dbest:
            dbest = abs(times[i] - tend)
            best = i
    if best >= 0:
        return best + 1, True
    n = 0
    while n < cnt and times[n] <= tend:
        n += 1
    return n, False


@jit
def fill_events(k, mode, wall, tau, z, v, tstop, kinds, times, rel):
    """The events after a state up to the absolute phase ``tstop`` (see :func:`period_events`).

    Stops early at an unresolved event or when the buffers are full; returns the count.
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return fill_events_c(head(k), None, mode, wall, tau, z, v, tstop, kinds, times, rel)
    return fill_events_c(head(k), k, mode, wall, tau, z, v, tstop, kinds, times, rel)


@jit
def fill_events_c(c, kt, mode, wall, tau, z, v, tstop, kinds, times, rel):
    """:func:`fill_events` from the record's scalars ``c`` and ``kt``."""
    tf = tau  # start of the current flight
    vf = v
    wlast = 0.0  # rebound speed of the last impact (restitution)
    cnt = 0
    nmax = kinds.shape[0]
    t = tau
    while cnt < nmax:
        ev, mode, wall, t, z, v, u = _step_obs_c(mode, wall, t, z, v, c, kt)
        if t > tstop or ev == EV_UNRESOLVED:
            break
        r = 0.0
        if ev == EV_FLIGHT:
            tf = t
            vf = v
        elif ev == EV_IMPACT_BOTTOM or ev == EV_IMPACT_LID:
            e = c[K_REST_B] if ev == EV_IMPACT_BOTTOM else c[K_REST_L]
            if e > 0.0:  # the rebound (the event's velocity) is e times the approach
                wlast = abs(v - velocity_c(t, c, kt))
                r = wlast / e
            else:
                r = abs(vf - (t - tf) - v)
        elif ev == EV_CHATTER_BOTTOM or ev == EV_CHATTER_LID:
            r = wlast  # the summed bounces dissipate the rebound's whole energy
        elif ev == EV_FAIL_BOTTOM or ev == EV_FAIL_LID:
            r = abs(u)
        kinds[cnt] = ev
        times[cnt] = t
        rel[cnt] = r
        cnt += 1
    return cnt


@jit
def period_buffers(period):
    """Event buffers for :func:`period_events` of a period of ``period`` cycles."""
    m = 64 * max(period, 1) + 128
    return np.empty(m, dtype=np.int8), np.empty(m), np.empty(m)


@jit
def period_flags(kinds, n):
    """(any flight, any bottom stick, any lid impact) among the events ``kinds[:n]``."""
    flies = False
    sticks = False
    lid = False
    for i in range(n):
        ev = kinds[i]
        if ev == EV_FLIGHT:
            flies = True
        elif ev == EV_STICK_BOTTOM or ev == EV_FAIL_BOTTOM:
            sticks = True
        elif ev == EV_IMPACT_LID:
            lid = True
    return flies, sticks, lid


@jit
def orbit_signature(k, state, period, mode, wall, tau, z, v, sig_w, sig_ph):
    """Impacts over one period of the orbit through a state (for attractor identity).

    Fills ``sig_w`` (walls) and ``sig_ph`` (phases modulo the drive period) with the impacts
    of one period (:func:`period_events`, the one window rule) and returns (their number,
    lid contact): at most MAX_SIG are kept, the count is the true one; the lid contact is
    that of the orbit itself (``classify_from`` reports lid contact since its start, which
    from a start other than rest on the bottom may include a transient).  (0, False) for
    states without a period.
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return orbit_signature_c(
            head(k), None, state, period, mode, wall, tau, z, v, sig_w, sig_ph
        )
    return orbit_signature_c(head(k), k, state, period, mode, wall, tau, z, v, sig_w, sig_ph)


@jit
def orbit_signature_c(c, kt, state, period, mode, wall, tau, z, v, sig_w, sig_ph):
    """:func:`orbit_signature` from the record's scalars ``c`` and ``kt``."""
    if period <= 0 or (state != PERIODIC and state != STICKING):
        return 0, False
    P = c[K_PERIOD]
    kinds, times, rel = period_buffers(period)
    n, _ = period_events_c(c, kt, period, mode, wall, tau, z, v, kinds, times, rel)
    cnt = 0
    lid = False
    for i in range(n):
        ev = kinds[i]
        if ev == EV_IMPACT_BOTTOM or ev == EV_IMPACT_LID:
            if cnt < MAX_SIG:
                sig_w[cnt] = ev - EV_IMPACT_BOTTOM
                sig_ph[cnt] = times[i] % P
            if ev == EV_IMPACT_LID:
                lid = True
            cnt += 1
    return cnt, lid


@jit
def _circ(a, b, P):
    d = abs(a - b) % P
    return min(d, P - d)


@jit
def same_attractor(P, s1, p1, l1, r1, n1, w1, ph1, s2, p2, l2, r2, n2, w2, ph2):
    """Whether two orbits are the same attractor (see the module docstring).

    ``s`` state, ``p`` attractor period, ``l`` lid contact, ``r`` reason, ``n`` impacts per
    period and ``w``, ``ph`` their walls and phases (from :func:`orbit_signature`).
    """
    if s1 != s2 or l1 != l2:
        return False
    if s1 == UNRESOLVED:
        return r1 == r2
    if s1 == CHAOTIC or s1 == NO_DETACHMENT:
        return True
    if p1 != p2 or n1 != n2:
        return False
    m = min(n1, MAX_SIG)
    nb1 = 0
    nb2 = 0
    for i in range(m):
        nb1 += w1[i] == 0
        nb2 += w2[i] == 0
    if nb1 != nb2:
        return False
    for i in range(m):
        found = False
        for j in range(m):
            if w1[i] == w2[j] and _circ(ph1[i], ph2[j], P) < SIG_TOL:
                found = True
                break
        if not found:
            return False
    return True


@jit
def early_stop_run(confidence, min_fraction):
    """Starts in a row without a new attractor after which a cell stops (the early stop).

    After ``n`` independent starts in a row that reached only attractors already found, the
    probability that an attractor whose basin holds a fraction >= ``min_fraction`` of the
    starts was missed by all of them is at most (1 - ``min_fraction``)^n; the cell stops at
    the smallest ``n`` with (1 - min_fraction)^n <= 1 - ``confidence``, i.e.
    ``n = ceil(log(1 - confidence) / log(1 - min_fraction))``.  Returns -1 (no early stop:
    every start is used) for ``confidence`` >= 1 or ``min_fraction`` <= 0.
    """
    if confidence >= 1.0 or min_fraction <= 0.0:
        return -1
    if confidence <= 0.0 or min_fraction >= 1.0:
        return 1
    n = math.ceil(math.log(1.0 - confidence) / math.log(1.0 - min_fraction) - 1e-12)
    return max(int(n), 1)


@jit
def _basins_cell(c, kt, starts, run, cnt, st, sp, ap, lc, ly, why, end, sw, sph, sn):
    """Attractors of one record from the starts; fills the per-attractor arrays in place.

    ``c``, ``kt`` the record as the event loop reads it (:func:`.bounce.step_c`).  The starts
    are taken in order; with ``run`` > 0 the cell stops after ``run`` starts in a row that
    found no new attractor (:func:`early_stop_run`).

    Returns (number of distinct attractors, starts whose attractor did not fit the table,
    starts used, starts since the last new attractor).
    """
    na = 0
    over = 0
    since = 0
    used = 0
    tw = np.zeros(MAX_SIG, dtype=np.int8)
    tph = np.zeros(MAX_SIG)
    P = c[K_PERIOD]
    kw = np.zeros(MAX_KEYS, dtype=np.int8)
    kph = np.zeros(MAX_KEYS)
    ka = np.zeros(MAX_KEYS, dtype=np.int64)
    nk = 0
    for j in range(starts.shape[0]):
        if run > 0 and since >= run:
            break
        used += 1
        since += 1
        mode, wall, tau, z, v = start_state_c(c, kt, starts[j])
        # Shortcut: a particle stuck on wall w whose next release is at phase t (mod the
        # drive period) has the same future as any other such particle, so the first time a
        # start sticks, its attractor is that of the release key (w, t mod P) if known.
        hit = -1
        key = 0.0
        if mode != STUCK and mode != STUCK_FAILED:
            for _ in range(PRE_EVENTS):
                ev, mode, wall, tau, z, v = step_c(mode, wall, tau, z, v, c, kt)
                if ev == EV_UNRESOLVED or mode == STUCK or mode == STUCK_FAILED:
                    break
        stuck = mode == STUCK or mode == STUCK_FAILED
        if stuck and not has_window_c(wall, c, kt):
            # stuck on a wall that has no release window: held there for ever (a shortcut:
            # the classifier reports the same, tests/core/test_no_release_window.py)
            s = NO_DETACHMENT
            lcj = wall == 1
            hit = -1
            for a in range(na):
                if st[a] == NO_DETACHMENT and lc[a] == lcj:
                    hit = a
                    break
            if hit >= 0:
                cnt[hit] += 1
                continue
            since = 0
            if na == MAX_ATTRACTORS:
                over += 1
                continue
            cnt[na] = 1
            st[na] = s
            sp[na] = -1
            ap[na] = -1
            lc[na] = lcj
            ly[na] = math.nan
            why[na] = 0
            end[na, 0] = mode
            end[na, 1] = wall
            end[na, 2] = tau
            end[na, 3] = z
            end[na, 4] = v
            sn[na] = 0
            na += 1
            continue
        if stuck:
            if mode == STUCK:
                t = next_start_c(wall, tau, c, kt)
            else:
                t = next_start_after_c(wall, tau, c, kt)
            key = t % P
            for q in range(nk):
                if kw[q] == wall and _circ(kph[q], key, P) < 1e-9:
                    hit = ka[q]
                    break
        if hit >= 0:
            cnt[hit] += 1
            continue
        # the attractor of this very start (no retry from the other window starts: a held
        # start's own attractor is held; the starts that leave are starts of their own)
        s, spj, apj, lcj, lyj, _, whyj, e = classify_own_c(c, kt, mode, wall, tau, z, v)
        e0 = int(e[0])
        e1 = int(e[1])
        nimp, lido = orbit_signature_c(c, kt, s, apj, e0, e1, e[2], e[3], e[4], tw, tph)
        if s == PERIODIC or s == STICKING:
            lcj = lido
        hit = -1
        for a in range(na):
            if same_attractor(
                P, s, apj, lcj, whyj, nimp, tw, tph,
                st[a], ap[a], lc[a], why[a], sn[a], sw[a], sph[a],
            ):  # fmt: skip
                hit = a
                break
        if hit >= 0:
            cnt[hit] += 1
            if stuck and nk < MAX_KEYS:
                kw[nk] = wall
                kph[nk] = key
                ka[nk] = hit
                nk += 1
            continue
        since = 0  # a new attractor (kept, or counted in the overflow)
        if na == MAX_ATTRACTORS:
            over += 1
            continue
        if stuck and nk < MAX_KEYS:
            kw[nk] = wall
            kph[nk] = key
            ka[nk] = na
            nk += 1
        cnt[na] = 1
        st[na] = s
        sp[na] = spj
        ap[na] = apj
        lc[na] = lcj
        ly[na] = lyj
        why[na] = whyj
        end[na, 0] = e[0]
        end[na, 1] = e[1]
        end[na, 2] = e[2]
        end[na, 3] = e[3]
        end[na, 4] = e[4]
        sn[na] = nimp
        for i in range(min(nimp, MAX_SIG)):
            sw[na, i] = tw[i]
            sph[na, i] = tph[i]
        na += 1
    return na, over, used, since


@pjit
def basins_grid(K, ok, starts, run, fourier):
    """Distinct attractors and their basins for every record (row) of ``K``.

    One compiled loop over the cells, each on the kernel's scalar form of its record
    (:func:`.bounce.classify_from_c`, :func:`.bounce.step_c`).

    Parameters
    ----------
    K : 2-D float array
        Prepared records, one per cell.
    ok : bool array
        Rows whose record could be prepared (others: one unresolved attractor).
    starts : 2-D float array, shape (n, 5)
        Start table (see :func:`start_state`), taken in order.
    run : int
        Early stop: a cell stops after ``run`` starts in a row that found no new attractor
        (:func:`early_stop_run`); <= 0 uses every start.
    fourier : None or bool
        None when every row is a plain sine drive (only the sine event loop is compiled),
        True otherwise (the Fourier event loop, for any drive).

    Returns
    -------
    n_attr : int32 (m,)
        Distinct attractors found (<= MAX_ATTRACTORS).
    overflow : int32 (m,)
        Starts whose attractor was not kept (the table was full).
    count, state, stick_period, attractor_period, lid, lyap, reason : (m, MAX_ATTRACTORS)
        Per attractor, in order of first discovery: starts that reached it, state code, stick
        period, attractor period (-1: none), lid contact, Lyapunov exponent (NaN: none),
        reason code.
    end : float (m, MAX_ATTRACTORS, 5)
        A state on each attractor (where its classification stopped).
    used : int32 (m,)
        Starts used (the first ``used`` rows of ``starts``).
    since : int32 (m,)
        Starts after the last new attractor (the run that stopped the cell, or the
        starts left when the table ran out).
    """
    m = K.shape[0]
    A = MAX_ATTRACTORS
    n_attr = np.zeros(m, dtype=np.int32)
    overflow = np.zeros(m, dtype=np.int32)
    used = np.zeros(m, dtype=np.int32)
    since = np.zeros(m, dtype=np.int32)
    cnt = np.zeros((m, A), dtype=np.int32)
    st = np.zeros((m, A), dtype=np.int8)
    sp = np.full((m, A), -1, dtype=np.int32)
    ap = np.full((m, A), -1, dtype=np.int32)
    lc = np.zeros((m, A), dtype=np.bool_)
    ly = np.full((m, A), np.nan)
    why = np.zeros((m, A), dtype=np.int8)
    end = np.zeros((m, A, 5))
    for i in prange(m):
        if not ok[i]:
            n_attr[i] = 1
            cnt[i, 0] = starts.shape[0]
            used[i] = starts.shape[0]
            st[i, 0] = UNRESOLVED
            why[i, 0] = 2
            continue
        sw = np.zeros((A, MAX_SIG), dtype=np.int8)
        sph = np.zeros((A, MAX_SIG))
        sn = np.zeros(A, dtype=np.int64)
        if fourier is None:
            r = _basins_cell(
                head_row(K, i), None, starts, run,
                cnt[i], st[i], sp[i], ap[i], lc[i], ly[i], why[i], end[i], sw, sph, sn,
            )  # fmt: skip
        else:
            r = _basins_cell(
                head(K[i]), K[i], starts, run,
                cnt[i], st[i], sp[i], ap[i], lc[i], ly[i], why[i], end[i], sw, sph, sn,
            )  # fmt: skip
        n_attr[i] = r[0]
        overflow[i] = r[1]
        used[i] = r[2]
        since[i] = r[3]
    return n_attr, overflow, cnt, st, sp, ap, lc, ly, why, end, used, since


@jit
def _continue_cell(c, kt, have, mode, wall, tau, z, v, scale, obs, q):
    """One cell of a continuation line: carry the state over, classify (and observables).

    ``obs`` None (pruned) or the (m, N_OBS) observables, row ``q`` filled.
    """
    if have:
        mode, wall, tau, z, v = carry_state_c(mode, wall, tau, z, v, scale, c, kt)
    else:
        mode, wall, tau, z, v = np.int64(STUCK), np.int64(0), 0.0, 0.0, 0.0
    if obs is None:
        return classify_from_c(c, kt, mode, wall, tau, z, v)
    if q < 0:
        return classify_from_c(c, kt, mode, wall, tau, z, v)
    return classify_obs_c(c, kt, mode, wall, tau, z, v, obs[q])


@jit
def _continue_line(K, ok, line, omega, o, state, stick, attr, lid, lyap, end, obs):
    """Classify the cells of one line in order, each from the previous cell's final state.

    Results go to entry ``o * m + i`` of the flat outputs (m cells, sweep ``o``); the
    observables (``obs`` not None) only for sweep 0.
    """
    m = K.shape[0]
    have = False
    mode = np.int64(STUCK)
    wall = np.int64(0)
    tau = 0.0
    z = 0.0
    v = 0.0
    prev = -1
    for j in range(line.shape[0]):
        i = line[j]
        if i < 0:
            continue
        q = o * m + i
        if not ok[i]:
            state[q] = UNRESOLVED
            have = False
            continue
        scale = omega[i] / omega[prev] if have else 1.0
        qo = i if o == 0 else -1
        # the classifier's lid contact is that of the closing period (the window rule of
        # period_events, tests/test_label_oracle.py): no second simulation of the period
        if K[i, K_DRIVE] == DRIVE_SINE:  # no view of the row, no array down the kernel
            s, sp, ap, lc, ly, _, _, e = _continue_cell(
                head_row(K, i), None, have, mode, wall, tau, z, v, scale, obs, qo
            )
        else:
            s, sp, ap, lc, ly, _, _, e = _continue_cell(
                head(K[i]), K[i], have, mode, wall, tau, z, v, scale, obs, qo
            )
        state[q] = s
        stick[q] = sp
        attr[q] = ap
        lid[q] = lc
        lyap[q] = ly
        mode = np.int64(e[0])
        wall = np.int64(e[1])
        tau = e[2]
        z = e[3]
        v = e[4]
        end[q, 0] = e[0]
        end[q, 1] = e[1]
        end[q, 2] = e[2]
        end[q, 3] = e[3]
        end[q, 4] = e[4]
        have = True
        prev = i


@pjit
def continuation_lines(K, ok, lines, omega):
    """Classify cells in sequence along lines, each cell starting where the previous stopped.

    Parameters
    ----------
    K : 2-D float array
        Prepared records, one per cell (flat); for sine drives the scalar slots suffice
        (``N_HEAD`` columns).
    ok : bool array
        Rows whose record could be prepared.
    lines : 2-D int array, shape (nlines, length)
        Cell indices of each line in the order of the continuation (-1 pads).  The first
        cell of a line starts at rest on the bottom at phase 0 (today's start).
    omega : float array
        Angular frequency (any unit) of each cell, to rescale a flight between cells.

    Returns
    -------
    state, stick, attractor, lid, lyap : arrays per cell, as :func:`.grid.classify_grid`
    end : float (m, 5)
        Final state of every cell (what the next cell started from).
    """
    m = K.shape[0]
    state = np.zeros(m, dtype=np.int8)
    stick = np.full(m, -1, dtype=np.int32)
    attr = np.full(m, -1, dtype=np.int32)
    lid = np.zeros(m, dtype=np.bool_)
    lyap = np.full(m, np.nan)
    end = np.zeros((m, 5))
    for li in prange(lines.shape[0]):
        _continue_line(K, ok, lines[li], omega, 0, state, stick, attr, lid, lyap, end, None)
    return state, stick, attr, lid, lyap, end


@pjit
def continuation_sweeps(K, ok, lines, sweep, nsweeps, omega, observe):
    """Several continuations of the same cells in one parallel loop, observables optional.

    Like :func:`continuation_lines`, but line ``li`` belongs to sweep ``sweep[li]`` (0 ..
    ``nsweeps - 1``; e.g. the lines of the up sweep and, reversed, of the down sweep) and
    writes that sweep's results; all lines share one loop over the threads.  With
    ``observe`` the observables of sweep 0 are accumulated inside the classifier
    (:func:`.bounce.classify_obs_c`), with no second simulation.

    Returns
    -------
    state, stick, attractor, lid, lyap : arrays (nsweeps, m)
    end : float (nsweeps, m, 5)
    obs : float (m, N_OBS)
        Observables of sweep 0 (NaN where not computed, or everywhere without ``observe``).
    """
    m = K.shape[0]
    n = nsweeps * m
    state = np.zeros(n, dtype=np.int8)
    stick = np.full(n, -1, dtype=np.int32)
    attr = np.full(n, -1, dtype=np.int32)
    lid = np.zeros(n, dtype=np.bool_)
    lyap = np.full(n, np.nan)
    end = np.zeros((n, 5))
    obs = np.full((m if observe else 0, N_OBS), np.nan)
    for li in prange(lines.shape[0]):
        o = sweep[li]
        if observe:
            _continue_line(K, ok, lines[li], omega, o, state, stick, attr, lid, lyap, end, obs)
        else:
            _continue_line(K, ok, lines[li], omega, o, state, stick, attr, lid, lyap, end, None)
    shape = (nsweeps, m)
    return (
        state.reshape(shape),
        stick.reshape(shape),
        attr.reshape(shape),
        lid.reshape(shape),
        lyap.reshape(shape),
        end.reshape((nsweeps, m, 5)),
        obs,
    )


# --- observables --------------------------------------------------------------------------


@jit
def _event_wall(ev):
    """Wall (0 bottom, 1 lid) of an event other than a flight start."""
    if ev == EV_RUPTURE_BOTTOM or ev == EV_IMPACT_BOTTOM or ev == EV_STICK_BOTTOM:
        return 0
    if ev == EV_FAIL_BOTTOM or ev == EV_CHATTER_BOTTOM:
        return 0
    return 1


@jit
def observables(k, state, period, mode, wall, tau, z, v, out):
    """Averages over the attractor through a state, written into ``out`` (N_OBS values).

    A periodic or sticking orbit is averaged over the events of one period
    (:func:`period_events`, the one window rule: every impact of the period counted once);
    a chaotic or unresolved one over the events of CHAOS_CYCLES cycles from the state (which
    must lie on the attractor, e.g. the end state of :func:`.bounce.classify_from`).
    ``out`` (dimensionless; see OBS_NAMES)::

        0, 1  mean speed of bottom / lid impacts relative to the wall (g / omega; NaN if none)
        2     energy dissipated per cycle of the fundamental per unit mass ((g / omega)^2):
              impacts (completely inelastic, 1/2 (v - v_wall)^2 each, including the re-contact
              after a failed rupture) plus the bridge energy lost at each rupture
              (with a restitution e: (1 - e^2) / 2 (v - v_wall)^2 per impact, and the
              rebound's 1/2 w^2 at the end of a chatter summed in closed form)
        3-5   fractions of the time in flight, attached to the bottom, attached to the lid
              (attached: in contact or held by stretching bridges)
        6     circular mean of the lid impact phases modulo 2 pi (rad; NaN if none)
        7, 8  the two parts of 2: impacts, bridge ruptures (per cycle)

    Returns the cycles averaged over (0 if none).
    """
    for i in range(N_OBS):
        out[i] = 0.0
    out[0] = math.nan
    out[1] = math.nan
    out[6] = math.nan
    if state == NO_DETACHMENT:
        # held for ever on the wall of the state (the lid: a start that reached it)
        out[5 if wall == 1 else 4] = 1.0
        return 0.0
    periodic = period > 0 and (state == PERIODIC or state == STICKING)
    cycles = period if periodic else CHAOS_CYCLES
    if periodic:
        kinds, times, rel = period_buffers(period)
    else:
        m = 1000 * CHAOS_CYCLES + 1000
        kinds = np.empty(m, dtype=np.int8)
        times = np.empty(m)
        rel = np.empty(m)
    if periodic:
        n, closed = period_events(k, cycles, mode, wall, tau, z, v, kinds, times, rel)
        tend = times[n - 1] if (closed and n > 0) else tau + cycles * TWO_PI
    else:
        tend = tau + cycles * TWO_PI
        n = fill_events(k, mode, wall, tau, z, v, tend, kinds, times, rel)
    ub = bridge_energy(k)
    t_flight = 0.0
    t_bottom = 0.0
    t_lid = 0.0
    n_b = 0
    n_l = 0
    sum_b = 0.0
    sum_l = 0.0
    cs = 0.0
    sn = 0.0
    d_imp = 0.0
    d_br = 0.0
    t = tau
    flying = mode == FLYING
    w = wall
    for i in range(n + 1):
        te = tend if i == n else min(times[i], tend)
        dt = te - t
        if flying:
            t_flight += dt
        elif w == 0:
            t_bottom += dt
        else:
            t_lid += dt
        if i == n:
            break
        ev = kinds[i]
        t = te
        if ev == EV_FLIGHT:
            flying = True
            d_br += ub
            continue
        flying = False
        w = _event_wall(ev)
        if ev == EV_IMPACT_BOTTOM or ev == EV_IMPACT_LID:
            r = rel[i]
            e = k[K_REST_B] if ev == EV_IMPACT_BOTTOM else k[K_REST_L]
            if e > 0.0:
                d_imp += 0.5 * r * r * (1.0 - e * e)
            else:
                d_imp += 0.5 * r * r
            if ev == EV_IMPACT_BOTTOM:
                n_b += 1
                sum_b += r
            else:
                n_l += 1
                sum_l += r
                cs += math.cos(times[i])
                sn += math.sin(times[i])
        elif ev == EV_FAIL_BOTTOM or ev == EV_FAIL_LID:
            d_imp += 0.5 * rel[i] * rel[i]
        elif ev == EV_CHATTER_BOTTOM or ev == EV_CHATTER_LID:
            d_imp += 0.5 * rel[i] * rel[i]
    span = t_flight + t_bottom + t_lid
    if span <= 0.0:
        return 0.0
    obs_finish(out, t_flight, t_bottom, t_lid, n_b, sum_b, n_l, sum_l, cs, sn, d_imp, d_br)
    return span / TWO_PI


@pjit
def observables_grid(K, ok, state, period, end):
    """:func:`observables` for every cell; ``end`` (m, 5) a state on each cell's attractor.

    Returns a (m, N_OBS) float array (NaN rows where the record could not be prepared).
    """
    m = K.shape[0]
    out = np.full((m, N_OBS), np.nan)
    for i in prange(m):
        if not ok[i]:
            continue
        observables(
            K[i],
            state[i],
            period[i],
            int(end[i, 0]),
            int(end[i, 1]),
            end[i, 2],
            end[i, 3],
            end[i, 4],
            out[i],
        )
    return out


# --- orbit (bifurcation) diagrams -----------------------------------------------------------


@jit
def orbit_points(k, mode, wall, tau, z, v, m, ph, wl, stk, period=0):
    """The next ``m`` impacts from a state: phase modulo the drive period, wall, stick flag.

    A state just after an impact counts as the first impact.

    ``stk[i]`` is True when the particle sticks to the wall after impact i (it lands outside
    the wall's release window).  With ``period`` > 0 (cycles of a periodic orbit through the
    state) only one period is simulated and its impacts are repeated.  Returns the number of
    impacts found (< m if the motion stopped: an unresolved event, or more than 64 events
    without an impact, e.g. bridges that never break).
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return orbit_points_c(head(k), None, mode, wall, tau, z, v, m, ph, wl, stk, period)
    return orbit_points_c(head(k), k, mode, wall, tau, z, v, m, ph, wl, stk, period)


@jit
def orbit_points_c(c, kt, mode, wall, tau, z, v, m, ph, wl, stk, period):
    """:func:`orbit_points` from the record's scalars ``c`` and ``kt`` (same operations)."""
    P = c[K_PERIOD]
    if period > 0 and m > 0:
        return _period_points_c(c, kt, mode, wall, tau, z, v, m, ph, wl, stk, period)
    cnt = 0
    last = -1
    idle = 0
    tend = math.inf
    if mode == AFTER_IMPACT and m > 0:  # the state is an impact: it is the first one
        ph[0] = tau % P
        wl[0] = wall
        stk[0] = False
        last = 0
        cnt = 1
    for _ in range(64 * m + 64):
        ev, mode, wall, tau, z, v = step_c(mode, wall, tau, z, v, c, kt)
        if ev == EV_UNRESOLVED or idle > 64:
            break
        idle += 1
        if ev == EV_STICK_BOTTOM or ev == EV_STICK_LID:
            if last >= 0:
                stk[last] = True
            if cnt >= m:
                break
        elif ev == EV_IMPACT_BOTTOM or ev == EV_IMPACT_LID:
            if cnt >= m or tau >= tend:
                break
            idle = 0
            ph[cnt] = tau % P
            wl[cnt] = ev - EV_IMPACT_BOTTOM
            stk[cnt] = False
            last = cnt
            cnt += 1
        elif ev == EV_RUPTURE_BOTTOM or ev == EV_RUPTURE_LID:
            if cnt >= m or tau >= tend:
                break
    return cnt


@jit
def _period_points_c(c, kt, mode, wall, tau, z, v, m, ph, wl, stk, period):
    """:func:`orbit_points` of a periodic orbit: one period's impacts, repeated.

    The impacts are those of :func:`period_events` (the one window rule), the state's own
    impact first.
    """
    P = c[K_PERIOD]
    kinds, times, rel = period_buffers(period)
    n, closed = period_events_c(c, kt, period, mode, wall, tau, z, v, kinds, times, rel)
    if n == 0:
        return 0
    cnt = 0
    # the state's own impact is the last event of the period (its recurrence): first here
    rot = n - 1 if (mode == AFTER_IMPACT and closed) else -1
    for q in range(n + 1):
        i = rot if q == 0 else q - 1
        if i < 0 or (q > 0 and i == rot):
            continue
        ev = kinds[i]
        if ev != EV_IMPACT_BOTTOM and ev != EV_IMPACT_LID:
            continue
        if cnt >= m:
            break
        nxt = kinds[(i + 1) % n]
        ph[cnt] = times[i] % P
        wl[cnt] = ev - EV_IMPACT_BOTTOM
        stk[cnt] = nxt == EV_STICK_BOTTOM or nxt == EV_STICK_LID
        cnt += 1
    if cnt == 0:
        return 0
    # a periodic orbit repeats its impacts of one period exactly (to the recurrence
    # tolerance): the remaining ones are copies
    per = cnt
    for i in range(per, m):
        ph[i] = ph[i % per]
        wl[i] = wl[i % per]
        stk[i] = stk[i % per]
    return m


@pjit
def orbit_diagram(K, ok, m, continuation, order, fourier=True):
    """Impact phases of the attractor at each record (row) of ``K``.

    Parameters
    ----------
    K : 2-D float array
        Prepared records (one per value of the swept parameter).
    ok : bool array
        Rows whose record could be prepared.
    m : int
        Impacts recorded per record after the transient (the classification).
    continuation : bool
        Start each record in ``order`` where the previous one stopped (sequential) instead
        of at rest on the bottom (parallel).
    order : int array
        Order of the records in the continuation.
    fourier : None or bool
        None when every record is a plain sine drive (only the sine event loop is
        compiled), True otherwise (the event loop of any drive).

    Returns
    -------
    phase : float (r, m)
        Impact phases modulo the drive period (NaN where fewer impacts).
    wall : int8 (r, m)
        0 bottom, 1 lid, -1 none.
    stuck : bool (r, m)
        The particle sticks after the impact.
    state, attractor, lyap : per record, as :func:`.grid.classify_grid`
    """
    r = K.shape[0]
    phase = np.full((r, m), np.nan)
    wall = np.full((r, m), -1, dtype=np.int8)
    stuck = np.zeros((r, m), dtype=np.bool_)
    state = np.zeros(r, dtype=np.int8)
    attr = np.full(r, -1, dtype=np.int32)
    lyap = np.full(r, np.nan)
    nth = 1 if continuation else r
    for t in prange(nth):
        have = False
        mo = STUCK
        wa = 0
        ta = 0.0
        zz = 0.0
        vv = 0.0
        lo = t if not continuation else 0
        hi = t + 1 if not continuation else r
        for q in range(lo, hi):
            i = order[q]
            if not ok[i]:
                state[i] = UNRESOLVED
                have = False
                continue
            if not have:
                mo, wa, ta, zz, vv = np.int64(STUCK), np.int64(0), 0.0, 0.0, 0.0
            if fourier is None:
                c = head_row(K, i)
                if have:
                    mo, wa, ta, zz, vv = carry_state_c(mo, wa, ta, zz, vv, 1.0, c, None)
                s, sp, ap, lc, ly, _, _, e = classify_from_c(c, None, mo, wa, ta, zz, vv)
            else:
                k = K[i]
                if have:
                    mo, wa, ta, zz, vv = carry_state(mo, wa, ta, zz, vv, 1.0, k)
                s, sp, ap, lc, ly, _, _, e = classify_start(k, mo, wa, ta, zz, vv)
            state[i] = s
            attr[i] = ap
            lyap[i] = ly
            mo = int(e[0])
            wa = int(e[1])
            ta = e[2]
            zz = e[3]
            vv = e[4]
            have = True
            if s == NO_DETACHMENT:
                continue
            ph = phase[i]
            wl = wall[i]
            stk = stuck[i]
            per = ap if (s == PERIODIC or s == STICKING) and ap > 0 else 0
            if fourier is None:
                orbit_points_c(head_row(K, i), None, mo, wa, ta, zz, vv, m, ph, wl, stk, per)
            else:
                orbit_points(K[i], mo, wa, ta, zz, vv, m, ph, wl, stk, per)
    return phase, wall, stuck, state, attr, lyap


@jit
def _cycle(c, kt, wall, tau, p):
    """Apply the impact map ``p`` times; (status, wall, tau) as :func:`.bounce.impact_map`."""
    for _ in range(p):
        s, wall, tau = impact_map_c(wall, tau, c, kt)
        if s != 0:
            return s, wall, tau
    return 0, wall, tau


@jit
def cycle_multiplier(k, wall, tau, p, shift, iters):
    """Newton's method for a period-``p`` cycle of the impact map and its multiplier.

    Solves map^p(tau) = tau + ``shift`` (``shift`` = the cycle's duration in rad, a multiple
    of the drive period) from the guess ``tau`` just after an impact on ``wall``, with the
    derivative of map^p as a central difference (step 1e-6 rad).

    Returns
    -------
    ok : bool
        Converged (``|residual| < 1e-11`` rad) with every impact of the cycle free of sticking
        and the same wall after p impacts.
    tau : float
        Impact phase on the cycle (rad).
    multiplier : float
        d map^p / d tau at the cycle (stable iff ``|multiplier| < 1``).
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return cycle_multiplier_c(head(k), None, wall, tau, p, shift, iters)
    return cycle_multiplier_c(head(k), k, wall, tau, p, shift, iters)


@jit
def cycle_multiplier_c(c, kt, wall, tau, p, shift, iters):
    """:func:`cycle_multiplier` from the record's scalars ``c`` and ``kt``."""
    h = 1e-6
    mult = math.nan
    for _ in range(iters):
        s0, w0, t0 = _cycle(c, kt, wall, tau, p)
        s1, w1, t1 = _cycle(c, kt, wall, tau + h, p)
        s2, w2, t2 = _cycle(c, kt, wall, tau - h, p)
        if s0 != 0 or s1 != 0 or s2 != 0 or w0 != wall or w1 != wall or w2 != wall:
            return False, tau, math.nan
        mult = (t1 - t2) / (2.0 * h)
        res = t0 - tau - shift
        if abs(res) < 1e-11:
            return True, tau, mult
        if mult == 1.0:
            return False, tau, mult
        tau = tau - res / (mult - 1.0)
    return False, tau, mult
