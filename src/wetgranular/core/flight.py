"""Free flight between the walls and provably safe first-impact detection (numba).

Dimensionless units: phase tau (rad), lengths in g/omega^2, so the bottom is at
z_c(tau) (:func:`wetgranular.core.drive.position`; Gamma sin(tau) for the sine drive), the
lid at z_c(tau) + L and gravity is 1.

Why no impact can be skipped
----------------------------
The bottom gap g_b = z - z_c(tau) has g_b'' = -1 - z_c''(tau), the lid gap
g_l = z_c(tau) + L - z has g_l'' = -g_b''.  Both change convexity only where z_c'' = -1
(sin(tau) = 1/Gamma for the sine; the isolated roots of :func:`.drive.prepare` for any other
drive, given by :func:`.drive.next_break`).  Between two such points each gap is either convex
or concave, and on such a piece [a, b] with g(a) >= 0:

* concave: {g >= 0} is an interval containing a, so a root exists iff g(b) <= 0 and it is
  unique on the decreasing branch (bracketed after the maximum, found as the root of g');
* convex: g' is increasing; if g'(a) >= 0 there is no root, else g decreases to its minimum
  (the root of g', or b) and a root exists iff that minimum is <= 0; it is unique in [a, min].
  Before searching the minimum, the intersection of the two end tangents (a lower bound of a
  convex function) is checked: when it is positive there is no root on the piece.

Every bracket handed to Brent's method therefore contains exactly one root, which is the first
crossing on that piece, and pieces are visited in time order: grazing impacts are found, never
skipped.  The roots are converged to 1e-14 rad absolute (plus 4 eps relative), far below
1e-12 of a period.
"""

from __future__ import annotations

import math

from ._jit import jit
from .drive import bottom_convex, next_break, position, sine_break, velocity
from .laws import DRIVE_SINE
from .record import K_AMP, K_DRIVE, K_L, K_SINFL
from .roots import BOTTOM_GAP, BOTTOM_GAP_RATE, LID_GAP, LID_GAP_RATE, brent, feval, particle

__all__ = ["first_impact", "first_impact_c", "gaps", "piece_root"]

XTOL = 1e-14
NO_ROOT = math.inf


@jit
def gaps(x, t0, z0, v0, amp, L, kt):
    """Bottom gap, its rate, lid gap and its rate at phase ``x`` of a flight.

    The expressions of :func:`.roots.feval` with one evaluation of the wall's position and
    velocity (a sine and a cosine) for all four: each piece end is shared by the bottom and
    the lid search and by two consecutive pieces.
    """
    if kt is None:
        zw = amp * math.sin(x)
        vw = amp * math.cos(x)
    else:
        zw = position(x, kt)
        vw = velocity(x, kt)
    zp, vp = particle(x, t0, z0, v0)
    return zp - zw, vp - vw, (zw + L) - zp, vw - vp


@jit
def piece_root(gkind, dkind, convex, a, b, ga, da, gb, db, t0, z0, v0, amp, L, kt):
    """First root of a gap on a piece [a, b] of fixed convexity, or +inf if none.

    ``ga, da, gb, db`` are the gap and its rate at both ends (:func:`gaps`); ``amp, L, kt`` as
    in :func:`.roots.feval` (``kt`` None for the sine drive).
    """
    if convex:
        if da >= 0.0:
            return NO_ROOT
        if db <= 0.0:
            m = b
            gm = gb
        else:
            # a convex function lies above both end tangents: if their intersection is above
            # zero the piece holds no root (cheap and rigorous, skips the search for the min)
            xs = (gb - ga + da * a - db * b) / (da - db)
            if ga + da * (xs - a) > 0.0:
                return NO_ROOT
            m = brent(dkind, a, b, da, db, t0, z0, v0, amp, L, kt, XTOL)
            gm = feval(gkind, m, t0, z0, v0, amp, L, kt)
        if gm > 0.0:
            return NO_ROOT
        if ga <= 0.0:
            return a
        return brent(gkind, a, m, ga, gm, t0, z0, v0, amp, L, kt, XTOL)
    if gb > 0.0:
        return NO_ROOT
    if da > 0.0:
        if db >= 0.0:  # cannot happen for a concave gap with g(a) >= 0 > g(b)
            m = a
            gm = ga
        else:
            m = brent(dkind, a, b, da, db, t0, z0, v0, amp, L, kt, XTOL)
            gm = feval(gkind, m, t0, z0, v0, amp, L, kt)
        if gm <= 0.0:
            return m
        return brent(gkind, m, b, gm, gb, t0, z0, v0, amp, L, kt, XTOL)
    if ga <= 0.0:
        return a
    return brent(gkind, a, b, ga, gb, t0, z0, v0, amp, L, kt, XTOL)


@jit
def first_impact(t0, z0, v0, k, tmax):
    """First wall contact of a free flight launched at phase ``t0`` from (z0, v0).

    Parameters
    ----------
    t0 : float
        Launch phase (rad).
    z0, v0 : float
        Launch position and velocity in the lab frame (g/omega^2, g/omega).
    k : float array
        Record of kernel constants (:mod:`~wetgranular.core.record`): drive and lid height L.
    tmax : float
        Give up after this flight duration (rad).

    Returns
    -------
    wall : int
        0 bottom, 1 lid, -1 none before ``t0 + tmax``.
    tau : float
        Impact phase (rad, same origin as ``t0``).
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return first_impact_c(t0, z0, v0, k[K_AMP], k[K_L], k[K_SINFL], None, tmax)
    return first_impact_c(t0, z0, v0, k[K_AMP], k[K_L], 0.0, k, tmax)


@jit
def first_impact_c(t0, z0, v0, amp, L, cs, kt, tmax):
    """:func:`first_impact` given the amplitude, the lid height, ``cs`` and ``kt``.

    ``cs`` is the sine's inflection phase (slot ``K_SINFL``; unused for other drives).

    ``kt`` is None for the sine drive (numba compiles a version without any array argument
    down the root finder, whose passing costs about a fifth of a flight) or the record.
    """
    a = t0
    tend = t0 + tmax
    gba, dba, gla, dla = gaps(a, t0, z0, v0, amp, L, kt)
    while a < tend:
        if kt is None:
            b = sine_break(a, cs)
            convex_b = amp * math.sin(0.5 * (a + b)) > 1.0
        else:
            b = next_break(a, kt)
            convex_b = bottom_convex(a, b, kt)
        gbb, dbb, glb, dlb = gaps(b, t0, z0, v0, amp, L, kt)
        tb = piece_root(
            BOTTOM_GAP, BOTTOM_GAP_RATE, convex_b, a, b, gba, dba, gbb, dbb, t0, z0, v0, amp, L, kt
        )
        tl = piece_root(
            LID_GAP, LID_GAP_RATE, not convex_b, a, b, gla, dla, glb, dlb, t0, z0, v0, amp, L, kt
        )
        if tb < NO_ROOT or tl < NO_ROOT:
            if tb <= tl:
                return 0, tb
            return 1, tl
        a = b
        gba, dba, gla, dla = gbb, dbb, glb, dlb
    return -1, tend
