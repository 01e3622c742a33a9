"""Bridge-force laws chosen by name through one registry (numba kernels + SI formulae).

A law is a name (the ``rupture`` option of the parameters), an integer code (slot
``K_BRIDGE`` of the record), a flag saying whether the rupture is integrated, its kernel code
(the dimensionless force factor in :func:`force_factor` / :func:`pull`) and its SI formula
(plain arithmetic, so that the pint dimension test of ``tests/test_formulae.py`` can run it
on quantities).  The registry :data:`~wetgranular.core.laws.BRIDGE_LAWS` (names, codes, flags,
SI formulae) lives in the numba-free :mod:`.laws`, so that the parameters can list the laws
without loading numba.  Adding a law means: its entry and SI formula in :mod:`.laws`, its
branch in :func:`pull`, :func:`force_factor` and :func:`rupture_acc_c` here, and its readable
twin in ``reference.py``; nothing else changes (the lattice's wall rupture calls
:func:`force_factor`).  The Willett coefficients are written once, in
:func:`~wetgranular.core.laws.willett_denominator`.

Laws:

* ``willett`` (default): phi(s) = 1 / (1 + 2.1 S + 10 S^2), S = (s / 2) sqrt(r / V_b)
  (Willett et al. 2000, equal spheres), integrated from contact until the gap reaches the
  rupture distance s_c.
* ``instant``: the bridges break at once on separation (no force afterwards): the analytic
  limit.

The rupture gap obeys (dimensionless, sig = +1 from the bottom, -1 from the lid)
s'' = sig (-1 - z''(tau)) - n phi(s)  (:doc:`/guide/model`).
"""

from __future__ import annotations

import math

from ._jit import jit, jit_inline
from .drive import acceleration
from .record import K_AMP, K_BRIDGE, K_KAPPA, K_N, K_SC

__all__ = [
    "BRIDGE_WILLETT",
    "BRIDGE_INSTANT",
    "BRIDGE_LAWS",
    "BridgeLaw",
    "bridge_energy",
    "force_factor",
    "pull",
    "integrates",
    "rupture_acc",
    "rupture_acc_c",
    "unpack",
    "willett_force_factor_si",
    "willett_den",
    "willett_phi",
]

from .laws import (  # noqa: E402,F401
    BRIDGE_INSTANT,
    BRIDGE_LAWS,
    BRIDGE_WILLETT,
    WILLETT_LINEAR,
    WILLETT_QUADRATIC,
    BridgeLaw,
    willett_denominator,
    willett_force_factor_si,
)

#: :func:`~wetgranular.core.laws.willett_denominator` (the law's one formula) compiled for
#: the kernels.
_denominator = jit_inline(willett_denominator)


@jit_inline
def willett_den(s, kappa):
    """1 / phi(s) of the Willett law at gap ``s`` (g / omega^2), S = kappa s clipped at 0.

    The one kernel piece of the law: :func:`force_factor`, :func:`pull`,
    :func:`rupture_acc_c` and the lattice's face bonds call it (n / den and 1 / den round as
    the expressions they replace did).
    """
    S = kappa * s
    if S < 0.0:
        S = 0.0
    return _denominator(S)


@jit_inline
def willett_phi(s, kappa):
    """Willett force factor phi(s) = 1 / (1 + 2.1 S + 10 S^2), S = kappa s (S >= 0)."""
    return 1.0 / willett_den(s, kappa)


@jit
def integrates(k):
    """Whether a rupture is integrated (a bridge force acts after separation).

    ``k`` is the record or its scalars (:func:`.drive.head`).
    """
    return k[K_BRIDGE] != BRIDGE_INSTANT and k[K_N] != 0.0


@jit
def force_factor(s, k):
    """Dimensionless bridge force factor phi at gap ``s`` (g / omega^2) of law ``K_BRIDGE``."""
    if k[K_BRIDGE] == BRIDGE_WILLETT:
        return willett_phi(s, k[K_KAPPA])
    return 0.0


@jit
def pull(s, k):
    """Bridge force per unit weight n phi(s) at gap ``s`` (units of g)."""
    if k[K_BRIDGE] == BRIDGE_WILLETT:
        return k[K_N] / willett_den(s, k[K_KAPPA])
    return 0.0


@jit
def unpack(k):
    """The scalars of the rupture's right-hand side, read once per rupture.

    ``k`` is the record or its scalars (:func:`.drive.head`).  Returns (amplitude, n,
    kappa, bridge code).  They stay in registers through the
    integration (the work arrays written by the integrator could alias ``k``, which would
    force a reload at every use).
    """
    return (k[K_AMP], k[K_N], k[K_KAPPA], k[K_BRIDGE])


@jit
def rupture_acc_c(tau, s, sig, c, kt):
    """:func:`rupture_acc` with the unpacked scalars ``c`` of :func:`unpack`.

    ``kt`` is None for the sine drive (closed form; numba prunes the other branch at compile
    time, so the integrator passes no array) or the record for any other drive.
    """
    amp, n, kappa, bridge = c
    if kt is None:
        base = sig * (amp * math.sin(tau) - 1.0)
    else:
        base = sig * (-1.0 - acceleration(tau, kt))
    if bridge == BRIDGE_WILLETT:
        return base - n / willett_den(s, kappa)
    return base


@jit
def rupture_acc(tau, s, sig, k):
    """Relative acceleration of the gap during rupture (units of g).

    ``sig = +1``: gap to the bottom, s'' = -1 - z''(tau) - n phi(s);
    ``sig = -1``: gap to the lid, s'' = 1 + z''(tau) - n phi(s).
    """
    return sig * (-1.0 - acceleration(tau, k)) - pull(s, k)


@jit
def bridge_energy(k):
    """Energy per unit mass stored in the bridges when they break, n int_0^sc phi(s) ds.

    ``k`` is the record or its scalars (:func:`.drive.head`).  Willett law
    phi = 1 / (1 + 2.1 S + 10 S^2), S = kappa s, in closed form (arctangent); 0 for laws
    without integration (instant rupture) or n = 0.  Units (g / omega)^2.
    """
    if not integrates(k) or k[K_BRIDGE] != 0.0:
        return 0.0
    kap = k[K_KAPPA]
    sc = k[K_SC]
    if kap <= 0.0:
        return k[K_N] * sc
    a = WILLETT_QUADRATIC
    b = WILLETT_LINEAR
    c = 1.0
    d = math.sqrt(4.0 * a * c - b * b)
    x = kap * sc
    return k[K_N] * 2.0 / d * (math.atan((2.0 * a * x + b) / d) - math.atan(b / d)) / kap
