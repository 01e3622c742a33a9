"""Brent's root finder over the model's few scalar functions (numba).

Numba cannot pass Python closures cheaply, so every function whose root the model needs is
selected by an integer ``kind`` and eight float arguments (:func:`feval`).  All quantities are
dimensionless: phase ``tau`` in rad, lengths in units of g / omega^2.
"""

from __future__ import annotations

import math

from ._jit import jit

__all__ = ["feval", "brent", "dp_step"]

BOTTOM_GAP = 0
LID_GAP = 1
BOTTOM_GAP_RATE = 2
LID_GAP_RATE = 3
RUPTURE_GAP = 4
RUPTURE_RATE = 5

# Dormand-Prince 5(4) tableau.
C2, C3, C4, C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
A21 = 1.0 / 5.0
A31, A32 = 3.0 / 40.0, 9.0 / 40.0
A41, A42, A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
A51, A52, A53, A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
A61, A62, A63, A64, A65 = (
    9017.0 / 3168.0,
    -355.0 / 33.0,
    46732.0 / 5247.0,
    49.0 / 176.0,
    -5103.0 / 18656.0,
)
B1, B3, B4, B5, B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
E1, E3, E4, E5, E6, E7 = (
    71.0 / 57600.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
)


@jit
def rupture_acc(tau, s, sig, gam, n, kappa):
    """Relative acceleration of the gap during rupture (dimensionless).

    ``sig = +1``: gap to the bottom, s'' = -1 + Gamma sin(tau) - n phi(s);
    ``sig = -1``: gap to the lid, s'' = 1 - Gamma sin(tau) - n phi(s);
    phi(s) = 1 / (1 + 2.1 S + 10 S^2), S = kappa s (Willett et al. 2000).
    """
    S = kappa * s
    if S < 0.0:
        S = 0.0
    return sig * (gam * math.sin(tau) - 1.0) - n / (1.0 + 2.1 * S + 10.0 * S * S)


@jit
def dp_step_fsal(tau, s, u, k1u, h, sig, gam, n, kappa):
    """One Dormand-Prince 5(4) step given the acceleration ``k1u`` at the start.

    Returns (s5, u5, err_s, err_u, acc_end); ``acc_end`` is the first stage of the next step
    (first same as last).
    """
    k1s = u
    s2 = s + h * A21 * k1s
    u2 = u + h * A21 * k1u
    k2s = u2
    k2u = rupture_acc(tau + C2 * h, s2, sig, gam, n, kappa)
    s3 = s + h * (A31 * k1s + A32 * k2s)
    u3 = u + h * (A31 * k1u + A32 * k2u)
    k3s = u3
    k3u = rupture_acc(tau + C3 * h, s3, sig, gam, n, kappa)
    s4 = s + h * (A41 * k1s + A42 * k2s + A43 * k3s)
    u4 = u + h * (A41 * k1u + A42 * k2u + A43 * k3u)
    k4s = u4
    k4u = rupture_acc(tau + C4 * h, s4, sig, gam, n, kappa)
    s5 = s + h * (A51 * k1s + A52 * k2s + A53 * k3s + A54 * k4s)
    u5 = u + h * (A51 * k1u + A52 * k2u + A53 * k3u + A54 * k4u)
    k5s = u5
    k5u = rupture_acc(tau + C5 * h, s5, sig, gam, n, kappa)
    s6 = s + h * (A61 * k1s + A62 * k2s + A63 * k3s + A64 * k4s + A65 * k5s)
    u6 = u + h * (A61 * k1u + A62 * k2u + A63 * k3u + A64 * k4u + A65 * k5u)
    k6s = u6
    k6u = rupture_acc(tau + h, s6, sig, gam, n, kappa)
    sn = s + h * (B1 * k1s + B3 * k3s + B4 * k4s + B5 * k5s + B6 * k6s)
    un = u + h * (B1 * k1u + B3 * k3u + B4 * k4u + B5 * k5u + B6 * k6u)
    k7s = un
    k7u = rupture_acc(tau + h, sn, sig, gam, n, kappa)
    es = h * (E1 * k1s + E3 * k3s + E4 * k4s + E5 * k5s + E6 * k6s + E7 * k7s)
    eu = h * (E1 * k1u + E3 * k3u + E4 * k4u + E5 * k5u + E6 * k6u + E7 * k7u)
    return sn, un, es, eu, k7u


@jit
def dp_step(tau, s, u, h, sig, gam, n, kappa):
    """One Dormand-Prince 5(4) step of (s, u) -> returns (s5, u5, err_s, err_u)."""
    k1u = rupture_acc(tau, s, sig, gam, n, kappa)
    sn, un, es, eu, _ = dp_step_fsal(tau, s, u, k1u, h, sig, gam, n, kappa)
    return sn, un, es, eu


@jit
def feval(kind, x, a0, a1, a2, a3, a4, a5, a6, a7):
    """Evaluate function ``kind`` at ``x``.

    Flight kinds (0-3): a0 = tau0, a1 = z0, a2 = v0, a3 = Gamma, a4 = L (lid height).
    Rupture kinds (4-5): x is the step length; a0 = tau, a1 = s, a2 = u, a3 = sig,
    a4 = Gamma, a5 = n, a6 = kappa, a7 = target gap.
    """
    if kind <= 3:
        d = x - a0
        if kind == BOTTOM_GAP:
            return (a1 + a2 * d - 0.5 * d * d) - a3 * math.sin(x)
        if kind == LID_GAP:
            return (a3 * math.sin(x) + a4) - (a1 + a2 * d - 0.5 * d * d)
        if kind == BOTTOM_GAP_RATE:
            return (a2 - d) - a3 * math.cos(x)
        return a3 * math.cos(x) - (a2 - d)
    sn, un, es, eu = dp_step(a0, a1, a2, x, a3, a4, a5, a6)
    if kind == RUPTURE_GAP:
        return sn - a7
    return un


@jit
def brent(kind, xa, xb, fa, fb, a0, a1, a2, a3, a4, a5, a6, a7, xtol):
    """Root of ``feval(kind, .)`` in [xa, xb] given ``fa``, ``fb`` of opposite sign (or zero).

    A port of the classic Brent (1973) method as in scipy's ``brentq``; converges to
    ``xtol + 4 eps |x|``.
    """
    rtol = 4.0 * 2.220446049250313e-16
    xpre = xa
    xcur = xb
    fpre = fa
    fcur = fb
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    xblk = 0.0
    fblk = 0.0
    spre = 0.0
    scur = 0.0
    for _ in range(200):
        if fpre != 0.0 and fcur != 0.0 and ((fpre > 0.0) != (fcur > 0.0)):
            xblk = xpre
            fblk = fpre
            spre = xcur - xpre
            scur = spre
        if abs(fblk) < abs(fcur):
            xpre = xcur
            xcur = xblk
            xblk = xpre
            fpre = fcur
            fcur = fblk
            fblk = fpre
        delta = 0.5 * (xtol + rtol * abs(xcur))
        sbis = 0.5 * (xblk - xcur)
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre = scur
                scur = stry
            else:
                spre = sbis
                scur = sbis
        else:
            spre = sbis
            scur = sbis
        xpre = xcur
        fpre = fcur
        if abs(scur) > delta:
            xcur += scur
        elif sbis > 0.0:
            xcur += delta
        else:
            xcur -= delta
        fcur = feval(kind, xcur, a0, a1, a2, a3, a4, a5, a6, a7)
    return xcur
