"""Issue 10, class 11: what failed or killed sweeps leave behind is cleaned up, by the
failing run itself or by the next run (with or without --resume)."""

import os
import subprocess
import sys

import numpy as np
import pytest

import wetgranular as wg
import wetgranular.sweep.diagram as sw

F = np.array([40.0, 50.0, 60.0])
G = np.array([0.0, 3.0, 6.0])


def _dead_pid():
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_resume_removes_temporaries_of_a_killed_write(tmp_path, suffix):
    out = tmp_path / f"d{suffix}"
    pid = _dead_pid()
    stale = tmp_path / f".d{suffix}.wgtmp-{pid}-abcd{suffix}"
    if suffix == ".zarr":
        stale.mkdir()
        (stale / "junk").write_bytes(b"x" * 1000)
    else:
        stale.write_bytes(b"\x89HDF half a file")
    ds = wg.diagram(wg.preset("A"), F, G, out=out, resume=True, progress=False, block_cells=3)
    assert ds["state"].shape == (3, 3)
    assert sorted(os.listdir(tmp_path)) == [out.name]


def test_failed_sweep_with_no_block_done_leaves_nothing(tmp_path, monkeypatch):
    def boom(*a, **k):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(sw, "compute_block", boom)
    with pytest.raises(RuntimeError):
        wg.diagram(wg.preset("A"), F, G, out=tmp_path / "d.nc", progress=False)
    assert os.listdir(tmp_path) == []


def test_interrupted_sweep_keeps_its_blocks_for_resume(tmp_path, monkeypatch):
    real = sw.compute_block
    calls = []

    def second_fails(*a, **k):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(sw, "compute_block", second_fails)
    out = tmp_path / "d.zarr"
    with pytest.raises(KeyboardInterrupt):
        wg.diagram(wg.preset("A"), F, G, out=out, progress=False, block_cells=3)
    assert os.listdir(tmp_path) == [".d.zarr.partial"]
    monkeypatch.setattr(sw, "compute_block", real)
    ds = wg.diagram(wg.preset("A"), F, G, out=out, resume=True, progress=False, block_cells=3)
    ref = wg.diagram(wg.preset("A"), F, G, progress=False)
    assert (ds["state"].values == ref["state"].values).all()
    assert os.listdir(tmp_path) == ["d.zarr"]


def test_failed_reproduce_leaves_no_empty_folder(tmp_path, monkeypatch):
    from wetgranular.apps import reproduce as rp

    def boom(*a, **k):
        raise RuntimeError("no")

    monkeypatch.setattr(rp, "_reproduce", boom)
    with pytest.raises(RuntimeError):
        rp.reproduce(tmp_path / "rep", f_step=50, gamma_step=10, progress=False)
    assert os.listdir(tmp_path) == []
