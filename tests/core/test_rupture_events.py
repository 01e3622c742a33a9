"""Rupture events of core/rupture.py where they are hardest: grazing the rupture distance.

The oracle is scipy's DOP853 at rtol 1e-12 on the gap equation written out here,
s'' = sig (-1 - z''(tau)) - n / (1 + 2.1 S + 10 S^2), S = kappa max(s, 0) (model.md section
3, Willett's law), with z'' from the record's Fourier terms.  The rupture distance is set from
the oracle's own excursion maximum s_max: a hair below it the bridges break near the top
of the excursion (the gap exceeds s_c only for a moment, often between two step ends of the
kernel's integrator: the case of its in-step extremum search), a hair above it the rupture
fails and the layer lands back on the wall.  Both walls, the sine and a Fourier drive.

And the quintic Hermite interpolant that seeds the kernel's event search: exact on quintics.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import wetgranular as wg
from wetgranular.core import record as R
from wetgranular.core.rupture import _hermite, rupture
from wetgranular.model.point import kernel_constants
from wetgranular.model.record import fourier_record, sine_record

C60 = kernel_constants(wg.preset("A"), 60.0)
N, KAPPA = float(C60["n"]), float(C60["kappa"])


def _zdd(k, t):
    s = math.sin(t)
    if k[R.K_DRIVE] != 0:
        for j in range(int(k[R.K_NTERMS])):
            q, r, ph = k[R.K_TERMS + 3 * j : R.K_TERMS + 3 * j + 3]
            s += r * q * q * math.sin(q * t + ph)
    return -k[R.K_AMP] * s


def _integrate(k, sig, t0, t1, *events, rtol=1e-12, max_step=math.inf, near=math.inf):
    """The gap equation from rest at ``t0`` to ``t1`` by DOP853 at rtol 1e-12, dense.

    ``max_step`` bounds the step (rad) where the gap is below ``near`` (everywhere by
    default): an event between two step ends, such as a dip of the gap below the wall
    shorter than a step, is seen only if a step ends inside it.  With a finite ``near`` the
    integration is split where the gap crosses ``near`` (terminal events, the state carried
    over): steps of at most ``max_step`` below it, of at most :data:`FAR_MAX_STEP` above it.
    Returns an object with ``t_events``, ``y_events`` (one list per event, over all pieces)
    and ``sol`` (the dense solution over the pieces).
    """

    n, kappa = k[R.K_N], k[R.K_KAPPA]

    def rhs(t, y):
        S = kappa * max(y[0], 0.0)
        return [y[1], sig * (-1.0 - _zdd(k, t)) - n / (1.0 + 2.1 * S + 10.0 * S * S)]

    def run(ta, ya, evs, step):
        return solve_ivp(
            rhs,
            (ta, t1),
            ya,
            method="DOP853",
            rtol=rtol,
            atol=1e-18,
            max_step=step,
            dense_output=True,
            events=list(evs),
        )

    if not (math.isfinite(near) and math.isfinite(max_step)):
        return run(t0, [0.0, 0.0], events, max_step)

    def crossing(direction):
        def ev(t, y):
            return y[0] - near

        ev.terminal, ev.direction = True, direction
        return ev

    leave, enter = crossing(1.0), crossing(-1.0)
    t_events = [[] for _ in events]
    y_events = [[] for _ in events]
    pieces = []
    t, y, below = t0, [0.0, 0.0], True  # from rest on the wall: below ``near``
    while True:
        sol = run(t, y, (*events, leave if below else enter), max_step if below else FAR_MAX_STEP)
        assert sol.status >= 0, sol.message
        pieces.append((sol.t[0], sol.t[-1], sol.sol))
        for i in range(len(events)):
            t_events[i].extend(sol.t_events[i])
            y_events[i].extend(sol.y_events[i])
        stop = any(
            getattr(e, "terminal", False) and len(sol.t_events[i]) for i, e in enumerate(events)
        )
        if stop or sol.status == 0 or not len(sol.t_events[-1]):
            break
        t, y, below = sol.t_events[-1][0], sol.y_events[-1][0], not below

    def dense(tt):
        for _lo, hi, f in pieces:
            if tt <= hi:
                return f(tt)
        return pieces[-1][2](tt)

    return SimpleNamespace(
        t_events=[np.asarray(x) for x in t_events],
        y_events=[np.asarray(x).reshape(-1, 2) for x in y_events],
        sol=dense,
    )


def _top_event(t0, terminal=False):
    """Event at the maxima of the gap (s' = 0 descending), after the start at rest."""

    def top(t, y):
        return y[1] if t > t0 + 1e-9 else 1.0

    top.terminal = terminal
    top.direction = -1
    return top


def _oracle(k, sig, t0, sc, **opts):
    """(status, phase, rate) of the rupture from rest at t0, by solve_ivp; and s_max.

    One integration over a period with dense output, stopped where the gap closes again;
    the maxima of s are the events s' = 0 (descending).  The bridges break at the first
    phase where s = sc: a root of the dense solution on the rise to the first maximum at
    or above sc (found with brentq, so a graze of the maximum by 1e-6 is not missed the way
    an event function sampled at step ends misses it).  The landing is the event s = 0
    (descending) at step ends: ``opts`` (``rtol``, ``max_step`` of :func:`_integrate`) must
    make a step end inside the shortest dip below the wall that is to be seen.
    """
    from scipy.optimize import brentq

    def back(t, y):
        return y[0] if t > t0 + 1e-6 else 1.0

    back.terminal = True
    back.direction = -1
    sol = _integrate(k, sig, t0, t0 + k[R.K_PERIOD], _top_event(t0), back, **opts)
    tops, ytops = sol.t_events[0], sol.y_events[0]
    assert len(tops), "no excursion maximum within a period"
    smax = ytops[0][0]
    assert smax > 0.0
    lo = t0
    for tm, ym in zip(tops, ytops, strict=True):
        if ym[0] >= sc:
            tr = brentq(lambda t: sol.sol(t)[0] - sc, lo, tm, xtol=1e-15, rtol=1e-15)
            return (1, tr, float(sol.sol(tr)[1])), smax
        lo = tm
    if math.isfinite(sc):
        assert len(sol.t_events[1]), "neither rupture nor landing within a period"
        return (0, sol.t_events[1][0], sol.y_events[1][0][1]), smax
    return None, smax


def _smax(k, sig, t0):
    return _oracle(k, sig, t0, math.inf)[1]


def _records():
    out = []
    # n = 5.6 (set A at 60 Hz): the bottom releases above Gamma = 6.6, the lid above 4.6
    for gam in (7.0, 9.0):
        out.append((f"sine G{gam:g} bottom", sine_record(gam, n=N, kappa=KAPPA), 1.0))
    out.append(("sine G4.8 lid", sine_record(4.8, n=N, kappa=KAPPA), -1.0))
    k = fourier_record(5.0, [(2, 0.3, 0.7)], n=N, kappa=KAPPA)
    out.append(("fourier 2 bottom", k, 1.0))
    k = fourier_record(3.0, [(3, 0.2, 2.0)], n=N, kappa=KAPPA)
    out.append(("fourier 3 lid", k, -1.0))
    return out


RECORDS = _records()


def _start(k, sig):
    """The first window start of the wall (slot of the prepared record)."""
    if k[R.K_DRIVE] == 0:
        return k[R.K_SWIN_B] if sig > 0 else k[R.K_SWIN_L]
    slot = R.K_WIN_B if sig > 0 else R.K_WIN_L
    assert k[R.K_NWIN_B if sig > 0 else R.K_NWIN_L] >= 1
    return k[slot]


@pytest.mark.parametrize(("name", "k", "sig"), RECORDS, ids=[r[0] for r in RECORDS])
@pytest.mark.parametrize("eps", [-1e-6, -1e-4, 1e-4, 1e-6])
def test_grazing_rupture_is_decided_as_the_oracle(name, k, sig, eps):
    """s_c a relative ``eps`` above (failure) or below (rupture) the excursion's maximum."""
    t0 = _start(k, sig)
    smax = _smax(k, sig, t0)
    k = k.copy()
    k[R.K_SC] = smax * (1.0 + eps)
    k[R.K_RTOL] = 1e-11
    (want, t_want, u_want), _ = _oracle(k, sig, t0, k[R.K_SC])
    status, tau, s, u = rupture(sig, t0, k)
    assert status == want == (1 if eps < 0 else 0)
    # near the top the gap rate is tiny and the crossing phase is ill-conditioned:
    # d tau ~ ds / u with u ~ sqrt(|eps|)
    assert tau == pytest.approx(t_want, abs=1e-6)
    assert s == (k[R.K_SC] if status == 1 else 0.0)
    assert u == pytest.approx(u_want, abs=1e-6 * max(1.0, abs(u_want)))
    assert (u > 0.0) if status == 1 else (u < 0.0)


@pytest.mark.parametrize(("name", "k", "sig"), RECORDS, ids=[r[0] for r in RECORDS])
def test_rupture_far_from_grazing_is_the_oracle(name, k, sig):
    t0 = _start(k, sig)
    k = k.copy()
    k[R.K_SC] = 0.3 * _smax(k, sig, t0)
    k[R.K_RTOL] = 1e-11
    (want, t_want, u_want), _ = _oracle(k, sig, t0, k[R.K_SC])
    status, tau, s, u = rupture(sig, t0, k)
    assert status == want == 1
    assert tau == pytest.approx(t_want, abs=1e-9)
    assert u == pytest.approx(u_want, rel=1e-8)


def test_hermite_interpolant_is_exact_on_quintics():
    """Value, slope and curvature at both ends fix a quintic: the interpolant is that quintic
    (and its derivative is the quintic's) anywhere in the step."""
    rng = np.random.default_rng(2)
    for _ in range(200):
        c = rng.normal(size=6)
        h = float(rng.uniform(1e-3, 2.0))
        p = np.polynomial.Polynomial(c)
        dp, ddp = p.deriv(), p.deriv(2)
        args = (float(p(0)), float(dp(0)), float(ddp(0)), float(p(h)), float(dp(h)), float(ddp(h)))
        for x in rng.uniform(0.0, 1.0, 5):
            val, der = _hermite(float(x), h, *args)
            scale = float(np.max(np.abs(c))) * (1.0 + h) ** 5
            assert val == pytest.approx(float(p(x * h)), abs=1e-12 * scale)
            assert der == pytest.approx(float(dp(x * h)), abs=1e-11 * scale / h)


def test_rupture_not_decided_within_a_period_is_status_minus_one():
    """From the lid at Gamma 5.5 the gap grows to about 10.8 and never closes within the
    period; with s_c beyond that the rupture is undecided: status -1 one period later."""
    k = sine_record(5.5, n=N, kappa=KAPPA, sc=50.0)
    t0 = k[R.K_SWIN_L]
    status, tau, s, u = rupture(-1.0, t0, k)
    assert status == -1
    assert t0 + 2 * math.pi <= tau < t0 + 2 * math.pi + 0.5  # at most one step of HMAX past
    assert 5.0 < s < 50.0


def test_guess_is_the_root_of_the_interpolant():
    """_guess: where the quintic Hermite interpolant of the step reaches ``target``."""
    from wetgranular.core.rupture import _guess

    rng = np.random.default_rng(8)
    for _ in range(100):
        h = float(rng.uniform(0.01, 0.5))
        root = float(rng.uniform(0.05, 0.95)) * h
        # a cubic (the quintic interpolant is exact on it) with a simple root at ``root``:
        # the other factor, 2 + c2 x + c3 x^2, stays positive on [0, h]
        c2, c3 = rng.uniform(-1, 1, 2) * 0.1
        p = np.polynomial.Polynomial.fromroots([root]) * np.polynomial.Polynomial([2.0, c2, c3])
        target = float(rng.uniform(-0.5, 0.5))
        q = p + target
        dq, ddq = q.deriv(), q.deriv(2)
        args = (float(q(0)), float(dq(0)), float(ddq(0)), float(q(h)), float(dq(h)), float(ddq(h)))
        assert (args[0] - target) * (args[3] - target) < 0
        d = _guess(h, *args, target)
        assert d == pytest.approx(root, abs=1e-12 * max(1.0, h))


def test_extremum_search_finds_the_turning_point_inside_a_step():
    """_extremum: the sub-step at which the gap rate vanishes, for steps of several lengths
    straddling the top of an excursion, from both walls, sine and Fourier.  (The gap rate is
    concave at every top here: after the window z''' has the sign that makes the third
    derivative of the gap negative, so the first secant guess falls before the top.)"""
    sides = set()
    for _, k, sig in RECORDS:
        sides |= _check_extremum_search(k, sig)
    assert sides == {"before"}


def _check_extremum_search(k, sig):
    from wetgranular.core.bridge import rupture_acc_c, unpack
    from wetgranular.core.drive import head
    from wetgranular.core.rupture import N_STAGES, _extremum, _sub

    t0 = _start(k, sig)
    k = k.copy()
    k[R.K_SC] = 1e3  # no rupture in the way
    c = unpack(head(k))
    kt = None if k[R.K_DRIVE] == 0 else k
    Ks, Ku = np.empty(N_STAGES + 1), np.empty(N_STAGES + 1)
    sol = _integrate(k, sig, t0, t0 + 7.0, _top_event(t0, terminal=True))
    t_top = sol.t_events[0][0]
    sides = set()
    for back in (0.02, 0.1, 0.2):
        for hb in (1.1 * back, 2.0 * back, 0.5):
            tau = t_top - back
            s, u = sol.sol(tau)
            acc = rupture_acc_c(tau, s, sig, c, kt)
            _, ub = _sub(tau, s, u, acc, hb, sig, c, kt, Ks, Ku)
            assert u > 0.0 > ub
            sides.add("before" if hb * u / (u - ub) < back else "after")
            dm = _extremum(tau, s, u, acc, hb, ub, sig, c, kt, Ks, Ku)
            assert 0.0 < dm < hb
            assert dm == pytest.approx(back, abs=1e-7)
            _, um = _sub(tau, s, u, acc, dm, sig, c, kt, Ks, Ku)
            assert abs(um) < 1e-9 * max(1.0, abs(u))
    return sides


#: The Fourier drive z = A [sin tau + 0.15 sin(3 tau + 0.5)] with n = 1, kappa = 0.6: from the
#: bottom's first window the gap rises, falls, and is caught by the second window before it
#: closes; at A = A_TOUCH its minimum touches the wall (found by bisection on the DOP853
#: oracle: for A a little above the minimum is positive, a little below the gap dips
#: through the wall and out again within a fraction of a step)
A_TOUCH = 1.9078567307570091

#: The oracle's largest step (rad) in the touch-down tests.  A dip of the gap below the wall
#: is seen by the oracle only if one of its steps ends inside it (the landing is an event at
#: step ends).  Near the touch the dip is D = 2 sqrt(2 depth / s'') long, depth = 4.7 |dA|
#: and s'' = 1.76 at the minimum: D = 0.046 rad at dA = -1e-4, 0.0147 at -1e-5, 0.0046 at
#: -1e-6, 0.0015 at -1e-7.  DOP853 at rtol 1e-12 takes steps of 0.02-0.06 rad on the smooth
#: gap (h ~ rtol^(1/8): a tighter rtol hardly shortens them), so without a bounded step
#: whether the oracle sees a dip of dA >= -1e-6 depends on where its step ends happen to
#: fall: with scipy 1.17.1 it missed dA = -1e-7 on one machine and saw it on another, misses
#: -3e-7 and -3e-8, and at rtol 1e-13 misses -1e-6 as well.  A test there sits on the edge of
#: its oracle's conditioning.  With steps of at most TOUCH_MAX_STEP every dip tested holds
#: >= 9 step ends, and the test requires the same answer (to 1e-10; they agree to 1e-12)
#: from the oracle at a quarter of that step and rtol 1e-13.
TOUCH_MAX_STEP = 5e-4

#: The gap (dimensionless) below which the touch-down oracle's steps are bounded by
#: :data:`TOUCH_MAX_STEP`: 21 times the deepest dip tested (4.7e-4 at dA = -1e-4).  The gap
#: rises to 0.49 and is below 0.01 only on 0.3-0.45 rad of the 2.4-3.3 rad integrated (the
#: start from rest, around the touch, before the later landing); bounding the steps there
#: only gives the same answers (to 3e-12) for an eighth of the oracle's cost.
TOUCH_NEAR = 0.01

#: The largest step (rad) where the gap is above ``near`` in :func:`_integrate`.  DOP853 at
#: rtol 1e-12 takes 0.02-0.06 rad there; left free, those steps put 5e-10 of error into the
#: landing (dA = -1e-6), more than the 1e-10 to which the oracle must agree with itself; at
#: 0.02 the error stays at the 1e-12 of steps bounded everywhere.  And with
#: |s''| <= 1 + A (1 + 0.15 * 9) + n = 6.5 on the touch-down record an excursion of the gap
#: from ``near`` = 0.01 to the wall and back lasts at least 2 sqrt(2 * 0.01 / 6.5) = 0.11 rad:
#: step ends fall inside it and the crossing of ``near`` is seen.
FAR_MAX_STEP = 0.02


def _touch_record(dA):
    return fourier_record(A_TOUCH + dA, [(3, 0.15, 0.5)], n=1.0, kappa=0.6, sc=50.0, rtol=1e-11)


# dA = -1e-4: the kernel has a step end inside the dip (the failure at a step end); -1e-5 to
# -1e-6: the dip is shorter than the kernel's step at rtol 1e-11 and is found by its in-step
# minimum search (this kills the mutant ``return 0, tau - d, ...`` of the failure found there,
# see docs/mutation-report.md); no shallower dip: below dA = -1e-6 (D < 0.005 rad) the
# landing rate u ~ sqrt(-dA) is so small that the crossing phase d tau ~ ds / u of the kernel
# at rtol 1e-11 (|s| scale s_c = 50) approaches the tolerance 1e-6 (7e-7 at dA = -1e-7).
# Positive dA: the gap stays open and closes later.
@pytest.mark.parametrize("dA", [-1e-4, -1e-5, -3e-6, -1e-6, 1e-6, 1e-4])
def test_touch_down_graze_is_the_oracle(dA):
    """A failed rupture whose gap dips below the wall and is back above it at the end of
    the integrator's step (the in-step minimum search): the layer is back on the wall at
    the first crossing.  Just above the touch the gap stays open and closes later.

    The oracle runs with steps bounded by :data:`TOUCH_MAX_STEP` wherever the gap is below
    :data:`TOUCH_NEAR` (issue 25: at its default steps it missed the dip of dA = -1e-7 with
    scipy 1.17.1) and must agree with itself at a quarter of that step and a tighter rtol:
    the depths tested are resolved with a margin.
    """
    k = _touch_record(dA)
    t0 = _start(k, 1.0)
    near = {"near": TOUCH_NEAR}
    (want, t_want, u_want), _ = _oracle(k, 1.0, t0, k[R.K_SC], max_step=TOUCH_MAX_STEP, **near)
    (fine, t_fine, u_fine), _ = _oracle(
        k, 1.0, t0, k[R.K_SC], rtol=1e-13, max_step=TOUCH_MAX_STEP / 4, **near
    )
    assert fine == want
    assert t_fine == pytest.approx(t_want, abs=1e-10)
    assert u_fine == pytest.approx(u_want, abs=1e-10)
    status, tau, s, u = rupture(1.0, t0, k)
    assert status == want == 0
    assert bool(t_want < 2.5) is (dA < 0)  # the dip, or the later landing
    # the crossing is ill-conditioned near the touch: d tau ~ ds / u with u ~ sqrt(-dA)
    assert tau == pytest.approx(t_want, abs=1e-6)
    assert u == pytest.approx(u_want, abs=2e-6)
