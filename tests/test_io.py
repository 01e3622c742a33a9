"""The one atomic writer (wetgranular.base.io): modes, cleanup on every failure path, symlinks,
swaps of zarr stores, recovery of what killed writers left (issue 10 classes 10-12)."""

import contextlib
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from wetgranular.base import io as _io
from wetgranular.base.errors import InputError


def leftovers(folder):
    return sorted(n for n in os.listdir(folder) if "wgtmp" in n or "wgold" in n)


@pytest.fixture
def umask022():
    old = os.umask(0o022)
    yield
    os.umask(old)


@pytest.mark.parametrize(("mask", "mode"), [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_mode_follows_the_umask(tmp_path, mask, mode):
    old = os.umask(mask)
    try:
        _io.write_text(tmp_path / "a.txt", "x")
        with _io.atomic_path(tmp_path / "s.zarr", directory=True) as tmp:
            tmp.mkdir()
            (tmp / "f").write_text("1")
    finally:
        os.umask(old)
    assert (tmp_path / "a.txt").stat().st_mode & 0o777 == mode
    assert (tmp_path / "s.zarr" / "f").stat().st_mode & 0o777 == mode
    assert (tmp_path / "s.zarr").stat().st_mode & 0o777 == mode | ((mode & 0o444) >> 2)


def test_umask_is_read_without_changing_it():
    old = os.umask(0o027)
    try:
        assert _io.umask() == 0o027
        assert _io.umask() == 0o027
    finally:
        os.umask(old)


@pytest.mark.parametrize("exc", [RuntimeError, KeyboardInterrupt, SystemExit])
def test_temporary_removed_and_old_file_kept_on_any_error(tmp_path, exc):
    final = tmp_path / "out.csv"
    final.write_text("old\n")

    def write_half_then_fail():
        with _io.atomic_path(final) as tmp:
            tmp.write_text("half")
            raise exc()

    with pytest.raises(exc):
        write_half_then_fail()
    assert final.read_text() == "old\n"
    assert leftovers(tmp_path) == []


def test_temporary_removed_on_sigterm(tmp_path):
    """SIGTERM inside an atomic write raises in the main thread; the temp file goes."""
    code = textwrap.dedent(
        f"""
        import os, signal, sys, time
        from wetgranular.base import io as _io
        with _io.atomic_path({str(tmp_path / "x.csv")!r}) as tmp:
            tmp.write_text("partial")
            print("ready", flush=True)
            time.sleep(60)
        """
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    assert len(leftovers(tmp_path)) == 1
    p.send_signal(signal.SIGTERM)
    assert p.wait(timeout=30) == 128 + signal.SIGTERM
    assert os.listdir(tmp_path) == []


def test_cli_reports_sigterm_in_one_line_and_leaves_nothing(tmp_path):
    code = textwrap.dedent(
        """
        import sys, time, os, signal
        import wetgranular.model.point as m
        real = m.trajectory
        def slow(*a, **k):
            print("ready", flush=True)
            time.sleep(60)
        m.trajectory = slow
        from wetgranular.cli import main
        main(["trajectory", "--f", "60", "--gamma", "5", "--csv", "t.csv"])
        """
    )
    p = subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
    )
    assert p.stdout.readline().strip() == "ready"
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=30)
    assert p.returncode == 143
    assert err.strip() == "error: terminated"
    assert os.listdir(tmp_path) == []


def test_symlink_policy_followed(tmp_path):
    real = tmp_path / "real.txt"
    real.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to("real.txt")
    _io.write_text(link, "new")
    assert link.is_symlink()
    assert real.read_text() == "new"


def test_dangling_symlink_into_missing_folder_refused(tmp_path):
    (tmp_path / "l.txt").symlink_to(tmp_path / "nowhere" / "x.txt")
    with pytest.raises(InputError, match="does not exist"):
        _io.check_output(tmp_path / "l.txt")


def test_check_outputs_compares_resolved_paths(tmp_path):
    (tmp_path / "sub").mkdir()
    with pytest.raises(InputError, match="same path as --a"):
        _io.check_outputs({"a": tmp_path / "x.csv", "b": tmp_path / "sub" / ".." / "x.csv"})
    with pytest.raises(InputError, match="overwrite the input"):
        _io.check_outputs({"out": tmp_path / "in.npy"}, inputs={"stack": tmp_path / "in.npy"})
    _io.check_outputs({"a": tmp_path / "x.csv", "b": tmp_path / "y.csv"}, inputs={"i": None})


def test_output_folder_removed_when_the_block_fails_empty(tmp_path):
    with pytest.raises(RuntimeError), _io.output_folder(tmp_path / "rep"):
        raise RuntimeError
    assert not (tmp_path / "rep").exists()
    (tmp_path / "kept").mkdir()
    with pytest.raises(RuntimeError), _io.output_folder(tmp_path / "kept"):
        raise RuntimeError
    assert (tmp_path / "kept").is_dir()


def _zarr_store(path, value, n=40):
    import xarray as xr

    ds = xr.Dataset({"v": (("x",), np.full(n, float(value)))})
    ds.to_zarr(path, mode="w", consolidated=False, encoding={"v": {"chunks": (1,)}})


def test_swap_replaces_a_store_and_leaves_no_temporaries(tmp_path):
    import xarray as xr

    final = tmp_path / "d.zarr"
    _zarr_store(final, 1)
    with _io.atomic_path(final, directory=True) as tmp:
        _zarr_store(tmp, 2)
    assert float(xr.open_zarr(final, consolidated=False)["v"].min()) == 2
    assert leftovers(tmp_path) == []


def test_swap_fallback_without_exchange(tmp_path, monkeypatch):
    import xarray as xr

    monkeypatch.setattr(_io, "_exchange", lambda a, b: False)
    final = tmp_path / "d.zarr"
    _zarr_store(final, 1)
    with _io.atomic_path(final, directory=True) as tmp:
        _zarr_store(tmp, 2)
    assert float(xr.open_zarr(final, consolidated=False)["v"].max()) == 2
    assert leftovers(tmp_path) == []


def _dead_pid():
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_recover_rolls_back_a_swap_killed_between_the_renames(tmp_path):
    import xarray as xr

    pid = _dead_pid()
    _zarr_store(tmp_path / f".d.zarr.wgold-{pid}-abc.zarr", 1)  # old store aside
    _zarr_store(tmp_path / f".d.zarr.wgtmp-{pid}-def.zarr", 2)  # the new one, not yet in
    _io.recover(tmp_path / "d.zarr")
    assert float(xr.open_zarr(tmp_path / "d.zarr", consolidated=False)["v"].max()) == 1
    assert leftovers(tmp_path) == []


def test_recover_finishes_a_swap_killed_after_the_new_store_arrived(tmp_path):
    import xarray as xr

    pid = _dead_pid()
    _zarr_store(tmp_path / "d.zarr", 2)
    _zarr_store(tmp_path / f".d.zarr.wgold-{pid}-abc.zarr", 1)
    _io.recover(tmp_path / "d.zarr")
    assert float(xr.open_zarr(tmp_path / "d.zarr", consolidated=False)["v"].max()) == 2
    assert leftovers(tmp_path) == []


def test_recover_keeps_temporaries_of_live_processes(tmp_path):
    live = tmp_path / f".x.nc.wgtmp-{os.getpid()}-abc.nc"
    live.write_text("mine")
    dead = tmp_path / f".x.nc.wgtmp-{_dead_pid()}-abc.nc"
    dead.write_text("old")
    other = tmp_path / ".x.nc.something"
    other.write_text("not ours")
    _io.recover(tmp_path / "x.nc")
    assert live.exists()
    assert other.exists()
    assert not dead.exists()


def test_long_names_get_short_temporaries(tmp_path):
    name = "b" * 250 + ".csv"
    _io.write_text(tmp_path / name, "x")
    assert (tmp_path / name).read_text() == "x"


# ------------------------------------------------------------------ kill tests (classes 10, 11)
WRITER = textwrap.dedent(
    """
    import os, sys, numpy as np, xarray as xr
    from wetgranular.sweep.store import write_dataset
    warm = xr.Dataset({"v": (("x",), np.zeros(2))})
    for sfx in (".zarr", ".nc"):  # load both writers once, before forking
        write_dataset(warm, os.path.join(sys.argv[1], "warm" + sfx))
    print("ready", flush=True)
    for line in sys.stdin:  # "OUT<tab>VALUE": one forked writer per line, imports paid once
        out, value = line.rstrip("\\n").split("\\t")
        ds = xr.Dataset({"v": (("x", "y"), np.full((20, 4), float(value)))})
        ds["v"].encoding["chunks"] = (1, 4)
        pid = os.fork()
        if pid == 0:
            write_dataset(ds, out)
            os._exit(0)
        print(pid, flush=True)
        os.waitpid(pid, 0)
        print("done", flush=True)
    """
)


class Writers:
    """A parent process that forks one writer (of the store it is told) per request."""

    def __init__(self, scratch):
        self.broken = False
        self.p = subprocess.Popen(
            [sys.executable, "-c", WRITER, str(scratch)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        assert self.p.stdout.readline().strip() == "ready"

    def start(self, out, value):
        self.p.stdin.write(f"{out}\t{value}\n")
        self.p.stdin.flush()
        return int(self.p.stdout.readline())

    def finished(self):
        assert self.p.stdout.readline().strip() == "done"

    def close(self):
        # every writer it forked was reaped (or, after a failed test, is of no interest):
        # the parent is killed rather than waited through its interpreter's shutdown
        self.p.kill()
        self.p.stdin.close()
        self.p.stdout.close()
        self.p.wait(timeout=60)


@pytest.fixture(scope="module")
def _writer_pool():
    pool = []
    yield pool
    for w in pool:
        w.close()


@pytest.fixture
def writers(_writer_pool, tmp_path_factory):
    """One writer parent for the kill tests of both formats: its start-up (python, xarray,
    both writers warmed: ~1.2 s) is paid once; replaced after a test that failed midway."""
    if _writer_pool and _writer_pool[0].broken:
        _writer_pool.pop().close()
    if not _writer_pool:
        _writer_pool.append(Writers(tmp_path_factory.mktemp("warm")))
    return _writer_pool[0]


def _value(out):
    import xarray as xr

    if out.suffix == ".zarr":
        with xr.open_zarr(out, consolidated=False) as ds:
            v = ds["v"].values
    else:
        with xr.open_dataset(out, engine="h5netcdf") as ds:
            v = ds["v"].values
    assert v.shape == (20, 4), "a truncated dataset"
    assert np.unique(v).size == 1, "a mixed dataset"
    return float(v[0, 0])


@pytest.mark.slow
@pytest.mark.parametrize("suffix", [".zarr", ".nc"])
def test_random_kills_leave_old_or_new_complete(tmp_path, writers, suffix):
    """10 SIGKILLs at random moments of a replacement: the final name always holds the
    complete old or the complete new dataset, and the next run leaves no leftovers."""
    out = tmp_path / f"d{suffix}"
    w = writers
    try:
        t0 = time.perf_counter()
        w.start(out, 0)
        w.finished()
        duration = time.perf_counter() - t0
        rng = np.random.default_rng(10)
        current = 0.0
        for i in range(1, 11):
            pid = w.start(out, i)
            time.sleep(rng.uniform(0, 1.2 * duration))
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
            w.finished()
            v = _value(out)  # before any recovery: complete, old or new
            assert v in (current, float(i))
            current = v
            _io.recover(out)  # what the next run does first
            assert leftovers(tmp_path) == []
            assert _value(out) == current
    except BaseException:
        w.broken = True
        raise
    assert os.listdir(tmp_path) == [out.name]
