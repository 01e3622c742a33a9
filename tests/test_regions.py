"""Regions and boundaries against the analytic band edges (instant rupture, no lid)."""

import math

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.model.theory import class1_band_edge


@pytest.fixture(scope="module")
def instant():
    p = wg.preset("A", rupture="instant", container_height=100.0)
    f = np.arange(20.0, 120.0 + 1e-9, 10.0)
    g = np.arange(6.0, 20.0 + 1e-9, 0.1)
    ds = wg.diagram(p, f, g, progress=False)
    return p, ds, wg.boundaries(ds, params=p, tol=1e-4)


def test_bisection_upper_edges_match_analytic_edges(instant):
    p, ds, b = instant
    for T in (1, 2, 3, 4):
        regs = b.select(periodicity=T, orbit_class="I", sticking=True)
        reg = max(regs, key=lambda r: r.n_cells)
        edge = float(class1_band_edge(T, p.n))
        for e in reg.edges:
            assert abs(e.gamma_high - edge) <= 1e-4, (T, e)


def test_class1_bands_are_f_independent_in_instant_mode(instant):
    p, ds, b = instant
    per = ds.attractor_period.values
    assert (per == per[0]).all()
    for reg in b.select(orbit_class="I", sticking=True):
        lows = {round(e.gamma_low, 6) for e in reg.edges}
        highs = {round(e.gamma_high, 6) for e in reg.edges}
        assert len(lows) == 1
        assert len(highs) == 1


def test_onset_and_lid_line_of_class_two():
    p = wg.preset("A")
    f = np.arange(20.0, 80.0 + 1e-9, 0.5)
    g = np.arange(0.0, 30.0 + 1e-9, 0.05)
    ds = wg.diagram(p, f, g, progress=False)
    # edges bisected to 0.01 in Gamma, not the default 1e-3 (test_default_tolerance_is_one_
    # thousandth checks that one): the checks below are at 0.05 and 15 %, and the bisection of
    # its 1752 edges to 1e-3 was 60 % of the test
    b = wg.boundaries(ds, params=p, tol=0.01)
    reg2 = max(b.select(periodicity=2, orbit_class="II", sticking=True), key=lambda r: r.n_cells)
    # the analytic critical frequency of class II period 2 is f_c = 3 sqrt(g / (8 (H-h)))
    fc = 3 * math.sqrt(9.81 / (8 * p.L))
    assert abs(reg2.f_min - fc) < 0.1 * fc
    assert reg2.gamma_tilde_c == pytest.approx(reg2.f_min**2 * p.L / 9.81)
    # the model's lid line rises with f, within 15 % of the analytic estimate
    finite = np.isfinite(b.lid_gamma_model)
    assert finite.all()
    assert np.all(np.diff(b.lid_gamma_model) > -0.05)
    assert np.all(np.abs(b.lid_gamma_model / b.lid_gamma_analytic - 1) < 0.15)
    d = b.to_list()[0]
    assert set(d) == {
        "periodicity",
        "orbit_class",
        "class",  # the old name of orbit_class, kept for one release
        "sticking",
        "n_cells",
        "f_min",
        "gamma_tilde_c",
        "edges",
    }


def test_min_width_moves_the_onset():
    p = wg.preset("A")
    f = np.arange(30.0, 80.0 + 1e-9, 1.0)
    g = np.arange(8.0, 30.0 + 1e-9, 0.1)
    ds = wg.diagram(p, f, g, progress=False)
    lo = wg.boundaries(ds, params=p, min_width=0.0, refine=False)
    hi = wg.boundaries(ds, params=p, min_width=2.0, refine=False)
    r_lo = max(lo.select(periodicity=3, orbit_class="II", sticking=True), key=lambda r: r.n_cells)
    r_hi = max(hi.select(periodicity=3, orbit_class="II", sticking=True), key=lambda r: r.n_cells)
    assert r_hi.f_min is not None
    assert r_hi.f_min > r_lo.f_min


# --- lower edges, the selection, the defaults and the bad inputs of boundaries() -------------


def _cell_key(p, f, g):
    r = wg.periodicity(p, f, g)
    return (r.attractor_period, bool(r.lid_contact), r.state == "sticking")


def test_lower_edges_are_refined_to_the_transition(instant):
    """Each refined lower edge is within tol/2 of the model's transition (the model itself,
    not boundaries(), is the oracle): tol above it the cell is in the region, tol below not;
    the band of period 2 starts at the analytic upper edge of period 1."""
    p, ds, b = instant
    tol = 1e-4
    for T in (2, 3, 4):
        reg = max(b.select(periodicity=T, orbit_class="I", sticking=True), key=lambda r: r.n_cells)
        for e in reg.edges[::3]:
            assert _cell_key(p, e.f, e.gamma_low + tol) == (T, False, True), (T, e)
            assert _cell_key(p, e.f, e.gamma_low - tol) != (T, False, True), (T, e)
            assert e.gamma_low < e.gamma_high
            if T == 2:
                assert abs(e.gamma_low - float(class1_band_edge(1, p.n))) <= tol / 2


def test_default_tolerance_is_one_thousandth(instant):
    """boundaries() refines to tol = 1e-3 by default: the edges of the band of period 2
    within 5e-4 of the analytic band edges."""
    p, ds, _ = instant
    b = wg.boundaries(ds, params=p)
    reg = max(b.select(periodicity=2, orbit_class="I", sticking=True), key=lambda r: r.n_cells)
    for e in reg.edges:
        assert abs(e.gamma_high - float(class1_band_edge(2, p.n))) <= 5e-4
        assert abs(e.gamma_low - float(class1_band_edge(1, p.n))) <= 5e-4


@pytest.fixture(scope="module")
def willett():
    p = wg.preset("A")
    ds = wg.diagram(p, np.arange(20.0, 80.0 + 1e-9, 5.0), np.arange(0.0, 30.0, 0.25))
    return p, ds, wg.boundaries(ds, refine=False)


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"sticking": False},
        {"sticking": True},
        {"orbit_class": "II"},
        {"periodicity": 2},
        {"periodicity": 2, "orbit_class": "I"},
        {"orbit_class": "II", "sticking": True},
    ],
)
def test_select_is_the_filter_it_names(willett, kw):
    _, _, b = willett
    want = [
        r
        for r in b.regions
        if kw.get("periodicity", r.periodicity) == r.periodicity
        and kw.get("orbit_class", r.orbit_class) == r.orbit_class
        and kw.get("sticking", r.sticking) == r.sticking
    ]
    assert b.select(**kw) == want
    assert want, "the diagram has no such region: the test would check nothing"


def test_no_region_without_detachment_and_parameters_from_the_dataset(willett):
    """Cells below the detachment threshold (period 0) belong to no region; without
    ``params`` the parameter set stored in the dataset is used."""
    p, ds, b = willett
    assert (ds.state.values == 0).any()  # no detachment: attractor period -1
    assert all(r.periodicity >= 1 for r in b.regions)
    assert b.params == p
    other = wg.preset("A", rupture="instant")
    assert wg.boundaries(ds, params=other, refine=False).params == other


def test_params_from_dataset_keeps_every_non_default_value():
    from wetgranular.sweep.regions import params_from_dataset

    p = wg.preset("B", rupture="instant", container_height=0.02, contact_angle=0.3)
    ds = wg.diagram(p, [60.0], [10.0])
    assert params_from_dataset(ds) == p
    del ds.attrs["parameters"]
    with pytest.raises(InputError, match="^dataset is not allowed"):
        params_from_dataset(ds)


def _synthetic(period):
    """A diagram of one frequency row per row of ``period`` (sticking, no lid)."""
    import xarray as xr

    period = np.asarray(period)
    f = 40.0 + np.arange(period.shape[0])
    g = 5.0 + 0.5 * np.arange(period.shape[1])
    dims = ("f", "gamma")
    return xr.Dataset(
        {
            "state": (dims, np.where(period > 0, 1, 0)),
            "attractor_period": (dims, period),
            "lid_contact": (dims, np.zeros(period.shape, dtype=bool)),
        },
        coords={"f": f, "gamma": g},
    )


def test_regions_of_four_cells_are_kept_by_default_three_are_not():
    ds = _synthetic([[1, 1, 0, 2, 2, 0, 3, 0], [1, 1, 0, 2, 0, 0, 3, 0]])
    b = wg.boundaries(ds, params=wg.preset("A"), refine=False)
    assert sorted((r.periodicity, r.n_cells) for r in b.regions) == [(1, 4)]
    b2 = wg.boundaries(ds, params=wg.preset("A"), refine=False, min_cells=2)
    assert sorted((r.periodicity, r.n_cells) for r in b2.regions) == [(1, 4), (2, 3), (3, 2)]
    for e in b.regions[0].edges:
        assert (e.gamma_low, e.gamma_high, e.cells) == (5.0, 5.5, 2)


def test_no_analytic_lid_line_for_a_drive_that_is_not_a_sine():
    p = wg.preset("A", drive="2:0.3:0")
    ds = wg.diagram(p, [40.0, 60.0], np.arange(5.0, 25.0, 0.5))
    b = wg.boundaries(ds, refine=False)
    assert np.isnan(b.lid_gamma_analytic).all()
    assert np.isfinite(
        wg.boundaries(wg.diagram(wg.preset("A"), [40.0], [5.0, 6.0])).lid_gamma_analytic
    ).all()


def test_onset_needs_min_width_of_gamma_coverage_on_short_grids():
    """f_min is the first frequency where a region covers min_width in Gamma: on a grid of
    two values 0.5 apart a region in both cells covers 1.0; a single value covers nothing."""
    two = _synthetic([[0, 0], [2, 2]])
    (reg,) = wg.boundaries(two, params=wg.preset("A"), refine=False, min_cells=1).regions
    assert reg.f_min == 41.0
    one = _synthetic([[2], [2]])
    (reg,) = wg.boundaries(one, params=wg.preset("A"), refine=False, min_cells=1).regions
    assert reg.f_min is None
    (reg,) = wg.boundaries(
        one, params=wg.preset("A"), refine=False, min_cells=1, min_width=0.0
    ).regions
    assert reg.f_min == 40.0


def test_edges_at_the_grid_ends_are_refined_inside_and_kept_at_the_ends():
    """Instant rupture, no lid, f = 60 Hz: the band of period 2 lies between the analytic
    edges 7.33 and 9.13.  On a grid 7.3, 7.4, ..., 9.2 its cells are 7.4-9.1, one cell from
    either end: both edges are refined to the analytic ones.  On a grid starting at 7.5
    inside the band its lower edge stays the first grid value."""
    p = wg.preset("A", rupture="instant", container_height=100.0)
    lo_edge, hi_edge = (float(class1_band_edge(T, p.n)) for T in (1, 2))
    assert 7.3 < lo_edge < 7.4
    assert 9.1 < hi_edge < 9.2
    g = np.round(np.arange(7.3, 9.2 + 1e-9, 0.1), 10)
    b = wg.boundaries(wg.diagram(p, [60.0], g), params=p, tol=1e-4)
    (e,) = b.select(periodicity=2, orbit_class="I", sticking=True)[0].edges
    assert abs(e.gamma_low - lo_edge) <= 0.5e-4
    assert abs(e.gamma_high - hi_edge) <= 0.5e-4
    inside = np.round(np.arange(7.5, 9.2 + 1e-9, 0.1), 10)
    b = wg.boundaries(wg.diagram(p, [60.0], inside), params=p, tol=1e-4)
    (e,) = b.select(periodicity=2, orbit_class="I", sticking=True)[0].edges
    assert e.gamma_low == 7.5
    assert abs(e.gamma_high - hi_edge) <= 0.5e-4


def test_region_kind_from_state_and_lid_contact():
    """A sticking orbit without lid contact is class I and sticking; a periodic one with
    lid contact is class II and not sticking (synthetic cells, four of each)."""
    import xarray as xr

    period = np.array([[3, 3, 3, 3, 0, 2, 2, 2, 2]])
    state = np.array([[1, 1, 1, 1, 0, 2, 2, 2, 2]])
    lid = np.array([[False] * 5 + [True] * 4])
    dims = ("f", "gamma")
    ds = xr.Dataset(
        {"state": (dims, state), "attractor_period": (dims, period), "lid_contact": (dims, lid)},
        coords={"f": [50.0], "gamma": 5.0 + 0.5 * np.arange(9)},
    )
    b = wg.boundaries(ds, params=wg.preset("A"), refine=False)
    kinds = sorted((r.periodicity, r.orbit_class, r.sticking, r.n_cells) for r in b.regions)
    assert kinds == [(2, "II", False, 4), (3, "I", True, 4)]


def _with_lid(period, lid):
    ds = _synthetic(period)
    ds["lid_contact"] = (("f", "gamma"), np.asarray(lid, dtype=bool))
    return ds


def test_lid_line_on_the_grid_without_refinement():
    """Model lid line: the first Gamma of each frequency with lid contact; NaN without."""
    lid = [
        [False, False, True, True, True],
        [True, True, True, True, True],
        [False, False, False, False, False],
        [False, True, False, True, True],
    ]
    ds = _with_lid(np.full((4, 5), 2), lid)
    b = wg.boundaries(ds, params=wg.preset("A"), refine=False)
    assert b.lid_gamma_model[:2].tolist() == [6.0, 5.0]
    assert np.isnan(b.lid_gamma_model[2])
    assert b.lid_gamma_model[3] == 5.5
    assert b.lid_f.tolist() == [40.0, 41.0, 42.0, 43.0]
    assert (b.gamma_min, b.gamma_max) == (5.0, 7.0)  # the scanned Gamma range


def test_refined_lid_line_is_the_models_transition():
    """The refined lid line lies within tol/2 of the Gamma where the model's orbit first
    touches the lid (oracle: the model at lid line +- tol)."""
    p = wg.preset("A")
    f = [30.0, 55.0]
    ds = wg.diagram(p, f, np.arange(8.0, 24.0, 0.5))
    tol = 1e-3
    b = wg.boundaries(ds, params=p, tol=tol)
    for fv, g_lid in zip(f, b.lid_gamma_model, strict=True):
        assert wg.periodicity(p, fv, g_lid + tol).lid_contact
        assert not wg.periodicity(p, fv, g_lid - tol).lid_contact
    # at 20 Hz the orbit touches the lid from the first grid value on: that is the line
    low = wg.boundaries(wg.diagram(p, [20.0, 30.0], np.arange(8.0, 24.0, 0.5)), params=p)
    assert low.lid_gamma_model[0] == 8.0
    assert np.isfinite(low.lid_gamma_model[1])
    assert low.lid_gamma_model[1] > 8.5


def test_onset_at_exactly_min_width_of_coverage():
    """Two cells 0.5 apart cover exactly 1.0 in Gamma: min_width = 1.0 is reached."""
    ds = _synthetic([[0, 0, 0], [2, 2, 0], [2, 2, 2]])
    (reg,) = wg.boundaries(
        ds, params=wg.preset("A"), refine=False, min_cells=1, min_width=1.0
    ).regions
    assert reg.f_min == 41.0
    (reg,) = wg.boundaries(
        ds, params=wg.preset("A"), refine=False, min_cells=1, min_width=1.5
    ).regions
    assert reg.f_min == 42.0


def test_regions_are_listed_by_class_period_sticking_first_then_size():
    import xarray as xr

    period = np.array([[2, 2, 0, 2, 2, 2, 0, 2, 2, 0, 1, 1]])
    state = np.array([[2, 2, 0, 1, 1, 1, 0, 1, 1, 0, 1, 1]])
    dims = ("f", "gamma")
    ds = xr.Dataset(
        {
            "state": (dims, state),
            "attractor_period": (dims, period),
            "lid_contact": (dims, np.zeros(period.shape, dtype=bool)),
        },
        coords={"f": [50.0], "gamma": 5.0 + 0.5 * np.arange(12)},
    )
    b = wg.boundaries(ds, params=wg.preset("A"), refine=False, min_cells=1)
    order = [(r.periodicity, r.sticking, r.n_cells) for r in b.regions]
    assert order == [(1, True, 2), (2, True, 3), (2, True, 2), (2, False, 2)]
