"""CLI of issue 13: diagram --basins/--continuation/--observables/--overlay, bifurcation,
coexistence, point --json observables and --basins; bad input is one line with exit 2."""

import json
import math

import pytest

from wetgranular.cli import main
from wetgranular.sweep.diagram import read_dataset


def run(args, capsys):
    with pytest.raises(SystemExit) as info:
        main(args)
    out = capsys.readouterr()
    return info.value.code, out.out, out.err


def test_point_json_has_observables_and_basins(capsys):
    code, out, _ = run(["point", "--f", "60", "--gamma", "20", "--json", "--basins", "6"], capsys)
    assert code == 0
    d = json.loads(out)
    o = d["observables"]
    assert o["lid_impact_velocity"] > 0
    assert o["dissipated_energy"] > 0
    assert math.isclose(
        o["flight_fraction"] + o["stuck_bottom_fraction"] + o["stuck_lid_fraction"], 1.0
    )
    assert sum(a["basin_fraction"] for a in d["basins"]["attractors"]) == pytest.approx(1.0)


def test_diagram_basins_continuation_observables(tmp_path, capsys):
    nc = tmp_path / "d.nc"
    png = tmp_path / "d.png"
    code, out, err = run(
        [
            "diagram", "--rupture", "instant", "--f", "58:62:2", "--gamma", "8:20:1",
            "--basins", "6", "--continuation", "both", "--observables", "all",
            "--overlay", "lid_impact_velocity", "--out", str(nc), "--figure", str(png), "--quiet",
        ],
        capsys,
    )  # fmt: skip
    assert code == 0, err
    assert "coexisting attractors" in out
    assert "up and down differ" in out
    ds = read_dataset(nc)
    assert ds["basin_fraction"].dims == ("f", "gamma", "attractor")
    assert "state_down" in ds
    assert "hysteresis" in ds
    assert "lid_impact_velocity" in ds
    assert png.exists()
    fig = tmp_path / "c.png"
    code, out, _ = run(["coexistence", str(nc), "--figure", str(fig)], capsys)
    assert code == 0
    assert fig.exists()
    code, out, _ = run(["boundaries", str(nc), "--direction", "down", "--json"], capsys)
    assert code == 0
    assert isinstance(json.loads(out)["regions"], list)


def test_diagram_continuation_along_f(capsys):
    code, out, err = run(
        ["diagram", "--f", "40:80:20", "--gamma", "10:12:1", "--continuation", "down",
         "--continuation-axis", "f", "--quiet"],
        capsys,
    )  # fmt: skip
    assert code == 0, err


def test_bifurcation_command(tmp_path, capsys):
    png = tmp_path / "b.png"
    csv = tmp_path / "b.csv"
    nc = tmp_path / "b.nc"
    code, out, err = run(
        [
            "bifurcation", "--surface-tension", "0", "--container-height", "100",
            "--f", "60", "--gamma", "3.6:3.8:0.01", "--impacts", "10", "--figure", str(png),
            "--csv", str(csv), "--nc", str(nc),
        ],
        capsys,
    )  # fmt: skip
    assert code == 0, err
    assert "period doubling at gamma = 3.72419" in out
    assert png.exists()
    assert csv.exists()
    assert nc.exists()
    code, out, _ = run(
        ["bifurcation", "--f", "40:60:10", "--gamma", "12", "--impacts", "4", "--json"], capsys
    )
    assert code == 0
    assert json.loads(out)["parameter"] == "f"


DRY_BALL = ["--surface-tension", "0", "--container-height", "1m", "--rupture", "instant",
            "--f", "20"]  # fmt: skip


def test_defect5_bifurcation_json_fine_grid(capsys):
    """Issue 23 defect 5, the issue's command: the first doubling on the 0.001 grid was
    reported at 3.70973 (method "period"); it is sqrt(pi^2 + 4) within 1e-6."""
    code, out, err = run(["bifurcation", *DRY_BALL, "--gamma", "3.5:3.9:0.001", "--json"], capsys)
    assert code == 0, err
    (d,) = json.loads(out)["doublings"]
    assert (d["period_before"], d["period_after"], d["method"]) == (1, 2, "multiplier")
    assert abs(d["value"] - math.sqrt(math.pi**2 + 4.0)) < 1e-6


def test_bifurcation_json_reports_the_second_doubling(capsys):
    """Period 2 -> 4 of the dry ball, one flight of two periods: multiplier
    1 - sqrt(Gamma^2 - 4 pi^2), flip at sqrt(4 pi^2 + 4) (checked against an independent
    impact map in tests/test_attractors_doublings.py); was 6.57707 ("period") here."""
    code, out, err = run(["bifurcation", *DRY_BALL, "--gamma", "6.3:6.7:0.001", "--json"], capsys)
    assert code == 0, err
    (d,) = json.loads(out)["doublings"]
    assert (d["period_before"], d["period_after"], d["method"]) == (2, 4, "multiplier")
    assert abs(d["value"] - math.sqrt(4.0 * math.pi**2 + 4.0)) < 1e-6


@pytest.mark.parametrize(
    ("args", "name"),
    [
        (["diagram", "--f", "60", "--gamma", "10", "--basins", "0"], "basins="),
        (["diagram", "--f", "60", "--gamma", "10", "--observables", "speed"], "observables="),
        (["diagram", "--f", "60", "--gamma", "10", "--continuation", "left"], "continuation="),
        (["diagram", "--f", "60", "--gamma", "10", "--overlay", "x", "--figure", "a.png"],
         "observables="),
        (["bifurcation", "--gamma", "30:6:0.01"], "gamma="),
        (["bifurcation", "--gamma", "6:30:1", "--f", "20:40:10"], "f="),
        (["bifurcation", "--gamma", "6:30:1", "--impacts", "0"], "impacts="),
        (["bifurcation", "--gamma", "6:30:1", "--continuation", "sideways"], "continuation="),
        (["point", "--f", "60", "--gamma", "10", "--basins", "0"], "basins="),  # issue 26
    ],
)  # fmt: skip
def test_bad_input_one_line_exit_2(args, name, capsys):
    code, out, err = run(args, capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert name in lines[0]
    assert "Traceback" not in err
