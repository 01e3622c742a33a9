"""The impact law: restitution at the walls and the chattering it brings (numba).

The third named piece of the kernel, beside the bridge law (:mod:`.bridge`) and the drive
(:mod:`~wetgranular.core.drive`).  Dimensionless units as everywhere in ``core``: phase
tau = omega t (rad), lengths in g / omega^2, velocities in g / omega, accelerations in g.

Law (Newton's restitution, in the container frame)
--------------------------------------------------
At an impact on wall w (0 bottom, 1 lid) the gap rate u = sig (v - v_w) (sig = +1 at the
bottom, -1 at the lid; u < 0 approaching) reverses to -e u, e = ``K_REST_B`` or ``K_REST_L``
of the record (0 <= e < 1).  e = 0 is the original, completely inelastic model and takes
none of the code below (the kernel branches on the slots, so that e = 0 is bit-identical to
the model without this module).

After a rebound of speed w > 0 the particle leaves the wall: in free flight when no bridge
force acts after separation (``instant`` law, or n = 0), else as a rupture of the bridges
that starts with the gap rate w (:func:`.rupture.rupture_c`, argument ``u0``), which either
breaks them (flight) or brings the particle back to the wall: a new impact.

Chattering, summed in closed form
---------------------------------
Near the wall the relative motion is that of a ball on a floor with the effective gravity
``g_eff(tau) = sig (1 + z''(tau)) + n phi(0)`` (:func:`pressing`; n phi(0) = n only when the
bridges act after separation).  g_eff > 0 exactly outside the wall's release window
(bottom z'' > -(n + 1), lid z'' < n - 1).  For g_eff constant, a rebound of speed w flies
2 w / g_eff, comes back with speed w and rebounds with e w: the flight times 2 e^j w / g_eff
form a geometric series that ends at the accumulation time

    tau_inf = tau_0 + 2 w / (g_eff (1 - e))       (w = e U, U the approach speed)

(Luck and Mehta 1993, "complete chattering"; Holmes 1982 for the map), after which the
particle rests on the wall (then the wall's rule: release window or stick, as after an
inelastic impact).  :func:`chatter_end` applies the sum only where it is accurate:

* g_eff(tau_0) > 0 (the wall presses the particle; inside the release window it leaves);
* the duration D = 2 w / (g_eff (1 - e)) is short: ``J D <= CHATTER_REL g_eff`` with J a
  bound of ``|z'''|`` (:func:`~wetgranular.core.drive.jerk_bound`; Gamma for the sine), so
  g_eff changes by at most ``CHATTER_REL`` (1 %) over the chatter and stays positive, and
  ``D <= CHATTER_DT``;
* with bridges, the highest bounce s_max = w^2 / (2 g_eff) changes the bridge force n phi(s)
  by at most ``CHATTER_REL g_eff``.

The error of tau_inf is then below CHATTER_REL D (a relative change of g_eff of at most
1 % over the series changes every flight time by at most that much).  A rebound that fails
these tests is resolved explicitly (one more bounce); each explicit bounce shrinks w by e, so
the sum takes over after about log(D_0 / D_max) / log(1 / e) bounces.  The sum's phase is the
end of a stick that erases the memory of the approach (a release happens at a window start),
so its small error does not change an orbit's class or period.
"""

from __future__ import annotations

import math

from ._jit import jit
from .bridge import integrates, willett_den
from .drive import acceleration_c, jerk_bound
from .laws import BRIDGE_WILLETT
from .record import K_AMP, K_BRIDGE, K_KAPPA, K_N, K_REST_B, K_REST_L

__all__ = [
    "CHATTER_REL",
    "CHATTER_DT",
    "restitution_c",
    "restitutive",
    "rebound",
    "pressing",
    "chatter_end",
    "floquet_log",
]

#: Largest relative change of the effective gravity over a chatter summed in closed form.
CHATTER_REL = 0.01
#: Longest chatter summed in closed form (rad).
CHATTER_DT = 0.01


@jit
def restitution_c(wall, c):
    """Coefficient of restitution of ``wall`` (0 bottom, 1 lid) from the record's scalars."""
    if wall == 0:
        return c[K_REST_B]
    return c[K_REST_L]


@jit
def restitutive(c):
    """Whether either wall has a restitution e > 0 (else the impact law is the inelastic one)."""
    return c[K_REST_B] > 0.0 or c[K_REST_L] > 0.0


@jit
def rebound(wall, e, vp, vw):
    """The impact law: lab velocity after an impact and the rebound speed relative to the wall.

    Parameters
    ----------
    wall : int
        0 bottom, 1 lid.
    e : float
        Coefficient of restitution of that wall.
    vp, vw : float
        Particle and wall velocity just before the impact (g / omega).

    Returns
    -------
    v, w : float
        Particle velocity after the impact (lab frame) and its speed away from the wall
        (w = e abs(u), 0 when the particle was not approaching).
    """
    sig = 1.0 if wall == 0 else -1.0
    u = sig * (vp - vw)
    w = -e * u if u < 0.0 else 0.0
    return vw + sig * w, w


@jit
def pressing(wall, tau, c, kt):
    """Effective gravity g_eff pressing the particle onto ``wall`` at ``tau`` (units of g).

    ``sig (1 + z'') + n`` with bridges acting after separation, ``sig (1 + z'')`` without;
    > 0 outside the wall's release window.
    """
    sig = 1.0 if wall == 0 else -1.0
    g = sig * (1.0 + acceleration_c(tau, c, kt))
    if integrates(c):
        g += c[K_N]
    return g


@jit
def chatter_end(wall, tau, w, e, c, kt):
    """Phase at which the chatter after a rebound of speed ``w`` at ``tau`` ends, or -inf.

    -inf when the closed-form sum is not accurate there (see the module docstring: the
    rebound must then be followed explicitly).
    """
    if w <= 0.0:
        return tau
    if e >= 1.0:
        return -math.inf
    g0 = pressing(wall, tau, c, kt)
    if g0 <= 0.0:
        return -math.inf
    D = 2.0 * w / (g0 * (1.0 - e))
    J = abs(c[K_AMP]) if kt is None else jerk_bound(kt)
    if D > CHATTER_DT or J * D > CHATTER_REL * g0:
        return -math.inf
    if integrates(c) and c[K_BRIDGE] == BRIDGE_WILLETT:
        s_max = 0.5 * w * w / g0
        drop = c[K_N] * (1.0 - 1.0 / willett_den(s_max, c[K_KAPPA]))
        if drop > CHATTER_REL * g0:
            return -math.inf
    return tau + D


@jit
def floquet_log(a11, a12, a21, a22):
    """Log of the largest abs(eigenvalue) of the 2 x 2 matrix [[a11, a12], [a21, a22]]."""
    tr = a11 + a22
    det = a11 * a22 - a12 * a21
    disc = tr * tr - 4.0 * det
    if disc >= 0.0:
        r = math.sqrt(disc)
        lam = max(abs(0.5 * (tr + r)), abs(0.5 * (tr - r)))
    else:
        lam = math.sqrt(abs(det))
    if lam == 0.0 or not math.isfinite(lam):
        return -math.inf
    return math.log(lam)
