"""Moving 3:1 fronts and rotating three-armed spirals, under grid refinement."""

import functools

import numpy as np
import pytest

from wetgranular.patterns import (
    PatternAnalyzer,
    PatternParams,
    Solver,
    label_domains,
    uniform_states,
)
from wetgranular.patterns.analysis import _bilinear


@functools.cache  # the 256-point front serves both tests below (deterministic, no noise)
def front_speed_3to1(n, box=120.0, t=(10.0, 30.0)):
    """Speed of a 1-D front between locked states 0 and 1 of the default 3:1 medium.

    A domain of state 1 in state 0; its width W = int v dx (v = 0 in state 0, 1 in state 1,
    a spectrally accurate measure) grows at twice the front speed.
    """
    p = PatternParams.default(
        3, radius="none", box=box, grid_size=n, t_end=t[1], noise=0.0, dt=0.1
    )
    ea, eb = uniform_states(p)[:2]
    x = (np.arange(n) + 0.5) * p.dx - box / 2
    s = Solver(p, ea + (eb - ea) * 0.5 * (np.tanh(x + 25) - np.tanh(x - 25)), dims=1)
    widths = []
    for tt in t:
        s.run(tt)
        v = np.real((s.field - ea) * np.conj(eb - ea)) / abs(eb - ea) ** 2
        widths.append(np.sum(v) * p.dx)
    lab = label_domains(s.field, 3)
    assert set(np.unique(lab[np.abs(x) < 30])) == {1}  # the front did not split
    return (widths[1] - widths[0]) / (t[1] - t[0]) / 2


def test_3to1_front_moves_with_a_speed_converging_under_refinement():
    ns = [96, 128, 192, 256]
    speeds = np.array([front_speed_3to1(n) for n in ns])
    assert np.all(np.abs(speeds) > 0.3)  # the chiral 3:1 front propagates
    errors = np.abs(speeds[:-1] - speeds[-1])
    assert np.all(np.diff(errors) < 0)  # monotone convergence
    assert errors[-1] < 1e-4 * abs(speeds[-1])


def spiral_run(n):
    p = PatternParams.default(3, radius=16.0, box=40.0, grid_size=n, t_end=120.0)
    s = Solver(p)  # seeded: one phase singularity at the centre (init="vortex") + noise
    an = PatternAnalyzer(p)
    s.run(p.t_end, every=int(round(0.5 / p.dt)), callback=lambda sv: an.update(sv.t, sv.field))
    return p, s.field, an


def arms_around(p, a, x0, y0, r=8.0):
    theta = 2 * np.pi * np.arange(256) / 256
    x = (np.arange(p.grid_size) + 0.5) * p.dx - p.box / 2
    fx = (x0 + r * np.cos(theta) - x[0]) / p.dx
    fy = (y0 + r * np.sin(theta) - x[0]) / p.dx
    lab = label_domains(_bilinear(a, fx, fy), 3)
    return int(np.count_nonzero(lab != np.roll(lab, 1))), set(lab.tolist())


@pytest.mark.slow
def test_three_armed_spiral_forms_and_its_rotation_converges():
    freqs = []
    for n in (48, 64, 96):
        p, a, an = spiral_run(n)
        summary = an.summary()
        assert summary["n_tips"] == 1
        tr = [t for t in an.tracker.trajectories() if t["alive"]][0]
        n_changes, states = arms_around(p, a, tr["x"][-1], tr["y"][-1])
        assert n_changes == 3
        assert states == {0, 1, 2}
        assert abs(summary["mean_front_speed"]) > 0.1
        freqs.append(summary["rotation_frequency"])
    freqs = np.array(freqs)
    assert np.all(np.abs(freqs) > 1e-3)  # it rotates
    assert abs(freqs[1] - freqs[0]) > abs(freqs[2] - freqs[1])
    assert abs(freqs[2] - freqs[1]) < 1e-3 * abs(freqs[2])


def _reference_front_speed_3to1(n=1200, box=120.0, t=(10.0, 30.0)):
    """The same front by a readable method of lines: second-order finite differences on a
    periodic grid, scipy's RK45, no shared code with the spectral solver."""
    from scipy.integrate import solve_ivp

    p = PatternParams.default(3, radius="none", box=box, grid_size=256, noise=0.0)
    ea, eb = uniform_states(p)[:2]
    dx = box / n
    x = (np.arange(n) + 0.5) * dx - box / 2
    a0 = ea + (eb - ea) * 0.5 * (np.tanh(x + 25) - np.tanh(x - 25))
    lin = complex(p.mu, p.nu)
    dif = complex(1.0, p.alpha)
    cub = complex(1.0, p.beta)

    def rhs(_t, y):
        a = y[:n] + 1j * y[n:]
        lap = (np.roll(a, 1) - 2 * a + np.roll(a, -1)) / dx**2
        da = lin * a + dif * lap - cub * np.abs(a) ** 2 * a + p.forcing * np.conj(a) ** 2
        return np.concatenate([da.real, da.imag])

    sol = solve_ivp(
        rhs, (0.0, t[1]), np.concatenate([a0.real, a0.imag]), t_eval=t, rtol=1e-8, atol=1e-10
    )
    widths = []
    for j in range(2):
        a = sol.y[:n, j] + 1j * sol.y[n:, j]
        v = np.real((a - ea) * np.conj(eb - ea)) / abs(eb - ea) ** 2
        widths.append(np.sum(v) * dx)
    return (widths[1] - widths[0]) / (t[1] - t[0]) / 2


@pytest.mark.slow
def test_3to1_front_speed_and_direction_match_a_finite_difference_reference():
    """Direction and value of the front speed, checked against an independent solver.

    The finite-difference speed converges as dx^2; Richardson extrapolation of dx = 0.3 and
    0.15 removes that error (measured: 0.4923 at dx = 0.2, 0.4934 at dx = 0.1, spectral
    0.4937).  Positive: the domain of locked state 1 grows into state 0.
    """
    spectral = front_speed_3to1(256)
    coarse, fine = _reference_front_speed_3to1(400), _reference_front_speed_3to1(800)
    reference = fine + (fine - coarse) / 3
    assert reference > 0.45  # the same state invades, at nearly half a length unit per tau
    assert spectral == pytest.approx(reference, rel=5e-4)
