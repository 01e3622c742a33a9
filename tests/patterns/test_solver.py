import functools

import numpy as np
import pytest

from wetgranular.base.errors import InputError
from wetgranular.patterns import PatternParams, Solver, uniform_states
from wetgranular.patterns import _kernels as K
from wetgranular.patterns.solver import nonlinear_numpy


def real_2to1(**kw):
    base = dict(
        k=2,
        mu=1.0,
        nu=0.0,
        alpha=0.0,
        beta=0.0,
        forcing=0.5,
        radius=None,
        box=80.0,
        grid_size=256,
        dt=0.25,
        t_end=50.0,
        noise=0.0,
    )
    base.update(kw)
    return PatternParams(**base)


def ising_pair(x, mu, gamma, x1=-20.0, x2=20.0, width=None):
    """Exact Ising kink at x1 times an antikink at x2 (their overlap is ~exp(-40))."""
    q = np.sqrt((mu + gamma) / 2) if width is None else 1 / width
    return np.sqrt(mu + gamma) * np.tanh((x - x1) * q) * np.tanh((x2 - x) * q)


def zero_crossing(x, u, near):
    i = np.argmin(np.abs(x - near))
    j = i - 5 + np.nonzero(np.diff(np.sign(u[i - 5 : i + 6])))[0][0]
    return x[j] - u[j] * (x[j + 1] - x[j]) / (u[j + 1] - u[j])


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_kernel_matches_numpy_twin(k):
    p = PatternParams.default(k, grid_size=16, box=20.0, radius=6.0, beta=0.7, nu=0.3)
    s = Solver(p)
    rng = np.random.default_rng(1)
    a = rng.standard_normal((16, 16)) + 1j * rng.standard_normal((16, 16))
    out = np.empty(a.size, complex)
    K.nonlinear(a.ravel(), out, s._w, s._cw, p.beta, p.forcing, k)
    np.testing.assert_allclose(
        out.reshape(a.shape), nonlinear_numpy(a, p, s.chi), rtol=1e-12, atol=1e-12
    )


def test_exact_ising_front_of_real_2to1_is_stationary():
    """sqrt(mu+gamma) tanh(x sqrt((mu+gamma)/2)) solves the real 2:1 equation and stays put."""
    p = real_2to1()
    x = (np.arange(p.grid_size) + 0.5) * p.dx - p.box / 2
    a0 = ising_pair(x, p.mu, p.forcing)
    s = Solver(p, a0.astype(complex), dims=1)
    s.run(50.0)
    a = s.field
    assert np.max(np.abs(a - a0)) < 1e-8
    assert np.max(np.abs(a.imag)) < 1e-12
    assert abs(zero_crossing(x, a.real, -20.0) + 20.0) < 1e-8


def test_ising_front_reproduced_from_a_wrong_profile():
    p = real_2to1(t_end=60.0)
    x = (np.arange(p.grid_size) + 0.5) * p.dx - p.box / 2
    s = Solver(p, ising_pair(x, p.mu, p.forcing, width=2.5).astype(complex), dims=1)
    s.run(60.0)
    exact = ising_pair(x, p.mu, p.forcing)
    assert np.max(np.abs(s.field.real - exact)) < 1e-6


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_locked_states_at_phases_2pi_j_over_k(k):
    p = PatternParams.default(k, nu=0.0, beta=0.0, alpha=0.7, forcing=0.5)
    states = uniform_states(p)
    assert len(states) == k
    phases = np.mod(np.angle(states), 2 * np.pi)
    np.testing.assert_allclose(phases, 2 * np.pi * np.arange(k) / k, atol=1e-6)
    # the 2-D solver keeps each locked state, slightly perturbed, at its phase
    q = PatternParams.default(
        k,
        nu=0.0,
        beta=0.0,
        alpha=0.7,
        forcing=0.5,
        grid_size=16,
        box=16.0,
        radius="none",
        t_end=20.0,
    )
    rng = np.random.default_rng(0)
    for st in states:
        s = Solver(q, st * (1 + 0.05 * rng.standard_normal((16, 16))))
        s.run(20.0)
        np.testing.assert_allclose(s.field, st, atol=1e-6)


def smooth_init(n, box, seed=3):
    x = (np.arange(n) + 0.5) * box / n
    xx, yy = np.meshgrid(x, x)
    rng = np.random.default_rng(seed)
    a = np.zeros((n, n), complex)
    for kx in range(3):
        for ky in range(3):
            c = rng.standard_normal() + 1j * rng.standard_normal()
            a += 0.3 * c * np.exp(2j * np.pi * (kx * xx + ky * yy) / box)
    return a


#: The smooth 3:1 problem of the convergence test (all but the scheme and the step).
CONVERGENCE_BASE = dict(
    k=3,
    mu=1.0,
    nu=0.5,
    alpha=0.5,
    beta=-0.3,
    forcing=0.8,
    radius=None,
    box=20.0,
    grid_size=32,
    t_end=4.0,
)


@functools.cache
def _convergence_run(scheme: str, dt: float) -> np.ndarray:
    """The field at t = 4 of CONVERGENCE_BASE with ``scheme`` and step ``dt`` (read only)."""
    s = Solver(PatternParams(**CONVERGENCE_BASE, scheme=scheme, dt=dt), smooth_init(32, 20.0))
    s.run(4.0)
    return s.field


@pytest.mark.parametrize(("scheme", "order"), [("etdrk4", 4), ("etd2", 2)])
def test_time_step_convergence_order(scheme, order):
    # the reference, ETDRK4 at dt = 0.002, is computed once for both schemes
    ref = _convergence_run("etdrk4", 0.002)
    dts = [0.05, 0.025, 0.0125] if scheme == "etdrk4" else [0.04, 0.02, 0.01]
    errs = [np.max(np.abs(_convergence_run(scheme, dt) - ref)) for dt in dts]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    # the observed order approaches the design order as dt -> 0
    assert np.all(np.abs(orders - order) < 0.7), (errs, orders)
    assert abs(orders[-1] - order) < 0.3, (errs, orders)


def test_single_precision_agrees_with_double():
    p = PatternParams.default(3, grid_size=32, box=20.0, radius=6.0, t_end=5.0)
    a = Solver(p)
    a.run(5.0)
    b = Solver(p.replace(precision="single"))
    b.run(5.0)
    assert b.field.dtype == np.complex64
    assert np.max(np.abs(a.field - b.field)) < 1e-4


def test_wall_keeps_the_amplitude_zero_outside():
    p = PatternParams.default(2, grid_size=64, box=40.0, radius=15.0, t_end=30.0)
    s = Solver(p)
    s.run(30.0)
    a = np.abs(s.field)
    x = (np.arange(64) + 0.5) * p.dx - p.box / 2
    r = np.hypot(x[None, :], x[:, None])
    # A decays like exp(-sqrt(c) d) beyond the wall
    assert a[r > p.radius + 6].max() < 3e-3
    assert a[r > p.radius + 2].max() < 0.1
    assert np.median(a[s.chi < 1e-3]) > 0.5


def test_bad_initial_field():
    p = PatternParams.default(2, grid_size=16, box=16.0, radius="none", t_end=1.0)
    with pytest.raises(InputError, match=r"^a0 shape="):
        Solver(p, np.zeros((8, 8)))
    with pytest.raises(InputError, match=r"^a0 "):
        Solver(p, np.full((16, 16), np.nan))


def test_phi_functions_accurate_near_zero_and_far():
    from wetgranular.patterns.solver import phi_functions

    z = np.array([0.0, 1e-8, 0.3j, -0.49, 0.49 + 0.1j, -0.51, 0.6j, -5.0, -300.0 + 40j])
    q, f1, f2, f3 = phi_functions(z, "etdrk4")
    p1, p2 = phi_functions(z, "etd2")
    small = np.abs(z) < 0.5
    zs = z[small]
    # Taylor series: phi_j(z) = sum z^n / (n + j)!
    from math import factorial

    def phi(j, w):
        return sum(w**n / factorial(n + j) for n in range(30))

    np.testing.assert_allclose(p1[small], phi(1, zs), rtol=1e-13)
    np.testing.assert_allclose(p2[small], phi(2, zs), rtol=1e-13)
    np.testing.assert_allclose(q[small], 0.5 * phi(1, zs / 2), rtol=1e-13)
    # f1 = phi1 - 3 phi2 + 4 phi3, f2 = phi2 - 2 phi3, f3 = -phi2 + 4 phi3 (Cox & Matthews)
    np.testing.assert_allclose(f1[small], phi(1, zs) - 3 * phi(2, zs) + 4 * phi(3, zs), rtol=1e-12)
    np.testing.assert_allclose(f2[small], phi(2, zs) - 2 * phi(3, zs), rtol=1e-12)
    np.testing.assert_allclose(f3[small], -phi(2, zs) + 4 * phi(3, zs), rtol=1e-12)
    zb = z[~small]
    np.testing.assert_allclose(p1[~small], (np.exp(zb) - 1) / zb, rtol=1e-13)
    np.testing.assert_allclose(
        f3[~small], (-4 - 3 * zb - zb**2 + np.exp(zb) * (4 - zb)) / zb**3, rtol=1e-12
    )


@pytest.mark.parametrize(
    ("alpha", "beta", "nu"), [(0.9, -0.4, 0.3), (-0.9, -0.4, 0.3), (0.5, 0.7, -0.6)]
)
def test_plane_wave_dispersion_fixes_the_signs_of_alpha_beta_nu(alpha, beta, nu):
    """Unforced CGLE: A = R exp(i(q x - omega t)) with R^2 = mu - q^2 and
    omega = -nu + alpha q^2 + beta R^2 (substitute into the equation); a flipped sign of
    alpha, beta or nu in the solver changes omega."""
    box, n, m = 20.0, 32, 2
    p = PatternParams(
        k=2,
        mu=1.0,
        nu=nu,
        alpha=alpha,
        beta=beta,
        forcing=0.0,
        radius=None,
        box=box,
        grid_size=n,
        t_end=5.0,
        dt=0.05,
    )
    q = 2 * np.pi * m / box
    r2 = p.mu - q**2
    omega = -nu + alpha * q**2 + beta * r2
    x = (np.arange(n) + 0.5) * p.dx - box / 2
    a0 = np.sqrt(r2) * np.exp(1j * q * x)
    s = Solver(p, a0.astype(complex), dims=1)
    s.run(5.0)
    np.testing.assert_allclose(s.field, a0 * np.exp(-1j * omega * 5.0), rtol=0, atol=1e-6)
