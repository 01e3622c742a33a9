"""Explorer session without a browser: recomputation, cancellation, click, CSV, exports."""

import io
import json
import threading
import time
import tomllib

import numpy as np
import pytest
import xarray as xr
from hypothesis import given
from hypothesis import strategies as st

import wetgranular as wg
from wetgranular.cli import main
from wetgranular.explore.session import Session, coarse_axes

VARS = ("state", "stick_period", "attractor_period", "lid_contact")


@given(st.integers(1, 400), st.integers(1, 900), st.integers(1, 40000))
def test_coarse_axes_fit_with_the_smallest_stride(nf, ng, cells):
    f, g = np.arange(nf, dtype=float), np.arange(ng, dtype=float)
    fc, gc = coarse_axes(f, g, cells)
    assert fc.size * gc.size <= cells
    strides = [s for s in range(1, max(nf, ng) + 1) if f[::s].size * g[::s].size <= cells]
    s = strides[0]  # the smallest stride that fits
    assert np.array_equal(fc, f[::s])
    assert np.array_equal(gc, g[::s])


def test_recompute_equals_the_library_diagram(small, small_ds):
    params, f, gamma = small
    s = Session(params, f, gamma)
    s.recompute(wait=True, timeout=300)
    assert not s.shown.coarse
    for v in VARS:
        np.testing.assert_array_equal(s.shown.ds[v].values, small_ds[v].values)


@pytest.mark.parametrize("cells", [20, 30, 12, 1])  # strides 2, 2, 3 and 11
def test_refined_diagram_is_the_library_diagram(small, cells):
    """The full diagram built from the coarse pass plus the other cells is, variables,
    coordinates and attributes, the one diagram call on the requested grid (7 x 11: sizes
    that are no multiple of the stride)."""
    from wetgranular.explore.session import REFINE_BLOCK_CELLS, coarse_stride

    params, f, gamma = small
    params = params.replace(mass=0.1)
    s = Session(params, f, gamma, coarse_cells=cells)
    s.recompute(wait=True, timeout=300)
    assert coarse_stride(f.size, gamma.size, cells) > 1
    ref = wg.diagram(params, f, gamma, block_cells=REFINE_BLOCK_CELLS, progress=False)
    xr.testing.assert_identical(s.shown.ds, ref)


def test_coarse_first_then_full(small):
    params, f, gamma = small
    s = Session(params, f, gamma, coarse_cells=20)
    published = []

    def record():
        shown = s.shown
        if shown is not None and all(x is not shown for x in published):
            published.append(shown)

    s.on_change(record)
    s.recompute(wait=True, timeout=300)
    for _ in range(100):  # the listener runs in the worker thread, just after publishing
        if len(published) == 2:
            break
        time.sleep(0.02)
    shapes = [(p.coarse, p.ds["state"].shape) for p in published]
    fc, gc = coarse_axes(f, gamma, 20)
    assert shapes == [(True, (fc.size, gc.size)), (False, (f.size, gamma.size))]
    # the coarse cells are the same cells of the full diagram
    full = published[-1].ds.sel(f=fc, gamma=gc)
    np.testing.assert_array_equal(published[0].ds["state"].values, full["state"].values)


def test_previous_result_stays_until_the_new_one(small):
    params, f, gamma = small
    s = Session(params, f, gamma)
    s.recompute(wait=True, timeout=300)
    old = s.shown
    assert s.set_field("mass", "90 g") is None
    assert s.shown is old or s.shown.params.mass == pytest.approx(0.09)
    s.wait(timeout=300)
    assert s.shown is not old
    assert s.shown.params.mass == pytest.approx(0.09)
    assert not np.array_equal(s.shown.ds["state"].values, old.ds["state"].values)


def test_requests_are_cancelled_not_stacked(small, monkeypatch):
    import wetgranular.sweep.diagram as sweep

    params, _, _ = small
    calls = []
    real = sweep.diagram
    gate = threading.Event()

    def counting(p, f, g, **kw):
        calls.append(p.mass)
        gate.wait(10)  # hold the first run so that the requests pile up behind it
        return real(p, f, g, **kw)

    monkeypatch.setattr(sweep, "diagram", counting)
    f, g = np.linspace(30, 90, 4), np.linspace(5, 25, 5)
    s = Session(params, f, g)
    masses = [f"{m} g" for m in range(90, 110)]
    for m in masses:
        assert s.set_field("mass", m) is None
    gate.set()
    assert s.wait(timeout=300)
    # the first request ran (maybe cancelled), the 18 in between never started, the last did
    assert len(calls) <= 2
    assert calls[-1] == pytest.approx(0.109)
    assert s.shown.params.mass == pytest.approx(0.109)
    assert s.shown.generation == s._generation


def test_cancelled_run_stops_between_blocks(small, monkeypatch):
    import wetgranular.sweep.diagram as sweep

    params, _, _ = small
    blocks = []
    real = sweep.diagram

    def slow(p, f, g, **kw):
        cb = kw["callback"]

        def spy(done, total):
            blocks.append((p.mass, done))
            if p.mass == pytest.approx(0.113):
                s.set_field("mass", "100 g")  # a change arrives during the first sweep
            cb(done, total)

        kw["callback"] = spy
        kw["block_cells"] = 5
        return real(p, f, g, **kw)

    monkeypatch.setattr(sweep, "diagram", slow)
    f, g = np.linspace(30, 90, 6), np.linspace(5, 25, 5)
    s = Session(params.replace(mass="113 g"), f, g, coarse_cells=10**6)
    s.recompute(wait=False)
    assert s.wait(timeout=300)
    first = [d for m, d in blocks if m == pytest.approx(0.113)]
    assert len(first) == 1  # stopped after its first block
    assert s.shown.params.mass == pytest.approx(0.1)


def test_bad_field_recomputes_nothing(small):
    params, f, gamma = small
    s = Session(params, f, gamma)
    gen = s._generation
    msg = s.set_field("mass", "5 mm")
    assert msg == "error: mass='5 mm' is not allowed: a quantity convertible to kg"
    assert s._generation == gen
    assert s.params is params
    assert not s.busy
    assert s.errors["mass"] == msg
    s.set_field("mass", "113 g")  # fixing it clears the message
    assert "mass" not in s.errors


def test_bad_grid_gives_the_cli_message(small, capsys):
    params, f, gamma = small
    s = Session(params, f, gamma)
    msg = s.set_grid("20:10:1", "0:30:0.1")
    with pytest.raises(SystemExit):
        main(["diagram", "--f", "20:10:1", "--gamma", "0:30:0.1"])
    assert msg == capsys.readouterr().err.strip()


@pytest.mark.parametrize("cell", [(0, 0), (2, 5), (4, 8), (6, 10), (5, 3)])
def test_click_gives_the_cell(small, small_ds, cell):
    params, f, gamma = small
    s = Session(params, f, gamma, ds=small_ds)
    i, j = cell
    # click off-centre, inside the cell
    pt = s.click(f[i] + 0.3 * (f[1] - f[0]), gamma[j] - 0.4 * (gamma[1] - gamma[0]))
    assert (pt.f, pt.gamma) == (f[i], gamma[j])
    r = pt.result
    c = small_ds.isel(f=i, gamma=j)
    from wetgranular.sweep.diagram import STATE_FLAGS

    assert STATE_FLAGS.index(r.state) == int(c["state"])
    assert (r.attractor_period or -1) == int(c["attractor_period"])
    assert (r.stick_period or -1) == int(c["stick_period"])
    assert pt.trajectory.f == f[i]
    assert pt.trajectory.gamma == gamma[j]
    assert pt.trajectory.t[-1] * f[i] >= 6 - 1e-9


CSV = """run,direction,f_Hz,gamma,states
1,down,40,12,gas
1,down,40,10,spirals
1,down,40,8,liquid
1,down,60,16,gas
1,down,60,14,standing_waves
1,down,60,12,liquid
"""


def test_states_csv_onsets(small):
    from wetgranular.experiment.observations import parse_observations
    from wetgranular.experiment.stability import stability_diagram

    params, f, gamma = small
    s = Session(params, f, gamma)
    assert s.load_states(CSV.encode(), "obs.csv") is None
    sd = stability_diagram(parse_observations(CSV))
    got = {o["state"]: o for o in s.onsets}
    assert set(got) == set(sd.states)
    for state, o in got.items():
        np.testing.assert_allclose(o["gamma"], sd.onset(state)["gamma"])
        np.testing.assert_allclose(o["f"], sd.onset(state)["f"])


def test_bad_states_csv_message(small):
    params, f, gamma = small
    s = Session(params, f, gamma)
    msg = s.load_states(b"run,direction,f_Hz,gamma,states\n1,sideways,40,5,gas\n", "x.csv")
    assert msg == "error: x.csv line 2: direction='sideways' is not allowed: down or up"
    assert s.onsets == []
    assert s.load_states(b"\xff\xfe", "y.csv").startswith("error: observations='y.csv'")


def test_exports_are_the_cli_files(small, small_ds, tmp_path, capsys):
    params, f, gamma = small
    s = Session(params, f, gamma, ds=small_ds)
    with xr.open_dataset(io.BytesIO(s.export_netcdf()), engine="h5netcdf") as back:
        for v in VARS:
            np.testing.assert_array_equal(back[v].values, small_ds[v].values)
        assert back.attrs["parameters"] == small_ds.attrs["parameters"]
    # the preset TOML reads back as the same parameters
    (tmp_path / "p.toml").write_bytes(s.export_preset())
    assert wg.preset(tmp_path / "p.toml").to_dict() == params.to_dict()
    tomllib.loads(s.export_preset().decode())
    # the point JSON is `wetgranular point --json`
    s.click(60.0, 15.0)
    with pytest.raises(SystemExit):
        main(["point", "--preset", str(tmp_path / "p.toml"), "--f", "60", "--gamma", "15",
              "--json"])  # fmt: skip
    assert json.loads(s.export_point()) == json.loads(capsys.readouterr().out)
    # the figure is `wetgranular diagram --plot`
    nc = tmp_path / "d.nc"
    (tmp_path / "d.nc").write_bytes(s.export_netcdf())
    png = tmp_path / "cli.png"
    f_txt = f"{f[0]:g}:{f[-1]:g}:{f[1] - f[0]:g}"
    g_txt = f"{gamma[0]:g}:{gamma[-1]:g}:{gamma[1] - gamma[0]:g}"
    with pytest.raises(SystemExit):
        main(["diagram", "--preset", str(tmp_path / "p.toml"), "--f", f_txt, "--gamma", g_txt,
              "--figure", str(png), "--quiet"])  # fmt: skip
    capsys.readouterr()
    import matplotlib.image as mpimg

    ours = mpimg.imread(io.BytesIO(s.export_figure("png")), format="png")
    np.testing.assert_array_equal(ours, mpimg.imread(png))
    assert s.export_figure("pdf").startswith(b"%PDF")
    assert nc.stat().st_size > 0


def test_exports_before_anything_is_shown(small):
    params, f, gamma = small
    s = Session(params, f, gamma)
    with pytest.raises(wg.InputError, match="no point"):
        s.export_point()
    with pytest.raises(wg.InputError, match="no diagram"):
        s.export_netcdf()
    with pytest.raises(wg.InputError, match="format"):
        s.export_figure("exe")


def test_cache_serves_a_second_tab_and_close_stops(small, monkeypatch):
    import wetgranular.sweep.diagram as sweep

    params, f, gamma = small
    first = Session(params, f, gamma)
    first.recompute(wait=True, timeout=300)
    calls = []
    real = sweep.diagram
    gate = threading.Event()

    def held(*a, **k):
        calls.append(1)
        gate.wait(10)
        return real(*a, **k)

    monkeypatch.setattr(sweep, "diagram", held)
    second = Session(params, f, gamma)
    second.recompute(wait=True, timeout=300)
    assert calls == []
    assert second.shown.ds is first.shown.ds
    second.set_field("mass", "95 g")
    second.close()  # the tab went away: the request is cancelled, the thread ends
    gate.set()
    second._thread.join(timeout=60)
    assert not second._thread.is_alive()
    assert second.shown.ds is first.shown.ds
    assert len(calls) <= 1
