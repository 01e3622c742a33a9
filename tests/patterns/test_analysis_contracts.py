"""Contracts of patterns/analysis.py against hand-built fields with known answers.

Each test builds a field whose answer is known analytically (where its zeros are, their
charges, the area of a plaquette's corner polygon, the speed of a kink, the phase drift seen
on a ring) and checks one documented behaviour: tips at and across the grid edges, the
corner rule of the mask, the area filter with a mask, kinks whose normal is along y, the
tracker's positions, linking and ring, and the summary's second half, period and last
front length.
"""

import math

import numpy as np
import pytest

from wetgranular.patterns import (
    PatternAnalyzer,
    PatternParams,
    TipTracker,
    front_mask,
    front_normal_velocity,
    label_domains,
    phase_singularities,
    uniform_states,
)

# --- phase singularities on a tiny periodic grid ----------------------------------------

N = 12  # grid points per side of the index-unit grids below


def sin_field(cx, cy, eps=1.0, n=N):
    """``sin(2 pi (ix - cx) / n) + i eps sin(2 pi (iy - cy) / n)`` on an n x n index grid.

    Smooth and periodic, with exactly four simple zeros: at ix in {cx, cx + n/2} and iy in
    {cy, cy + n/2} (mod n); near (cx, cy) the field is ``u + i eps v``, charge +1, and each
    shift by n/2 flips the sign of one component, so the charges are +1, -1, -1, +1.
    """
    iy, ix = np.mgrid[0:n, 0:n].astype(float)
    return np.sin(2 * np.pi * (ix - cx) / n) + 1j * eps * np.sin(2 * np.pi * (iy - cy) / n)


def sin_field_tips(cx, cy, n=N):
    """The four zeros of :func:`sin_field` as sorted (x, y, charge) in index units."""
    return sorted(
        ((cx + ox) % n, (cy + oy) % n, sx * sy)
        for ox, sx in ((0.0, 1), (n / 2, -1))
        for oy, sy in ((0.0, 1), (n / 2, -1))
    )


def tips(a, **kw):
    ij, charge = phase_singularities(a, **kw)
    return sorted((float(x), float(y), int(q)) for (x, y), q in zip(ij, charge, strict=True))


@pytest.mark.parametrize("cy", [0.5, 1.5, N - 1.5, N - 0.5])
@pytest.mark.parametrize("cx", [0.5, 1.5, N - 1.5, N - 0.5])
def test_tips_next_to_and_across_the_grid_edges(cx, cy):
    """Without a mask the grid is periodic: a zero in the plaquette that wraps from the last
    column (row) to the first is a tip at x (y) = n - 1/2.  With a mask the grid is bounded:
    the wrapping plaquettes are not plaquettes, while those of the first, second, last but
    one rows and columns are, even with the mask covering the whole grid."""
    a = sin_field(cx, cy)
    want = sin_field_tips(cx, cy)
    assert tips(a) == want
    full = np.ones((N, N), dtype=bool)
    bounded = [t for t in want if t[0] < N - 1 and t[1] < N - 1]
    assert tips(a, mask=full) == bounded


def test_a_tip_needs_all_four_corners_of_its_plaquette_in_the_mask():
    """Remove one grid point from a full mask, for every point in turn: a tip disappears
    exactly when the point is one of the four corners (ix, iy), (ix + 1, iy), (ix, iy + 1),
    (ix + 1, iy + 1) of its plaquette, and no other point matters."""
    want = sin_field_tips(4.5, 4.5)  # tips at 4.5 and 10.5: one touches the last row/column
    a = sin_field(4.5, 4.5)
    lost_somewhere = set()
    for py in range(N):
        for px in range(N):
            mask = np.ones((N, N), dtype=bool)
            mask[py, px] = False
            kept = []
            for x, y, q in want:
                ix, iy = int(x - 0.5), int(y - 0.5)
                if (px, py) in {(ix, iy), (ix + 1, iy), (ix, iy + 1), (ix + 1, iy + 1)}:
                    lost_somewhere.add((x, y))
                else:
                    kept.append((x, y, q))
            assert tips(a, mask=mask) == kept, (px, py)
    assert lost_somewhere == {(x, y) for x, y, _ in want}


def test_a_mask_that_cuts_the_grid_keeps_the_plaquettes_inside_it():
    """A mask of the columns 0..8 (touching three grid edges): the tips in plaquettes with
    both columns <= 8 are found, one with its right corners in column 9 is not."""
    a = sin_field(7.5, 2.5)  # tips at x = 7.5 (columns 7, 8) and 1.5; y = 2.5 and 8.5
    mask = np.zeros((N, N), dtype=bool)
    mask[:, :9] = True
    assert tips(a, mask=mask) == sin_field_tips(7.5, 2.5)
    mask[:, 8] = False  # now the x = 7.5 plaquettes lose their right corners
    assert tips(a, mask=mask) == [t for t in sin_field_tips(7.5, 2.5) if t[0] == 1.5]


@pytest.mark.parametrize("eps", [0.05, 0.2, 1.0])
def test_area_filter_applies_with_and_without_a_mask(eps):
    """Anisotropic zeros ``u + i eps v`` centred in their plaquettes: the corner values are
    (+-s, +-eps s), s = sin(pi / 12), so the polygon area is 4 eps s^2 and the largest squared
    modulus s^2 (1 + eps^2): normalised area 4 eps / (1 + eps^2).  A min_area just below it
    keeps the four tips, just above it drops them, and the default 0.3 keeps only the
    isotropic ones; the same with a mask covering the whole grid."""
    a = sin_field(4.5, 4.5, eps)
    want = sin_field_tips(4.5, 4.5)
    ratio = 4 * eps / (1 + eps**2)
    for mask in (None, np.ones((N, N), dtype=bool)):
        assert tips(a, mask=mask, min_area=ratio * (1 - 1e-6)) == want
        assert tips(a, mask=mask, min_area=ratio * (1 + 1e-6)) == []
        assert tips(a, mask=mask) == (want if ratio > 0.3 else [])


# --- kinks with their normal along y ---------------------------------------------------


@pytest.mark.parametrize(("k", "ja", "jb", "phase0"), [(2, 0, 1, 0.0), (3, 2, 0, 0.2)])
def test_normal_velocity_of_a_kink_whose_normal_is_along_y(k, ja, jb, phase0):
    """A kink from state jb (small y) to ja (large y), A = (e_ja (1 + T) + e_jb (1 - T)) / 2
    with T = tanh((y - y0 - c t) / 2), moving towards +y at c = 0.7: every front point has
    its differing neighbours along y only, and v_n = +c on the ja side, -c on the jb side."""
    n, dx, c, dt = 48, 0.2, 0.7, 0.05
    x = np.arange(n) * dx
    _, yy = np.meshgrid(x, x)
    ea, eb = np.exp(1j * (phase0 + 2 * np.pi * np.array([ja, jb]) / k))

    def field(t):
        tt = np.tanh((yy - 4.1 - c * t) / 2)
        return 0.5 * (ea * (1 + tt) + eb * (1 - tt))

    a0, a1 = field(0.0), field(dt)
    inside = np.ones((n, n), dtype=bool)
    v = front_normal_velocity(a0, a1, dt, k, dx, mask=inside, phase0=phase0)
    lab = label_domains(0.5 * (a0 + a1), k, mask=inside, phase0=phase0)
    on = np.isfinite(v)
    assert on.any()
    np.testing.assert_array_equal(on, front_mask(lab))
    np.testing.assert_allclose(v[on & (lab == ja)], c, rtol=5e-3)
    np.testing.assert_allclose(v[on & (lab == jb)], -c, rtol=5e-3)


# --- uniform states of small modulus --------------------------------------------------


@pytest.mark.parametrize(
    ("k", "mu", "forcing", "modulus"),
    [
        # k = 2, nu = beta = 0: real A with mu A - A^3 + gamma A = 0, |A| = sqrt(mu + gamma)
        (2, 0.1, 0.05, math.sqrt(0.15)),
        # k = 4: dR/dt = mu R - R^3 (1 - gamma cos 4 phi), stable at cos 4 phi = 1
        (4, 0.1, 0.5, math.sqrt(0.1 / 0.5)),
    ],
    ids=["k2", "k4"],
)
def test_uniform_states_of_small_modulus_are_all_found(k, mu, forcing, modulus):
    """Locked states closer to each other than 1 (|A| < 0.5) are distinct states, not
    duplicates: all k of them, at the analytic modulus and phases 2 pi j / k."""
    p = PatternParams.default(k, mu=mu, nu=0.0, beta=0.0, forcing=forcing)
    states = uniform_states(p)
    want = modulus * np.exp(2j * np.pi * np.arange(k) / k)
    assert len(states) == k
    np.testing.assert_allclose(states, want, atol=1e-7)


# --- the tip tracker ------------------------------------------------------------------

BOX, NG = 40.0, 96
DX = BOX / NG
XC = (np.arange(NG) + 0.5) * DX - BOX / 2  # cell centres (container.coordinates)
XX, YY = np.meshgrid(XC, XC)
DISC = np.hypot(XX, YY) < 15.0


def vortex(x0, y0, charge=1):
    """A linear zero of winding ``charge`` at (x0, y0) (ell)."""
    return (XX - x0) + 1j * charge * (YY - y0)


def test_tracker_reports_plaquette_centres_and_an_empty_snapshot_as_m_by_3():
    """Tips at plaquette centres x[ix] + dx / 2 are reported there (x, y, charge); a snapshot
    without tips gives an array of shape (0, 3)."""
    tr = TipTracker(BOX, NG)
    x0, y0 = XC[30] + DX / 2, XC[57] + DX / 2
    got = tr.update(0.0, vortex(x0, y0, -1), DISC)
    np.testing.assert_allclose(got, [[x0, y0, -1.0]], atol=1e-12)
    assert tr.update(1.0, np.ones((NG, NG), dtype=complex), DISC).shape == (0, 3)


def test_ring_is_centred_on_the_latest_tip_position():
    """A tip walking (2 dx, -dx) per snapshot in a medium whose phase drifts at a rate that
    depends on position, A = z exp(-i w(x, y) t) with w = w0 + gx x + gy y (z the linear
    zero, |exp| = 1: the tip is where z vanishes).  The ring mean of -d(arg A)/dt over a
    circle is w at its centre (w is linear), and the tip's own move changes no ring mean
    of arg z (a ring enclosing it): each estimate, the one at the second snapshot included,
    is w at the tip position of the snapshot before, where the ring was centred."""
    w0, gx, gy, dt = 0.3, 0.08, -0.06, 0.5
    i0, j0 = 40, 50
    tr = TipTracker(BOX, NG)
    times, pos = [], []
    for step in range(7):
        t = step * dt
        x0, y0 = XC[i0 + 2 * step] + DX / 2, XC[j0 - step] + DX / 2
        a = vortex(x0, y0) * np.exp(-1j * (w0 + gx * XX + gy * YY) * t)
        tr.update(t, a, DISC)
        times.append(t)
        pos.append((x0, y0))
    (traj,) = tr.trajectories()
    np.testing.assert_allclose(traj["x"], [p[0] for p in pos], atol=1e-9)
    np.testing.assert_allclose(traj["y"], [p[1] for p in pos], atol=1e-9)
    rate = [w0 + gx * x + gy * y for x, y in pos[:-1]]  # at the ring centres, per estimate
    for i, t in enumerate(times[1:]):
        (f,) = tr.rotation_frequencies(t_from=t)
        assert f == pytest.approx(np.mean(rate[i:]) / (2 * np.pi), abs=2e-4)


def test_two_snapshots_give_one_rotation_estimate():
    """A rigid rotation at omega seen at two snapshots only: one estimate, omega / 2 pi."""
    omega = 0.4
    tr = TipTracker(BOX, NG)
    for t in (0.0, 1.0):
        tr.update(t, vortex(0.1, -0.2) * np.exp(-1j * omega * t), DISC)
    assert tr.rotation_frequencies() == [pytest.approx(omega / (2 * np.pi), rel=1e-9)]


def test_a_repeated_snapshot_adds_no_estimate():
    """The same time twice (dt = 0, e.g. a frame written again on a resume) adds nothing:
    the rotation frequency is that of the other snapshots, no division by zero."""
    omega = 0.4
    tr = TipTracker(BOX, NG)
    for t in (0.0, 1.0, 1.0, 2.0):
        tr.update(t, vortex(0.1, -0.2) * np.exp(-1j * omega * t), DISC)
    assert tr.rotation_frequencies() == [pytest.approx(omega / (2 * np.pi), rel=1e-9)]
    assert len(tr.trajectories()[0]["t"]) == 4


def test_a_tip_of_the_other_charge_at_the_same_place_starts_a_new_track():
    """A +1 tip replaced by a -1 tip at the same position: tips link to equal charge only,
    so the +1 track ends and a -1 track starts."""
    tr = TipTracker(BOX, NG)
    x0, y0 = XC[48] + DX / 2, XC[48] + DX / 2
    tr.update(0.0, vortex(x0, y0, 1), DISC)
    tr.update(1.0, vortex(x0, y0, -1), DISC)
    got = sorted((t["charge"], len(t["t"]), t["alive"]) for t in tr.trajectories())
    assert got == [(-1, 1, True), (1, 1, False)]


def test_one_tip_continues_one_track_only():
    """Two +1 tips 1.7 ell apart (both within max_link of either), then only one of them:
    it continues one of the two tracks, the other track ends."""
    tr = TipTracker(BOX, NG)
    xa, xb, y0 = XC[44] + DX / 2, XC[48] + DX / 2, XC[48] + DX / 2
    tr.update(0.0, vortex(xa, y0) * vortex(xb, y0), DISC)
    tr.update(1.0, vortex(xa, y0), DISC)
    trajs = tr.trajectories()
    assert len(trajs) == 2
    assert sorted(len(t["t"]) for t in trajs) == [1, 2]
    assert sorted(t["alive"] for t in trajs) == [False, True]


# --- the summary ------------------------------------------------------------------------


def _k3_params():
    return PatternParams.default(3, radius=15.0, box=BOX, grid_size=NG, t_end=8.0)


def test_summary_rotation_uses_the_second_half_of_unevenly_spaced_snapshots():
    """Snapshots not evenly spaced, the run ending at 8 (second half: t >= 4).  The pattern
    turns at w1 = -0.6 rad/tau until 3.9, then at w2 = +0.3: every estimate at t >= 4 is w2,
    the one at 3.9 (from 3 to 3.9) is w1 and must not be averaged in."""
    w1, w2, ts = -0.6, 0.3, 3.9
    an = PatternAnalyzer(_k3_params())
    for t in (0.0, 1.0, 2.0, 3.0, 3.9, 4.5, 5.0, 6.0, 7.0, 7.8, 8.0):
        th = w1 * min(t, ts) + w2 * max(t - ts, 0.0)
        an.update(t, np.tanh(np.hypot(XX, YY)) * np.exp(1j * (np.arctan2(YY, XX) - th)))
    s = an.summary()
    assert s["rotation_frequency"] == pytest.approx(w2 / (2 * np.pi), rel=1e-6)
    assert s["rotation_period"] == pytest.approx(2 * np.pi / w2, rel=1e-6)


def test_summary_of_a_standing_spiral():
    """A tip that does not turn: rotation frequency 0 and no finite rotation period."""
    an = PatternAnalyzer(_k3_params())
    a = np.tanh(np.hypot(XX, YY)) * np.exp(1j * np.arctan2(YY, XX))
    for t in (0.0, 1.0, 2.0):
        an.update(t, a)
    s = an.summary()
    assert s["n_tips"] == 1
    assert s["rotation_frequency"] == 0.0
    assert not math.isfinite(s["rotation_period"])


def test_summary_front_length_is_that_of_the_last_of_three_snapshots():
    """Periodic grid, straight kinks along y: 2, 4, then 6 of them; the summary reports the
    6 of the last snapshot, 6 box pi / 4 (edge count times pi / 4)."""
    q = PatternParams.default(2, radius="none", box=BOX, grid_size=NG, t_end=3.0)
    an = PatternAnalyzer(q)
    for t, m in ((0.0, 1), (1.0, 2), (2.0, 3)):
        an.update(t, np.tanh(3 * np.sin(2 * np.pi * m * (XX + 0.1) / q.box)) + 0j)
    assert an.summary()["front_length"] == pytest.approx(6 * q.box * np.pi / 4, rel=1e-12)
