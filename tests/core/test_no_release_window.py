"""Regression test: the classifier hung on a wall without a release window (review defect).

With ``rupture="instant"`` and a sine drive whose bottom window is empty (Gamma <= n + 1),
a start in flight landed, stuck, and was released at the empty window's phase (a point of
length 0, pi / 2): the instant rupture flew and landed at the same phase, inside that
"window" again, for ever; the phase never advanced, so the cycle cap never ended the loop.
The sine's windows now say what :func:`~wetgranular.core.drive.has_window_c` says (no
window: not in a window, next start +inf, as for every other drive), and the classifier
reports a particle stuck on a wall without a window as ``no_detachment`` (held there for
ever; ``lid_contact`` True on the lid).

The class test runs every start kind x both rupture laws x Gamma on both sides of (and
exactly at) n - 1 and n + 1, for the sine and a Fourier drive, against an independent
expectation: which walls can release at all is read off the record's acceleration sampled
on a fine grid (:func:`~wetgranular.core.drive.acceleration`, not the window finder), and
from there the label is analytic (a particle that ends on a wall without a window stays).
"""

from __future__ import annotations

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.core import bounce
from wetgranular.core.drive import acceleration, position, velocity
from wetgranular.core.record import K_GAMMA, K_L, K_N, K_PERIOD
from wetgranular.model.record import kernel_record

F = 60.0
TAU0 = 0.3
#: thread method: a hang inside compiled code cannot be interrupted by a signal
TIMEOUT = pytest.mark.timeout(180, method="thread")  # (a cold compile: ~1 min)
#: the same for the grid kernels, whose first compilation alone can take minutes on a busy CI
TIMEOUT_GRID = pytest.mark.timeout(600, method="thread")


def _record(drive, law, gam):
    p = wg.preset("A", drive=drive, rupture=law)
    K, ok = kernel_record(p, np.array([F]), np.array([gam]))
    assert bool(np.all(ok))
    return K[0] if K.ndim == 2 else K


def _walls_release(k):
    """(bottom, lid) can release: the sampled z'' reaches -(n+1) (bottom) or n-1 (lid)."""
    tau = np.linspace(0.0, k[K_PERIOD], 20001)
    a = np.array([acceleration(t, k) for t in tau])
    n = k[K_N]
    return bool(a.min() < -(n + 1.0)), bool(a.max() > n - 1.0 or n <= 1.0)


def _start(k, kind):
    zb, vb = position(TAU0, k), velocity(TAU0, k)
    L = k[K_L]
    if kind == "rest_bottom":
        return bounce.STUCK, 0, TAU0, zb, vb
    if kind == "rest_lid":
        return bounce.STUCK, 1, TAU0, zb + L, vb
    if kind == "flight_up":  # just below the lid, flying up: reaches the lid
        return bounce.FLYING, 0, TAU0, zb + L - 1.0, vb + 10.0
    if kind == "flight_down":  # just above the bottom, flying down: lands on the bottom
        return bounce.FLYING, 0, TAU0, zb + 1.0, vb - 1.0
    if kind == "impact_bottom":
        return bounce.AFTER_IMPACT, 0, TAU0, zb, vb
    if kind == "impact_lid":
        return bounce.AFTER_IMPACT, 1, TAU0, zb + L, vb
    raise AssertionError(kind)


KINDS = ("rest_bottom", "rest_lid", "flight_up", "flight_down", "impact_bottom", "impact_lid")
LID_STARTS = ("rest_lid", "flight_up", "impact_lid")


def _classify(k, kind):
    mode, wall, tau, z, v = _start(k, kind)
    r = bounce.classify_from(k, np.int64(mode), np.int64(wall), tau, z, v)
    return bounce.STATE_CODES[r[0]], bool(r[3]), r


def _expect(k, kind, law):
    """Independent expectation of (state, lid_contact); None where it is not analytic."""
    bottom, lid = _walls_release(k)
    on_lid = kind in LID_STARTS
    if not bottom:
        # the bottom never releases: wherever the motion ends, it is held for ever
        if on_lid and not lid:
            return "no_detachment", True
        if on_lid and lid:
            # released from the lid: it may fall to the bottom (and stay) or be caught by
            # the lid again (a lid orbit); never a bottom stick within a period
            return "not_sticking", None
        return "no_detachment", False
    if law == "instant":
        # an instant rupture at a window start always flies (gap'' = n > 0 there)
        return "detaches", None
    return None, None


def _gammas(drive):
    """Gamma below, at and above n - 1 and n + 1 (thresholds of the sampled z'')."""
    k1 = _record(drive, "instant", 2.0)  # (Gamma = 1: a Fourier record at a tangency)
    tau = np.linspace(0.0, k1[K_PERIOD], 20001)
    a = np.array([acceleration(t, k1) for t in tau]) / k1[K_GAMMA]
    n = k1[K_N]
    gb = (n + 1.0) / -a.min()
    gl = (n - 1.0) / a.max()
    return [
        (0.9 * gl, False), (gl, True), (1.02 * gl, False), (0.5 * (gl + gb), False),
        (0.98 * gb, False), (gb, True), (gb * (1 + 1e-9), True), (1.02 * gb, False),
        (1.2 * gb, False),
    ]  # fmt: skip


@TIMEOUT
def test_flight_start_without_release_window_does_not_hang():
    """The review's example: instant rupture, Gamma = 0.5 < n + 1, a start in flight."""
    p = wg.preset("A").replace(rupture="instant")
    for f, gam in ((87.35, 0.5), (60.0, 2.0)):
        K, ok = kernel_record(p, np.array([f]), np.array([gam]))
        k = K[0] if K.ndim == 2 else K
        assert k[K_GAMMA] <= k[K_N] + 1.0
        r = bounce.classify_from(k, bounce.FLYING, 0, 0.3, 0.1, 0.0)
        assert bounce.STATE_CODES[r[0]] == "no_detachment"
        assert not r[3]
        # the event list ends with the landing and the stick (no release at the empty window)
        kinds, taus, _, _ = bounce.simulate_events_from(
            k, bounce.FLYING, 0, 0.3, 0.1, 0.0, 5.0, 50
        )
        names = [bounce.EVENT_NAMES[e] for e in kinds]
        assert names == ["impact_bottom", "stick_bottom"], names


@TIMEOUT
@pytest.mark.parametrize("drive", ["1:0:0", "2:0.2:0"])
@pytest.mark.parametrize("law", ["instant", "willett"])
def test_every_start_on_either_side_of_the_window_thresholds_ends_labelled(drive, law):
    drive = None if drive == "1:0:0" else drive
    for gam, at_edge in _gammas(drive):
        k = _record(drive, law, gam)
        for kind in KINDS:
            state, lid, r = _classify(k, kind)
            assert state in bounce.STATE_CODES, (gam, kind, r)
            if at_edge:
                continue  # a window of length 0 either way: it must end, nothing more
            want, want_lid = _expect(k, kind, law)
            ctx = (drive, law, gam, kind, r)
            if want == "detaches":
                assert state != "no_detachment", ctx
            elif want == "not_sticking":
                assert state != "sticking", ctx
                if state == "no_detachment":
                    assert lid == (r[7][1] == 1), ctx  # held on the lid, or on the bottom
            elif want is not None:
                assert state == want, ctx
                if want_lid is not None:
                    assert lid == want_lid, ctx
            # the event list of the same start ends too and never repeats a phase for ever
            mode, wall, tau, z, v = _start(k, kind)
            kinds, taus, _, _ = bounce.simulate_events_from(
                k, np.int64(mode), np.int64(wall), tau, z, v, 3.0, 400
            )
            assert kinds.size < 400 or np.ptp(taus) > 0.0, ctx


@TIMEOUT_GRID
@pytest.mark.parametrize("law", ["instant", "willett"])
def test_continuation_down_into_no_window_ends_and_observes(law):
    """A downward continuation (flight states carried) into Gamma < n + 1 and < n - 1."""
    from wetgranular.model.attractors import continuation_points, observables_points

    p = wg.preset("A", rupture=law)
    k = _record(None, law, 2.0)
    n = k[K_N]
    gam = np.array([2.0, 0.9 * (n - 1.0), 0.5 * (n - 1.0 + n + 1.0), n + 1.0, 8.0, 10.0, 12.0])
    f = np.array([F])
    r = continuation_points(p, f, gam, direction="down", axis="gamma")
    names = [bounce.STATE_CODES[s] for s in r["state"][0]]
    for g, s in zip(gam, names):
        if g < n - 1.0:  # neither wall can release: held wherever it is
            assert s == "no_detachment", (g, names)
        elif g <= n + 1.0:  # the bottom cannot release: never a bottom stick in a period
            assert s != "sticking", (g, names)
    obs = observables_points(
        p, np.full(gam.size, F), gam,
        state=r["state"][0], period=r["attractor_period"][0], end=r["end"][0],
    )  # fmt: skip
    for i, s in enumerate(names):
        if s == "no_detachment":
            on_lid = r["end"][0, i, 1] == 1
            assert obs["stuck_lid_fraction"][i] == (1.0 if on_lid else 0.0)
            assert obs["stuck_bottom_fraction"][i] == (0.0 if on_lid else 1.0)
            assert obs["flight_fraction"][i] == 0.0


@TIMEOUT_GRID
def test_observables_of_a_particle_held_on_the_lid_are_on_the_lid():
    """No window anywhere (Gamma < n - 1), the particle on the lid: attached to the lid."""
    from wetgranular.model.attractors import observables_points

    p = wg.preset("A", rupture="instant")
    k = _record(None, "instant", 2.0)
    mode, wall, tau, z, v = _start(k, "impact_lid")
    s, *_, e = bounce.classify_from(k, np.int64(mode), np.int64(wall), tau, z, v)
    assert bounce.STATE_CODES[s] == "no_detachment"
    assert int(e[1]) == 1
    obs = observables_points(
        p, F, 2.0, state=np.array([s]), period=np.array([-1]), end=np.array([list(e)])
    )
    assert obs["stuck_lid_fraction"][0] == 1.0
    assert obs["stuck_bottom_fraction"][0] == 0.0
