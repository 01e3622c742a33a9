import numpy as np
import pytest

from wetgranular.base.errors import InputError
from wetgranular.experiment import (
    STATES,
    load_observations,
    parse_observations,
    synthetic_observations,
    write_observations,
)

GOOD = """run,direction,f_Hz,gamma,states
# a comment line
1,down,40,8.0,gas
1,down,40,7.5,gas;gas_bubbles

1,down,40,7.0,spirals; gas_bubbles
2,up,40,6.0,liquid
2,up,40,6.5,liquid;spirals
"""


def test_parse_good_table_with_comments_and_blank_lines():
    obs = parse_observations(GOOD)
    assert len(obs.sweeps) == 2
    s = obs.sweeps[0]
    assert (s.run, s.direction, s.f) == ("1", "down", 40.0)
    np.testing.assert_array_equal(s.gamma, [8.0, 7.5, 7.0])
    assert s.states[2] == frozenset({"spirals", "gas_bubbles"})
    assert s.lines == (3, 4, 6)
    assert s.step == pytest.approx(0.5)
    np.testing.assert_array_equal(obs.frequencies, [40.0])


def test_roundtrip_synthetic(tmp_path):
    obs = synthetic_observations(rng=3, preset="B")
    p = tmp_path / "o.csv"
    write_observations(obs, p)
    back = load_observations(p)
    assert len(back.sweeps) == len(obs.sweeps)
    for a, b in zip(obs.sweeps, back.sweeps, strict=True):
        np.testing.assert_allclose(a.gamma, b.gamma)
        assert a.states == b.states
        assert b.preset == "B"
    assert back.presets == ["B"]


def test_columns_in_any_order_and_extra_columns():
    text = "states,gamma,f_Hz,direction,run,note\nsolid,1,30,up,a,x\nliquid,2,30,up,a,y\n"
    obs = parse_observations(text)
    assert obs.sweeps[0].states[1] == frozenset({"liquid"})


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("run,direction,f_Hz,states\n1,down,40,gas\n", "line 1: missing column(s) gamma"),
        ("run,direction,f_Hz,gamma,states\n1,sideways,40,5,gas\n", "line 2: direction="),
        (
            "run,direction,f_Hz,gamma,states\n1,down,40,5,gas\n1,down,40,6,gas\n",
            "line 3: gamma=6 does not decrease along the down sweep",
        ),
        (
            "run,direction,f_Hz,gamma,states\n1,up,40,5,gas\n1,up,40,4,gas\n",
            "line 3: gamma=4 does not increase",
        ),
        (
            "run,direction,f_Hz,gamma,states\n1,down,40,5,gas\n1,down,40,5,gas\n",
            "line 3: duplicate row",
        ),
        ("run,direction,f_Hz,gamma,states\n1,down,40,abc,gas\n", "line 2: gamma='abc'"),
        ("run,direction,f_Hz,gamma,states\n1,down,-4,5,gas\n", "line 2: f_Hz='-4'"),
        ("run,direction,f_Hz,gamma,states\n1,down,40,5,\n", "line 2: states=''"),
        ("run,direction,f_Hz,gamma,states\n1,down,40\n", "line 2: 3 fields"),
        ("run;direction;f [kHz];gamma;states\n", "no observation rows"),
        ("run,dir,freq [mm],gamma,states\n1,down,4,5,gas\n", "unit 'mm' is not allowed"),
        (
            "run|direction|f_Hz|gamma|states\n1|down|40|5|gas\n",
            "read with the comma delimiter",
        ),
        ("run,direction,f_Hz,gamma,states\n1,down,40,5,gas;gas\n", "repeated"),
        ("", "empty"),
        ("run,direction,f_Hz,gamma,states\n", "no observation rows"),
    ],
)
def test_loader_errors_name_the_line(text, fragment):
    with pytest.raises(InputError) as exc:
        parse_observations(text, source="obs.csv")
    msg = str(exc.value)
    assert fragment in msg
    assert "\n" not in msg


def test_duplicate_names_both_lines():
    text = "run,direction,f_Hz,gamma,states\n1,down,40,5,gas\n1,down,40,5,liquid\n"
    with pytest.raises(InputError, match="already on line 2"):
        parse_observations(text)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_observations(tmp_path / "nope.csv")


def test_vocabulary():
    assert STATES == ("solid", "liquid", "standing_waves", "spirals", "gas_bubbles", "gas")
