"""Tests of the SciPy reference implementation of the bouncing model (the test oracle)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import wetgranular as wg
from wetgranular.model import theory
from wetgranular.model.reference import reference_events, reference_periodicity

KEYS = {"state", "stick_period", "attractor_period", "lid_contact", "lyapunov"}
NO_LID = 100.0  # container height (m) that the particle never reaches


@pytest.fixture(scope="module")
def preset_a():
    return wg.preset("A")


@pytest.fixture(scope="module")
def instant_no_lid():
    return wg.preset("A", rupture="instant", container_height=NO_LID)


@pytest.fixture(scope="module")
def dry_no_lid():
    return wg.preset("A", surface_tension=0.0, container_height=NO_LID)


def _gamma_at(x, n):
    """Gamma with sqrt(Gamma^2 - (n+1)^2) = pi x."""
    return math.sqrt((math.pi * x) ** 2 + (n + 1.0) ** 2)


# ---------------------------------------------------------------- class I bands (instant)
def test_class1_upper_half_of_bands_has_theoretical_stick_period(instant_no_lid):
    """Upper half of each class I band: stick period ceil(sqrt(Gamma^2-(n+1)^2)/pi) = T.

    (In the lower part of the bands for T >= 3 (n = 5.63) the particle lands inside the next
    detachment window and re-launches, so the band formula does not hold there.)
    """
    p = instant_no_lid
    rng = np.random.default_rng(20001)
    for T in range(1, 9):
        for _ in range(3):
            x = T - rng.uniform(0.01, 0.5)
            gamma = _gamma_at(x, p.n)
            out = reference_periodicity(p, rng.uniform(20.0, 120.0), gamma)
            assert out["state"] == "sticking", (T, x, out)
            assert out["stick_period"] == T == theory.class1_period(gamma, p.n), (T, x, out)
            assert out["attractor_period"] == T
            assert out["lid_contact"] is False
            assert out["lyapunov"] is None


@pytest.mark.parametrize("T", [1, 2, 3, 5])
def test_class1_band_edge_from_below(instant_no_lid, T):
    p = instant_no_lid
    edge = theory.class1_band_edge(T, p.n)
    out = reference_periodicity(p, 50.0, edge * (1 - 1e-7))
    assert out["stick_period"] == T


def test_class1_independent_of_frequency(instant_no_lid):
    p = instant_no_lid
    for gamma in (8.0, 10.0, 13.0, 17.0):
        results = {reference_periodicity(p, f, gamma)["stick_period"] for f in (20.0, 65.0, 120.0)}
        assert len(results) == 1, (gamma, results)


def test_class1_lower_part_of_band_deviates(instant_no_lid):
    """Documented finding: just above a band edge (T >= 3) the period is not T."""
    p = instant_no_lid
    out = reference_periodicity(p, 40.0, _gamma_at(2.05, p.n))  # band T = 3, lowest 5 %
    assert out["state"] == "sticking"
    assert out["stick_period"] != 3


# ---------------------------------------------------------------- dry limit
@pytest.mark.parametrize("f", [20.0, 60.0, 110.0])
@pytest.mark.parametrize("rupture", ["willett", "instant"])
def test_dry_limit_period_one_orbit_is_periodic_not_chaotic(dry_no_lid, f, rupture):
    p = dry_no_lid.replace(rupture=rupture)
    assert p.n == 0.0
    gamma = math.sqrt(1.0 + math.pi**2) * 1.005
    out = reference_periodicity(p, f, gamma)
    assert out["state"] == "periodic"
    assert out["attractor_period"] == 1
    assert out["stick_period"] is None
    assert out["lid_contact"] is False
    assert out["lyapunov"] is not None
    assert out["lyapunov"] < 0.0


def test_dry_limit_below_first_edge_sticks_with_period_one(dry_no_lid):
    out = reference_periodicity(dry_no_lid, 60.0, 3.0)
    assert out["state"] == "sticking"
    assert out["stick_period"] == 1


# ---------------------------------------------------------------- no detachment
@pytest.mark.parametrize("excess", [-1.0, 0.0, 0.01])
def test_no_detachment_at_and_below_threshold(preset_a, excess):
    out = reference_periodicity(preset_a, 60.0, preset_a.n + 1.0 + excess)
    assert out == {
        "state": "no_detachment",
        "stick_period": None,
        "attractor_period": None,
        "lid_contact": False,
        "lyapunov": None,
    }


def test_gamma_zero_is_no_detachment(preset_a):
    assert reference_periodicity(preset_a, 60.0, 0.0)["state"] == "no_detachment"
    assert reference_events(preset_a, 60.0, 0.0, 3) == []


def test_bridges_that_never_break_are_no_detachment(preset_a):
    gamma = preset_a.n + 1.2
    kinds = [e[0] for e in reference_events(preset_a, 60.0, gamma, 3)]
    assert kinds[:3] == ["rupture_bottom", "fail_bottom", "stick_bottom"]
    assert "flight" not in kinds
    assert reference_periodicity(preset_a, 60.0, gamma)["state"] == "no_detachment"
    # the instant law has no bridges: the same point leaves and comes back
    instant = reference_periodicity(preset_a.replace(rupture="instant"), 60.0, gamma)
    assert instant["state"] == "sticking"


# ---------------------------------------------------------------- preset A, willett
def test_preset_a_willett_60hz_gamma10(preset_a):
    """Bridges slow the departure: stick period 2 instead of the instant law's 3, no lid."""
    out = reference_periodicity(preset_a, 60.0, 10.0)
    assert set(out) == KEYS
    assert out == {
        "state": "sticking",
        "stick_period": 2,
        "attractor_period": 2,
        "lid_contact": False,
        "lyapunov": None,
    }
    assert reference_periodicity(preset_a.replace(rupture="instant"), 60.0, 10.0)[
        "stick_period"
    ] == theory.class1_period(10.0, preset_a.n)
    kinds = [e[0] for e in reference_events(preset_a, 60.0, 10.0, 2.2)]
    assert kinds == [
        "rupture_bottom",
        "flight",
        "impact_bottom",  # inside the detachment window: ruptures again at once
        "rupture_bottom",
        "flight",
        "impact_bottom",  # outside: sticks until the window of cycle 2
        "stick_bottom",
        "rupture_bottom",
    ]


def test_class2_reaches_the_lid(preset_a):
    out = reference_periodicity(preset_a, 20.0, 15.0)
    assert out["state"] == "sticking"
    assert out["lid_contact"] is True
    assert 15.0 > theory.lid_gamma(20.0, preset_a.L, preset_a.n)


def test_periodic_orbit_lyapunov_negative(preset_a):
    out = reference_periodicity(preset_a, 120.0, 11.0)
    assert out["state"] == "periodic"
    assert out["attractor_period"] == 1
    assert out["lyapunov"] < 0.0


# ---------------------------------------------------------------- invariants of the flights
def _check_flights(params, f, gamma, cycles):
    """Every sampled flight stays between bottom and lid and ends on the wall it hits."""
    omega = 2 * math.pi * f
    ltil = params.L * omega**2 / params.gravity
    events = reference_events(params, f, gamma, cycles)
    n_flights = 0
    for (kind, tau0, z0, v0), (kind1, tau1, z1, _v1) in zip(events, events[1:], strict=False):
        if kind != "flight":
            continue
        assert kind1 in ("impact_bottom", "impact_lid")
        n_flights += 1
        tau = np.linspace(tau0, tau1, 20001)
        z = z0 + v0 * (tau - tau0) - (tau - tau0) ** 2 / 2
        bottom = gamma * np.sin(tau)
        assert np.all(z - bottom >= -1e-9), (f, gamma, tau0)
        assert np.all(bottom + ltil - z >= -1e-9), (f, gamma, tau0)
        wall = gamma * math.sin(tau1) + (ltil if kind1 == "impact_lid" else 0.0)
        assert z[-1] == pytest.approx(wall, abs=1e-9)
        assert z1 == pytest.approx(wall, abs=1e-12)
    return n_flights


@pytest.mark.parametrize(
    ("f", "gamma", "rupture"),
    [
        (60.0, 10.0, "willett"),
        (20.0, 15.0, "willett"),
        (100.0, 30.0, "instant"),
        (40.0, 14.0, "willett"),
    ],
)
def test_particle_stays_between_walls(preset_a, f, gamma, rupture):
    assert _check_flights(preset_a.replace(rupture=rupture), f, gamma, 6) >= 1


_PRESETS = {}


@settings(max_examples=80, deadline=None)
@given(
    f=st.floats(20.0, 120.0),
    gamma=st.floats(6.9, 30.0),
    rupture=st.sampled_from(["willett", "instant"]),
)
def test_particle_stays_between_walls_property(f, gamma, rupture):
    if rupture not in _PRESETS:  # built once: the preset, not the flight, is the slow part
        _PRESETS[rupture] = wg.preset("A", rupture=rupture)
    # just above Gamma = n + 1 the Willett bridge can pull the layer back before any flight
    # (f=53, Gamma=7): such an example checks nothing, so it is discarded, not passed
    assume(_check_flights(_PRESETS[rupture], f, gamma, 4) >= 1)


def test_grazing_dry_flight_never_skips_impact(dry_no_lid):
    # just above the period-1 edge the dry particle lands very close to tangentially
    p = dry_no_lid.replace(rupture="instant")
    _check_flights(p, 50.0, math.sqrt(1.0 + math.pi**2) * 1.0001, 6)


# ---------------------------------------------------------------- events and inputs
def test_event_grammar(preset_a):
    events = reference_events(preset_a, 40.0, 14.0, 10)
    taus = [e[1] for e in events]
    assert taus == sorted(taus)
    allowed_next = {
        "rupture_bottom": {"flight", "fail_bottom"},
        "rupture_lid": {"flight", "fail_lid"},
        "flight": {"impact_bottom", "impact_lid"},
        "impact_bottom": {"rupture_bottom", "stick_bottom"},
        "impact_lid": {"rupture_lid", "stick_lid"},
        "fail_bottom": {"stick_bottom"},
        "fail_lid": {"stick_lid"},
        "stick_bottom": {"rupture_bottom"},
        "stick_lid": {"rupture_lid"},
    }
    for (a, *_), (b, *_) in zip(events, events[1:], strict=False):
        assert b in allowed_next[a], (a, b)


@pytest.mark.parametrize(
    ("f", "gamma"), [(0.0, 10.0), (-1.0, 10.0), (math.nan, 10.0), (60.0, -1.0), (60.0, math.inf)]
)
def test_bad_point_raises(preset_a, f, gamma):
    with pytest.raises(ValueError, match="not allowed"):
        reference_periodicity(preset_a, f, gamma)


def test_dip_between_samples_is_found(instant_no_lid):
    """A flight that dips 1e-10 below the bottom between two samples is not skipped."""
    from wetgranular.model.reference import BOTTOM, SAMPLES_PER_PERIOD, _Departure, _Model

    model = _Model(instant_no_lid, 50.0, 10.0)
    G, tau0 = model.G, math.pi / 2 - 1.0
    h = 2 * math.pi / SAMPLES_PER_PERIOD
    t_star = (round((math.pi / 2 - tau0) / h) + 0.5) * h  # mid-interval, at the container top
    delta = 1e-10

    def drive(dt):
        return G * math.sin(tau0 + dt) - G * math.sin(tau0) - G * math.cos(tau0) * dt

    # relative start (gap, rate) such that gap(t_star) = -delta and gap'(t_star) = 0
    rate = t_star + G * math.cos(tau0 + t_star) - G * math.cos(tau0)
    gap0 = -delta - rate * t_star + t_star**2 / 2 + drive(t_star)
    assert gap0 > 0.0
    dep = _Departure(False, tau0, gap0, rate)
    bottom_gap, _ = model._gaps(BOTTOM, dep)
    samples = bottom_gap(np.arange(0.0, t_star + 3 * h, h))
    assert samples.min() > 0.0  # plain sampling up to past the dip would miss the impact
    wall, tau = model.flight(BOTTOM, dep)
    expected = t_star - math.sqrt(2 * delta / (G * math.sin(tau0 + t_star) - 1.0))
    assert wall == BOTTOM
    assert tau - tau0 == pytest.approx(expected, abs=1e-10)
    assert abs(bottom_gap(tau - tau0)) < 1e-14
