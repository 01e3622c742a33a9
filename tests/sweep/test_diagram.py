"""Sweeps: cells equal point results, storage round trips, kill-and-resume, bad input."""

import json
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
import xarray as xr

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.sweep.diagram import STATE_FLAGS, read_dataset


@pytest.fixture(scope="module")
def small():
    p = wg.preset("A")
    f = np.arange(20.0, 120.0 + 1e-9, 4.0)
    g = np.arange(0.0, 30.0 + 1e-9, 0.25)
    return p, f, g, wg.diagram(p, f, g, progress=False)


def test_dataset_layout(small):
    p, f, g, ds = small
    assert ds.state.dims == ("f", "gamma")
    assert ds.state.dtype == np.int8
    assert list(ds.state.attrs["flag_meanings"].split()) == list(STATE_FLAGS)
    for name in (
        "f",
        "gamma",
        "gamma_tilde",
        "state",
        "stick_period",
        "attractor_period",
        "lid_contact",
        "lyapunov",
    ):
        assert "units" in ds[name].attrs
        assert "long_name" in ds[name].attrs
    assert ds.gamma_tilde.dims == ("f",)
    np.testing.assert_allclose(ds.gamma_tilde, f**2 * p.L / 9.81)
    params = json.loads(ds.attrs["parameters"])
    assert params["mass"] == pytest.approx(0.113)
    assert ds.attrs["wetgranular_version"] == wg.__version__


def test_cells_equal_point_results(small):
    p, f, g, ds = small
    rng = np.random.default_rng(3)
    for _ in range(150):
        i, j = rng.integers(f.size), rng.integers(g.size)
        r = wg.periodicity(p, f[i], g[j])
        c = ds.isel(f=i, gamma=j)
        assert STATE_FLAGS[int(c.state)] == r.state
        assert int(c.stick_period) == (-1 if r.stick_period is None else r.stick_period)
        assert int(c.attractor_period) == (
            -1 if r.attractor_period is None else r.attractor_period
        )
        assert bool(c.lid_contact) == r.lid_contact
        if r.lyapunov is None:
            assert np.isnan(float(c.lyapunov))
        else:
            assert float(c.lyapunov) == r.lyapunov


def test_workers_and_block_size_do_not_change_the_result(small):
    p, f, g, ds = small
    other = wg.diagram(p, f, g, workers=1, block_cells=500, progress=False)
    for v in ds.data_vars:
        np.testing.assert_array_equal(ds[v].values, other[v].values)


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_round_trip_keeps_attrs(small, tmp_path, suffix):
    p, f, g, ds = small
    out = tmp_path / f"d{suffix}"
    ds2 = wg.diagram(p, f, g, out=out, progress=False)
    back = read_dataset(out)
    xr.testing.assert_identical(back, ds2)
    for v in ds.data_vars:
        np.testing.assert_array_equal(back[v].values, ds[v].values)
        assert back[v].attrs["units"] == ds[v].attrs["units"]
    assert back.attrs["parameters"] == ds.attrs["parameters"]
    assert not any(x.name.startswith(".") for x in tmp_path.iterdir())  # partial removed


@pytest.mark.slow
def test_kill_and_resume_is_identical(tmp_path):
    out = tmp_path / "k.zarr"
    cmd = [
        sys.executable,
        "-m",
        "wetgranular",
        "diagram",
        "--preset",
        "A",
        "--f",
        "20:120:0.5",
        "--gamma",
        "0:30:0.05",
        "--out",
        str(out),
        "--workers",
        "1",
        "--quiet",
    ]
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    p = wg.preset("A")
    f = 20 + 0.5 * np.arange(201)
    g = 0.05 * np.arange(601)
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    # the uninterrupted reference is computed (in memory, nogil kernels) while the child
    # starts up and writes its first blocks, instead of after the kill
    with ThreadPoolExecutor(1) as pool:
        fresh_future = pool.submit(wg.diagram, p, f, g, progress=False)
        done = tmp_path / ".k.zarr.partial" / "done"
        t0 = time.time()
        while time.time() - t0 < 120:
            if done.exists() and len(list(done.iterdir())) >= 2:
                break
            if proc.poll() is not None:
                break
            time.sleep(0.02)
        assert proc.poll() is None, "sweep finished before it could be killed"
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        proc.stderr.close()
        fresh = fresh_future.result()
    assert not out.exists()  # nothing under the final name
    ndone = len(list(done.iterdir()))
    assert 2 <= ndone < 8
    resumed = wg.diagram(p, f, g, out=out, resume=True, progress=False)
    for v in fresh.data_vars:
        np.testing.assert_array_equal(resumed[v].values, fresh[v].values)
    assert out.exists()
    xr.testing.assert_identical(read_dataset(out), resumed)


def test_resume_refuses_other_parameters_and_foreign_files(small, tmp_path):
    p, f, g, _ = small
    out = tmp_path / "r.nc"
    wg.diagram(p, f, g, out=out, progress=False)
    with pytest.raises(InputError, match="other parameters"):
        wg.diagram(wg.preset("A", mass="100 g"), f, g, out=out, resume=True, progress=False)
    foreign = tmp_path / "foreign.nc"
    xr.Dataset({"x": ("a", np.arange(3))}).to_netcdf(foreign, engine="h5netcdf")
    with pytest.raises(InputError, match="not written by wetgranular"):
        wg.diagram(p, f, g, out=foreign, resume=True, progress=False)
    junk = tmp_path / "junk.nc"
    junk.write_text("not a netcdf file")
    with pytest.raises(InputError):
        read_dataset(junk)


@pytest.mark.parametrize(
    ("f", "g"),
    [
        ([], [1.0]),
        ([10.0], []),
        ([0.0, 10.0], [1.0]),
        ([10.0, 5.0], [1.0]),
        ([10.0], [-1.0, 2.0]),
        ([np.nan], [1.0]),
    ],
)
def test_bad_axes(f, g):
    with pytest.raises(InputError):
        wg.diagram(wg.preset("A"), f, g, progress=False)


def test_memory_cap_needs_force(monkeypatch):
    import wetgranular.sweep.diagram as sw

    monkeypatch.setattr(sw, "MAX_CELLS", 10)
    with pytest.raises(InputError, match="force"):
        wg.diagram(wg.preset("A"), [10.0, 20.0, 30.0], [1.0, 2.0, 3.0, 4.0], progress=False)
    ds = wg.diagram(
        wg.preset("A"), [10.0, 20.0, 30.0], [1.0, 2.0, 3.0, 4.0], force=True, progress=False
    )
    assert ds.state.shape == (3, 4)
