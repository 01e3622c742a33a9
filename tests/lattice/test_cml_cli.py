"""``wetgranular lattice --route cml``: outputs read by the lab's tools, and bad input."""

from __future__ import annotations

import json

import pytest

from wetgranular.cli import main


def run_cli(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


BASE = ["lattice", "--route", "cml", "--preset", "A", "--f", "50", "--gamma", "17.3"]


def test_cml_route_writes_outputs_that_strobe_reads_as_period_two(tmp_path, capsys):
    o = tmp_path / "o"
    argv = BASE + ["--size", "16", "--cycles", "16", "--init", "kink", "--coupling", "0",
                   "--out", o, "--json", "--quiet"]  # fmt: skip
    code, out, err = run_cli(argv, capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert doc["route"] == "cml"
    assert doc["k"] == 2
    assert doc["coupling"] == 0.0
    for name in ("strobe.png", "fields.nc", "camera.tif", "camera_phases.tif", "summary.json"):
        assert (o / name).is_file()
    code, out, err = run_cli(
        ["experiment", "strobe", o / "camera.tif", "--frames-per-cycle", "1", "--json"], capsys
    )
    assert code == 0, err
    assert json.loads(out)["period"] == 2


@pytest.mark.parametrize(
    ("extra", "name"),
    [
        (["--coupling", "1.5"], "coupling"),
        (["--coupling", "x"], "coupling"),
        (["--route", "ode"], "route"),
        (["--mobility-share", "0.1"], "mobility_share"),
    ],
)
def test_cml_route_bad_input_is_one_line_exit_2(tmp_path, capsys, extra, name):
    argv = BASE + ["--size", "8", "--cycles", "4", "--out", tmp_path / "o"] + extra
    code, out, err = run_cli(argv, capsys)
    assert code == 2
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1
    assert name in lines[0]
    assert not (tmp_path / "o").exists()


def test_coupling_is_refused_on_the_lattice_route(tmp_path, capsys):
    argv = ["lattice", "--preset", "A", "--f", "50", "--gamma", "17.3", "--coupling", "0.1",
            "--out", tmp_path / "o"]  # fmt: skip
    code, _out, err = run_cli(argv, capsys)
    assert code == 2
    assert "coupling" in err
