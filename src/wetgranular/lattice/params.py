"""Parameters of the lattice of coupled bouncing columns, with the derived coupling.

Every coupling strength has a physical unit and a default derived from the bead size, the
bridge volume and the surface tension of the single-particle model (:doc:`/guide/lattice`,
"The coupling and its derivation").  ``None`` means "derive it".

Examples
--------
>>> import wetgranular as wg
>>> from wetgranular.lattice import LatticeParams
>>> lp = LatticeParams(size=128)
>>> p = wg.preset("A")
>>> round(lp.spacing(p) * 1e3, 3)  # column side a = 2 R / N (mm)
1.25
>>> round(lp.shear_rupture(p) * 1e3, 3)  # kink: face bridges break beyond this (mm)
0.434
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

from ..base.errors import bad_value
from ..core.laws import WILLETT_LINEAR, WILLETT_QUADRATIC, willett_denominator
from ..model.params import Params, float_field, int_field, validate_fields

__all__ = [
    "LatticeParams",
    "LATTICE_PARAM_INFO",
    "MECHANISMS",
    "bridge_work",
    "radial_distribution",
]

#: The lattice mechanisms: ``transport`` (issue 28: mass moves between columns, face bonds
#: with memory and sliding friction) and ``columns`` (the issue-24 lattice: every column the
#: mass of the uniform layer, face bonds without memory).
MECHANISMS = ("transport", "columns")


def radial_distribution(nu: float) -> float:
    """Carnahan-Starling pair correlation at contact, g0 = (1 - nu/2) / (1 - nu)^3.

    Parameters
    ----------
    nu : float
        Volume fraction of the agitated grains (dimensionless, 0 <= nu < 1).

    Returns
    -------
    float
        g0 (dimensionless; 1 for a dilute gas).
    """
    return (1.0 - 0.5 * nu) / (1.0 - nu) ** 3


def bridge_work(p: Params) -> float:
    """Work to break one liquid bridge, W_b = int_0^s_c 2 pi r sigma cos(theta) phi(s) ds (J).

    With phi = 1 / (1 + 2.1 S + 10 S^2) and S = (s/2) sqrt(r/V_b) (Willett et al. 2000) the
    integral is elementary: ``(F1 / k) (2 / q) [atan((20 S_c + 2.1)/q) - atan(2.1/q)]`` with
    ``F1 = 2 pi r sigma cos(theta)``, ``k = sqrt(r/V_b) / 2``, ``q = sqrt(40 - 2.1^2)``.

    Parameters
    ----------
    p : Params
        Model parameters.

    Returns
    -------
    float
        W_b (J).
    """
    r = p.bead_diameter / 2.0
    f1 = 2.0 * math.pi * r * p.surface_tension * math.cos(p.contact_angle)
    k = 0.5 * math.sqrt(r / p.V_b)
    a, b = WILLETT_QUADRATIC, WILLETT_LINEAR  # the law's coefficients, written once in core
    q = math.sqrt(4.0 * a - b**2)
    sc = k * p.s_c
    return f1 / k * (2.0 / q) * (math.atan((2.0 * a * sc + b) / q) - math.atan(b / q))


@dataclass(frozen=True, kw_only=True)
class LatticeParams:
    """Lattice, coupling and integrator settings (SI units; ``None`` = derived default).

    Parameters
    ----------
    size : int
        Columns N across the container diameter (N x N lattice, columns outside the radius
        absent); the column side is a = 2 R / N.
    steps_per_cycle : int
        Macro steps per drive cycle (multiple of ``frames_per_cycle``).
    frames_per_cycle : int
        Frames per cycle of the phase-resolved camera stack (for ``wetgranular mobility``).
    shear_stiffness : float or None
        Stiffness k_s of the bonds across one face for small height differences (N/m);
        default ``N_f 2 pi r sigma cos(theta) / d`` with ``N_f = eta_2D a h / d^2`` face
        bridges.
    shear_rupture_distance : float or None
        Height difference d_c beyond which the face bridges are broken (m); default
        ``sqrt((d + s_c)^2 - d^2)``.
    shear_damping : float or None
        Damping rate zeta of the relative velocity of bonded neighbours (1/s); default the
        viscous drag of the face bridges sheared tangentially (Goldman, Cox & Brenner 1967),
        ``N_f 6 pi eta r (8/15 ln(r / s_0) + 0.9588) / m_col``.
    liquid_viscosity : float
        Viscosity eta of the liquid (Pa s).
    lubrication_gap : float
        Gap s_0 between bead surfaces in the lubrication drag (m; roughness scale).
    mobility_share : float
        Fraction of the energy of the relative velocity jump across a face (a neighbour's
        impact) that goes into breaking the column's wall bridges (dimensionless; 0 switches
        the mobility off).  Not derivable from the bridge law; the default 0.001 keeps a
        planted period-2 kink bounded (:doc:`/guide/lattice`).
    mobility_time : float
        Recovery time of the wall bridges after agitation (s).
    mobility_max : float
        Largest fraction of the wall cohesion that agitation can remove (dimensionless).
    strobe_phase : float
        Drive phase of the stroboscopic frames (rad); rounded to a macro step.
    mechanism : str
        ``transport`` (default): each column carries its own mass, impacts heat it
        (granular temperature), mass diffuses between columns with the Enskog
        self-diffusion coefficient, and face bonds have memory (a broken bond re-forms only
        on contact) and sliding friction; ``columns``: the lattice of issue 24 (fixed
        masses, bonds re-form as soon as the height difference is below d_c, no friction).
    restitution : float
        Restitution coefficient e of bead-bead collisions inside a column (dimensionless;
        the DEM default 0.5); sets Haff's cooling of the granular temperature.
    agitated_packing_fraction : float
        Volume fraction nu of the grains of a column just after an impact (dimensionless),
        in the kinetic-theory cooling rate and self-diffusion (g0 of Carnahan-Starling).
    heat_share : float
        Share chi of an impact's kinetic energy per unit mass, jump^2 / 2, that becomes
        granular temperature (dimensionless; 1: all of it, the upper bound).
    diffusion_scale : float
        Factor on the Enskog self-diffusion coefficient (dimensionless; 1 = kinetic
        theory, 0 = no mass transport).
    bond_friction : float
        Sliding friction coefficient mu of the grains of a stretched face bond
        (dimensionless; wet glass on glass 0.1-0.3).
    """

    size: int = int_field("columns across the container diameter", 128, 4)
    steps_per_cycle: int = int_field("macro steps per drive cycle", 60, 8)
    frames_per_cycle: int = int_field("frames per cycle of the phase-resolved camera", 10, 1)
    shear_stiffness: float | None = float_field(
        "N/m",
        "face bond stiffness k_s (None: N_f 2 pi r sigma cos(theta) / d)",
        low=0.0,
        low_open=False,
        default=None,
        optional=True,
    )
    shear_rupture_distance: float | None = float_field(
        "m",
        "face bond rupture height difference d_c (None: sqrt((d + s_c)^2 - d^2))",
        low=0.0,
        default=None,
        optional=True,
    )
    shear_damping: float | None = float_field(
        "1/s",
        "damping rate of bonded neighbours (None: viscous drag of the face bridges)",
        low=0.0,
        low_open=False,
        default=None,
        optional=True,
    )
    liquid_viscosity: float = float_field("Pa s", "liquid viscosity eta", low=0.0, default=1.0e-3)
    lubrication_gap: float = float_field(
        "m", "bead surface gap s_0 of the lubrication drag", low=0.0, default=7.8e-6
    )
    mobility_share: float = float_field(
        "",
        "share of a neighbour's impact energy breaking the column's wall bridges",
        low=0.0,
        low_open=False,
        high=1.0,
        default=0.001,
    )
    mobility_time: float = float_field(
        "s", "recovery time of the wall bridges", low=0.0, default=2e-3
    )
    mobility_max: float = float_field(
        "",
        "largest fraction of wall cohesion removed",
        low=0.0,
        low_open=False,
        high=1.0,
        default=0.9,
    )
    strobe_phase: float = float_field(
        "rad",
        "drive phase of the stroboscopic frames",
        low=0.0,
        low_open=False,
        high=2 * math.pi,
        high_open=True,
        default=0.0,
    )

    mechanism: str = field(
        default="transport",
        metadata={
            "unit": "",
            "description": "lattice mechanism: transport (mass moves, bonds with memory) or "
            "columns (the issue-24 lattice)",
            "choices": MECHANISMS,
            "kind": "choice",
        },
    )
    restitution: float = float_field(
        "", "bead-bead restitution coefficient e", low=0.0, low_open=False, high=1.0,
        high_open=True, default=0.5,
    )  # fmt: skip
    agitated_packing_fraction: float = float_field(
        "", "volume fraction nu of the agitated grains", low=0.0, high=0.6, default=0.1
    )
    heat_share: float = float_field(
        "", "share chi of the impact energy becoming granular temperature", low=0.0,
        low_open=False, high=1.0, default=1.0,
    )  # fmt: skip
    diffusion_scale: float = float_field(
        "", "factor on the Enskog self-diffusion coefficient", low=0.0, low_open=False,
        default=1.0,
    )  # fmt: skip
    bond_friction: float = float_field(
        "", "sliding friction coefficient mu of stretched face bonds", low=0.0,
        low_open=False, default=0.2,
    )  # fmt: skip

    def __post_init__(self) -> None:
        validate_fields(self)
        if self.steps_per_cycle % self.frames_per_cycle:
            raise bad_value(
                "steps_per_cycle",
                self.steps_per_cycle,
                f"a multiple of frames_per_cycle = {self.frames_per_cycle}",
            )

    def replace(self, **kw: Any) -> LatticeParams:
        """Copy with some fields replaced."""
        return replace(self, **kw)

    # -------------------------------------------------------------- derived (need Params)
    def spacing(self, p: Params) -> float:
        """Column side a = 2 R / N (m)."""
        return 2.0 * p.container_radius / self.size

    def column_mass(self, p: Params) -> float:
        """Mass of one column, m a^2 / (pi R^2) (kg)."""
        a = self.spacing(p)
        return p.mass * a * a / (math.pi * p.container_radius**2)

    def face_bridges(self, p: Params) -> float:
        """Liquid bridges across one face, N_f = eta_2D a h / d^2."""
        return p.packing_fraction_2d * self.spacing(p) * p.h / p.bead_diameter**2

    def wall_bridges(self, p: Params) -> float:
        """Wall bridges of one column, 4 eta_2D a^2 / (pi d^2) (the N_c of one column)."""
        a = self.spacing(p)
        return 4.0 * p.packing_fraction_2d * a * a / (math.pi * p.bead_diameter**2)

    def stiffness(self, p: Params) -> float:
        """Face bond stiffness k_s (N/m)."""
        if self.shear_stiffness is not None:
            return self.shear_stiffness
        r = p.bead_diameter / 2.0
        f1 = 2.0 * math.pi * r * p.surface_tension * math.cos(p.contact_angle)
        return self.face_bridges(p) * f1 / p.bead_diameter

    def shear_rupture(self, p: Params) -> float:
        """Face bond rupture height difference d_c (m)."""
        if self.shear_rupture_distance is not None:
            return self.shear_rupture_distance
        d = p.bead_diameter
        return math.sqrt((d + p.s_c) ** 2 - d * d)

    def damping(self, p: Params) -> float:
        """Damping rate zeta of bonded neighbours (1/s)."""
        if self.shear_damping is not None:
            return self.shear_damping
        r = p.bead_diameter / 2.0
        gap = min(self.lubrication_gap, r)
        drag = (
            6.0 * math.pi * self.liquid_viscosity * r * (8.0 / 15.0 * math.log(r / gap) + 0.9588)
        )
        return self.face_bridges(p) * drag / self.column_mass(p)

    def haff_constant(self, p: Params) -> float:
        """Haff's cooling constant beta of ``dT/dt = -beta T^(3/2)`` (1/m).

        ``beta = (1 - e^2) omega_E / (3 sqrt T)`` with the Enskog collision frequency
        ``omega_E = (24 / sqrt(pi)) nu g0(nu) sqrt(T) / d`` (Haff 1983; Brilliantov &
        Poschel 2004, ch. 6), T the velocity variance per component.
        """
        nu = self.agitated_packing_fraction
        g0 = radial_distribution(nu)
        return (1.0 - self.restitution**2) * 8.0 / math.sqrt(math.pi) * nu * g0 / p.bead_diameter

    def diffusion_factor(self, p: Params) -> float:
        """Self-diffusion coefficient per square-root temperature, D / sqrt(T) (m).

        Enskog's self-diffusion of hard spheres, ``D = sqrt(pi) d sqrt(T) / (16 nu g0)``
        (Chapman & Cowling 1970; Hsiau & Hunt 1993 for granular flows), times
        ``diffusion_scale``.
        """
        nu = self.agitated_packing_fraction
        g0 = radial_distribution(nu)
        return self.diffusion_scale * math.sqrt(math.pi) * p.bead_diameter / (16.0 * nu * g0)

    def recontact_distance(self, p: Params) -> float:
        """Height difference at which a broken face bond re-forms, sqrt((d + s_0)^2 - d^2) (m).

        The two beads across the face are back in contact (gap down to the roughness scale
        ``lubrication_gap`` s_0).
        """
        d = p.bead_diameter
        return math.sqrt((d + self.lubrication_gap) ** 2 - d * d)

    def derived(self, p: Params) -> dict[str, float]:
        """Derived coupling quantities in SI units (see :data:`DERIVED_UNITS`)."""
        return {
            "spacing": self.spacing(p),
            "column_mass": self.column_mass(p),
            "face_bridges": self.face_bridges(p),
            "wall_bridges": self.wall_bridges(p),
            "shear_stiffness": self.stiffness(p),
            "shear_rupture_distance": self.shear_rupture(p),
            "shear_damping": self.damping(p),
            "bridge_work": bridge_work(p),
            "max_shear_acceleration": self.max_shear_acceleration(p),
            "haff_constant": self.haff_constant(p),
            "diffusion_factor": self.diffusion_factor(p),
            "recontact_distance": self.recontact_distance(p),
        }

    def max_shear_acceleration(self, p: Params) -> float:
        """Largest acceleration one bonded neighbour can give a column (m/s^2)."""
        import numpy as np

        d = p.bead_diameter
        dz = np.linspace(0.0, self.shear_rupture(p), 401)
        rr = np.sqrt(d * d + dz * dz)
        s = rr - d
        S = 0.5 * s * math.sqrt(p.bead_diameter / 2.0 / p.V_b)
        phi = 1.0 / willett_denominator(S)
        force = self.stiffness(p) * d * phi * dz / rr
        return float(force.max() / self.column_mass(p))

    DERIVED_UNITS = {
        "spacing": "m",
        "column_mass": "kg",
        "face_bridges": "1",
        "wall_bridges": "1",
        "shear_stiffness": "N/m",
        "shear_rupture_distance": "m",
        "shear_damping": "1/s",
        "bridge_work": "J",
        "max_shear_acceleration": "m/s^2",
        "haff_constant": "1/m",
        "diffusion_factor": "m",
        "recontact_distance": "m",
    }

    def to_dict(self) -> dict[str, Any]:
        """Fields as a flat dictionary (SI units, ``None`` for derived defaults)."""
        return {fl.name: getattr(self, fl.name) for fl in fields(self)}


#: Field name -> metadata (unit, description, range) for the CLI options.
LATTICE_PARAM_INFO: dict[str, dict[str, Any]] = {
    fl.name: dict(fl.metadata) for fl in fields(LatticeParams)
}
