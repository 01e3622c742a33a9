"""CLI of the drive (issue 12): --drive on every model command, phase diagrams, bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
import xarray as xr

from .conftest import run as run_in_process


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "wetgranular", *args], capture_output=True, text=True, cwd=cwd
    )


def test_point_json_carries_gamma_fundamental():
    """A subprocess: ``python -m wetgranular point`` runs this cheap point interpreted."""
    out = run("point", "--f", "60", "--gamma", "20", "--drive", "1/2:0.2:0", "--json")
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert d["gamma"] == 20.0
    assert d["gamma_fundamental"] == pytest.approx(20.0 / 1.035510220065434, rel=1e-6)
    assert d["attractor_period"] % 2 == 0  # the drive period is two cycles


def test_phase_diagram_from_the_cli(tmp_path, cli):
    """In-process (the cli fixture): the phase diagram's kernels are loaded once per session."""
    nc = tmp_path / "ph.nc"
    png = tmp_path / "ph.png"
    code, _out, err = cli(
        [
            "diagram",
            "--f",
            "60",
            "--drive",
            "1/2:0.2:PHI",
            "--phase",
            "0:180:90",
            "--gamma",
            "8:20:4",
            "--out",
            str(nc),
            "--figure",
            str(png),
            "--quiet",
        ]
    )
    assert code == 0, err
    ds = xr.open_dataset(nc, engine="h5netcdf")
    assert ds["state"].dims == ("phase", "gamma")
    assert list(ds["phase"].values) == [0.0, 90.0, 180.0]
    assert ds.attrs["drive"] == "1/2:0.2:PHI"
    ds.close()
    assert png.stat().st_size > 1000


BAD_DRIVE = [
    (["point", "--f", "60", "--gamma", "20", "--drive", "1/7:0.2:0"], "drive"),
    (["point", "--f", "60", "--gamma", "20", "--drive", "2:12:0"], "drive"),
    (["point", "--f", "60", "--gamma", "20", "--drive", "2:0.2"], "drive"),
    (["point", "--f", "60", "--gamma", "20", "--drive", "2:0.2:3kg"], "drive"),
    (["point", "--f", "60", "--gamma", "20", "--drive", "1/2:0.2:PHI"], "drive"),
    (["diagram", "--f", "60", "--gamma", "8:20:4", "--drive", "1/2:0.2:PHI"], "phase"),
    (
        [
            "diagram",
            "--f",
            "50:60:10",
            "--gamma",
            "8:20:4",
            "--drive",
            "1/2:0.2:PHI",
            "--phase",
            "0:90:45",
        ],
        "f",
    ),
    (
        [
            "diagram",
            "--f",
            "60",
            "--gamma",
            "8:20:4",
            "--drive",
            "1/2:0.2:PHI",
            "--phase",
            "90:0:45deg",
        ],
        "phase",
    ),
    (["diagram", "--f", "60", "--gamma", "8:20:4", "--phase", "0:90:45"], "phase"),
]


@pytest.mark.parametrize(("args", "name"), BAD_DRIVE)
def test_bad_drive_input_is_one_line_exit_2(args, name, tmp_path, monkeypatch, capsys):
    """The first row runs ``python -m wetgranular`` (the real exit code), the others in-process."""
    if args == BAD_DRIVE[0][0]:
        out = run(*args, cwd=tmp_path)
        code, err = out.returncode, out.stderr
    else:
        monkeypatch.chdir(tmp_path)
        code, _out, err = run_in_process(args, capsys)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert "Traceback" not in err
    assert f"{name}=" in lines[0]
    assert list(tmp_path.iterdir()) == []
