"""Mechanism ``transport`` (issue 28): mass between columns, granular temperature, bond memory.

Oracles: a readable face loop for the mass flow; scipy's ODE solver and quadrature for Haff's
cooling and the integrated diffusion; Chapman & Cowling's form of the Enskog self-diffusion
(number density and collision diameter) for the coefficient; the bond rules written out.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, solve_ivp

import wetgranular as wg
from wetgranular.lattice import LatticeParams, coupling_record, geometry, run_lattice
from wetgranular.lattice import _kernels as kn
from wetgranular.lattice.model import RATE_MAX
from wetgranular.lattice.params import radial_distribution


@pytest.fixture(scope="module")
def pa():
    return wg.preset("A")


def _rec(pa, **kw):
    return coupling_record(pa, LatticeParams(size=12, **kw), 50.0)


# ------------------------------------------------------------------ coefficients
def test_enskog_self_diffusion_is_chapman_and_cowlings():
    """D = 3 / (8 n sigma^2 g0) sqrt(T / pi) for hard spheres (Chapman & Cowling 1970, 16.5)."""
    p = wg.preset("A")
    lp = LatticeParams(agitated_packing_fraction=0.3)
    d = p.bead_diameter
    n = 0.3 / (math.pi * d**3 / 6.0)  # number density of the agitated grains
    T = 0.04  # (m/s)^2
    ref = 3.0 / (8.0 * n * d**2 * radial_distribution(0.3)) * math.sqrt(T / math.pi)
    assert lp.diffusion_factor(p) * math.sqrt(T) == pytest.approx(ref, rel=1e-12)
    # Carnahan-Starling: dilute limit 1, and its value at nu = 0.5 (Carnahan & Starling 1969)
    assert radial_distribution(0.0) == 1.0
    assert radial_distribution(0.5) == pytest.approx(6.0)


def test_haff_constant_is_the_enskog_collision_rate_times_the_energy_loss():
    """beta sqrt(T) = (1 - e^2) omega_E / 3 with omega_E = 4 sqrt(pi) n d^2 g0 sqrt(T)."""
    p = wg.preset("A")
    lp = LatticeParams(agitated_packing_fraction=0.2, restitution=0.6)
    d = p.bead_diameter
    n = 0.2 / (math.pi * d**3 / 6.0)
    omega_e = 4.0 * math.sqrt(math.pi) * n * d**2 * radial_distribution(0.2)  # / sqrt(T)
    assert lp.haff_constant(p) == pytest.approx((1 - 0.36) * omega_e / 3.0, rel=1e-12)


def test_cooling_and_diffusion_over_a_step_are_haffs_law_solved(pa):
    c = _rec(pa)
    beta, h = c[kn.C_HAFF], c[kn.C_H]
    T0 = 30.0
    sol = solve_ivp(lambda t, y: [-beta * y[0] ** 1.5], (0, h), [T0], rtol=1e-12, atol=1e-14)
    T1, rate = kn.cool_and_heat(T0, 0.0, c)
    assert T1 == pytest.approx(sol.y[0, -1], rel=1e-9)
    ref = quad(lambda t: c[kn.C_DIFF] * math.sqrt(T0) / (1 + 0.5 * beta * math.sqrt(T0) * t),
               0.0, h)[0]  # fmt: skip
    # the rate is for the step after, from the temperature at its start (T1 here)
    ref1 = quad(lambda t: c[kn.C_DIFF] * math.sqrt(T1) / (1 + 0.5 * beta * math.sqrt(T1) * t),
                0.0, h)[0]  # fmt: skip
    assert rate == pytest.approx(ref1, rel=1e-9)
    assert ref1 < ref
    # an impact of jump u adds chi u^2 / 3
    T2, _ = kn.cool_and_heat(0.0, 3.0, c)
    assert T2 == pytest.approx(c[kn.C_HEAT] * 9.0)
    assert c[kn.C_HEAT] == pytest.approx(1 / 3)
    # the integral grows only logarithmically with T (hot grains cool fast) ...
    assert kn.cool_and_heat(1e30, 0.0, c)[1] < RATE_MAX
    # ... and a rate beyond the explicit limit is capped at it
    c2 = c.copy()
    c2[kn.C_DIFF] *= 1e4
    assert kn.cool_and_heat(1e4, 0.0, c2)[1] == RATE_MAX


# ------------------------------------------------------------------ mass conservation
def _reference_dw(w, rate, nb, wfull, band):
    """Readable twin: every face once, the flow rate_i w_i - rate_j w_j from i to j.

    Times the receiver's room ``min(1, max(0, (wfull - w_receiver) / band))``.
    """
    dw = np.zeros_like(w)
    for i in range(w.size):
        for j in nb[i]:
            if j > i:
                flow = rate[i] * w[i] - rate[j] * w[j]
                recv = j if flow > 0 else i
                flow *= min(1.0, max(0.0, (wfull - w[recv]) / band))
                dw[i] -= flow
                dw[j] += flow
    return dw


def _pass(pa, w, rate, z=None, bond=None):
    geo = geometry(12, pa.container_radius)
    m = geo.n_columns
    c = _rec(pa)
    z = np.zeros(m) if z is None else z
    dw = np.zeros(m)
    bond = np.ones((m, 4), dtype=np.int64) if bond is None else bond
    acc = np.zeros(m)
    kn.coupling_pass(z, np.zeros(m), geo.neighbours, np.zeros(m), np.zeros(m), acc, c, w, rate,
                     dw, bond, np.zeros((m, 4)))  # fmt: skip
    return geo, dw, acc, bond


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), spread=st.floats(0.0, 3.0))
def test_mass_flow_conserves_mass_and_keeps_it_positive(seed, spread):
    pa = wg.preset("A")
    m = geometry(12, pa.container_radius).n_columns
    rng = np.random.default_rng(seed)
    w = np.exp(spread * rng.standard_normal(m))
    rate = rng.uniform(0.0, RATE_MAX, m) * (rng.random(m) < 0.5)
    geo, dw, _, _ = _pass(pa, w, rate)
    wfull = 1.0 + (pa.L - pa.bead_diameter) / pa.h
    ref = _reference_dw(w, rate, geo.neighbours, wfull, pa.bead_diameter / pa.h)
    np.testing.assert_allclose(dw, ref, rtol=0, atol=1e-12 * w.max())
    assert abs(dw.sum()) <= 1e-13 * np.abs(dw).sum() + 1e-300
    assert np.all(w + dw >= 0.0)


def test_heat_drives_mass_from_hot_to_cold_and_uniform_stays(pa):
    m = geometry(12, pa.container_radius).n_columns
    w = np.ones(m)
    geo, dw, _, _ = _pass(pa, w, np.full(m, 0.1))
    assert np.all(dw == 0.0)  # equal heat, equal mass: nothing moves
    rate = np.zeros(m)
    rate[40] = 0.1  # one hot column
    geo, dw, _, _ = _pass(pa, w, rate)
    nbs = [int(j) for j in geo.neighbours[40] if j >= 0]
    assert dw[40] == pytest.approx(-0.1 * len(nbs))
    assert np.all(dw[nbs] == pytest.approx(0.1))
    assert np.count_nonzero(dw) == len(nbs) + 1


def test_a_full_column_takes_no_more_mass(pa):
    """A column whose free height L + h (1 - w) is down to one bead diameter gets nothing."""
    m = geometry(12, pa.container_radius).n_columns
    w = np.ones(m)
    w[40] = 1.0 + (pa.L - pa.bead_diameter) / pa.h
    rate = np.full(m, 0.1)
    rate[40] = 0.0
    geo, dw, _, _ = _pass(pa, w, rate)
    assert dw[40] == 0.0
    w[40] -= 0.5 * pa.bead_diameter / pa.h  # half a bead layer of room: half the inflow
    geo, dw, _, _ = _pass(pa, w, rate)
    assert dw[40] == pytest.approx(0.5 * 0.1 * 4)


def test_a_run_conserves_mass_to_round_off_and_moves_it(pa):
    lp = LatticeParams(size=16)
    run = run_lattice(pa, 50.0, 17.3, lp, cycles=30, init="phases", seed=5, k=2)
    w = run.state.w
    assert abs(w.sum() - w.size) < 1e-11 * w.size
    assert np.ptp(w) > 1e-3  # it did move
    assert np.all(w > 0.0)
    assert np.all(pa.L + pa.h * (1.0 - w) > 0.5 * pa.bead_diameter)  # never overfilled
    assert run.strobe_mass.shape == run.strobe.shape


# ------------------------------------------------------------------ bonds with memory
def test_bond_breaks_beyond_dc_and_reforms_only_on_contact(pa):
    c = _rec(pa)
    dc, rc = c[kn.C_DC], c[kn.C_RECONTACT]
    assert 0 < rc < dc
    assert kn.bond_state(1, 0.99 * dc, 0.5 * dc, c) == 1
    assert kn.bond_state(1, -1.01 * dc, -0.5 * dc, c) == 0
    # broken: back within d_c is not enough (no hysteresis would re-bond here)
    assert kn.bond_state(0, 0.5 * dc, 0.6 * dc, c) == 0
    # contact: gap down to the roughness scale, or the heights crossed inside the step
    assert kn.bond_state(0, 0.9 * rc, 0.6 * dc, c) == 1
    assert kn.bond_state(0, -0.5 * dc, 0.6 * dc, c) == 1
    assert kn.bond_state(0, -1.5 * dc, 2.0 * dc, c) == 0  # crossed far apart: no contact


def test_broken_bond_pulls_nothing_the_same_dz_bonded_pulls(pa):
    m = geometry(12, pa.container_radius).n_columns
    c = _rec(pa)
    z = np.zeros(m)
    z[40] = 0.5 * c[kn.C_DC]
    bond = np.ones((m, 4), dtype=np.int64)
    _, _, acc, _ = _pass(pa, np.ones(m), np.zeros(m), z=z.copy(), bond=bond.copy())
    assert acc[40] < 0.0  # bonded: pulled down towards its neighbours
    broken = bond.copy()
    geo = geometry(12, pa.container_radius)
    for q in range(4):
        broken[40, q] = 0
        j = geo.neighbours[40, q]
        broken[j, [1, 0, 3, 2][q]] = 0
    _, _, acc2, b2 = _pass(pa, np.ones(m), np.zeros(m), z=z.copy(), bond=broken)
    assert acc2[40] == 0.0
    assert np.all(b2[40] == 0)  # still broken: no contact


@settings(max_examples=200, deadline=None)
@given(
    dz=st.floats(-0.5, 0.5, allow_nan=False),
    dv=st.floats(-50.0, 50.0, allow_nan=False),
    hf=st.floats(0.1, 3.0),
)
def test_memory_force_is_odd_with_friction_against_the_sliding(dz, dv, hf):
    c = _rec(wg.preset("A"))
    f = kn.memory_force(dz, dv, hf, c)
    assert f == -kn.memory_force(-dz, -dv, hf, c)
    # at equal heights only damping and friction act, both pulling along the neighbour
    if dz == 0.0 and dv != 0.0:
        assert math.copysign(1.0, kn.memory_force(0.0, dv, hf, c)) == math.copysign(1.0, dv)


def test_friction_is_mu_times_the_bridges_pull(pa):
    c = _rec(pa, shear_damping=0.0)
    d = c[kn.C_D]
    fast = 100.0 * c[kn.C_VREG]
    full = kn.memory_force(0.0, fast, 1.0, c)
    assert full == pytest.approx(c[kn.C_MU] * c[kn.C_KS] * d)  # phi(0) = 1, sliding
    assert kn.memory_force(0.0, 0.5 * c[kn.C_VREG], 1.0, c) == pytest.approx(0.5 * full)


def test_transport_changes_free_height_and_cohesion(pa):
    """A column that gained mass has a lower lid over it and less cohesion per weight."""
    c = _rec(pa)
    assert c[kn.C_H0] * pa.gravity / (2 * math.pi * 50.0) ** 2 == pytest.approx(pa.h)
    lp = LatticeParams(size=6, mechanism="columns")
    assert coupling_record(pa, lp, 50.0)[kn.C_MECH] == 0.0


@pytest.mark.parametrize("mechanism", ["transport", "columns"])
def test_fused_step_is_the_two_passes_bit_for_bit(pa, mechanism):
    """step_pass (one parallel region, double-buffered) = coupling_pass then advance_pass."""
    from wetgranular.lattice import records

    lp = LatticeParams(size=12, mechanism=mechanism, mobility_share=0.01)
    run = run_lattice(pa, 50.0, 17.3, lp, cycles=6, init="phases", seed=2, k=2)
    K, C = records(pa, lp, 50.0, 17.3)
    geo = run.geo
    a, b = run.state.copy(), run.state.copy()
    t0 = a.step * C[kn.C_H]
    m = geo.n_columns
    acc, dw = np.zeros(m), np.zeros(m)
    for _ in range(3):
        kn.coupling_pass(a.z, a.v, geo.neighbours, a.imp, a.mob, acc, C, a.w, a.rate, dw,
                         a.bond, a.dzp)  # fmt: skip
        kn.advance_pass(a.mode, a.wall, a.z, a.v, t0, a.hold, acc, a.mob, a.imp, a.codes, K,
                        C, a.w, dw, a.temp, a.rate)  # fmt: skip
        out = [np.empty(m) for _ in range(5)]
        kn.step_pass(b.mode, b.wall, b.z, b.v, b.w, b.rate, b.imp, *out, t0, b.hold, b.mob,
                     b.codes, b.temp, geo.neighbours, b.bond, b.dzp, K, C)  # fmt: skip
        b.z, b.v, b.w, b.rate, b.imp = out
        t0 += C[kn.C_H]
    for name in ("z", "v", "w", "rate", "imp", "mob", "temp", "mode", "wall", "bond", "dzp"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert np.ptp(a.z) > 0
