"""Issue 26, fault 2: two writers on one output.

Before: two ``diagram`` runs with different parameters writing the same ``.nc`` at the same
moment both exited 0 and left a file equal to neither; a second started 1 s later failed with
"file not found: None"; two ``design`` runs in one folder both exited 0.  Now every output
(and a sweep's checkpoint, a folder of files) is locked for the life of the run with
``NAME.lock`` beside it naming the holder: the second writer gets one line naming it and
exit code 2, a killed run's lock is taken over, and no lock file is ever left behind.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from wetgranular.base import io as _io
from wetgranular.cli import main


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(argv, cwd) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "wetgranular", *argv],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_sigint,
    )


def _wait_for(proc, path: Path, limit: float = 120.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        if path.exists():
            return
        if proc.poll() is not None:
            pytest.fail(f"writer A ended (rc {proc.returncode}) first: {proc.communicate()[1]}")
        time.sleep(0.02)
    proc.kill()
    pytest.fail(f"{path} never appeared")


def run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def _locks(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*.lock"))


DIAGRAM = ["diagram", "--f", "20:120:0.25", "--gamma", "0:30:0.02", "--quiet"]
DESIGN = [
    "design",
    "--period",
    "2",
    "--class",
    "I",
    "--f",
    "10:150:5",
    "--gamma",
    "1:30:0.3",
    "--quiet",
]
LATTICE = ["lattice", "--f", "60", "--gamma", "5", "--size", "24", "--quiet"]

# (id, writer A (long, a child), its lock, writer B (in-process), option B is refused on)
WRITERS = [
    (
        "diagram-nc",
        [*DIAGRAM, "--out", "d.nc"],
        "d.nc.lock",
        ["diagram", "--f", "60", "--gamma", "0:6:3", "--out", "d.nc"],
        "out",
    ),
    (
        "diagram-zarr",
        [*DIAGRAM, "--out", "d.zarr"],
        "d.zarr.lock",
        ["diagram", "--f", "60", "--gamma", "0:6:3", "--out", "d.zarr"],
        "out",
    ),
    (
        "design-folder",
        [*DESIGN, "--vary", "mass=90g:130g:400", "--out", "des"],
        "des.lock",
        [*DESIGN, "--vary", "mass=90g:100g:2", "--out", "des"],
        "out",
    ),
    (
        "bifurcation-nc",
        ["bifurcation", "--f", "60", "--gamma", "6:30:0.02", "--nc", "b.nc"],
        "b.nc.lock",
        ["bifurcation", "--f", "60", "--gamma", "5:6:1", "--nc", "b.nc"],
        "nc",
    ),
    (
        "lattice-folder",
        [*LATTICE, "--cycles", "4000", "--out", "lat"],
        "lat.lock",
        [*LATTICE, "--cycles", "4", "--out", "lat"],
        "out",
    ),
    (
        "trajectory-csv",
        ["trajectory", "--f", "60", "--gamma", "5", "--cycles", "10000", "--csv", "t.csv"],
        "t.csv.lock",
        ["trajectory", "--f", "60", "--gamma", "5", "--csv", "t.csv"],
        "csv",
    ),
    (
        "bifurcation-over-a-diagram",
        [*DIAGRAM, "--out", "d.nc"],
        "d.nc.lock",
        ["bifurcation", "--f", "60", "--gamma", "5:6:1", "--nc", "d.nc"],
        "nc",
    ),
]


@pytest.mark.parametrize(
    ("a_argv", "lock", "b_argv", "name"), [w[1:] for w in WRITERS], ids=[w[0] for w in WRITERS]
)
def test_second_writer_is_refused_naming_the_holder(
    tmp_path, monkeypatch, capsys, a_argv, lock, b_argv, name
):
    (tmp_path / "keep.txt").write_text("precious\n")
    a = _start(a_argv, tmp_path)
    try:
        _wait_for(a, tmp_path / lock)
        monkeypatch.chdir(tmp_path)
        code, _out, err = run(b_argv, capsys)
        lines = [x for x in err.splitlines() if x.strip()]
        assert code == 2, err
        assert len(lines) == 1, err
        assert "Traceback" not in err
        assert lines[0].startswith(f"error: {name}="), err
        assert f"is being written by pid {a.pid} (wetgranular {a_argv[0]} " in lines[0], err
        assert f"wait or remove '{lock}'" in lines[0], err
        assert a.poll() is None, "writer A must not be disturbed"
        assert (tmp_path / lock).exists()
    finally:
        a.send_signal(signal.SIGINT)
        a_out, a_err = a.communicate(timeout=120)
    assert a.returncode == 130, (a_out, a_err)
    assert _locks(tmp_path) == []
    assert (tmp_path / "keep.txt").read_text() == "precious\n"


def test_two_diagrams_started_together_one_wins_and_the_file_is_its(tmp_path):
    """The issue's example: the file was one run's cells with the other's gamma_tilde.

    Each run holds its lock from before it imports the kernels (about a second) to its
    file's rename, so a few thousand cells each (different grids, told apart by the file's
    sizes) keep the two runs overlapping.
    """
    from wetgranular.sweep.diagram import read_dataset

    runs = {
        "a": ["diagram", "--f", "20:120:4", "--gamma", "0:30:0.1", "--out", "d.nc"],
        "b": ["diagram", "--f", "30:90:2", "--gamma", "0:20:0.1", "--out", "d.nc"]
        + ["--mass", "96g"],
    }
    procs = {k: _start([*v, "--quiet"], tmp_path) for k, v in runs.items()}
    res = {k: (p.communicate(timeout=300), p.returncode) for k, p in procs.items()}
    codes = sorted(rc for _o, rc in res.values())
    assert codes == [0, 2], res
    loser = next(k for k, (_o, rc) in res.items() if rc == 2)
    winner = "a" if loser == "b" else "b"
    line = res[loser][0][1].strip()
    assert line.startswith("error: out='d.nc' is not allowed: it is being written by pid "), line
    assert str(procs[winner].pid) in line
    ds = read_dataset(tmp_path / "d.nc")
    want = {"a": {"f": 26, "gamma": 301}, "b": {"f": 31, "gamma": 201}}[winner]
    assert dict(ds.sizes) == want
    import wetgranular as wg

    params = wg.preset("A", **({"mass": 0.096} if winner == "b" else {}))
    assert ds["gamma_tilde"].values == pytest.approx(params.gamma_tilde(ds["f"].values))
    assert sorted(os.listdir(tmp_path)) == ["d.nc"]


# ------------------------------------------------------------------------------ stale locks
def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def _holder_info(pid: int, host: str | None = None) -> str:
    return json.dumps(
        {
            "pid": pid,
            "host": host or socket.gethostname(),
            "command": "wetgranular diagram --out d.nc",
            "since": "2026-01-01T00:00:00+00:00",
        }
    )


SMALL = ["diagram", "--f", "40:60:10", "--gamma", "0:6:3", "--out", "d.nc", "--quiet"]


@pytest.mark.parametrize("content", ["dead-pid", "garbage", "empty"])
def test_stale_lock_of_a_killed_run_is_cleared(tmp_path, monkeypatch, capsys, content):
    text = {"dead-pid": _holder_info(_dead_pid()), "garbage": "\x00\xffnot json", "empty": ""}
    (tmp_path / "d.nc.lock").write_text(text[content])
    monkeypatch.chdir(tmp_path)
    code, _out, err = run(SMALL, capsys)
    assert code == 0, err
    assert err == ""
    assert sorted(os.listdir(tmp_path)) == ["d.nc"]


def _hold(lock: Path, info: str, delay: float = 0.0) -> subprocess.Popen:
    """A process that holds the flock of ``lock`` with ``info`` written in it.

    With ``delay`` it says ready once it holds the flock and writes ``info`` ``delay`` s
    later (the moment between a holder's flock and its details).
    """
    code = textwrap.dedent(
        f"""
        import fcntl, os, sys, time
        fd = os.open({str(lock)!r}, os.O_RDWR | os.O_CREAT, 0o644)
        fcntl.flock(fd, fcntl.LOCK_EX)
        if {delay!r}:
            print("ready", flush=True)
            time.sleep({delay!r})
        os.write(fd, {info.encode()!r})
        if not {delay!r}:
            print("ready", flush=True)
        time.sleep(120)
        """
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    return p


def test_lock_held_by_an_orphan_of_a_dead_holder_is_broken(tmp_path, monkeypatch, capsys):
    """The holder died but a child it forked still holds the flock: its pid names the dead."""
    holder = _hold(tmp_path / "d.nc.lock", _holder_info(_dead_pid()))
    try:
        monkeypatch.chdir(tmp_path)
        code, _out, err = run(SMALL, capsys)
        assert code == 0, err
        assert sorted(os.listdir(tmp_path)) == ["d.nc"]
    finally:
        holder.kill()
        holder.wait()


def test_lock_of_a_live_holder_on_another_host_is_respected(tmp_path, monkeypatch, capsys):
    holder = _hold(tmp_path / "d.nc.lock", _holder_info(4242, host="elsewhere"))
    try:
        monkeypatch.chdir(tmp_path)
        code, _out, err = run(SMALL, capsys)
        assert code == 2, err
        assert "being written by pid 4242 on elsewhere (wetgranular diagram" in err
        assert sorted(os.listdir(tmp_path)) == ["d.nc.lock"]
    finally:
        holder.kill()
        holder.wait()


def test_a_holder_refused_before_it_wrote_its_details_is_still_named(
    tmp_path, monkeypatch, capsys
):
    """Regression (flaky under load): a second writer refused between the holder's flock and
    its details read an empty lock file and said "another process" instead of the pid."""
    holder = _hold(tmp_path / "d.nc.lock", _holder_info(4243, host="elsewhere"), delay=0.2)
    try:
        monkeypatch.chdir(tmp_path)
        code, _out, err = run(SMALL, capsys)
        assert code == 2, err
        assert "being written by pid 4243 on elsewhere (wetgranular diagram" in err
    finally:
        holder.kill()
        holder.wait()


def test_lock_of_a_live_holder_here_is_respected_even_without_its_details(
    tmp_path, monkeypatch, capsys
):
    holder = _hold(tmp_path / "d.nc.lock", "")
    try:
        monkeypatch.chdir(tmp_path)
        code, _out, err = run(SMALL, capsys)
        assert code == 2, err
        assert "it is being written by another process; wait or remove 'd.nc.lock'" in err
    finally:
        holder.kill()
        holder.wait()


# ------------------------------------------------------------------------------ never left
ENDINGS = [
    ("diagram-nc-ok", SMALL, 0),
    ("diagram-zarr-ok", [*SMALL[:-3], "--out", "d.zarr", "--figure", "d.png"], 0),
    ("trajectory-ok", ["trajectory", "--f", "60", "--gamma", "5", "--csv", "t.csv"], 0),
    (
        "bifurcation-ok",
        ["bifurcation", "--f", "60", "--gamma", "5:6:1", "--nc", "b.nc", "--csv", "b.csv"],
        0,
    ),
    ("diagram-error-after-lock", [*SMALL, "--workers", "0"], 2),
    ("diagram-resume-without-a-store", [*SMALL, "--resume", "--figure", "p.png"], 0),
    (
        "design-error-after-lock",
        [*DESIGN, "--vary", "mass=90g:100g:2", "--out", "des", "--f", "0:150:50"],
        2,
    ),
    (
        "trajectory-error-after-lock",
        ["trajectory", "--f", "60", "--gamma", "x", "--csv", "t.csv"],
        2,
    ),
]


@pytest.mark.parametrize(("argv", "code"), [e[1:] for e in ENDINGS], ids=[e[0] for e in ENDINGS])
def test_no_lock_file_is_left_behind(tmp_path, monkeypatch, capsys, argv, code):
    (tmp_path / "dir").mkdir()
    monkeypatch.chdir(tmp_path)
    got, _out, err = run(argv, capsys)
    assert got == code, err
    assert _locks(tmp_path) == []
    assert _io.held_locks() == []


# ------------------------------------------------------------------------------ the helpers
def test_locks_nest_and_the_file_goes_with_the_outer_block(tmp_path):
    out = tmp_path / "a.csv"
    with _io.locked_outputs():
        _io.check_output(out, "csv")
        with _io.locked_outputs():
            _io.write_text(out, "x\n", name="csv")  # takes the same lock again
        assert (tmp_path / "a.csv.lock").exists()
        info = json.loads((tmp_path / "a.csv.lock").read_text())
        assert info["pid"] == os.getpid()
        assert info["host"] == socket.gethostname()
    assert sorted(os.listdir(tmp_path)) == ["a.csv"]


def test_nothing_is_locked_outside_a_run(tmp_path):
    _io.check_output(tmp_path / "a.csv", "csv")
    assert os.listdir(tmp_path) == []
    assert _io.held_locks() == []


def test_files_inside_a_locked_folder_need_no_lock_of_their_own(tmp_path):
    with _io.locked_outputs():
        _io.check_output(tmp_path / "run", "out", folder=True)
        (tmp_path / "run").mkdir()
        with _io.atomic_path(tmp_path / "run" / "a.csv") as tmp:
            tmp.write_text("x")
            assert os.listdir(tmp_path / "run") == [tmp.name]
        assert sorted(os.listdir(tmp_path)) == ["run", "run.lock"]
    assert sorted(os.listdir(tmp_path)) == ["run"]


def test_long_output_names_get_a_short_lock_name(tmp_path):
    out = tmp_path / ("x" * 250 + ".nc")
    with _io.locked_outputs():
        _io.check_output(out)
        (lock,) = _io.held_locks()
        assert len(lock.name) < 100
        assert lock.exists()
    assert not lock.exists()


def test_all_or_nothing_renames_every_output_at_the_end(tmp_path):
    with _io.all_or_nothing():
        _io.write_text(tmp_path / "a.csv", "a")
        _io.write_text(tmp_path / "b.csv", "b")
        assert not (tmp_path / "a.csv").exists()
    assert sorted(os.listdir(tmp_path)) == ["a.csv", "b.csv"]


def test_all_or_nothing_removes_every_temporary_on_failure(tmp_path):
    keep = tmp_path / "store"
    keep.mkdir()

    def command():
        with _io.all_or_nothing():
            _io.write_text(tmp_path / "a.csv", "a")
            _io.make_folder(tmp_path / "new" / "sub")
            _io.commit(keep, tmp_path / "final.zarr", keep=True)  # a checkpoint: kept
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        command()
    assert sorted(os.listdir(tmp_path)) == ["store"]
