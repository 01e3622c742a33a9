"""Contracts of ``boundaries``, ``select``, ``params_from_dataset``, ``gamma_grid`` and
``model_edge`` on hand-built diagrams whose regions, edges and lid line are known exactly.

The diagrams are built cell by cell (or from a piecewise classifier with transitions between
grid points); where the edges are refined, ``compute_points`` is replaced by the same
classifier, so the exact transitions are known without the model.  Written against the
surviving mutants of ``make mutation`` (issue 11).
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
import xarray as xr

import wetgranular as wg
import wetgranular.sweep.blocks as blocks
from wetgranular.base.errors import InputError
from wetgranular.calibration.fit import gamma_grid, model_edge
from wetgranular.sweep.regions import Edge, Region, boundaries, params_from_dataset

P = wg.preset("A")
CHAOTIC, STICKING, PERIODIC = 3, 1, 2  # sweep.STATE_FLAGS codes


def _dataset(f, g, period, state, lid, params=P):
    """A diagram dataset with the variables ``boundaries`` reads."""
    f = np.asarray(f, dtype=float)
    g = np.asarray(g, dtype=float)
    dims = ("f", "gamma")
    shape = (f.size, g.size)
    return xr.Dataset(
        {
            "state": (dims, np.broadcast_to(state, shape).astype(np.int8)),
            "attractor_period": (dims, np.broadcast_to(period, shape).astype(np.int16)),
            "lid_contact": (dims, np.broadcast_to(lid, shape).astype(bool)),
        },
        coords={"f": f, "gamma": g},
        attrs={"parameters": json.dumps(params.to_dict(), sort_keys=True)},
    )


def _patch(monkeypatch, classify):
    calls = []

    def fake(params, f, g, **kw):
        f = np.asarray(f, dtype=float)
        g = np.asarray(g, dtype=float)
        calls.append(f.size)
        return classify(f, g)

    monkeypatch.setattr(blocks, "compute_points", fake)
    return calls


def _from(classify, f, g):
    """The diagram of a classifier on the grid f x g."""
    ff, gg = np.meshgrid(np.asarray(f, float), np.asarray(g, float), indexing="ij")
    out = {k: v.reshape(ff.shape) for k, v in classify(ff.ravel(), gg.ravel()).items()}
    return _dataset(f, g, out["attractor_period"], out["state"], out["lid_contact"])


def _key(r):
    return (r.periodicity, r.orbit_class, r.sticking)


# --------------------------------------------------------------------------- bands
# Five frequencies, Gamma 1.0 .. 3.4 step 0.1; every transition shifts by s = 0.01 (f - 60):
#   chaos (no lid) below 1.04 + s at f >= 61 (at 60 Hz the period-1 band starts at the grid
#   start), period 1 sticking up to 1.55, period 2 non-sticking up to 2.23, period 2 sticking
#   up to 2.85, period 3 sticking up to 3.33 (at 60 Hz to the grid end), then period 4
#   (sticking, only the last grid cell of f = 61..64: exactly 4 cells).
F_BANDS = np.array([60.0, 61.0, 62.0, 63.0, 64.0])
G_BANDS = np.round(1.0 + 0.1 * np.arange(25), 10)


def _bands(f, g):
    s = 0.01 * (f - 60.0)
    x = g - s
    above = f > 60.5
    conds = [(x < 1.04) & above, x < 1.55, x < 2.23, x < 2.85, (x < 3.33) | ~above]
    per = np.select(conds, [0, 1, 2, 2, 3], default=4)
    state = np.select(conds, [CHAOTIC, STICKING, PERIODIC, STICKING, STICKING], STICKING)
    return {
        "attractor_period": per.astype(np.int64),
        "lid_contact": np.zeros(per.shape, np.int8),
        "state": state.astype(np.int8),
    }


def _expected_bands(f):
    """(periodicity, class, sticking) -> [(gamma_low, gamma_high)] per row, exact edges."""
    s = 0.01 * (f - 60.0)
    g0, g1 = G_BANDS[0], G_BANDS[-1]
    out = {
        (1, "I", True): [(g0 if fi < 60.5 else 1.04 + si, 1.55 + si) for fi, si in zip(f, s)],
        (2, "I", False): [(1.55 + si, 2.23 + si) for si in s],
        (2, "I", True): [(2.23 + si, 2.85 + si) for si in s],
        (3, "I", True): [(2.85 + si, g1 if fi < 60.5 else 3.33 + si) for fi, si in zip(f, s)],
        (4, "I", True): [(3.33 + si, g1) for si in s[1:]],
    }
    return out


@pytest.fixture
def bands(monkeypatch):
    calls = _patch(monkeypatch, _bands)
    ds = _from(_bands, F_BANDS, G_BANDS)
    calls.clear()
    return ds, calls


def test_default_refinement_puts_every_edge_within_half_a_millesimal(bands):
    """Default tol = 1e-3: each interior edge within 5e-4 of the transition, both sides; an
    edge on the grid border (first or last Gamma) is the border value, not refined."""
    ds, _ = bands
    b = boundaries(ds, params=P)
    want = _expected_bands(F_BANDS)
    assert sorted(_key(r) for r in b.regions) == sorted(want)
    for r in b.regions:
        exp = want[_key(r)]
        assert [e.f for e in r.edges] == F_BANDS[-len(exp) :].tolist()
        for e, (lo, hi) in zip(r.edges, exp, strict=True):
            for got, true in ((e.gamma_low, lo), (e.gamma_high, hi)):
                if true in (G_BANDS[0], G_BANDS[-1]):
                    assert got == true, (r, e)
                else:
                    assert abs(got - true) <= 0.5e-3, (r, e)
    assert (b.gamma_min, b.gamma_max) == (1.0, 3.4)


def test_tighter_tolerance_and_unrefined_grid_edges(bands):
    ds, calls = bands
    b = boundaries(ds, params=P, tol=1e-6)
    for r in b.regions:
        for e, (lo, hi) in zip(r.edges, _expected_bands(F_BANDS)[_key(r)], strict=True):
            assert abs(e.gamma_low - lo) <= 0.5e-6 or e.gamma_low == lo
            assert abs(e.gamma_high - hi) <= 0.5e-6 or e.gamma_high == hi
    # all edges bisected at once: ceil(log2(0.1 / 1e-6)) = 17 classifier calls, no more
    assert len(calls) == math.ceil(math.log2(0.1 / 1e-6))
    calls.clear()
    grid = boundaries(ds, params=P, refine=False)
    assert calls == []  # refine=False never evaluates the model
    p1 = grid.select(periodicity=1)[0]
    assert [(e.gamma_low, e.gamma_high) for e in p1.edges] == [(1.0, 1.5)] + [(1.1, 1.5)] * 4
    assert [e.cells for e in p1.edges] == [6, 5, 5, 5, 5]
    assert p1.n_cells == 26


def test_min_cells_default_keeps_a_region_of_four_cells(bands):
    ds, _ = bands
    b = boundaries(ds, params=P, refine=False)
    (p4,) = b.select(periodicity=4)
    assert p4.n_cells == 4
    assert [e.f for e in p4.edges] == [61.0, 62.0, 63.0, 64.0]
    assert boundaries(ds, params=P, min_cells=5, refine=False).select(periodicity=4) == []


def test_select_filters_on_stickiness(bands):
    ds, _ = bands
    b = boundaries(ds, params=P, refine=False)
    assert [_key(r) for r in b.select(sticking=False)] == [(2, "I", False)]
    assert sorted(_key(r) for r in b.select(sticking=True)) == [
        (1, "I", True),
        (2, "I", True),
        (3, "I", True),
        (4, "I", True),
    ]
    assert [_key(r) for r in b.select(periodicity=2, sticking=False)] == [(2, "I", False)]
    assert b.select(orbit_class="II") == []
    assert len(b.select()) == 5


# --------------------------------------------------------------------------- tiny grids
# f = 10, 20, 30, 40 Hz; Gamma 0, 0.25, .., 1.5 (step exact in binary).  '2' is a period-2
# sticking staircase (1, 2, 3, 4 cells per row, 10 cells), '3' a separate period-2 sticking
# block of 2 cells and a single period-5 cell; every other cell is chaotic (period 0) and
# touches the lid.
STAIRS = [
    "2......",
    "22...55",
    "222....",
    "2222.b.",
]
F_T = [10.0, 20.0, 30.0, 40.0]
G_T = 0.25 * np.arange(7)


def _tiny():
    per = np.zeros((4, 7), int)
    state = np.full((4, 7), CHAOTIC)
    lid = np.ones((4, 7), bool)
    for i, row in enumerate(STAIRS):
        for j, c in enumerate(row):
            if c in "25":
                per[i, j], state[i, j], lid[i, j] = int(c), STICKING, False
            elif c == "b":
                per[i, j], state[i, j], lid[i, j] = 2, STICKING, False
    return _dataset(F_T, G_T, per, state, lid)


def test_labels_sizes_and_onset_on_a_hand_built_grid():
    ds = _tiny()
    b = boundaries(ds, params=P, min_cells=1, refine=False)
    # no region for chaotic cells, even those touching the lid
    assert sorted((r.periodicity, r.orbit_class, r.sticking, r.n_cells) for r in b.regions) == [
        (2, "I", True, 1),
        (2, "I", True, 10),
        (5, "I", True, 2),
    ]
    big = b.select(periodicity=2)[0]  # the larger of two equal-kind regions comes first
    assert big.n_cells == 10
    assert [e.cells for e in big.edges] == [1, 2, 3, 4]
    assert [(e.gamma_low, e.gamma_high) for e in big.edges] == [
        (0.0, 0.0),
        (0.0, 0.25),
        (0.0, 0.5),
        (0.0, 0.75),
    ]
    # onset: first column covering >= 0.5 of Gamma: 2 cells * 0.25 at 20 Hz (equality counts)
    assert big.f_min == 20.0
    assert big.gamma_tilde_c == pytest.approx(20.0**2 * P.L / P.gravity, rel=1e-12, abs=0)
    assert boundaries(ds, params=P, min_width=0.75, refine=False).select(periodicity=2)[
        0
    ].f_min == (30.0)
    assert boundaries(ds, params=P, min_width=1.01, refine=False).regions[0].f_min is None
    assert boundaries(ds, params=P, min_width=1.01, refine=False).regions[0].gamma_tilde_c is None
    # min_cells: 0 keeps every region (and no empty one), 2 drops the single cell
    assert [r.n_cells for r in boundaries(ds, params=P, min_cells=0, refine=False).regions] == [
        10,
        1,
        2,
    ]
    assert sorted(
        r.n_cells for r in boundaries(ds, params=P, min_cells=2, refine=False).regions
    ) == [
        2,
        10,
    ]


def test_regions_are_listed_by_class_periodicity_stickiness_then_size():
    per = np.array([[1, 1, 0, 2, 2, 0, 2], [1, 1, 0, 2, 2, 0, 2], [1, 0, 0, 2, 2, 0, 0]])
    state = np.where(per > 0, STICKING, CHAOTIC)
    state[:, 3:5] = PERIODIC  # the larger period-2 block is non-sticking
    lid = np.zeros(per.shape, bool)
    lid[:, 0:2] = True  # the period-1 block touches the lid: class II
    ds = _dataset([1.0, 2.0, 3.0], 0.5 * np.arange(7), per, state, lid)
    b = boundaries(ds, params=P, min_cells=1, refine=False)
    order = [(r.orbit_class, r.periodicity, r.sticking, r.n_cells) for r in b.regions]
    assert order == [("I", 2, True, 2), ("I", 2, False, 6), ("II", 1, True, 5)]
    assert [d["n_cells"] for d in b.to_list()] == [2, 6, 5]


def test_onset_with_one_or_two_gamma_values():
    """A single Gamma value covers no Gamma width (no grid step); two values give the step."""
    one = _dataset(F_T, [5.0], 1, STICKING, False)
    reg = boundaries(one, params=P, refine=False).regions[0]
    assert (reg.n_cells, reg.f_min) == (4, None)
    assert boundaries(one, params=P, min_width=0.0, refine=False).regions[0].f_min == 10.0
    two = _dataset(F_T, [5.0, 5.5], 1, STICKING, False)
    reg = boundaries(two, params=P, refine=False).regions[0]
    assert (reg.n_cells, reg.f_min) == (8, 10.0)  # 2 cells * 0.5 >= 0.5
    assert boundaries(two, params=P, min_width=1.001, refine=False).regions[0].f_min is None


# --------------------------------------------------------------------------- lid line
# Lid contact per frequency: never (60 Hz), from 1.05 (between the first two grid values),
# from 2.47, from the first grid value (63 Hz).
LID_FROM = {60.0: math.inf, 61.0: 1.05, 62.0: 2.47, 63.0: -math.inf}


def _lid(f, g):
    start = np.array([LID_FROM[float(x)] for x in f])
    per = np.ones(f.shape, np.int64)
    return {
        "attractor_period": per,
        "lid_contact": (g >= start).astype(np.int8),
        "state": np.full(f.shape, STICKING, np.int8),
    }


def test_lid_line_is_refined_between_the_first_lid_cell_and_the_one_below(monkeypatch):
    f = [60.0, 61.0, 62.0, 63.0]
    _patch(monkeypatch, _lid)
    ds = _from(_lid, f, G_BANDS)
    b = boundaries(ds, params=P, tol=1e-5)
    assert b.lid_f.tolist() == f
    got = b.lid_gamma_model
    assert math.isnan(got[0])  # no lid contact at this frequency
    assert abs(got[1] - 1.05) <= 0.5e-5
    assert abs(got[2] - 2.47) <= 0.5e-5
    assert got[3] == 1.0  # lid from the first Gamma: the grid start, not refined
    grid = boundaries(ds, params=P, refine=False).lid_gamma_model
    assert math.isnan(grid[0])
    assert grid[1:].tolist() == [1.1, 2.5, 1.0]
    # analytic line of model.md section 5, sqrt(8 pi^2 f^2 L / g + (n + 1)^2)
    fa = np.array(f)
    want = np.sqrt(8 * math.pi**2 * fa**2 * P.L / 9.81 + (P.n + 1) ** 2)
    np.testing.assert_allclose(b.lid_gamma_analytic, want, rtol=1e-12, atol=0)


def test_no_analytic_lid_line_for_a_non_sine_drive(caplog):
    p = wg.preset("A", drive="2:0.3:0")
    ds = _dataset(F_T, G_T, 1, STICKING, False, params=p)
    with caplog.at_level("INFO", logger="wetgranular.sweep.regions"):
        b = boundaries(ds, refine=False)
    assert b.params == p
    assert b.lid_gamma_analytic.shape == (4,)
    assert np.isnan(b.lid_gamma_analytic).all()
    assert "not a pure sine" in caplog.text


# --------------------------------------------------------------------------- inputs, params
def test_parameters_round_trip_through_a_diagram_file_attribute():
    p = wg.preset("B", contact_angle=0.3, rupture="instant")
    assert p != wg.preset("B")
    ds = wg.diagram(p, f=[60.0], gamma=[10.0], progress=False)
    assert params_from_dataset(ds) == p
    assert boundaries(ds).params == p  # params default: the stored set
    q = wg.preset("A")
    assert boundaries(ds, params=q).params is q  # an explicit set wins
    bare = ds.copy()
    bare.attrs = {}
    with pytest.raises(InputError, match="^dataset is not allowed: it carries no wetgranular"):
        params_from_dataset(bare)


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"tol": 0.0}, "tol"),
        ({"tol": -1e-3}, "tol"),
        ({"tol": math.inf}, "tol"),
        ({"tol": math.nan}, "tol"),
        ({"min_width": -0.5}, "min_width"),
        ({"min_width": math.inf}, "min_width"),
        ({"min_width": math.nan}, "min_width"),
    ],
)
def test_bad_tolerance_or_width_is_one_input_error_line(monkeypatch, kw, name):
    _patch(monkeypatch, _bands)
    ds = _from(_bands, F_BANDS, G_BANDS)
    with pytest.raises(InputError, match=f"^{name}=") as exc:
        boundaries(ds, params=P, **kw)
    assert "\n" not in str(exc.value)
    assert str(exc.value).endswith("> 0" if name == "tol" else ">= 0")


def test_gamma_grid_rejects_a_zero_or_negative_step_as_such():
    for step in (0.0, -0.1, -1.0, math.inf):
        with pytest.raises(InputError, match=r"^step=.* is not allowed: a number > 0$"):
            gamma_grid((0.0, 1.0), step)


def test_edges_are_values_and_regions_start_without_edges():
    e = Edge(60.0, 1.0, 2.0, 3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        e.gamma_low = 0.0  # shared between lists: edges cannot change under a reader
    assert {e, Edge(60.0, 1.0, 2.0, 3)} == {e}
    r = Region(
        periodicity=2, orbit_class="I", sticking=True, n_cells=0, f_min=None, gamma_tilde_c=None
    )
    assert r.to_dict()["edges"] == []
    r.edges.append(e)
    assert Region(2, "I", True, 0, None, None).edges == []  # no shared default list


# --------------------------------------------------------------------------- model_edge
# Gamma grid 0 .. 2 step 0.1 (21 cells), f-independent: period 5 below 0.05, 1 up to 0.43,
# 2 up to 0.77, 3 up to 1.12, 2 up to 1.46, 3 up to 1.93, then 6 (only the last cell, 2.0).
ME = (0.05, 0.43, 0.77, 1.12, 1.46, 1.93)


def _steps(f, g):
    per = np.select([g < x for x in ME], [5, 1, 2, 3, 2, 3], default=6)
    return {
        "attractor_period": per.astype(np.int64),
        "lid_contact": np.zeros(per.shape, np.int8),
        "state": np.full(per.shape, STICKING, np.int8),
    }


@pytest.mark.parametrize(
    ("k", "edge", "near", "exact"),
    [
        (1, "lower", 0.0, ME[0]),  # between the first two grid cells
        (3, "upper", 1.9, ME[5]),  # between the last two grid cells
        (6, "lower", 1.9, ME[5]),  # a run of the last cell alone
        # near Gamma 0.06 closer to one true edge than to the other: that run's edge
        (2, "upper", 0.5 * (ME[2] + ME[4]) + 0.06, ME[4]),
        (2, "upper", 0.5 * (ME[2] + ME[4]) - 0.06, ME[2]),
        (2, "lower", 0.5 * (ME[1] + ME[3]) + 0.06, ME[3]),
        (2, "lower", 0.5 * (ME[1] + ME[3]) - 0.06, ME[1]),
    ],
)
def test_model_edge_near_the_range_ends_and_the_nearest_run(monkeypatch, k, edge, near, exact):
    _patch(monkeypatch, _steps)
    out = model_edge(P, 60.0, k, edge, near, gamma_range=(0.0, 2.0), step=0.1, tol=1e-4)
    assert abs(out[0] - exact) <= 0.5e-4


def test_model_edge_bisects_a_one_cell_bracket(monkeypatch):
    """One scan, then ceil(log2(step / tol)) bisection calls for all edges at once."""
    calls = _patch(monkeypatch, _steps)
    k = [2, 2, 2, 2]
    edge = ["lower", "upper", "lower", "upper"]
    near = [0.4, 0.8, 1.1, 1.5]
    out = model_edge(P, [60.0] * 4, k, edge, near, gamma_range=(0.0, 2.0), step=0.1, tol=1e-3)
    np.testing.assert_allclose(out, [ME[1], ME[2], ME[3], ME[4]], rtol=0, atol=0.5e-3)
    assert calls[0] == 21
    assert calls[1:] == [4] * math.ceil(math.log2(0.1 / 1e-3))
