"""calibrate() end to end on an analytic stand-in for the model edges (fast, exact answers).

The model edges are replaced by edge_i(V_b) = a_i + b_i ln(V_b / V_ref): a straight line in
the fit variable t = ln(V_b), so the least-squares value, its uncertainty and every reported
field have closed forms to compare with.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.calibration import CalibrationResult, ObservedEdges, calibrate
from wetgranular.calibration import fit as fit_module

BASE = wg.preset("A")
V_REF = BASE.V_b
A = np.array([9.0, 12.0, 15.0, 21.0, 25.0])
B = np.array([1.5, -2.0, 0.8, 3.0, -1.2])
T_TRUE = math.log(1.37)  # true V_b = 1.37 V_ref


def rel(x, tol=1e-9):
    return pytest.approx(x, rel=tol, abs=0)


@pytest.fixture
def linear_model(monkeypatch):
    calls = []

    def fake_edge(params, f, periodicity, edge, near_gamma, **kw):
        calls.append(dict(kw, f=f, periodicity=periodicity, edge=edge, near=near_gamma))
        t = math.log(params.V_b / V_REF)
        return A + B * t

    monkeypatch.setattr(fit_module, "model_edge", fake_edge)
    return calls


def observed(noise=None, sigma=None):
    g = A + B * T_TRUE
    if noise is not None:
        g = g + noise
    return ObservedEdges.from_arrays(
        [60.0, 70.0, 80.0, 90.0, 100.0], g, 2, "lower", edge_class="I", sigma=sigma
    )


def test_exact_data_recovers_the_value_with_zero_residuals(linear_model):
    res = calibrate(BASE, observed(), tol=1e-6)
    assert res.value == rel(1.37 * V_REF, 1e-5)
    assert res.rms == pytest.approx(0.0, abs=1e-5)
    assert res.uncertainty == pytest.approx(0.0, abs=1e-5 * res.value)
    assert res.n_used == res.n_points == 5
    assert not res.at_bound
    assert res.initial_value == rel(V_REF, 1e-15)
    assert res.bounds == (rel(V_REF / 20, 1e-15), rel(20 * V_REF, 1e-15))
    assert res.params.V_b == rel(res.value, 1e-15)
    assert res.n_evaluations == len(linear_model) > 17
    call = linear_model[0]
    assert (call["gamma_range"], call["step"], call["tol"]) == ((0.0, 40.0), 0.05, 1e-4)
    assert call["f"].tolist() == [60.0, 70.0, 80.0, 90.0, 100.0]
    assert call["periodicity"].tolist() == [2] * 5
    assert call["edge"].tolist() == ["lower"] * 5
    assert call["edge_class"].tolist() == ["I"] * 5
    np.testing.assert_array_equal(call["near"], A + B * T_TRUE)


def test_noisy_data_gives_the_least_squares_value_and_its_uncertainty(linear_model):
    noise = np.array([0.03, -0.05, 0.02, 0.04, -0.01])
    res = calibrate(BASE, observed(noise), tol=1e-7)
    # straight-line least squares in t: t_hat = T + sum(B noise) / sum(B^2)
    t_hat = T_TRUE + np.sum(B * noise) / np.sum(B**2)
    resid = A + B * t_hat - (A + B * T_TRUE + noise)
    s2 = np.sum(resid**2) / (5 - 1)
    sigma_t = math.sqrt(s2 / np.sum(B**2))
    assert res.value == rel(V_REF * math.exp(t_hat), 1e-5)
    # two-sided: the reported uncertainty is the linearised one, not just below a bound
    assert res.uncertainty == rel(res.value * sigma_t, 1e-3)
    assert res.relative_uncertainty == rel(sigma_t, 1e-3)
    assert res.rms == rel(math.sqrt(np.mean(resid**2)), 1e-3)
    np.testing.assert_allclose(res.residuals, resid, rtol=0, atol=1e-5)
    np.testing.assert_allclose(res.model_gamma, A + B * t_hat, rtol=0, atol=1e-5)


def test_absolute_sigma_uses_the_given_uncertainties(linear_model):
    noise = np.array([0.03, -0.05, 0.02, 0.04, -0.01])
    sigma = np.array([0.05, 0.1, 0.05, 0.2, 0.1])
    res = calibrate(BASE, observed(noise, sigma), absolute_sigma=True, tol=1e-7)
    w = 1 / sigma**2
    t_hat = T_TRUE + np.sum(w * B * noise) / np.sum(w * B**2)
    assert res.value == rel(V_REF * math.exp(t_hat), 1e-5)
    assert res.uncertainty == rel(res.value / math.sqrt(np.sum(w * B**2)), 1e-3)
    assert res.options["absolute_sigma"] is True


def test_value_at_a_bound_is_flagged(linear_model):
    res = calibrate(BASE, observed(), bounds=(2 * V_REF, 3 * V_REF))
    assert res.at_bound
    assert res.value == rel(2 * V_REF, 1e-3)
    inner = calibrate(BASE, observed(), bounds=(1.2 * V_REF, 1.6 * V_REF))
    assert not inner.at_bound


def test_points_without_an_edge_are_penalised_and_left_out(monkeypatch):
    def fake_edge(params, f, periodicity, edge, near_gamma, **kw):
        t = math.log(params.V_b / V_REF)
        out = A + B * t
        out[0] = np.nan  # point 0 never has a model edge
        return out

    monkeypatch.setattr(fit_module, "model_edge", fake_edge)
    res = calibrate(BASE, observed(), tol=1e-6)
    assert res.value == rel(1.37 * V_REF, 1e-5)
    assert res.n_used == 4
    assert res.n_points == 5
    assert math.isnan(res.model_gamma[0])
    assert math.isnan(res.residuals[0])
    d = res.to_dict()
    assert d["points"][0]["model_gamma"] is None
    assert d["points"][0]["residual"] is None


def test_bridges_per_bead_is_fitted_in_its_own_unit(monkeypatch):
    def fake_edge(params, f, periodicity, edge, near_gamma, **kw):
        return A + B * math.log(params.bridges_per_bead / 6.0)

    monkeypatch.setattr(fit_module, "model_edge", fake_edge)
    res = calibrate(BASE, observed(), parameter="bridges_per_bead", tol=1e-6)
    assert res.value == rel(6.0 * 1.37, 1e-5)
    assert res.unit == "1"
    assert res.parameter == "bridges_per_bead"
    assert res.params.bridges_per_bead == rel(res.value, 1e-15)


def test_result_dict_json_and_summary(linear_model):
    res = calibrate(BASE, observed(), tol=1e-6)
    assert isinstance(res, CalibrationResult)
    d = json.loads(res.to_json())
    assert d["parameter"] == "bridge_volume"
    assert d["unit"] == "m^3"
    assert d["value"] == rel(res.value, 1e-15)
    assert d["n_points"] == 5
    assert d["n_used"] == 5
    assert d["derived"]["V_b"] == rel(res.value, 1e-15)
    assert d["derived"]["s_c"] == rel(res.params.s_c, 1e-15)
    assert d["options"]["fit_space"] == "log"
    assert d["options"]["n_scan"] == 17
    assert d["source"] is None
    assert [p["orbit_class"] for p in d["points"]] == ["I"] * 5
    assert [p["sigma"] for p in d["points"]] == [None] * 5
    text = res.summary()
    assert text.splitlines()[0].startswith(f"bridge_volume = {res.value:.6g} +- ")
    assert "ratio 1.37" in text
    assert len(text.splitlines()) == 4 + 5


def test_infinite_uncertainty_when_the_edges_do_not_depend_on_the_parameter(monkeypatch):
    monkeypatch.setattr(fit_module, "model_edge", lambda *a, **k: A.copy())
    res = calibrate(BASE, observed(), n_scan=3)
    assert res.uncertainty == math.inf
    assert res.to_dict()["uncertainty"] is None


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"tol": 0.0}, "tol"),
        ({"tol": 1.0}, "tol"),
        ({"edge_tol": -1.0}, "edge_tol"),
        ({"diff_step": 1.0}, "diff_step"),
        ({"nan_penalty": 0.0}, "nan_penalty"),
        ({"n_scan": 2}, "n_scan"),
        ({"n_scan": True}, "n_scan"),
        ({"n_scan": 5.0}, "n_scan"),
        ({"bounds": (1e-12, 1e-12)}, "bounds"),
        ({"bounds": (0.0, 1e-12)}, "bounds"),
        ({"bounds": "wide"}, "bounds"),
        ({"gamma_range": (5.0, 5.0)}, "gamma_range"),
        ({"step": 0.0}, "step"),
    ],
)
def test_bad_options_name_the_option(linear_model, kw, name):
    with pytest.raises(InputError, match=f"^{name}="):
        calibrate(BASE, observed(), **kw)


def test_observed_must_be_edges(linear_model):
    with pytest.raises(InputError, match="^observed="):
        calibrate(BASE, [1, 2, 3])


def test_documented_defaults_are_recorded(linear_model):
    """docs/calibration.md: nan_penalty 10, tol 1e-3, 17 scan points, stencil step 0.02."""
    res = calibrate(BASE, observed())
    assert res.options["nan_penalty"] == 10.0
    assert res.options["n_scan"] == 17
    assert res.options["diff_step"] == 0.02
    assert res.options["tol"] == 1e-3


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        # each bad option is refused after the checks before it passed; a later bad option
        # (tol = 0 or n_scan = 2) shows that an allowed value before it was accepted
        ({"parameter": "mass"}, r"^parameter='mass' is not allowed: one of bridge_volume, "),
        ({"edge_tol": 0.0}, r"^edge_tol=0.0 is not allowed: a positive finite number$"),
        ({"diff_step": 0.0}, r"^diff_step=0.0 is not allowed: a positive finite number < 1$"),
        ({"tol": 2.0}, r"^tol=2.0 is not allowed: a positive finite number < 1$"),
        ({"nan_penalty": 0.5, "n_scan": 2}, r"^n_scan=2 is not allowed"),
        ({"params": BASE.replace(rupture="instant"), "tol": 0.0}, "cannot be calibrated"),
        ({"params": BASE.replace(surface_tension=0.0), "tol": 0.0}, "cannot be calibrated"),
        ({"params": BASE.replace(bridge_volume=1e-12), "tol": 0.0}, r"^tol="),
        (
            {"observed": observed().__class__.from_arrays(60.0, 9.8, 2, "lower"), "tol": 0.0},
            "^tol=",
        ),
    ],
)
def test_calibrate_checks_in_order(linear_model, kw, match):
    kw = dict(kw)
    params = kw.pop("params", BASE)
    obs = kw.pop("observed", observed())
    with pytest.raises(InputError, match=match):
        calibrate(params, obs, **kw)


def test_observed_edges_from_a_csv_path(linear_model, tmp_path):
    path = tmp_path / "obs.csv"
    path.write_text("f_Hz,gamma,periodicity,edge\n60,9.8,2,lower\n")
    with pytest.raises(InputError, match="^tol="):  # read, then the options are checked
        calibrate(BASE, str(path), tol=0.0)
    with pytest.raises(InputError, match="cannot read"):
        calibrate(BASE, tmp_path / "missing.csv")


def test_result_points_bounds_summary_rows_and_preset(linear_model, tmp_path, caplog):
    bounds = (0.5 * V_REF, 3.0 * V_REF)
    res = calibrate(BASE, observed(noise=[0.01, -0.02, 0.0, 0.03, -0.01]), bounds=bounds)
    d = res.to_dict()
    assert d["bounds"] == [rel(bounds[0], 1e-15), rel(bounds[1], 1e-15)]
    assert d["options"]["gamma_range"] == [0.0, 40.0]
    assert [p["model_gamma"] for p in d["points"]] == [rel(x, 1e-15) for x in res.model_gamma]
    assert [p["residual"] for p in d["points"]] == [rel(x, 1e-15) for x in res.residuals]
    rows = res.summary().splitlines()[-5:]
    assert [row.split()[0] for row in rows] == ["0", "1", "2", "3", "4"]  # arrays: the index
    assert [row.split()[4] for row in rows] == ["I"] * 5
    with caplog.at_level("INFO", logger="wetgranular"):
        out = res.write_preset(str(tmp_path / "fitted.toml"))
    assert out == tmp_path / "fitted.toml"
    assert wg.preset(str(out)).V_b == rel(res.value, 1e-12)
    assert f'description = "calibrated: bridge_volume = {res.value:.6g} +- ' in out.read_text()
    assert "wrote fitted preset" in caplog.text


def test_summary_marks_a_missing_class(linear_model):
    obs = ObservedEdges.from_arrays([60.0, 70.0, 80.0, 90.0, 100.0], A + B * T_TRUE, 2, "lower")
    rows = calibrate(BASE, obs).summary().splitlines()[-5:]
    assert [row.split()[4] for row in rows] == ["-"] * 5


def test_warning_only_when_points_have_no_model_edge(monkeypatch, linear_model, caplog):
    with caplog.at_level("WARNING", logger="wetgranular"):
        calibrate(BASE, observed())
    assert "no model edge" not in caplog.text

    def fake_edge(params, f, periodicity, edge, near_gamma, **kw):
        out = A + B * math.log(params.V_b / V_REF)
        out[0] = np.nan
        return out

    monkeypatch.setattr(fit_module, "model_edge", fake_edge)
    with caplog.at_level("WARNING", logger="wetgranular"):
        calibrate(BASE, observed())
    assert "1 of 5 observed point(s) have no model edge" in caplog.text
