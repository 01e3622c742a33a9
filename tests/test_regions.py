"""Regions and boundaries against the analytic band edges (instant rupture, no lid)."""

import math

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.theory import class1_band_edge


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
    b = wg.boundaries(ds, params=p)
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
