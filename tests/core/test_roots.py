"""Brent's root finder of the kernels against its source, scipy's ``brentq``.

``core.roots.brent`` is a port of the Brent (1973) method as scipy implements it (brentq.c):
the same interpolation, the same acceptance rule and the same tolerance xtol + 4 eps |x|.
A faithful port therefore returns *the same float* as scipy on the same function and bracket,
not only a root within the tolerance: a changed acceptance test or step still converges (the
method falls back to bisection) but to a different last iterate.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.optimize as so

from wetgranular.core import record as R
from wetgranular.core import roots
from wetgranular.core.roots import BOTTOM_GAP, BOTTOM_GAP_RATE, LID_GAP, LID_GAP_RATE, brent, feval

RTOL = 4.0 * 2.220446049250313e-16  # brentq's default rtol, the one of the port


def _brackets(n=150, seed=7):
    """Random free flights and a bracket of their first landing (gap > 0, then < 0)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        amp = rng.uniform(1.5, 30.0)
        t0 = rng.uniform(0.0, 2 * math.pi)
        v0 = amp * math.cos(t0) + rng.uniform(0.1, 20.0)
        z0 = amp * math.sin(t0)
        L = 1e9  # no lid in the way

        def f(x, t0=t0, z0=z0, v0=v0, amp=amp, L=L):
            return feval(BOTTOM_GAP, x, t0, z0, v0, amp, L, None)

        xa = t0 + 1e-3
        if f(xa) <= 0.0:
            continue
        xb = xa
        while f(xb) > 0.0:
            xb += rng.uniform(0.1, 0.6)
        out.append((t0, z0, v0, amp, L, xa, xb, f))
    return out


@pytest.mark.parametrize("xtol", [1e-12, 1e-6, 1e-3])
def test_brent_returns_scipys_brentq_float_for_float(xtol):
    for t0, z0, v0, amp, L, xa, xb, f in _brackets():
        got = brent(BOTTOM_GAP, xa, xb, f(xa), f(xb), t0, z0, v0, amp, L, None, xtol)
        want = so.brentq(f, xa, xb, xtol=xtol, rtol=RTOL)
        assert got == want, (t0, z0, v0, amp, xa, xb, xtol)


def test_brent_on_the_lid_gap_and_a_rate_matches_brentq():
    """The other kinds of ``feval`` go through the same iteration (lid gap, gap rate)."""
    amp, L = 4.0, 6.0
    t0, z0 = 0.2, 4.0 * math.sin(0.2)
    v0 = 4.0 * math.cos(0.2) + 5.0  # rises towards the lid at 6 units above the bottom

    def lid(x):
        return feval(LID_GAP, x, t0, z0, v0, amp, L, None)

    def rate(x):
        return feval(BOTTOM_GAP_RATE, x, t0, z0, v0, amp, L, None)

    xs = t0 + np.linspace(1e-3, 6.0, 4000)
    lx = [lid(x) for x in xs]
    i = next(j for j in range(len(xs)) if lx[j] < 0.0)
    a, b = xs[i - 1], xs[i]
    got = brent(LID_GAP, a, b, lid(a), lid(b), t0, z0, v0, amp, L, None, 1e-13)
    assert got == so.brentq(lid, a, b, xtol=1e-13, rtol=RTOL)
    assert abs(lid(got)) < 1e-11
    rx = [rate(x) for x in xs]
    i = next(j for j in range(len(xs)) if rx[j] < 0.0)
    a, b = xs[i - 1], xs[i]
    got = brent(BOTTOM_GAP_RATE, a, b, rate(a), rate(b), t0, z0, v0, amp, L, None, 1e-13)
    assert got == so.brentq(rate, a, b, xtol=1e-13, rtol=RTOL)


def test_brent_returns_an_end_where_the_function_is_zero():
    t0, z0, v0, amp, L = 0.0, 0.0, 10.0, 2.0, 1e9
    root = next(
        x
        for x in np.linspace(1.0, 25.0, 200001)
        if feval(BOTTOM_GAP, x, t0, z0, v0, amp, L, None) < 0
    )
    fb = feval(BOTTOM_GAP, root, t0, z0, v0, amp, L, None)
    assert brent(BOTTOM_GAP, 0.5, root, 0.0, fb, t0, z0, v0, amp, L, None, 1e-12) == 0.5
    assert brent(BOTTOM_GAP, 0.5, root, 1.0, 0.0, t0, z0, v0, amp, L, None, 1e-12) == root


def test_particle_is_the_free_flight():
    """z = z0 + v0 d - d^2/2, v = v0 - d in units of g/omega^2 and g/omega."""
    assert roots.particle(3.0, 1.0, 0.5, 4.0) == (0.5 + 8.0 - 2.0, 2.0)


@pytest.mark.parametrize("fourier", [False, True])
def test_gap_rates_are_the_derivatives_of_the_gaps(fourier):
    """feval's rate kinds are d/dx of its gap kinds (central differences), for both walls."""
    from wetgranular.model.record import fourier_record, sine_record

    k = fourier_record(5.0, [(2, 0.3, 0.4)], L=7.0) if fourier else sine_record(5.0, L=7.0)
    kt = k if fourier else None
    amp, L = k[R.K_AMP], k[R.K_L]
    rng = np.random.default_rng(12)
    h = 1e-6
    for t0, x in zip(rng.uniform(0, 6, 40), rng.uniform(0.1, 4, 40), strict=True):
        z0, v0 = 5.0 * math.sin(t0) + 0.5, 5.0 * math.cos(t0) + 3.0
        x = t0 + x
        for gap, rate in ((BOTTOM_GAP, BOTTOM_GAP_RATE), (LID_GAP, LID_GAP_RATE)):
            g1 = feval(gap, x + h, t0, z0, v0, amp, L, kt)
            g0 = feval(gap, x - h, t0, z0, v0, amp, L, kt)
            want = (g1 - g0) / (2 * h)
            got = feval(rate, x, t0, z0, v0, amp, L, kt)
            assert got == pytest.approx(want, rel=1e-6, abs=1e-6)
        # the lid gap is L minus the bottom gap: opposite rates
        assert feval(LID_GAP, x, t0, z0, v0, amp, L, kt) == pytest.approx(
            L - feval(BOTTOM_GAP, x, t0, z0, v0, amp, L, kt), rel=1e-12, abs=1e-12
        )
