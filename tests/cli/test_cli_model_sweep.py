"""CLI smoke tests of params, point, trajectory, diagram, boundaries, collapse, reproduce,
and the one-line / exit-code-2 contract for bad input."""

import json
import subprocess
import sys

import pytest

from wetgranular.cli import main


def _png_content(path, min_colours=8):
    """A readable PNG that shows something: several colours, not mostly blank.

    The colours are matplotlib's imread values (v / 255 in float32) rounded to 2 decimals
    (as np.round(., 2) does: rint(100 x)), white is a value > 0.98 in each of R, G, B.  For an
    8-bit RGB(A) PNG (every figure of the package) both are looked up from the 256 byte values
    instead of computed on the float image: the same numbers, 0.1 s instead of 0.6 s for a
    figure at 300 dpi.  Other PNGs go through matplotlib's imread.
    """
    import numpy as np
    from PIL import Image

    with Image.open(path) as im:
        assert im.format == "PNG", f"{path}: {im.format}"
        im.load()
        rgb8 = im.mode in ("RGB", "RGBA")
        if rgb8:
            img = np.asarray(im)
    if rgb8:
        v = np.arange(256, dtype=np.float32) / np.float32(255)  # imread's float values
        q = np.rint(v * 100).astype(np.int64)
        light = v > 0.98
        chan = [img[..., c] for c in range(3)]
        key = (q[chan[0]] * 101 + q[chan[1]]) * 101 + q[chan[2]]
        white_px = light[chan[0]] & light[chan[1]] & light[chan[2]]
    else:
        import matplotlib.image as mpimg

        img = mpimg.imread(path)
        assert img.ndim == 3
        qf = np.rint(img[..., :3] * 100).astype(np.int64)
        key = (qf[..., 0] * 101 + qf[..., 1]) * 101 + qf[..., 2]
        white_px = np.all(img[..., :3] > 0.98, axis=-1)
    assert img.ndim == 3
    assert min(img.shape[:2]) > 100
    # each colour packed in one integer: counting them is a bincount, not a row-wise
    # np.unique (a sort of the rows of a 6-megapixel figure took seconds)
    colours = np.count_nonzero(np.bincount(key.ravel()))
    assert colours >= min_colours, f"{path}: only {colours} colours"
    white = white_px.mean()
    assert white < 0.99, f"{path}: {100 * white:.1f} % blank"
    return img


def run(args, capsys):
    with pytest.raises(SystemExit) as info:
        main(args)
    out = capsys.readouterr()
    return info.value.code, out.out, out.err


def test_params_table_and_json(capsys):
    code, out, _ = run(["params", "--preset", "A"], capsys)
    assert code == 0
    assert "cohesion number" in out
    code, out, _ = run(["params", "--preset", "B", "--mass", "100g", "--json"], capsys)
    d = json.loads(out)
    assert code == 0
    assert d["parameters"]["mass"] == 0.1
    import wetgranular as wg

    expected = wg.preset("B", mass=0.1).derived()
    assert set(d["derived"]) >= set(expected)
    for name, value in expected.items():  # the printed values are the library's, unrounded
        assert d["derived"][name] == pytest.approx(value, rel=1e-12, abs=0), name
    assert d["derived"]["n"] == pytest.approx(5.63 * 0.113 / 0.1, rel=3e-3)  # n ~ 1/m


def test_point_json_keys(capsys):
    code, out, _ = run(["point", "--f", "60Hz", "--gamma", "10", "--json"], capsys)
    d = json.loads(out)
    assert code == 0
    import wetgranular as wg

    p = wg.preset("A")
    r = wg.periodicity(p, 60.0, 10.0)
    meta = ("observables", "schema", "units")
    assert {k: v for k, v in d.items() if k not in meta} == r.to_dict()
    assert (d["f"], d["gamma"]) == (60.0, 10.0)
    assert d["n"] == pytest.approx(5.6255, rel=1e-4)
    assert d["gamma_tilde"] == pytest.approx(60.0**2 * p.L / 9.81, rel=1e-12)
    assert d["orbit_class"] == ("II" if d["lid_contact"] else "I")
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
            "--figure",
            str(png),
            "--csv",
            str(csvf),
            "--events",
            str(tmp_path / "e.csv"),
        ],
        capsys,
    )
    assert code == 0
    _png_content(png, min_colours=4)
    import numpy as np

    rows = np.loadtxt(csvf, delimiter=",", skiprows=1)
    assert csvf.read_text().startswith("t_s,periods,z_m,bottom_m,lid_m")
    assert rows[-1, 1] == pytest.approx(4.0, abs=0.05)  # --cycles 4
    assert np.all(np.diff(rows[:, 0]) > 0)
    # the layer is never below the bottom or above the lid
    assert np.all(rows[:, 2] >= rows[:, 3] - 1e-9)
    assert np.all(rows[:, 2] <= rows[:, 4] + 1e-9)


@pytest.mark.slow
def test_diagram_boundaries_collapse_reproduce(tmp_path, capsys):
    """The four sweep commands end to end, on grids just fine enough for what is checked.

    The diagram grid (11 x 61 cells: every 10 Hz, every 0.5 in Gamma) crosses the period-1
    and period-2 class I regions that the boundaries must find; the collapse and reproduce
    grids are coarse because their figures and report are checked for being drawn and
    written, not for the position of an edge (the edges are tests/sweep's business).
    """
    nc = tmp_path / "d.nc"
    png = tmp_path / "d.png"
    code, out, _ = run(
        [
            "diagram",
            "--preset",
            "A",
            "--f",
            "20:120:10",
            "--gamma",
            "0:30:0.5",
            "--out",
            str(nc),
            "--figure",
            str(png),
            "--quiet",
        ],
        capsys,
    )
    assert code == 0
    import numpy as np

    import wetgranular as wg
    from wetgranular.sweep.diagram import read_dataset

    ds = read_dataset(nc)
    assert ds.sizes["f"] == 11
    assert ds.sizes["gamma"] == 61
    assert ds["f"].attrs["units"] == "Hz"
    p = wg.preset("A")
    for i, j in ((1, 20), (4, 40), (8, 50)):  # stored cells are the model's answers
        f, g = float(ds["f"][i]), float(ds["gamma"][j])
        r = wg.periodicity(p, f, g)
        assert int(ds["attractor_period"].values[i, j]) == (r.attractor_period or 0) or (
            r.attractor_period is None and int(ds["attractor_period"].values[i, j]) <= 0
        ), (f, g)
    _png_content(png)
    code, out, _ = run(["boundaries", str(nc), "--json", "--min-cells", "3"], capsys)
    doc = json.loads(out)
    assert doc["schema"] == "wetgranular.boundaries/2"  # the regions under "regions" since 2
    regions = doc["regions"]
    assert code == 0
    assert {"periodicity", "orbit_class", "sticking", "n_cells", "edges"} <= set(regions[0])
    periods = {(r["periodicity"], r["orbit_class"]) for r in regions}
    assert {(1, "I"), (2, "I")} <= periods
    for r in regions:
        assert r["orbit_class"] in ("I", "II")
        for e in r["edges"]:
            assert 0.0 <= e["gamma_low"] <= e["gamma_high"] <= 30.0
    code, out, _ = run(["boundaries", str(nc), "--csv", "--min-cells", "3"], capsys)
    lines = out.splitlines()
    # "class": the old name of orbit_class, kept at the end for one release
    assert lines[0] == "region,periodicity,orbit_class,sticking,f_Hz,gamma_low,gamma_high,class"
    assert len(lines) - 1 == sum(len(r["edges"]) for r in regions)
    first = lines[1].split(",")
    assert (int(first[1]), first[2]) == (regions[0]["periodicity"], regions[0]["orbit_class"])
    assert float(first[5]) == pytest.approx(regions[0]["edges"][0]["gamma_low"], rel=1e-9)
    assert np.isfinite(float(first[6]))
    code, out, _ = run(
        [
            "collapse",
            "--presets",
            "A,D",
            "--f",
            "30:80:10",
            "--gamma",
            "8:30:1",
            "--figure",
            str(tmp_path / "c.png"),
            "--quiet",
        ],
        capsys,
    )
    assert code == 0
    _png_content(tmp_path / "c.png")
    rep = tmp_path / "rep"
    code, out, _ = run(
        ["reproduce", "--out", str(rep), "--f-step", "25", "--gamma-step", "1", "--quiet"],
        capsys,
    )
    assert code == 0
    for name in ("diagram_A.png", "boundaries_f.png", "collapse.png"):
        _png_content(rep / name)
    assert (rep / "diagram_A.pdf").read_bytes()[:5] == b"%PDF-"
    report = (rep / "report.md").read_text()
    assert "Gamma~_c" in report
    assert "| A |" in report or "A " in report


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
    (["trajectory", "--f", "60", "--gamma", "5", "--figure", "x.gif"], "figure"),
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


@pytest.mark.parametrize(("args", "needle"), BAD)
def test_bad_input_one_line_exit_2(args, needle, capsys):
    code, out, err = run(args, capsys)
    assert code == 2
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1
    assert lines[0].startswith("error:")
    assert needle in lines[0]


def test_foreign_file_is_refused_and_not_overwritten(tmp_path, capsys):
    foreign = tmp_path / "foreign.nc"
    foreign.write_bytes(b"\x89HDF\r\n\x1a\n garbage")
    before = foreign.read_bytes()
    code, _, err = run(["boundaries", str(foreign)], capsys)
    assert code == 2
    assert "foreign.nc" in err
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
    assert r.returncode == 0
    assert json.loads(r.stdout)["state"] == "no_detachment"


def test_calibrate_cli_recovers_and_writes_preset(tmp_path, capsys):
    import numpy as np

    import wetgranular as wg
    from wetgranular.calibration import model_edge

    true = 1.6 * wg.preset("A").V_b
    p = wg.preset("A", bridge_volume=true)
    rows = []
    # the edges of three periodicities at one frequency fix V_b to 1e-4; a second frequency
    # doubled the fit's scans (0.9 s) and changed nothing of what is checked
    for f in (40.0,):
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
    assert wg.preset(str(out)).V_b == pytest.approx(d["value"], rel=1e-12, abs=0)
    bad = tmp_path / "bad.csv"
    bad.write_text("f_Hz,gamma,periodicity\n60,10,2\n")
    code, _, err = run(["calibrate", str(bad), "--preset", "A"], capsys)
    assert code == 2
    assert "edge" in err
    assert len(err.strip().splitlines()) == 1
