"""The Dask backend of diagram(): a real LocalCluster of worker processes on loopback.

Results must be identical to the local (numba threads) backend, also after a worker process
is SIGKILLed mid-sweep and after the client process is SIGKILLed and the sweep resumed; a
scheduler address nobody answers gives a one-line InputError within the timeout (exit code 2
from the CLI).
"""

import os
import signal
import socket
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
import xarray as xr

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.sweep import distributed as wgd
from wetgranular.sweep.diagram import read_dataset

distributed = pytest.importorskip("distributed")

pytestmark = pytest.mark.timeout(300)

F = np.arange(40.0, 80.001, 2.0)  # 21 frequencies (Hz)
G = np.arange(6.0, 30.001, 0.5)  # 49 Gamma values
BLOCK = 2 * G.size  # two frequencies per block: 11 blocks


@pytest.fixture(scope="module")
def params():
    return wg.preset("A")


@pytest.fixture(scope="module")
def client(dask_cluster):
    # the sweep tests' cluster (tests/sweep/conftest.py): the tests that kill a worker start
    # their own
    with distributed.Client(dask_cluster, set_as_default=False) as c:
        yield c


@pytest.fixture(scope="module")
def reference(params):
    return wg.diagram(params, F, G, block_cells=BLOCK, progress=False)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_params_pickle(params):
    import pickle

    assert pickle.loads(pickle.dumps(params)) == params


def test_identical_to_local_backend(params, client, reference):
    calls = []
    ds = wg.diagram(
        params,
        F,
        G,
        block_cells=BLOCK,
        scheduler=client,
        progress=False,
        callback=lambda done, total: calls.append((done, total)),
    )
    xr.testing.assert_identical(ds, reference)
    # progress fed by completed tasks: one call per block, monotone, ending at the total
    assert len(calls) == 11
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)
    assert calls[-1] == (F.size * G.size, F.size * G.size)
    assert client.status == "running"  # a client passed in is left open


def test_run_blocks_stats(params, client):
    from wetgranular.sweep.blocks import block_slices

    slices = block_slices(F.size, 2)
    got = {}
    stats = wgd.run_blocks(client, params, F, G, slices, [0, 3, 5], got.__setitem__)
    assert sorted(got) == [0, 3, 5]
    assert got[3]["state"].shape == (2, G.size)
    assert stats.tasks == 3
    assert stats.workers == 2
    assert 0 < stats.compute_s
    assert 0 < stats.wall_s
    empty = wgd.run_blocks(client, params, F, G, slices, [], got.__setitem__)
    assert empty.tasks == 0


def test_few_large_blocks_are_split_into_tasks(params, client):
    # 41 x 601 cells in 2 blocks (28 and 13 rows) on 2 workers: block 0 is cut into 4 tasks
    f = np.arange(40.0, 80.001, 1.0)
    g = np.arange(0.0, 30.001, 0.05)
    ref = wg.diagram(params, f, g, progress=False)
    calls = []
    ds = wg.diagram(
        params,
        f,
        g,
        scheduler=client,
        progress=False,
        callback=lambda done, total: calls.append(done),
    )
    xr.testing.assert_identical(ds, ref)
    assert len(calls) == 2  # the sink still sees whole blocks
    from wetgranular.sweep.blocks import block_slices

    stats = wgd.run_blocks(
        client, params, f, g, block_slices(f.size, 28), [0, 1], lambda i, d: None
    )
    assert stats.tasks == 5


def test_task_splitting_rules():
    assert wgd._parts_per_block(4, 2, 28, 601) == 2  # 4 blocks, 2 workers: 8 tasks
    assert wgd._parts_per_block(8, 2, 28, 601) == 1  # enough blocks: one task each
    assert wgd._parts_per_block(1, 128, 28, 601) == 28 * 601 // wgd.MIN_TASK_CELLS
    assert wgd._parts_per_block(1, 128, 1, 20000) == 1  # rows are never cut
    assert wgd._split_rows(0, 28, 2) == [(0, 14), (14, 28)]
    assert wgd._split_rows(84, 101, 3) == [(84, 90), (90, 95), (95, 101)]
    assert wgd._split_rows(5, 8, 0) == [(5, 8)]
    assert wgd._split_rows(0, 2, 5) == [(0, 1), (1, 2)]


def test_local_scheduler_into_zarr_store(params, tmp_path, reference):
    # the in-memory local run is the reference: a local run into a store equals it exactly
    # (same blocks, same attributes), so it need not be written a second time here
    ref = reference
    ds = wg.diagram(
        params,
        F,
        G,
        block_cells=BLOCK,
        out=tmp_path / "dask.zarr",
        scheduler="local",
        workers=2,
        progress=False,
    )
    xr.testing.assert_identical(ds, ref)
    xr.testing.assert_identical(read_dataset(tmp_path / "dask.zarr"), ref)
    assert not (tmp_path / ".dask.zarr.partial").exists()


def test_worker_killed_mid_sweep(params):
    f = np.arange(40.0, 80.001, 1.0)
    g = np.arange(0.0, 30.001, 0.1)
    ref = wg.diagram(params, f, g, block_cells=g.size, progress=False)
    killed = {}
    with (
        wgd.local_cluster(2) as cluster,
        distributed.Client(cluster, set_as_default=False) as c,
    ):
        pids = c.run(os.getpid)

        def kill_one(done, total):
            if killed:
                return
            busy = {w: keys for w, keys in c.processing().items() if keys}
            assert busy, "no task in flight when the first block arrived"
            victim = sorted(busy)[0]
            killed.update(worker=victim, pid=pids[victim], keys=busy[victim])
            os.kill(pids[victim], signal.SIGKILL)

        ds = wg.diagram(
            params, f, g, block_cells=g.size, scheduler=c, progress=False, callback=kill_one
        )
        assert killed["keys"]  # a task was running on the killed worker: it was recomputed
        c.wait_for_workers(2, timeout=60)  # the nanny replaced the process
        assert killed["pid"] not in c.run(os.getpid).values()
    xr.testing.assert_identical(ds, ref)


CLIENT_SCRIPT = textwrap.dedent(
    """
    import sys, time
    import numpy as np
    import wetgranular as wg

    if __name__ == "__main__":
        wg.diagram(wg.preset("A"), np.arange(40.0, 80.001, 2.0), np.arange(6.0, 30.001, 0.5),
                   block_cells=49, out=sys.argv[1], scheduler=sys.argv[2], progress=False,
                   callback=lambda done, total: time.sleep(0.1))
    """
)


def test_client_killed_mid_sweep_then_resume(params, client, tmp_path):
    # 21 one-frequency blocks; the child sleeps 0.1 s per block, so it is still far from done
    # (>= 1.5 s of blocks left) when the parent, polling every 10 ms, sees the third marker
    f = F
    assert f.size == 21
    nblocks = f.size
    out = tmp_path / "x.zarr"
    done_dir = tmp_path / ".x.zarr.partial" / "done"
    proc = subprocess.Popen(
        [sys.executable, "-c", CLIENT_SCRIPT, str(out), client.scheduler.address],
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and proc.poll() is None:
            if done_dir.is_dir() and len(os.listdir(done_dir)) >= 3:
                break
            time.sleep(0.01)
        assert proc.poll() is None, proc.stderr.read().decode()[-2000:]
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(30)
        proc.stderr.close()
    n_done = len(os.listdir(done_dir))
    assert 3 <= n_done < nblocks
    assert not out.exists()

    calls = []
    ds = wg.diagram(
        params,
        f,
        G,
        block_cells=49,
        out=out,
        resume=True,
        scheduler=client,
        progress=False,
        callback=lambda done, total: calls.append(done),
    )
    assert len(calls) == nblocks - n_done  # only the missing blocks were computed
    # an uninterrupted run in memory is the reference (a run into a store equals it exactly,
    # which test_local_scheduler_into_zarr_store checks)
    ref = wg.diagram(params, f, G, block_cells=49, progress=False)
    xr.testing.assert_identical(ds, ref)
    xr.testing.assert_identical(read_dataset(out), ref)


@pytest.mark.parametrize(
    "value", ["foo", "tcp://127.0.0.1", "http://127.0.0.1:8786", "tcp://127.0.0.1:0", 42]
)
def test_malformed_scheduler(params, value, tmp_path):
    t0 = time.perf_counter()
    with pytest.raises(InputError, match=r"^scheduler=.* is not allowed: 'local', "):
        wg.diagram(params, F, G, scheduler=value, out=tmp_path / "x.zarr")
    assert time.perf_counter() - t0 < 1.0
    assert os.listdir(tmp_path) == []


def test_unreachable_scheduler_default_timeout(params, tmp_path, monkeypatch):
    """Without ``connect_timeout`` the module default is used, and waited out in full.

    The default is read from :data:`CONNECT_TIMEOUT` when the call is made, so the test sets
    it to 0.3 s instead of waiting the real 10 s: a call that ignored the default (a hard-coded
    number, or no timeout at all) would not stop at 0.3 s nor say "within 0.3 s".  That the real
    default is the 10 s the documentation promises is checked in
    :func:`test_documented_default_timeout_is_connect_timeout`.
    """
    monkeypatch.setattr(wgd, "CONNECT_TIMEOUT", 0.3)
    address = f"tcp://127.0.0.1:{_free_port()}"
    t0 = time.perf_counter()
    with pytest.raises(InputError) as err:
        wg.diagram(params, F, G, scheduler=address, out=tmp_path / "x.zarr")
    elapsed = time.perf_counter() - t0
    msg = str(err.value)
    assert msg.startswith(f"scheduler={address!r} is not allowed: no Dask scheduler answered")
    assert "within 0.3 s" in msg
    assert "\n" not in msg
    assert "'local'" in msg
    assert wgd.CONNECT_TIMEOUT <= elapsed < wgd.CONNECT_TIMEOUT + 3
    assert os.listdir(tmp_path) == []  # nothing touched before the scheduler answered


def test_documented_default_timeout_is_connect_timeout():
    """The 10 s promised by ``diagram``'s docstring and ``--connect-timeout`` is the default."""
    import typer.main

    from wetgranular.cli import app

    assert wgd.CONNECT_TIMEOUT == 10.0
    assert f"CONNECT_TIMEOUT`, {wgd.CONNECT_TIMEOUT:g} s)" in " ".join(wg.diagram.__doc__.split())
    diagram = typer.main.get_command(app).commands["diagram"]
    (opt,) = [p for p in diagram.params if "--connect-timeout" in p.opts]
    assert f"answer [{wgd.CONNECT_TIMEOUT:g}]" in opt.help, opt.help


def test_unreachable_scheduler_connect_timeout_option(params):
    from wetgranular.sweep.blocks import block_slices

    address = f"tcp://127.0.0.1:{_free_port()}"
    t0 = time.perf_counter()
    with pytest.raises(InputError, match=r"within 0\.3 s"):
        wgd.run_blocks(
            address,
            params,
            F,
            G,
            block_slices(F.size, 2),
            [0],
            lambda i, d: None,
            connect_timeout=0.3,
        )
    assert time.perf_counter() - t0 < 3


def test_cli_diagram_has_the_scheduler_option():
    """A regression that drops ``--scheduler`` must fail here, not show up as a skip."""
    import typer.main

    from wetgranular.cli import app

    diagram = typer.main.get_command(app).commands["diagram"]
    assert any("--scheduler" in p.opts for p in diagram.params)


def test_cli_unreachable_scheduler_exit_code_2(monkeypatch, capsys):
    from wetgranular.cli import main

    monkeypatch.setattr(wgd, "CONNECT_TIMEOUT", 0.2)
    address = f"tcp://127.0.0.1:{_free_port()}"
    with pytest.raises(SystemExit) as exc:
        main(
            [
                "diagram",
                "--preset",
                "A",
                "--f",
                "40:50:5",
                "--gamma",
                "6:10:1",
                "--scheduler",
                address,
                "--quiet",
            ]
        )
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert "scheduler=" in err[0]
    assert address in err[0]
    # the patched timeout was the one used (no timing assertion: the machine may be loaded)
    assert "answered there within 0.2 s" in err[0]
