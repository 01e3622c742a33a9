"""The one sweep runner (issue 24): resume, Ctrl-C, local == Dask, and every caller on it.

The Dask half runs on a LocalCluster of 2 single-threaded worker processes on loopback; the
basins / continuation / observables sweeps (which refused ``--scheduler`` before, issue 27)
must give the same dataset there as locally, also when their blocks are cut into parts.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
import xarray as xr

import wetgranular as wg
from wetgranular.base.io import drop_note, resumable_note
from wetgranular.sweep import distributed as wgd
from wetgranular.sweep.runner import JsonStore, MemoryStore, Task, run

pytestmark = pytest.mark.timeout(600)


def square(x: int) -> dict:
    return {"x": x, "y": x * x}


class Failing:
    """compute() that raises ``exc`` at the given key (a simulated failure)."""

    def __init__(self, at: int, exc: BaseException):
        self.at, self.exc, self.calls = at, exc, []

    def __call__(self, x: int) -> dict:
        self.calls.append(x)
        if x == self.at:
            raise self.exc
        return square(x)


TASKS = [Task(k, (k,), size=10) for k in range(5)]


def test_run_computes_every_task_and_reports_progress():
    store, seen = MemoryStore(), []
    rep = run(square, TASKS, store, progress=False, callback=lambda d, t: seen.append((d, t)))
    assert store.results == {k: square(k) for k in range(5)}
    assert seen == [(10 * (i + 1), 50) for i in range(5)]
    assert (rep.total, rep.skipped, rep.computed, rep.units_done) == (5, 0, 5, 50)


def test_resume_after_a_failure_keeps_the_finished_blocks(tmp_path):
    folder = tmp_path / "parts"
    store = JsonStore(folder, "sig", total=5, what="blocks", remove=[folder])
    boom = Failing(3, RuntimeError("disk on fire"))
    with pytest.raises(RuntimeError, match="disk on fire"):
        run(boom, TASKS, store, progress=False)
    assert store.done() == {0, 1, 2}
    assert sorted(p.name for p in folder.glob("set_*.json")) == [
        "set_00000.json",
        "set_00001.json",
        "set_00002.json",
    ]
    drop_note(store._note)
    # the rerun opens the folder again and computes only what is missing
    again = JsonStore(folder, "sig", total=5, what="blocks")
    ok = Failing(-1, RuntimeError())
    rep = run(ok, TASKS, again, progress=False)
    assert ok.calls == [3, 4]
    assert (rep.skipped, rep.computed) == (3, 2)
    assert again.results == {k: square(k) for k in range(5)}
    drop_note(again._note)
    # another signature: the old parts are not reused
    other = JsonStore(folder, "other", total=5)
    assert other.done() == set()
    drop_note(other._note)


@pytest.mark.parametrize("wrapped", [False, True])
def test_interrupt_keeps_the_blocks_and_raises_keyboardinterrupt(tmp_path, wrapped):
    ki = KeyboardInterrupt()
    exc: BaseException = ki
    if wrapped:  # Ctrl-C inside a parallel kernel arrives as a SystemError
        exc = SystemError("kernel returned a result with an exception set")
        exc.__cause__ = ki
    store = JsonStore(tmp_path / "parts", "sig", total=5, what="blocks")
    with pytest.raises(KeyboardInterrupt):
        run(Failing(2, exc), TASKS, store, progress=False)
    assert store.done() == {0, 1}
    # the one line the CLI prints after "interrupted: "
    assert resumable_note() == (
        f"2 of 5 blocks kept in {str(tmp_path / 'parts')!r}, rerun with --resume"
    )
    drop_note(store._note)


def test_a_finished_sweep_like_design_leaves_no_resume_note(tmp_path):
    """Regression: a finished ``design`` left its note, and a later Ctrl-C in the same process
    (in-process command lines: the test suite, notebooks) said "interrupted: 4 of 4 parameter
    sets kept in ..." of that earlier run. Class: every store a finished run() used."""
    assert resumable_note() is None
    store = JsonStore(tmp_path / "parts", "sig", total=5, what="blocks")
    run(square, TASKS, store, progress=False)
    assert store.done() == set(range(5))
    assert resumable_note() is None
    again = JsonStore(tmp_path / "parts", "sig", total=5, what="blocks")  # all skipped
    run(square, TASKS, again, progress=False)
    assert resumable_note() is None


def test_a_failed_first_run_leaves_nothing(tmp_path):
    out = tmp_path / "out"
    store = JsonStore(out / "parts", "sig", total=5, remove=[out, out / "parts"])
    with pytest.raises(RuntimeError):
        run(Failing(0, RuntimeError()), TASKS, store, progress=False)
    assert os.listdir(tmp_path) == []


def test_duplicate_keys_are_refused():
    with pytest.raises(ValueError, match="unique"):
        run(square, [Task(0, (0,)), Task(0, (1,))], MemoryStore(), progress=False)


# --- Dask --------------------------------------------------------------------------------------

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def cluster(dask_cluster):
    return dask_cluster  # the sweep tests' cluster (tests/sweep/conftest.py); none kills it


@pytest.fixture(scope="module")
def client(cluster):
    with distributed.Client(cluster, set_as_default=False) as c:
        yield c


# builtins on the workers: they unpickle anywhere
POW = [Task(k, (k, 2), size=10) for k in range(5)]


def test_local_equals_dask_and_dask_resumes(client):
    local, dask = MemoryStore(), MemoryStore({0: 0, 4: 16})
    run(pow, POW, local, progress=False)
    rep = run(pow, POW, dask, scheduler=client, progress=False)
    assert dask.results == local.results == {k: k * k for k in range(5)}
    assert (rep.skipped, rep.computed, rep.dask.tasks) == (2, 3, 3)


def test_dask_failure_keeps_the_finished_blocks(client):
    import math

    tasks = [Task(k, (float(k if k != 3 else -1),)) for k in range(5)]
    store = MemoryStore()
    with pytest.raises(ValueError, match="math domain"):  # math.sqrt(-1)
        run(math.sqrt, tasks, store, scheduler=client, retries=0, progress=False)
    assert 3 not in store.done()
    assert all(store.results[k] == math.sqrt(k) for k in store.done())


P = wg.preset("A")
F = np.arange(40.0, 70.001, 5.0)  # 7 frequencies
G = np.arange(4.0, 28.001, 2.0)  # 13 Gamma values

ORBIT_CASES = {
    "basins": dict(basins=6),
    "continuation-both": dict(continuation="both"),
    "continuation-f": dict(continuation="down", continuation_axis="f"),
    "observables": dict(observables=True),
}


@pytest.mark.parametrize("case", list(ORBIT_CASES))
def test_orbit_sweeps_on_dask_equal_local(client, monkeypatch, case):
    kw = ORBIT_CASES[case]
    ref = wg.diagram(P, F, G, progress=False, block_cells=3 * G.size, **kw)
    ds = wg.diagram(P, F, G, progress=False, block_cells=3 * G.size, scheduler=client, **kw)
    xr.testing.assert_identical(ds, ref)
    # blocks cut into parts (rows; Gamma columns for lines along f): still whole lines
    monkeypatch.setattr(wgd, "MIN_TASK_CELLS", 8)
    cut = wg.diagram(P, F, G, progress=False, block_cells=3 * G.size, scheduler=client, **kw)
    xr.testing.assert_identical(cut, ref)


def test_cli_continuation_with_scheduler_equals_local(cluster, tmp_path):
    from wetgranular.cli import main

    args = ["diagram", "--preset", "A", "--f", "40:60:5", "--gamma", "4:20:2", "--quiet"]
    args += ["--continuation", "both", "--observables", "all"]
    with pytest.raises(SystemExit) as exc:
        main(args + ["--out", str(tmp_path / "local.nc")])
    assert exc.value.code in (0, None)
    with pytest.raises(SystemExit) as exc:
        main(args + ["--out", str(tmp_path / "dask.nc"), "--scheduler", cluster.scheduler_address])
    assert exc.value.code in (0, None)
    from wetgranular.sweep.diagram import read_dataset

    xr.testing.assert_identical(
        read_dataset(tmp_path / "dask.nc"), read_dataset(tmp_path / "local.nc")
    )


def test_phase_diagram_on_dask_equals_local(client):
    from wetgranular.sweep.phase import phase_diagram

    p = wg.preset("A", drive="1/2:0.2:0")
    ph, g = np.arange(0.0, 360.0, 60.0), np.arange(5.0, 25.0, 2.5)
    ref = phase_diagram(p, 60.0, ph, g, progress=False)
    ds = phase_diagram(p, 60.0, ph, g, progress=False, scheduler=client)
    xr.testing.assert_identical(ds, ref)


def test_design_on_dask_equals_local(client):
    from wetgranular.apps.design import design

    kw = dict(orbit_class="I", nf=6, ngamma=31, progress=False)
    ref = design(P, 2, {"mass": [0.1, 0.12, 0.14]}, **kw)
    got = design(P, 2, {"mass": [0.1, 0.12, 0.14]}, scheduler=client, **kw)
    assert got.rows == ref.rows


def test_lattice_gamma_sweep_on_dask_equals_local(client):
    from wetgranular.lattice.params import LatticeParams
    from wetgranular.lattice.sweep import gamma_sweep

    kw = dict(lattice=LatticeParams(size=12), cycles=12)
    ref = gamma_sweep(P, 60.0, [10.0, 14.0], **kw)
    got = gamma_sweep(P, 60.0, [10.0, 14.0], scheduler=client, **kw)
    for a, b in zip(ref, got, strict=True):
        a.pop("wall_time_s"), b.pop("wall_time_s")
        assert repr(a) == repr(b)  # repr: NaN fields compare equal


def test_dem_compare_runs_its_points_on_the_runner(tmp_path, monkeypatch):
    """Without Yade: the DEM task and the model row are stand-ins; order and progress kept."""
    from wetgranular.dem import compare as dc
    from wetgranular.dem import run as _run  # noqa: F401 - imported before the patch below
    from wetgranular.dem import runner as dr

    # wetgranular.dem.run binds find_yade at import: imported first inside compare() while
    # the fake is in place, it would keep the fake after the test (later Yade runs failed
    # with "'str' object has no attribute 'libdir'")
    monkeypatch.setattr(dr, "find_yade", lambda *a, **k: "yade")
    monkeypatch.setattr(dc, "_task", lambda pd, f, g, folder, cfg, timeout=None: {"f": f, "g": g})

    def row(p, f, g, s, c, n, e=None):
        base = dict.fromkeys(dc.TABLE_COLUMNS)
        return {**base, "f": f, "gamma": g, "period_agrees": 1, "class_agrees": 1, "dem": s}

    monkeypatch.setattr(dc, "summary_row", row)
    seen = []
    pts = [(40.0, 10.0), (60.0, 17.0), (80.0, 20.0)]
    rows = dc.compare(
        P, pts, tmp_path / "cmp", figures=False, callback=lambda d, t: seen.append((d, t))
    )
    assert [(r["f"], r["gamma"]) for r in rows] == pts
    assert [(r["dem"]["f"], r["dem"]["g"]) for r in rows] == pts
    assert seen == [(1, 3), (2, 3), (3, 3)]


def test_cli_phase_diagram_with_scheduler_equals_local(cluster, tmp_path):
    from wetgranular.cli import main

    args = ["diagram", "--preset", "A", "--f", "60", "--drive", "1/2:0.2:PHI", "--quiet"]
    args += ["--phase", "0:270:90", "--gamma", "6:12:2"]
    for name, extra in (("local", []), ("dask", ["--scheduler", cluster.scheduler_address])):
        with pytest.raises(SystemExit) as exc:
            main(args + extra + ["--out", str(tmp_path / f"{name}.nc")])
        assert exc.value.code in (0, None)
    a = xr.open_dataset(tmp_path / "local.nc", engine="h5netcdf").load()
    b = xr.open_dataset(tmp_path / "dask.nc", engine="h5netcdf").load()
    xr.testing.assert_identical(a, b)
