"""Issue 26, class 3: a full disk.

Three tables.  A disk that is already full (``shutil.disk_usage`` faked): every writer is
refused before computing.  Outputs estimated larger than the free space: refused before
computing, with the estimate.  A disk that fills while writing (``ENOSPC``, or a library's
bare ``OSError`` while the disk is full, injected into the writer): one line ``no space left
on DEVICE for NAME='PATH' (N MB needed)``, exit 2, what the run wrote removed (temporary
files, the other outputs of the command, a diagram's checkpoint), the workspace as it was.
"""

import collections
import errno
import os

import numpy as np
import pytest

from .test_bad_outputs import FOLDERS, WRITERS, _fill, _ids

Usage = collections.namedtuple("Usage", "total used free")


class FakeDisk:
    """``shutil.disk_usage`` of a disk with ``free`` bytes (``fill()``: none left)."""

    def __init__(self, free):
        self.free = free

    def __call__(self, path):
        return Usage(1 << 40, (1 << 40) - self.free, self.free)

    def fill(self):
        self.free = 0


@pytest.fixture
def disk(ws, monkeypatch):
    import shutil

    d = FakeDisk(1 << 40)
    monkeypatch.setattr(shutil, "disk_usage", d)
    return d


# ------------------------------------------------------------------ a disk that is full
@pytest.mark.parametrize(("argv", "name", "sfx"), WRITERS, ids=_ids(WRITERS))
def test_class3_full_disk_refuses_every_writer(refused, disk, argv, name, sfx):
    disk.free = 100_000
    line = refused(_fill(argv, f"new{sfx}"), name)
    assert "no space left on" in line


@pytest.mark.parametrize(("argv", "name"), FOLDERS, ids=_ids(FOLDERS))
def test_class3_full_disk_refuses_every_folder_writer(refused, disk, argv, name):
    disk.free = 100_000
    assert "no space left on" in refused(_fill(argv, "newfolder"), name)


LATTICE = ["lattice", "--f", "60", "--gamma", "5"]
DESIGN = ["design", "--period", "2", "--vary", "mass=40g:200g:2", "--f", "10:150:28"]
DESIGN += ["--gamma", "1:30:1"]


@pytest.mark.parametrize(
    ("argv", "name"),
    [
        ([*LATTICE, "--size", "16", "--cycles", "5", "--out", "L"], "out"),
        ([*DESIGN, "--out", "D"], "out"),
    ],
    ids=["lattice", "design"],
)
def test_class3_full_disk_refuses_lattice_and_design(refused, disk, argv, name):
    disk.free = 100_000
    assert "no space left on" in refused(argv, name)


# ------------------------------------------------------------------ estimated too large
BIG = [  # (command line, option, free bytes): each output's estimate exceeds the free space
    (["bifurcation", "--gamma", "6:30:0.01", "--impacts", "5000", "--csv", "b.csv"], "csv", 1e8),
    (["bifurcation", "--gamma", "6:30:0.01", "--impacts", "5000", "--nc", "b.nc"], "nc", 1e8),
    (["diagram", "--out", "d.nc"], "out", 2e6),
    ([*LATTICE, "--size", "128", "--cycles", "1000", "--out", "L"], "out", 1e8),
    (["synth", "stack", "--size", "256", "--cycles", "200", "--out", "s.npy"], "out", 1e8),
    (["synth", "observations", "--step", "0.0001", "--out", "o.csv"], "out", 1e8),
    (
        ["mobility", "in/stack.npy", "--bead-px", "4", "--frames-per-cycle", "2", "--per-cycle"]
        + ["--npy", "m.npy"],
        "npy",
        1000,
    ),
]


@pytest.mark.timeout(600)
@pytest.mark.parametrize(("argv", "name", "free"), BIG, ids=_ids(BIG))
def test_class3_output_larger_than_the_free_space(refused, disk, argv, name, free):
    disk.free = int(free)
    line = refused(argv, name)
    assert "no space left on" in line
    assert "MB needed" in line


# ------------------------------------------------------------------ a disk that fills
def _enospc(*_a, **_k):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def _half_written_then_enospc(path_arg):
    """A writer that puts some bytes into its file, then finds the disk full."""

    def write(*args, **kwargs):
        path = args[path_arg] if len(args) > path_arg else kwargs.get("path")
        with open(path, "wb") as fh:
            fh.write(b"\0" * 4096)
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    return write


def _bare_oserror_filling(disk):
    """A library writer whose error says only ``OSError`` (HDF5, TIFF) while the disk fills."""

    def write(*args, **kwargs):
        disk.fill()
        raise OSError("Can't write data")

    return write


def test_class3_bifurcation_nc_enospc_removes_every_output(refused, disk, monkeypatch):
    import xarray as xr

    monkeypatch.setattr(xr.Dataset, "to_netcdf", _half_written_then_enospc(1))
    argv = ["bifurcation", "--gamma", "6:8:1", "--impacts", "20", "--no-locate"]
    line = refused([*argv, "--csv", "b.csv", "--nc", "b.nc", "--out", "b.png"], "nc")
    assert line.startswith("error: no space left on ")
    assert "MB needed" in line


def test_class3_bifurcation_hdf5_bare_oserror_on_a_full_disk(refused, disk, monkeypatch):
    import xarray as xr

    monkeypatch.setattr(xr.Dataset, "to_netcdf", _bare_oserror_filling(disk))
    argv = ["bifurcation", "--gamma", "6:8:1", "--impacts", "20", "--no-locate", "--nc", "b.nc"]
    assert "no space left on" in refused(argv, "nc")


def test_class3_mobility_npy_never_writes_through_a_map_onto_a_full_disk(
    refused, disk, monkeypatch
):
    monkeypatch.setattr(os, "posix_fallocate", _enospc)
    argv = ["mobility", "in/stack.npy", "--bead-px", "4", "--frames-per-cycle", "2"]
    assert "no space left on" in refused([*argv, "--per-cycle", "--npy", "m.npy"], "npy")


def test_class3_mobility_npy_reserves_its_blocks(ws, cli, monkeypatch):
    calls = []
    real = os.posix_fallocate
    monkeypatch.setattr(os, "posix_fallocate", lambda fd, o, n: calls.append(n) or real(fd, o, n))
    argv = ["mobility", "in/stack.npy", "--bead-px", "4", "--frames-per-cycle", "2"]
    code, _out, err = cli([*argv, "--per-cycle", "--npy", "m.npy"])
    assert code == 0, err
    assert calls
    assert calls[0] == os.path.getsize(ws / "m.npy")


def test_class3_lattice_bare_oserror_says_no_space(refused, disk, monkeypatch):
    from wetgranular.patterns import io as pio

    monkeypatch.setattr(pio, "write_tiff_stack", _bare_oserror_filling(disk))
    argv = [*LATTICE, "--size", "16", "--cycles", "5", "--out", "L", "--quiet"]
    line = refused(argv, "out")
    assert "no space left on" in line


def test_class3_synth_stack_bare_oserror_says_no_space(refused, disk, monkeypatch):
    import tifffile

    monkeypatch.setattr(tifffile, "imwrite", _bare_oserror_filling(disk))
    assert "no space left on" in refused(["synth", "stack", "--out", "s.tif"], "out")


def test_class3_synth_observations_enospc(refused, disk, monkeypatch):
    from wetgranular.experiment import observations

    monkeypatch.setattr(observations, "_write_rows", _enospc, raising=False)
    import builtins

    real_open = builtins.open

    def full_open(file, mode="r", *a, **k):
        fh = real_open(file, mode, *a, **k)
        if "w" in mode and "wgtmp" in str(file):
            fh.close()
            _enospc()
        return fh

    monkeypatch.setattr(builtins, "open", full_open)
    assert "no space left on" in refused(["synth", "observations", "--out", "o.csv"], "out")


@pytest.mark.parametrize("where", ["block", "final"])
def test_class3_diagram_removes_its_checkpoint_on_a_full_disk(refused, disk, monkeypatch, where):
    if where == "block":
        from wetgranular.sweep.store import SweepStore

        monkeypatch.setattr(SweepStore, "write_block", _enospc)
    else:
        import xarray as xr

        monkeypatch.setattr(xr.Dataset, "to_netcdf", _half_written_then_enospc(1))
    line = refused(["diagram", "--f", "60:61:1", "--gamma", "5:7:1", "--out", "d.nc"], "out")
    assert "no space left on" in line


def test_class3_no_space_message_names_device_path_and_size(tmp_path):
    from wetgranular.base import io as _io

    _io.forget_sizes()
    _io.check_space([("out", tmp_path / "x.nc", 12.5e6, "x.nc")])
    msg = _io.no_space_message(tmp_path / "x.nc", "out", "x.nc")
    assert msg.startswith("no space left on ")
    assert msg.endswith("for out='x.nc' (12.5 MB needed)")
    err = _io.no_space_error(OSError(errno.ENOSPC, "full", str(tmp_path / ".x.nc.wgtmp-1-ab.nc")))
    assert "out='x.nc'" in str(err)
    _io.forget_sizes()
    np.testing.assert_equal(_io.expected_size(tmp_path / "x.nc"), _io.DEFAULT_OUTPUT_BYTES)
