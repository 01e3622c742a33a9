"""Orbit labels against an oracle that does not share the kernel's rules (issue 23).

The kernel closes an orbit by its own rules (a repeated release phase, impacts that recur
within a tolerance) and reads its labels off the closing period.  The oracle here shares none
of that: it simulates long from the end state with the event generator, finds the minimal
period as the smallest shift in whole cycles that maps the event sequence (kind, wall, phase
modulo the drive period) of the last cycles onto itself three times over, and reads the
labels directly off the events of that period (model.md section 4, "Labels read off the
orbit's events"):

* no flight in the period: ``no_detachment`` (held on the bottom, or on the lid after a
  start in flight);
* a bottom stick (``stick_bottom`` or ``fail_bottom``) in the period: ``sticking``, with
  stick period = the period;
* otherwise ``periodic``; ``lid_contact`` exactly when an event at the lid (impact, stick,
  rupture, failed rupture) is in the period.

Only the event stepping (the integration, which the reference tests check against SciPy) is
shared with the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import wetgranular as wg
from wetgranular.core.bounce import (
    EV_FAIL_BOTTOM,
    EV_FLIGHT,
    EV_IMPACT_BOTTOM,
    EV_IMPACT_LID,
    EV_RUPTURE_BOTTOM,
    EV_STICK_BOTTOM,
    FLYING,
    STATE_CODES,
    STUCK,
    classify_from,
    classify_own_c,
    simulate_events_from,
)
from wetgranular.core.drive import head
from wetgranular.core.record import K_AMP, K_PERIOD
from wetgranular.model.formulae import willett_force_factor
from wetgranular.model.point import kernel_args
from wetgranular.model.reference import reference_periodicity

TWO_PI = 2.0 * math.pi
#: Longest period (cycles) the oracle looks for.
J_MAX = 48
#: Cycles simulated from the end state (a further transient, then 3 x J_MAX to compare).
SIM_CYCLES = 3 * J_MAX + 40
#: Phase tolerance of two events of the same orbit (rad).
TOL = 1e-5
#: Events at the lid (``lid_contact`` is true exactly when one occurs in the period).
LID_EVENTS = [EV_RUPTURE_BOTTOM + 1, EV_IMPACT_LID, EV_STICK_BOTTOM + 1, EV_FAIL_BOTTOM + 1]


def _events(k, end, cycles=SIM_CYCLES):
    kinds, taus, _, _ = simulate_events_from(
        k, int(end[0]), int(end[1]), float(end[2]), float(end[3]), float(end[4]), cycles, 200000
    )
    return np.asarray(kinds, dtype=int), np.asarray(taus)


def _window(kinds, taus, lo, hi):
    sel = (taus >= lo) & (taus < hi)
    return kinds[sel], taus[sel]


def oracle(k, end, j_max=J_MAX):
    """(state, period, sticks per period, lid contact) read off a long simulation.

    ``period`` is None when no shift of up to ``j_max`` cycles maps the events onto
    themselves (``state`` is then "aperiodic"); the simulation is 3 ``j_max`` + 40 cycles.
    """
    kinds, taus = _events(k, end, cycles=3 * j_max + 40)
    if kinds.size == 0:  # no event at all: held where it is, on the lid if it starts there
        return "no_detachment", None, 0, int(end[1]) == 1 and int(end[0]) != FLYING
    P = k[K_PERIOD]
    # anchor in the middle of the widest gap between events of the last cycle: a true period
    # shifts that gap onto a gap, so no window boundary falls near an event
    last = taus[-1]
    tail = taus[taus > last - TWO_PI]
    pts = np.concatenate([[last - TWO_PI], tail])
    gi = int(np.argmax(np.diff(pts))) if pts.size > 1 else 0
    A = 0.5 * (pts[gi] + pts[gi + 1]) if pts.size > 1 else last
    for j in range(1, j_max + 1):
        S = j * TWO_PI
        if A - 3 * S < taus[0]:
            break
        k0, t0 = _window(kinds, taus, A - S, A)
        if k0.size == 0:
            continue
        same = True
        for r in (1, 2):
            k1, t1 = _window(kinds, taus, A - (r + 1) * S, A - r * S)
            if k1.size != k0.size or np.any(k1 != k0):
                same = False
                break
            d = np.abs((t0 - t1 - r * S) % P)
            if np.any(np.minimum(d, P - d) > TOL):
                same = False
                break
        if not same:
            continue
        flies = bool(np.any(k0 == EV_FLIGHT))
        sticks = int(np.sum((k0 == EV_STICK_BOTTOM) | (k0 == EV_FAIL_BOTTOM)))
        lid = bool(np.any(np.isin(k0, LID_EVENTS)))
        if not flies:
            return "no_detachment", j, sticks, lid
        return ("sticking" if sticks else "periodic"), j, sticks, lid
    # no period: is there any flight at all?
    if not np.any(kinds == EV_FLIGHT):
        return "no_detachment", None, 0, bool(np.any(np.isin(kinds, LID_EVENTS)))
    return "aperiodic", None, 0, bool(np.any(kinds == EV_IMPACT_LID))


def _check(k, r):
    """Assert the kernel's labels ``r`` (classify_from's 8-tuple) agree with the oracle."""
    state = STATE_CODES[r[0]]
    if state == "unresolved":
        return state
    # a period longer than the oracle's usual horizon (54 cycles of a 6-cycle drive, found by
    # a hypothesis draw) is searched up to that length: the claim sets how far the oracle
    # looks, not what it finds (a shorter true period, or none, still disagrees)
    o_state, o_per, _, o_lid = oracle(k, r[7], j_max=max(J_MAX, int(r[2])))
    if state == "chaotic":
        assert o_state == "aperiodic", (state, o_state, o_per)
        return state
    if state == "no_detachment":
        assert o_state == "no_detachment", (state, o_state, o_per)
        assert bool(r[3]) == o_lid
        return state
    assert (state, r[2], bool(r[3])) == (o_state, o_per, o_lid)
    if state == "sticking":
        assert r[1] == o_per
    else:
        assert r[1] == -1
    return state


def _record(params, f, gamma):
    K, ok = kernel_args(params, f, gamma)
    assert ok[0]
    return K[0]


terms = st.tuples(
    st.sampled_from(["1/3", "1/2", "2", "3", "3/2"]),
    st.floats(0.02, 0.6),
    st.floats(0.0, 359.9),
)


def _drive(ts):
    return ",".join(f"{q}:{r:.3f}:{ph:.1f}deg" for q, r, ph in ts)


point = st.tuples(
    st.floats(20.0, 120.0),
    st.floats(6.0, 30.0),
    st.lists(terms, min_size=1, max_size=2),
    st.sampled_from(["willett", "instant"]),
    st.sampled_from(["A", "B"]),
)


# ------------------------------------------------------------------- the examples of issue 23


@pytest.mark.parametrize(
    ("f", "gamma", "drive", "rupture", "want"),
    [
        (89.69, 20.165, "2:0.405:147.8deg", "willett", ("sticking", 1, False)),
        (57.85, 12.247, "3:0.519:100.4deg", "willett", ("sticking", 1, False)),
        (73.72, 27.512, "3:0.055:126deg", "willett", ("sticking", 3, False)),
    ],
)
def test_no_detachment_from_a_start_inside_a_release_window(f, gamma, drive, rupture, want):
    """Defect 1: phase 0 inside a bottom window, the first rupture fails: it re-sticks."""
    p = wg.preset("A", drive=drive, rupture=rupture)
    r = wg.periodicity(p, f, gamma)
    assert (r.state, r.stick_period, r.lid_contact) == want
    assert r.orbit_class == "I"
    k = _record(p, f, gamma)
    _check(k, classify_from(k, STUCK, 0, 0.0, 0.0, 0.0))


@pytest.mark.parametrize(
    ("f", "gamma", "drive", "rupture", "period"),
    [
        (30.89, 16.634, "3:0.164:52.3deg", "willett", 4),
        (51.14, 23.36, "2:0.562:36.9deg", "willett", 3),
        (61.19, 27.564, "2:0.141:88.5deg", "willett", 3),
        (50.97, 13.916, "1/3:0.326:211.3deg", "instant", 9),
    ],
)
def test_orbits_that_stick_to_both_walls_are_sticking(f, gamma, drive, rupture, period):
    """Defect 2: a lid release closes the orbit first, but every period sticks to the bottom."""
    p = wg.preset("A", drive=drive, rupture=rupture)
    r = wg.periodicity(p, f, gamma)
    assert (r.state, r.stick_period, r.attractor_period, r.lid_contact) == (
        "sticking",
        period,
        period,
        True,
    )
    k = _record(p, f, gamma)
    _check(k, classify_from(k, STUCK, 0, 0.0, 0.0, 0.0))


def test_both_wall_orbit_is_one_attractor_of_basins():
    """Defect 2 in basins: the orbit was listed twice (sticking 93.8 %, periodic 6.2 %)."""
    p = wg.preset("A", drive="3:0.164:52.3deg")
    b = wg.basins(p, 30.89, 16.634, n=16)
    assert [(a.state, a.stick_period, a.attractor_period) for a in b.attractors] == [
        ("sticking", 4, 4)
    ]


def test_lid_impact_at_the_end_of_the_window_is_counted():
    """Defect 3: the end state is a lid impact; its recurrence fell outside the window."""
    p = wg.preset("A", rupture="instant")
    b = wg.basins(p, 60.0, 28.2, n=64)
    assert len(b.attractors) == 1
    a = b.attractors[0]
    assert (a.state, a.attractor_period, a.lid_contact, a.orbit_class) == (
        "periodic",
        1,
        True,
        "II",
    )
    obs = wg.observables(p, 60.0, 28.2)
    assert obs["lid_impact_velocity"] == pytest.approx(1.277, abs=1e-3)
    assert obs["dissipated_energy"] == pytest.approx(1.853, abs=1e-3)


@pytest.mark.parametrize("gamma", [3.72, 3.73])
def test_capped_orbit_with_negative_lyapunov_is_unresolved(gamma):
    """Defect 4: the dry ball near its flip converges slowly; that is not chaos."""
    p = wg.preset("A", surface_tension=0.0, container_height="1 m", rupture="instant")
    r = wg.periodicity(p, 20.0, gamma)
    assert r.state == "unresolved"
    assert r.reason == "slow_convergence"
    assert r.lyapunov is not None
    assert r.lyapunov < 0.0
    longer = wg.periodicity(p.replace(cycle_cap=20000), 20.0, gamma)
    assert longer.state == "periodic"


@pytest.mark.parametrize(("f", "gamma"), [(58.0, 26.2), (67.5, 26.75)])
def test_long_periods_that_depend_on_the_tolerance_are_unresolved(f, gamma):
    """Defect 6: 58 Hz / 26.2 gave 27, 39, 43 at rupture rtol 1e-8, 1e-10, 1e-12."""
    p = wg.preset("A")
    r = wg.periodicity(p, f, gamma)
    assert r.state == "unresolved"
    assert r.reason == "tolerance_dependent"


def test_reported_long_period_survives_tightening():
    """The class of defect 6: a long period the kernel reports is the same at 100x tighter."""
    p = wg.preset("A", rupture_rtol=1e-9)
    r = wg.periodicity(p, 67.5, 26.75)
    assert (r.state, r.attractor_period) == ("periodic", 21)
    tight = wg.periodicity(p.replace(rupture_rtol=1e-11, recurrence_tol=1e-9), 67.5, 26.75)
    assert tight.attractor_period == 21


# ---------------------------------------------------------------- the classes, with the oracle


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(point)
@example(pt=(120.0, 25.88751184223254, [("1/3", 0.5, 0.0), ("1/2", 0.5129412011661977, 209.5)],
             "willett", "B"))  # fmt: skip  # sticking 54 > J_MAX: read off as "aperiodic"
def test_point_labels_agree_with_the_long_simulation(pt):
    """``point`` on random Fourier drives, both laws, with the lid, against the oracle."""
    f, gamma, ts, rupture, preset = pt
    p = wg.preset(preset, drive=_drive(ts), rupture=rupture)
    K, ok = kernel_args(p, f, gamma)
    if not ok[0]:
        return
    k = K[0]
    _check(k, classify_from(k, STUCK, 0, 0.0, 0.0, 0.0))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(point)
def test_no_detachment_means_no_phase_leaves(pt):
    """``no_detachment``: from rest at any phase of the drive, the orbit reached never flies.

    The oracle reads the motion from each of 24 rest phases off a long simulation.  A flight
    that is a transient (a rest start between a failed rupture's end and a window start the
    orbit from phase 0 never tries, which lands back in the held cycle: the review's 74 Hz
    point below) is not an orbit that flies; the old check (no flight at all in 8 cycles from
    each phase) failed on such draws.
    """
    f, gamma, ts, rupture, preset = pt
    p = wg.preset(preset, drive=_drive(ts), rupture=rupture)
    K, ok = kernel_args(p, f, gamma)
    if not ok[0]:
        return
    k = K[0]
    r = classify_from(k, STUCK, 0, 0.0, 0.0, 0.0)
    if STATE_CODES[r[0]] != "no_detachment":
        return
    P = k[K_PERIOD]
    for phase in np.linspace(0.0, P, 24, endpoint=False):
        kinds, _ = _events(k, (STUCK, 0, phase, 0.0, 0.0), cycles=8)
        if np.any(kinds == EV_FLIGHT):  # a flight: only a transient may it be
            assert oracle(k, (STUCK, 0, phase, 0.0, 0.0))[0] == "no_detachment", phase


#: The draw that found the signature defect (see the test below the next one).
SENSITIVE_STICKING = (96.37870217802923, 27.53861604318069, [("1/3", 0.02, 0.375)], "willett", "A")


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(point)
def test_basins_attractors_agree_with_the_oracle_and_are_distinct(pt):
    """Every attractor of ``basins`` has the oracle's labels; distinct ones differ in events."""
    f, gamma, ts, rupture, preset = pt
    p = wg.preset(preset, drive=_drive(ts), rupture=rupture)
    K, ok = kernel_args(p, f, gamma)
    if not ok[0]:
        return
    k = K[0]
    from wetgranular.model.attractors import basins_points

    raw = basins_points(p, np.array([f]), np.array([gamma]), n=16)
    seqs = []
    for a in range(int(raw["n_attractors"][0])):
        s = int(raw["state"][0, a])
        end = raw["end"][0, a]
        r = (s, int(raw["stick_period"][0, a]), int(raw["attractor_period"][0, a]),
             bool(raw["lid_contact"][0, a]), 0.0, 0.0, 0, end)  # fmt: skip
        state = _check(k, r)
        if state in ("sticking", "periodic"):
            seqs.append(_sequence(k, end, r[2]))
    for i in range(len(seqs)):
        for j in range(i):
            assert not _same_sequence(seqs[i], seqs[j], k[K_PERIOD])


@pytest.mark.xfail(
    strict=True,
    reason="open defect: the attractor signature steps at the absolute phase, the classifier "
    "at the folded one (core.orbits.fill_events_c); see the docstring",
)
def test_basins_finds_one_attractor_where_the_orbit_is_sensitive_to_the_drives_rounding():
    """Open defect (a hypothesis draw in a fresh clone): four copies of one sticking-45 orbit.

    At the draw ``SENSITIVE_STICKING`` (preset A, 1/3 term, 96.4 Hz, Gamma 27.5) the 16 starts
    reach one sticking orbit of 45 cycles whose flights between sticks are sensitive.  Its end
    states from four starts are the same state whole drive periods apart (tau 295.6, 371.0,
    389.8, 427.5 rad); the classifier folds the phase into one drive period, so after each
    stick every copy follows the same bits, but the attractor signature
    (``core.orbits.period_events`` -> ``fill_events_c``) follows the orbit at the absolute
    phase, where the drive's rounding differs: the signatures' impacts differ (14-17 per
    period, 0.5-2 rad apart) and basins reports four attractors.  Stepping
    ``fill_events_c`` as the classifier does fixes this draw (tried: one attractor, and no
    basins count changed on 3 x 1197 cells of preset A sine, A with a 1/3 term, B with a 1/2
    term) but moves the in-loop observables of 10 of 612 cells of
    ``tests/core/test_observables_in_loop.py`` by up to 4e-12 relative against their
    re-simulation, which that test compares bit for bit.  Folding the chaotic tail
    (``core.bounce._obs_tail_c``) the same way makes those bit-identical again, but then a
    sensitive sticking-46 cell there (preset A, instant rupture, 111.72 Hz, Gamma 29.64)
    re-simulates another orbit from its end state (observables 10 % off): the end state
    keeps the absolute phase, rounded, not the classifier's folded phase and period count,
    so no stepping from it reproduces such an orbit.  The fix: carry the classifier's folded
    phase and period offset in the end state.  Strict: this test fails the suite once the
    defect is fixed, so that the mark is removed then.
    """
    from wetgranular.model.attractors import basins_points

    f, gamma, ts, rupture, preset = SENSITIVE_STICKING
    p = wg.preset(preset, drive=_drive(ts), rupture=rupture)
    raw = basins_points(p, np.array([f]), np.array([gamma]), n=16)
    assert int(raw["n_attractors"][0]) == 1
    assert STATE_CODES[int(raw["state"][0, 0])] == "sticking"
    assert int(raw["attractor_period"][0, 0]) == 45


def _sequence(k, end, period):
    kinds, taus = _events(k, end, cycles=period + 40)
    A = taus[-1] - 0.5 * TWO_PI
    k0, t0 = _window(kinds, taus, A - period * TWO_PI, A)
    return period, k0, t0 % k[K_PERIOD]


def _same_sequence(a, b, P):
    """Same orbit: same period and the same (kind, phase mod P) multiset."""
    if a[0] != b[0] or a[1].size != b[1].size:
        return False
    used = np.zeros(b[1].size, dtype=bool)
    for kind, ph in zip(a[1], a[2], strict=True):
        d = np.abs(ph - b[2]) % P
        m = (b[1] == kind) & (np.minimum(d, P - d) < 1e-4) & ~used
        if not m.any():
            return False
        used[int(np.argmax(m))] = True
    return True


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.floats(20.0, 120.0), st.lists(terms, min_size=1, max_size=2),
       st.sampled_from(["willett", "instant"]))  # fmt: skip
def test_continuation_labels_agree_with_the_oracle(f, ts, rupture):
    """Continuation along Gamma: each cell's labels from its own end state."""
    from wetgranular.model.attractors import continuation_points

    p = wg.preset("A", drive=_drive(ts), rupture=rupture)
    g = np.linspace(8.0, 28.0, 9)
    out = continuation_points(p, np.array([f]), g, direction="up", axis="gamma")
    K, ok = kernel_args(p, np.full(g.size, f), g)
    for i in range(g.size):
        if not ok[i]:
            continue
        r = (int(out["state"].ravel()[i]), int(out["stick_period"].ravel()[i]),
             int(out["attractor_period"].ravel()[i]), bool(out["lid_contact"].ravel()[i]),
             0.0, 0.0, 0, out["end"].reshape(-1, 5)[i])  # fmt: skip
        _check(K[i], r)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(point)
def test_observables_include_every_impact_of_the_period(pt):
    """Impact dissipation = sum of 1/2 (relative speed)^2 over the oracle's period's impacts."""
    from wetgranular.core.orbits import N_OBS, observables

    f, gamma, ts, rupture, preset = pt
    p = wg.preset(preset, drive=_drive(ts), rupture=rupture)
    K, ok = kernel_args(p, f, gamma)
    if not ok[0]:
        return
    k = K[0]
    r = classify_from(k, STUCK, 0, 0.0, 0.0, 0.0)
    if STATE_CODES[r[0]] not in ("sticking", "periodic"):
        return
    per = r[2]
    end = r[7]
    out = np.zeros(N_OBS)
    observables(k, r[0], per, int(end[0]), int(end[1]), end[2], end[3], end[4], out)
    kinds, taus, _, vs = simulate_events_from(
        k, int(end[0]), int(end[1]), end[2], end[3], end[4], per + 40, 200000
    )
    kinds = np.asarray(kinds, dtype=int)
    taus = np.asarray(taus)
    vs = np.asarray(vs)
    # the last whole period, ending in the middle of a gap between events
    A = taus[-1] - 1e-3
    lo = A - per * TWO_PI
    e_imp = 0.0
    n_lid = 0
    vf = tf = None
    for kd, t, v in zip(kinds, taus, vs, strict=True):
        if kd == EV_FLIGHT:
            vf, tf = v, t
        elif kd in (EV_IMPACT_BOTTOM, EV_IMPACT_LID) and lo <= t < A and vf is not None:
            rel = vf - (t - tf) - v
            e_imp += 0.5 * rel * rel
            n_lid += kd == EV_IMPACT_LID
    fails = np.sum((kinds >= EV_FAIL_BOTTOM) & (kinds <= EV_FAIL_BOTTOM + 1) & (taus >= lo))
    if fails:
        return  # a failed rupture's re-contact speed is not in the event list
    assert out[7] * per == pytest.approx(e_imp, rel=1e-6, abs=1e-9)
    assert math.isnan(out[1]) == (n_lid == 0)


@pytest.mark.parametrize("rupture", ["willett", "instant"])
def test_labels_with_restitution_agree_with_the_oracle(rupture):
    """Issue 29: with a restitution e > 0 (rebounds, chatter summed in closed form, then the
    wall's rule) the labels still read off the closing period, as the oracle reads them."""
    rng = np.random.default_rng(29 + (rupture == "instant"))
    seen = set()
    for _ in range(10):
        e = float(rng.uniform(0.1, 0.7))
        f, gamma = float(rng.uniform(20, 120)), float(rng.uniform(6, 30))
        p = wg.preset("A", rupture=rupture, restitution=e, restitution_lid=e / 2)
        k = _record(p, f, gamma)
        seen.add(_check(k, classify_from(k, STUCK, 0, 0.0, 0.0, 0.0)))
    assert seen & {"sticking", "periodic"}, seen


# ------------------------ no_detachment with several bottom windows per period (review)
#
# ``no_detachment`` on drives with several bottom release windows per period (review defect).
#
# A hypothesis draw of ``test_label_oracle.test_no_detachment_means_no_phase_leaves`` failed:
# preset A, Willett rupture, f = 74 Hz, Gamma = 13, drive ``3:0.5:49deg``.  From rest at phase
# 0 every rupture fails, and the failure begun at the window start 6.216 outlasts the start
# 1.941 of the next window, so the orbit from phase 0 never tries a rupture there.  From rest
# at 0.2618 the first rupture fails early, the one from 1.941 reaches s_c (flight at 2.934),
# and the layer lands, sticks and falls into the very cycle of failed ruptures of phase 0: one
# transient flight, then held on the bottom for ever.
#
# The kernel and the reference now try the rupture from rest at every bottom window start of
# the period before they say ``no_detachment`` and take the label of the first start that
# leaves for good (``core.bounce._classify_checked``).  The rupture from a window's start
# dominates every rest start later in that window (the excess acceleration is >= 0 there and
# the bridge pull decreases with the gap), and a rest start outside the windows waits for the
# next start: so "some rest phase leaves" is "some window start leaves".  The labels are the
# attractor's (the events of its period, model.md section 4), so a point whose only flights
# are transients stays ``no_detachment``.
#
# The oracle here does not share the kernel's rule: window starts by dense sampling of the
# wall acceleration, the rupture ODE by SciPy (``solve_ivp`` with events at s = 0 and s_c),
# and the asymptotic motion read off a long simulation by ``test_label_oracle.oracle``.


def _setup(preset, drive, f, gamma):
    p = wg.preset(preset, drive=drive, rupture="willett")
    K, ok = kernel_args(p, f, gamma)
    return p, K[0], bool(ok[0])


def _accel(p, k, tau):
    """Wall acceleration z''/g at phases ``tau`` (numpy, from the parameters' drive terms)."""
    total = np.sin(tau)
    for q, r, ph in p.drive_terms:
        total = total + r * float(q) ** 2 * np.sin(float(q) * tau + ph)
    return -k[K_AMP] * total


def _window_starts(p, k):
    """Bottom window starts (z'' <= -(n + 1)) in [0, P) by dense sampling and bisection."""
    P = k[K_PERIOD]
    tau = np.linspace(0.0, P, 20001)
    inside = _accel(p, k, tau) <= -(p.n + 1.0)
    out = []
    for i in np.nonzero(~inside[:-1] & inside[1:])[0]:
        a, b = tau[i], tau[i + 1]
        for _ in range(60):
            m = 0.5 * (a + b)
            if _accel(p, k, m) <= -(p.n + 1.0):
                b = m
            else:
                a = m
        out.append(b)
    return out


def _flies(p, f, k, t0):
    """Rupture from rest on the bottom at ``t0``: s'' = -1 - z''/g - n phi(s), SciPy."""
    unit = p.gravity / (TWO_PI * f) ** 2
    sc = p.s_c / unit
    r = p.bead_diameter / 2.0

    def rhs(t, y):
        phi = willett_force_factor(max(y[0], 0.0) * unit, p.V_b, r)
        return [y[1], -1.0 - _accel(p, k, t) - p.n * phi]

    def reached(t, y):
        return y[0] - sc

    def closed(t, y):
        return y[0]

    reached.terminal, reached.direction = True, 1.0
    closed.terminal, closed.direction = True, -1.0
    # t0 is on the inside of the window's edge: s'' >= 0 at the start, s grows from 0
    sol = solve_ivp(
        rhs, (t0, t0 + 2.0 * TWO_PI), [0.0, 0.0], method="LSODA",
        rtol=1e-10, atol=1e-14, events=(reached, closed),
    )  # fmt: skip
    return sol.t_events[0].size > 0


def _held_from(k, phase):
    """The oracle's reading of the motion from rest at ``phase``: no flight in its period."""
    return oracle(k, (STUCK, 0, phase, 0.0, 0.0))[0] == "no_detachment"


def test_no_detachment_is_not_said_when_a_later_window_start_flies():
    """A start that leaves for good exists: from phase 0 held, from rest at 7.382 sticking.

    Preset B, 119.731 Hz, Gamma 29.0959, drive ``3:0.330:174.8deg,1/2:0.220:4.4deg`` (period
    4 pi, six bottom windows; found by a random search of 100000 points, the only one): the
    orbit from phase 0 cycles through failed ruptures and was labelled ``no_detachment``.
    """
    f, gamma = 119.731, 29.0959
    p, k, ok = _setup("B", "3:0.330:174.8deg,1/2:0.220:4.4deg", f, gamma)
    assert ok
    starts = _window_starts(p, k)
    assert len(starts) == 6
    flying = [t for t in starts if _flies(p, f, k, t)]
    assert len(flying) == 2
    assert abs(flying[0] - 1.0922) < 1e-3
    assert abs(flying[1] - 7.3822) < 1e-3
    # the motion from phase 0 itself is held (its own attractor, as basins counts it) ...
    own = classify_own_c(head(k), k, np.int64(STUCK), np.int64(0), 0.0, 0.0, 0.0)
    assert STATE_CODES[own[0]] == "no_detachment"
    assert _held_from(k, 0.0)
    # ... the flight from the first flying start is a transient, the second leaves for good:
    # the point is labelled by that start, as the oracle reads it
    assert _held_from(k, flying[0])
    assert not _held_from(k, flying[1])
    r = classify_from(k, STUCK, 0, 0.0, 0.0, 0.0)
    assert (STATE_CODES[r[0]], r[1], r[2], bool(r[3])) == ("sticking", 2, 2, False)
    assert _check(k, r) == "sticking"
    ref = reference_periodicity(p, f, gamma)
    assert (ref["state"], ref["stick_period"], ref["lid_contact"]) == ("sticking", 2, False)
    assert wg.periodicity(p, f, gamma).state == "sticking"
    # the observables' path (classify_obs_c) labels the same orbit; basins lists both
    assert wg.observables(p, f, gamma)["flight_fraction"] > 0.5
    states = [a.state for a in wg.basins(p, f, gamma, n=32).attractors]
    assert sorted(states) == ["no_detachment", "sticking"]


def test_a_transient_flight_from_a_later_window_start_is_no_detachment():
    """The reported point: a window start flies, but only once: every rest start ends held."""
    p, k, ok = _setup("A", "3:0.5:49deg", 74.0, 13.0)
    assert ok
    starts = _window_starts(p, k)
    assert len(starts) == 3
    flying = [t for t in starts if _flies(p, 74.0, k, t)]
    assert len(flying) == 1
    assert abs(flying[0] - 1.941) < 1e-3
    # from rest at 0.2618 (outside the windows) the layer flies once, at 2.934 ...
    kinds, taus = _events(k, (STUCK, 0, 0.2618, 0.0, 0.0), cycles=200)
    fl = taus[kinds == EV_FLIGHT]
    assert fl.size == 1
    assert abs(fl[0] - 2.934) < 1e-3
    # ... and, like every rest start, ends held on the bottom: the label is no_detachment
    for phase in np.linspace(0.0, k[K_PERIOD], 24, endpoint=False):
        assert _held_from(k, phase), phase
    r = classify_from(k, STUCK, 0, 0.0, 0.0, 0.0)
    assert STATE_CODES[r[0]] == "no_detachment"
    assert reference_periodicity(p, 74.0, 13.0)["state"] == "no_detachment"


multi = st.tuples(
    st.floats(20.0, 120.0),
    st.floats(7.0, 16.0),
    st.sampled_from(["2", "3"]),
    st.floats(0.4, 0.6),
    st.floats(0.0, 359.9),
    st.sampled_from(["A", "B"]),
)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(multi)
def test_no_detachment_iff_no_window_start_leaves_for_good(pt):
    """Random multi-window drives: the labels against SciPy ruptures from every window start.

    Every window start fails (SciPy) => ``no_detachment`` (kernel and reference); a label
    other than ``no_detachment`` => some window start flies; ``no_detachment`` with a
    window start that flies => the motion from rest there ends held (the oracle).
    """
    f, gamma, q, r, ph, preset = pt
    drive = f"{q}:{r:.3f}:{ph:.1f}deg"
    p, k, ok = _setup(preset, drive, f, gamma)
    if not ok:
        return
    starts = _window_starts(p, k)
    if len(starts) < 2:
        return
    flying = [t for t in starts if _flies(p, f, k, t)]
    state = STATE_CODES[classify_from(k, STUCK, 0, 0.0, 0.0, 0.0)[0]]
    if state == "unresolved":
        return
    if not flying:
        assert state == "no_detachment"
        assert reference_periodicity(p, f, gamma)["state"] == "no_detachment"
    elif state == "no_detachment":
        assert reference_periodicity(p, f, gamma)["state"] == "no_detachment"
        for t in flying:
            assert _held_from(k, t), t
