"""CLI of the DEM: one-line errors with exit code 2 (missing Yade, bad options, bad CSV),
and, with Yade installed, one tiny dem-compare run from a points file."""

import json

import pytest

from wetgranular.cli import main
from wetgranular.dem import MISSING, YadeMissing, find_yade


def run(args, capsys):
    with pytest.raises(SystemExit) as info:
        main(args)
    out = capsys.readouterr()
    return info.value.code, out.out, out.err


@pytest.mark.parametrize(
    "args",
    [
        ["dem", "--f", "60", "--gamma", "17"],
        ["dem-compare", "--points", "p.csv"],
        ["dem-pulloff"],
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
        (["dem", "--f", "60", "--gamma", "-3"], "gamma"),
        (["dem", "--f", "0", "--gamma", "17"], "f"),
        (["dem", "--f", "60", "--gamma", "17", "--beads", "2"], "beads"),
        (["dem", "--f", "60", "--gamma", "17", "--term", "0.1,0.5"], "term"),
        (["dem-compare"], "points/auto"),
        (["dem-compare", "--auto", "3", "--points", "p.csv"], "points/auto"),
        (["dem-compare", "--points", "missing.csv"], "points"),
        (["dem-compare", "--points", "bad.csv"], "gamma"),
        (["dem-compare", "--points", "nocol.csv"], "points"),
        (["dem-compare", "--auto", "0"], "auto"),
        (["dem-compare", "--auto", "2", "--scheduler", "ftp://x"], "scheduler"),
        (["dem-pulloff", "--ramp", "0"], "pull_ramp"),
    ],
)
def test_bad_input_is_one_line(args, word, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.csv").write_text("f,gamma\n60,17\n")
    (tmp_path / "bad.csv").write_text("f,gamma\n60,abc\n")
    (tmp_path / "nocol.csv").write_text("freq,G\n60,17\n")
    code, _, err = run(args + ["--out", str(tmp_path / "o")], capsys)
    assert code == 2
    assert err.startswith("error: ")
    assert err.count("\n") == 1
    assert word in err


try:
    find_yade()
    HAVE_YADE = True
except YadeMissing:
    HAVE_YADE = False


@pytest.mark.slow
@pytest.mark.skipif(not HAVE_YADE, reason="yade is not installed (apt-get install -y yade)")
def test_dem_compare_points_file(tmp_path, capsys):
    pts = tmp_path / "p.csv"
    pts.write_text("f,gamma\n60,10\n")
    out = tmp_path / "cmp"
    args = [
        "dem-compare",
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
    rows = json.loads(text)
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
