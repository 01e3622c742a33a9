"""Issue 10, class 12: every output of every writing command gets the mode the umask gives
(0666 & ~umask for files, 0777 & ~umask for folders), never mkstemp's 0600, and no temporary
is left behind.  Run with umask 027 so that 0600, 0644 and the right 0640 all differ."""

import os
import stat

import pytest

SMALL_PATTERN = ["--n", "16", "--box", "20", "--radius", "6", "--t-end", "2", "--quiet"]
SMALL_PATTERN += ["--saves", "2", "--strobe-cycles", "3"]

WRITES = [
    [
        "trajectory",
        "--f",
        "60",
        "--gamma",
        "5",
        "--cycles",
        "2",
        "--figure",
        "t.png",
        "--csv",
        "t.csv",
        "--events",
        "e.csv",
    ],
    [
        "diagram",
        "--f",
        "40:60:20",
        "--gamma",
        "0:4:2",
        "--out",
        "d.nc",
        "--figure",
        "d.png",
        "--quiet",
    ],
    ["diagram", "--f", "40:60:20", "--gamma", "0:4:2", "--out", "d.zarr", "--quiet"],
    [
        "collapse",
        "--presets",
        "A",
        "--f",
        "40:60:20",
        "--gamma",
        "0:4:2",
        "--figure",
        "c.png",
        "--quiet",
    ],
    ["reproduce", "--out", "rep", "--f-step", "50", "--gamma-step", "10", "--quiet"],
    ["experiment", "stability", "in/obs.csv", "--figure", "s.png"],
    [
        "experiment",
        "mobility",
        "in/stack.npy",
        "--bead-px",
        "4",
        "--figure",
        "m.png",
        "--npy",
        "m.npy",
        "--nc",
        "m.nc",
    ],
    [
        "experiment",
        "strobe",
        "in/stack.npy",
        "--frames-per-cycle",
        "2",
        "--max-period",
        "2",
        "--figure",
        "a.png",
    ],
    ["experiment", "accel", "in/trace0.csv", "in/trace1.csv", "--f", "60", "--figure", "acc.png"],
    [
        "experiment",
        "melt",
        "in/stack.npy",
        "in/stack2.npy",
        "--gamma",
        "1,2",
        "--figure",
        "melt.png",
    ],
    ["experiment", "synth", "observations", "--out", "o.csv"],
    ["experiment", "synth", "stack", "--size", "16", "--cycles", "2", "--out", "st.tif"],
    ["experiment", "synth", "accel", "--duration", "0.05", "--out", "ac.csv"],
    [
        "experiment",
        "synth",
        "accel-sweep",
        "--duration",
        "0.05",
        "--gamma",
        "10:11:1",
        "--out",
        "sweep",
    ],
    ["pattern", "--k", "2", "--out", "pat", *SMALL_PATTERN],
]


def _new_entries(ws, before):
    for root, dirs, files in os.walk(ws):
        for name in dirs + files:
            p = os.path.join(root, name)
            rel = os.path.relpath(p, ws)
            if rel not in before and not rel.startswith("in"):
                yield rel, os.lstat(p).st_mode


@pytest.fixture
def umask027():
    old = os.umask(0o027)
    yield
    os.umask(old)


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore:No artists with labels")  # tiny grids: empty legends
@pytest.mark.parametrize("argv", WRITES, ids=[f"{a[0]}-{i}" for i, a in enumerate(WRITES)])
def test_class12_outputs_get_the_umask_mode(ws, cli, umask027, argv):
    before = set()
    for root, dirs, files in os.walk(ws):
        before |= {os.path.relpath(os.path.join(root, n), ws) for n in dirs + files}
    code, _, err = cli(argv)
    assert code == 0, err
    new = dict(_new_entries(ws, before))
    assert new, "the command wrote nothing"
    for rel, mode in new.items():
        assert "wgtmp" not in rel, rel
        assert "wgold" not in rel, rel
        want = 0o750 if stat.S_ISDIR(mode) else 0o640
        assert stat.S_IMODE(mode) == want, (rel, oct(stat.S_IMODE(mode)))


@pytest.mark.slow
def test_class12_calibrate_preset_mode(ws, cli, umask027):
    """calibrate --write-preset (the TOML was 0600), fitted to two edges at one frequency
    (the workspace's in/edges.csv has two frequencies: twice the model scans, 0.4 s more)."""
    (ws / "edges1.csv").write_text(
        "f_Hz,gamma,periodicity,edge\n40,8.5,1,upper\n40,10.5,2,upper\n"
    )
    code, _, err = cli(["calibrate", "edges1.csv", "--write-preset", "fit.toml"])
    assert code == 0, err
    assert stat.S_IMODE(os.stat(ws / "fit.toml").st_mode) == 0o640
