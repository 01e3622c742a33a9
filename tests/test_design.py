"""Experiment design (issue 12 section 3): ranking parameter sets by their period-k region."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.apps.design import design, parse_vary, score_region, shaker_mask
from wetgranular.base.errors import InputError


def test_shaker_mask_is_the_three_limits():
    f = np.array([10.0, 50.0, 100.0])
    g = np.array([1.0, 10.0, 30.0])
    m = shaker_mask(f, g, f_max=60.0, gamma_max=20.0, stroke_max=1e-3, gravity=9.81)
    # z0 = Gamma g / (2 pi f)^2: at 10 Hz Gamma 1 -> 2.48 mm > 1 mm (refused)
    z0 = lambda gam, ff: gam * 9.81 / (2 * math.pi * ff) ** 2  # noqa: E731
    for i, ff in enumerate(f):
        for j, gg in enumerate(g):
            assert m[i, j] == (ff <= 60 and gg <= 20 and z0(gg, ff) <= 1e-3)


def test_score_region_area_and_width_by_hand():
    per = np.array([[4, 4, 4, 1], [4, 4, 1, 1], [1, 4, 1, 1]])
    lid = np.ones_like(per, dtype=bool)
    st = np.ones_like(per, dtype=np.int8)
    reach = np.ones_like(per, dtype=bool)
    s = score_region(per, lid, st, reach, period=4, orbit_class="II", df=2.0, dgamma=0.5)
    assert s["cells"] == 6
    assert s["area"] == pytest.approx(6 * 2.0 * 0.5)
    assert s["min_width"] == pytest.approx(1 * 0.5)  # the third frequency has one cell
    # class I asks for no lid contact: nothing here
    assert (
        score_region(per, lid, st, reach, period=4, orbit_class="I", df=1, dgamma=1)["cells"] == 0
    )
    # the largest connected component only
    per2 = np.array([[4, 1, 4, 4, 4]])
    s2 = score_region(
        per2,
        np.ones((1, 5), bool),
        np.ones((1, 5), np.int8),
        np.ones((1, 5), bool),
        period=4,
        orbit_class="II",
        df=1,
        dgamma=1,
    )
    assert s2["cells"] == 3


def test_design_ranks_against_direct_diagrams():
    """Each set's score equals the region measured on its own diagram; rows best first."""
    p = wg.preset("A")
    r = design(
        p,
        2,
        {"mass": [0.09, 0.113, 0.14]},
        orbit_class="I",
        nf=11,
        ngamma=41,
        f_min=20.0,
        f_max=100.0,
        gamma_max=20.0,
        stroke_max=1.0,
        progress=False,
    )
    areas = [row["area"] for row in r.rows]
    assert areas == sorted(areas, reverse=True)
    for row in r.rows:
        q = p.replace(mass=row["mass"])
        ds = wg.diagram(q, r.f, r.gamma, progress=False)
        s = score_region(
            ds["attractor_period"].values,
            ds["lid_contact"].values.astype(bool),
            ds["state"].values,
            np.ones((11, 41), bool),
            period=2,
            orbit_class="I",
            df=8.0,
            dgamma=float(r.gamma[1] - r.gamma[0]),
        )
        assert row["cells"] == s["cells"]
    assert r.best["params"].mass == r.rows[0]["mass"]


def test_design_resumes_from_its_parts(tmp_path):
    p = wg.preset("A")
    kw = dict(orbit_class="II", nf=6, ngamma=21, f_min=40.0, f_max=120.0, progress=False)
    a = design(p, 3, {"container_height": [0.009, 0.0106]}, out=tmp_path, **kw)
    parts = sorted((tmp_path / ".design_parts").glob("set_*.json"))
    assert len(parts) == 2
    # a killed run: one part lost; the rerun computes only that one and agrees
    parts[0].unlink()
    b = design(p, 3, {"container_height": [0.009, 0.0106]}, out=tmp_path, **kw)
    assert [r["cells"] for r in a.rows] == [r["cells"] for r in b.rows]


def test_parse_vary_units_and_counts():
    v = parse_vary("mass=40g:200g:3,container_height=6mm:20mm:2")
    assert np.allclose(v["mass"], [0.04, 0.12, 0.2])
    assert np.allclose(v["container_height"], [0.006, 0.02])
    assert np.allclose(
        parse_vary("drive_phase0=0:180:3")["drive_phase0"], [0, math.pi / 2, math.pi]
    )


@pytest.mark.parametrize(
    "bad",
    [
        "mass=40g:200g",
        "mass=200g:40g:3",
        "mass=40g:200g:0",
        "nope=1:2:3",
        "rupture=1:2:2",
        "mass=40mm:200mm:3",
        "a=1:2:2,b=1:2:2,c=1:2:2",
        "mass=40g:200g:x",
    ],
)
def test_bad_vary_is_one_clear_error(bad):
    with pytest.raises(InputError, match=r"^(vary|mass)="):
        parse_vary(bad)


def test_design_cli_writes_table_and_figures(tmp_path, capsys):
    # in-process (the exit code of the real entry point is checked by the bad-input tests)
    from wetgranular.cli import main

    out = tmp_path / "design"
    with pytest.raises(SystemExit) as exc:
        main(
            [
                "design",
                "--period",
                "2",
                "--class",
                "I",
                "--vary",
                "mass=90g:130g:2,container_height=9mm:11mm:2",
                "--f",
                "30:90:12",
                "--gamma",
                "1:20:0.95",
                "--out",
                str(out),
                "--json",
                "--quiet",
            ]
        )
    res = capsys.readouterr()
    assert exc.value.code in (0, None), res.err
    doc = json.loads(res.out)
    assert doc["schema"] == "wetgranular.design/2"
    rows = doc["sets"]
    assert rows[0]["rank"] == 1
    assert "area [Hz]" in rows[0]
    for name in ("design.csv", "design.json", "score_map.png", "best_diagram.png"):
        assert (out / name).stat().st_size > 100
    meta = json.loads((out / "design.json").read_text())
    assert meta["units"]["mass"] == "kg"
    assert len(meta["sets"]) == 4


@pytest.mark.parametrize(
    "args",
    [
        ["--period", "0"],
        ["--class", "III"],
        ["--vary", "mass=1:2"],
        ["--stroke-max", "-1mm"],
        ["--f", "5:1:1"],
    ],
)
def test_design_cli_bad_input(args, tmp_path):
    base = {"--period": "4", "--vary": "mass=90g:130g:2", "--class": "II"}
    a = dict(zip(args[::2], args[1::2], strict=True))
    base = {"--f": "40:120:20", "--gamma": "1:30:7.25", **base}
    base.update(a)
    cmd = ["design", "--out", str(tmp_path / "d")]
    for k, v in base.items():
        cmd += [k, v]
    res = subprocess.run(
        [sys.executable, "-m", "wetgranular", *cmd], capture_output=True, text=True
    )
    assert res.returncode == 2, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    assert "Traceback" not in res.stderr


def test_impossible_sets_are_kept_as_invalid_rows_not_fatal():
    """(200 g, 6 mm): the layer does not fit; the design ranks the possible sets and lists
    the impossible one last, with the reason."""
    r = design(
        wg.preset("A"),
        2,
        {"mass": [0.1, 0.2], "container_height": [0.006, 0.0106]},
        orbit_class="I",
        nf=4,
        ngamma=11,
        f_min=40.0,
        f_max=80.0,
        progress=False,
    )
    assert len(r.rows) == 4
    bad = [row for row in r.rows if not row["valid"]]
    assert len(bad) == 1
    assert bad[0]["mass"] == 0.2
    assert bad[0]["container_height"] == 0.006
    assert r.rows[-1] is bad[0]
    assert "container_height" in bad[0]["note"]
    with pytest.raises(InputError, match="^vary="):
        design(
            wg.preset("A"), 2, {"container_height": [0.002, 0.003]}, nf=4, ngamma=5, progress=False
        )
