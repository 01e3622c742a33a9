"""``trajectory`` carries the observables of the orbit it shows (issue 27)."""

import csv
import json
import math

import pytest

import wetgranular as wg
from wetgranular.cli import main
from wetgranular.model.attractors import OBSERVABLE_UNITS


def _run(args, capsys):
    with pytest.raises(SystemExit) as info:
        main(args)
    out, err = capsys.readouterr()
    return info.value.code, out, err


def test_json_and_csv_carry_the_observables_of_point(tmp_path, capsys):
    base = ["--preset", "A", "--f", "60", "--gamma", "20"]
    code, out, err = _run(["point", *base, "--json"], capsys)
    assert code == 0, err
    point = json.loads(out)["observables"]
    want = wg.observables(wg.preset("A"), 60.0, 20.0)
    code, out, err = _run(["trajectory", *base, "--cycles", "4", "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert d["observables"] == point
    assert set(d["observables"]) == set(OBSERVABLE_UNITS)
    code, out, err = _run(
        ["trajectory", *base, "--cycles", "4", "--csv", str(tmp_path / "t.csv")], capsys
    )
    assert code == 0, err
    rows = list(csv.DictReader((tmp_path / "t_observables.csv").open()))
    assert [r["name"] for r in rows] == list(OBSERVABLE_UNITS)
    for r in rows:
        assert r["unit"] == OBSERVABLE_UNITS[r["name"]][0]
        v = want[r["name"]]
        if v is None:
            assert r["value"] == ""
        else:
            assert math.isclose(float(r["value"]), v, rel_tol=1e-11)
    assert (tmp_path / "t_events.csv").exists()


def test_bad_observables_path_refused(tmp_path, capsys):
    code, _, err = _run(
        ["trajectory", "--preset", "A", "--f", "60", "--gamma", "20",
         "--observables", str(tmp_path / "o.png")],
        capsys,
    )  # fmt: skip
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    assert "observables" in err
    assert not (tmp_path / "o.png").exists()
