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
    assert s["class"] == r.orbit_class
    assert s["period"] == (r.stick_period if r.state == "sticking" else r.attractor_period)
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
            "model_period": 2,
            "dem_period": 2,
            "period_agrees": True,
            "model_class": "I",
            "dem_class": "II",
            "class_agrees": False,
        },
        {
            "f": 70.0,
            "gamma": 12.0,
            "model_period": 3,
            "dem_period": None,
            "period_agrees": False,
            "model_class": "I",
            "dem_class": "I",
            "class_agrees": True,
        },
    ]
    text = table_markdown(rows)
    assert "period agrees at 1/2 points, class at 1/2" in text
    assert text.startswith("| f (Hz)")
    assert text.count("\n| ") == 2
