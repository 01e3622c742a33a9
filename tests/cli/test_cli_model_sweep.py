"""CLI smoke tests of params, point, trajectory, diagram, boundaries, collapse, reproduce,
and the one-line / exit-code-2 contract for bad input."""

import json
import subprocess
import sys

import pytest

from wetgranular.cli import main


def run(args, capsys):
    with pytest.raises(SystemExit) as info:
        main(args)
    out = capsys.readouterr()
    return info.value.code, out.out, out.err


def test_params_table_and_json(capsys):
    code, out, _ = run(["params", "--preset", "A"], capsys)
    assert code == 0 and "cohesion number" in out
    code, out, _ = run(["params", "--preset", "B", "--mass", "100g", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["parameters"]["mass"] == pytest.approx(0.1)
    assert set(d["derived"]) >= {"h", "n", "N_c", "F_b", "a_b", "a_l", "L", "V_b", "s_c"}


def test_point_json_keys(capsys):
    code, out, _ = run(["point", "--f", "60Hz", "--gamma", "10", "--json"], capsys)
    d = json.loads(out)
    assert code == 0
    for key in (
        "state",
        "stick_period",
        "attractor_period",
        "lid_contact",
        "lyapunov",
        "n",
        "gamma_tilde",
    ):
        assert key in d
    code, out, _ = run(
        ["point", "--f", "60", "--gamma", "10", "--rupture", "instant", "--json"], capsys
    )
    assert json.loads(out)["stick_period"] == 3


def test_trajectory_outputs(tmp_path, capsys):
    png = tmp_path / "t.png"
    csvf = tmp_path / "t.csv"
    code, out, _ = run(
        [
            "trajectory",
            "--f",
            "60",
            "--gamma",
            "20",
            "--cycles",
            "4",
            "--out",
            str(png),
            "--csv",
            str(csvf),
            "--events",
            str(tmp_path / "e.csv"),
        ],
        capsys,
    )
    assert code == 0 and png.stat().st_size > 10000
    assert csvf.read_text().startswith("t_s,periods,z_m,bottom_m,lid_m")


def test_diagram_boundaries_collapse_reproduce(tmp_path, capsys):
    nc = tmp_path / "d.nc"
    png = tmp_path / "d.png"
    code, out, _ = run(
        [
            "diagram",
            "--preset",
            "A",
            "--f",
            "20:120:5",
            "--gamma",
            "0:30:0.25",
            "--out",
            str(nc),
            "--plot",
            str(png),
            "--quiet",
        ],
        capsys,
    )
    assert code == 0 and nc.exists() and png.exists()
    code, out, _ = run(["boundaries", str(nc), "--json", "--min-cells", "3"], capsys)
    regions = json.loads(out)
    assert code == 0 and regions and {"periodicity", "orbit_class", "edges"} <= set(regions[0])
    code, out, _ = run(["boundaries", str(nc), "--csv"], capsys)
    assert out.splitlines()[0].startswith("region,periodicity,orbit_class")
    code, out, _ = run(
        [
            "collapse",
            "--presets",
            "A,D",
            "--f",
            "30:80:5",
            "--gamma",
            "8:30:0.5",
            "--out",
            str(tmp_path / "c.png"),
            "--quiet",
        ],
        capsys,
    )
    assert code == 0 and (tmp_path / "c.png").exists()
    rep = tmp_path / "rep"
    code, out, _ = run(
        ["reproduce", "--out", str(rep), "--f-step", "10", "--gamma-step", "0.5", "--quiet"],
        capsys,
    )
    assert code == 0
    for name in (
        "diagram_A.png",
        "diagram_A.pdf",
        "boundaries_f.png",
        "collapse.png",
        "report.md",
    ):
        assert (rep / name).exists()
    assert "Gamma~_c" in (rep / "report.md").read_text()


BAD = [
    (["point", "--f", "60", "--gamma", "-1"], "gamma"),
    (["point", "--f", "0", "--gamma", "5"], "f"),
    (["point", "--f", "nan", "--gamma", "5"], "f"),
    (["point", "--f", "60", "--gamma", "inf"], "gamma"),
    (["point", "--f", "60", "--gamma", "5", "--mass", "10mm"], "mass"),
    (["point", "--f", "60", "--gamma", "5", "--mass", "-3g"], "mass"),
    (["point", "--f", "60", "--gamma", "5", "--container-height", "2mm"], "container_height"),
    (["point", "--f", "60", "--gamma", "5", "--bead-diameter", "0"], "bead_diameter"),
    (["point", "--f", "60", "--gamma", "5", "--preset", "Z"], "preset"),
    (["point", "--f", "60", "--gamma", "5", "--rupture", "quick"], "rupture"),
    (["point", "--f", "60", "--gamma", "5", "--no-such-option", "1"], "no-such-option"),
    (["trajectory", "--f", "60", "--gamma", "5", "--out", "x.gif"], "out"),
    (["diagram", "--f", "10:5:1", "--gamma", "0:3:1"], "f"),
    (["diagram", "--f", "5:10:0", "--gamma", "0:3:1"], "f"),
    (["diagram", "--f", "5:10:-1", "--gamma", "0:3:1"], "f"),
    (["diagram", "--f", "5:10:1", "--gamma", "3:0:1"], "gamma"),
    (["diagram", "--f", "5:10:1", "--gamma", "0:3:1", "--out", "x.txt"], "out"),
    (["diagram", "--f", "1:100000:0.001", "--gamma", "0:30:0.001"], "memory"),
    (["diagram", "--f", "20:120:0.1", "--gamma", "0:30:0.0001"], "force"),
    (["diagram", "--f", "5:10:1", "--gamma", "0:3:1", "--resume"], "resume"),
    (["boundaries", "/nonexistent.nc"], "nonexistent"),
    (["collapse", "--presets", "A,Q"], "presets"),
]


@pytest.mark.parametrize("args,needle", BAD)
def test_bad_input_one_line_exit_2(args, needle, capsys):
    code, out, err = run(args, capsys)
    assert code == 2
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:")
    assert needle in lines[0]


def test_foreign_file_is_refused_and_not_overwritten(tmp_path, capsys):
    foreign = tmp_path / "foreign.nc"
    foreign.write_bytes(b"\x89HDF\r\n\x1a\n garbage")
    before = foreign.read_bytes()
    code, _, err = run(["boundaries", str(foreign)], capsys)
    assert code == 2 and "foreign.nc" in err
    code, _, err = run(
        [
            "diagram",
            "--f",
            "20:30:5",
            "--gamma",
            "0:10:1",
            "--out",
            str(foreign),
            "--resume",
            "--quiet",
        ],
        capsys,
    )
    assert code == 2
    assert foreign.read_bytes() == before


def test_python_dash_m_entry_point():
    r = subprocess.run(
        [sys.executable, "-m", "wetgranular", "point", "--f", "60", "--gamma", "3", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0 and json.loads(r.stdout)["state"] == "no_detachment"


def test_calibrate_cli_recovers_and_writes_preset(tmp_path, capsys):
    import numpy as np

    import wetgranular as wg
    from wetgranular.calibration import model_edge

    true = 1.6 * wg.preset("A").V_b
    p = wg.preset("A", bridge_volume=true)
    rows = []
    for f in (40.0, 80.0):
        for k, edge, near in [(1, "upper", 8.5), (2, "upper", 11.5), (3, "lower", 12.5)]:
            g = float(np.ravel(model_edge(p, f, k, edge, near))[0])
            rows.append(f"{f},{g:.5f},{k},{edge}")
    csv = tmp_path / "obs.csv"
    csv.write_text("f_Hz,gamma,periodicity,edge\n" + "\n".join(rows) + "\n")
    out = tmp_path / "fitted.toml"
    code, text, _ = run(
        ["calibrate", str(csv), "--preset", "A", "--write-preset", str(out), "--json"], capsys
    )
    assert code == 0
    d = json.loads(text)
    assert abs(d["value"] / true - 1) < 0.02
    assert wg.preset(str(out)).V_b == pytest.approx(d["value"])
    bad = tmp_path / "bad.csv"
    bad.write_text("f_Hz,gamma,periodicity\n60,10,2\n")
    code, _, err = run(["calibrate", str(bad), "--preset", "A"], capsys)
    assert code == 2 and "edge" in err and len(err.strip().splitlines()) == 1
