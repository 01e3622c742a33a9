"""Calibration: observed-edge CSV validation, model edges, recovery of a known V_b."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.calibration import ObservedEdges, calibrate, model_edge, read_observed_edges
from wetgranular.sweep.blocks import compute_points

FREQS = (60.0, 80.0, 100.0, 120.0)
GRID = np.round(np.arange(0.0, 40.0 + 1e-9, 0.05), 10)
TRUE_FACTOR = 1.6
# Bisection bracket of the fitted model edges (calibrate's edge_tol; default 1e-4).  Points
# near an edge converge slowly to their attractor, so the last bisection steps are the dear
# ones: 1e-3 takes a third off each fit.  It is 20x below the 2 % (about 0.2 in Gamma) and the
# rms (0.02) the recovery tests allow, and 50x below the noise of the noisy test; the edges
# of the truth are still refined to 1e-4.
EDGE_TOL = 1e-3
# Brent's tolerance in ln(parameter) of the fits with their own options (default 1e-3): the
# value comes from the smoothing step's stencil (0.02 wide) after it, which is the same
BRENT_TOL = 1e-2

# The whole module is slow: tests/conftest.py runs the slow tests first, and with only some of
# them marked the module was cut in two, so that the module fixtures (the default fit, 5 s,
# and the truth) were computed once for each part.
pytestmark = pytest.mark.slow


def _synthetic_edges(params):
    """Edges of the model itself: periods 1-3 class I (lower and upper) and class II runs."""
    ff = np.repeat(FREQS, GRID.size)
    gg = np.tile(GRID, len(FREQS))
    out = compute_points(params, ff, gg)
    per = out["attractor_period"].reshape(len(FREQS), GRID.size)
    lid = out["lid_contact"].reshape(len(FREQS), GRID.size)
    f, g, k, e, c = [], [], [], [], []
    for i, fr in enumerate(FREQS):
        j = 0
        while j < GRID.size:
            m = j
            while m + 1 < GRID.size and per[i, m + 1] == per[i, j] and lid[i, m + 1] == lid[i, j]:
                m += 1
            cls = "II" if lid[i, j] else "I"
            keep = per[i, j] > 0 and (
                (cls == "I" and per[i, j] <= 3 and m - j >= 9) or (cls == "II" and m - j >= 14)
            )
            if keep:
                for side, cell, ok in (("lower", j, j > 0), ("upper", m, m < GRID.size - 1)):
                    if ok:
                        f.append(fr)
                        g.append(GRID[cell])
                        k.append(int(per[i, j]))
                        e.append(side)
                        c.append(cls)
            j = m + 1
    exact = model_edge(params, f, k, e, g, edge_class=c)
    assert np.all(np.isfinite(exact))
    return np.array(f), exact, np.array(k), np.array(e), np.array(c)


def _write_csv(path, f, g, k, e, c, sigma=None):
    head = "f_Hz,gamma,periodicity,edge,class" + (",sigma" if sigma is not None else "")
    lines = ["# synthetic edges of the model", head]
    for i in range(len(f)):
        row = f"{f[i]:.6f},{g[i]:.6f},{k[i]},{e[i]},{c[i]}"
        if sigma is not None:
            row += f",{sigma[i]:.6f}"
        lines.append(row)
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def truth():
    base = wg.preset("A")
    true = base.replace(bridge_volume=TRUE_FACTOR * base.V_b)
    return base, true, _synthetic_edges(true)


@pytest.fixture(scope="module")
def fitted(truth, tmp_path_factory):
    base, true, (f, g, k, e, c) = truth
    path = _write_csv(tmp_path_factory.mktemp("cal") / "observed.csv", f, g, k, e, c)
    observed = read_observed_edges(path)
    return calibrate(base, observed, edge_tol=EDGE_TOL)


# --------------------------------------------------------------------------- recovery
def test_synthetic_set_covers_the_requested_edges(truth):
    _, _, (f, g, k, e, c) = truth
    below = c == "I"
    for period in (1, 2, 3):
        for side in ("lower", "upper"):
            assert np.sum(below & (k == period) & (e == side)) >= 3
    assert np.sum(c == "II") >= 8
    assert len(set(f[c == "II"])) >= 3


def test_calibration_recovers_known_bridge_volume(truth, fitted):
    base, true, (f, *_rest) = truth
    res = fitted
    err = abs(res.value - true.V_b)
    assert err <= max(res.uncertainty, 0.02 * true.V_b), res.summary()
    assert abs(res.value / true.V_b - 1) < 0.02
    assert 0 < res.uncertainty < 0.05 * res.value
    assert res.n_points == res.n_used == len(f)
    assert res.rms < 0.02
    assert not res.at_bound
    assert res.initial_value == pytest.approx(base.V_b, rel=1e-12, abs=0)
    assert res.params.V_b == pytest.approx(res.value, rel=1e-12, abs=0)
    assert np.allclose(res.residuals, res.model_gamma - res.observed.gamma)


def test_noisy_edges_fit_within_three_sigma(truth):
    base, true, (f, g, k, e, c) = truth
    rng = np.random.default_rng(3)
    noisy = g + rng.normal(0.0, 0.05, g.size)
    obs = ObservedEdges.from_arrays(f, noisy, k, e, edge_class=c, sigma=np.full(g.size, 0.05))
    res = calibrate(
        base,
        obs,
        bounds=(base.V_b / 4, 4 * base.V_b),
        n_scan=9,
        edge_tol=EDGE_TOL,
        tol=BRENT_TOL,
    )
    assert abs(res.value - true.V_b) <= 3 * res.uncertainty, res.summary()
    assert res.uncertainty < 0.05 * res.value
    assert 0.02 < res.rms < 0.1


def test_calibrate_bridges_per_bead(truth):
    base, _, (f, g, k, e, c) = truth
    sub = slice(None, None, 2)
    obs = ObservedEdges.from_arrays(f[sub], g[sub], k[sub], e[sub], edge_class=c[sub])
    nb = base.bridges_per_bead
    res = calibrate(
        base,
        obs,
        parameter="bridges_per_bead",
        bounds=(nb / 4, 4 * nb),
        n_scan=9,
        edge_tol=EDGE_TOL,
        tol=BRENT_TOL,
    )
    assert res.value == pytest.approx(base.bridges_per_bead / TRUE_FACTOR, rel=0.02)
    assert res.unit == "1"


def test_result_json_and_written_preset(fitted, tmp_path):
    d = json.loads(json.dumps(fitted.to_dict()))
    assert d["parameter"] == "bridge_volume"
    assert d["unit"] == "m^3"
    assert d["value"] == pytest.approx(fitted.value, rel=1e-12, abs=0)
    assert len(d["points"]) == fitted.n_points
    assert {
        "f_Hz",
        "gamma",
        "periodicity",
        "edge",
        "orbit_class",
        "model_gamma",
        "residual",
        "line",
    } <= set(d["points"][0])
    assert "bridge_volume" in fitted.summary()
    out = fitted.write_preset(tmp_path / "fitted.toml")
    back = wg.preset(str(out))
    assert back.V_b == pytest.approx(fitted.value, rel=1e-12, abs=0)
    assert back.mass == pytest.approx(fitted.params.mass)
    assert not list(tmp_path.glob(".*.tmp"))
    with pytest.raises(InputError, match="write_preset"):
        fitted.write_preset(tmp_path / "missing" / "fitted.toml")
    with pytest.raises(InputError, match="write_preset"):
        fitted.write_preset(tmp_path)


# --------------------------------------------------------------------------- model edges
def test_model_edge_nan_when_no_region(truth):
    _, true, _ = truth
    out = model_edge(
        true,
        [60.0, 60.0, 60.0],
        [40, 1, 1],
        ["lower", "upper", "lower"],
        [10.0, 35.0, 8.0],
        edge_class=["", "II", "II"],
    )
    assert math.isnan(out[0])  # no period-40 region
    assert math.isnan(out[1])  # class II period 1 runs past gamma_range
    assert np.isfinite(out[2])


def test_model_edge_within_tolerance_of_a_transition(truth):
    _, true, (f, g, k, e, c) = truth
    tol = 1e-4
    i = int(np.nonzero((k == 2) & (e == "upper") & (c == "I"))[0][0])
    res = compute_points(true, np.array([f[i], f[i]]), np.array([g[i] - tol, g[i] + tol]))
    assert res["attractor_period"][0] == 2
    assert res["attractor_period"][1] != 2


def test_calibrate_rejects_bad_options(truth):
    base, _, (f, g, k, e, c) = truth
    obs = ObservedEdges.from_arrays(f[:3], g[:3], k[:3], e[:3], edge_class=c[:3])
    with pytest.raises(InputError, match="parameter"):
        calibrate(base, obs, parameter="mass")
    with pytest.raises(InputError, match="bounds"):
        calibrate(base, obs, bounds=(2e-12, 1e-12))
    with pytest.raises(InputError, match="rupture"):
        calibrate(base.replace(rupture="instant"), obs)
    with pytest.raises(InputError, match="bridges_per_bead"):
        calibrate(base.replace(bridge_volume=1e-12), obs, parameter="bridges_per_bead")
    with pytest.raises(InputError, match="step"):
        model_edge(base, 60.0, 2, "lower", 9.8, step=0.0)
    with pytest.raises(InputError, match="periodicity"):
        ObservedEdges.from_arrays([60.0], [9.8], [0], ["lower"])
