"""Published liquid-bridge formulae, each variant selectable by name.

Plain floats in SI units.  The numba kernels in :mod:`wetgranular.core` carry the same
expressions; ``tests/test_formulae.py`` checks that both agree and, running the formulae on
pint Quantities, that they are dimensionally consistent.
"""

from __future__ import annotations

from ..base.errors import InputError
from ..core.laws import willett_force_factor_si

__all__ = ["rupture_distance", "willett_force_factor"]


def rupture_distance(law: str, V_b: float, r: float, theta: float) -> float:
    """Rupture distance of a liquid bridge between equal spheres.

    Parameters
    ----------
    law : {'willett', 'lian'}
        ``willett``: Willett et al. (2000), s_c = (1 + theta/2)(V_b^(1/3) + 0.1 V_b^(2/3)/r).
        ``lian``: Lian et al. (1993), s_c = (1 + theta/2) V_b^(1/3).
    V_b : float
        Bridge volume (m^3).
    r : float
        Sphere radius (m).
    theta : float
        Contact angle (rad).

    Returns
    -------
    float
        Rupture distance (m).
    """
    if law == "willett":
        return (1.0 + theta / 2.0) * (V_b ** (1.0 / 3.0) + 0.1 * V_b ** (2.0 / 3.0) / r)
    if law == "lian":
        return (1.0 + theta / 2.0) * V_b ** (1.0 / 3.0)
    raise InputError(f"rupture_distance={law!r} is not allowed: one of willett, lian")


def willett_force_factor(s: float, V_b: float, r: float) -> float:
    """Willett et al. (2000) bridge force relative to its contact value, phi(s).

    phi(s) = 1 / (1 + 2.1 S + 10.0 S^2) with S = (s/2) sqrt(r / V_b).

    Parameters
    ----------
    s : float
        Gap between the surfaces (m).
    V_b : float
        Bridge volume (m^3).
    r : float
        Sphere radius (m).

    Returns
    -------
    float
        phi in (0, 1].
    """
    return willett_force_factor_si(s, V_b, r)
