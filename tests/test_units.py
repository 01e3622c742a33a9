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
    assert fast == _convert(ureg().Quantity(text), target)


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
