"""The coupled-map route (docs/lattice.md, "Coupled-map route").

Zero coupling is the single-particle model per site (oracle: core's event kernel followed
from each site's start, and ``wetgranular.periodicity``); the coupling keeps a uniform
state uniform, commutes with translations (periodic square) and with the mirror symmetries
of the container, conserves the mean impact time and obeys a maximum principle.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.lattice import _cml_kernels as ck
from wetgranular.lattice.analysis import column_periods
from wetgranular.lattice.cml import (
    cml_initial_state,
    cml_records,
    periodic_neighbours,
    run_cml,
)
from wetgranular.lattice.model import Geometry, geometry

TWO_PI = 2.0 * math.pi
P = wg.preset("A")
EV_FLIGHT, EV_IMPACT_BOTTOM, EV_IMPACT_LID = 2, 3, 4
AFTER_IMPACT = 3


def _last_impact_reference(K, w, T, t_end):
    """Last impact at or before t_end from an impact (w, T): core's event list (oracle)."""
    from wetgranular.core.bounce import simulate_events_from
    from wetgranular.core.drive import position, velocity

    z = float(position(T, K)) + (K[2] if w == 1 else 0.0)
    v = float(velocity(T, K))
    kinds, taus, zs, vs = simulate_events_from(
        K, np.int64(AFTER_IMPACT), np.int64(w), T, z, v, (t_end - T) / TWO_PI, 4000
    )
    kinds = np.asarray(kinds)
    hit = np.flatnonzero((kinds == EV_IMPACT_BOTTOM) | (kinds == EV_IMPACT_LID))
    if not hit.size:
        return w, T, kinds, taus, zs, vs
    j = hit[-1]
    return int(kinds[j] - EV_IMPACT_BOTTOM), float(taus[j]), kinds, taus, zs, vs


@pytest.mark.parametrize(("f", "gamma"), [(50.0, 17.3), (70.0, 22.0)])
def test_zero_coupling_is_the_single_particle_map_per_site(f, gamma):
    K = cml_records(P, f, gamma)
    geo = geometry(8, P.container_radius)
    st0 = cml_initial_state(geo, K, init="random", k=3, seed=4)
    cycles = 40
    run = run_cml(P, f, gamma, size=8, coupling=0.0, cycles=cycles, state=st0)
    t_end = st0.t + TWO_PI * cycles
    for i in range(0, geo.n_columns, 5):
        w, T, *_ = _last_impact_reference(K, int(st0.wall[i]), float(st0.impact[i]), t_end)
        assert run.state.wall[i] == w
        assert run.state.impact[i] == pytest.approx(T, abs=1e-9)
    # every site locks to the single particle's period
    period = wg.periodicity(P, f, gamma).attractor_period
    per = column_periods(run.strobe.astype(float), pmax=6, tol=1e-7)
    assert np.all(per == period)


def test_zero_coupling_heights_follow_the_event_list():
    """Strobe heights against a readable evaluation of core's event list."""
    f, gamma = 50.0, 17.3
    K = cml_records(P, f, gamma)
    geo = geometry(6, P.container_radius)
    st0 = cml_initial_state(geo, K, init="random", k=2, seed=2)
    run = run_cml(P, f, gamma, size=6, coupling=0.0, cycles=3, state=st0)
    ell = P.gravity / (TWO_PI * f) ** 2
    from wetgranular.core.drive import position

    for i in range(geo.n_columns):
        t = st0.t + TWO_PI * 3
        w, T, kinds, taus, zs, vs = _last_impact_reference(
            K, int(st0.wall[i]), float(st0.impact[i]), t
        )
        before = np.flatnonzero(taus <= t)
        j = before[-1]
        if kinds[j] == EV_FLIGHT:
            dt = t - taus[j]
            h = zs[j] + vs[j] * dt - 0.5 * dt * dt - float(position(t, K))
        else:
            h = K[2] if kinds[j] in (EV_IMPACT_LID, 1, 6, 8) else 0.0
        assert run.strobe[-1, i] == pytest.approx(h * ell, abs=1e-7)


def test_zero_coupling_impact_phases_are_those_of_point():
    """A uniform uncoupled lattice reproduces the single particle's impact phases."""
    f, gamma = 70.0, 22.0
    run = run_cml(P, f, gamma, size=6, coupling=0.0, cycles=9, init="uniform")
    K = cml_records(P, f, gamma)
    from wetgranular.core.bounce import simulate_events

    kinds, taus, _z, _v = simulate_events(K, 400.0, 40000)
    kinds = np.asarray(kinds)
    imp = np.asarray(taus)[(kinds == EV_IMPACT_BOTTOM) | (kinds == EV_IMPACT_LID)]
    attractor = np.mod(imp[-6:], TWO_PI)
    got = math.fmod(float(run.state.impact[0]), TWO_PI)
    assert np.min(np.abs(attractor - got)) < 1e-9


def test_uniform_state_stays_uniform_with_coupling():
    run = run_cml(P, 50.0, 17.3, size=12, coupling=0.7, cycles=12, init="uniform")
    assert np.ptp(run.strobe, axis=1).max() == 0.0
    assert np.ptp(run.state.impact) == 0.0


def _square(n: int) -> Geometry:
    a = 2 * P.container_radius / n
    c = (np.arange(n) + 0.5) * a - P.container_radius
    return Geometry(n, a, c, c.copy(), np.ones((n, n), bool), np.arange(n * n),
                    periodic_neighbours(n))  # fmt: skip


def test_update_commutes_with_translations():
    n = 10
    geo = _square(n)
    K = cml_records(P, 50.0, 17.3)
    p = np.random.default_rng(3).integers(0, 2, size=(n, n)).astype(float)
    runs = []
    for arr in (p, np.roll(p, (3, -2), axis=(0, 1))):
        s = cml_initial_state(geo, K, init=arr)
        r = run_cml(P, 50.0, 17.3, size=n, coupling=0.3, cycles=15, state=s,
                    neighbours=geo.neighbours)  # fmt: skip
        runs.append(r.state.impact.reshape(n, n))
    assert np.array_equal(np.roll(runs[0], (3, -2), axis=(0, 1)), runs[1])


@pytest.mark.parametrize("op", ["flip_x", "flip_y", "transpose"])
def test_update_commutes_with_the_container_mirrors(op):
    n = 12
    geo = geometry(n, P.container_radius)
    K = cml_records(P, 50.0, 17.3)
    p = np.random.default_rng(5).integers(0, 2, size=(n, n)).astype(float)
    t = {"flip_x": lambda a: a[..., ::-1], "flip_y": lambda a: a[..., ::-1, :],
         "transpose": lambda a: np.swapaxes(a, -1, -2)}[op]  # fmt: skip
    out = []
    for arr in (p, t(p)):
        s = cml_initial_state(geo, K, init=np.ascontiguousarray(arr))
        r = run_cml(P, 50.0, 17.3, size=n, coupling=0.3, cycles=15, state=s)
        out.append(r.strobe_grid(fill=-1.0))
    assert np.array_equal(t(out[0]), out[1])


@settings(max_examples=40, deadline=None)
@given(
    eps=st.floats(0.0, 1.0),
    seed=st.integers(0, 2**31),
)
def test_coupling_conserves_the_mean_and_obeys_a_maximum_principle(eps, seed):
    geo = geometry(10, P.container_radius)
    T = 1000.0 + np.random.default_rng(seed).uniform(-20.0, 0.0, geo.n_columns)
    out = np.empty_like(T)
    ck.couple(T, geo.neighbours, eps, out)
    assert out.sum() == pytest.approx(T.sum(), rel=0, abs=1e-9 * geo.n_columns)
    assert out.max() <= T.max() + 1e-12
    assert out.min() >= T.min() - 1e-12


def test_coupling_is_the_discrete_laplacian():
    """Readable twin: T + eps/4 * sum over existing faces (T_j - T_i)."""
    geo = geometry(8, P.container_radius)
    T = np.random.default_rng(1).uniform(0, 10, geo.n_columns)
    ref = T.copy()
    for i in range(T.size):
        for j in geo.neighbours[i]:
            if j >= 0:
                ref[i] += 0.25 * 0.4 * (T[j] - T[i])
    out = np.empty_like(T)
    ck.couple(T, geo.neighbours, 0.4, out)
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("kw", "name"),
    [({"coupling": -0.1}, "coupling"), ({"coupling": 1.5}, "coupling"),
     ({"size": 2}, "size"), ({"cycles": 0}, "cycles"), ({"init": "swirl"}, "init")],
)  # fmt: skip
def test_bad_input_names_the_parameter(kw, name):
    args = {"size": 6, "cycles": 2, **kw}
    with pytest.raises(InputError, match=name):
        run_cml(P, 50.0, 17.3, **args)


def test_no_detachment_is_refused():
    with pytest.raises(InputError, match="gamma"):
        run_cml(P, 50.0, 3.0, size=6, cycles=2)
