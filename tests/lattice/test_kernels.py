"""Lattice kernels: zero-coupling limit, coupling forces, symmetry, uniform state, convergence."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wetgranular as wg
from wetgranular.lattice import LatticeParams, coupling_record, geometry, run_lattice
from wetgranular.lattice import _kernels as kn
from wetgranular.lattice.analysis import column_periods

ZERO = dict(shear_stiffness=0.0, shear_damping=0.0, mobility_share=0.0)
#: zero coupling of each mechanism: no bond force, no mobility, no mass transport
ZEROS = {
    "columns": dict(ZERO, mechanism="columns"),
    "transport": dict(ZERO, mechanism="transport", diffusion_scale=0.0),
}


@pytest.fixture(scope="module")
def pa():
    return wg.preset("A")


# ------------------------------------------------------------------ zero-coupling limit
@pytest.mark.parametrize("mech", list(ZEROS))
@pytest.mark.parametrize(("f", "gamma"), [(50.0, 17.3), (70.0, 22.0), (60.0, 20.0)])
def test_zero_coupling_every_column_has_the_point_periodicity(pa, f, gamma, mech):
    """From random phases, every uncoupled column locks to periodicity()'s period.

    Each column starts on the bottom (as periodicity() does) and is held there for a random
    whole number of cycles, so the columns run the same orbit at different phases.
    """
    ref = wg.periodicity(pa, f, gamma)
    assert ref.state == "sticking"
    run = run_lattice(
        pa, f, gamma, LatticeParams(size=8, **ZEROS[mech]), cycles=40, init="random", seed=4
    )
    per = column_periods(run.strobe, tol=1e-7)
    assert per.size == run.geo.n_columns > 40
    assert np.all(per == ref.attractor_period)
    # random starts give different phases of the same orbit
    assert len(np.unique(np.round(run.strobe[-1], 6))) > 1


@pytest.mark.parametrize("mech", list(ZEROS))
@pytest.mark.parametrize(("f", "gamma"), [(50.0, 17.3), (70.0, 22.0), (50.0, 14.0)])
def test_zero_coupling_column_follows_the_event_driven_model(pa, f, gamma, mech):
    """Stroboscopic heights of one column agree with wetgranular.trajectory to 5e-8 m.

    The only approximation is the RK4 rupture on h/4 sub-steps (measured 2e-8 m at 60
    steps per cycle, 5e-9 m at 120).
    """
    lp = LatticeParams(size=4, **ZEROS[mech])
    run = run_lattice(pa, f, gamma, lp, cycles=12, init="uniform")
    tr = wg.trajectory(pa, f, gamma, cycles=12, samples_per_cycle=60)
    ref = (tr.z - tr.bottom)[::60][:12]
    assert np.max(np.abs(run.strobe[:, 0] - ref)) < 5e-8


@pytest.mark.parametrize("mech", list(ZEROS))
def test_instant_rupture_zero_coupling(pa, mech):
    p = wg.preset("A", rupture="instant")
    ref = wg.periodicity(p, 60.0, 10.0)
    lp = LatticeParams(size=6, **ZEROS[mech])
    run = run_lattice(p, 60.0, 10.0, lp, cycles=30, init="phases", k=3)
    assert np.all(column_periods(run.strobe, tol=1e-7) == ref.attractor_period)


# ------------------------------------------------------------------ coupling forces
def _record(pa, f=50.0, size=16, mechanism="columns"):
    return coupling_record(pa, LatticeParams(size=size, mechanism=mechanism), f)


@settings(max_examples=200, deadline=None)
@given(
    dz=st.floats(-20.0, 20.0, allow_nan=False),
    dv=st.floats(-50.0, 50.0, allow_nan=False),
)
def test_bond_force_is_odd(dz, dv):
    K = _record(wg.preset("A"))
    assert kn.shear_force(dz, dv, K) == -kn.shear_force(-dz, -dv, K)


def test_bond_force_vanishes_beyond_the_rupture_distance(pa):
    K = _record(pa)
    dc = K[kn.C_DC]
    assert kn.shear_force(dc * 1.0001, 3.0, K) == 0.0
    assert kn.shear_force(-dc * 1.0001, -3.0, K) == 0.0
    assert kn.shear_force(0.5 * dc, 0.0, K) > 0.0
    # small differences: linear with the derived stiffness
    eps = 1e-6 * dc
    assert kn.shear_force(eps, 0.0, K) / eps == pytest.approx(K[kn.C_KS], rel=1e-6)


def _reference_accelerations(z, v, nb, K):
    """Readable twin of coupling_pass: loop over faces, add equal and opposite forces."""
    acc = np.zeros_like(z)
    d = K[kn.C_D]
    for i in range(z.size):
        for j in nb[i]:
            if j < 0 or j < i:
                continue
            dz = z[j] - z[i]
            dv = v[j] - v[i]
            if abs(dz) >= K[kn.C_DC]:
                continue
            r = math.hypot(d, dz)
            S = K[kn.C_KAPPA_S] * (r - d)
            phi = 1.0 / (1.0 + 2.1 * S + 10.0 * S * S)
            fij = K[kn.C_KS] * d * phi * dz / r + K[kn.C_ZETA] * dv
            acc[i] += fij
            acc[j] -= fij
    return acc


def _transport(m, w=None, rate=None, bond=None):
    """The transport arguments of coupling_pass: w, rate, dw, bond, dzp."""
    return (
        np.ones(m) if w is None else w,
        np.zeros(m) if rate is None else rate,
        np.zeros(m),
        np.ones((m, 4), dtype=np.int64) if bond is None else bond,
        np.zeros((m, 4)),
    )


def test_coupling_pass_matches_reference_and_conserves_momentum(pa):
    geo = geometry(16, pa.container_radius)
    K = _record(pa)
    rng = np.random.default_rng(0)
    m = geo.n_columns
    z = rng.normal(0, 0.4 * K[kn.C_DC], m)
    v = rng.normal(0, 1.0, m)
    acc = np.zeros(m)
    mob = np.zeros(m)
    kn.coupling_pass(z, v, geo.neighbours, np.zeros(m), mob, acc, K, *_transport(m))
    ref = _reference_accelerations(z, v, geo.neighbours, K)
    np.testing.assert_allclose(acc, ref, rtol=1e-12, atol=1e-12)
    # pairwise equal and opposite: the total force of the columns on each other is zero
    assert abs(acc.sum()) < 1e-11 * np.abs(acc).sum()
    assert np.abs(acc).sum() > 0


def test_mobility_only_from_relative_impacts(pa):
    geo = geometry(8, pa.container_radius)
    K = coupling_record(pa, LatticeParams(size=8, mobility_share=0.05, mechanism="columns"), 50.0)
    m = geo.n_columns
    mob = np.zeros(m)
    acc = np.zeros(m)
    z = np.zeros(m)
    # every column lands with the same jump: no extra mobility (the layer moves as one)
    kn.coupling_pass(z, z, geo.neighbours, np.full(m, 5.0), mob, acc, K, *_transport(m))
    assert np.all(mob == 0.0)
    # one column lands: it and its neighbours gain, nobody else
    imp = np.zeros(m)
    imp[10] = 5.0
    kn.coupling_pass(z, z, geo.neighbours, imp, mob, acc, K, *_transport(m))
    gained = set(np.flatnonzero(mob > 0))
    nbs = {int(j) for j in geo.neighbours[10] if j >= 0}
    assert gained == nbs | {10}
    assert np.all(mob <= K[kn.C_MOB_MAX])


# ------------------------------------------------------------------ uniform and symmetry
@pytest.mark.parametrize("mech", ["columns", "transport"])
def test_uniform_start_stays_uniform(pa, mech):
    lp = LatticeParams(size=16, mechanism=mech)
    run = run_lattice(pa, 50.0, 17.3, lp, cycles=20, init="uniform")
    spread = np.ptp(run.strobe, axis=1)
    assert np.all(spread == 0.0)
    assert np.all(run.state.w == 1.0)
    assert np.ptp(run.strobe[:, 0]) > 1e-3  # it does bounce


@pytest.mark.parametrize("mech", ["columns", "transport"])
@pytest.mark.parametrize("op", ["rot90", "mirror", "transpose"])
def test_rotated_or_mirrored_start_gives_rotated_result(pa, op, mech):
    size = 12
    rng = np.random.default_rng(3)
    hold = rng.integers(0, 2, (size, size)).astype(float)
    tf = {
        "rot90": np.rot90,
        "mirror": lambda a: a[..., ::-1],
        "transpose": lambda a: np.swapaxes(a, -1, -2),
    }[op]
    lp = LatticeParams(size=size, mechanism=mech)
    a = run_lattice(pa, 50.0, 17.3, lp, cycles=8, init=hold)
    b = run_lattice(pa, 50.0, 17.3, lp, cycles=8, init=np.ascontiguousarray(tf(hold)))
    ga = a.strobe_grid(0.0)
    gb = b.strobe_grid(0.0)
    out = np.stack([tf(x) for x in ga])
    np.testing.assert_array_equal(out, gb)
    assert np.ptp(ga[-1][np.isfinite(a.strobe_grid()[-1])]) > 0
    wa, wb = a.geo.to_grid(a.state.w, 0.0), b.geo.to_grid(b.state.w, 0.0)
    np.testing.assert_array_equal(tf(wa), wb)
    if mech == "transport":  # the mass did move, symmetrically
        assert np.ptp(a.state.w) > 1e-6


def test_first_order_convergence_in_the_step(pa):
    """Two coupled columns: the coupled motion converges as the macro step shrinks."""
    hold = np.zeros((4, 4))
    hold[:, 2:] = 0.075  # a small phase offset: bonded neighbours at slightly different phases
    res = {}
    for M in (40, 80, 160, 320):
        run = run_lattice(
            pa, 50.0, 17.3, LatticeParams(size=4, steps_per_cycle=M), cycles=2, init=hold
        )
        res[M] = run.strobe[-1].astype(float)
    e1 = np.max(np.abs(res[40] - res[320]))
    e2 = np.max(np.abs(res[80] - res[320]))
    e3 = np.max(np.abs(res[160] - res[320]))
    assert e3 < e2 < e1
    assert e3 < 2e-5  # m
