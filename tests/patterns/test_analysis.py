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
    assert fm.any() and not fm[128, 128]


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
    assert traj["charge"] == 1 and len(traj["t"]) == 41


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
