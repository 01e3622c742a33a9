"""Any periodic drive (issue 12): the Fourier-series drive piece against its oracles."""

from __future__ import annotations

import math
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.core import classify_grid
from wetgranular.core import record as R
from wetgranular.core.bounce import EVENT_NAMES, STUCK, simulate_events_from
from wetgranular.core.drive import acceleration, position, velocity
from wetgranular.core.flight import first_impact
from wetgranular.model.record import kernel_record, peak_factor
from wetgranular.model.reference import reference_periodicity

sys.path.append(str(Path(__file__).resolve().parent))  # for _first_crossing (no shadowing)
from _first_crossing import first_outside  # noqa: E402

Q = ["2", "3", "1/2", "1/3", "3/2", "2/3"]


def _grid_outputs(params, f, g, **kw):
    ff, gg = np.meshgrid(f, g, indexing="ij")
    K, ok = kernel_record(params, ff.ravel(), gg.ravel(), **kw)
    return classify_grid(K, ok)


def test_general_drive_path_reproduces_the_sine_on_a_grid():
    """The Fourier drive code with no extra term (windows and convexity changes found
    numerically) gives the same states and periods as the closed-form sine, cell by cell."""
    for rupture in ("willett", "instant"):
        p = wg.preset("A", rupture=rupture)
        f = np.linspace(20.0, 120.0, 26)
        g = np.linspace(5.0, 30.0, 101)
        sine = _grid_outputs(p, f, g)
        general = _grid_outputs(p, f, g, force_fourier=True)
        for a, b in zip(sine[:4], general[:4], strict=True):
            assert np.array_equal(a, b)
        fin = np.isfinite(sine[4])
        assert np.array_equal(fin, np.isfinite(general[4]))
        assert np.allclose(sine[4][fin], general[4][fin], rtol=1e-6, atol=1e-9)


def test_zero_amplitude_terms_are_the_pure_sine():
    p = wg.preset("A")
    q = wg.preset("A", drive="2:0:30deg,1/2:0.0:0")
    f = np.linspace(30.0, 110.0, 9)
    g = np.linspace(6.0, 30.0, 49)
    for a, b in zip(_grid_outputs(p, f, g), _grid_outputs(q, f, g), strict=True):
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
    assert q.is_sine


@pytest.mark.parametrize("drive", ["2:0.3:90deg", "1/2:0.2:0", "3:0.1:1,1/3:0.4:2", "3/2:1.5:0.3"])
def test_gamma_is_the_sampled_peak_acceleration(drive):
    """Gamma is the peak of |z''|/g over a drive period (what the accelerometer reads)."""
    p = wg.preset("A", drive=drive)
    K, _ = kernel_record(p, 60.0, 17.0)
    k = K[0]
    tau = np.linspace(0.0, k[R.K_PERIOD], 400001)
    acc = np.array([acceleration(t, k) for t in tau[::50]])
    peak = max(abs(acc).max(), max(abs(acceleration(t, k)) for t in tau[:2000]))
    dense = np.abs(
        -k[R.K_AMP]
        * (
            np.sin(tau)
            + sum(
                float(r) * float(q) ** 2 * np.sin(float(q) * tau + ph)
                for q, r, ph in p.drive_terms
            )
        )
    ).max()
    assert dense == pytest.approx(17.0, rel=1e-9)
    assert peak <= 17.0 * (1 + 1e-12)
    r = wg.periodicity(p, 60.0, 17.0)
    assert r.gamma == 17.0
    assert r.gamma_fundamental == pytest.approx(17.0 / peak_factor(p), rel=1e-12)


def test_drive_derivatives_are_consistent():
    """velocity = d position / dtau and acceleration = d velocity / dtau (central differences)."""
    p = wg.preset("A", drive="3/2:0.7:0.4,2:0.2:1.1")
    k = kernel_record(p, 50.0, 12.0)[0][0]
    h = 1e-5
    for t in np.linspace(0.0, k[R.K_PERIOD], 37):
        dv = (position(t + h, k) - position(t - h, k)) / (2 * h)
        da = (velocity(t + h, k) - velocity(t - h, k)) / (2 * h)
        assert dv == pytest.approx(velocity(t, k), rel=1e-7, abs=1e-7)
        assert da == pytest.approx(acceleration(t, k), rel=1e-7, abs=1e-7)


def test_drive_period_is_the_lcm_of_the_denominators():
    assert wg.preset("A", drive="1/2:0.2:0").drive_period == 2
    assert wg.preset("A", drive="1/2:0.2:0,1/3:0.1:0").drive_period == 6
    assert wg.preset("A", drive="3/2:0.2:0,2:0.1:0").drive_period == 2
    assert wg.preset("A", drive="2:0.3:0").drive_period == 1


def test_drive_parsing_forms_agree():
    a = wg.preset("A", drive=[("1/2", 0.2, "90 deg"), (2, 0.1, 0.0)])
    b = wg.preset("A", drive="1/2:0.2:90deg,2:0.1:0")
    assert a.drive == b.drive
    assert a.drive_terms[0] == (Fraction(1, 2), 0.2, pytest.approx(math.pi / 2))


@pytest.mark.parametrize(
    "bad",
    [
        "1/7:0.2:0",
        "0:0.2:0",
        "-1:0.2:0",
        "2:11:0",
        "2:-0.1:0",
        "2:0.3",
        "x:0.2:0",
        "2:nan:0",
        "2:0.2:5kg",
        ",".join(["2:0.1:0"] * 7),
    ],
)
def test_bad_drive_is_one_clear_error(bad):
    with pytest.raises(InputError, match=r"^drive="):
        wg.preset("A", drive=bad)


def _random_drive(rng, max_terms=2, rmax=0.5):
    n = int(rng.integers(1, max_terms + 1))
    return ",".join(
        f"{rng.choice(Q)}:{rng.uniform(0.0, rmax):.4f}:{rng.uniform(0.0, 2 * math.pi):.4f}"
        for _ in range(n)
    )


def _random_drive_points(n=400):
    """``n`` random points (parameter set, f, Gamma) drawn independently of either code."""
    rng = np.random.default_rng(2026)
    points = []
    for _ in range(n):
        p = wg.preset(
            "A",
            rupture=str(rng.choice(["willett", "instant"])),
            container_height=str(rng.choice(["10.6 mm", "1 m"])),
            drive=_random_drive(rng),
        )
        points.append((p, float(rng.uniform(20.0, 120.0)), float(rng.uniform(7.0, 30.0))))
    return points


@pytest.mark.slow
@pytest.mark.parametrize(
    ("lo", "hi"), [(0, 100), (100, 400)], ids=["points0-100", "points100-400"]
)
def test_kernel_matches_reference_on_random_drives(lo, hi):
    """400 random points with random biharmonic and subharmonic drives, both rupture laws,
    with and without lid: the kernel and the readable reference agree on state, stick and
    attractor period and class.  In two parts (the first 100 points are the fast check of
    ``make mutation``), each allowed one disagreement per 100 points."""
    disagree = []
    for p, f, g in _random_drive_points()[lo:hi]:
        r = wg.periodicity(p, f, g)
        ref = reference_periodicity(p, f, g)
        got = (r.state, r.stick_period, r.attractor_period, r.lid_contact)
        want = (ref["state"], ref["stick_period"], ref["attractor_period"], ref["lid_contact"])
        if got != want:
            disagree.append((p.drive, p.rupture, f, g, got, want))
    # points within the recurrence tolerance of a bifurcation may legitimately differ
    assert len(disagree) <= (hi - lo) // 100, disagree


def _dense_first_crossing(k, t0, z0, v0, tmax, m=400000):
    """The first of ``m`` evenly spaced phases in [t0, t0 + tmax] at which the particle is
    outside the container (beyond rounding); None if there is none (|gap''| <= 1 + A (1 +
    sum |r| q^2), free fall against the drive's terms, bounds the blocks that are skipped,
    ``tests/_first_crossing.py``).
    """
    terms = [
        tuple(k[R.K_TERMS + 3 * j : R.K_TERMS + 3 * j + 3]) for j in range(int(k[R.K_NTERMS]))
    ]
    tol = 1e-12 * max(1.0, k[R.K_AMP], k[R.K_L])  # rounding at the launch point

    def gaps(tt):
        d = tt - t0
        z = z0 + v0 * d - 0.5 * d * d
        zb = k[R.K_AMP] * np.sin(tt)
        for q, r, ph in terms:
            zb = zb + k[R.K_AMP] * r * np.sin(q * tt + ph)
        return z - zb, zb + k[R.K_L] - z

    curv = 1.0 + k[R.K_AMP] * (1.0 + sum(abs(r) * q * q for q, r, _ in terms))
    return first_outside(t0, tmax, m, gaps, curv, tol)


@settings(max_examples=120, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    gam=st.floats(1.5, 30.0),
    L=st.floats(2.0, 200.0),
    t0=st.floats(0.0, 4 * math.pi),
    frac=st.floats(0.0, 1.0),
    dv=st.floats(-3.0, 30.0),
)
def test_no_impact_is_missed_for_random_drives(seed, gam, L, t0, frac, dv):
    """Property: with any drive, the reported impact is the first crossing (dense sampling)."""
    rng = np.random.default_rng(seed)
    p = wg.preset("A", drive=_random_drive(rng, 3, 1.0))
    K, ok = kernel_record(p, 60.0, gam)
    # a drive with more convexity changes per period than a record holds is reported
    # unresolved by the kernel (no flight is searched): nothing to check here
    assume(bool(ok[0]))
    k = K[0].copy()
    k[R.K_L] = L
    zb = position(t0, k)
    z0 = zb + frac * L * 0.5
    v0 = velocity(t0, k) + dv
    tmax = 40.0
    wall, th = first_impact(t0, z0, v0, k, tmax)
    if wall >= 0:
        d = th - t0
        z = z0 + v0 * d - 0.5 * d * d
        wall_z = position(th, k) + (L if wall == 1 else 0.0)
        assert abs(z - wall_z) < 1e-8 * max(1.0, gam, L)
    tdense = _dense_first_crossing(k, t0, z0, v0, (th - t0) if wall >= 0 else tmax)
    if tdense is not None:
        assert tdense >= th - 2 * tmax / 400000


def _impact_phases(k, start, cycles=40.0):
    kinds, taus, _, _ = simulate_events_from(k, STUCK, 0, start, 0.0, 0.0, cycles, 20000)
    sel = [i for i, e in enumerate(kinds) if EVENT_NAMES[e].startswith("impact")]
    return np.mod(taus[sel][-6:], 2 * math.pi)


def test_subharmonic_drive_breaks_the_two_fold_equivalence():
    """A period-2 sticking orbit of the sine has two phase-shifted copies (leaving in even or
    in odd cycles) that are the same orbit; a drive term at f/2 makes them different orbits."""
    p = wg.preset("A", rupture="instant", container_height="1 m")
    f, g = 60.0, 8.5  # inside the class I period-2 band
    assert wg.periodicity(p, f, g).stick_period == 2
    k = kernel_record(p, f, g)[0][0]
    even, odd = _impact_phases(k, 0.0), _impact_phases(k, 2 * math.pi)
    assert np.allclose(even, odd, atol=1e-9)
    q = wg.preset("A", rupture="instant", container_height="1 m", drive="1/2:0.1:0")
    kq = kernel_record(q, f, g)[0][0]
    even, odd = _impact_phases(kq, 0.0), _impact_phases(kq, 2 * math.pi)
    assert np.abs(even - odd).max() > 1e-3


def test_analytic_estimates_are_omitted_for_other_drives():
    p = wg.preset("A", drive="2:0.3:0")
    ds = wg.diagram(p, np.linspace(40, 80, 5), np.linspace(6, 24, 37), progress=False)
    b = wg.boundaries(ds, params=p, refine=False)
    assert np.isnan(b.lid_gamma_analytic).all()
    assert ds.attrs["drive"] == p.drive
    assert "gamma_fundamental" in ds.coords
    sine = wg.boundaries(
        wg.diagram(wg.preset("A"), np.linspace(40, 80, 5), np.linspace(6, 24, 37), progress=False),
        refine=False,
    )
    assert np.isfinite(sine.lid_gamma_analytic).all()


def test_phase_diagram_has_phase_and_gamma_dimensions_and_matches_points():
    from wetgranular.sweep.phase import phase_diagram

    p = wg.preset("A", drive="1/2:0.2:0")
    ds = phase_diagram(p, 60.0, [0.0, 90.0, 180.0], np.array([10.0, 16.0, 22.0]))
    assert ds["state"].dims == ("phase", "gamma")
    assert ds.attrs["drive"] == "1/2:0.2:PHI"
    for i, phi in enumerate([0.0, 90.0, 180.0]):
        q = wg.preset("A", drive=f"1/2:0.2:{phi}deg")
        for j, g in enumerate([10.0, 16.0, 22.0]):
            r = wg.periodicity(q, 60.0, g)
            assert int(ds["attractor_period"][i, j]) == (r.attractor_period or -1)


@pytest.mark.parametrize("drive", ["2:0.3:90deg", "1/2:0.2:0,3:0.1:1", "3/2:0.4:0.3,2/3:0.25:2"])
def test_derivative_bounds_are_the_closed_forms_and_hold(drive):
    """jerk_bound = A (1 + sum |r| q^3) and the snap bound = A (1 + sum |r| q^4) (the
    rigorous root isolation relies on them), and |z'''| stays below the first on a dense
    grid of phases."""
    from wetgranular.core.drive import _jerk, _snap_bound, jerk_bound

    p = wg.preset("A", drive=drive)
    K, ok = kernel_record(p, 60.0, 12.0)
    assert ok[0]
    k = K[0]
    amp = k[R.K_AMP]
    terms = [(float(q), r) for q, r, _ in p.drive_terms]
    assert jerk_bound(k) == pytest.approx(amp * (1 + sum(r * q**3 for q, r in terms)), rel=1e-12)
    assert _snap_bound(k) == pytest.approx(amp * (1 + sum(r * q**4 for q, r in terms)), rel=1e-12)
    taus = np.linspace(0.0, 2 * np.pi * p.drive_period, 4001)
    assert max(abs(_jerk(t, k)) for t in taus) <= jerk_bound(k) * (1 + 1e-12)


def test_any_drive_below_detachment_is_no_detachment():
    """A drive whose peak acceleration stays below the detachment threshold never lets the
    layer go, whatever its shape (no convexity change of the flight gap either)."""
    for drive in ("2:0.1:0", "1/2:0.3:1"):
        r = wg.periodicity(wg.preset("A", drive=drive), 60.0, 0.5)
        assert r.state == "no_detachment"
