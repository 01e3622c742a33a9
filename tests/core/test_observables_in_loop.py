"""Observables accumulated inside the classifier's event loop (issue 27).

The fast kernels (``core.grid.classify_grid_obs``, ``core.orbits.continuation_sweeps``) are
held against today's implementation kept as the slow reference: ``core.orbits.observables``
re-simulates one period of the attractor from the classifier's end state
(``period_events``, the one window rule) or CHAOS_CYCLES cycles of an orbit without a
period.  The in-loop values are those of the closing period, one period before the
reference's: equal to rounding for a sticking orbit (released at the same window start
every period), to the recurrence tolerance's effect for a periodic orbit still converging
(its last period against the next); an orbit without a period follows the reference's
events with the same operations (equal bits).  The classification is the plain kernel's,
bit for bit.
"""

from __future__ import annotations

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.core import bounce as B
from wetgranular.core.grid import classify_grid, classify_grid_obs
from wetgranular.core.orbits import (
    continuation_lines,
    continuation_sweeps,
    observables_grid,
)
from wetgranular.model.record import kernel_record

CASES = [
    ("A", "willett", None),
    ("A", "instant", None),
    ("B", "willett", None),
    ("A", "willett", "2:0.3:40deg"),
    ("B", "instant", "3:0.2:100deg"),
]


def _params(preset, rupture, drive):
    kw = {"rupture": rupture}
    if drive is not None:
        kw["drive"] = drive
    return wg.preset(preset, **kw)


def _points(n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(20.0, 120.0, n), rng.uniform(0.0, 30.0, n)


def _check(obs, ref, state, end):
    """In-loop against reference observables, with the tolerance each orbit allows.

    An orbit with a period: 2e-5 relative.  The closing period and the reference's next one
    differ by the convergence left at the 1e-7 rad recurrence tolerance (an impact
    recurrence) and by rounding amplified over long periods (the reference follows absolute
    phases, the classifier folded ones; measured <= 7e-6).  A sticking orbit whose reference
    re-simulation never attaches to a wall over its "period" has left the orbit (a long,
    chattering period: the reference is the wrong one there; the in-loop values are over
    the period the classifier closed, which holds the stick); such cells are allowed, at
    most 1 % of the orbits.  No period: the same operations, equal values.
    """
    periodic = (state == B.STICKING) | (state == B.PERIODIC)
    np.testing.assert_array_equal(obs[~periodic], ref[~periodic])
    close = np.isclose(obs, ref, rtol=2e-5, atol=1e-9, equal_nan=True).all(axis=1)
    off = periodic & ~close
    lost = (state == B.STICKING) & (ref[:, 4] + ref[:, 5] == 0.0) & (obs[:, 4] > 0.0)
    np.testing.assert_array_equal(off, off & lost)
    assert off.sum() <= max(1, 0.01 * periodic.sum())


@pytest.mark.parametrize(("preset", "rupture", "drive"), CASES)
def test_classify_grid_obs_equals_plain_and_the_reference(preset, rupture, drive):
    p = _params(preset, rupture, drive)
    f, g = _points(300, 7)
    K, ok = kernel_record(p, f, g)
    plain = classify_grid(K, ok)
    fast = classify_grid_obs(K, ok)
    for a, b in zip(plain, fast[:5]):
        np.testing.assert_array_equal(a, b)  # the classification, bit for bit
    st, _, ap, _, _, end = continuation_lines(K, ok, np.arange(f.size).reshape(-1, 1), f.copy())
    np.testing.assert_array_equal(st, plain[0])
    ref = observables_grid(K, ok, st, ap, end)
    _check(fast[5], ref, st, end)


def test_the_sample_holds_every_kind_of_orbit():
    """The random points above reach lid contact, sticking, periodic, long periods, chaos."""
    p = _params("A", "willett", None)
    f, g = _points(300, 7)
    K, ok = kernel_record(p, f, g)
    st, _, ap, lc, _, obs = classify_grid_obs(K, ok)
    for s in (B.NO_DETACHMENT, B.STICKING, B.PERIODIC, B.UNRESOLVED):
        assert (st == s).any(), s
    lid = lc & ((st == B.STICKING) | (st == B.PERIODIC))
    assert lid.any()
    assert np.isfinite(obs[lid, 1]).all()  # a lid impact in the period: a lid speed
    assert (ap > B.LONG_PERIOD).any() or (st == B.UNRESOLVED).any()


def test_head_only_records_give_the_same_observables():
    p = _params("A", "willett", None)
    f, g = _points(200, 11)
    full = classify_grid_obs(*kernel_record(p, f, g))
    head = classify_grid_obs(*kernel_record(p, f, g, head_only=True))
    for a, b in zip(full, head):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(("preset", "rupture", "drive"), [CASES[0], CASES[3]])
def test_continuation_sweeps_equal_one_line_kernel_per_direction(preset, rupture, drive):
    """Both directions in one loop = one :func:`continuation_lines` call per direction, and
    the observables along the up sweep agree with the reference from its end states."""
    p = _params(preset, rupture, drive)
    f = np.linspace(40.0, 100.0, 5)
    g = np.linspace(5.0, 29.0, 40)
    ff, gg = np.meshgrid(f, g, indexing="ij")
    K, ok = kernel_record(p, ff.ravel(), gg.ravel())
    om = ff.ravel().copy()
    up = np.arange(f.size * g.size).reshape(f.size, g.size)  # Gamma stepped up
    down = np.ascontiguousarray(up[:, ::-1])
    lines = np.ascontiguousarray(np.concatenate([down, up]))
    sweep = np.array([1] * len(down) + [0] * len(up))
    st, sp, ap, lc, ly, end, obs = continuation_sweeps(K, ok, lines, sweep, 2, om, True)
    for o, ln in ((0, up), (1, down)):
        ref = continuation_lines(K, ok, ln, om)
        for a, b in zip(ref, (st[o], sp[o], ap[o], lc[o], ly[o], end[o])):
            np.testing.assert_array_equal(a, b)
    ref_obs = observables_grid(K, ok, st[0], ap[0], end[0])
    _check(obs, ref_obs, st[0], end[0])
    # without observables: the same classification
    st2, *_ = continuation_sweeps(K, ok, lines, sweep, 2, om, False)
    np.testing.assert_array_equal(st2, st)


def test_diagram_observables_main_variables_equal_the_plain_diagram():
    p = wg.preset("A")
    f = np.linspace(30.0, 110.0, 4)
    g = np.linspace(0.0, 30.0, 31)
    plain = wg.diagram(p, f, g, progress=False)
    obs = wg.diagram(p, f, g, progress=False, observables=True)
    for name in ("state", "stick_period", "attractor_period", "lid_contact", "lyapunov"):
        np.testing.assert_array_equal(plain[name].values, obs[name].values)
    tot = obs["flight_fraction"] + obs["stuck_bottom_fraction"] + obs["stuck_lid_fraction"]
    assert np.allclose(tot.values, 1.0)
