"""Parameter sets of the original study, shipped as TOML data files.

Each file has a ``[parameters]`` table of flat parameter names (values may carry units as
strings).  :func:`preset` loads one by name (``"A"`` .. ``"D"``) or from a path.
"""

from __future__ import annotations

import os
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from ...base.errors import InputError, bad_value
from ..params import PARAM_INFO, Params

__all__ = ["preset", "preset_names", "preset_parameters", "write_preset"]


def preset_names() -> list[str]:
    """Names of the shipped presets, sorted."""
    root = resources.files(__name__)
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def preset_parameters(name: str | Path) -> dict[str, Any]:
    """The flat parameter table of a preset (by shipped name or TOML path), values as written."""
    text: str
    key = str(name)
    if key.upper() in preset_names():
        text = resources.files(__name__).joinpath(f"{key.upper()}.toml").read_text()
    elif key.endswith(".toml") and os.path.lexists(key):
        from ...base.io import check_input

        check_input(key, "preset")
        try:
            text = Path(key).read_text(encoding="utf-8")
        except OSError as exc:
            raise bad_value("preset", key, f"a readable TOML file ({exc.strerror})") from None
        except UnicodeDecodeError as exc:
            raise bad_value(
                "preset", key, f"a UTF-8 text file (byte {exc.start} is not UTF-8)"
            ) from None
    else:
        raise bad_value("preset", key, "one of " + ", ".join(preset_names()) + " or a .toml file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise bad_value("preset", key, f"a valid TOML file ({exc})") from None
    table = data.get("parameters")
    if not isinstance(table, dict):
        raise bad_value("preset", key, "a TOML file with a [parameters] table")
    return dict(table)


def preset(name: str | Path = "A", **overrides: Any) -> Params:
    """Load a parameter set, optionally overriding parameters.

    Parameters
    ----------
    name : str or Path
        ``"A"``, ``"B"``, ``"C"``, ``"D"`` (case-insensitive) or the path of a TOML file.
    **overrides
        Flat parameter names with new values, e.g. ``container_height="12.3 mm"``.

    Returns
    -------
    Params
        The validated parameter set.

    Raises
    ------
    InputError
        An unknown preset name or an unreadable TOML file, or an override outside its
        range (one line naming the parameter, the value and what is allowed).

    Examples
    --------
    >>> import wetgranular as wg
    >>> wg.preset("A", rupture="instant").rupture
    'instant'
    """
    table = preset_parameters(name)
    table.update(overrides)
    try:
        return Params.create(**table)
    except InputError as exc:
        raise _blame_override(exc, overrides) from None


#: Parameters that set the layer thickness h = m / (pi R^2 rho_g eta), in the order blamed.
_THICKNESS = ("mass", "bead_density", "packing_fraction", "container_radius")


def _blame_override(exc: InputError, overrides: dict) -> InputError:
    """Name the overridden parameter that makes the layer too thick, not the kept height.

    ``point --mass 113`` (kg: the g forgotten) makes h = 3.5 m > H; the preset's container
    height is not what the user changed, so the message names the mass.
    """
    text = str(exc)
    if not text.startswith("container_height=") or "container_height" in overrides:
        return exc
    given = [k for k in _THICKNESS if overrides.get(k) is not None]
    if not given:
        return exc
    name = given[0]
    unit = PARAM_INFO[name].get("unit") or ""
    why = text.split(" is not allowed: ", 1)[-1]
    return InputError(
        f"{name}={overrides[name]!r} is not allowed: with it the container_height of the "
        f"preset is too small ({why}); check the unit ({name} is in {unit} unless a unit "
        "is given)"
    )


def write_preset(path: str | Path, params: Params, *, name: str, description: str) -> None:
    """Write ``params`` as a preset TOML file (SI floats), atomically.

    Parameters
    ----------
    path : str or Path
        Destination file.
    params : Params
        Parameter set to write.
    name, description : str
        Written into the file header.
    """
    lines = [f'name = "{name}"', f'description = "{description}"', "", "[parameters]"]
    for key, value in params.to_dict().items():
        if value is None:
            continue
        info_unit = PARAM_INFO[key]["unit"]
        if isinstance(value, str):
            lines.append(f'{key} = "{value}"')
        elif info_unit:
            lines.append(f'{key} = "{value!r} {info_unit}"')
        else:
            lines.append(f"{key} = {value!r}")
    from ...base.io import write_text

    write_text(path, "\n".join(lines) + "\n", name="write_preset")
