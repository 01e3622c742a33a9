"""The explorer's parameter fields: one per model parameter, with units, parsed like the CLI.

Every parameter of :data:`wetgranular.model.params.PARAM_INFO` gets a field (a parameter added
there appears in the explorer without touching this module).  A field shows its value with a
unit (``113 g``, ``10.6 mm``); what the user types is parsed exactly as the CLI parses
``--name TEXT``: a bare number is in SI units, a number with a unit is converted (pint), and a
bad value raises the same :class:`~wetgranular.base.errors.InputError`, whose one line the field
then shows prefixed by ``error:`` as the CLI prints it.

Examples
--------
>>> import wetgranular as wg
>>> from wetgranular.explore.fields import apply_field, field_texts
>>> p = wg.preset("A")
>>> field_texts(p)["mass"]
'113 g'
>>> round(apply_field(p, "mass", "90 g").mass, 6)
0.09
>>> apply_field(p, "mass", "5 mm")
Traceback (most recent call last):
...
wetgranular.base.errors.InputError: mass='5 mm' is not allowed: a quantity convertible to kg
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

from ..base.errors import InputError
from ..model.params import PARAM_INFO, PARAM_NAMES, Params

__all__ = ["FieldSpec", "field_specs", "field_texts", "format_value", "apply_field", "message"]

#: Unit each field shows its value in (the SI unit where not listed).
DISPLAY_UNITS = {
    "mass": "g",
    "container_height": "mm",
    "container_radius": "cm",
    "bead_diameter": "mm",
    "bead_density": "g/cm^3",
    "bridge_volume": "nL",
    "contact_angle": "deg",
}

#: Fields shown first (the ones a user changes most), the rest follow in PARAM_INFO order.
PRIMARY = (
    "mass",
    "container_height",
    "bridges_per_bead",
    "bridge_volume",
    "liquid_content",
    "rupture",
    "rupture_distance",
    "contact",
    "surface_tension",
    "contact_angle",
)


@dataclass(frozen=True)
class FieldSpec:
    """How one parameter is shown and entered.

    Attributes
    ----------
    name : str
        Parameter name (as in :data:`~wetgranular.model.params.PARAM_NAMES` and the CLI option).
    label : str
        Label shown above the field, with the SI unit of a bare number.
    kind : str
        ``number``, ``int``, ``choice`` or another kind of PARAM_INFO (entered as text).
    unit : str
        SI unit of the parameter ('' for dimensionless).
    display_unit : str
        Unit the field shows the value in.
    choices : tuple of str
        Allowed values of a ``choice`` field.
    optional : bool
        An empty field means ``None`` (e.g. the bridge volume, derived from N_b).
    primary : bool
        Shown in the first group.
    """

    name: str
    label: str
    kind: str
    unit: str
    display_unit: str
    choices: tuple[str, ...] = ()
    optional: bool = False
    primary: bool = False


def field_specs() -> list[FieldSpec]:
    """One :class:`FieldSpec` per model parameter, primary ones first."""
    order = [n for n in PRIMARY if n in PARAM_INFO] + [n for n in PARAM_NAMES if n not in PRIMARY]
    out = []
    for name in order:
        info = PARAM_INFO[name]
        unit = info.get("unit") or ""
        kind = info.get("kind", "text")
        optional = bool(info.get("optional"))
        label = info.get("description", name)
        if kind == "number" and unit:
            label += f" [{unit}]"
        if optional:
            label += " (empty: derived)"
        out.append(
            FieldSpec(
                name=name,
                label=label,
                kind=kind,
                unit=unit,
                display_unit=DISPLAY_UNITS.get(name, unit),
                choices=tuple(info.get("choices", ())),
                optional=optional,
                primary=name in PRIMARY,
            )
        )
    return out


@lru_cache(maxsize=64)
def _factor(name: str, display_unit: str, unit: str) -> float:
    """SI value of one ``display_unit``."""
    from ..base.units import to_si

    return to_si(name, f"1 {display_unit}", unit)


def format_value(spec: FieldSpec, value: object) -> str:
    """Text shown in a field for a parameter value (SI) such that parsing it gives it back."""
    if value is None:
        return ""
    if spec.kind != "number" or not isinstance(value, (int, float)):
        return str(value)
    x = float(value)
    if not spec.display_unit:
        return f"{x:.12g}"
    shown = x / _factor(spec.name, spec.display_unit, spec.unit)
    text = f"{shown:.10g}"
    if spec.display_unit == spec.unit or not math.isfinite(shown):
        return f"{x:.12g} {spec.unit}"
    return f"{text} {spec.display_unit}"


def field_texts(params: Params) -> dict[str, str]:
    """Text of every field for a parameter set."""
    values = params.to_dict()
    return {s.name: format_value(s, values.get(s.name)) for s in field_specs()}


def apply_field(params: Params, name: str, text: str) -> Params:
    """The parameter set with field ``name`` set to the typed ``text``.

    Parameters
    ----------
    params : Params
        Current parameter set.
    name : str
        Parameter name.
    text : str
        What the user typed; parsed as the CLI parses ``--name TEXT``.

    Returns
    -------
    Params
        A new validated parameter set.

    Raises
    ------
    InputError
        The CLI's one-line message for this value (nothing is changed).
    """
    if name not in PARAM_INFO:
        raise InputError(f"{name}={text!r} is not allowed: a known parameter")
    value: object = str(text).strip()
    if value == "" and PARAM_INFO[name].get("optional"):
        value = None
    return params.replace(**{name: value})


def message(exc: InputError) -> str:
    """The line the CLI prints on stderr for ``exc`` (``error: ...``)."""
    return f"error: {exc}"
