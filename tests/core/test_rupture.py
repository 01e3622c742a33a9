"""Rupture integration: converged in the tolerance, and the analytic no-force limit."""

import math

import pytest
from scipy.integrate import solve_ivp

import wetgranular as wg
from wetgranular.core.rupture import rupture
from wetgranular.model.point import kernel_constants
from wetgranular.model.record import sine_record


@pytest.fixture
def consts():
    return kernel_constants(wg.preset("A"), 60.0)


@pytest.mark.parametrize("gam", [8.0, 10.0, 15.0, 25.0])
def test_rupture_converges_with_tolerance(consts, gam):
    n, kappa, sc = consts["n"], float(consts["kappa"]), float(consts["sc"])
    t0 = math.asin((n + 1) / gam)
    results = [
        rupture(1.0, t0, sine_record(gam, n=n, kappa=kappa, sc=sc, rtol=rtol))
        for rtol in (1e-6, 1e-8, 1e-10, 1e-12)
    ]
    assert len({r[0] for r in results}) == 1
    taus = [r[1] for r in results]
    # errors shrink with the tolerance and the default (1e-9) is within 1e-8 rad of 1e-12
    e = [abs(t - taus[-1]) for t in taus[:-1]]
    assert e[1] <= e[0] + 1e-13
    assert e[2] <= e[1] + 1e-13
    assert e[2] < 1e-9
    tau9 = rupture(1.0, t0, sine_record(gam, n=n, kappa=kappa, sc=sc, rtol=1e-9))[1]
    assert abs(tau9 - taus[-1]) < 1e-8


@pytest.mark.parametrize("gam", [8.0, 12.0, 20.0])
def test_rupture_matches_scipy_dop853(consts, gam):
    n, kappa, sc = consts["n"], float(consts["kappa"]), float(consts["sc"])
    t0 = math.asin((n + 1) / gam)

    def rhs(t, y):
        S = kappa * max(y[0], 0.0)
        return [y[1], gam * math.sin(t) - 1.0 - n / (1 + 2.1 * S + 10 * S * S)]

    def reach(t, y):
        return y[0] - sc

    reach.terminal = True
    reach.direction = 1

    def back(t, y):
        return y[0] + 1e-300 if t > t0 + 1e-9 else 1.0

    back.terminal = True
    back.direction = -1
    sol = solve_ivp(
        rhs,
        (t0, t0 + 2 * math.pi),
        [0.0, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-16,
        events=[reach, back],
    )
    status, tau, s, u = rupture(1.0, t0, sine_record(gam, n=n, kappa=kappa, sc=sc, rtol=1e-10))
    if len(sol.t_events[0]):
        assert status == 1
        assert abs(tau - sol.t_events[0][0]) < 1e-8
        assert abs(u - sol.y_events[0][0][1]) < 1e-7
    else:
        assert status == 0


def test_no_cohesion_limit_is_free_flight():
    # n = 0: s'' = Gamma sin(tau) - 1 exactly; s(t) known in closed form
    gam, t0, sc = 3.0, math.asin(1 / 3.0), 0.05
    status, tau, s, u = rupture(1.0, t0, sine_record(gam, n=0.0, kappa=1.0, sc=sc, rtol=1e-11))

    def s_exact(t):
        d = t - t0
        return -gam * (math.sin(t) - math.sin(t0) - math.cos(t0) * d) - 0.5 * d * d

    assert status == 1
    assert abs(s_exact(tau) - sc) < 1e-10
