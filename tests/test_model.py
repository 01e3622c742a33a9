"""The bouncing model against its analytic limits (model.md section 5)."""

import math

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.base.errors import InputError


@pytest.fixture(scope="module")
def instant_no_lid():
    return wg.preset("A", rupture="instant", container_height=100.0)


@pytest.mark.parametrize("T", [1, 2, 3, 4, 5, 6])
def test_class1_upper_band_edge_is_exact(instant_no_lid, T):
    """Upper edge of band T: Gamma_T = sqrt(pi^2 T^2 + (n+1)^2) to 1e-9 relative.

    Below it the flight lasts less than T cycles: the layer lands, sticks and leaves at the
    departure phase T cycles later.  Just above it the flight ends a little after the
    departure phase, inside the detachment window: the layer leaves again at once from that
    later phase, its second flight ends before the following window opens, it sticks and
    leaves at the departure phase: stick period exactly 2T.
    """
    n = instant_no_lid.n
    edge = math.sqrt(math.pi**2 * T**2 + (n + 1) ** 2)
    below = wg.periodicity(instant_no_lid, 60.0, edge * (1 - 1e-9))
    assert (below.state, below.stick_period, below.attractor_period) == ("sticking", T, T)
    assert below.cycles == pytest.approx(T, abs=1e-9)
    assert not below.lid_contact
    for rel in (1e-9, 1e-6):
        above = wg.periodicity(instant_no_lid, 60.0, edge * (1 + rel))
        assert (above.state, above.stick_period, above.attractor_period) == (
            "sticking",
            2 * T,
            2 * T,
        )


@pytest.mark.parametrize("T", [1, 2, 3, 4, 5])
def test_class1_periodicity_inside_bands(instant_no_lid, T):
    """Inside the bands (upper part, away from the chaotic strips above each lower edge)
    the stick periodicity is ceil(sqrt(Gamma^2 - (n+1)^2)/pi)."""
    from wetgranular.model.theory import class1_period

    n = instant_no_lid.n
    for frac in np.linspace(0.5, 0.99, 8):
        gam = math.sqrt((math.pi * (T - 1 + frac)) ** 2 + (n + 1) ** 2)
        r = wg.periodicity(instant_no_lid, 60.0, gam)
        assert r.state == "sticking"
        assert r.stick_period == T == int(class1_period(gam, n))
        assert not r.lid_contact


def test_class1_bands_do_not_depend_on_f(instant_no_lid):
    gammas = np.linspace(7.0, 20.0, 40)
    rows = [
        [wg.periodicity(instant_no_lid, f, g).stick_period for g in gammas]
        for f in (20.0, 55.0, 90.0, 120.0)
    ]
    assert all(r == rows[0] for r in rows)


def test_dry_limit_period_one_orbit_is_periodic_not_chaotic():
    """n = 0, no lid: just above Gamma = sqrt(1 + pi^2) a non-sticking period-1 orbit."""
    p = wg.preset("A", surface_tension=0.0, container_height=100.0)
    for x in (1e-4, 1e-3, 1e-2):
        r = wg.periodicity(p, 60.0, math.sqrt(1 + math.pi**2) * (1 + x))
        assert r.state == "periodic"
        assert r.attractor_period == 1
        assert r.stick_period is None
        assert r.lyapunov is not None
        assert r.lyapunov < 0


def test_dry_limit_period_doubling():
    """Completely inelastic dry bouncing: the period-1 orbit period-doubles at
    sqrt(pi^2 + 4) = 3.7245, then sticks.  (3.63 is inside the period-1 window; it was
    reported as period 2 before the minimal-period fix.)"""
    p = wg.preset("A", surface_tension=0.0, container_height=100.0)
    r = wg.periodicity(p, 60.0, 3.63)
    assert r.state == "periodic"
    assert r.attractor_period == 1
    assert r.lyapunov < 0
    r = wg.periodicity(p, 60.0, 3.80)
    assert r.state == "periodic"
    assert r.attractor_period == 2
    assert r.lyapunov < 0
    assert wg.periodicity(p, 60.0, 4.2).state == "sticking"


def test_no_detachment_below_threshold(preset_a):
    n = preset_a.n
    assert wg.periodicity(preset_a, 60.0, 0.0).state == "no_detachment"
    assert wg.periodicity(preset_a, 60.0, n + 1.0).state == "no_detachment"
    r = wg.periodicity(preset_a, 60.0, n + 1.0 + 1e-6)  # bridges hold: never flies
    assert r.state == "no_detachment"


def _model_lid_line(p, f):
    lo, hi = p.n + 1.01, 40.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if wg.periodicity(p, f, mid).lid_contact:
            hi = mid
        else:
            lo = mid
    return hi


def test_lid_line_approaches_analytic_estimate_when_amplitude_small():
    """Gamma_lid(f) = sqrt(8 pi^2 f^2 L/g + (n+1)^2) assumes z0 << H - h: the model's lid
    line lies below it (the layer departs from a raised bottom) and the ratio tends to 1 as
    f grows and z0 = Gamma g / omega^2 shrinks."""
    from wetgranular.model.theory import lid_gamma

    p = wg.preset("A", rupture="instant")
    ratios = [_model_lid_line(p, f) / float(lid_gamma(f, p.L, p.n)) for f in (40, 80, 160)]
    assert 0.85 < ratios[0] < ratios[1] < ratios[2] < 1.0
    assert ratios[2] > 0.97


def test_result_fields(preset_a):
    r = wg.periodicity(preset_a, 60.0, 20.0)
    d = r.to_dict()
    for key in (
        "state",
        "stick_period",
        "attractor_period",
        "lid_contact",
        "lyapunov",
        "n",
        "gamma_tilde",
    ):
        assert key in d
    assert r.gamma_tilde == pytest.approx(60.0**2 * preset_a.L / 9.81)


@pytest.mark.parametrize(
    ("f", "gamma"),
    [(0.0, 10), (-5, 10), (60, -1), (float("nan"), 1), (60, float("inf")), ("x", 3)],
)
def test_bad_point(preset_a, f, gamma):
    with pytest.raises(InputError):
        wg.periodicity(preset_a, f, gamma)


def test_trajectory_contents(preset_a):
    tr = wg.trajectory(preset_a, 60.0, 20.0, 8)
    assert tr.t.shape == tr.z.shape == tr.bottom.shape == tr.lid.shape
    kinds = {e.kind for e in tr.events}
    assert {"rupture_bottom", "flight", "impact_bottom", "impact_lid"} <= kinds
    # never below the bottom nor above the lid (small slack for the sampled rupture path)
    assert np.all(tr.z >= tr.bottom - 1e-9)
    assert np.all(tr.z <= tr.lid + 1e-9)
    for e in tr.events:
        assert 0 <= e.phase < 2 * math.pi
    with pytest.raises(InputError):
        wg.trajectory(preset_a, 60.0, 20.0, -1)


@pytest.mark.parametrize("drive", ["", "2:0.3:40deg", "1/2:0.25:0"])
@pytest.mark.parametrize("rupture", ["willett", "instant"])
def test_single_point_path_is_the_grid_record(drive, rupture):
    """``periodicity``'s template path (core.grid.point_record) builds the record of
    ``kernel_record`` bit for bit, so a point equals its diagram cell (issue 27).  (The
    cells: one diagram on the sorted f and Gamma of the 40 points holds each of them.)"""
    from wetgranular.core.grid import point_record
    from wetgranular.model.record import kernel_record, point_template

    p = wg.preset("A", drive=drive, rupture=rupture)
    rng = np.random.default_rng(27)
    T, peak, g = point_template(p)
    fs, gs = rng.uniform(1, 300, 40), rng.uniform(0, 40, 40)
    ds = wg.diagram(p, f=np.sort(fs), gamma=np.sort(gs), progress=False)
    for f, gam in zip(fs, gs, strict=True):
        K, ok = kernel_record(p, f, gam)
        k, ok1 = point_record(T, f, gam, gam if peak == 1.0 else gam / peak, g)
        assert bool(ok1) == bool(ok[0])
        np.testing.assert_array_equal(k, K[0])
        r = wg.periodicity(p, f, gam)
        cell = ds["state"].sel(f=f, gamma=gam)
        assert (float(cell.f), float(cell.gamma)) == (f, gam)
        assert int(cell) == ("no_detachment", "sticking", "periodic",
            "chaotic", "unresolved").index(r.state)  # fmt: skip
