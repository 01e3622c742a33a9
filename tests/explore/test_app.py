"""The explorer page's callbacks, driven from Python (no browser)."""

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.explore.app import Explorer
from wetgranular.explore.figures import diagram_data, overlay_data, trajectory_data
from wetgranular.explore.session import Session
from wetgranular.model.theory import lid_gamma
from wetgranular.plotting.diagram import diagram_colours


@pytest.fixture
def page(small, small_ds):
    params, f, gamma = small
    return Explorer(Session(params, f, gamma, ds=small_ds))


def test_diagram_data_matches_the_dataset(small_ds):
    d = diagram_data(small_ds)
    img, _ = diagram_colours(small_ds)
    rgba = d["image"][0].view(np.uint8).reshape(d["image"][0].shape + (4,))
    # Bokeh's image rows are Gamma, columns f; RGB equal to the matplotlib figure's colours
    np.testing.assert_array_equal(rgba[..., :3], np.round(img.transpose(1, 0, 2) * 255))
    np.testing.assert_array_equal(d["period"][0], small_ds["attractor_period"].values.T)
    f, g = small_ds["f"].values, small_ds["gamma"].values
    assert d["x"][0] == pytest.approx(f[0] - (f[1] - f[0]) / 2)
    assert d["x"][0] + d["dw"][0] == pytest.approx(f[-1] + (f[1] - f[0]) / 2)
    assert d["y"][0] + d["dh"][0] == pytest.approx(g[-1] + (g[1] - g[0]) / 2)
    cls = d["cls"][0].T
    lid = small_ds["lid_contact"].values.astype(bool)
    moving = small_ds["state"].values > 0
    assert np.array_equal(cls == 2, lid & moving)
    assert np.array_equal(cls == 0, ~moving)


def test_overlays_are_the_analytic_lines(small, small_ds):
    params = small[0]
    ov = overlay_data(small_ds, params)
    x = ov["lid_analytic"]["x"]
    np.testing.assert_allclose(ov["lid_analytic"]["y"], lid_gamma(x, params.L, params.n))
    edges = [ys[0] for ys in ov["edges"]["ys"]]
    T = np.arange(1, len(edges) + 1)
    np.testing.assert_allclose(edges, np.sqrt(np.pi**2 * T**2 + (params.n + 1) ** 2))
    # the model's lid line: lowest Gamma of each column whose orbit touches the lid
    lid = small_ds["lid_contact"].values.astype(bool) & (small_ds["state"].values > 0)
    for i, y in enumerate(ov["lid_model"]["y"]):
        col = small_ds["gamma"].values[lid[i]]
        assert (np.isnan(y) and col.size == 0) or y == col.min()


def test_page_draws_the_dataset_and_its_legend(page, small_ds):
    assert np.array_equal(page.sources["image"].data["state"][0], small_ds["state"].values.T)
    for entry in diagram_colours(small_ds)[1]:
        assert f"> {entry.label}</div>" in page.legend.object.replace("&gt;", ">")


def test_tap_shows_the_cell_orbit(page, small, small_ds):
    params, f, gamma = small
    page.tap(f[4], gamma[8])
    k = int(small_ds["attractor_period"].values[4, 8])
    assert f"period {k}" in page.traj_fig.title.text
    assert f'class="wg-attractor-period">{k}<' in page.point.object
    d = trajectory_data(page.session.point.trajectory)
    np.testing.assert_array_equal(page.traj_sources["lines"].data["z"], d["lines"]["z"])
    assert page.sources["marker"].data == {"f": [f[4]], "gamma": [gamma[8]]}
    assert not page.downloads["point"].disabled


def test_bad_value_in_a_field_shows_the_message(page):
    before = page.session.params
    page.inputs["container_height"].value = "-1 mm"
    msg = page.messages["container_height"].object
    assert "error: container_height=&#x27;-1 mm&#x27; is not allowed" in msg
    assert page.session.params is before
    assert not page.session.busy
    page.inputs["container_height"].value = "10.6 mm"
    assert page.messages["container_height"].object == ""


def test_mass_change_redraws_the_diagram(page, small):
    params, f, gamma = small
    page.tap(f[4], gamma[8])
    old = page.sources["image"].data["image"][0].copy()
    page.inputs["mass"].value = "90 g"
    assert page.session.wait(timeout=300)
    page.poll()
    assert page.session.shown.params.mass == pytest.approx(0.09)
    # the clicked cell follows: its orbit is recomputed with the new mass
    assert page.session.point.params is page.session.shown.params
    assert (page.session.point.f, page.session.point.gamma) == (f[4], gamma[8])
    assert not np.array_equal(page.sources["image"].data["image"][0], old)
    assert "diagram 7 x 11 cells shown" in page.status.object


def test_choice_field_and_grid(page):
    page.inputs["rupture"].value = "willett"
    assert page.session.params.rupture == "willett"
    page.f_input.value = "30:90:20"
    assert page.session.wait(timeout=300)
    page.poll()
    assert page.session.shown.ds["f"].values.tolist() == [30.0, 50.0, 70.0, 90.0]
    page.g_input.value = "0:1:0"
    assert "the step must be &gt; 0" in page.messages["grid"].object


def test_upload_draws_onsets(page):
    csv = b"run,direction,f_Hz,gamma,states\n1,down,40,12,gas\n1,down,40,10,spirals\n"
    page.upload.filename = "obs.csv"
    page.upload.value = csv
    data = page.sources["onsets"].data
    assert data["state"] == ["spirals", "gas"]
    assert data["f"] == [40.0, 40.0]
    assert "observed onsets" in page.legend.object
    assert "spirals</div>" in page.legend.object
    page.upload.value = b"nothing useful"
    assert "error: obs.csv line 1: missing column" in page.messages["observations"].object


def test_download_callbacks(page):
    assert page.downloads["netcdf"].callback().getvalue()[:4] == b"\x89HDF"
    assert b"[parameters]" in page.downloads["preset"].callback().getvalue()
    assert page.downloads["point"].callback().getvalue() == b""  # nothing clicked yet
    assert "no point has been clicked" in page.messages["export"].object


def test_explore_function_and_callable_package(small_ds, tmp_path):
    from wetgranular.sweep.diagram import write_dataset

    write_dataset(small_ds, tmp_path / "d.nc")
    page = wg.explore(tmp_path / "d.nc")
    assert page.session.shown is not None
    assert not page.session.busy
    assert page.session.source == str(tmp_path / "d.nc")
    import panel as pn

    assert isinstance(pn.panel(page), pn.layout.Row)
    page2 = wg.explore(small_ds, mass="100 g")  # an override recomputes
    assert page2.session.params.mass == pytest.approx(0.1)
    assert page2.session.wait(timeout=300)


# ---------------------------------------------------------------- attractors and observables
OBS = ["flight_fraction", "lid_impact_velocity"]


@pytest.fixture(scope="module")
def orbit_ds():
    """A `diagram --basins 4 --observables ...` dataset on a few cells (classes I and II)."""
    params = wg.preset("A", rupture="instant")
    f, gamma = np.array([40.0, 60.0]), np.array([8.0, 14.0, 20.0])
    return wg.diagram(params, f, gamma, basins=4, observables=OBS, progress=False)


def test_hover_shows_attractors_and_observables_of_the_dataset(orbit_ds, small_ds):
    from wetgranular.explore.figures import hover_tooltips

    page = Explorer(Session(wg.preset("A", rupture="instant"), [40.0, 60.0], [8.0, 14.0, 20.0],
                            ds=orbit_ds))  # fmt: skip
    data = page.sources["image"].data
    # the page's columns are the dataset's cells (rows Gamma, columns f as the image)
    np.testing.assert_array_equal(data["n_attractors"][0], orbit_ds["n_attractors"].values.T)
    for name in OBS:
        np.testing.assert_allclose(data[name][0], orbit_ds[name].values.T, rtol=1e-6)
    assert (data["n_attractors"][0] >= 1).all()  # every cell has an attractor
    tips = dict(page.fig.select_one({"name": "diagram_hover"}).tooltips)
    assert tips["attractors"] == "@n_attractors{custom}"
    assert tips["lid impact velocity [m/s]"] == "@lid_impact_velocity{custom}"
    assert tips["flight fraction"] == "@flight_fraction{custom}"
    # a plain diagram has neither
    plain = diagram_data(small_ds)
    assert "n_attractors" not in plain
    assert "flight_fraction" not in plain
    assert "attractors" not in dict(hover_tooltips(plain)[0])


def test_recomputation_keeps_basins_and_observables(orbit_ds):
    from wetgranular.explore import make_session
    from wetgranular.explore.session import orbit_options

    s = make_session(orbit_ds)
    assert s.options == orbit_options(orbit_ds)
    assert (s.options["basins"], s.options["max_attractors"], s.options["observables"]) == (
        4,
        4,
        OBS,
    )
    assert not s.busy  # the dataset is shown as it is
    page = Explorer(s)
    page.inputs["mass"].value = "100 g"
    assert s.wait(timeout=300)
    page.poll()
    ref = wg.diagram(s.params, orbit_ds["f"].values, orbit_ds["gamma"].values, basins=4,
                     observables=OBS, progress=False)  # fmt: skip
    for v in ("n_attractors", *OBS):
        np.testing.assert_array_equal(s.shown.ds[v].values, ref[v].values)
        np.testing.assert_allclose(
            page.sources["image"].data[v][0], ref[v].values.T.astype(np.float32)
        )


def test_explorer_computes_observables_on_request_and_refuses_bad_ones():
    from wetgranular.explore import make_session

    s = make_session(preset="A", rupture="instant", f="40:60:20", gamma="8:20:6",
                     observables="flight_fraction")  # fmt: skip
    assert s.wait(timeout=300)
    page = Explorer(s)
    assert "flight fraction" in dict(page.fig.select_one({"name": "diagram_hover"}).tooltips)
    frac = s.shown.ds["flight_fraction"].values
    assert ((frac >= 0) & (frac <= 1)).all()
    with pytest.raises(wg.InputError, match="observables"):
        make_session(preset="A", f="40:60:20", gamma="8:20:6", observables="nope")
    with pytest.raises(wg.InputError, match="n="):
        make_session(preset="A", f="40:60:20", gamma="8:20:6", basins=0)


# ---------------------------------------------------------------- bifurcation strip
def _circular(a, b):
    d = np.abs(np.asarray(a) - np.asarray(b)) % (2 * np.pi)
    return np.minimum(d, 2 * np.pi - d)


@pytest.mark.parametrize("cell", [(3, 7), (4, 8), (2, 5)])
def test_strip_column_at_the_click_is_the_cells_orbit(small, small_ds, cell):
    """The strip at the clicked Gamma: the cell's state and period, and the impact phases of
    a long trajectory's last period (an independent integration: the event list of
    `wg.trajectory`, not the kernel's orbit points)."""
    from wetgranular.explore.session import STRIP_VALUES, strip_axis

    params, f, gamma = small
    i, j = cell
    s = Session(params, f, gamma, ds=small_ds)
    pt = s.click(f[i], gamma[j])
    strip = pt.strip
    np.testing.assert_array_equal(strip.values, strip_axis(gamma, j))
    assert strip.values.size <= STRIP_VALUES
    col = int(np.flatnonzero(strip.values == gamma[j])[0])
    assert strip.state[col] == small_ds["state"].values[i, j]
    k = int(small_ds["attractor_period"].values[i, j])
    assert strip.attractor_period[col] == k
    traj = wg.trajectory(params, f[i], gamma[j], 60 + k)
    t_end = traj.t[-1]
    last = [e for e in traj.events if e.kind.startswith("impact") and e.time > t_end - k / f[i]]
    want = np.sort([(2 * np.pi * f[i] * e.time) % (2 * np.pi) for e in last])
    got = np.sort(strip.phase[col][: len(last)])
    assert len(last) >= 1
    assert _circular(got, want).max() < 1e-6
    walls = sorted(int(e.kind == "impact_lid") for e in last)
    assert sorted(strip.wall[col][: len(last)].tolist()) == walls


def test_strip_axis_keeps_the_clicked_gamma():
    from wetgranular.explore.session import strip_axis

    g = np.linspace(0.0, 30.0, 601)
    for j in (0, 1, 300, 599, 600):
        a = strip_axis(g, j, 201)
        assert g[j] in a
        assert a.size <= 201
        assert np.allclose(np.diff(a), 3 * 0.05)  # stride 3: ceil(601 / 3) = 201 values
    np.testing.assert_array_equal(strip_axis(g[:50], 7, 201), g[:50])


def test_tap_draws_the_strip(page, small):
    from wetgranular.explore.figures import strip_data

    params, f, gamma = small
    page.tap(f[3], gamma[7])
    strip = page.session.point.strip
    data = page.strip_sources["points"].data
    n = np.isfinite(strip.phase).sum()
    assert len(data["gamma"]) == n > 0
    np.testing.assert_array_equal(data["phase"], strip_data(strip)["phase"])
    lid = data["wall"] == "lid"
    np.testing.assert_array_equal(lid, data["colour"] == "#9467bd")
    assert page.strip_sources["cursor"].location == gamma[7]
    assert f"f = {f[3]:.6g} Hz" in page.strip_fig.title.text
    assert page.session.timings["click_strip"] < page.session.timings["click"]
