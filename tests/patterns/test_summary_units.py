"""Unit conversions of the pattern summary against hand computations (issue 14 section 1)."""

import csv
import math

import pytest

from wetgranular.patterns import PatternParams, simulate, write_outputs
from wetgranular.patterns.run import _units

SMALL = dict(grid_size=48, box=30.0, radius=11.0, t_end=20.0)


def test_units_hand_computation_issue_example():
    # issue 14: preset A, f = 70 Hz: a front at 0.057 ell/tau moves ~3.3e-4 m/s, not 0.133
    p = PatternParams(k=3)  # default container: ell = R / 48 = 1.67 mm
    ell, ct = p.length_unit, p.cycle_time  # m per ell, tau per cycle
    summary = {"rotation_frequency": 0.012, "mean_front_speed": 0.057}
    u = _units(summary, p, 70.0)
    assert u["length_unit_m"] == ell
    assert u["cycle_time_tau"] == ct
    # (ell/tau) * (m/ell) * (tau/cycle) = m/cycle
    assert u["mean_front_speed_m_per_cycle"] == pytest.approx(0.057 * ell * ct, rel=1e-12)
    # (m/cycle) * (cycle/s) = m/s
    assert u["mean_front_speed_m_per_s"] == pytest.approx(0.057 * ell * ct * 70.0, rel=1e-12)
    assert u["mean_front_speed_m_per_s"] == pytest.approx(3.3e-4, rel=0.02)
    # (1/tau) * (tau/cycle) = 1/cycle; * (cycle/s) = Hz
    assert u["rotation_frequency_per_cycle"] == pytest.approx(0.012 * ct, rel=1e-12)
    assert u["rotation_frequency_hz"] == pytest.approx(0.012 * ct * 70.0, rel=1e-12)
    assert u["drive_frequency_hz"] == 70.0


def test_units_without_frequency_have_no_si_rates():
    p = PatternParams(k=2, **SMALL)
    u = _units({"rotation_frequency": float("nan"), "mean_front_speed": 0.3}, p, None)
    assert "mean_front_speed_m_per_s" not in u
    assert "rotation_frequency_hz" not in u
    assert u["mean_front_speed_m_per_cycle"] == pytest.approx(0.3 * p.length_unit * p.cycle_time)


def test_simulated_summary_consistent_with_its_dimensionless_values():
    p = PatternParams(k=3, seed=1, **SMALL)
    r = simulate(p, n_saves=3, n_strobe=4, drive_frequency=60.0)
    s = r.summary
    v, rot = s["mean_front_speed"], s["rotation_frequency"]
    assert math.isfinite(v)
    assert v > 0
    assert s["mean_front_speed_m_per_s"] == pytest.approx(v * p.length_unit * p.cycle_time * 60)
    if math.isfinite(rot):
        assert s["rotation_frequency_hz"] == pytest.approx(rot * p.cycle_time * 60)


@pytest.mark.parametrize("k", [2, 3])
def test_tips_csv_holds_the_summary_tips(tmp_path, k):
    p = PatternParams(k=k, seed=1, **SMALL)
    r = simulate(p, n_saves=3, n_strobe=4)
    write_outputs(r, tmp_path / "o")
    with open(tmp_path / "o" / "tips.csv") as fh:
        rows = list(csv.DictReader(fh))
    tracks = {row["track"] for row in rows}
    assert len(tracks) == r.summary["n_tips"]
    alive = [tr for tr in r.tracks if tr["alive"]]
    assert len(rows) == sum(len(tr["t"]) for tr in alive)
    assert r.summary["n_tip_tracks_died"] == len(r.tracks) - len(alive)
