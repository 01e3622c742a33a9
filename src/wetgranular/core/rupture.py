"""Rupture of the liquid bridges while the layer separates from a wall (numba).

The gap s to the wall obeys s'' = sig (Gamma sin(tau) - 1) - n phi(kappa s) (dimensionless,
sig = +1 bottom, -1 lid) from s = s' = 0 until s reaches the rupture distance s_c (free
flight starts) or s returns to 0 (failed rupture: back on the wall).

Integration: adaptive Dormand-Prince 5(4) with error per step below ``rtol`` relative to
the scales (s_c, sqrt(2 s_c (Gamma + 1 + n))), maximal step 0.05 rad.  Events are located on
the 5th-order step polynomial itself by Brent's method on the step length, so their accuracy
is that of the integrator.  A local extremum of s inside a step (sign change of s') is
resolved as well, so an excursion that touches s_c or 0 between two steps is not missed.
The convergence in ``rtol`` is shown in ``tests/core/test_rupture.py``.
"""

from __future__ import annotations

import math

from ._jit import jit
from .roots import RUPTURE_GAP, RUPTURE_RATE, brent, dp_step, dp_step_fsal, feval, rupture_acc

__all__ = ["rupture"]

HMAX = 0.25
TMAX = 2.0 * math.pi


@jit
def _locate(tau, s, u, hb, sig, gam, n, kappa, target):
    """Step length in (0, hb] at which the step polynomial reaches ``target``."""
    fa = s - target
    if fa == 0.0:
        return 0.0
    # safeguarded Newton on the step polynomial (ds/dd = u of the same step), bracket [lo, hi]
    lo = 0.0
    hi = hb
    sb, ub, _, _ = dp_step(tau, s, u, hb, sig, gam, n, kappa)
    fb = sb - target
    if fb == 0.0:
        return hb
    d = hb * fa / (fa - fb)
    for _ in range(8):
        sd, ud, _, _ = dp_step(tau, s, u, d, sig, gam, n, kappa)
        fd = sd - target
        if fd == 0.0:
            return d
        if (fd > 0.0) == (fa > 0.0):
            lo = d
        else:
            hi = d
        if ud != 0.0:
            dn = d - fd / ud
        else:
            dn = 0.5 * (lo + hi)
        if not (lo < dn < hi):
            dn = 0.5 * (lo + hi)
        if abs(dn - d) <= 1e-15 + 4.4e-16 * abs(d):
            return dn
        d = dn
    fl = feval(RUPTURE_GAP, lo, tau, s, u, sig, gam, n, kappa, target)
    fh = feval(RUPTURE_GAP, hi, tau, s, u, sig, gam, n, kappa, target)
    return brent(RUPTURE_GAP, lo, hi, fl, fh, tau, s, u, sig, gam, n, kappa, target, 1e-15)


@jit
def rupture(sig, tau0, gam, n, kappa, sc, rtol):
    """Integrate a rupture from a wall starting at phase ``tau0``.

    Returns
    -------
    status : int
        1 the bridges broke (s reached sc), 0 the rupture failed (s back to 0),
        -1 not decided within one period (unresolved).
    tau : float
        Phase of the outcome (rad).
    s, u : float
        Gap and gap rate at that phase (sc or 0 and the rate).
    """
    s = 0.0
    u = 0.0
    tau = tau0
    acc_scale = gam + 1.0 + n
    sscale = sc
    uscale = math.sqrt(2.0 * sc * acc_scale)
    h = min(HMAX, 0.2 * math.sqrt(2.0 * sc / acc_scale))
    tend = tau0 + TMAX
    acc = rupture_acc(tau, s, sig, gam, n, kappa)
    while tau < tend:
        sn, un, es, eu, acc_n = dp_step_fsal(tau, s, u, acc, h, sig, gam, n, kappa)
        err = max(abs(es) / (rtol * (sscale + abs(sn))), abs(eu) / (rtol * (uscale + abs(un))))
        if err > 1.0:
            h = h * max(0.2, 0.9 * err ** (-0.2))
            continue
        # accepted step [tau, tau + h]
        if sn >= sc:
            d = _locate(tau, s, u, h, sig, gam, n, kappa, sc)
            s1, u1, _, _ = dp_step(tau, s, u, d, sig, gam, n, kappa)
            return 1, tau + d, sc, u1
        if sn <= 0.0:
            if s <= 0.0:
                return 0, tau, 0.0, 0.0
            d = _locate(tau, s, u, h, sig, gam, n, kappa, 0.0)
            s1, u1, _, _ = dp_step(tau, s, u, d, sig, gam, n, kappa)
            return 0, tau + d, 0.0, u1
        if (u > 0.0 and un < 0.0) or (u < 0.0 and un > 0.0):
            dm = brent(RUPTURE_RATE, 0.0, h, u, un, tau, s, u, sig, gam, n, kappa, 0.0, 1e-15)
            sm, um, _, _ = dp_step(tau, s, u, dm, sig, gam, n, kappa)
            if u > 0.0 and sm >= sc:
                d = _locate(tau, s, u, dm, sig, gam, n, kappa, sc)
                s1, u1, _, _ = dp_step(tau, s, u, d, sig, gam, n, kappa)
                return 1, tau + d, sc, u1
            if u < 0.0 and sm <= 0.0:
                d = _locate(tau, s, u, dm, sig, gam, n, kappa, 0.0)
                s1, u1, _, _ = dp_step(tau, s, u, d, sig, gam, n, kappa)
                return 0, tau + d, 0.0, u1
        tau += h
        s = sn
        u = un
        acc = acc_n
        fac = 5.0 if err == 0.0 else min(5.0, 0.9 * err ** (-0.2))
        h = min(HMAX, h * fac)
    return -1, tau, s, u
