"""The contracts of core/bounce.py's classification, each checked where it can fail.

* the code tables (event, state and reason codes) agree with their name tables, and the
  kernel's ``EV_X_BOTTOM + wall`` arithmetic holds;
* the returns: ``reason`` is nonzero exactly for unresolved points, a period is -1 when the
  state has none (never 0), the Lyapunov exponent is NaN unless periodic or chaotic;
* ``_minimal_period`` on hand-built impact rings with a known answer (exact, decaying to
  zero, decaying to a nonzero limit, too short a history, different walls);
* ``impact_map``'s status: 1 when a stick or a failed rupture lies between two impacts;
* the cycles counted for a flight that never lands (MAX_FLIGHT);
* Fourier drives through the record-taking entry points (``classify``,
  ``simulate_events``), where sticking orbits release from several windows per period,
  against the readable reference.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.core import bounce as B
from wetgranular.core import record as R
from wetgranular.model.record import fourier_record, kernel_record, sine_record
from wetgranular.model.reference import reference_events, reference_periodicity

TWO_PI = 2.0 * math.pi


def test_code_tables_match_their_names():
    for name in B.EVENT_NAMES:
        assert B.EVENT_NAMES[getattr(B, "EV_" + name.upper())] == name
    assert B.STATE_CODES == ("no_detachment", "sticking", "periodic", "chaotic", "unresolved")
    for code, name in enumerate(B.STATE_CODES):
        const = {"no_detachment": "NO_DETACHMENT"}.get(name, name.upper())
        assert getattr(B, const) == code
    assert B.REASON_NAMES[B.REASON_NONE] == ""
    assert B.REASON_NAMES[B.REASON_RUPTURE] == "rupture_undecided"
    assert B.REASON_NAMES[B.REASON_FLIGHT] == "flight_too_long"
    assert B.REASON_NAMES[B.REASON_NO_LYAPUNOV] == "cap_without_lyapunov"
    assert B.REASON_NAMES[B.REASON_SLOW] == "slow_convergence"
    assert B.REASON_NAMES[B.REASON_TOLERANCE] == "tolerance_dependent"
    # the event loop writes EV_X_BOTTOM + wall for the wall's event
    for kind in ("RUPTURE", "IMPACT", "STICK", "FAIL"):
        assert getattr(B, f"EV_{kind}_LID") == getattr(B, f"EV_{kind}_BOTTOM") + 1


def _random_points(n=120, seed=31):
    rng = np.random.default_rng(seed)
    pts = []
    for i in range(n):
        kw = {}
        if i % 3 == 2:  # a third dry: bouncing, periodic and chaotic orbits
            kw = {"surface_tension": "0 N/m", "rupture": "instant"}
        p = wg.preset(
            "A",
            **{"rupture": str(rng.choice(["willett", "instant"])), **kw},
            container_height=str(rng.choice(["10.6 mm", "1 m"])),
        )
        # the dry ball's period doublings and chaos lie between Gamma = 3.3 and 3.9
        lo, hi = (3.3, 3.9) if kw else (1.0, 35.0)
        pts.append((p, float(rng.uniform(20.0, 140.0)), float(rng.uniform(lo, hi))))
    return pts


def test_return_values_keep_their_contract_on_random_points():
    seen = set()
    # chaos proper (a positive Lyapunov exponent) is rare in this model: one known point of
    # the dry ball and one of set A beside the random ones
    known = [(wg.preset("A", **DRY), 60.0, 7.44), (wg.preset("A"), 53.0, 20.8)]
    for p, f, g in _random_points() + known:
        K, ok = kernel_record(p, f, g)
        s, sp, ap, lid, ly, cyc, why = B.classify(K[0])
        seen.add(s)
        assert (why != B.REASON_NONE) == (s == B.UNRESOLVED), (f, g, s, why)
        # "-1 if none, never 0" (classify's docstring): exactly -1, the diagrams' missing value
        assert sp == -1 if s != B.STICKING else sp >= 1, (f, g, s, sp)
        assert ap == -1 if s not in (B.STICKING, B.PERIODIC) else ap >= 1, (f, g, s, ap)
        if s == B.STICKING:
            assert sp == ap
        if s in (B.NO_DETACHMENT, B.STICKING) or (s == B.UNRESOLVED and why != B.REASON_SLOW):
            assert math.isnan(ly)
        if s == B.UNRESOLVED and why == B.REASON_SLOW:
            assert ly <= 0.0  # a contracting orbit not closed within the cap
        if s == B.CHAOTIC:
            assert ly > 0.0
        if s == B.NO_DETACHMENT:
            assert not lid
        assert cyc >= 0.0
    assert {B.NO_DETACHMENT, B.STICKING, B.PERIODIC, B.CHAOTIC, B.UNRESOLVED} <= seen


def test_sticking_cycles_count_from_the_first_release_to_the_closing_one():
    """Period-1 sticking just above detachment: released once per cycle at the window start;
    the orbit closes at the second release, one cycle after the first."""
    k = sine_record(1.05)
    s, sp, ap, lid, ly, cyc, why = B.classify(k)
    assert (s, sp, ap, bool(lid), why) == (B.STICKING, 1, 1, False, 0)
    assert cyc == pytest.approx(1.0, abs=1e-12)
    assert math.isnan(ly)


def test_a_flight_that_never_lands_is_unresolved_after_max_flight():
    """Gamma = 300 without a lid: the flight from rest lasts about 2 Gamma = 600 rad, longer
    than MAX_FLIGHT = 400 rad; the point is unresolved (flight_too_long) after 400 rad of
    flight, which is MAX_FLIGHT / 2 pi cycles after the release."""
    s, sp, ap, lid, ly, cyc, why = B.classify(sine_record(300.0))
    assert (s, sp, ap, why) == (B.UNRESOLVED, -1, -1, B.REASON_FLIGHT)
    assert B.REASON_NAMES[why] == "flight_too_long"
    assert cyc == pytest.approx(B.MAX_FLIGHT / TWO_PI, rel=1e-12)
    assert math.isnan(ly)
    assert not lid


# --- _minimal_period on hand-built rings ----------------------------------------------------

P = TWO_PI
TOL = 1e-7


def _ring(phases, walls=None):
    """Ring buffers of ``phases`` (oldest first), as classify_from_c fills them."""
    rw = np.full(B.RING, -7, dtype=np.int64)  # entries not written stay implausible
    rph = np.full(B.RING, 1e3)
    walls = [0] * len(phases) if walls is None else walls
    for i, (w, x) in enumerate(zip(walls, phases, strict=True)):
        rw[i % B.RING] = w
        rph[i % B.RING] = x % P
    return rw, rph, len(phases)


def _alternating(n, x0=1.0, amp=0.05, r=-0.7, offset=0.0):
    """x_i = x0 + (-1)^i offset + amp r^i: a period-1 orbit (offset 0) approached from
    alternating sides (r < 0), or a period-2 orbit (offset > 0) with a decaying transient."""
    return [x0 + ((-1) ** i) * offset + amp * r**i for i in range(n)]


def test_minimal_period_exact_divisor():
    rw, rph, c = _ring([0.5, 2.0] * 30)  # period 2 exactly; asked with p = 4
    assert B._minimal_period(rw, rph, c, 4, TOL, P) == 2
    rw, rph, c = _ring([0.5] * 40)
    assert B._minimal_period(rw, rph, c, 2, TOL, P) == 1


def test_minimal_period_geometric_decay_to_zero_is_the_divisor():
    """The dry ball's case: period 2 recurs at the tolerance first while the lag-1
    differences still decay geometrically; the orbit is period 1."""
    rw, rph, c = _ring(_alternating(60, r=-0.7))
    assert B._minimal_period(rw, rph, c, 2, TOL, P) == 1


def test_minimal_period_decay_to_a_nonzero_limit_is_not_the_divisor():
    """A true period-2 orbit (lag-1 differences tend to 0.02) approached by a decaying
    transient: the lag-1 differences shrink, but to 0.02, not to zero."""
    phases = _alternating(60, amp=0.05, r=0.8, offset=0.01)
    rw, rph, c = _ring(phases)
    e = [abs(phases[i] - phases[i - 1]) for i in range(len(phases) - 6, len(phases))]
    assert 0.019 < min(e)
    assert max(e) < 0.021 + 0.05 * 0.8**50
    assert B._minimal_period(rw, rph, c, 2, TOL, P) == 2
    # the same at a smaller scale, where 1 % of the last block value is tiny
    phases = _alternating(60, amp=5e-5, r=0.8, offset=1e-5)
    rw, rph, c = _ring(phases)
    assert B._minimal_period(rw, rph, c, 2, TOL, P) == 2


def test_minimal_period_needs_three_blocks_of_history():
    """A divisor is not counted with fewer than 3 p + d + 1 impacts recorded, even if the
    impacts seen agree with it exactly: the entries beyond them are not the orbit's."""
    p, d = 2, 1
    for count in range(p + d + 1, 3 * p + d + 1):
        rw, rph, c = _ring([0.5] * count)
        assert B._minimal_period(rw, rph, c, p, TOL, P) == p, count
    rw, rph, c = _ring([0.5] * (3 * p + d + 1))
    assert B._minimal_period(rw, rph, c, p, TOL, P) == d


def test_minimal_period_goes_on_to_the_next_divisor_after_a_non_geometric_one():
    """p = 4: the lag-1 differences shrink 0.65, 0.60, 0.50 (decelerating, not geometric:
    no Aitken limit), so 1 is not a period; 2 still is (exact over the last block)."""
    n = 24
    x = [1.0 if i % 2 == 0 else 1.5 for i in range(n)]
    for i in range(n):
        back = n - 1 - i
        if i % 2 and 6 <= back < 10:
            x[i] += 0.10
        elif i % 2 and back >= 10:
            x[i] += 0.15
    blocks = [
        max(abs(x[n - 1 - b] - x[n - 2 - b]) for b in range(j * 4, j * 4 + 4)) for j in range(3)
    ]
    e2, e1, e0 = blocks
    assert e0 > e1 > e2
    assert e2 - 2 * e1 + e0 <= 0.0  # the case the Aitken test cannot take
    rw, rph, c = _ring(x)
    assert B._minimal_period(rw, rph, c, 4, TOL, P) == 2


def test_circular_distance_wraps_round_the_period():
    assert B._circ(0.01, P - 0.01, P) == pytest.approx(0.02, rel=1e-12)
    assert B._circ(P - 0.01, 0.01, P) == pytest.approx(0.02, rel=1e-12)
    assert B._circ(1.0, 3.0, P) == 2.0
    assert B._circ(0.5, 0.5 + P / 2, P) == pytest.approx(P / 2, rel=1e-15)
    # an orbit whose impacts straddle the phase origin recurs across it
    rw, rph, c = _ring([P - 2e-8, 3e-8] * 20)
    assert B._minimal_period(rw, rph, c, 2, TOL, P) == 1


def test_minimal_period_divisor_on_another_wall_is_not_a_period():
    """Same phases, alternating walls: lag 1 compares a bottom with a lid impact."""
    rw, rph, c = _ring([0.5] * 40, walls=[0, 1] * 20)
    assert B._minimal_period(rw, rph, c, 2, TOL, P) == 2


# --- impact_map ---------------------------------------------------------------------------


def _impact_pairs(k, cycles=20.0):
    """(wall, phase, status, next wall, next phase) from the event list: status 1 when a
    stick or failed rupture lies between two impacts."""
    kinds, taus, _, _ = B.simulate_events(k, cycles, 100000)
    out = []
    last = None
    between = 0
    for e, t in zip(kinds, taus, strict=True):
        if e in (B.EV_IMPACT_BOTTOM, B.EV_IMPACT_LID):
            w = e - B.EV_IMPACT_BOTTOM
            if last is not None:
                out.append((last[0], last[1], between, w, t))
            last, between = (w, t), 0
        elif e >= B.EV_STICK_BOTTOM and e != B.EV_UNRESOLVED:
            between = 1
    return out


DRY = {"surface_tension": "0 N/m", "rupture": "instant", "container_height": "1 m"}


@pytest.mark.parametrize(
    ("kw", "f", "g", "status"),
    [
        ({}, 60.0, 8.0, 1),  # sticking: every impact is followed by a stick
        (DRY, 60.0, 3.7, 0),  # the dry ball bouncing: never a stick
        ({}, 60.0, 10.0, None),  # both kinds
        ({}, 40.0, 20.0, None),  # with the lid
    ],
)
def test_impact_map_is_the_next_impact_of_the_event_list(kw, f, g, status):
    K, ok = kernel_record(wg.preset("A", **kw), f, g)
    pairs = _impact_pairs(K[0])
    assert len(pairs) >= 4
    if status is not None:
        assert {s for _, _, s, _, _ in pairs} == {status}
    for w, t, s, w2, t2 in pairs:
        got = B.impact_map(w, t % TWO_PI, K[0])
        assert got[0] == s
        assert got[1] == w2
        assert got[2] == pytest.approx(t2 - (t - t % TWO_PI), abs=1e-9)


def test_stick_between_impacts_makes_the_map_locally_constant():
    """Released at a window start whatever the landing phase: derivative 0, log -inf."""
    K, ok = kernel_record(wg.preset("A"), 60.0, 8.0)
    w, t, s, _, _ = _impact_pairs(K[0])[2]
    assert s == 1
    assert B._log_derivative(w, t % TWO_PI, B.head(K[0]), None) == -math.inf


# --- Fourier drives through the record-taking entry points -----------------------------------

#: sticking orbits of a biharmonic drive whose first release is a transient: the later ones
#: come from another of the drive's two bottom windows (found by scanning the event lists)
FOURIER_STICKING = [
    ("2:0.5:1.5", 30.0, 12.0),
    ("2:0.5:1.5", 30.0, 16.0),
    ("2:0.5:1.5", 35.0, 11.0),
    ("2:0.5:1.5", 30.0, 17.0),
]


@pytest.mark.parametrize(("drive", "f", "g"), FOURIER_STICKING)
def test_fourier_sticking_with_several_release_windows_is_the_reference(drive, f, g):
    p = wg.preset("A", drive=drive)
    K, ok = kernel_record(p, f, g)
    k = K[0]
    assert ok[0]
    assert k[R.K_NWIN_B] >= 2
    kinds, taus, _, _ = B.simulate_events(k, 12.0, 100000)
    rel = [t % k[R.K_PERIOD] for e, t in zip(kinds, taus, strict=True) if e == 0]
    assert all(abs(x - rel[0]) > 1e-6 for x in rel[1:])  # the first release never recurs
    s, sp, ap, lid, ly, cyc, why = B.classify(k)
    ref = reference_periodicity(p, f, g)
    assert B.STATE_CODES[s] == ref["state"] == "sticking"
    assert (sp, ap, bool(lid)) == (
        ref["stick_period"],
        ref["attractor_period"],
        ref["lid_contact"],
    )


@pytest.mark.parametrize(("drive", "f", "g"), FOURIER_STICKING[:2])
def test_fourier_event_list_is_the_reference(drive, f, g):
    p = wg.preset("A", drive=drive)
    K, ok = kernel_record(p, f, g)
    kinds, taus, _, _ = B.simulate_events(K[0], 6.0, 100000)
    ref = [e for e in reference_events(p, f, g, 6.0) if e[1] <= 6.0 * TWO_PI]
    ref = [
        e
        for i, e in enumerate(ref)
        if not (i and ref[i - 1][0].startswith("fail_") and e[0].startswith("stick_"))
    ]
    n = min(len(kinds), len(ref)) - 1
    assert n >= 6
    assert [B.EVENT_NAMES[e] for e in kinds[:n]] == [e[0] for e in ref[:n]]
    np.testing.assert_allclose(taus[:n], [e[1] for e in ref[:n]], rtol=0, atol=1e-6)


# --- chaotic and capped points against the reference ----------------------------------------

CAPPED = [
    # (keywords, f, Gamma, state, lid contact): chaos touching the lid within a cap of 3
    # cycles, chaos far from the lid at the default cap, the dry ball's chaos, and caps that
    # end on orbits with sticks (no finite Lyapunov estimate) with and without the lid
    ({"cycle_cap": 3}, 40.0, 13.5, "chaotic", True),
    ({**DRY}, 60.0, 7.44, "chaotic", False),
    # capped orbits that still contract (Lyapunov exponent < 0): slow convergence, not chaos
    # (issue 23; both were reported chaotic before)
    ({}, 90.0, 20.5, "unresolved", False),
    ({**DRY}, 60.0, 3.72, "unresolved", False),
    ({"cycle_cap": 3}, 45.0, 14.0, "unresolved", True),
    ({"cycle_cap": 3}, 50.0, 14.0, "unresolved", False),
]


@pytest.mark.parametrize(("kw", "f", "g", "state", "lid"), CAPPED)
def test_chaotic_and_capped_points_are_the_reference(kw, f, g, state, lid):
    p = wg.preset("A", **kw)
    K, ok = kernel_record(p, f, g)
    s, sp, ap, lc, ly, cyc, why = B.classify(K[0])
    ref = reference_periodicity(p, f, g)
    assert B.STATE_CODES[s] == ref["state"] == state
    assert bool(lc) is bool(ref["lid_contact"]) is lid
    assert (sp, ap) == (-1, -1)
    assert cyc >= p.cycle_cap
    if state == "chaotic":
        assert why == B.REASON_NONE
        assert ly > 0.0
        assert ly == pytest.approx(ref["lyapunov"], rel=1e-3, abs=1e-5)
    elif ref["lyapunov"] is not None:
        assert B.REASON_NAMES[why] == "slow_convergence"
        assert ly <= 0.0
        assert ly == pytest.approx(ref["lyapunov"], rel=1e-3, abs=1e-5)
    else:
        assert B.REASON_NAMES[why] == "cap_without_lyapunov"
        assert math.isnan(ly)
        assert ref["lyapunov"] is None


# --- the record-taking entry points agree with each other -----------------------------------


@pytest.mark.parametrize(
    ("drive", "f", "g"), [("", 60.0, 10.0), ("", 40.0, 20.0), *FOURIER_STICKING[:2]]
)
def test_stepping_by_hand_is_the_event_list(drive, f, g):
    """step() (absolute phases) and _advance() (phase folded into a period plus an offset)
    from rest reproduce simulate_events(), event by event."""
    K, ok = kernel_record(wg.preset("A", drive=drive), f, g)
    k = K[0]
    kinds, taus, zs, vs = B.simulate_events(k, 6.0, 100000)
    assert len(kinds) >= 6
    mode, wall, tau, z, v = B.STUCK, 0, 0.0, 0.0, 0.0
    for i in range(len(kinds)):
        ev, mode, wall, tau, z, v = B.step(mode, wall, tau, z, v, k)
        assert ev == kinds[i]
        assert tau == pytest.approx(taus[i], abs=1e-9)
        assert z == pytest.approx(zs[i], abs=1e-9)
        assert v == pytest.approx(vs[i], abs=1e-9)
    mode, wall, tau, z, v, off = B.STUCK, 0, 0.0, 0.0, 0.0, 0.0
    for i in range(len(kinds)):
        ev, mode, wall, tau, z, v, off = B._advance(mode, wall, tau, z, v, off, k)
        assert ev == kinds[i]
        assert 0.0 <= tau < k[R.K_PERIOD]
        assert off % k[R.K_PERIOD] == pytest.approx(0.0, abs=1e-9)
        assert off + tau == pytest.approx(taus[i], abs=1e-9)
        assert v == pytest.approx(vs[i], abs=1e-9)


def test_fourier_drive_peaking_upwards_only_never_leaves_the_bottom():
    """z'' = -3 (sin tau + cos 2 tau) lies in [-3.375, 6]: Gamma = 6 > n + 1 = 4, but the
    bottom's criterion z'' <= -4 never holds, so the layer stays on the bottom."""
    k = fourier_record(3.0, [(2, 0.25, math.pi / 2)], n=3.0)
    assert k[R.K_GAMMA] == pytest.approx(6.0, rel=1e-6)
    s, sp, ap, lid, ly, cyc, why = B.classify(k)
    assert (s, sp, ap, bool(lid), why, cyc) == (B.NO_DETACHMENT, -1, -1, False, 0, 0.0)
    kinds, _, _, _ = B.simulate_events(k, 5.0, 100)
    assert len(kinds) == 0


@pytest.mark.parametrize(
    ("f", "g", "state", "end_event"),
    [
        (60.0, 8.0, B.STICKING, B.EV_RUPTURE_BOTTOM),  # closed by a repeated bottom release
        (60.0, 10.0, B.STICKING, B.EV_RUPTURE_BOTTOM),
        (63.485, 22.258, B.PERIODIC, B.EV_RUPTURE_LID),  # closed by a repeated lid release
        # the bridges never break: the release at the window start recurs without a flight
        (60.0, 6.8, B.NO_DETACHMENT, B.EV_RUPTURE_BOTTOM),
    ],
)
def test_end_state_and_cycles_are_those_of_the_closing_event(f, g, state, end_event):
    """classify_from returns where the motion was when it was decided, at the absolute
    phase of the event list (a continuation starts there), and the cycles from the first
    release to that event."""
    K, ok = kernel_record(wg.preset("A"), f, g)
    k = K[0]
    out = B.classify_from(k, B.STUCK, 0, 0.0, 0.0, 0.0)
    s, cyc, end = out[0], out[5], out[7]
    assert s == state
    mode, wall, T, z, v = end
    kinds, taus, zs, _ = B.simulate_events(k, T / TWO_PI + 0.01, 100000)
    i = int(np.argmin(np.abs(taus - T)))
    assert kinds[i] == end_event
    assert taus[i] == pytest.approx(T, abs=1e-9)
    assert z == pytest.approx(zs[i], abs=1e-9)
    assert wall == (1 if end_event == B.EV_RUPTURE_LID else 0)
    first = taus[list(kinds).index(B.EV_RUPTURE_BOTTOM)]
    assert cyc == pytest.approx((T - first) / TWO_PI, abs=1e-9)
    if state == B.STICKING:
        assert T % TWO_PI == pytest.approx(k[R.K_SWIN_B], abs=1e-12)
        assert round(cyc) % out[1] == 0
