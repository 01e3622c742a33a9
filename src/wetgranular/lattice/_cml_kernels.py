"""Numba kernels of the coupled-map lattice (:doc:`/guide/lattice`, "Coupled-map route").

Every site is the single-particle impact map of :func:`wetgranular.core.bounce.impact_map_c`
(the same record, bridge law and drive as ``wetgranular point``): its state is its *impact
state* ``(w_i, T_i)``, the wall (0 bottom, 1 lid) and the absolute phase (rad of the
fundamental) of its most recent impact.  In the completely inelastic model that state fixes
the whole future of the site (after an impact the particle moves with the wall, sticks or
ruptures, flies: nothing else is remembered), so a site's height at any later time is a
function of it (:func:`height_at_c`).

One iteration of the lattice is one drive cycle, from the strobe instant ``t_c`` to
``t_{c+1} = t_c + 2 pi``:

1. local map: each site applies the impact map while its next impact lies at or before
   ``t_{c+1}`` (its pending next impact is cached in ``nw, nT``);
2. diffusive coupling of the impact times: ``T_i <- T_i + (eps / 4) [(dT_-x + dT_+x) +
   (dT_-y + dT_+y)]`` with ``dT_j = T_j - T_i`` over the existing neighbours (a missing
   neighbour contributes 0: no flux through the side wall).  The walls ``w_i`` are kept.

For ``0 <= eps <= 1`` the new ``T_i`` is a convex combination of past impact times, so it is
never later than ``t_{c+1}`` (no impact in the future).  The faces are added in one fixed
order, ``(-x + +x) + (-y + +y)``, so a mirrored or translated start gives the bit-identical
mirrored or translated lattice, and the coupling term summed over all sites is zero (each
face enters twice with opposite signs): the mean impact time is conserved by the coupling.
"""

from __future__ import annotations

import math

import numpy as np

from ..core._jit import jit
from ..core.bounce import AFTER_IMPACT, EV_UNRESOLVED, FLYING, impact_map_c, step_c
from ..core.drive import head, position_c, velocity_c
from ..core.laws import DRIVE_SINE
from ..core.record import K_DRIVE, K_L, K_PERIOD

__all__ = ["next_impact_c", "height_at_c", "settle", "run_cycles", "couple"]

TWO_PI = 2.0 * math.pi
#: Code bit: the impact map reported an unresolved step (the site is frozen from then on).
CODE_UNRESOLVED = 1
#: Code bit: more than MAX_IMPACTS impacts in one cycle (the rest waits for the next cycle).
CODE_CAP = 2
MAX_IMPACTS = 64
MAX_EVENTS = 32


@jit
def next_impact_c(w, T, c, kt):
    """The impact after an impact on wall ``w`` at absolute phase ``T`` (rad).

    The phase is folded into one drive period ``K_PERIOD`` for core's impact map and the
    periods are added back.  Returns (status, wall, T_next) with core's status codes (0 ok,
    1 a stick or failed rupture in between, 2 unresolved).
    """
    P = c[K_PERIOD]
    off = math.floor(T / P) * P
    s, w2, t2 = impact_map_c(w, T - off, c, kt)
    return s, w2, t2 + off


@jit
def height_at_c(w, T, t, c, kt):
    """Height above the bottom at absolute phase ``t`` of a site whose last impact was (w, T).

    The events after the impact are those of core's :func:`~wetgranular.core.bounce.step_c`
    (stick, rupture, flight); at ``t`` the site is on its wall (stuck, or rupturing: the
    rupture gap, below s_c, is neglected) or on its flight parabola (gravity 1).  Returns
    the height in units of g / omega^2 (NaN when an event is unresolved before ``t``).
    """
    P = c[K_PERIOD]
    off = math.floor(T / P) * P
    tau = T - off
    tt = t - off
    mode = np.int64(AFTER_IMPACT)
    wall = w
    z = position_c(tau, c, kt)
    if w == 1:
        z += c[K_L]
    v = velocity_c(tau, c, kt)
    for _ in range(MAX_EVENTS):
        ev, m2, w2, t2, z2, v2 = step_c(mode, wall, tau, z, v, c, kt)
        if ev == EV_UNRESOLVED:
            return math.nan
        if t2 > tt:
            break
        mode, wall, tau, z, v = m2, w2, t2, z2, v2
    if mode == FLYING:
        dt = tt - tau
        return z + v * dt - 0.5 * dt * dt - position_c(tt, c, kt)
    if wall == 1:
        return c[K_L]
    return 0.0


@jit
def _advance_to(i, w, T, nw, nT, t_end, c, kt, codes):
    """Apply the impact map to site i while its next impact is at or before ``t_end``."""
    for _ in range(MAX_IMPACTS):
        if not nT[i] <= t_end:
            return
        w[i] = nw[i]
        T[i] = nT[i]
        s, a, b = next_impact_c(w[i], T[i], c, kt)
        if s == 2:
            codes[i] |= CODE_UNRESOLVED
            nT[i] = math.inf
            return
        nw[i] = a
        nT[i] = b
    codes[i] |= CODE_CAP


@jit
def _height_from(w0, T0, t, c, kt):
    """Height at ``t`` from the impact state (w0, T0), following the impacts up to ``t``."""
    w = w0
    T = T0
    for _ in range(MAX_IMPACTS):
        s, a, b = next_impact_c(w, T, c, kt)
        if s == 2 or not b <= t:
            break
        w = a
        T = b
    return height_at_c(w, T, t, c, kt)


@jit
def couple(T, nb, eps, out):
    """``out_i = T_i + (eps / 4) [(dT_-x + dT_+x) + (dT_-y + dT_+y)]`` (missing faces 0)."""
    q = 0.25 * eps
    for i in range(T.size):
        t = T[i]
        d0 = T[nb[i, 0]] - t if nb[i, 0] >= 0 else 0.0
        d1 = T[nb[i, 1]] - t if nb[i, 1] >= 0 else 0.0
        d2 = T[nb[i, 2]] - t if nb[i, 2] >= 0 else 0.0
        d3 = T[nb[i, 3]] - t if nb[i, 3] >= 0 else 0.0
        out[i] = t + q * ((d0 + d1) + (d2 + d3))


@jit
def settle(w, T, nw, nT, K, t0, codes):
    """Advance every site to its last impact at or before ``t0`` and cache its next impact."""
    if K[K_DRIVE] == DRIVE_SINE:
        _settle_c(w, T, nw, nT, head(K), None, t0, codes)
    else:
        _settle_c(w, T, nw, nT, head(K), K, t0, codes)


@jit
def _settle_c(w, T, nw, nT, c, kt, t0, codes):
    for i in range(w.size):
        s, a, b = next_impact_c(w[i], T[i], c, kt)
        if s == 2:
            codes[i] |= CODE_UNRESOLVED
            nT[i] = math.inf
            continue
        nw[i] = a
        nT[i] = b
        for _ in range(16):
            _advance_to(i, w, T, nw, nT, t0, c, kt, codes)
            if not nT[i] <= t0:
                break


@jit
def run_cycles(w, T, nw, nT, nb, K, eps, t0, ncyc, strobe, fpc, phases, phase_from, codes):
    """Iterate the lattice for ``ncyc`` cycles from the strobe instant ``t0`` (rad).

    ``strobe[c, i]`` receives site i's height at ``t0 + 2 pi (c + 1)`` after the local map
    of cycle c (before its coupling); for cycles ``c >= phase_from`` the heights at ``fpc``
    equally spaced phases of the cycle go to ``phases[(c - phase_from) fpc + j]``.
    """
    if K[K_DRIVE] == DRIVE_SINE:
        _run_c(w, T, nw, nT, nb, head(K), None, eps, t0, ncyc, strobe, fpc, phases,
               phase_from, codes)  # fmt: skip
    else:
        _run_c(w, T, nw, nT, nb, head(K), K, eps, t0, ncyc, strobe, fpc, phases,
               phase_from, codes)  # fmt: skip


@jit
def _run_c(w, T, nw, nT, nb, c, kt, eps, t0, ncyc, strobe, fpc, phases, phase_from, codes):
    m = w.size
    Tc = np.empty(m)
    for cyc in range(ncyc):
        t_start = t0 + TWO_PI * cyc
        t_end = t_start + TWO_PI
        if cyc >= phase_from:
            row0 = (cyc - phase_from) * fpc
            for i in range(m):
                for j in range(fpc):
                    tj = t_start + TWO_PI * j / fpc
                    phases[row0 + j, i] = _height_from(w[i], T[i], tj, c, kt)
        for i in range(m):
            _advance_to(i, w, T, nw, nT, t_end, c, kt, codes)
            strobe[cyc, i] = height_at_c(w[i], T[i], t_end, c, kt)
        if eps != 0.0:
            couple(T, nb, eps, Tc)
            for i in range(m):
                if Tc[i] != T[i]:
                    T[i] = Tc[i]
                    s, a, b = next_impact_c(w[i], T[i], c, kt)
                    if s == 2:
                        codes[i] |= CODE_UNRESOLVED
                        nT[i] = math.inf
                    else:
                        nw[i] = a
                        nT[i] = b
