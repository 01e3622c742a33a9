"""Parameter fields of the explorer: one per parameter, CLI parsing and the CLI's message."""

import math

import pytest

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.cli import main
from wetgranular.explore.fields import apply_field, field_specs, field_texts, message
from wetgranular.model.params import PARAM_NAMES


def cli_error(capsys, argv):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    return err


def test_every_parameter_has_a_field():
    assert sorted(s.name for s in field_specs()) == sorted(PARAM_NAMES)


@pytest.mark.parametrize("name", ["A", "B", "C", "D"])
def test_texts_round_trip(name):
    p = wg.preset(name)
    for field, text in field_texts(p).items():
        q = apply_field(p, field, text)
        a, b = p.to_dict()[field], q.to_dict()[field]
        if isinstance(a, float):
            assert math.isclose(a, b, rel_tol=1e-12), (field, text)
        else:
            assert a == b, (field, text)


def test_units_as_on_the_command_line():
    p = wg.preset("A")
    assert apply_field(p, "mass", "90 g").mass == pytest.approx(0.09)
    assert apply_field(p, "mass", "0.09").mass == pytest.approx(0.09)  # bare number: SI
    assert apply_field(p, "container_height", "1.23 cm").container_height == pytest.approx(0.0123)
    assert apply_field(p, "bridge_volume", "").bridge_volume is None
    assert apply_field(p, "bridge_volume", "2 nL").V_b == pytest.approx(2e-12, rel=1e-12, abs=0)


@pytest.mark.parametrize(
    ("name", "text"),
    [
        ("mass", "5 mm"),  # a mass in mm
        ("mass", "-3 g"),
        ("container_height", "-1 mm"),  # a negative height
        ("container_height", "2 mm"),  # below the layer thickness
        ("rupture", "sudden"),
        ("cycle_cap", "many"),
        ("liquid_content", "nan"),
    ],
)
def test_bad_value_gives_the_cli_message(capsys, name, text):
    p = wg.preset("A")
    with pytest.raises(InputError) as exc:
        apply_field(p, name, text)
    expected = cli_error(capsys, ["params", "--" + name.replace("_", "-"), text])
    assert message(exc.value) == expected
