"""Brent's root finder over the model's few scalar functions (numba).

Numba cannot pass Python closures cheaply, so every function whose root the model needs is
selected by an integer ``kind`` (:func:`feval`): the flight gaps to the bottom and the lid and
their rates, given the launch (tau0, z0, v0), the amplitude and lid height, and for drives other
than the sine the record of kernel constants (the wall motion comes from
:mod:`~wetgranular.core.drive`).  All quantities are dimensionless: phase
``tau`` in rad, lengths in units of g / omega^2.

The other root searches of the kernels (drive windows, rupture events, the lattice) are
bracketed Newton iterations that share one step, :func:`.newton.newton_step`; it lives in
its own module below :mod:`~wetgranular.core.drive`, which this one imports.
"""

from __future__ import annotations

import math

from ._jit import jit
from .drive import position, velocity

__all__ = ["feval", "brent", "particle"]

BOTTOM_GAP = 0
LID_GAP = 1
BOTTOM_GAP_RATE = 2
LID_GAP_RATE = 3


@jit
def particle(x, t0, z0, v0):
    """Position and velocity at phase ``x`` of a free flight launched at (t0, z0, v0)."""
    d = x - t0
    return z0 + v0 * d - 0.5 * d * d, v0 - d


@jit
def feval(kind, x, t0, z0, v0, amp, L, kt):
    """Evaluate function ``kind`` at phase ``x`` for a flight launched at (t0, z0, v0).

    ``amp`` and ``L`` are the drive amplitude and the lid height of the record; ``kt`` is
    None for the sine drive (closed form, and numba prunes the other branch at compile time,
    so that no array is passed down the root finder) or the record itself for any other drive.
    """
    zp, vp = particle(x, t0, z0, v0)
    if kind == BOTTOM_GAP or kind == LID_GAP:
        if kt is None:
            zb = amp * math.sin(x)
        else:
            zb = position(x, kt)
        if kind == BOTTOM_GAP:
            return zp - zb
        return (zb + L) - zp
    if kt is None:
        vb = amp * math.cos(x)
    else:
        vb = velocity(x, kt)
    if kind == BOTTOM_GAP_RATE:
        return vp - vb
    return vb - vp


@jit
def brent(kind, xa, xb, fa, fb, t0, z0, v0, amp, L, kt, xtol):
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
        fcur = feval(kind, xcur, t0, z0, v0, amp, L, kt)
    return xcur
