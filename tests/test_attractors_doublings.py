"""Period doublings of the orbit diagram (issue 23, defect 5): the locator against an
independent impact map of the dry completely inelastic ball.

The oracle below is its own numpy/scipy model (no package code): a plate z = Gamma sin(tau)
in units of g / omega^2, a ball that leaves at once with the plate's velocity when it lands
inside the release window (Gamma sin(tau) >= 1), free flight until the gap closes, and the
cycle multiplier from the implicit derivative of the impact condition.  It shares no rule of
the classifier (recurrence, minimal period, cycle cap) nor of the locator.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import wetgranular as wg
from wetgranular.core.bounce import PERIODIC
from wetgranular.model.attractors import bifurcation, period_doublings

DRY = wg.preset("A", surface_tension=0.0, container_height=1.0, rupture="instant")
F = 20.0
FLIP_1 = math.sqrt(math.pi**2 + 4.0)  # period 1 -> 2 (docs/model.md, section 4)


# --- the oracle: the dry ball's impact map, by hand -------------------------------------------


def _next_impact(gamma: float, t0: float) -> float:
    """The phase of the next impact after a take-off at ``t0`` with the plate's velocity."""
    assert gamma * math.sin(t0) >= 1.0, "the ball would stick: not a non-sticking cycle"
    s = np.arange(1e-3, 6.0 * math.pi, 1e-3)
    gap = gamma * math.sin(t0) + gamma * math.cos(t0) * s - 0.5 * s * s - gamma * np.sin(t0 + s)
    k = int(np.argmax(gap <= 0.0))
    assert k > 0
    assert gap[k] <= 0.0
    g = lambda u: (  # noqa: E731
        gamma * math.sin(t0) + gamma * math.cos(t0) * u - 0.5 * u * u - gamma * math.sin(t0 + u)
    )
    return t0 + brentq(g, s[k - 1], s[k], xtol=1e-15, rtol=1e-15)


def _derivative(gamma: float, t0: float, t1: float) -> float:
    """d t1 / d t0 from the impact condition gap(t0, t1) = 0."""
    s = t1 - t0
    d_t0 = s * (1.0 - gamma * math.sin(t0))
    d_t1 = gamma * math.cos(t0) - s - gamma * math.cos(t1)
    return -d_t0 / d_t1


def _cycle(gamma: float, t: float, n: int) -> tuple[float, float]:
    """n impacts from ``t``: (the phase after them, the product of the derivatives)."""
    mult = 1.0
    for _ in range(n):
        t1 = _next_impact(gamma, t)
        mult *= _derivative(gamma, t, t1)
        t = t1
    return t, mult


def _attractor(gamma: float, t: float) -> tuple[float, int, int]:
    """Iterate the map to its attractor: (an impact phase on it, impacts n, periods p)."""
    start = math.asin(1.0 / gamma)  # the release window: Gamma sin(tau) >= 1
    for _ in range(400):
        t = _next_impact(gamma, t)
        if gamma * math.sin(t) < 1.0:  # outside the window: stuck until it opens
            t = start + 2.0 * math.pi * math.ceil((t - start) / (2.0 * math.pi)) + 1e-9
    t = t % (2.0 * math.pi)
    u = t
    for n in range(1, 17):
        u = _next_impact(gamma, u)
        p = round((u - t) / (2.0 * math.pi))
        if abs(u - t - 2.0 * math.pi * p) < 1e-8:
            return t, n, p
    raise AssertionError("no cycle found")


def _cycle_at(gamma: float, guess: float, n: int, p: int) -> tuple[float, float]:
    """The n-impact cycle of p periods near ``guess`` (brentq on the return): (phase, mult)."""
    res = lambda t: _cycle(gamma, t, n)[0] - t - 2.0 * math.pi * p  # noqa: E731
    t = brentq(res, guess - 0.05, guess + 0.05, xtol=1e-14, rtol=1e-15)
    return t, _cycle(gamma, t, n)[1]


def oracle_flip(gamma_stable: float, gamma_stop: float) -> tuple[float, int]:
    """The flip (multiplier = -1) of the attractor at ``gamma_stable``, continued upwards."""
    t, n, p = _attractor(gamma_stable, 0.5 * math.pi)
    box = {"t": t}

    def plus1(x: float) -> float:
        box["t"], mx = _cycle_at(x, box["t"], n, p)
        return mx + 1.0

    g0 = gamma_stable
    for g in np.arange(gamma_stable, gamma_stop, 0.005):
        t0 = box["t"]
        if plus1(g) <= 0.0:
            box["t"] = t0
            return brentq(plus1, g0, g, xtol=1e-13, rtol=1e-15), p
        g0 = g
    raise AssertionError("no flip")


@pytest.fixture(scope="module")
def flip_2():
    """The oracle's period 2 -> 4 flip of the dry ball (and its period)."""
    return oracle_flip(6.45, 6.7)


def test_oracle_reproduces_the_period1_flip():
    """The oracle itself: its period-1 flip is the spec's sqrt(pi^2 + 4)."""
    x, p = oracle_flip(3.6, 3.8)
    assert p == 1
    assert abs(x - FLIP_1) < 1e-10


def _doublings(start: float, stop: float, step: float, before: int):
    g = np.arange(start, stop + 0.5 * step, step)
    b = bifurcation(DRY, F, g, impacts=10)
    return [d for d in b.doublings if d.before == before]


# --- the defect ------------------------------------------------------------------------------

GRIDS_1 = [
    (3.5, 3.9, 0.001),  # the grid: the doubling was reported at 3.70973 ("period")
    (3.5, 3.9, 0.0005),
    (3.5, 3.9, 0.002),
    (3.5, 3.9, 0.005),
    (3.5, 3.9, 0.01),
    (3.5003, 3.9, 0.0007),
    (3.5012, 3.9, 0.003),
    (3.6071, 3.85, 0.0093),
]


@pytest.mark.parametrize(("start", "stop", "step"), GRIDS_1)
def test_defect5_fine_grid_misplaces_the_first_doubling(start, stop, step):
    """Issue 23 defect 5: on the 0.001 grid the impacts per period of the cycle were counted
    over a window whose end the recurring impact of a not yet exactly converged cycle falls
    on either side of (0 at Gamma = 3.709), so Newton was skipped and the doubling bisected
    on the period from rest, which changes where the cycle cap is reached.  Every grid now
    locates the flip sqrt(pi^2 + 4) within 1e-6, by the multiplier."""
    (d,) = _doublings(start, stop, step, 1)
    assert d.after == 2
    assert d.method == "multiplier"
    assert abs(d.value - FLIP_1) < 1e-6


# --- the class: the second doubling, on any grid ----------------------------------------------

GRIDS_2 = [
    (6.3, 6.7, 0.0005),
    (6.3, 6.7, 0.001),
    (6.3, 6.7, 0.002),
    (6.3, 6.7, 0.005),
    (6.3, 6.7, 0.01),
    (6.3017, 6.7, 0.0013),
    (6.4011, 6.7, 0.003),
]


def test_second_doubling_agrees_across_grids_and_with_the_oracle(flip_2):
    """Period 2 -> 4 of the dry ball (before the fix six of these seven grids put it at
    6.57707, by the period): the same value within 1e-6 on every grid, and the oracle's."""
    x2, p2 = flip_2
    assert p2 == 2
    # the oracle's cycle is one flight of two periods: multiplier 1 - sqrt(Gamma^2 - 4 pi^2)
    assert abs(x2 - math.sqrt(4.0 * math.pi**2 + 4.0)) < 1e-9
    found = []
    for start, stop, step in GRIDS_2:
        (d,) = _doublings(start, stop, step, 2)
        assert (d.after, d.method) == (4, "multiplier"), (start, step)
        found.append(d.value)
    assert max(found) - min(found) < 1e-6
    assert max(abs(x - x2) for x in found) < 1e-6


def _dry_labels(start: float, stop: float, step: float):
    g = np.arange(start, stop + 0.5 * step, step)
    b = bifurcation(DRY, F, g, impacts=4, locate=False)
    return g, b.attractor_period.copy(), b.state.copy()


def test_false_period_below_the_flip_creates_no_doubling():
    """A value whose classified period 2 contradicts the continued stable period-1 cycle
    (multiplier in (-1, 1)) opens no doubling: the cycle is continued to where
    multiplier + 1 changes sign."""
    g, per, st = _dry_labels(3.60, 3.80, 0.01)
    k = int(np.argmin(abs(g - 3.66)))  # multiplier there about -0.84
    assert per[k] == 1
    per[k], st[k] = 2, PERIODIC
    ds = period_doublings(DRY, "gamma", g, F, per, st, tol=1e-7)
    assert [(d.before, d.after, d.method) for d in ds] == [(1, 2, "multiplier")]
    assert abs(ds[0].value - FLIP_1) < 1e-6


def test_false_period_above_the_flip_creates_no_doubling():
    """A value above the flip classified period 1 (its period-1 cycle is unstable there:
    multiplier < -1) starts no second 1 -> 2 doubling."""
    g, per, st = _dry_labels(3.60, 3.80, 0.01)
    k = int(np.argmin(abs(g - 3.76)))
    assert per[k] == 2
    per[k], st[k] = 1, PERIODIC
    ds = period_doublings(DRY, "gamma", g, F, per, st, tol=1e-7)
    assert [(d.before, d.after) for d in ds] == [(1, 2)]
    assert abs(ds[0].value - FLIP_1) < 1e-6


def test_sticking_doubling_keeps_the_period_bisection():
    """Period 4 -> 8 of the dry ball is a border collision of sticking orbits: bisected on
    the period from rest, the same value on every grid."""
    found = []
    for start, stop, step in [(7.1, 7.3, 0.01), (7.1, 7.3, 0.001), (7.1013, 7.3, 0.0037)]:
        (d,) = _doublings(start, stop, step, 4)
        assert (d.after, d.method) == (8, "period")
        found.append(d.value)
    assert max(found) - min(found) < 1e-6


def test_wet_flip_agrees_across_grids():
    """The class beyond the dry ball: preset A (Willett) at 60 Hz, period 1 -> 2 (before the
    fix 9.61895 on all three grids, by the period: where the classification from rest
    reaches the cycle cap, 2.6e-3 below the flip).  Every grid gives the same flip, by the
    multiplier."""
    p = wg.preset("A")
    found = []
    for start, stop, step in [(9.5, 9.7, 0.01), (9.5, 9.7, 0.001), (9.5013, 9.7, 0.0037)]:
        g = np.arange(start, stop + 0.5 * step, step)
        (d,) = bifurcation(p, 60.0, g, impacts=4).doublings
        assert (d.before, d.after, d.method) == (1, 2, "multiplier")
        found.append(d.value)
    assert max(found) - min(found) < 1e-6
