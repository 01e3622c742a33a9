"""Fixtures of the hostile-input tables (issue 10): a workspace, snapshots, a runner.

A *workspace* is a folder holding small valid inputs of every command (observations, a stack,
traces, a diagram, observed edges), an existing directory, a FIFO, a character device and a
socket under names with every output suffix, and a plain file that must survive.  A test runs
one command line in it and checks the contract of docs/io.md: exit code 2, exactly one stderr
line ``error: NAME=...`` naming the parameter, no traceback, every pre-existing file
byte-identical and no new file, folder or temporary left behind.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import re
import shutil
import socket
import stat
from pathlib import Path

import numpy as np
import pytest

from wetgranular.cli import main

SUFFIXES = (".png", ".csv", ".nc", ".npy", ".toml", ".tif", ".zarr", ".json")


def run(argv, capsys):
    """Run the CLI in-process; return (exit code, stdout, stderr)."""
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def _build_inputs(folder: Path) -> None:
    import wetgranular as wg
    from wetgranular.experiment import (
        synthetic_accel_trace,
        synthetic_observations,
        synthetic_stack,
        write_observations,
    )
    from wetgranular.sweep.diagram import diagram

    folder.mkdir()
    write_observations(synthetic_observations(rng=0), folder / "obs.csv")
    s = synthetic_stack((32, 32), cycles=6, frames_per_cycle=2, period=2, bead_px=4, rng=0)
    np.save(folder / "stack.npy", s.frames)
    np.save(folder / "stack2.npy", s.frames[::-1].copy())
    for i, g in enumerate((10.0, 12.0)):
        t, a = synthetic_accel_trace(60.0, g, duration=0.1, rng=i)
        with open(folder / f"trace{i}.csv", "w") as fh:
            fh.write("t_s,a_m_s2\n")
            np.savetxt(fh, np.column_stack([t, a]), delimiter=",", fmt="%.9g")
    diagram(wg.preset("A"), [40.0, 60.0], [0.0, 2.0, 4.0], out=folder / "diag.nc", progress=False)
    (folder / "edges.csv").write_text(
        "f_Hz,gamma,periodicity,edge\n40,8.5,1,upper\n80,8.6,1,upper\n"
    )
    (folder / "init.npy").write_bytes(b"")
    np.save(folder / "init.npy", np.zeros((16, 16), complex))


@pytest.fixture(scope="session")
def inputs_template(tmp_path_factory):
    folder = tmp_path_factory.mktemp("hostile") / "in"
    _build_inputs(folder)
    return folder


def _specials(ws: Path) -> None:
    for sfx in SUFFIXES:
        os.mkfifo(ws / f"fifo{sfx}")
        if os.geteuid() == 0:  # a clone of /dev/full (char device 1:7), only root may make one
            os.mknod(ws / f"dev{sfx}", stat.S_IFCHR | 0o666, os.makedev(1, 7))
        else:
            os.mkfifo(ws / f"dev{sfx}")
        with contextlib.suppress(OSError):
            s = socket.socket(socket.AF_UNIX)
            s.bind(str(ws / f"sock{sfx}"))
            s.close()
        (ws / f"dir{sfx}").mkdir()
        (ws / f"dir{sfx}" / "inside.txt").write_text("keep me\n")


@pytest.fixture
def ws(tmp_path, inputs_template, monkeypatch):
    """A workspace folder (the current directory during the test)."""
    shutil.copytree(inputs_template, tmp_path / "in")
    (tmp_path / "keep.txt").write_text("precious\n")
    _specials(tmp_path)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def snapshot(root: Path) -> dict[str, tuple]:
    """Every entry under ``root``: kind, mode and content hash of regular files."""
    out = {}
    for dirpath, dirs, files in os.walk(root):
        for name in dirs + files:
            p = Path(dirpath) / name
            st = os.lstat(p)
            rel = str(p.relative_to(root))
            if stat.S_ISREG(st.st_mode):
                out[rel] = ("file", st.st_mode, hashlib.sha1(p.read_bytes()).hexdigest())
            else:
                out[rel] = (stat.S_IFMT(st.st_mode), st.st_mode)
    return out


#: A progress line of wetgranular.base.io.progress_bar (stderr not a terminal).
PROGRESS_LINE = re.compile(r"^[\w -]+: \d+/\d+ .*\(\d+ %\)")


def assert_refused(argv, name, ws, capsys, code=2):
    """Run ``argv`` in the workspace and check the bad-input contract for parameter ``name``."""
    from wetgranular.cli._common import modern_argv

    before = snapshot(ws)
    got, out, err = run(modern_argv(argv), capsys)
    # progress lines (``diagram: 6/6 cells (100 %), 0.0 s``, stderr not a terminal) are not
    # messages: a run refused after computing (a full disk) shows them before its one line
    lines = [x for x in err.splitlines() if x.strip() and not PROGRESS_LINE.match(x)]
    assert got == code, (argv, got, err)
    assert len(lines) == 1, (argv, err)
    assert lines[0].startswith("error: "), err
    assert "Traceback" not in err
    named = (f"{name}=", f"--{name.replace('_', '-')}", f"{name}:", f"{name} line")
    assert any(n in lines[0] for n in named), (name, err)
    after = snapshot(ws)
    assert after == before, {
        "new or changed": sorted(k for k in after if after[k] != before.get(k)),
        "lost": sorted(k for k in before if k not in after),
    }
    return lines[0]


@pytest.fixture
def refused(ws, capsys):
    """``refused(argv, name)`` runs a command line and checks the bad-input contract."""

    def check(argv, name, code=2):
        return assert_refused(argv, name, ws, capsys, code=code)

    return check


@pytest.fixture
def cli(capsys):
    """``cli(argv)`` runs a command line; returns (exit code, stdout, stderr)."""
    return lambda argv: run(argv, capsys)
