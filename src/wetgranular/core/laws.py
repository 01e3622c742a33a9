"""Registry of the kernel's pieces by name: bridge-force laws and drives (no numba here).

The parameters (:mod:`wetgranular.model.params`) list the allowed names from here, the record
builder writes the codes into the record (:mod:`~wetgranular.core.record`), and the kernels of
:mod:`.bridge` and :mod:`~wetgranular.core.drive` branch on the codes.  Each bridge law carries
its SI formula (plain arithmetic on floats or pint quantities, for the dimension test).
"""

from __future__ import annotations

from typing import Any, NamedTuple

__all__ = [
    "BRIDGE_WILLETT",
    "BRIDGE_INSTANT",
    "BRIDGE_LAWS",
    "BridgeLaw",
    "DRIVE_SINE",
    "DRIVE_FOURIER",
    "DRIVE_NAMES",
    "CONTACT_FACTORS",
    "WILLETT_LINEAR",
    "WILLETT_QUADRATIC",
    "willett_denominator",
    "willett_force_factor_si",
    "instant_force_factor_si",
]

DRIVE_SINE = 0
DRIVE_FOURIER = 1
DRIVE_NAMES = ("sine", "fourier")

#: Bridge force at contact per bead relative to the sphere-sphere value 2 pi r sigma cos(theta):
#: a bead touching a flat wall has 4 pi r sigma cos(theta) (Willett et al. 2000, sphere-plate).
CONTACT_FACTORS = {"sphere_sphere": 1.0, "sphere_plate": 2.0}

BRIDGE_WILLETT = 0
BRIDGE_INSTANT = 1

#: The coefficients of the Willett et al. (2000) law phi(S) = 1 / (1 + b S + a S^2) for
#: equal spheres: the only place they are written (the kernels of :mod:`.bridge`, the lattice,
#: the SI formula and the closed-form bridge energies all read them from here).
WILLETT_LINEAR = 2.1
WILLETT_QUADRATIC = 10.0


def willett_denominator(S: Any) -> Any:
    """The Willett law's 1 / phi: ``1 + 2.1 S + 10 S^2`` at the scaled gap S = (s/2) sqrt(r/V_b).

    Plain arithmetic, the one piece of the law: the SI formula below calls it on floats,
    arrays or pint quantities, and :mod:`.bridge` compiles it for the kernels (core and
    lattice), so that every copy of phi rounds the same way.
    """
    return 1.0 + WILLETT_LINEAR * S + WILLETT_QUADRATIC * S * S


def willett_force_factor_si(s: Any, V_b: Any, r: Any) -> Any:
    """Willett et al. (2000) force factor phi(s) in SI units (dimensionless result).

    Parameters
    ----------
    s : float
        Gap between the surfaces (m).
    V_b : float
        Bridge volume (m^3).
    r : float
        Bead radius (m).
    """
    S = (s / 2.0) * (r / V_b) ** 0.5
    return 1.0 / willett_denominator(S)


def instant_force_factor_si(s: Any, V_b: Any, r: Any) -> Any:
    """Instant rupture: no bridge force once the surfaces separate (phi = 0 for s > 0)."""
    return 0.0 * (s / 2.0) * (r / V_b) ** 0.5


class BridgeLaw(NamedTuple):
    """One bridge-force law of the registry."""

    code: int
    integrates: bool
    si_formula: Any
    description: str


BRIDGE_LAWS: dict[str, BridgeLaw] = {
    "willett": BridgeLaw(
        BRIDGE_WILLETT,
        True,
        willett_force_factor_si,
        "Willett et al. (2000) bridge force, integrated until the rupture distance",
    ),
    "instant": BridgeLaw(
        BRIDGE_INSTANT,
        False,
        instant_force_factor_si,
        "bridges break at once on separation (analytic limit)",
    ),
}
