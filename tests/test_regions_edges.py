"""Edge refinement: the tol/2 contract of refine_edges and model_edge, both edge sides.

A synthetic classifier stands in for the model where the exact transitions must be known
(``compute_points`` is replaced); the real model is used for the contract at one point.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wetgranular as wg
import wetgranular.sweep.blocks as blocks
from wetgranular.base.errors import InputError
from wetgranular.calibration.fit import gamma_grid, model_edge
from wetgranular.sweep.regions import refine_edges


# --------------------------------------------------------------------------- refine_edges
@settings(max_examples=300, deadline=None)
@given(
    x_star=st.floats(0.0, 1.0),
    width=st.floats(1e-3, 5.0),
    frac=st.floats(0.0, 1.0),
    tol=st.floats(1e-9, 1e-1),
    upper=st.booleans(),
)
def test_refine_edges_lands_within_half_a_tolerance(x_star, width, frac, tol, upper):
    """Upper edge: inside below x*, outside above; lower edge: the other way round."""
    below, above = x_star - frac * width, x_star + (1 - frac) * width
    inside, outside = (below, above) if upper else (above, below)
    calls = []

    def pred(f, g):
        calls.append(g.copy())
        return g <= x_star if upper else g >= x_star

    out = refine_edges(np.array([50.0]), np.array([inside]), np.array([outside]), pred, tol)
    assert abs(out[0] - x_star) <= tol / 2 * (1 + 1e-9) + 4e-16
    # no more bisection steps than needed for a bracket of width <= tol
    w = abs(outside - inside)
    need = max(0, math.ceil(math.log2(w / tol))) if w > tol else 0
    assert len(calls) == need


def test_refine_edges_many_edges_at_once_and_empty_input():
    x = np.array([0.3, 2.7, 5.05])
    inside = np.array([0.0, 3.0, 5.0])
    outside = np.array([1.0, 2.0, 5.5])

    def pred(f, g):
        return np.where(f > 0, g <= x, g >= x)  # f > 0: upper edges, else lower

    f = np.array([1.0, -1.0, 1.0])
    out = refine_edges(f, inside, outside, pred, 1e-6)
    np.testing.assert_allclose(out, x, rtol=0, atol=0.5e-6)
    assert refine_edges(np.array([]), np.array([]), np.array([]), pred, 1e-3).size == 0
    # a bracket already narrower than tol is returned as its midpoint, without evaluation
    same = refine_edges(np.array([1.0]), np.array([0.3]), np.array([0.3005]), None, 1e-3)
    assert same.tolist() == [pytest.approx(0.30025, abs=1e-15)]


# --------------------------------------------------------------------------- gamma_grid
def test_gamma_grid_values_and_limits():
    np.testing.assert_allclose(gamma_grid((2.0, 3.0), 0.5), [2.0, 2.5, 3.0], rtol=0, atol=0)
    assert gamma_grid((0.0, 1.0), 0.3).tolist() == pytest.approx([0.0, 0.3, 0.6, 0.9])
    assert gamma_grid((0.0, 0.1), 0.05).size == 3
    assert gamma_grid((0.0, 200_000.0), 1.0).size == 200_001
    for bad, name in [
        (((0.0, 0.1), 0.06), "step"),  # 2 values
        (((0.0, 200_001.0), 1.0), "step"),  # 200002 values
        (((-1.0, 1.0), 0.1), "gamma_range"),
        (((1.0, 1.0), 0.1), "gamma_range"),
        (((0.0, math.inf), 0.1), "gamma_range"),
        (((0.0,), 0.1), "gamma_range"),
        (((0.0, 1.0), math.nan), "step"),
        (((0.0, 1.0), -0.1), "step"),
        (((0.0, 1.0), 0.0), "step"),
        (((0.0, 1.0), math.inf), "step"),
    ]:
        with pytest.raises(InputError, match=f"^{name}="):
            gamma_grid(*bad)


# --------------------------------------------------------------------------- model_edge
# Synthetic diagram, the same at every f but shifted by 0.01 (f - 60): period 1 below 4.23,
# period 2 (class I) up to 7.71, chaos (0) up to 8.05, period 2 again up to 11.37, then
# period 3, touching the lid (class II) from 13.1.
EDGES = (4.23, 7.71, 8.05, 11.37, 13.1)


def _classify(f, g):
    x = g - 0.01 * (f - 60.0)
    per = np.select(
        [x < EDGES[0], x < EDGES[1], x < EDGES[2], x < EDGES[3]], [1, 2, 0, 2], default=3
    )
    return {
        "attractor_period": per.astype(np.int64),
        "lid_contact": (x >= EDGES[4]).astype(np.int8),
        "state": np.ones_like(per),
    }


@pytest.fixture
def synthetic(monkeypatch):
    calls = []

    def fake(params, f, g, **kw):
        calls.append(len(np.atleast_1d(f)))
        return _classify(np.asarray(f, dtype=float), np.asarray(g, dtype=float))

    monkeypatch.setattr(blocks, "compute_points", fake)
    return calls


P = wg.preset("A")


@pytest.mark.parametrize(
    ("k", "edge", "near", "cls", "exact"),
    [
        (2, "lower", 4.0, "", EDGES[0]),
        (2, "upper", 7.0, "", EDGES[1]),
        (2, "lower", 8.4, "", EDGES[2]),  # the nearer run's lower edge, not the first run
        (2, "upper", 12.0, "I", EDGES[3]),
        (1, "upper", 4.5, "I", EDGES[0]),
        (3, "lower", 11.0, "", EDGES[3]),
        (3, "lower", 12.5, "II", EDGES[4]),  # class II run starts at the lid line
        (3, "upper", 11.8, "I", EDGES[4]),  # class I part of period 3 ends at the lid line
    ],
)
@pytest.mark.parametrize("tol", [1e-3, 1e-6])
def test_model_edge_is_within_tol_over_two_of_the_transition(
    synthetic, k, edge, near, cls, exact, tol
):
    for f in (60.0, 87.0):
        out = model_edge(P, f, k, edge, near, edge_class=cls, step=0.05, tol=tol)
        assert out.shape == (1,)
        assert abs(out[0] - (exact + 0.01 * (f - 60.0))) <= tol / 2 * (1 + 1e-9)


def test_model_edge_nan_when_missing_or_at_the_range_end(synthetic):
    f = [60.0] * 5
    k = [5, 1, 3, 3, 2]
    e = ["lower", "lower", "upper", "upper", "lower"]
    near = [5.0, 1.0, 30.0, 12.0, 9.0]
    cls = ["", "", "II", "", "II"]
    out = model_edge(P, f, k, e, near, edge_class=cls, gamma_range=(0.0, 20.0), step=0.05)
    assert math.isnan(out[0])  # no period-5 run
    assert math.isnan(out[1])  # period 1 starts at the range start
    assert math.isnan(out[2])  # period 3 class II runs to the range end
    assert math.isnan(out[3])  # the same run without a class
    assert math.isnan(out[4])  # no class II period-2 run
    inner = model_edge(P, 60.0, 1, "lower", 1.0, gamma_range=(0.5, 20.0), step=0.05)
    assert math.isnan(inner[0])  # still the range start: cell 0 begins the run
    shifted = model_edge(P, 60.0, 2, "lower", 4.0, gamma_range=(0.0, 5.0), step=0.05)
    assert abs(shifted[0] - EDGES[0]) <= 0.5e-4


def test_model_edge_scans_each_distinct_frequency_once(synthetic):
    out = model_edge(P, [60.0, 60.0, 70.0], 2, ["lower", "upper", "lower"], [4.0, 7.0, 4.0])
    grid = gamma_grid((0.0, 40.0), 0.05).size
    assert synthetic[0] == 2 * grid  # one scan over the two distinct frequencies
    assert all(c == 3 for c in synthetic[1:])  # then bisection of all three edges at once
    np.testing.assert_allclose(out, [EDGES[0], EDGES[1], EDGES[0] + 0.1], rtol=0, atol=5e-5)


def test_model_edge_bad_tolerance(synthetic):
    for tol in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(InputError, match="^tol="):
            model_edge(P, 60.0, 2, "lower", 4.0, tol=tol)


@pytest.mark.slow
@pytest.mark.parametrize(("edge", "near"), [("lower", 9.8), ("upper", 12.0)])
def test_model_edge_contract_on_the_real_model(edge, near):
    """Preset A at 60 Hz, class I period 2: the classification changes within tol/2."""
    from wetgranular.sweep.blocks import compute_points

    tol = 1e-4
    e = float(model_edge(P, 60.0, 2, edge, near, edge_class="I", tol=tol)[0])
    assert math.isfinite(e)
    lo, hi = e - tol / 2 * 1.001, e + tol / 2 * 1.001
    out = compute_points(P, np.array([60.0, 60.0]), np.array([lo, hi]))
    per = out["attractor_period"].tolist()
    inside = [p == 2 and not lid for p, lid in zip(per, out["lid_contact"], strict=True)]
    assert inside == ([False, True] if edge == "lower" else [True, False])


@pytest.mark.parametrize(
    ("edge", "near", "exact"),
    [
        # runs of period 2 start at the cells 4.25 and 8.05: grid boundaries 4.225 and 8.025,
        # 6.125 between them; they end at the cells 7.70 and 11.35: boundaries 7.725, 11.375
        ("lower", 6.12, EDGES[0]),
        ("lower", 6.13, EDGES[2]),
        ("upper", 9.54, EDGES[1]),
        ("upper", 9.56, EDGES[3]),
    ],
)
def test_model_edge_takes_the_run_whose_grid_boundary_is_nearest(synthetic, edge, near, exact):
    """The grid boundary of a run lies half a step outside its end cell; near_gamma just
    either side of the midpoint between two runs' boundaries picks one run or the other."""
    out = model_edge(P, 60.0, 2, edge, near, step=0.05, tol=1e-6)
    assert abs(out[0] - exact) <= 0.5e-6


def test_model_edge_one_cell_from_the_range_ends_is_refined(synthetic):
    """A run beginning at the second grid value or ending at the last-but-one is interior:
    its edge is refined (the grid's end cells are not)."""
    low = model_edge(P, 60.0, 2, "lower", 4.2, gamma_range=(4.2, 20.0), step=0.05)
    assert abs(low[0] - EDGES[0]) <= 0.5e-4
    high = model_edge(P, 60.0, 2, "upper", 7.7, gamma_range=(0.0, 7.75), step=0.05)
    assert abs(high[0] - EDGES[1]) <= 0.5e-4
