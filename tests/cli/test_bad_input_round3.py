"""Issue 26, "Bad input still accepted, or refused badly": every example a row.

Each row runs a command line in the hostile workspace (``conftest.ws``) and checks the
contract of docs/io.md: exit code 2, one stderr line naming the parameter, no traceback,
every pre-existing file byte-identical and nothing left behind (``conftest.assert_refused``).
The few examples whose right answer is not a refusal (a lying resumed file, the ranking of
ties) and those that need a child process (warnings, permissions) have tests of their own.
"""

import json
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from wetgranular.cli._common import modern_argv


def _build_extras(d, base):
    """The extra files of this table in the new folder ``d`` (``base``: the workspace's inputs)."""
    d.mkdir(parents=True)
    np.save(d / "strings.npy", np.array([["a"] * 128] * 128))
    (d / "comma.csv").write_text("run,direction,f_Hz,gamma,states\n1,up,60,24,5,liquid\n")
    (d / "latin.csv").write_bytes(b"f,gamma\n60,\xff\xfe10\n")
    (d / "big.csv").write_text(
        "f_Hz,gamma,periodicity,edge\n40,8.5,1,upper" + "x" * (20 << 20) + "\n80,8.6,1,upper\n"
    )
    (d / "fhuge.csv").write_text("f_Hz,gamma,periodicity,edge\n1e300,8.5,1,upper\n")
    (d / "obsfig.png").write_bytes((base / "obs.csv").read_bytes())
    _photron(d)
    _lying_cine(d)


@pytest.fixture(scope="module")
def extras(tmp_path_factory, inputs_template):
    """The table's extra files, written once (a 20 MB CSV, CINE and Photron recordings)."""
    d = tmp_path_factory.mktemp("round3") / "in"
    _build_extras(d, inputs_template)
    return d


def _inputs(ws, extras):
    """The extra inputs of this table, put into ``ws/in`` before the snapshot.

    Copies of the module's files (built once by ``extras``); the 20 MB ``big.csv`` is a hard
    link (an input no row writes: a row that changed it would fail its own snapshot check).
    """
    d = ws / "in"
    for src in extras.iterdir():
        if src.name == "big.csv":
            os.link(src, d / src.name)
        else:
            shutil.copyfile(src, d / src.name)
    os.symlink("obs.csv", d / "obslink.csv")
    os.symlink("loop_b", ws / "loop_a")
    os.symlink("loop_a", ws / "loop_b")
    (ws / "dem_dir" / "trajectory.npz").mkdir(parents=True)
    (ws / "lat" / "fields.nc").mkdir(parents=True)
    (ws / "cam.mraw").mkdir()


def _lying_cine(d):
    """A valid 200-image 8 x 8 Phantom CINE and copies whose header claims 2e9 / 250 images."""
    import struct
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parents[1] / "experiment"))
    from camera_files import write_cine
    from pims import cine

    frames = (np.arange(200 * 64).reshape(200, 8, 8) % 251).astype(np.uint8)
    good = bytearray(write_cine(d / "good.cine", frames, 1000).read_bytes())
    for name, count in (("claim2e9", 2_000_000_000), ("claim250", 250)):
        data, off = bytearray(good), 0
        for field, fmt in cine.HEADER_FIELDS:
            st = struct.Struct("<" + fmt)
            if field in ("total_image_count", "image_count"):
                data[off : off + st.size] = st.pack(count)
            off += st.size
        (d / f"{name}.cine").write_bytes(bytes(data))


def _photron(d):
    """A valid 16 x 16 8-bit Photron recording and headers that lie about it."""
    from wetgranular.experiment.workflows import write_synthetic

    cwd = os.getcwd()
    os.chdir(d)
    try:
        write_synthetic("stack", "cam.cih", size=16, cycles=2, frames_per_cycle=2, fps=120.0, f=60)
    finally:
        os.chdir(cwd)
    head = (d / "cam.cih").read_text()
    for name, pat, rep in [
        ("frames", r"Total Frame : \d+", "Total Frame : -5"),
        ("width0", r"Image Width : \d+", "Image Width : 0"),
        ("rate", r"Record Rate\(fps\) : \d+", "Record Rate(fps) : inf"),
        ("odd12", r"Image Width : \d+", "Image Width : 3"),
    ]:
        text = re.sub(pat, rep, head, count=1)
        if name == "odd12":
            text = re.sub(r"Image Height : \d+", "Image Height : 3", text, count=1)
            text = re.sub(r"Color Bit : \d+", "Color Bit : 12", text, count=1)
        (d / f"{name}.cih").write_text(text)
        shutil.copyfile(d / "cam.mraw", d / f"{name}.mraw")


PT = ["point", "--f", "60", "--gamma", "10"]
DG = ["diagram", "--f", "60", "--gamma", "5:7:1"]
PH = [*DG, "--drive", "1/2:0.2:PHI", "--phase", "0:360:90"]
LAT = ["lattice", "--f", "60", "--gamma", "5", "--size", "16", "--cycles", "3"]
MOB = ["--bead-px", "4", "--out", "m.png"]
DEM = ["dem", "--f", "60", "--gamma", "10"]

ROWS = [
    # --- tracebacks
    ([*PT, "--drive", "1e400:0.3:0"], "drive"),
    ([*PT, "--basins", "1e20"], "basins"),
    (["coexistence", "in/diag.nc", "--out", "c.png"], "dataset"),
    ([*LAT, "--init", "in/strings.npy", "--out", "L"], "init"),
    (["dem-compare", "--points", "in/latin.csv", "--out", "DC"], "points"),
    (["calibrate", "in/big.csv"], "in/big.csv"),
    (["mobility", "in/frames.cih", *MOB], "stack"),
    (["mobility", "in/odd12.cih", *MOB], "stack"),
    (["synth", "observations", "--step", "0", "--out", "o.csv"], "step"),
    (["synth", "observations", "--step", "nan", "--out", "o.csv"], "step"),
    # --- wrong data accepted
    (["stability", "in/comma.csv", "--json"], "in/comma.csv"),
    ([*PT, "--drive", "1:1:180deg"], "drive"),
    ([*PT, "--drive", "2:0.3:1e300deg"], "drive"),
    ([*DG, "--observables", ""], "observables"),
    ([*DG, "--observables", ",,"], "observables"),
    ([*PH, "--basins", "4"], "basins"),
    ([*PH, "--continuation", "up"], "continuation"),
    ([*DG, "--observations", "in/obsfig.png", "--plot", "in/obsfig.png"], "figure"),
    (["stability", "in/obs.csv", "--csv", "in/obslink.csv"], "csv"),
    (["design", "--period", "2", "--vary", "mass=40g:200g:2", "--vary", "mass=50g:60g:2"]
     + ["--out", "D"], "vary"),
    (["onset-observables", "in/obs.csv", "--preset", "Z"], "preset"),
    (["calibrate", "in/fhuge.csv"], "f_Hz"),
    (["mobility", "in/rate.cih", *MOB], "stack"),
    (["mobility", "in/claim2e9.cine", *MOB], "stack"),
    (["mobility", "in/claim250.cine", *MOB], "stack"),
    (["mobility", "in/stack.npy", "--fps", "1e300", "--f", "60", "--per-cycle", *MOB], "fps"),
    (["synth", "observations", "--step", "-1", "--out", "o.csv"], "step"),
    (["synth", "observations", "--jitter", "-1", "--out", "o.csv"], "jitter"),
    (["synth", "observations", "--jitter", "inf", "--out", "o.csv"], "jitter"),
    (["synth", "observations", "--hysteresis", "nan", "--out", "o.csv"], "hysteresis"),
    (["synth", "observations", "--offset", "inf", "--out", "o.csv"], "offset"),
    (["synth", "stack", "--from-model", "Z", "--out", "s.npy"], "from_model"),
    (["synth", "observations", "--from-model", "Z", "--out", "o.csv"], "from_model"),
    ([*LAT, "--k", "1e9", "--out", "L"], "k"),
    # --- raw OSError instead of an up-front refusal
    ([*LAT, "--out", "loop_a"], "out"),
    (["design", "--period", "2", "--vary", "mass=40g:200g:2", "--out", "loop_a"], "out"),
    ([*DEM, "--out", "loop_a"], "out"),
    ([*DEM, "--out", "dem_dir"], "out"),
    (["synth", "stack", "--out", "cam.cih"], "out"),
    # --- multi-line or misleading messages
    (["explore", "--host", "192.0.2.1", "--no-browser"], "host"),
    ([*DG, "--observables", "all,bogus"], "observables"),
    (["dem-compare", "--points", "dir.csv", "--out", "DC"], "points"),
    (["dem-compare", "--points", "fifo.csv", "--out", "DC"], "points"),
    ([*PT, "--basins", "0"], "basins"),
    (["mobility", "in/width0.cih", *MOB], "stack"),
    ([*PT, "--mass", "113"], "mass"),
    ([*DEM, "--out", "D", "--timeout", "0"], "timeout"),
    # --- refused but left files
    ([*LAT, "--out", "lat"], "out"),
    (["design", "--period", "2", "--vary", "mass=40g:200g:2", "--scheduler", "tcp://127.0.0.1:9"]
     + ["--out", "D"], "scheduler"),
    # --- slow paths
    (["stability", "in/obs.csv", "--title", "x" * 100_000, "--out", "t.png"], "title"),
]  # fmt: skip

SAYS = {  # what the line must say beyond the parameter (the misleading messages of the issue)
    ("observables", "all,bogus"): "'bogus'",
    ("points", "dir.csv"): "directory",
    ("points", "fifo.csv"): "not a regular file",
    ("stack", "in/width0.cih"): "Image Width 0",
    ("mass", "113"): "mass='113'",
    ("stack", "in/claim2e9.cine"): "image_count=2000000000",
    ("stack", "in/claim250.cine"): "at most 200 images",
}


def _ids(rows):
    return [f"{r[0][0]}-{r[1]}-{i}" for i, r in enumerate(rows)]


@pytest.mark.timeout(600)
@pytest.mark.parametrize(("argv", "name"), ROWS, ids=_ids(ROWS))
def test_round3_refused_in_one_line(refused, ws, extras, monkeypatch, argv, name):
    monkeypatch.delenv("WETGRANULAR_YADE", raising=False)  # no Yade: checked before it
    monkeypatch.setenv("PATH", "/usr/bin:/bin")
    if name == "scheduler":  # the closed port is refused the same way after 0.3 s as after 10 s
        from wetgranular.sweep import distributed

        monkeypatch.setattr(distributed, "CONNECT_TIMEOUT", 0.3)
    _inputs(ws, extras)
    line = refused(argv, name)
    for (opt, value), text in SAYS.items():
        if opt == name and value in argv:
            assert text in line, line
    assert "yade is not installed" not in line


def test_round3_dem_garbage_trajectory_is_one_line(ws, fake_yade, capsys):
    """A garbage trajectory.npz (here what the engine wrote) is refused, not a traceback."""
    fake_yade.trajectory.write_bytes(b"garbage, not a zip archive")
    from .conftest import run

    code, _out, err = run(
        modern_argv([*DEM, "--beads", "80", "--cycles", "2", "--out", "G"]), capsys
    )
    lines = [x for x in err.splitlines() if x.strip()]
    assert code == 2, err
    assert len(lines) == 1, err
    assert "trajectory=" in lines[0]
    assert "not a DEM trajectory" in lines[0]


def test_round3_design_resumes_over_a_lying_set_file(ws, cli):
    """A rerun of the command recomputes the lying set files, keeps the good ones.

    The first run is the library's ``design`` with the values the command line parses to
    (no figures: they are the cost of a run); the command then resumes from its per-set
    files (the untouched set file is reused, not rewritten: the same signature).
    """
    import wetgranular as wg
    from wetgranular.apps.design import design, parse_vary

    argv = ["design", "--period", "2", "--vary", "mass=40g:200g:3", "--f", "10:150:28"]
    argv += ["--gamma", "1:30:1"]
    design(wg.preset("A"), 2, parse_vary("mass=40g:200g:3"), f_min=10.0, f_max=150.0, nf=6,
           gamma_max=30.0, ngamma=30, out=ws / "D", progress=False)  # fmt: skip
    parts = ws / "D" / ".design_parts"
    good = json.loads((parts / "set_00001.json").read_text())
    kept = (parts / "set_00002.json").stat().st_mtime_ns
    (parts / "set_00001.json").write_text('{"mass": "x", "area": "big"}')
    (parts / "set_00000.json").write_text("[1, 2]")
    (parts / "set_00042.json").write_text('{"area": 1e9}')
    code, _out, err = cli([*argv, "--out", "D", "--quiet"])
    assert code == 0, err
    assert json.loads((parts / "set_00001.json").read_text()) == good
    assert not (parts / "set_00042.json").exists()
    assert (parts / "set_00002.json").stat().st_mtime_ns == kept  # resumed, not restarted
    assert (ws / "D" / "design.csv").is_file()


def test_round3_design_breaks_ties_by_the_order_of_the_sets(monkeypatch):
    """Sets of equal area rank in the order of the sets, however the results arrive."""
    import wetgranular as wg
    from wetgranular.apps import design as dmod

    def same(pjson, combo, *a, **k):
        row = {n: float(v) for n, v in combo.items()}
        row.update(area=1.0, min_width=0.5, cells=3, f_range=[1, 2], gamma_range=[1, 2])
        return {**row, "valid": True, "note": ""}

    monkeypatch.setattr(dmod, "_evaluate", same)
    masses = {"mass": [0.05, 0.06, 0.07, 0.08]}
    r = dmod.design(wg.preset("A"), 2, masses, nf=6, ngamma=31, progress=False)
    assert [row["mass"] for row in r.rows] == [0.05, 0.06, 0.07, 0.08]
    assert [row["rank"] for row in r.rows] == [1, 2, 3, 4]


@pytest.mark.parametrize(
    "argv",
    [
        ["calibrate", "in/edges_extra.csv"],
        ["compare", "in/obs_extra.csv", "--out", "c.png"],
    ],
    ids=["calibrate", "compare"],
)
def test_round3_no_warning_line_before_the_error(ws, argv):
    """A warning of the command (an unknown column, a user state) is dropped when it is refused."""
    d = ws / "in"
    (d / "edges_extra.csv").write_text(
        "f_Hz,gamma,periodicity,edge,foo\n40,8.5,1,upper,x\n80,nan,1,upper,y\n"
    )
    (d / "obs_extra.csv").write_text(
        "run,direction,f_Hz,gamma,states,preset\n1,up,60,24,foo,Z\n1,up,60,25,liquid,Z\n"
    )
    res = subprocess.run(
        [sys.executable, "-m", "wetgranular", *modern_argv(argv)],
        cwd=ws,
        capture_output=True,
        text=True,
        timeout=300,
    )
    lines = [x for x in res.stderr.splitlines() if x.strip()]
    assert res.returncode == 2, res.stderr
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith("error: ")


def test_round3_warnings_still_shown_after_a_success(ws):
    (ws / "in" / "obs_user.csv").write_text(
        "run,direction,f_Hz,gamma,states\n1,up,60,24,foo\n1,up,60,25,liquid\n"
    )
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "wetgranular",
            "experiment",
            "stability",
            "in/obs_user.csv",
            "--json",
        ],
        cwd=ws,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    assert "outside the vocabulary" in res.stderr


SETPRIV = shutil.which("setpriv")


@pytest.mark.skipif(os.geteuid() == 0 and SETPRIV is None, reason="root without setpriv")
@pytest.mark.parametrize(
    "argv",
    [
        [*LAT, "--out", "ro/L"],
        ["design", "--period", "2", "--vary", "mass=40g:200g:2", "--out", "ro/D"],
        [*DEM, "--out", "ro/R"],
    ],
    ids=["lattice", "design", "dem"],
)
def test_round3_read_only_out_is_refused_up_front(ws, argv):
    ro = ws / "ro"
    ro.mkdir()
    os.chmod(ro, 0o555)
    prefix = [SETPRIV, "--inh-caps=-all", "--bounding-set=-all"] if os.geteuid() == 0 else []
    env = {k: v for k, v in os.environ.items() if k != "WETGRANULAR_YADE"}
    res = subprocess.run(
        [*prefix, sys.executable, "-m", "wetgranular", *modern_argv(argv)],
        cwd=ws,
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    lines = [x for x in res.stderr.splitlines() if x.strip()]
    assert res.returncode == 2, res.stderr
    assert len(lines) == 1, res.stderr
    assert "out=" in lines[0]
    assert "not writable" in lines[0]
    assert os.listdir(ro) == []
