"""``--restitution`` / ``--restitution-lid`` on the model commands (issue 29).

Bad input: exit 2, one stderr line naming the parameter and what is allowed, no file written.
"""

import json

import pytest

from .conftest import run

POINT = ["point", "--f", "60", "--gamma", "20"]

BAD = [
    (["--restitution", "1"], "restitution"),
    (["--restitution", "-0.1"], "restitution"),
    (["--restitution", "nan"], "restitution"),
    (["--restitution", "abc"], "restitution"),
    (["--restitution", "bottom=0.5,side=0.2"], "restitution"),
    (["--restitution", "bottom=0.5,bottom=0.2"], "restitution"),
    (["--restitution", "bottom="], "restitution"),
    (["--restitution", "lid=1.5"], "restitution_lid"),
    (["--restitution-lid", "2"], "restitution_lid"),
    (["--restitution", "bottom=0.5", "--restitution-lid", "0.2"], "restitution"),
]


@pytest.mark.parametrize(("extra", "name"), BAD, ids=[" ".join(b[0]) for b in BAD])
def test_bad_restitution_is_refused_in_one_line(capsys, tmp_path, monkeypatch, extra, name):
    monkeypatch.chdir(tmp_path)
    code, out, err = run([*POINT, *extra, "--json"], capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"error: {name}="), lines[0]
    assert "Traceback" not in err
    assert not list(tmp_path.iterdir())


def test_point_with_restitution_both_forms(capsys):
    code, out, _ = run([*POINT, "--restitution", "0.5", "--json"], capsys)
    assert code == 0
    a = json.loads(out)
    code, out, _ = run([*POINT, "--restitution", "bottom=0.5,lid=0.5", "--json"], capsys)
    b = json.loads(out)
    code, out, _ = run([*POINT, "--json"], capsys)
    c = json.loads(out)
    assert a["state"] == b["state"] == "periodic"
    assert a["attractor_period"] == b["attractor_period"] == 1
    assert (c["state"], c["stick_period"]) == ("sticking", 4)  # e = 0: the original model


def test_params_lists_the_restitution(capsys):
    code, out, _ = run(
        ["params", "--restitution", "0.4", "--restitution-lid", "0.1", "--json"], capsys
    )
    p = json.loads(out)["parameters"]
    assert (p["restitution"], p["restitution_lid"]) == (0.4, 0.1)


def test_dem_run_keeps_its_own_restitution_and_names_the_model_one(capsys):
    code, out, _ = run(["dem", "run", "--help"], capsys)
    assert "--restitution " in out  # the beads' binary restitution (DEM)
    assert "--model-restitution" in out  # the layer's impact law of the model
