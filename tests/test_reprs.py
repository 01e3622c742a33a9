"""Result objects have short reprs (issue 25: repr(wg.boundaries(ds)) was 350 000 characters)."""

import numpy as np

import wetgranular as wg


def test_boundaries_and_regions_have_short_reprs_and_an_html_table():
    ds = wg.diagram(wg.preset("A"), f=np.arange(40.0, 80.0, 2.0), gamma=np.arange(0, 30, 0.2))
    b = wg.boundaries(ds)
    text = repr(b)
    assert text.startswith("Boundaries(")
    assert len(text) < 400
    assert len(repr(b.regions[0])) < 200
    assert str(len(b.regions)) in text
    page = b._repr_html_()
    assert "<table>" in page
    assert len(page) < 20000


def test_trajectory_basins_bifurcation_reprs_are_one_line():
    p = wg.preset("A")
    objs = [
        wg.trajectory(p, 60.0, 20.0, cycles=8),
        wg.basins(p, 60.0, 20.0, n=4),
        wg.bifurcation(p, 60.0, np.arange(10.0, 12.0, 0.5), impacts=8),
    ]
    for obj in objs:
        text = repr(obj)
        assert text.startswith(type(obj).__name__ + "(")
        assert "\n" not in text
        assert len(text) < 300
