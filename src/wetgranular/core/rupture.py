"""Rupture of the liquid bridges while the layer separates from a wall (numba).

The gap s to the wall obeys s'' = sig (-1 - z_c''(tau)) - n phi(s) (dimensionless, sig = +1
bottom, -1 lid; z_c'' = -Gamma sin(tau) for the sine drive, see :mod:`~wetgranular.core.drive`;
phi the bridge
law of :mod:`.bridge`) from s = s' = 0 until s reaches the rupture distance s_c (free flight
starts) or s returns to 0 (failed rupture: back on the wall).  A rupture not decided within
one drive period is unresolved.

Integration: adaptive explicit Runge-Kutta of Dormand & Prince, order 8 with the 5th/3rd-order
error estimator of DOP853 (Hairer, Norsett & Wanner; the tableau of scipy's ``DOP853``), FSAL,
error per step below ``rtol`` relative to the scales (s_c, sqrt(2 s_c (Gamma + 1 + n))),
maximal step 0.5 rad.  Events are located on the 8th-order step polynomial itself (safeguarded
Newton on the step length, ds/dh being the step's own velocity), so their accuracy is that of
the integrator.  A local extremum of s inside a step (sign change of s') is resolved as well,
so an excursion that touches s_c or 0 between two step ends is not missed.  The convergence in
``rtol`` is shown in ``tests/core/test_rupture.py``.
"""

from __future__ import annotations

import math

import numpy as np

from ._dop853 import E3, E5, N_STAGES, A, B, C
from ._jit import jit
from .bridge import rupture_acc_c, unpack
from .drive import head
from .laws import DRIVE_SINE
from .newton import falsi_step, newton_step
from .record import K_DRIVE, K_GAMMA, K_N, K_PERIOD, K_RTOL, K_SC

__all__ = ["rupture", "rupture_from", "rupture_c", "d8_step"]

HMAX = 0.5
#: Shortest first step tried before a rupture from rest is declared failed at once (rad).
HMIN = 1e-13


@jit
def d8_step(tau, s, u, k1u, h, sig, c, kt, Ks, Ku):
    """One DOP853 step of (s, u) given the acceleration ``k1u`` at the start.

    ``c`` are the scalars of :func:`.bridge.unpack`, ``kt`` None (sine drive) or the record
    (see :func:`.bridge.rupture_acc_c`); ``Ks``, ``Ku`` are work arrays of length 13.
    Returns (s8, u8, e5s, e5u, e3s, e3u, acc_end); the error terms still have to be
    multiplied by h.
    """
    Ks[0] = u
    Ku[0] = k1u
    for i in range(1, N_STAGES):
        ds = 0.0
        du = 0.0
        for j in range(i):
            a = A[i, j]
            ds += a * Ks[j]
            du += a * Ku[j]
        si = s + h * ds
        ui = u + h * du
        Ks[i] = ui
        Ku[i] = rupture_acc_c(tau + C[i] * h, si, sig, c, kt)
    ds = 0.0
    du = 0.0
    for j in range(N_STAGES):
        ds += B[j] * Ks[j]
        du += B[j] * Ku[j]
    sn = s + h * ds
    un = u + h * du
    Ks[N_STAGES] = un
    Ku[N_STAGES] = rupture_acc_c(tau + h, sn, sig, c, kt)
    e5s = 0.0
    e5u = 0.0
    e3s = 0.0
    e3u = 0.0
    for j in range(N_STAGES + 1):
        e5s += E5[j] * Ks[j]
        e5u += E5[j] * Ku[j]
        e3s += E3[j] * Ks[j]
        e3u += E3[j] * Ku[j]
    return sn, un, e5s, e5u, e3s, e3u, Ku[N_STAGES]


@jit
def _sub(tau, s, u, k1u, d, sig, c, kt, Ks, Ku):
    sn, un, _, _, _, _, _ = d8_step(tau, s, u, k1u, d, sig, c, kt, Ks, Ku)
    return sn, un


@jit
def _hermite(x, h, s0, u0, a0, s1, u1, a1):
    """Quintic Hermite interpolant of s on [0, h] at x = d/h, and its derivative ds/dd."""
    x2 = x * x
    x3 = x2 * x
    x4 = x3 * x
    x5 = x4 * x
    h00 = 1.0 - 10.0 * x3 + 15.0 * x4 - 6.0 * x5
    h10 = x - 6.0 * x3 + 8.0 * x4 - 3.0 * x5
    h20 = 0.5 * x2 - 1.5 * x3 + 1.5 * x4 - 0.5 * x5
    h01 = 10.0 * x3 - 15.0 * x4 + 6.0 * x5
    h11 = -4.0 * x3 + 7.0 * x4 - 3.0 * x5
    h21 = 0.5 * x3 - x4 + 0.5 * x5
    d00 = -30.0 * x2 + 60.0 * x3 - 30.0 * x4
    d10 = 1.0 - 18.0 * x2 + 32.0 * x3 - 15.0 * x4
    d20 = x - 4.5 * x2 + 6.0 * x3 - 2.5 * x4
    d01 = 30.0 * x2 - 60.0 * x3 + 30.0 * x4
    d11 = -12.0 * x2 + 28.0 * x3 - 15.0 * x4
    d21 = 1.5 * x2 - 4.0 * x3 + 2.5 * x4
    val = s0 * h00 + h * u0 * h10 + h * h * a0 * h20 + s1 * h01 + h * u1 * h11 + h * h * a1 * h21
    der = (
        s0 * d00 + h * u0 * d10 + h * h * a0 * d20 + s1 * d01 + h * u1 * d11 + h * h * a1 * d21
    ) / h
    return val, der


@jit
def _guess(h, s0, u0, a0, s1, u1, a1, target):
    """Root in (0, h) of the Hermite interpolant minus target (bracketed Newton)."""
    lo = 0.0
    hi = h
    flo = s0 - target
    d = h * flo / (flo - (s1 - target)) if flo != s1 - target else 0.5 * h
    for _ in range(30):
        v, dv = _hermite(d / h, h, s0, u0, a0, s1, u1, a1)
        dn, lo, hi = newton_step(d, v - target, dv, lo, hi, flo)
        if abs(dn - d) <= 1e-14 * h:
            return dn
        d = dn
    return d


@jit
def _locate(tau, s, u, k1u, hb, sb, ub, ab, sig, c, kt, target, Ks, Ku):
    """Sub-step in (0, hb] at which the step polynomial reaches ``target``.

    (sb, ub, ab) is the state at hb.  A guess from the quintic Hermite interpolant is polished
    by Newton on the DOP853 sub-step itself (its velocity is ds/dd).
    """
    fa = s - target
    if fa == 0.0:
        return 0.0
    fb = sb - target
    if fb == 0.0:
        return hb
    lo = 0.0
    hi = hb
    d = _guess(hb, s, u, k1u, sb, ub, ab, target)
    for _ in range(40):
        sd, ud = _sub(tau, s, u, k1u, d, sig, c, kt, Ks, Ku)
        fd = sd - target
        if fd == 0.0:
            return d
        dn, lo, hi = newton_step(d, fd, ud, lo, hi, fa)
        if abs(dn - d) <= 1e-15 + 4.4e-16 * abs(d) or hi - lo <= 1e-15:
            return dn
        d = dn
    return d


@jit
def _extremum(tau, s, u, k1u, hb, ub, sig, c, kt, Ks, Ku):
    """Sub-step in (0, hb) at which s' = 0 (u and ub of opposite sign), by bisection-secant."""
    lo = 0.0
    hi = hb
    ulo = u
    uhi = ub
    d = hb * ulo / (ulo - uhi)
    for _ in range(60):
        _, ud = _sub(tau, s, u, k1u, d, sig, c, kt, Ks, Ku)
        if ud == 0.0:
            return d
        dn, lo, hi, ulo, uhi = falsi_step(d, ud, lo, hi, ulo, uhi)
        if abs(dn - d) <= 1e-15 + 4.4e-16 * abs(d) or hi - lo <= 1e-15:
            return dn
        d = dn
    return d


@jit
def rupture(sig, tau0, k):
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
    if k[K_DRIVE] == DRIVE_SINE:
        return rupture_c(sig, tau0, head(k), None, 0.0)
    return rupture_c(sig, tau0, head(k), k, 0.0)


@jit
def rupture_from(sig, tau0, u0, k):
    """:func:`rupture` starting with the gap rate ``u0`` >= 0 (after a rebound, :mod:`.impact`)."""
    if k[K_DRIVE] == DRIVE_SINE:
        return rupture_c(sig, tau0, head(k), None, u0)
    return rupture_c(sig, tau0, head(k), k, u0)


@jit
def rupture_c(sig, tau0, k, kt, u0):
    """:func:`rupture` from the scalars ``k`` (:func:`.drive.head`) and ``kt``.

    ``kt`` is None for the sine drive (numba then compiles an integrator that passes no
    array) or the record for any other drive.  ``u0`` >= 0 is the gap rate at the start: 0
    from rest, the rebound speed after an impact with restitution (:mod:`.impact`); a
    return to s = 0 then is an impact (status 0 with the gap rate ``u`` < 0 at re-contact).
    """
    Ks = np.empty(N_STAGES + 1)
    Ku = np.empty(N_STAGES + 1)
    s = 0.0
    u = u0
    tau = tau0
    sc = k[K_SC]
    rtol = k[K_RTOL]
    c = unpack(k)
    acc_scale = k[K_GAMMA] + 1.0 + k[K_N]
    sscale = sc
    uscale = math.sqrt(2.0 * sc * acc_scale)
    h = min(HMAX, 0.5 * math.sqrt(2.0 * sc / acc_scale))
    tend = tau0 + k[K_PERIOD]
    acc = rupture_acc_c(tau, s, sig, c, kt)
    while tau < tend:
        sn, un, e5s, e5u, e3s, e3u, acc_n = d8_step(tau, s, u, acc, h, sig, c, kt, Ks, Ku)
        ws = rtol * (sscale + max(abs(s), abs(sn)))
        wu = rtol * (uscale + max(abs(u), abs(un)))
        e5 = (e5s / ws) ** 2 + (e5u / wu) ** 2
        e3 = (e3s / ws) ** 2 + (e3u / wu) ** 2
        err = 0.0 if e5 == 0.0 and e3 == 0.0 else abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * 2.0)
        if err > 1.0:
            h = h * max(0.2, 0.9 * err ** (-1.0 / 8.0))
            continue
        # accepted step [tau, tau + h]
        if sn >= sc:
            d = _locate(tau, s, u, acc, h, sn, un, acc_n, sig, c, kt, sc, Ks, Ku)
            s1, u1 = _sub(tau, s, u, acc, d, sig, c, kt, Ks, Ku)
            return 1, tau + d, sc, u1
        if sn <= 0.0:
            if s <= 0.0:
                # First step from rest on the wall and already back below it: the
                # excursion (if any) is shorter than the step.  Inside a release window the
                # gap starts with s'' >= 0 and always leaves the wall, so shrink the step
                # until its end lies inside the excursion (the turning point and the
                # re-contact are then located on the following steps); only a step below
                # HMIN with the gap still closed is a failure without excursion.
                if h > HMIN:
                    h = max(HMIN, 0.125 * h)
                    continue
                return 0, tau, 0.0, 0.0
            d = _locate(tau, s, u, acc, h, sn, un, acc_n, sig, c, kt, 0.0, Ks, Ku)
            s1, u1 = _sub(tau, s, u, acc, d, sig, c, kt, Ks, Ku)
            return 0, tau + d, 0.0, u1
        if (u > 0.0 and un < 0.0) or (u < 0.0 and un > 0.0):
            dm = _extremum(tau, s, u, acc, h, un, sig, c, kt, Ks, Ku)
            sm, um = _sub(tau, s, u, acc, dm, sig, c, kt, Ks, Ku)
            am = rupture_acc_c(tau + dm, sm, sig, c, kt)
            if u > 0.0 and sm >= sc:
                d = _locate(tau, s, u, acc, dm, sm, um, am, sig, c, kt, sc, Ks, Ku)
                s1, u1 = _sub(tau, s, u, acc, d, sig, c, kt, Ks, Ku)
                return 1, tau + d, sc, u1
            if u < 0.0 and sm <= 0.0:
                d = _locate(tau, s, u, acc, dm, sm, um, am, sig, c, kt, 0.0, Ks, Ku)
                s1, u1 = _sub(tau, s, u, acc, d, sig, c, kt, Ks, Ku)
                return 0, tau + d, 0.0, u1
        tau += h
        s = sn
        u = un
        acc = acc_n
        fac = 10.0 if err == 0.0 else min(10.0, 0.9 * err ** (-1.0 / 8.0))
        h = min(HMAX, h * fac)
    return -1, tau, s, u
