"""Coexisting attractors, continuation, orbit diagrams and observables (issue 13, section 6)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.core import bounce as B
from wetgranular.core import record as R
from wetgranular.core.bridge import pull
from wetgranular.core.drive import acceleration, position, velocity
from wetgranular.core.orbits import N_OBS, bridge_energy, classify_start, observables
from wetgranular.model.attractors import (
    basins_points,
    bifurcation,
    continuation_points,
    observables_points,
    start_table,
)
from wetgranular.model.record import kernel_record

DRY = wg.preset("A", surface_tension=0.0, container_height=100.0)


# --- the dry completely inelastic ball (orbit diagram) -------------------------------------


def test_dry_ball_first_period_doubling_sqrt_pi2_plus_4():
    """Period-1 multiplier 1 - sqrt(Gamma^2 - pi^2) = -1 at Gamma = sqrt(pi^2 + 4) = 3.72419
    (the issue's "3.72451" is a misprint of this value); located by bisection on the cycle
    multiplier from a coarse orbit diagram."""
    b = bifurcation(DRY, 60.0, np.arange(3.60, 3.80, 0.01), impacts=10)
    flips = [d for d in b.doublings if d.before == 1 and d.after == 2]
    assert len(flips) == 1
    assert flips[0].method == "multiplier"
    assert abs(flips[0].value - math.sqrt(math.pi**2 + 4.0)) < 1e-4
    assert abs(flips[0].value - math.sqrt(math.pi**2 + 4.0)) < 1e-6


def test_dry_ball_period1_window_starts_at_sqrt_pi2_plus_1():
    """Below sqrt(pi^2 + 1) the period-1 orbit lands outside the release window (sticks);
    above it, it lands inside and leaves at once: the class I sticking edge."""
    b = bifurcation(DRY, 60.0, np.arange(3.20, 3.40, 0.02), impacts=10)
    assert len(b.class_edges) == 1
    assert abs(b.class_edges[0] - math.sqrt(math.pi**2 + 1.0)) < 1e-4


def test_orbit_diagram_phases_match_classification():
    b = bifurcation(DRY, 60.0, np.array([3.5, 3.8, 4.2]), impacts=8, locate=False)
    # period 1: one phase repeated; period 2: two phases
    p1 = b.phase[0]
    assert np.ptp(p1) < 1e-6
    assert len(np.unique(np.round(b.phase[1], 5))) == 2
    assert b.stuck[2].any()
    assert not b.stuck[0].any()
    assert (b.wall[:, :] == 0).all()


def test_orbit_diagram_continuation_and_f_axis():
    p = wg.preset("A", rupture="instant")
    b = bifurcation(p, np.array([50.0, 60.0, 70.0]), 10.0, impacts=5, continuation="up")
    assert b.parameter == "f"
    assert b.phase.shape == (3, 5)
    assert (b.state == 1).all()


# --- basins ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def strip():
    """Preset A (willett), f = 60 Hz, Gamma 5..25: basins (24 starts) and both continuations."""
    p = wg.preset("A")
    g = np.arange(5.0, 25.01, 0.5)
    f = np.full(g.size, 60.0)
    bas = basins_points(p, f, g, n=24)
    up = continuation_points(p, np.array([60.0]), g, direction="up")
    down = continuation_points(p, np.array([60.0]), g, direction="down")
    return p, g, bas, up, down


def test_basin_fractions_sum_to_one(strip):
    _, _, bas, _, _ = strip
    tot = np.nansum(np.where(bas["state"] >= 0, bas["basin_fraction"], 0.0), axis=1)
    assert np.allclose(tot + bas["overflow"] / 24.0, 1.0)
    assert (bas["overflow"] == 0).all()
    # largest basin first
    fr = bas["basin_fraction"]
    assert (np.diff(fr, axis=1) <= 0).all()


def test_attractors_resimulated_keep_their_period(strip):
    p, g, bas, _, _ = strip
    K, ok = kernel_record(p, np.full(g.size, 60.0), g)
    checked = 0
    for i in range(g.size):
        for a in range(int(bas["n_attractors"][i])):
            s = int(bas["state"][i, a])
            if s not in (B.PERIODIC, B.STICKING):
                continue
            e = bas["end"][i, a]
            r = classify_start(K[i], int(e[0]), int(e[1]), e[2], e[3], e[4])
            assert r[0] == s
            assert r[2] == bas["attractor_period"][i, a]
            checked += 1
    assert checked >= g.size // 2


def test_coexistence_found_on_the_strip(strip):
    _, _, bas, _, _ = strip
    assert (bas["n_attractors"] >= 2).any()


def test_continuation_agrees_where_one_attractor(strip):
    """Up and down agree wherever the basins find one attractor; where they disagree the
    basins find at least two (issue 13 section 6)."""
    _, g, bas, up, down = strip
    key = ("state", "attractor_period", "lid_contact")
    differ = np.zeros(g.size, dtype=bool)
    for k in key:
        differ |= up[k][0] != down[k][0]
    one = bas["n_attractors"] == 1
    assert not (differ & one).any(), g[differ & one]
    assert (bas["n_attractors"][differ] >= 2).all()


@settings(max_examples=12, deadline=None)
@given(
    f=st.floats(25.0, 115.0),
    gamma=st.floats(0.0, 30.0),
    rupture=st.sampled_from(["willett", "instant"]),
)
def test_rest_start_reproduces_periodicity(f, gamma, rupture):
    """Start 0 (rest on the bottom at phase 0) of the basin starts is today's start: with
    n = 1 the one attractor is the periodicity() result."""
    p = wg.preset("A", rupture=rupture)
    r = wg.periodicity(p, f, gamma)
    b = wg.basins(p, f, gamma, n=1)
    assert b.n_attractors == 1
    a = b.attractors[0]
    assert (a.state, a.attractor_period, a.stick_period) == (
        r.state,
        r.attractor_period,
        r.stick_period,
    )


def test_start_table_rows():
    t = start_table(10)
    assert t.shape == (10, 5)
    assert tuple(t[0]) == (B.STUCK, 0, 0, 0, 0)
    assert t[1, 1] == 1
    assert (t[2:, 0] == B.FLYING).all()
    assert ((t[2:, 2] >= 0) & (t[2:, 2] < 1)).all()
    assert ((t[2:, 4] > 0) & (t[2:, 4] <= 2)).all()
    r1 = start_table(10, initial="random", rng=3)
    assert np.array_equal(r1, start_table(10, initial="random", rng=3))


# --- observables -------------------------------------------------------------------------


def _wall(k, wall, t):
    z = position(t, k) + (k[R.K_L] if wall == 1 else 0.0)
    return z, velocity(t, k)


def _reference_wall_work(k, events, t_start, t_end):
    """Work done by the walls on the particle over [t_start, t_end] (kernel units), from the
    event list, with the bridge-force work integrated by scipy (independent of the kernel's
    dissipation bookkeeping):

    * stuck on a wall: the contact force a_w + 1 moves with the wall: [v_w^2 / 2 + z_w];
    * an impact (or the re-contact after a failed rupture): impulse (v_w - v_before) v_w;
    * a rupture: the bridge force -sig n phi(s) on the particle, reaction on the wall:
      its power on the particle through the wall is (-sig n phi) v_w.
    """
    kinds, taus, _, vs = events
    W = 0.0
    mode = None
    t_prev = t_start
    wall = 0
    tf = vf = None
    for ev, t, v in zip(kinds, taus, vs):
        if t > t_end:
            break
        name = B.EVENT_NAMES[ev]
        if mode == "stuck":
            za, va = _wall(k, wall, t_prev)
            zb, vb = _wall(k, wall, t)
            W += (0.5 * vb**2 + zb) - (0.5 * va**2 + za)
        if name.startswith("rupture_"):
            wall = 0 if name.endswith("bottom") else 1
            sig = 1.0 if wall == 0 else -1.0
            if k[R.K_BRIDGE] == 0 and k[R.K_N] > 0:

                def rhs(tt, y, sig=sig):
                    s, u, _ = y
                    a = sig * (-1.0 - acceleration(tt, k)) - pull(s, k)
                    return [u, a, -sig * pull(s, k) * velocity(tt, k)]

                def hit(tt, y):
                    return y[0] - k[R.K_SC]

                def back(tt, y):
                    return y[0] + 1e-14

                hit.terminal = True
                back.terminal = True
                back.direction = -1
                sol = solve_ivp(
                    rhs, (t, t + 2 * math.pi), [0.0, 0.0, 0.0], method="DOP853",
                    rtol=1e-11, atol=1e-14, events=(hit, back),
                )  # fmt: skip
                W += sol.y[2, -1]
                u_end = sol.y[1, -1]
                if sol.t_events[1].size:  # failed: re-contact impulse
                    zw, vw = _wall(k, wall, sol.t[-1])
                    W += (-sig * u_end) * vw
            mode = "rupture"
        elif name == "flight":
            tf, vf = t, v
            mode = "flight"
        elif name.startswith("impact_"):
            wall = 0 if name.endswith("bottom") else 1
            vpre = vf - (t - tf)
            W += (v - vpre) * v
            mode = "after"
        elif name.startswith("stick_") or name.startswith("fail_"):
            mode = "stuck"
        t_prev = t
    if mode == "stuck":
        za, va = _wall(k, wall, t_prev)
        zb, vb = _wall(k, wall, t_end)
        W += (0.5 * vb**2 + zb) - (0.5 * va**2 + za)
    return W


@pytest.mark.parametrize(
    ("rupture", "f", "gamma"),
    [("willett", 60.0, 20.0), ("willett", 60.0, 10.0), ("instant", 60.0, 10.0),
     ("instant", 40.0, 25.0)],
)  # fmt: skip
def test_energy_balance_over_the_attractor(rupture, f, gamma):
    """Work done by the walls = energy dissipated at impacts and in bridge rupture, over one
    period of the attractor (to the integration tolerance)."""
    p = wg.preset("A", rupture=rupture)
    K, ok = kernel_record(p, f, gamma)
    k = K[0]
    s, sp, ap, lc, ly, cyc, why, e = B.classify_from(k, B.STUCK, 0, 0.0, 0.0, 0.0)
    assert s in (B.STICKING, B.PERIODIC)
    assert ap > 0
    out = np.zeros(N_OBS)
    ncyc = observables(k, s, ap, int(e[0]), int(e[1]), e[2], e[3], e[4], out)
    assert ncyc == pytest.approx(ap)
    ev = B.simulate_events_from(k, int(e[0]), int(e[1]), e[2], e[3], e[4], ap + 1, 4000)
    W = _reference_wall_work(k, ev, e[2], e[2] + ap * 2 * math.pi)
    D = out[2] * ap
    assert W == pytest.approx(D, rel=1e-6, abs=1e-9)
    assert out[7] + out[8] == pytest.approx(out[2])
    if rupture == "instant":
        assert out[8] == 0.0
    else:
        assert out[8] > 0.0


def test_bridge_energy_closed_form_matches_quadrature():
    from scipy.integrate import quad

    p = wg.preset("A")
    K, _ = kernel_record(p, 60.0, 10.0)
    k = K[0]
    num = quad(lambda s: pull(s, k), 0.0, k[R.K_SC], epsabs=1e-15, epsrel=1e-13)[0]
    assert bridge_energy(k) == pytest.approx(num, rel=1e-10)


def test_class1_impact_velocity_instant_closed_form():
    """Instant rupture, class I sticking orbit of period T: the layer leaves at
    sin(tau_d) = (n+1)/Gamma with the bottom's velocity and lands at tau_i, the first root of
    Gamma sin(tau_d) + Gamma cos(tau_d)(t - tau_d) - (t - tau_d)^2 / 2 = Gamma sin(t); the
    impact speed relative to the bottom is |Gamma cos(tau_d) - (tau_i - tau_d) -
    Gamma cos(tau_i)| g / omega.  At the upper band edge sqrt(pi^2 T^2 + (n+1)^2) it tends
    to 2 pi T g / omega = T g / f."""
    p = wg.preset("A", rupture="instant", container_height=1.0)
    n = p.n
    f = 60.0
    g = p.gravity
    for T in (1, 2, 3):
        edge = math.sqrt(math.pi**2 * T**2 + (n + 1) ** 2)
        for gamma in (edge * (1 - 1e-9), edge - 0.05):
            r = wg.periodicity(p, f, gamma)
            assert r.state == "sticking"
            assert r.stick_period == T
            assert not r.lid_contact
            td = math.asin((n + 1) / gamma)

            def gap(t, gamma=gamma, td=td):
                return (
                    gamma * math.sin(td)
                    + gamma * math.cos(td) * (t - td)
                    - 0.5 * (t - td) ** 2
                    - gamma * math.sin(t)
                )

            # first landing: scan for the first sign change after take-off
            ts = np.linspace(td + 1e-3, td + 2 * math.pi * T + 1.0, 200001)
            gs = np.array([gap(t) for t in ts])
            i = int(np.argmax(gs < 0))
            ti = brentq(gap, ts[i - 1], ts[i], xtol=1e-14)
            rel = abs(gamma * math.cos(td) - (ti - td) - gamma * math.cos(ti))
            o = wg.observables(p, f, gamma)
            assert o["bottom_impact_velocity"] == pytest.approx(
                rel * g / (2 * math.pi * f), rel=1e-9
            )
            assert o["lid_impact_velocity"] is None
        assert o["stuck_lid_fraction"] == 0.0
    o = wg.observables(p, f, math.sqrt(math.pi**2 + (n + 1) ** 2) * (1 - 1e-9))
    assert o["bottom_impact_velocity"] == pytest.approx(g / f, rel=1e-4)


def test_observables_fractions_and_no_detachment():
    p = wg.preset("A")
    o = observables_points(p, np.array([60.0, 60.0, 60.0]), np.array([1.0, 12.0, 20.0]))
    tot = o["flight_fraction"] + o["stuck_bottom_fraction"] + o["stuck_lid_fraction"]
    assert np.allclose(tot, 1.0)
    assert o["stuck_bottom_fraction"][0] == 1.0
    assert o["dissipated_energy"][0] == 0.0
    assert math.isnan(o["bottom_impact_velocity"][0])
    assert o["lid_impact_velocity"][2] > 0.0


# --- bad input -----------------------------------------------------------------------------


@pytest.mark.parametrize("n", [0, -3, 2.5, True])
def test_basins_bad_n(n):
    with pytest.raises(InputError, match="^n="):
        wg.basins(wg.preset("A"), 60.0, 10.0, n=n)


def test_bad_inputs_one_line():
    p = wg.preset("A")
    with pytest.raises(InputError, match="^initial="):
        wg.basins(p, 60.0, 10.0, initial="sobol")
    with pytest.raises(InputError, match="^observables="):
        wg.diagram(p, [60.0], [10.0], observables=["lid_speed"])
    with pytest.raises(InputError, match="^continuation="):
        wg.diagram(p, [60.0], [10.0], continuation="sideways")
    with pytest.raises(InputError, match="^gamma="):
        # a scattered point list is no continuation path
        wg.diagram(p, [60.0], [10.0, 5.0, 20.0], continuation="up")
    with pytest.raises(InputError, match="^gamma="):
        bifurcation(p, 60.0, [10.0, 9.0])
    with pytest.raises(InputError, match="both as ranges"):
        bifurcation(p, [50.0, 60.0], [10.0, 11.0])
    with pytest.raises(InputError, match="^impacts="):
        bifurcation(p, 60.0, [10.0, 11.0], impacts=0)
    with pytest.raises(InputError, match="^continuation_axis="):
        wg.diagram(p, [60.0], [10.0], continuation_axis="f")
