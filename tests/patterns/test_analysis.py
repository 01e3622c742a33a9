import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wetgranular.patterns import (
    TipTracker,
    front_length,
    front_mask,
    front_normal_velocity,
    label_domains,
    locked_phase_offset,
    phase_singularities,
)


def grid(n=64, box=32.0):
    x = (np.arange(n) + 0.5) * box / n - box / 2
    return x, np.meshgrid(x, x)


@pytest.mark.parametrize("charge", [1, -1])
def test_vortex_found_with_its_charge_and_position(charge):
    x, (xx, yy) = grid()
    x0, y0 = 3.1, -4.7
    a = np.tanh(np.hypot(xx - x0, yy - y0)) * np.exp(1j * charge * np.arctan2(yy - y0, xx - x0))
    mask = np.hypot(xx, yy) < 14
    ij, q = phase_singularities(a, mask=mask)
    assert q.tolist() == [charge]
    dx = x[1] - x[0]
    pos = x[0] + ij[0] * dx
    assert np.hypot(pos[0] - x0, pos[1] - y0) < dx


def test_ising_kink_gives_no_spurious_tips():
    x, (xx, yy) = grid()
    rng = np.random.default_rng(0)
    a = np.tanh(xx + 0.3 * np.sin(yy)) + 1e-9 * rng.standard_normal(xx.shape) * 1j
    ij, q = phase_singularities(a)
    assert len(q) == 0


def test_labels_and_phase_offset():
    x, (xx, yy) = grid(32, 16.0)
    k, phi0 = 3, 0.3
    true = (xx > 0).astype(int) + (yy > 0).astype(int)
    a = 1.2 * np.exp(1j * (phi0 + 2 * np.pi * true / k))
    assert locked_phase_offset(a, k) == pytest.approx(phi0)
    assert np.array_equal(label_domains(a, k), true)


def test_front_length_of_a_circle():
    x, (xx, yy) = grid(256, 64.0)
    lab = (np.hypot(xx, yy) < 20).astype(int)
    assert front_length(lab, x[1] - x[0]) == pytest.approx(2 * np.pi * 20, rel=0.03)
    fm = front_mask(lab)
    assert fm.any()
    assert not fm[128, 128]


def test_normal_velocity_of_a_moving_tanh_front():
    x, (xx, yy) = grid(256, 64.0)
    c, dt = 0.4, 0.1

    def field(t):
        return np.tanh(xx - 5 - c * t) + 0j

    v = front_normal_velocity(field(0), field(dt), dt, 2, x[1] - x[0])
    vals = v[np.isfinite(v)]
    assert vals.size > 0
    np.testing.assert_allclose(np.abs(vals), c, rtol=0.03)  # O(dx^2, dt^2) differences


def test_tip_tracker_measures_rigid_rotation():
    n, box = 96, 40.0
    x, (xx, yy) = grid(n, box)
    omega = 0.3
    tr = TipTracker(box, n)
    mask = np.hypot(xx, yy) < 15
    for t in np.arange(0, 10.01, 0.25):
        th = np.arctan2(yy, xx) - omega * t
        # three-armed: phase locked into plateaus, still winding once
        ph = th + 0.4 * np.sin(3 * th)
        tr.update(t, np.tanh(np.hypot(xx, yy)) * np.exp(1j * ph), mask)
    f = tr.rotation_frequencies()
    assert len(f) == 1
    assert f[0] == pytest.approx(omega / (2 * np.pi), rel=1e-3)
    traj = tr.trajectories()[0]
    assert traj["charge"] == 1
    assert len(traj["t"]) == 41


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), modes=st.integers(2, 5))
def test_total_charge_on_a_periodic_grid_is_zero(seed, modes):
    """Topology: the windings of a smooth periodic field sum to zero on the torus."""
    n, box = 48, 24.0
    x = (np.arange(n) + 0.5) * box / n
    xx, yy = np.meshgrid(x, x)
    rng = np.random.default_rng(seed)
    a = np.zeros((n, n), complex)
    for kx in range(-modes, modes + 1):
        for ky in range(-modes, modes + 1):
            c = rng.standard_normal() + 1j * rng.standard_normal()
            a += c * np.exp(2j * np.pi * (kx * xx + ky * yy) / box)
    _, q = phase_singularities(a, min_area=0.0)
    assert q.sum() == 0


def _vortex_params(**kw):
    from wetgranular.patterns import PatternParams

    return PatternParams.default(3, radius=15.0, box=40.0, grid_size=96, t_end=10.0, **kw)


def _rotating_vortex(p, phase_of_t, times):
    x = (np.arange(p.grid_size) + 0.5) * p.dx - p.box / 2
    xx, yy = np.meshgrid(x, x)
    for t in times:
        th = np.arctan2(yy, xx) - phase_of_t(t)
        yield t, np.tanh(np.hypot(xx, yy)) * np.exp(1j * (th + 0.4 * np.sin(3 * th)))


def test_summary_rotation_is_measured_over_the_second_half_with_its_sign():
    """Clockwise at 0.6 rad/tau up to t = 4.75, then counter-clockwise at 0.3 rad/tau."""
    from wetgranular.patterns import PatternAnalyzer

    p = _vortex_params()
    w1, w2, ts = -0.6, 0.3, 4.75

    def phase(t):
        return w1 * min(t, ts) + w2 * max(t - ts, 0.0)

    an = PatternAnalyzer(p)
    for t, a in _rotating_vortex(p, phase, np.arange(0.0, 10.01, 0.25)):
        an.update(t, a)
    s = an.summary()
    assert s["k"] == 3
    assert s["n_tips"] == 1
    assert s["rotation_frequency"] == pytest.approx(w2 / (2 * np.pi), rel=1e-3)
    assert s["rotation_frequencies"] == [pytest.approx(w2 / (2 * np.pi), rel=1e-3)]
    assert s["rotation_period"] == pytest.approx(2 * np.pi / w2, rel=1e-3)
    # the whole-run mean would be near zero: the first half is excluded, not averaged in
    whole = an.tracker.rotation_frequencies()
    assert whole[0] < 0.3 * w2 / (2 * np.pi)


def test_summary_front_speed_over_the_second_half():
    """Straight 2:1 kinks moving at 0.2 ell/tau, then at 0.5 ell/tau from t = 5."""
    from wetgranular.patterns import PatternAnalyzer, PatternParams

    p = PatternParams.default(2, radius="none", box=40.0, grid_size=128, t_end=10.0)
    x = (np.arange(p.grid_size) + 0.5) * p.dx - p.box / 2
    xx, _ = np.meshgrid(x, x)
    an = PatternAnalyzer(p)
    for t in np.arange(0.0, 10.01, 0.5):
        pos = -5.0 + 0.2 * min(t, 5.0) + 0.5 * max(t - 5.0, 0.0)
        # two periodic kinks, at pos and pos + box / 2, moving together
        an.update(t, np.tanh(3 * np.sin(2 * np.pi * (xx - pos) / p.box)) + 0j)
    s = an.summary()
    assert s["mean_front_speed"] == pytest.approx(0.5, rel=0.05)
    assert s["n_tips"] == 0
    assert np.isnan(s["rotation_frequency"])
    assert np.isnan(s["rotation_period"])
    assert s["rotation_frequencies"] == []
    # two straight kinks along the grid: the edge count is exactly their length, times the
    # pi / 4 that corrects the count of lines at random angles (front_length's docstring)
    assert s["front_length"] == pytest.approx(2 * p.box * np.pi / 4, rel=1e-12)


def test_summary_of_an_empty_analyzer():
    from wetgranular.patterns import PatternAnalyzer

    s = PatternAnalyzer(_vortex_params()).summary()
    assert s["n_tips"] == 0
    assert np.isnan(s["rotation_frequency"])
    assert np.isnan(s["mean_front_speed"])
    assert np.isnan(s["front_length"])


def _cgle_uniform(p, a):
    """dA/dt of a uniform state (the k:1 forced CGLE without the Laplacian, model spec)."""
    return (
        complex(p.mu, p.nu) * a
        - complex(1.0, p.beta) * abs(a) ** 2 * a
        + p.forcing * np.conj(a) ** (p.k - 1)
    )


@pytest.mark.parametrize(
    ("k", "nu", "beta", "forcing"), [(2, 0.3, -0.4, 1.0), (3, -0.2, 0.5, 0.9), (4, 0.1, 0.2, 0.8)]
)
def test_uniform_states_are_the_stable_fixed_points_away_from_special_values(k, nu, beta, forcing):
    """Generic nu, beta != 0: k states, each a fixed point of the uniform equation (residual
    below 1e-8), linearly stable, of one modulus, rotated by 2 pi / k from one another (the
    symmetry A -> A exp(2 pi i / k) of the k:1 equation), sorted by phase."""
    from wetgranular.patterns import PatternParams, uniform_states

    p = PatternParams.default(k, nu=nu, beta=beta, forcing=forcing, dt=0.05)
    states = uniform_states(p)
    assert len(states) == k
    for a in states:
        assert abs(_cgle_uniform(p, a)) < 1e-8
        h = 1e-6
        jac = np.empty((2, 2))
        for j, d in enumerate((h, 1j * h)):
            df = (_cgle_uniform(p, a + d) - _cgle_uniform(p, a - d)) / (2 * h)
            jac[:, j] = (df.real, df.imag)
        assert np.all(np.linalg.eigvals(jac).real < 0)
    np.testing.assert_allclose(np.abs(states), abs(states[0]), rtol=1e-8)
    rotated = states * np.exp(2j * np.pi / k)
    for r in rotated:
        assert np.min(np.abs(states - r)) < 1e-6
    phases = np.mod(np.angle(states), 2 * np.pi)
    assert np.all(np.diff(phases) > 0)


# --- labels and fronts against brute-force oracles (loops over the grid) -------------------


def _front_oracle(labels, periodic):
    n, m = labels.shape
    out = np.zeros(labels.shape, dtype=bool)
    pairs = 0
    for i in range(n):
        for j in range(m):
            if labels[i, j] < 0:
                continue
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                ii, jj = i + di, j + dj
                if periodic:
                    ii, jj = ii % n, jj % m
                elif not (0 <= ii < n and 0 <= jj < m):
                    continue
                if labels[ii, jj] >= 0 and labels[ii, jj] != labels[i, j]:
                    out[i, j] = True
                    pairs += (di, dj) in ((1, 0), (0, 1))
    return out, pairs


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_front_mask_and_length_match_a_brute_force_count(periodic, seed):
    rng = np.random.default_rng(seed)
    labels = rng.integers(-1, 3, size=(7, 9))
    labels[rng.random(labels.shape) < 0.5] = 1  # larger domains
    want_mask, pairs = _front_oracle(labels, periodic)
    np.testing.assert_array_equal(front_mask(labels, periodic=periodic), want_mask)
    assert front_length(labels, 0.3, periodic=periodic) == pytest.approx(
        pairs * 0.3 * np.pi / 4, rel=1e-12
    )
    if not periodic:  # the default is a bounded domain
        np.testing.assert_array_equal(front_mask(labels), want_mask)
        assert front_length(labels, 0.3) == front_length(labels, 0.3, periodic=False)


@pytest.mark.parametrize("k", [2, 3, 4])
def test_labels_are_the_nearest_locked_state(k):
    """Label j: the state phase0 + 2 pi j / k nearest in angle (brute force); -1 outside the
    mask; the default phase0 recovers the offset of a field made of locked states."""
    rng = np.random.default_rng(k)
    a = rng.normal(size=(6, 8)) + 1j * rng.normal(size=(6, 8))
    phase0 = 0.37
    centres = phase0 + 2 * np.pi * np.arange(k) / k
    dist = np.abs(np.angle(np.exp(1j * (np.angle(a)[..., None] - centres))))
    np.testing.assert_array_equal(label_domains(a, k, phase0=phase0), np.argmin(dist, axis=-1))
    mask = rng.random(a.shape) < 0.6
    masked = label_domains(a, k, phase0=phase0, mask=mask)
    np.testing.assert_array_equal(masked[~mask], -1)
    np.testing.assert_array_equal(masked[mask], np.argmin(dist, axis=-1)[mask])
    phi0 = rng.uniform(-np.pi / k, np.pi / k)
    states = rng.integers(0, k, size=(6, 8))
    locked = rng.uniform(0.5, 2.0, size=(6, 8)) * np.exp(1j * (phi0 + 2 * np.pi * states / k))
    assert locked_phase_offset(locked, k) == pytest.approx(phi0, abs=1e-12)
    np.testing.assert_array_equal(label_domains(locked, k), states)
    noise = locked.copy()
    noise[~mask] = 5.0 * np.exp(1j * (phi0 + 0.4))  # off-state points outside the mask
    assert locked_phase_offset(noise, k, mask) == pytest.approx(phi0, abs=1e-12)
    assert locked_phase_offset(np.array([1.0, -1.0], dtype=complex), 1) == 0.0  # no phase


@pytest.mark.parametrize(
    ("k", "ja", "jb", "phase0"), [(2, 0, 1, 0.0), (3, 1, 2, 0.2), (4, 3, 0, -0.1), (4, 1, 3, 0.3)]
)
def test_normal_velocity_of_an_oblique_front_with_its_sign_on_both_sides(k, ja, jb, phase0):
    """A kink from locked state ja to jb, A = (e_ja (1 + T) + e_jb (1 - T)) / 2 with
    T = tanh((n.x - x0 - c t) / 2) at 0.3 rad, c = 0.7: domain jb invades domain ja, so
    v_n = +c on the ja side and -c on the jb side (within 0.5 %).  With a mask the grid is
    bounded (no front at its edges); without one it is periodic and the wrap-around kink at
    the edges is measured too."""
    n, dx, theta, c, dt = 64, 0.2, 0.3, 0.7, 0.05
    x = np.arange(n) * dx
    xx, yy = np.meshgrid(x, x)
    s = xx * np.cos(theta) + yy * np.sin(theta)
    ea, eb = np.exp(1j * (phase0 + 2 * np.pi * np.array([ja, jb]) / k))

    def field(t):
        tt = np.tanh((s - 6.4 - c * t) / 2)
        return 0.5 * (ea * (1 + tt) + eb * (1 - tt))

    a0, a1 = field(0.0), field(dt)
    inside = np.ones((n, n), dtype=bool)
    v = front_normal_velocity(a0, a1, dt, k, dx, mask=inside, phase0=phase0)
    lab = label_domains(0.5 * (a0 + a1), k, mask=inside, phase0=phase0)
    assert set(np.unique(lab)) == {ja, jb}
    on = np.isfinite(v)
    np.testing.assert_array_equal(on, front_mask(lab))
    np.testing.assert_allclose(v[on & (lab == ja)], c, rtol=5e-3)
    np.testing.assert_allclose(v[on & (lab == jb)], -c, rtol=5e-3)
    assert not on[:, [0, -1]].any()
    wrapped = front_normal_velocity(a0, a1, dt, k, dx, phase0=phase0)
    assert np.isfinite(wrapped[:, [0, -1]]).all()
    np.testing.assert_allclose(wrapped[on], v[on], rtol=1e-12)


def _singularities_oracle(a, mask, min_area=0.3):
    """Plaquette by plaquette: the winding of arg A around its corners and the area of the
    corner polygon (a slow readable reference of phase_singularities)."""
    ny, nx = a.shape
    found = []
    for iy in range(ny):
        for ix in range(nx):
            corners = [(iy, ix), (iy, ix + 1), (iy + 1, ix + 1), (iy + 1, ix)]
            if mask is not None:
                if iy + 1 >= ny or ix + 1 >= nx or not all(mask[c] for c in corners):
                    continue
            z = [a[c[0] % ny, c[1] % nx] for c in corners]
            turn = sum(np.angle(z[(i + 1) % 4] / z[i]) for i in range(4))
            area = 0.5 * abs(sum((np.conj(z[i]) * z[(i + 1) % 4]).imag for i in range(4)))
            if area <= min_area * max(abs(v) ** 2 for v in z):
                continue
            w = round(turn / (2 * np.pi))
            if w:
                found.append((ix + 0.5, iy + 0.5, w))
    return sorted(found)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_phase_singularities_match_a_plaquette_by_plaquette_count(seed):
    rng = np.random.default_rng(seed)
    n = 24
    yy, xx = np.mgrid[0:n, 0:n].astype(float)
    a = np.ones((n, n), dtype=complex)
    for _ in range(4):  # random vortices of either charge, some near the mask edge
        x0, y0 = rng.uniform(2, n - 2, size=2)
        s = rng.choice([-1, 1])
        a *= ((xx - x0) + 1j * s * (yy - y0)) / 3.0
    a *= np.exp(1j * rng.uniform(0, 2 * np.pi))
    mask = np.hypot(xx - n / 2 + rng.uniform(-3, 3), yy - n / 2) < rng.uniform(6, 11)
    for m in (mask, None):
        ij, charge = phase_singularities(a, mask=m)
        got = sorted((float(x), float(y), int(c)) for (x, y), c in zip(ij, charge, strict=True))
        assert got == _singularities_oracle(a, m)
    assert _singularities_oracle(a, mask), "no tip inside the mask: the test checks little"
    ij, charge = phase_singularities(a, mask=mask, min_area=0.05)
    got = sorted((float(x), float(y), int(c)) for (x, y), c in zip(ij, charge, strict=True))
    assert got == _singularities_oracle(a, mask, min_area=0.05)


def test_bilinear_interpolation_matches_scipy_with_wrap():
    from scipy import ndimage

    from wetgranular.patterns.analysis import _bilinear

    rng = np.random.default_rng(5)
    a = rng.normal(size=(7, 9)) + 1j * rng.normal(size=(7, 9))
    fx = rng.uniform(-3, 12, 50)
    fy = rng.uniform(-3, 10, 50)
    want = ndimage.map_coordinates(a.real, [fy, fx], order=1, mode="grid-wrap") + 1j * (
        ndimage.map_coordinates(a.imag, [fy, fx], order=1, mode="grid-wrap")
    )
    np.testing.assert_allclose(_bilinear(a, fx, fy), want, rtol=1e-12, atol=1e-12)


def test_tip_tracker_follows_two_tips_of_opposite_charge_and_drops_a_lost_one():
    """A +1 tip and a -1 tip at rest, far apart, the phase drifting at -omega: two tracks of
    the right charge at their positions (within half a cell), rotation -<d arg A/dt>/W =
    +omega and -omega; when the -1 tip disappears its track stops being alive."""
    n, box = 96, 40.0
    x, (xx, yy) = grid(n, box)
    dx = box / n
    omega = 0.4
    tr = TipTracker(box, n)
    mask = np.hypot(xx, yy) < 18
    for t in np.arange(0, 3.01, 0.25):
        za = (xx + 8.0) + 1j * (yy - 1.0)
        zb = (xx - 8.0) + 1j * (yy + 2.0)
        a = np.tanh(np.abs(za) / 2) * np.exp(1j * (np.angle(za) - omega * t))
        a = a * np.tanh(np.abs(zb) / 2) * np.exp(-1j * np.angle(zb))
        tips = tr.update(t, a, mask)
        assert sorted(tips[:, 2].tolist()) == [-1, 1]
    trajs = {t["charge"]: t for t in tr.trajectories()}
    assert set(trajs) == {-1, 1}
    assert np.all(np.abs(trajs[1]["x"] + 8.0) <= dx / 2 + 1e-9)
    assert np.all(np.abs(trajs[1]["y"] - 1.0) <= dx / 2 + 1e-9)
    assert np.all(np.abs(trajs[-1]["x"] - 8.0) <= dx / 2 + 1e-9)
    assert len(trajs[1]["t"]) == 13
    f = dict(zip((tk.charge for tk in tr.tracks), tr.rotation_frequencies(), strict=True))
    assert f[1] == pytest.approx(omega / (2 * np.pi), rel=2e-2)
    # the -1 tip sees the same phase drift -omega: Omega = -(-omega) / W = -omega
    assert f[-1] == pytest.approx(-omega / (2 * np.pi), rel=2e-2)
    assert tr.rotation_frequencies(t_from=10.0) == [pytest.approx(np.nan, nan_ok=True)] * 2
    za = (xx + 8.0) + 1j * (yy - 1.0)
    tr.update(3.25, np.tanh(np.abs(za) / 2) * np.exp(1j * np.angle(za)), mask)
    alive = {t["charge"]: t["alive"] for t in tr.trajectories()}
    assert alive == {1: True, -1: False}
    assert len(tr.rotation_frequencies()) == 1


def test_tip_tracker_off_centre_rotation_and_link_distance():
    """A three-armed pattern rotating rigidly around a tip at (5, -3): the ring around the
    tip (not around the origin) measures omega.  A tip that jumps 7 cells (2.9 ell) is
    linked; one that jumps 8 cells (3.3 ell, more than max_link = 3) starts a new track."""
    n, box = 96, 40.0
    x, (xx, yy) = grid(n, box)
    dx = box / n
    omega = 0.3
    tr = TipTracker(box, n)
    for t in np.arange(0, 2.01, 0.25):
        th = np.arctan2(yy + 3.0, xx - 5.0) - omega * t
        amp = np.tanh(np.hypot(xx - 5.0, yy + 3.0))
        tr.update(t, amp * np.exp(1j * (th + 0.4 * np.sin(3 * th))), np.hypot(xx, yy) < 15)
    assert tr.rotation_frequencies() == [pytest.approx(omega / (2 * np.pi), rel=1e-2)]

    def tip_at(cx):
        z = (xx - cx) + 1j * yy
        return np.tanh(np.abs(z)) * np.exp(1j * np.angle(z))

    jumps = TipTracker(box, n)
    x0 = x[40] + dx / 2  # a plaquette centre
    for t, cx in enumerate((x0, x0 + 7 * dx, x0 + 15 * dx)):
        jumps.update(float(t), tip_at(cx), np.hypot(xx, yy) < 15)
    lengths = sorted(len(tk["t"]) for tk in jumps.trajectories())
    assert lengths == [1, 2]


def test_summary_reports_the_last_snapshot_and_counts_kinks_across_the_wrap():
    """n_tips and front_length are those of the last snapshot: a vortex that vanishes at
    the end leaves n_tips = 0; on a periodic grid (no container) a kink lying on the wrap
    between the last and the first column is counted: four kinks, length 4 box pi / 4."""
    from wetgranular.patterns import PatternAnalyzer, PatternParams

    p = _vortex_params()
    an = PatternAnalyzer(p)
    for t, a in _rotating_vortex(p, lambda t: 0.3 * t, [0.0, 0.5, 1.0]):
        an.update(t, a)
    assert an.summary()["n_tips"] == 1
    an.update(1.5, np.ones((p.grid_size, p.grid_size), dtype=complex))
    assert an.summary()["n_tips"] == 0

    q = PatternParams.default(2, radius="none", box=40.0, grid_size=128, t_end=10.0)
    x = (np.arange(q.grid_size) + 0.5) * q.dx - q.box / 2
    xx, _ = np.meshgrid(x, x)
    an = PatternAnalyzer(q)
    an.update(0.0, np.tanh(3 * np.sin(2 * np.pi * (xx - 1.0) / q.box)) + 0j)  # two kinks
    an.update(1.0, np.tanh(3 * np.sin(4 * np.pi * xx / q.box)) + 0j)  # four, one on the wrap
    assert an.summary()["front_length"] == pytest.approx(4 * q.box * np.pi / 4, rel=1e-12)
