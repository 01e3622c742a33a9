"""The one safeguarded Newton step (and its secant twin) of every bracketed root search (numba).

A root search on a bracket [lo, hi] whose ends have function values of opposite sign calls,
at each iterate x with value fx (and derivative dfx):

* :func:`newton_step`: the bracket shrinks to the side of x whose end has the other sign,
  then the Newton iterate x - fx / dfx is taken, or the midpoint of the bracket when the
  derivative vanishes or the iterate leaves the bracket (so the bracket always shrinks and
  the search cannot diverge);
* :func:`falsi_step`: the same safeguard around the secant (regula falsi) through the two
  bracket ends, for a function whose derivative is not at hand (the extremum searches, on the
  sign change of a rate).

The callers keep their own loop, tolerance and iteration cap (they differ by what x is: a
phase in rad, a sub-step of a rupture step); the arithmetic of the step is here once:
:func:`wetgranular.core.drive.prepare` (windows of a Fourier drive), the event location of
:mod:`.rupture` and the release, impact and rupture searches of ``wetgranular.lattice``.
Brent's method for the flight gaps is in :mod:`.roots`.  This module sits below
:mod:`~wetgranular.core.drive` (which :mod:`.roots` imports), so that every kernel can use it.
"""

from __future__ import annotations

from ._jit import jit_inline

__all__ = ["newton_step", "falsi_step"]


@jit_inline
def newton_step(x, fx, dfx, lo, hi, flo):
    """One safeguarded Newton step on the bracket [lo, hi]; returns (x_next, lo, hi).

    ``flo`` is any value of the sign of the function at ``lo`` (the sign is the same at every
    lower end the search visits, so callers may pass the value at the first one); ``fx != 0``
    is the caller's business (an exact root is returned before the step).
    """
    if (fx > 0.0) == (flo > 0.0):
        lo = x
    else:
        hi = x
    if dfx != 0.0:
        xn = x - fx / dfx
    else:
        xn = 0.5 * (lo + hi)
    if not (lo < xn < hi):
        xn = 0.5 * (lo + hi)
    return xn, lo, hi


@jit_inline
def falsi_step(x, fx, lo, hi, flo, fhi):
    """One safeguarded secant step: returns (x_next, lo, hi, flo, fhi).

    The end of [lo, hi] with the sign of ``fx`` moves to ``x`` (with its value), then the
    secant through the two ends gives the next iterate, or the midpoint when it is not
    strictly inside the bracket.
    """
    if (fx > 0.0) == (flo > 0.0):
        lo = x
        flo = fx
    else:
        hi = x
        fhi = fx
    xn = lo + (hi - lo) * flo / (flo - fhi)
    if not (lo < xn < hi):
        xn = 0.5 * (lo + hi)
    return xn, lo, hi, flo, fhi
