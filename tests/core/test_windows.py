"""Release windows and convexity changes of core/drive.py against their definitions.

The definitions (model.md section 3, core/drive.py): the bottom releases where the wall's
acceleration z'' <= -(n + 1), the lid where z'' >= n - 1 (units of g); the flight gaps change
convexity only where z'' = -1.  The oracle is z'' written out from the record's Fourier
terms with numpy and sampled densely, independent of the kernels' closed forms, root
isolation and bisection.  Each record-taking function is checked on sine records and on
Fourier records (which take the other branch of every dispatch on the drive code).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from wetgranular.core import drive as D
from wetgranular.core import record as R
from wetgranular.core.laws import DRIVE_FOURIER
from wetgranular.model.record import fourier_record, sine_record

TWO_PI = 2.0 * math.pi


def acc(k, tau):
    """z''(tau) of the record, from its terms (numpy, the oracle)."""
    tau = np.asarray(tau, dtype=float)
    s = np.sin(tau)
    if k[R.K_DRIVE] == DRIVE_FOURIER:
        for j in range(int(k[R.K_NTERMS])):
            q, r, ph = k[R.K_TERMS + 3 * j : R.K_TERMS + 3 * j + 3]
            s = s + r * q * q * np.sin(q * tau + ph)
    return -k[R.K_AMP] * s


def inside(k, wall, a):
    n = k[R.K_N]
    return a <= -(n + 1.0) if wall == 0 else a >= n - 1.0


def margin(k, wall, a):
    n = k[R.K_N]
    return np.abs(a + (n + 1.0)) if wall == 0 else np.abs(a - (n - 1.0))


RECORDS = {
    "sine G4 n0": sine_record(4.0),
    "sine G6 n1.5": sine_record(6.0, n=1.5),
    "sine G3 n2.5": sine_record(3.0, n=2.5),
    "sine G9 n0.3": sine_record(9.0, n=0.3),
    "fourier 2": fourier_record(3.0, [(2, 0.3, 0.7)], n=0.8),
    "fourier 1/2": fourier_record(5.0, [(Fraction(1, 2), 0.4, 1.9)], n=1.4),
    "fourier 3,3/2": fourier_record(2.5, [(3, 0.2, 0.1), (Fraction(3, 2), 0.3, 4.0)], n=0.2),
    "fourier 2/3": fourier_record(6.0, [(Fraction(2, 3), 0.5, 2.5)], n=3.0),
}


@pytest.fixture(params=sorted(RECORDS), name="k")
def _record(request):
    return RECORDS[request.param]


def _phases(k, m=20001):
    return np.linspace(0.0, k[R.K_PERIOD], m)


def test_motion_of_the_record_is_the_written_out_series(k):
    """position, velocity, acceleration through the record's dispatch: the series itself."""
    rng = np.random.default_rng(3)
    for tau in rng.uniform(-20.0, 40.0, 50):
        zs, vs = math.sin(tau), math.cos(tau)
        if k[R.K_DRIVE] == DRIVE_FOURIER:
            for j in range(int(k[R.K_NTERMS])):
                q, r, ph = k[R.K_TERMS + 3 * j : R.K_TERMS + 3 * j + 3]
                zs += r * math.sin(q * tau + ph)
                vs += r * q * math.cos(q * tau + ph)
        assert D.position(tau, k) == pytest.approx(k[R.K_AMP] * zs, rel=1e-13, abs=1e-13)
        assert D.velocity(tau, k) == pytest.approx(k[R.K_AMP] * vs, rel=1e-13, abs=1e-13)
        assert D.acceleration(tau, k) == pytest.approx(float(acc(k, tau)), rel=1e-13, abs=1e-13)


@pytest.mark.parametrize("wall", [0, 1])
def test_in_window_is_the_acceleration_criterion(k, wall):
    rng = np.random.default_rng(11 + wall)
    taus = rng.uniform(-3 * k[R.K_PERIOD], 3 * k[R.K_PERIOD], 3000)
    a = acc(k, taus)
    checked = 0
    for tau, ai in zip(taus, a, strict=True):
        if margin(k, wall, ai) < 1e-7:
            continue  # at a window edge: rounding decides
        assert D.in_window(wall, tau, k) == inside(k, wall, ai), (wall, tau, ai)
        checked += 1
    assert checked > 2900


@pytest.mark.parametrize("wall", [0, 1])
def test_has_window_is_whether_the_criterion_holds_anywhere(k, wall):
    a = acc(k, _phases(k))
    assert D.has_window(wall, k) == bool(np.any(inside(k, wall, a)))


def _without_window(k, wall):
    """Whether ``wall`` has no window (then the criterion holds nowhere: checked)."""
    if D.has_window(wall, k):
        return False
    assert not np.any(inside(k, wall, acc(k, _phases(k))))
    return True


def _assert_window_starts_at(k, wall, t):
    """z'' crosses the threshold at ``t``, from outside the window into it."""
    assert margin(k, wall, float(acc(k, t))) < 1e-9
    assert inside(k, wall, float(acc(k, t + 1e-6)))
    assert not inside(k, wall, float(acc(k, t - 1e-6)))


@pytest.mark.parametrize("wall", [0, 1])
def test_next_start_is_the_first_phase_in_a_window(k, wall):
    """``tau`` itself inside a window, else the first phase after it where one begins."""
    if _without_window(k, wall):
        return
    P = k[R.K_PERIOD]
    rng = np.random.default_rng(5 + wall)
    for tau in rng.uniform(-P, 2 * P, 60):
        t = D.next_start(wall, tau, k)
        if inside(k, wall, float(acc(k, tau))) and margin(k, wall, float(acc(k, tau))) > 1e-9:
            assert t == tau
            continue
        assert tau <= t < tau + P
        # nothing of a window between tau and t (dense), and the window is entered at t
        between = np.linspace(tau, t, 4001)[1:-1]
        ab = acc(k, between)
        assert not np.any(inside(k, wall, ab) & (margin(k, wall, ab) > 1e-7))
        _assert_window_starts_at(k, wall, t)


@pytest.mark.parametrize("wall", [0, 1])
def test_next_start_after_skips_the_window_it_is_in(k, wall):
    """The start of the next window strictly after ``tau``, even from inside a window."""
    if _without_window(k, wall):
        return
    P = k[R.K_PERIOD]
    rng = np.random.default_rng(9 + wall)
    for tau in rng.uniform(-P, 2 * P, 60):
        t = D.next_start_after(wall, tau, k)
        assert tau < t <= tau + P
        _assert_window_starts_at(k, wall, t)
        # no other window start in between: once outside, the criterion never holds again
        grid = np.linspace(tau, t, 6001)[1:-1]
        ins = inside(k, wall, acc(k, grid)) & (margin(k, wall, acc(k, grid)) > 1e-7)
        first_out = np.argmax(~ins) if np.any(~ins) else len(ins)
        assert not np.any(ins[first_out:])


def test_a_wall_without_window_has_no_next_start():
    k = fourier_record(1.2, [(2, 0.1, 0.0)], n=0.5)  # |z''| <= 1.2 (1 + 0.4) < n + 1
    assert not D.has_window(0, k)
    assert D.next_start_after(0, 0.3, k) == math.inf


@pytest.mark.parametrize(
    ("gam", "n", "wall", "has"),
    [
        (2.0, 1.0, 0, False),  # Gamma = n + 1: z'' = -(n + 1) at one phase only, no window
        (2.0 + 1e-9, 1.0, 0, True),
        (0.5, 1.5, 1, False),  # Gamma = n - 1: the lid's tie
        (0.5 + 1e-9, 1.5, 1, True),
        (0.3, 1.5, 1, False),
        (0.01, 0.9, 1, True),  # n < 1: gravity alone pulls the layer off the lid
        (0.01, 1.0, 1, True),  # n = 1: z'' >= 0 at half the phases
        (0.0, 1.0, 1, True),  # n = 1 without drive: z'' = 0 = n - 1 everywhere (>=)
        (0.0, 1.2, 1, False),
    ],
)
def test_sine_has_window_at_and_beside_the_ties(gam, n, wall, has):
    """Detachment needs Gamma > n + 1 strictly (bottom), Gamma > n - 1 or n <= 1 (lid)."""
    assert bool(D.has_window(wall, sine_record(gam, n=n))) is has


def test_sine_windows_closed_forms():
    """Bottom from asin((n+1)/Gamma), lid from pi - asin((1-n)/Gamma) (model.md section 3)."""
    gam, n = 5.0, 1.5
    tb, lb, tl, ll = D.sine_windows(gam, n)
    assert tb == pytest.approx(math.asin(2.5 / 5.0), rel=1e-15)
    assert lb == pytest.approx(math.pi - 2 * math.asin(0.5), rel=1e-15)
    assert tl == pytest.approx(math.pi + math.asin(0.1), rel=1e-15)
    assert ll == pytest.approx(math.pi - 2 * math.asin(0.1), rel=1e-15)
    assert D.sine_windows(0.0, 0.5)[2:] == (math.pi - math.pi / 2, math.pi + math.pi)
    assert D.sine_windows(0.0, 1.5)[3] == 0.0


def test_next_break_bounds_pieces_of_one_convexity(k):
    """Between ``a`` and next_break(a) the sign of -1 - z'' is constant (bottom_convex)."""
    P = k[R.K_PERIOD]
    rng = np.random.default_rng(17)
    has_inflection = bool(np.any(acc(k, _phases(k)) < -1.0)) and bool(
        np.any(acc(k, _phases(k)) > -1.0)
    )
    for a in rng.uniform(-P, 2 * P, 80):
        b = D.next_break(a, k)
        assert a < b <= a + P
        s = -1.0 - acc(k, np.linspace(a, b, 3001)[1:-1])
        convex = D.bottom_convex(a, b, k)
        strict = np.abs(s) > 1e-7
        assert np.all((s[strict] > 0) == convex), (a, b)
        if has_inflection:  # the piece ends at a convexity change, not anywhere
            assert abs(float(acc(k, b)) + 1.0) < 1e-9


def test_head_row_is_head_of_the_row():
    K = np.stack([RECORDS[name] for name in sorted(RECORDS)])
    K[:, : R.N_HEAD] += np.arange(K.shape[0] * R.N_HEAD).reshape(K.shape[0], -1) * 1e-3
    for i in range(K.shape[0]):
        assert D.head_row(K, i) == D.head(K[i])
        assert D.head(K[i]) == tuple(K[i, : R.N_HEAD])


def test_next_break_from_a_break_is_the_following_break():
    """Strictly after ``a``: from a convexity change itself the next one is returned."""
    for k in (RECORDS["sine G4 n0"], RECORDS["fourier 2"]):
        a = D.next_break(0.1, k)
        b = D.next_break(a, k)
        assert b > a
        assert abs(float(acc(k, b)) + 1.0) < 1e-9
        assert D.next_break(b - 1e-9, k) == b


def test_without_inflection_the_pieces_are_half_periods():
    """|z''| < 1 everywhere: the bottom gap is concave throughout; the flight search still
    cuts it at the multiples of half a period."""
    k = sine_record(0.8)
    assert D.sine_inflection(0.8) == -1.0
    for a, b in [
        (0.0, math.pi),
        (0.3, math.pi),
        (math.pi, TWO_PI),
        (4.0, TWO_PI),
        (7.0, 3 * math.pi),
    ]:
        assert D.next_break(a, k) == pytest.approx(b, abs=1e-15)
        assert not D.bottom_convex(a, D.next_break(a, k), k)
    kf = fourier_record(0.5, [(2, 0.1, 0.3)])  # |z''| <= 0.5 (1 + 0.4) < 1
    assert kf[R.K_NBREAK] == 0
    P = kf[R.K_PERIOD]
    for a, b in [(0.0, 0.5 * P), (1.0, 0.5 * P), (0.5 * P, P), (P + 0.1, 1.5 * P)]:
        assert D.next_break(a, kf) == pytest.approx(b, abs=1e-15)


def test_jerk_is_the_derivative_of_the_acceleration_and_bounded():
    """z''' of a Fourier record: the central difference of z'', and below jerk_bound."""
    for name in ("fourier 2", "fourier 1/2", "fourier 3,3/2", "fourier 2/3"):
        k = RECORDS[name]
        taus = np.linspace(0.0, k[R.K_PERIOD], 997)
        h = 1e-5
        for t in taus[::7]:
            fd = (float(acc(k, t + h)) - float(acc(k, t - h))) / (2 * h)
            assert D._jerk(t, k) == pytest.approx(fd, rel=1e-6, abs=1e-6 * k[R.K_AMP])
        assert max(abs(D._jerk(t, k)) for t in taus) <= D.jerk_bound(k)
    q, r = 3.0, 0.2
    k = RECORDS["fourier 3,3/2"]
    assert D.jerk_bound(k) == pytest.approx(2.5 * (1 + r * q**3 + 0.3 * 1.5**3), rel=1e-15)
    assert D.jerk_bound(RECORDS["sine G6 n1.5"]) == 6.0


def test_prepare_reports_whether_the_record_holds_the_drive():
    """True for every sine and for drives within the record's room; False (the point is
    then unresolved) for a drive with more release windows per period than MAX_WINDOWS."""
    work = np.empty(2 * R.MAX_BREAKS)
    for name in sorted(RECORDS):
        assert D.prepare(RECORDS[name].copy(), work) is True
    # a strong q-th harmonic: z'' dips below -(n + 1) q times per period
    for q in (9, 25):
        k = sine_record(3.0)
        k[R.K_DRIVE] = 1.0
        k[R.K_NTERMS] = 1
        k[R.K_TERMS : R.K_TERMS + 3] = (float(q), 0.5, 0.0)
        fits = D.prepare(k, work)
        assert fits is (q <= R.MAX_WINDOWS)
        if fits:
            assert k[R.K_NWIN_B] == q
    with pytest.raises(ValueError, match="windows"):
        fourier_record(3.0, [(2 * R.MAX_WINDOWS + 1, 0.5, 0.0)])


def test_prepare_refuses_more_convexity_changes_than_the_record_holds():
    """No release window at all (|z''| < 3.5 < n - 1 = 4), but z'' = -1 is crossed 58 times
    per period by a 40th harmonic: more than MAX_BREAKS = 48."""
    k = sine_record(1.5, n=5.0)
    k[R.K_DRIVE] = 1.0
    k[R.K_NTERMS] = 1
    k[R.K_TERMS : R.K_TERMS + 3] = (40.0, 2.0 / 1.5 / 1600.0, 0.0)
    assert R.MAX_BREAKS < 58
    assert D.prepare(k, np.empty(2 * R.MAX_BREAKS)) is False
    k[R.K_TERMS] = 30.0  # 44 crossings: fits
    k[R.K_TERMS + 1] = 2.0 / 1.5 / 900.0
    assert D.prepare(k, np.empty(2 * R.MAX_BREAKS)) is True
    assert k[R.K_NBREAK] == 44
    assert k[R.K_NWIN_B] == 0
    assert k[R.K_NWIN_L] == 0


def test_a_window_covering_the_whole_period():
    """z'' >= -1 = n - 1 everywhere (n = 0, |z''| < 1): the lid releases at every phase."""
    k = fourier_record(0.5, [(2, 0.1, 0.3)])
    P = k[R.K_PERIOD]
    assert k[R.K_NWIN_L] == 1
    assert (k[R.K_WIN_L], k[R.K_WIN_L + 1]) == (0.0, P)
    for tau in (0.0, 0.7, 3.0, P - 1e-9, 10.0):
        assert D.in_window(1, tau, k)
        assert D.next_start(1, tau, k) == tau
    assert not D.has_window(0, k)
