"""The pint-free fast path of unit conversion gives exactly pint's floats."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wetgranular.base.units import FAST_UNITS, _convert, _fast, to_si, ureg


@pytest.mark.parametrize(("unit", "target"), sorted(FAST_UNITS))
def test_every_fast_factor_is_pints(unit, target):
    assert FAST_UNITS[(unit, target)] == float(ureg().Quantity(1.0, unit).to(target).magnitude)


@settings(max_examples=300, deadline=None)
@given(
    x=st.floats(-1e6, 1e6, allow_nan=False),
    key=st.sampled_from(sorted(FAST_UNITS)),
    space=st.sampled_from(["", " "]),
)
def test_fast_path_equals_pint(x, key, space):
    unit, target = key
    text = f"{x!r}{space}{unit}"
    fast = _fast(text, target)
    assert fast is not None
    assert fast == _convert(ureg().Quantity(text), target)  # the pint path rounds alike
    pint_product = float(ureg().Quantity(text).to(target).magnitude)
    # the decimal typed (repr) times the decimal factor, rounded once: within an ulp of pint's
    # float product (subnormals: the shortest repr of 5e-324 is not its exact value)
    assert fast == pytest.approx(pint_product, rel=1e-15, abs=1e-300)


@pytest.mark.parametrize(
    ("text", "unit", "exact"),
    [
        ("0.78 mm", "m", 0.00078),
        ("2.50 g/cm^3", "kg/m^3", 2500.0),
        ("113 g", "kg", 0.113),
        ("10.6 mm", "m", 0.0106),
        ("780 um", "m", 0.00078),
        ("72 mN/m", "N/m", 0.072),
        ("0.78 millimeter", "m", 0.00078),  # through pint
        ("1 inch", "m", 0.0254),  # through pint
    ],
)
def test_decimal_units_convert_exactly(text, unit, exact):
    """Issue 25: presets hold exact SI values (0.78 mm is 0.00078, not 0.0007800000000000001)."""
    assert to_si("x", text, unit) == exact


def test_presets_hold_exact_si_values():
    import wetgranular as wg

    a = wg.preset("A").to_dict()
    assert a["bead_diameter"] == 0.00078
    assert a["bead_density"] == 2500.0
    assert repr(a["bead_diameter"]) == "0.00078"
    assert to_si("contact_angle", "30 deg", "rad") == pytest.approx(0.5235987755982988)


def test_presets_do_not_need_pint():
    from wetgranular.model.presets import preset_names, preset_parameters

    for name in preset_names():
        for key, value in preset_parameters(name).items():
            if (
                isinstance(value, str)
                and any(c.isalpha() for c in value)
                and key
                not in (
                    "rupture",
                    "rupture_distance",
                    "contact",
                    "drive",
                )
            ):
                from wetgranular.model.params import PARAM_INFO

                assert _fast(value.strip(), PARAM_INFO[key]["unit"]) is not None, (name, key)


def test_other_units_still_go_through_pint():
    assert to_si("mass", "0.25 lb", "kg") == pytest.approx(0.11339809)
    assert to_si("container_height", "1 inch", "m") == pytest.approx(0.0254)
