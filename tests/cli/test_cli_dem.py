"""CLI of the DEM: one-line errors with exit code 2 (missing Yade, bad options, bad CSV),
every option checked before Yade is looked for, relative ``--out`` folders (with a fake
Yade), and, with Yade installed, one tiny dem-compare run from a points file."""

import json
import os
from pathlib import Path

import pytest

from wetgranular.cli import main
from wetgranular.dem import MISSING


def run(args, capsys):
    with pytest.raises(SystemExit) as info:
        main(args)
    out = capsys.readouterr()
    return info.value.code, out.out, out.err


@pytest.mark.parametrize(
    "args",
    [
        ["dem", "run", "--f", "60", "--gamma", "17"],
        ["dem", "compare", "--points", "p.csv"],
        ["dem", "pulloff"],
    ],
)
def test_missing_yade_is_one_line(args, tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("WETGRANULAR_YADE", "no-such-yade-here")
    (tmp_path / "p.csv").write_text("f,gamma\n60,17\n")
    monkeypatch.chdir(tmp_path)
    code, _, err = run(args + ["--out", str(tmp_path / "o")], capsys)
    assert code == 2
    assert err.strip() == f"error: {MISSING}"
    assert not (tmp_path / "o" / "summary.json").exists()


@pytest.mark.parametrize(
    ("args", "word"),
    [
        (["dem", "run", "--f", "60", "--gamma", "-3"], "gamma"),
        (["dem", "run", "--f", "0", "--gamma", "17"], "f"),
        (["dem", "run", "--f", "abc", "--gamma", "17"], "f"),
        (["dem", "run", "--f", "60", "--gamma", "17", "--beads", "2"], "beads"),
        (["dem", "run", "--f", "60", "--gamma", "17", "--beads", "8"], "beads"),  # cell < 3 d
        (["dem", "run", "--f", "60", "--gamma", "17", "--cycles", "-1"], "cycles"),
        (["dem", "run", "--f", "60", "--gamma", "17", "--threads", "0"], "threads"),
        (["dem", "run", "--f", "60", "--gamma", "17", "--restitution", "2"], "restitution"),
        (["dem", "run", "--f", "60", "--gamma", "17", "--drive", "0.5:0.1"], "drive"),
        (["dem", "run", "--f", "60", "--gamma", "17", "--drive", "0.3333:0.1:0"], "drive"),
        (["dem", "run", "--f", "60", "--gamma", "17", "--out", "keep.txt"], "out"),
        (["dem", "run", "--f", "60", "--gamma", "17", "--out", "nowhere/o"], "out"),
        (["dem", "compare"], "points/auto"),
        (["dem", "compare", "--auto", "3", "--points", "p.csv"], "points/auto"),
        (["dem", "compare", "--points", "missing.csv"], "points"),
        (["dem", "compare", "--points", "bad.csv"], "gamma"),
        (["dem", "compare", "--points", "nocol.csv"], "points"),
        (["dem", "compare", "--points", "fast.csv"], "f"),  # read, then checked as a DEM point
        (["dem", "compare", "--auto", "0"], "auto"),
        (["dem", "compare", "--auto", "2", "--scheduler", "ftp://x"], "scheduler"),
        (["dem", "compare", "--auto", "2", "--workers", "0"], "workers"),
        (["dem", "compare", "--auto", "2", "--n-eff", "-1"], "n_eff"),
        (["dem", "compare", "--auto", "2", "--beads", "8"], "beads"),
        (["dem", "compare", "--points", "p.csv", "--beads", "8"], "beads"),
        (["dem", "compare", "--points", "p.csv", "--friction", "-1"], "friction"),
        (["dem", "compare", "--points", "p.csv", "--out", "keep.txt"], "out"),
        (["dem", "pulloff", "--ramp", "0"], "pull_ramp"),
        (["dem", "pulloff", "--beads", "8"], "beads"),
        (["dem", "pulloff", "--threads", "0"], "threads"),
        (["dem", "pulloff", "--out", "keep.txt"], "out"),
    ],
)
def test_bad_input_is_one_line(args, word, tmp_path, capsys, monkeypatch):
    """Bad input is named even without Yade: every option is checked before Yade is looked
    for (issue 25: bad --gamma, --points, --auto answered "yade is not installed")."""
    monkeypatch.setenv("WETGRANULAR_YADE", "no-such-yade-here")  # as on a bare machine
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.csv").write_text("f,gamma\n60,17\n")
    (tmp_path / "bad.csv").write_text("f,gamma\n60,abc\n")
    (tmp_path / "nocol.csv").write_text("freq,G\n60,17\n")
    (tmp_path / "fast.csv").write_text("f,gamma\n60,17\n20000,17\n")
    (tmp_path / "keep.txt").write_text("precious\n")
    if "--out" not in args:
        args = args + ["--out", str(tmp_path / "o")]
    code, _, err = run(args, capsys)
    assert code == 2
    assert err.startswith("error: ")
    assert err.count("\n") == 1
    assert word in err
    assert "yade" not in err
    assert not (tmp_path / "o").exists()
    assert (tmp_path / "keep.txt").read_text() == "precious\n"


@pytest.mark.parametrize(
    ("args", "script"),
    [
        (["dem", "run", "--f", "60", "--gamma", "10"], "d1/dem.py"),
        (["dem", "compare", "--points", "p.csv"], "d1/points/f60.00_g10.000/dem.py"),
        (["dem", "pulloff"], "d1/dem.py"),
    ],
)
def test_relative_out_is_resolved_once(args, script, fake_yade, tmp_path, capsys, monkeypatch):
    """A relative --out (as docs/dem.md writes it) runs the script it wrote (issue 25: the
    path was resolved twice, ``can't open file '.../d1/d1/dem.py'``)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.csv").write_text("f,gamma\n60,10\n")
    code, out, err = run(args + ["--out", "d1", "--beads", "80", "--json"], capsys)
    assert code == 0, err
    json.loads(out)
    (call,) = fake_yade.calls()
    handed = Path(call["argv"][1])
    assert handed.is_absolute()
    assert (Path(call["cwd"]) / handed).resolve() == (tmp_path / script).resolve()
    assert Path(call["cwd"]).resolve() == (tmp_path / script).parent.resolve()
    assert os.path.isfile(tmp_path / script)
    assert (tmp_path / Path(script).parent / "summary.json").is_file()


@pytest.mark.slow
@pytest.mark.needs_yade
def test_dem_compare_points_file(tmp_path, capsys):
    pts = tmp_path / "p.csv"
    pts.write_text("f,gamma\n60,10\n")
    out = tmp_path / "cmp"
    args = [
        "dem",
        "compare",
        "--points",
        str(pts),
        "--out",
        str(out),
        "--beads",
        "80",
        "--cycles",
        "2",
        "--threads",
        "1",
        "--json",
    ]
    code, text, _ = run(args, capsys)
    assert code == 0
    rows = json.loads(text)["points"]  # a JSON document with its schema (issue 25)
    assert len(rows) == 1
    assert rows[0]["f"] == 60
    assert rows[0]["model_period"] is not None
    assert (out / "table.csv").is_file()
    assert (out / "table.md").is_file()
    assert (out / "figures" / "f60.00_g10.000.png").stat().st_size > 1000
    # resumes: the finished point is reused, not rerun
    summary = out / "points" / "f60.00_g10.000" / "trajectory.npz"
    mtime = summary.stat().st_mtime_ns
    code, _, _ = run(args, capsys)
    assert code == 0
    assert summary.stat().st_mtime_ns == mtime


def test_old_term_option_still_works_with_one_notice(tmp_path, capsys, monkeypatch):
    """``--term r,q,phi`` (deprecated for ``--drive q:r:phi``) is still parsed and checked."""
    monkeypatch.chdir(tmp_path)
    for args, word in (
        (["--term", "0.1,0.5"], "term"),
        (["--term", "0.1,0.3333,0"], "multiple"),
    ):
        code, _, err = run(
            ["dem", "run", "--f", "60", "--gamma", "17", *args, "--out", "o"], capsys
        )
        lines = err.strip().splitlines()
        assert code == 2
        assert len(lines) == 2
        assert "`wetgranular dem run --term r,q,phi` is deprecated" in lines[0]
        assert lines[1].startswith("error: ")
        assert word in lines[1]
