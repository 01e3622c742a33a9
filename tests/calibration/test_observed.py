"""Observed edges: the one validator behind arrays and the CSV reader, and the reader."""

from __future__ import annotations

import numpy as np
import pytest

from wetgranular.base.errors import InputError
from wetgranular.calibration import ObservedEdges, read_observed_edges
from wetgranular.calibration.observed import validate_columns

# --------------------------------------------------------------------------- bad input
GOOD = "f_Hz,gamma,periodicity,edge\n60,9.8,2,lower\n"


@pytest.mark.parametrize(
    ("text", "fragments"),
    [
        ("", ["empty"]),
        ("# only a comment\n\n", ["empty"]),
        ("f_Hz,gamma,periodicity,edge\n", ["no data rows"]),
        ("f_Hz,gamma,edge\n60,9.8,lower\n", ["line 1", "periodicity"]),
        ("f_Hz,gamma,periodicity\n60,9.8,2\n", ["line 1", "edge"]),
        ("f_Hz,gamma,gamma,periodicity,edge\n", ["line 1", "twice"]),
        (GOOD + "60,-1,2,upper\n", ["line 3", "gamma", "-1"]),
        (GOOD + "60,12,0,upper\n", ["line 3", "periodicity", "positive integer"]),
        (GOOD + "60,12,2.5,upper\n", ["line 3", "periodicity"]),
        (GOOD + "60,12,two,upper\n", ["line 3", "periodicity"]),
        (GOOD + "60,12,2,middle\n", ["line 3", "edge", "middle"]),
        (GOOD + "0,12,2,upper\n", ["line 3", "f_Hz"]),
        (GOOD + "abc,12,2,upper\n", ["line 3", "f_Hz", "number"]),
        (GOOD + "60,nan,2,upper\n", ["line 3", "gamma"]),
        (GOOD + "60,12,2\n", ["line 3", "fields"]),
        ("f_Hz,gamma,periodicity,edge,class\n60,9.8,2,lower,III\n", ["line 2", "class"]),
        ("f_Hz,gamma,periodicity,edge,sigma\n60,9.8,2,lower,0\n", ["line 2", "sigma"]),
    ],
)
def test_bad_csv_is_one_line_error(tmp_path, text, fragments):
    path = tmp_path / "obs.csv"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        read_observed_edges(path)
    msg = str(info.value)
    assert "\n" not in msg
    assert str(path) in msg
    for frag in fragments:
        assert frag in msg, msg


def test_unreadable_files(tmp_path):
    """The message names the file and the reason: the system's words for an OSError, the
    exception's name for a decoding error (it has no strerror)."""
    with pytest.raises(InputError, match=r"cannot read the file \(No such file or directory\)"):
        read_observed_edges(tmp_path / "missing.csv")
    with pytest.raises(InputError, match=r"cannot read the file \(Is a directory\)"):
        read_observed_edges(tmp_path)
    binary = tmp_path / "bin.csv"
    binary.write_bytes(b"\xff\xfe\x00\x81garbage")
    with pytest.raises(InputError, match=r"cannot read the file \(UnicodeDecodeError\)"):
        read_observed_edges(binary)


def test_good_csv_with_optional_columns(tmp_path, caplog):
    path = tmp_path / "obs.csv"
    path.write_text(
        "edge, f_Hz ,gamma,periodicity,class,sigma,note\n"
        "LOWER,60,9.8,2,i,0.1,x\n\nupper,80,12.5,2.0,,0.2,y\n"
    )
    obs = read_observed_edges(path)
    assert len(obs) == 2
    assert list(obs.edge) == ["lower", "upper"]
    assert list(obs.orbit_class) == ["I", ""]
    assert list(obs.periodicity) == [2, 2]
    assert list(obs.line) == [2, 4]
    assert obs.has_sigma
    assert list(obs.sigma) == [0.1, 0.2]
    assert "note" in caplog.text
    recs = obs.to_records()
    assert [r["line"] for r in recs] == [2, 4]  # the CSV line of each point
    assert [r["orbit_class"] for r in recs] == ["I", None]
    assert "line" not in ObservedEdges.from_arrays(60.0, 9.8, 2, "lower").to_records()[0]


@pytest.mark.parametrize(
    ("row", "column"),
    [
        ("0,12,2,upper", "f_Hz"),
        ("60,-1,2,upper", "gamma"),
        ("60,12,0,upper", "periodicity"),
        ("60,12,2.5,upper", "periodicity"),
        ("60,12,2,middle", "edge"),
    ],
)
def test_arrays_and_csv_are_refused_with_the_same_message(tmp_path, row, column):
    path = tmp_path / "obs.csv"
    path.write_text("f_Hz,gamma,periodicity,edge\n" + row + "\n")
    with pytest.raises(InputError) as from_csv:
        read_observed_edges(path)
    f, g, k, e = row.split(",")
    with pytest.raises(InputError) as from_arrays:
        ObservedEdges.from_arrays([float(f)], [float(g)], [float(k)], [e])
    csv_msg = str(from_csv.value).removeprefix(f"{path} line 2: ")
    arr_msg = str(from_arrays.value).removeprefix("point 0: ")
    assert csv_msg.split("=")[0] == arr_msg.split("=")[0] == column
    assert csv_msg.split(" is not allowed: ")[1] == arr_msg.split(" is not allowed: ")[1]


def test_from_arrays_broadcasts_scalars_and_normalises_text():
    obs = ObservedEdges.from_arrays(
        [60.0, 80.0, 100.0], 9.5, 2, [" Lower", "UPPER ", "lower"], edge_class=["i", None, "ii"]
    )
    assert obs.gamma.tolist() == [9.5] * 3
    assert obs.periodicity.tolist() == [2, 2, 2]
    assert obs.periodicity.dtype == np.int64
    assert obs.edge.tolist() == ["lower", "upper", "lower"]
    assert obs.orbit_class.tolist() == ["I", "", "II"]
    assert obs.sigma.tolist() == [1.0, 1.0, 1.0]
    assert not obs.has_sigma
    assert obs.line.tolist() == [0, 0, 0]
    assert obs.source == ""
    recs = obs.to_records()
    assert recs[1] == {
        "f_Hz": 80.0,
        "gamma": 9.5,
        "periodicity": 2,
        "edge": "upper",
        "orbit_class": None,
        "sigma": None,
    }


def test_from_arrays_refuses_empty_and_mismatched_lengths():
    with pytest.raises(InputError, match="empty"):
        ObservedEdges.from_arrays([], [], [], [])
    with pytest.raises(InputError, match=r"^gamma='2 values' is not allowed: 3 values"):
        ObservedEdges.from_arrays([60.0, 70.0, 80.0], [1.0, 2.0], 2, "lower")
    with pytest.raises(
        InputError, match=r"^point 1: sigma=0\.0 is not allowed: a finite number > 0$"
    ):
        ObservedEdges.from_arrays([60.0, 70.0], 9.0, 2, "lower", sigma=[0.1, 0.0])
    with pytest.raises(InputError, match=r"^point 0: class='III' is not allowed: I, II or empty"):
        ObservedEdges.from_arrays([60.0], 9.0, 2, "lower", edge_class="III")
    with pytest.raises(InputError, match=r"^point 0: periodicity=True is not allowed"):
        ObservedEdges.from_arrays([60.0], 9.0, [True], "lower")


def test_validator_boundaries():
    ok = validate_columns(["a: "], f=["1e-9"], gamma=["0"], periodicity=["1"], edge=["upper"])
    assert ok["f"].tolist() == [1e-9]
    assert ok["gamma"].tolist() == [0.0]
    assert ok["periodicity"].tolist() == [1]
    with pytest.raises(InputError, match=r"^a: f_Hz='0' is not allowed: a finite number > 0"):
        validate_columns(["a: "], f=["0"], gamma=["1"], periodicity=["1"], edge=["lower"])
    with pytest.raises(
        InputError, match=r"^a: gamma='-1e-9' is not allowed: a finite number >= 0"
    ):
        validate_columns(["a: "], f=["1"], gamma=["-1e-9"], periodicity=["1"], edge=["lower"])
    with pytest.raises(InputError, match=r"^a: f_Hz='inf' is not allowed"):
        validate_columns(["a: "], f=["inf"], gamma=["1"], periodicity=["1"], edge=["lower"])
