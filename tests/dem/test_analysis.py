import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.dem.analysis import (
    _period,
    analyse,
    detect_events,
    model_events,
    phase_stats,
    synthetic,
)
from wetgranular.dem.compare import wrap_phase


@pytest.mark.parametrize("period", [1, 2, 3, 5])
@pytest.mark.parametrize("lid", [False, True])
def test_known_periodicity_and_class(period, lid):
    a = analyse(synthetic(f=60.0, period=period, cycles=6 * period + 3, lid=lid))
    assert a.state == "sticking"
    assert a.attractor_period == period
    assert a.stick_period == period  # sticking: the stick period is the orbit's period
    assert a.orbit_class == ("II" if lid else "I")


def test_phases_of_a_synthetic_orbit():
    tr = synthetic(f=40.0, period=2, cycles=20, lid=False, depart_phase=0.2, flight_after=0.1)
    a = analyse(tr)
    step = 2 * math.pi / 100  # one sample
    assert a.phases["depart_bottom"] == pytest.approx(2 * math.pi * 0.2, abs=step)
    assert a.phases["flight_bottom"] == pytest.approx(2 * math.pi * 0.3, abs=step)
    assert a.phases["impact_bottom"] == pytest.approx(2 * math.pi * 0.9, abs=step)
    assert a.spreads["flight_bottom"] < 1e-6


def test_stray_beads_are_not_contact():
    # a residual force below the free threshold during the flight: still a flight
    a = analyse(synthetic(f=50.0, period=3, cycles=20, lid=False, stray=0.15))
    assert a.attractor_period == 3
    b = analyse(synthetic(f=50.0, period=3, cycles=20, lid=False, stray=0.3))
    assert b.state == "no_detachment"  # 0.3 m g never lets go: the layer is held


def test_no_detachment_when_the_force_never_vanishes():
    tr = synthetic(f=50.0, period=2, cycles=10, lid=False)
    tr.force_bottom[:] = 1e-3 * (1 + 0.5 * np.sin(2 * math.pi * tr.cycles))
    a = analyse(tr)
    assert a.state == "no_detachment"
    assert a.attractor_period is None
    assert a.stick_period is None
    assert a.orbit_class is None


def test_irregular_flights():
    rng = np.random.default_rng(0)
    u = np.cumsum(rng.uniform(0.6, 2.4, 20))
    assert _period(u, 0.25) is None


def test_period_tolerates_jitter_but_finds_the_minimal_one():
    rng = np.random.default_rng(1)
    u = np.arange(20) * 3.0 + rng.normal(0, 0.05, 20)
    assert _period(u, 0.25) == 3
    alt = np.cumsum(np.tile([0.6, 1.4], 10))  # two flights per 2-cycle orbit
    assert _period(alt, 0.1) == 2


@settings(max_examples=30, deadline=None)
@given(
    period=st.integers(1, 4),
    phase=st.floats(0.05, 0.6),
    f=st.floats(20.0, 120.0),
)
def test_period_is_invariant_under_frequency_and_phase(period, phase, f):
    tr = synthetic(f=f, period=period, cycles=5 * period + 3, lid=False, depart_phase=phase)
    assert analyse(tr).attractor_period == period


def test_phase_stats():
    f = 10.0
    m, s = phase_stats(np.array([0.0, 1.0, 2.0]) / f + 0.25 / f, f)
    assert m == pytest.approx(math.pi / 2)
    assert s == pytest.approx(0.0, abs=1e-6)
    m, s = phase_stats(np.array([]), f)
    assert m is None
    assert s is None
    # wraps around 0: phases -0.1 and +0.1 rad average to 0, not pi
    m, _ = phase_stats(np.array([-0.1, 0.1]) / (2 * math.pi * f), f)
    assert min(m, 2 * math.pi - m) < 1e-9


def test_wrap_phase():
    assert wrap_phase(math.pi / 2) == pytest.approx(math.pi / 2)
    assert wrap_phase(2 * math.pi - 0.1) == pytest.approx(-0.1)
    assert wrap_phase(-2 * math.pi + 0.1) == pytest.approx(0.1)


def test_model_events_match_model_trajectory():
    p = wg.preset("A")
    tr = wg.trajectory(p, 60.0, 10.0, 8)
    ev = model_events(tr)
    kinds = {k for k, _ in ev}
    assert {"depart_bottom", "flight_bottom", "impact_bottom"} <= kinds
    dep = [t for k, t in ev if k == "depart_bottom"]
    # model.md: the layer leaves the bottom when a(t) <= -(n + 1) g, i.e. sin(phi) = (n+1)/Gamma
    # (the first departure from rest is at the threshold; later ones may follow an impact
    # beyond it, at once)
    phis = [(2 * math.pi * 60.0 * t) % (2 * math.pi) for t in dep]
    assert math.sin(phis[0]) == pytest.approx((p.n + 1) / 10.0, abs=1e-6)
    assert all(math.sin(x) >= (p.n + 1) / 10.0 - 1e-6 for x in phis)


def test_bad_thresholds():
    tr = synthetic(f=50.0, period=1, cycles=5, lid=False)
    with pytest.raises(InputError):
        detect_events(tr, free=0.6, on=0.5)
    with pytest.raises(InputError):
        analyse(tr, skip=100)


def test_summary_keys_are_the_models_with_the_old_names_beside():
    """Issue 24: the DEM says orbit_class / stick_period / attractor_period / lid_contact like
    the rest of the package; ``class`` and ``period`` stay one release as copies."""
    d = analyse(synthetic(f=60.0, period=3, cycles=21, lid=True)).to_dict()
    assert d["orbit_class"] == "II"
    assert d["lid_contact"] is True
    assert d["stick_period"] == d["attractor_period"] == 3
    assert d["class"] == d["orbit_class"]
    assert d["period"] == d["attractor_period"]
    model_keys = set(wg.periodicity(wg.preset("A"), 60.0, 20.0).labels_dict()) - {"lyapunov"}
    assert model_keys <= set(d)


def test_a_non_sticking_orbit_has_no_stick_period():
    from wetgranular.dem.analysis import DemAnalysis

    a = DemAnalysis("periodic", 2, False, {}, {}, 0.0, 0.0, 0.0, (0.0, 1.0))
    assert (a.stick_period, a.attractor_period, a.period) == (None, 2, 2)
    assert a.to_dict()["stick_period"] is None


# --- a period with its evidence (issue 29): how often it was seen, how sure, too short ---


def test_a_long_clean_run_states_its_period_with_high_confidence():
    from wetgranular.dem.analysis import period_evidence

    ev = period_evidence(np.arange(12) * 3.0)
    assert ev["attractor_period"] == 3
    assert ev["periods_seen"] == 11  # 12 departures: 11 orbits of one flight each
    assert ev["period_share"] == 1.0
    assert ev["period_confidence"] == "high"


def test_two_flights_per_orbit_count_as_one_orbit():
    from wetgranular.dem.analysis import period_evidence

    u = np.cumsum(np.r_[0.0, np.tile([0.6, 1.4], 6)])  # 13 departures, 6 orbits of 2 cycles
    ev = period_evidence(u, 0.1)
    assert (ev["attractor_period"], ev["flights_per_period"]) == (2, 2)
    assert ev["periods_seen"] == 6


def test_a_run_too_short_to_tell_says_so():
    """Issue 29: the 200-bead, 15-cycle runs stated period 6 from a 10-cycle window."""
    from wetgranular.dem.analysis import describe_period

    a = analyse(synthetic(f=50.0, period=3, cycles=15, lid=False))
    assert a.attractor_period == 3  # found ...
    assert a.periods_seen == 2  # ... from two orbits in the 10-cycle window
    assert a.period_confidence == "too_short"
    assert a.to_dict()["period_text"] == "3? (seen 2 times: run too short to tell)"
    six = analyse(synthetic(f=50.0, period=6, cycles=15, lid=False))  # two flights only
    assert six.state == "irregular"
    assert six.to_dict()["period_text"] == "none (run too short to tell)"
    long = analyse(synthetic(f=50.0, period=6, cycles=6 * 9, lid=False))
    assert long.period_confidence == "high"
    assert long.periods_seen >= 5
    assert describe_period(None, 0, "too_short") == "none (run too short to tell)"


def test_jitter_lowers_the_confidence():
    from wetgranular.dem.analysis import period_evidence

    iv = np.full(15, 2.0)
    iv[[3, 9]] = [2.4, 1.6]  # 2 of 15 orbits off by 0.4 cycle (> the 0.25 tolerance)
    clean = np.r_[0.0, np.cumsum(np.full(15, 2.0))]
    noisy = np.r_[0.0, np.cumsum(iv)]
    ev = period_evidence(noisy)
    assert ev["attractor_period"] == 2
    assert 0.75 <= ev["period_share"] < 0.9
    assert ev["period_confidence"] == "low"
    assert period_evidence(clean)["period_confidence"] == "high"


def test_irregular_flights_are_too_short_or_low_never_high():
    from wetgranular.dem.analysis import period_evidence

    rng = np.random.default_rng(0)
    few = np.cumsum(rng.uniform(0.6, 2.4, 6))
    many = np.cumsum(rng.uniform(0.6, 2.4, 30))
    assert period_evidence(few)["attractor_period"] is None
    assert period_evidence(few)["period_confidence"] == "too_short"
    assert period_evidence(many)["period_confidence"] == "low"


@settings(max_examples=25, deadline=None)
@given(period=st.integers(1, 4), orbits=st.integers(1, 12))
def test_orbits_seen_never_exceed_the_orbits_run(period, orbits):
    from wetgranular.dem.analysis import period_evidence

    u = np.arange(orbits + 1) * float(period)
    ev = period_evidence(u)
    assert ev["periods_seen"] <= orbits
    if orbits < 2:  # fewer than 3 departures: nothing is stated
        assert ev["attractor_period"] is None
    assert (ev["period_confidence"] == "too_short") == (orbits < 3)
