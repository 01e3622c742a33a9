"""Regression tests of the two kernel defects found by the independent review (issue 9).

1. The attractor period was not always the minimal period (a stable period-1 orbit with a
   negative multiplier was reported as period 2).
2. A landing just before the end of a release window made the rupture fail with zero length
   at its start phase and the stuck particle restart there for ever.

Each defect has its exact example and a test of its class.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import wetgranular as wg
from wetgranular.core.bounce import EVENT_NAMES, simulate_events
from wetgranular.core.drive import _sine_window
from wetgranular.core.rupture import rupture
from wetgranular.model.point import kernel_args, kernel_constants
from wetgranular.model.record import sine_record
from wetgranular.model.reference import reference_periodicity

DRY_LOW = math.sqrt(math.pi**2 + 1.0)  # 3.2969: non-sticking period 1 begins
DRY_HIGH = math.sqrt(math.pi**2 + 4.0)  # 3.7245: its multiplier reaches -1


def _dry(**kw):
    return wg.preset("A", surface_tension="0 N/m", container_height="1 m", rupture="instant", **kw)


# --- defect 1: minimal period ---------------------------------------------------------------


def test_dry_ball_period_one_window_is_period_one():
    """Inside sqrt(pi^2+1) < Gamma < sqrt(pi^2+4) the dry inelastic ball has period 1."""
    p = _dry(cycle_cap=6000)
    for gam in np.linspace(DRY_LOW + 0.003, DRY_HIGH - 0.005, 60):
        r = wg.periodicity(p, 20.0, gam)
        assert r.attractor_period == 1, (gam, r)
        assert r.state == "periodic"
        mu = 1.0 - math.sqrt(gam**2 - math.pi**2)
        assert r.lyapunov == pytest.approx(
            math.log(abs(mu)), abs=2e-3 + 0.02 * abs(math.log(abs(mu)))
        )


@pytest.mark.parametrize("gam", [3.5, 3.6, 3.65, 3.7])
def test_dry_ball_examples_of_the_review_are_period_one(gam):
    """The review's examples: default options, reported as period 2 before the fix."""
    r = wg.periodicity(_dry(), 20.0, gam)
    assert (r.state, r.attractor_period) == ("periodic", 1)


def test_dry_ball_period_two_just_above_the_doubling():
    """Above sqrt(pi^2+4) the period-1 orbit is unstable and a period-2 orbit takes over; it
    stays period 2 (non-sticking up to about 3.855, then sticking every second cycle)."""
    p = _dry(cycle_cap=6000)
    for gam in np.linspace(DRY_HIGH + 0.004, 3.95, 40):
        r = wg.periodicity(p, 20.0, gam)
        assert r.attractor_period == 2, (gam, r)


def _impacts(params, f, gam, cycles):
    K, _ = kernel_args(params, f, gam)
    kinds, taus, _, _ = simulate_events(K[0], cycles, 200000)
    names = [EVENT_NAMES[i] for i in kinds]
    sel = [i for i, nm in enumerate(names) if nm.startswith("impact_")]
    walls = np.array([names[i] == "impact_lid" for i in sel])
    return walls, taus[sel]


def _recurs(walls, taus, period, tol):
    """Whether the last impacts recur after exactly ``period`` cycles (same wall and phase)."""
    end = taus[-1]
    last = taus > end - 3 * period * 2 * math.pi - 1e-9
    idx = np.nonzero(last)[0]
    for i in idx:
        j = np.argmin(np.abs(taus - (taus[i] - period * 2 * math.pi)))
        if abs(taus[j] - (taus[i] - period * 2 * math.pi)) > tol or walls[j] != walls[i]:
            return False
    return True


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    gam=st.floats(3.0, 30.0),
    f=st.floats(20.0, 120.0),
    dry=st.booleans(),
)
def test_no_reported_period_has_a_recurring_divisor(gam, f, dry):
    """Property: a non-sticking periodic orbit of reported period p does not recur at any
    proper divisor of p (checked on a long re-simulation), and it does recur at p."""
    p = _dry() if dry else wg.preset("A", rupture="instant")
    r = wg.periodicity(p, f, gam)
    if r.state != "periodic" or r.attractor_period is None:
        return
    per = r.attractor_period
    walls, taus = _impacts(p, f, gam, r.cycles + 60 * per + 5)
    if len(taus) < 4:
        return
    assert _recurs(walls, taus, per, 1e-5)
    for d in range(1, per):
        if per % d == 0:
            assert not _recurs(walls, taus, d, 1e-5), (d, per)


# --- defect 2: landing just before the end of a release window ------------------------------

EXAMPLE_F = 68.31747878497497
EXAMPLE_GAMMA = 21.59729792557675


def test_late_landing_example_sticks_every_three_cycles():
    """The review's example (preset A, willett): the reference and an independent scipy
    simulation give stick period 3; the defect gave 2 with a non-integer cycle count."""
    p = wg.preset("A")
    r = wg.periodicity(p, EXAMPLE_F, EXAMPLE_GAMMA)
    assert (r.state, r.stick_period) == ("sticking", 3)
    assert r.cycles == pytest.approx(3.0, abs=1e-9)
    ref = reference_periodicity(p, EXAMPLE_F, EXAMPLE_GAMMA)
    assert ref["stick_period"] == 3


def test_late_landing_example_trajectory_is_short():
    """The defect's trajectory had 100000 alternating rupture/fail events at one phase."""
    tr = wg.trajectory(wg.preset("A"), EXAMPLE_F, EXAMPLE_GAMMA, cycles=12)
    assert len(tr.events) < 120
    _assert_no_restart_at_failure(tr.events)


def _assert_no_restart_at_failure(events):
    for a, b in zip(events, events[1:], strict=False):
        if a.kind.startswith("fail_"):
            assert b.time > a.time, (a, b)


def test_scan_along_the_late_landing_curve():
    """Class test: a scan through the thin curve where landings fall just before the window
    end.  Every sticking point has an integer cycle count and a short trajectory, and the
    points next to the curve agree with the reference."""
    p = wg.preset("A")
    gams = EXAMPLE_GAMMA + np.linspace(-0.02, 0.02, 81)
    fs = EXAMPLE_F + np.linspace(-0.05, 0.05, 81)
    checked = 0
    for f, gam in zip(fs, gams, strict=True):
        r = wg.periodicity(p, f, gam)
        if r.state == "sticking":
            assert r.cycles == pytest.approx(round(r.cycles), abs=1e-9), (f, gam, r)
            assert round(r.cycles) == r.stick_period
    for f, gam in zip(fs[::10], gams[::10], strict=True):
        r = wg.periodicity(p, f, gam)
        ref = reference_periodicity(p, f, gam)
        assert r.stick_period == ref["stick_period"], (f, gam)
        checked += 1
    assert checked == 9


@pytest.mark.parametrize("wall", [0, 1])
@pytest.mark.parametrize("before_end", [1e-3, 5e-3, 0.02, 0.05])
def test_rupture_started_just_before_the_window_end_leaves_the_wall(wall, before_end):
    """Bottom and lid analogue: a rupture started inside the release window, a few hundredths
    of a radian before its end, has a real excursion: it fails later than it started (or the
    bridges break); it never fails with zero length at its start phase."""
    p = wg.preset("A")
    k = kernel_constants(p, 68.0)
    gam, n = 21.6, k["n"]
    rec = sine_record(gam, n=n, kappa=float(k["kappa"]), sc=float(k["sc"]), rtol=1e-8)
    start, length = _sine_window(wall, rec)
    tau0 = start + length - before_end
    sig = 1.0 if wall == 0 else -1.0
    status, tau, s, u = rupture(sig, tau0, rec)
    assert status in (0, 1)
    assert tau > tau0
    if status == 0:
        assert tau >= start + length - 1e-9  # the gap cannot close inside the window
        assert u < 0.0


_PRESETS_BY_HEIGHT = {}


@settings(max_examples=80, deadline=None)
@given(
    f=st.floats(20.0, 120.0),
    gam=st.floats(5.0, 30.0),
    height=st.sampled_from(["10.6 mm", "8 mm", "6 mm"]),
)
def test_no_stuck_particle_restarts_where_it_failed(f, gam, height):
    """Class test, both walls: in any trajectory a failure is never followed by a rupture at
    the same instant, and the event count stays bounded (a few per cycle).  (The events do
    not depend on the sampled positions: one sample per cycle, so that the rupture segments
    are hardly integrated; a preset per height, built once.)"""
    if height not in _PRESETS_BY_HEIGHT:
        _PRESETS_BY_HEIGHT[height] = wg.preset("A", container_height=height)
    p = _PRESETS_BY_HEIGHT[height]
    tr = wg.trajectory(p, f, gam, cycles=20, samples_per_cycle=1)
    _assert_no_restart_at_failure(tr.events)
    assert len(tr.events) < 20 * 12


def test_just_above_detachment_threshold_trajectory_is_short():
    """Just above Gamma = n + 1 the bridges never break: two events per cycle (rupture,
    fail), not 100000 events at one instant."""
    p = wg.preset("A")
    gam = p.n + 1.0 + 1e-9
    tr = wg.trajectory(p, 60.0, gam, cycles=10)
    assert len(tr.events) <= 22
    assert wg.periodicity(p, 60.0, gam).state == "no_detachment"


def test_unresolved_is_not_chaotic():
    """At 1000 Hz the rupture is not decided within a period: ``unresolved`` with a reason,
    never ``chaotic`` without a Lyapunov exponent."""
    r = wg.periodicity(wg.preset("A"), 1000.0, 30.0)
    assert r.state == "unresolved"
    assert r.reason == "rupture_undecided"
    assert r.lyapunov is None


_PRESETS_BY_LAW = {}


@settings(max_examples=150, deadline=None)
@given(f=st.floats(1.0, 2000.0), gam=st.floats(0.0, 60.0), instant=st.booleans())
def test_no_result_has_period_zero_and_chaotic_has_lyapunov(f, gam, instant):
    """Invariants of every result: periods are None or >= 1; chaotic points carry a finite
    Lyapunov exponent; unresolved points carry a reason.  (A preset per law, built once.)"""
    rupture = "instant" if instant else "willett"
    if rupture not in _PRESETS_BY_LAW:
        _PRESETS_BY_LAW[rupture] = wg.preset("A", rupture=rupture)
    p = _PRESETS_BY_LAW[rupture]
    r = wg.periodicity(p, f, gam)
    for per in (r.stick_period, r.attractor_period):
        assert per is None or per >= 1
    if r.state == "chaotic":
        assert r.lyapunov is not None
        assert math.isfinite(r.lyapunov)
    if r.state == "unresolved":
        assert r.reason
    if r.state in ("sticking", "periodic"):
        assert r.attractor_period is not None
