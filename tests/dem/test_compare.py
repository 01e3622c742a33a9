import math

import pytest

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.dem.compare import (
    auto_points,
    model_summary,
    read_points,
    table_markdown,
    with_cohesion,
)

P = wg.preset("A")


def test_with_cohesion_changes_only_n():
    q = with_cohesion(P, 2.0)
    assert q.n == pytest.approx(2.0, rel=1e-12)
    assert q.h == P.h
    assert q.V_b == P.V_b
    assert q.L == P.L
    for bad in (0.0, -1.0, math.nan, 40.0):
        with pytest.raises(InputError):
            with_cohesion(P, bad)


def test_model_summary_uses_the_model():
    s = model_summary(P, 60.0, 10.0, 10)
    r = wg.periodicity(P, 60.0, 10.0)
    assert s["state"] == r.state
    assert s["orbit_class"] == r.orbit_class
    assert s["attractor_period"] == r.attractor_period
    assert s["stick_period"] == r.stick_period
    # analytic departure phase, model.md section 3: sin(phi) = (n + 1) / Gamma
    assert math.sin(s["depart_bottom"]) >= (P.n + 1) / 10.0 - 1e-6
    none = model_summary(P, 60.0, 3.0, 10)
    assert none["state"] == "no_detachment"
    assert none["depart_bottom"] is None


def test_auto_points_lie_inside_their_regions():
    pts = auto_points(P, 6)
    assert len(pts) == 6
    classes = []
    for f, g, label in pts:
        r = wg.periodicity(P, f, g)
        cls, per = label.split()[0].split("-")
        period = r.stick_period if r.state == "sticking" else r.attractor_period
        assert r.orbit_class == cls, (f, g, label)
        assert period == int(per), (f, g, label)
        classes.append(cls)
    assert "I" in classes
    assert "II" in classes


def test_read_points(tmp_path):
    p = tmp_path / "p.csv"
    p.write_text("f,gamma,note\n60,17,a\n 80 , 12.5 ,b\n")
    assert read_points(p) == [(60.0, 17.0), (80.0, 12.5)]
    p.write_text("f,gamma\n")
    with pytest.raises(InputError):
        read_points(p)
    p.write_text("f,gamma\n60,-1\n")
    with pytest.raises(InputError, match="line 2"):
        read_points(p)


def test_table_markdown_counts_agreement():
    rows = [
        {
            "f": 60.0,
            "gamma": 17.0,
            "model_attractor_period": 2,
            "dem_attractor_period": 2,
            "period_agrees": True,
            "model_orbit_class": "I",
            "dem_orbit_class": "II",
            "class_agrees": False,
        },
        {
            "f": 70.0,
            "gamma": 12.0,
            "model_attractor_period": 3,
            "dem_attractor_period": None,
            "period_agrees": False,
            "model_orbit_class": "I",
            "dem_orbit_class": "I",
            "class_agrees": True,
        },
    ]
    text = table_markdown(rows)
    assert "period agrees at 1/2 points, class at 1/2" in text
    assert text.startswith("| f (Hz)")
    assert text.count("\n| ") == 2


def test_rows_and_csv_carry_the_new_and_the_old_names():
    """Issue 24: table.csv says model_/dem_orbit_class, _stick_period, _attractor_period; the
    old columns *_class and *_period stay one release with the same values."""
    from wetgranular.dem.analysis import analyse, synthetic
    from wetgranular.dem.compare import TABLE_COLUMNS, summary_row

    tr = synthetic(f=60.0, period=2, cycles=14, lid=False)
    dem = {**analyse(tr).to_dict(), "beads": 100, "cycles": 14, "wall_seconds": 1.0}
    row = summary_row(P, 60.0, 20.0, dem, 10, n_eff=3.0)
    assert set(row) <= set(TABLE_COLUMNS)
    r = wg.periodicity(P, 60.0, 20.0)
    assert row["model_orbit_class"] == r.orbit_class
    assert row["model_stick_period"] == r.stick_period
    assert row["model_attractor_period"] == r.attractor_period
    assert (row["dem_orbit_class"], row["dem_attractor_period"]) == ("I", 2)
    for side in ("model", "dem", "model_neff"):
        assert row[f"{side}_class"] == row[f"{side}_orbit_class"]
        assert row[f"{side}_period"] == row[f"{side}_attractor_period"]
    assert row["period_agrees"] == (r.attractor_period == 2)
    for col in ("dem_orbit_class", "dem_stick_period", "model_neff_attractor_period", "dem_class"):
        assert col in TABLE_COLUMNS


def test_table_states_the_dem_period_with_its_evidence():
    base = {
        "f": 60.0,
        "gamma": 17.0,
        "model_attractor_period": 2,
        "model_orbit_class": "I",
        "dem_orbit_class": "I",
        "period_agrees": True,
        "class_agrees": True,
    }
    rows = [
        {
            **base,
            "dem_attractor_period": 2,
            "dem_periods_seen": 9,
            "dem_period_confidence": "high",
        },
        {
            **base,
            "dem_attractor_period": 6,
            "dem_periods_seen": 1,
            "dem_period_confidence": "too_short",
        },
    ]
    text = table_markdown(rows)
    assert "| 2 (seen 9 times, high) |" in text
    assert "| 6? (seen once: run too short to tell) |" in text
    assert "DEM periods: 1 high, 0 low, 1 too short" in text


def test_model_with_e_eff_is_refused_in_one_line_until_the_model_has_restitution():
    """The comparison "model with n_eff and e_eff" passes e_eff to the model's restitution;
    a model without it says so (one line naming e_eff), a bad value is refused either way."""
    from wetgranular.dem.compare import with_restitution
    from wetgranular.model.params import PARAM_NAMES

    with pytest.raises(InputError, match="e_eff=1.5"):
        with_restitution(P, 1.5)
    if "restitution" not in PARAM_NAMES:
        with pytest.raises(InputError, match="no impact restitution") as exc:
            with_restitution(P, 0.3, 0.2)
        assert "\n" not in str(exc.value)
    else:
        q = with_restitution(P, 0.3, 0.2)
        assert (q.restitution, q.restitution_lid) == (0.3, 0.2)
        assert q.n == P.n
