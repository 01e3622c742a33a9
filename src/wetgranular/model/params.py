"""Parameters of the wet granular layer, the liquid, the container and the model options.

One frozen, keyword-only dataclass per concept; :class:`Params` bundles them and exposes the
derived quantities of :doc:`/guide/model` as read-only properties.  All stored values are SI
floats; construction accepts plain floats (SI), strings with units (``"113 g"``) or pint
Quantities.

Examples
--------
>>> import wetgranular as wg
>>> p = wg.preset("A")
>>> round(p.n, 2)
5.63
>>> round(p.h * 1e3, 2)
3.51
"""

from __future__ import annotations

import cmath
import dataclasses
import math
from dataclasses import dataclass, field, fields
from fractions import Fraction
from typing import Any

from ..base.errors import InputError, bad_value
from ..base.units import to_si
from ..core.laws import BRIDGE_LAWS, CONTACT_FACTORS

__all__ = [
    "Layer",
    "Liquid",
    "Container",
    "ModelOptions",
    "Params",
    "PARAM_NAMES",
    "PARAM_INFO",
    "RUPTURE_LAWS",
    "RUPTURE_DISTANCES",
    "DRIVE_RANGES",
    "range_help",
]

RUPTURE_LAWS = tuple(BRIDGE_LAWS)  # the bridge-law registry of core/laws.py
RUPTURE_DISTANCES = ("willett", "lian")


def float_field(
    unit: str,
    description: str,
    *,
    low: float | None = None,
    low_open: bool = True,
    high: float | None = None,
    high_open: bool = False,
    default: Any = dataclasses.MISSING,
    optional: bool = False,
    hint: str = "",
):
    """Declare a numeric field with unit, description and allowed range (:doc:`/guide/io`)."""
    meta = {
        "hint": hint,
        "unit": unit,
        "description": description,
        "low": low,
        "low_open": low_open,
        "high": high,
        "high_open": high_open,
        "optional": optional,
        "kind": "number",
    }
    return field(default=default, metadata=meta)


def _choice(choices: tuple[str, ...], description: str, default: str):
    return field(
        default=default,
        metadata={"unit": "", "description": description, "choices": choices, "kind": "choice"},
    )


def int_field(description: str, default: int, low: int, high: int | None = None):
    return field(
        default=default,
        metadata={
            "unit": "",
            "description": description,
            "low": low,
            "high": high,
            "kind": "int",
        },
    )


def _range_text(meta) -> str:
    low, high = meta.get("low"), meta.get("high")
    unit = meta["unit"] or "dimensionless"
    parts = []
    if low is not None:
        parts.append(("> " if meta["low_open"] else ">= ") + f"{low:g}")
    if high is not None:
        parts.append(("< " if meta.get("high_open") else "<= ") + f"{high:g}")
    rng = " and ".join(parts) if parts else "any finite value"
    hint = f"; {meta['hint']}" if meta.get("hint") else ""
    return f"a number {rng} ({unit}){hint}"


def range_help(name: str) -> str:
    """The allowed range of a parameter (or of ``f``/``gamma``) in words, for help texts."""
    if name in DRIVE_RANGES:
        r = DRIVE_RANGES[name]
        return _range_text({**r, "low_open": False, "high_open": False})
    meta = PARAM_INFO[name]
    if meta.get("kind") == "int":
        high = meta.get("high")
        return f"an integer >= {meta['low']}" + (f" and <= {high}" if high is not None else "")
    if meta.get("kind") == "choice":
        return "one of " + ", ".join(meta["choices"])
    if meta.get("kind") != "number":
        return ""  # e.g. the drive terms: their description says what is allowed
    return _range_text(meta)


MAX_DRIVE_TERMS = 6  # = core.record.MAX_TERMS
#: Largest frequency ratio q of an extra drive term.
MAX_DRIVE_RATIO = 100
#: Largest |phase| of an extra drive term (rad): 1000 turns.
MAX_DRIVE_PHASE = 2000.0 * math.pi


def parse_drive(value: Any) -> tuple[tuple[Fraction, float, float], ...]:
    """Parse drive terms into ``((q, r, phi), ...)``: q a Fraction, r float, phi in rad.

    Accepts ``""``/None (pure sine), the string form ``"q:r:phi,q:r:phi"`` (phi with or
    without units; a bare number is rad) or a sequence of ``(q, r, phi)``.

    Raises
    ------
    InputError
        Naming ``drive``, the bad term and what is allowed.
    """
    if value is None:
        return ()
    if isinstance(value, str):
        text = value.strip()
        if not text:
            return ()
        raw = []
        for term in text.split(","):
            parts = term.strip().split(":")
            if len(parts) != 3 or not all(x.strip() for x in parts):
                raise bad_value(
                    "drive", value, "comma-separated terms q:r:phi, e.g. 2:0.3:90deg,1/2:0.2:0"
                )
            raw.append(tuple(x.strip() for x in parts))
    else:
        try:
            raw = [tuple(t) for t in value]
        except TypeError:
            raise bad_value(
                "drive", value, "a string q:r:phi,... or a sequence of (q, r, phi)"
            ) from None
        if any(len(t) != 3 for t in raw):
            raise bad_value("drive", value, "terms of three values (q, r, phi)")
    if len(raw) > MAX_DRIVE_TERMS:
        raise bad_value("drive", value, f"at most {MAX_DRIVE_TERMS} extra terms")
    out = []
    for q_raw, r_raw, ph_raw in raw:
        try:
            if isinstance(q_raw, float):
                q = Fraction(q_raw).limit_denominator(6)
                if abs(float(q) - q_raw) > 1e-12:
                    raise ValueError
            else:
                q = Fraction(str(q_raw).strip())
        except (ValueError, ZeroDivisionError):
            raise bad_value(
                "drive", q_raw, "a frequency ratio q: a positive rational such as 2, 3, 1/2, 3/2"
            ) from None
        if q <= 0 or q.denominator > 6 or q > MAX_DRIVE_RATIO:
            raise bad_value(
                "drive",
                q_raw,
                f"a frequency ratio 0 < q <= {MAX_DRIVE_RATIO} with denominator <= 6 "
                "(2, 1/2, 3/2, ...)",
            )
        try:
            r = float(r_raw)
        except (TypeError, ValueError):
            raise bad_value("drive", r_raw, "an amplitude ratio 0 <= r <= 10") from None
        if not math.isfinite(r) or r < 0.0 or r > 10.0:
            raise bad_value("drive", r_raw, "an amplitude ratio 0 <= r <= 10")
        phi = to_si("drive", ph_raw, "rad")
        if not abs(phi) <= MAX_DRIVE_PHASE:  # 1e300 deg has no phase left (mod 2 pi)
            raise bad_value("drive", ph_raw, "a phase within +-1000 turns (e.g. 90deg, 1.2rad)")
        out.append((q, r, phi))
    fundamental = 1.0 + sum(r * cmath.exp(1j * phi) for q, r, phi in out if q == 1)
    if abs(fundamental) < 1e-6:
        raise bad_value(
            "drive",
            value,
            "terms that keep the fundamental: the q = 1 terms cancel it (amplitude "
            f"{abs(fundamental):.2g} of the base sine), so Gamma has no fundamental",
        )
    return tuple(out)


def format_drive(terms: tuple[tuple[Fraction, float, float], ...]) -> str:
    """Canonical string form of parsed drive terms (phases in rad)."""
    return ",".join(f"{q}:{r!r}:{phi!r}" for q, r, phi in terms)


def validate_fields(obj) -> None:
    for fl in fields(obj):
        meta = fl.metadata
        name = fl.name
        value = getattr(obj, name)
        kind = meta.get("kind")
        if kind == "number":
            if value is None and meta.get("optional"):
                continue
            x = to_si(name, value, meta["unit"])
            if not math.isfinite(x):
                raise bad_value(name, value, _range_text(meta))
            low, high = meta.get("low"), meta.get("high")
            if low is not None and (x < low or (meta["low_open"] and x == low)):
                raise bad_value(name, value, _range_text(meta))
            if high is not None and (x > high or (meta["high_open"] and x == high)):
                raise bad_value(name, value, _range_text(meta))
            object.__setattr__(obj, name, x)
        elif kind == "choice":
            if not isinstance(value, str) or value.lower() not in meta["choices"]:
                raise bad_value(name, value, "one of " + ", ".join(meta["choices"]))
            object.__setattr__(obj, name, value.lower())
        elif kind == "drive":
            object.__setattr__(obj, name, format_drive(parse_drive(value)))
        elif kind == "int":
            try:
                if isinstance(value, bool):
                    raise TypeError
                x = float(value)
                if not math.isfinite(x) or x != int(x):
                    raise TypeError
                x = int(x)
            except (TypeError, ValueError):
                raise bad_value(name, value, "an integer") from None
            high = meta.get("high")
            if x < meta["low"] or (high is not None and x > high):
                rng = f">= {meta['low']}" + (f" and <= {high}" if high is not None else "")
                raise bad_value(name, value, f"an integer {rng}")
            object.__setattr__(obj, name, x)


@dataclass(frozen=True, kw_only=True)
class Layer:
    """The granular layer: beads and the liquid they carry.

    Parameters
    ----------
    mass : float
        Mass of the beads in the container (kg).
    bead_diameter : float
        Bead diameter d (m).
    bead_density : float
        Bead material density rho_g (kg/m^3).
    packing_fraction : float
        Volume packing fraction eta of the layer (random close packing 0.64).
    packing_fraction_2d : float
        Area packing fraction eta_2D of beads touching a wall (0.84).
    liquid_content : float
        Liquid content W = V_liquid / V_beads (dimensionless, 0.016 = 1.6 %).
    bridges_per_bead : float
        Number of liquid bridges per bead N_b that share the liquid (6).
    bridge_volume : float or None
        Liquid bridge volume V_b (m^3); ``None`` means ``2 W V_p / N_b``.
    """

    mass: float = float_field("kg", "mass of the beads", low=0.0, high=1e3)
    bead_diameter: float = float_field("m", "bead diameter d", low=0.0, high=0.1, default=0.78e-3)
    bead_density: float = float_field(
        "kg/m^3", "bead density rho_g", low=0.0, high=1e5, default=2500.0
    )
    packing_fraction: float = float_field(
        "", "volume packing fraction eta", low=0.0, high=1.0, default=0.64
    )
    packing_fraction_2d: float = float_field(
        "", "area packing fraction eta_2D at a wall", low=0.0, high=1.0, default=0.84
    )
    liquid_content: float = float_field(
        "",
        "liquid content W = V_liquid/V_beads",
        low=0.0,
        high=1.0,
        default=0.016,
        hint="the dry limit is surface_tension=0",
    )
    bridges_per_bead: float = float_field(
        "", "liquid bridges per bead N_b", low=0.0, high=100.0, default=6.0
    )
    bridge_volume: float | None = float_field(
        "m^3",
        "liquid bridge volume V_b (None: 2 W V_p / N_b)",
        low=0.0,
        high=1e-3,
        default=None,
        optional=True,
    )

    def __post_init__(self) -> None:
        validate_fields(self)


@dataclass(frozen=True, kw_only=True)
class Liquid:
    """The wetting liquid (water by default).

    Parameters
    ----------
    surface_tension : float
        Surface tension sigma (N/m); 0 is the dry limit (n = 0).
    contact_angle : float
        Contact angle theta (rad); strings such as ``"10 deg"`` are accepted.
    """

    surface_tension: float = float_field(
        "N/m", "surface tension sigma", low=0.0, low_open=False, high=10.0, default=0.072
    )
    contact_angle: float = float_field(
        "rad", "contact angle theta", low=0.0, low_open=False, high=math.pi / 2, default=0.0
    )

    def __post_init__(self) -> None:
        validate_fields(self)


@dataclass(frozen=True, kw_only=True)
class Container:
    """The closed cylindrical container.

    Parameters
    ----------
    container_radius : float
        Inner radius R (m).
    container_height : float
        Inner height H (m); must exceed the layer thickness h.
    """

    container_radius: float = float_field(
        "m", "inner container radius R", low=0.0, high=10.0, default=0.08
    )
    container_height: float = float_field("m", "inner container height H", low=0.0, high=1e4)

    def __post_init__(self) -> None:
        validate_fields(self)


@dataclass(frozen=True, kw_only=True)
class ModelOptions:
    """Options of the single-particle bouncing model.

    Parameters
    ----------
    rupture : {'willett', 'instant'}
        Rupture law: ``willett`` integrates the bridge force of Willett et al. (2000) until the
        rupture distance; ``instant`` removes the bridge force at once (analytic limit).
    rupture_distance : {'willett', 'lian'}
        Rupture distance s_c: Willett (2000) ``(1 + theta/2)(V_b^(1/3) + 0.1 V_b^(2/3)/r)`` or
        Lian (1993) ``(1 + theta/2) V_b^(1/3)``.
    drive : str or sequence of (q, r, phi)
        Extra terms of the container motion z = z0 [sin(w t) + sum_j r_j sin(q_j w t + phi_j)]
        (:doc:`/guide/drive`): frequency ratio q_j (a positive rational with denominator <= 6,
        e.g. ``"1/2"``, ``2``), amplitude ratio 0 <= r_j <= 10 and phase phi_j (rad; strings
        with units such as ``"90 deg"``).  Given as ``"2:0.3:90deg,1/2:0.2:0"`` or as a
        sequence of tuples; stored in the canonical string form (phases in rad).  Empty (the
        default) is the pure sine.  Gamma is then the peak of ``|z''|/g`` over a drive period.
    contact : {'sphere_sphere', 'sphere_plate'}
        Contact geometry of the bridges between the layer and a wall.  ``sphere_sphere``
        (default, the original study's choice): F_b = pi N_c sigma d cos(theta), i.e. N_c
        bridges of 2 pi r sigma cos(theta), the value between two equal spheres;
        ``sphere_plate``: a bead touching a flat wall has a bridge force at contact of
        4 pi r sigma cos(theta) (Willett et al. 2000), so F_b and n are twice as large.
    gravity : float
        Gravitational acceleration g (m/s^2).
    cycle_cap : int
        Maximum number of vibration cycles simulated per point before it is unresolved.
    rupture_rtol : float
        Relative tolerance of the adaptive Dormand-Prince 8(5,3) (DOP853) integration of the
        rupture.
    recurrence_tol : float
        Phase tolerance (rad) for two impacts to count as the same point of a periodic orbit.
    restitution : float or str
        Coefficient of restitution e of the impacts (:doc:`/guide/model`, "Restitution";
        :mod:`wetgranular.core.impact`): the gap rate reverses to -e times its value at an
        impact, 0 <= e < 1.  0 (the default) is the original, completely inelastic model.
        Applies to the bottom, and to the lid unless ``restitution_lid`` is given.  The
        string form ``"bottom=0.5,lid=0.3"`` sets both walls (an omitted wall is 0).
    restitution_lid : float or None
        Coefficient of restitution at the lid; None: the same as ``restitution``.
    """

    rupture: str = _choice(RUPTURE_LAWS, "rupture law", "willett")
    rupture_distance: str = _choice(RUPTURE_DISTANCES, "rupture distance law", "willett")
    contact: str = _choice(
        tuple(CONTACT_FACTORS), "contact geometry of the bridges at the walls", "sphere_sphere"
    )
    drive: str = field(
        default="",
        metadata={
            "unit": "",
            "description": "extra drive terms q:r:phi, comma-separated (q = frequency ratio, a "
            "positive rational with denominator <= 6; r = amplitude ratio 0..10; phi = phase "
            "with units, e.g. 2:0.3:90deg,1/2:0.2:0); empty for a pure sine",
            "kind": "drive",
        },
    )
    gravity: float = float_field(
        "m/s^2", "gravitational acceleration g", low=0.0, high=1e3, default=9.81
    )
    cycle_cap: int = int_field("cycle cap per point", 400, 2, 1_000_000)
    rupture_rtol: float = float_field(
        "", "relative tolerance of the rupture integration", low=0.0, high=1e-3, default=1e-8
    )
    recurrence_tol: float = float_field(
        "rad", "phase tolerance of orbit recurrence", low=0.0, high=0.1, default=1e-7
    )
    restitution: float = float_field(
        "",
        "coefficient of restitution e at the bottom (and the lid unless restitution_lid); "
        "bottom=E,lid=E sets both",
        low=0.0,
        low_open=False,
        high=1.0,
        high_open=True,
        default=0.0,
        hint="0 is completely inelastic (the original model)",
    )
    restitution_lid: float | None = float_field(
        "",
        "coefficient of restitution e at the lid (None: as restitution)",
        low=0.0,
        low_open=False,
        high=1.0,
        high_open=True,
        default=None,
        optional=True,
    )

    def __post_init__(self) -> None:
        walls = parse_restitution(self.restitution)
        if walls is not None:
            if self.restitution_lid is not None:
                raise bad_value(
                    "restitution",
                    self.restitution,
                    "one value with restitution_lid, or bottom=E,lid=E without it",
                )
            object.__setattr__(self, "restitution", walls[0])
            object.__setattr__(self, "restitution_lid", walls[1])
        validate_fields(self)

    @property
    def restitutions(self) -> tuple[float, float]:
        """Coefficients of restitution (bottom, lid) (dimensionless)."""
        lid = self.restitution if self.restitution_lid is None else self.restitution_lid
        return float(self.restitution), float(lid)


def parse_restitution(value: Any) -> tuple[Any, Any] | None:
    """``"bottom=E,lid=E"`` -> (E_bottom, E_lid) (an omitted wall is 0); None for one value.

    The values are returned as written (validated by the fields).

    Raises
    ------
    InputError
        Naming ``restitution`` for an unknown wall, a repeated wall or a malformed term.
    """
    if not isinstance(value, str) or "=" not in value:
        return None
    walls: dict[str, str] = {}
    allowed = "bottom=E,lid=E with 0 <= E < 1 (e.g. bottom=0.5,lid=0.3), or one value"
    for term in value.split(","):
        key, sep, val = term.partition("=")
        key = key.strip().lower()
        if not sep or key not in ("bottom", "lid") or key in walls or not val.strip():
            raise bad_value("restitution", value, allowed)
        walls[key] = val.strip()
    return walls.get("bottom", "0"), walls.get("lid", "0")


#: The drive (not a field of :class:`Params`): the ranges in which the kernel is valid
#: (:doc:`/guide/io`, "Parameter ranges").  Frequencies from 1 mHz to 10 kHz; Gamma up to 1000, far
#: beyond experiments (Gamma <= 40) but where the dimensionless wall displacement Gamma and the
#: flight phases stay resolved in double precision; above it the kernel returned impossible
#: orbits (attractor period 0 at Gamma ~ 1e35, an OverflowError at f = 1e300).
DRIVE_RANGES: dict[str, dict[str, Any]] = {
    "f": {"low": 1e-3, "high": 1e4, "unit": "Hz"},
    "gamma": {"low": 0.0, "high": 1e3, "unit": ""},
}

_GROUPS = {"layer": Layer, "liquid": Liquid, "container": Container, "options": ModelOptions}

#: Parameter names accepted as keywords / CLI options, mapped to their group.
PARAM_INFO: dict[str, dict[str, Any]] = {}
for _g, _cls in _GROUPS.items():
    for _fl in fields(_cls):
        PARAM_INFO[_fl.name] = {"group": _g, **_fl.metadata}
PARAM_NAMES: tuple[str, ...] = tuple(PARAM_INFO)


@dataclass(frozen=True, kw_only=True)
class Params:
    """Full parameter set of the bouncing model, with derived quantities (:doc:`/guide/model`).

    Build it with :func:`wetgranular.preset` or :meth:`Params.create` from flat keywords.
    """

    layer: Layer
    liquid: Liquid = field(default_factory=Liquid)
    container: Container
    options: ModelOptions = field(default_factory=ModelOptions)

    def __post_init__(self) -> None:
        if self.container.container_height <= self.h:
            raise InputError(
                f"container_height={self.container.container_height!r} m is not allowed: "
                f"it must exceed the layer thickness h = {self.h:.6g} m"
            )
        if self.rupture == "willett" and self.n > 0 and self.s_c >= self.L:
            raise InputError(
                f"container_height={self.container.container_height!r} m is not allowed: "
                f"the free height H - h = {self.L:.3g} m must exceed the rupture distance "
                f"s_c = {self.s_c:.3g} m"
            )

    # ------------------------------------------------------------------ construction
    @classmethod
    def create(cls, **flat: Any) -> Params:
        """Build from flat parameter names (see :data:`PARAM_NAMES`).

        Raises
        ------
        InputError
            For an unknown name or a bad value.
        """
        groups: dict[str, dict[str, Any]] = {g: {} for g in _GROUPS}
        for name, value in flat.items():
            if name not in PARAM_INFO:
                raise bad_value(name, value, "a known parameter: " + ", ".join(PARAM_NAMES))
            groups[PARAM_INFO[name]["group"]][name] = value
        for required in ("mass", "container_height"):
            g = PARAM_INFO[required]["group"]
            if required not in groups[g]:
                raise InputError(f"{required} is required")
        return cls(**{g: _GROUPS[g](**kw) for g, kw in groups.items()})

    def replace(self, **flat: Any) -> Params:
        """Return a copy with some flat parameters replaced (values may carry units)."""
        d = self.to_dict()
        d.update(flat)
        return Params.create(**d)

    def to_dict(self) -> dict[str, Any]:
        """Flat dictionary of all parameters in SI units (``None`` for a derived V_b)."""
        out: dict[str, Any] = {}
        for g in _GROUPS:
            obj = getattr(self, g)
            for fl in fields(obj):
                out[fl.name] = getattr(obj, fl.name)
        return out

    def __getattr__(self, name: str) -> Any:  # flat access: p.mass, p.rupture ...
        info = PARAM_INFO.get(name)
        if info is None:
            raise AttributeError(name)
        return getattr(object.__getattribute__(self, info["group"]), name)

    # ------------------------------------------------------------------ derived quantities
    @property
    def h(self) -> float:
        """Layer thickness h = m / (pi R^2 rho_g eta) (m)."""
        L, C = self.layer, self.container
        return L.mass / (math.pi * C.container_radius**2 * L.bead_density * L.packing_fraction)

    @property
    def filling_fraction(self) -> float:
        """Filling fraction Phi = m / (pi R^2 rho_g H) (dimensionless)."""
        L, C = self.layer, self.container
        return L.mass / (math.pi * C.container_radius**2 * L.bead_density * C.container_height)

    @property
    def N_c(self) -> float:
        """Number of bead contacts between layer and container, 4 eta_2D R^2 / d^2."""
        return (
            4.0
            * self.layer.packing_fraction_2d
            * self.container.container_radius**2
            / self.layer.bead_diameter**2
        )

    @property
    def F_b(self) -> float:
        """Cohesive force at the contact, pi N_c sigma d cos(theta) (N), sphere-sphere.

        Twice that with ``contact="sphere_plate"`` (4 pi r sigma cos(theta) per bead).
        """
        return (
            CONTACT_FACTORS[self.options.contact]
            * math.pi
            * self.N_c
            * self.liquid.surface_tension
            * self.layer.bead_diameter
            * math.cos(self.liquid.contact_angle)
        )

    @property
    def n(self) -> float:
        """Cohesion number n = F_b / (m g) (dimensionless)."""
        return self.F_b / (self.layer.mass * self.options.gravity)

    @property
    def drive_terms(self) -> tuple[tuple[Fraction, float, float], ...]:
        """Extra drive terms ``((q, r, phi), ...)`` (q a Fraction, phi in rad); () for a sine."""
        return parse_drive(self.options.drive)

    @property
    def is_sine(self) -> bool:
        """Whether the drive is a pure sine (no extra term with r > 0)."""
        return all(r == 0.0 for _, r, _ in self.drive_terms)

    @property
    def drive_period(self) -> int:
        """Drive period in cycles of the fundamental: lcm of the terms' denominators."""
        den = 1
        for q, r, _ in self.drive_terms:
            if r > 0.0:
                den = math.lcm(den, q.denominator)
        return den

    @property
    def restitutions(self) -> tuple[float, float]:
        """Coefficients of restitution (bottom, lid) of the impacts (dimensionless)."""
        return self.options.restitutions

    @property
    def a_b(self) -> float:
        """Critical container acceleration to leave the bottom, -(n+1) g (m/s^2)."""
        return -(self.n + 1.0) * self.options.gravity

    @property
    def a_l(self) -> float:
        """Critical container acceleration to leave the lid, (n-1) g (m/s^2)."""
        return (self.n - 1.0) * self.options.gravity

    @property
    def L(self) -> float:
        """Free height of travel L = H - h (m)."""
        return self.container.container_height - self.h

    @property
    def bead_volume(self) -> float:
        """Bead volume V_p = pi d^3 / 6 (m^3)."""
        return math.pi * self.layer.bead_diameter**3 / 6.0

    @property
    def V_b(self) -> float:
        """Liquid bridge volume V_b (m^3): explicit, or 2 W V_p / N_b."""
        if self.layer.bridge_volume is not None:
            return self.layer.bridge_volume
        return 2.0 * self.layer.liquid_content * self.bead_volume / self.layer.bridges_per_bead

    @property
    def s_c(self) -> float:
        """Rupture distance s_c (m), Willett (2000) or Lian (1993) per the option."""
        from .formulae import rupture_distance

        return rupture_distance(
            self.options.rupture_distance,
            self.V_b,
            self.layer.bead_diameter / 2.0,
            self.liquid.contact_angle,
        )

    def gamma_tilde(self, f: Any) -> Any:
        """Scaling variable Gamma~ = f^2 (H - h) / g for frequency ``f`` in Hz (array ok)."""
        return f**2 * self.L / self.options.gravity

    def derived(self) -> dict[str, float]:
        """All derived quantities in SI units, keyed by name."""
        return {
            "h": self.h,
            "filling_fraction": self.filling_fraction,
            "N_c": self.N_c,
            "F_b": self.F_b,
            "n": self.n,
            "a_b": self.a_b,
            "a_l": self.a_l,
            "L": self.L,
            "V_b": self.V_b,
            "s_c": self.s_c,
        }

    #: Units of :meth:`derived`.
    DERIVED_UNITS = {
        "h": "m",
        "filling_fraction": "1",
        "N_c": "1",
        "F_b": "N",
        "n": "1",
        "a_b": "m/s^2",
        "a_l": "m/s^2",
        "L": "m",
        "V_b": "m^3",
        "s_c": "m",
    }
