"""The impact law (restitution, core/impact.py) against the bouncing-ball literature.

Period-1 orbits of a ball on a sinusoidally vibrating table z = Gamma sin(tau) (gravity 1,
no cohesion, no lid), one impact every n cycles, with restitution e: the flight lasts
T = 2 pi n and returns to the launch height, so the ball leaves with v = T / 2 and the
periodicity of the impact law fixes the table velocity at impact,
Gamma cos(tau*) = pi n (1 - e) / (1 + e).  Such orbits exist for

    Gamma >= Gamma_sn = pi n (1 - e) / (1 + e)                     (saddle-node)

(Holmes 1982, J. Sound Vib. 84, 173, in the high-bounce approximation; exact for this map:
Luck and Mehta 1993, Phys. Rev. E 48, 3988, eq. for the period-n "n-cycles").  The Jacobian
of the exact impact map (tau, v) -> (tau', v') at the orbit has determinant e^2 and trace
1 + e^2 - (1 + e)^2 Gamma sin(tau*), so the orbit is stable until the flip (period
doubling) at trace = -(1 + e^2):

    Gamma_pd = sqrt(Gamma_sn^2 + (2 (1 + e^2) / (1 + e)^2)^2)

(for e = 0 this is sqrt(pi^2 n^2 + 4), model.md section 4), and its multiplier is the root
of largest modulus of lambda^2 - trace lambda + e^2 (|lambda| = e while complex).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.core import bounce as B
from wetgranular.core.drive import head
from wetgranular.core.flight import first_impact_c
from wetgranular.core.impact import CHATTER_REL, chatter_end, rebound
from wetgranular.core.record import K_REST_B, K_REST_L
from wetgranular.model.record import kernel_record, sine_record

TWO_PI = 2.0 * math.pi


def holmes_bounds(e: float, n: int = 1) -> tuple[float, float]:
    """(Gamma_sn, Gamma_pd) of the period-n orbit at restitution e (module docstring)."""
    lo = math.pi * n * (1.0 - e) / (1.0 + e)
    return lo, math.hypot(lo, 2.0 * (1.0 + e * e) / (1.0 + e) ** 2)


def holmes_multiplier(gamma: float, e: float, n: int = 1) -> float:
    """log |lambda|_max of the period-n orbit (module docstring)."""
    lo, _ = holmes_bounds(e, n)
    s = math.sqrt(gamma * gamma - lo * lo)  # Gamma sin(tau*), stable branch
    tr = 1.0 + e * e - (1.0 + e) ** 2 * s
    disc = tr * tr - 4.0 * e * e
    if disc < 0.0:
        return math.log(e)
    return math.log(max(abs(tr + math.sqrt(disc)), abs(tr - math.sqrt(disc))) / 2.0)


def _from_orbit(gamma: float, e: float, n: int = 1, shift: float = 1e-3, cap: float = 400):
    """Classify from the analytic period-n orbit, its impact phase shifted by ``shift``."""
    k = sine_record(gamma, L=1e9, bridge=1, restitution=e, cap=cap)
    lo, _ = holmes_bounds(e, n)
    tau = math.acos(min(1.0, lo / gamma)) + shift
    return B.classify_from(
        k, np.int64(B.REBOUND), np.int64(0), tau, gamma * math.sin(tau), math.pi * n
    )


@pytest.mark.parametrize("e", [0.2, 0.5, 0.8])
def test_holmes_1982_period_one_exists_and_is_stable_between_the_bounds(e):
    lo, hi = holmes_bounds(e)
    for x in (0.05, 0.5, 0.95):
        gamma = lo + x * (hi - lo)
        r = _from_orbit(gamma, e)
        assert B.STATE_CODES[r[0]] == "periodic", (e, gamma, r[:7])
        assert r[2] == 1, (e, gamma, r[:7])
        assert r[4] == pytest.approx(holmes_multiplier(gamma, e), abs=2e-6), (e, gamma)


@pytest.mark.parametrize("e", [0.2, 0.5])
def test_holmes_1982_period_one_is_gone_outside_the_bounds(e):
    lo, hi = holmes_bounds(e)
    above = _from_orbit(1.03 * hi, e)  # past the flip: period doubled (or chaos)
    assert not (above[0] == B.PERIODIC and above[2] == 1), above[:7]
    assert above[2] != 1
    below = _from_orbit(0.97 * lo, e)  # below the saddle-node there is no such orbit
    assert lo * 0.97 > 1.0  # (the table releases the ball: the kernel's rules apply)
    assert below[2] != 1 or below[0] == B.STICKING, below[:7]
    assert not (below[0] == B.PERIODIC and below[2] == 1)


def test_holmes_1982_period_two_cycles_exist_between_their_bounds():
    """n = 2: one impact every two cycles, the same formulae with n = 2."""
    e = 0.5
    lo, hi = holmes_bounds(e, n=2)
    gamma = 0.5 * (lo + hi)
    r = _from_orbit(gamma, e, n=2)
    assert B.STATE_CODES[r[0]] == "periodic", r[:7]
    assert r[2] == 2, r[:7]
    assert r[4] * 2 == pytest.approx(holmes_multiplier(gamma, e, n=2), abs=2e-6)


def _explicit_chatter(gamma: float, tau0: float, w0: float, e: float) -> float:
    """End of a chatter on the bottom by bounces followed one by one with the flight kernel.

    The same safe first-impact search as every flight (flight.py), until the rebound speed
    is below 1e-9 (the rest of the series, < 1e-8 rad, is dropped).
    """
    tau, w = tau0, w0
    for _ in range(10_000):
        z, vw = gamma * math.sin(tau), gamma * math.cos(tau)
        wall, t = first_impact_c(tau, z, vw + w, gamma, 1e9, math.asin(1 / gamma), None, 50.0)
        assert wall == 0
        vp = vw + w - (t - tau)
        _, w = rebound(0, e, vp, gamma * math.cos(t))
        tau = t
        if w < 1e-9:
            return tau
    raise AssertionError("no end")


@pytest.mark.parametrize("e", [0.3, 0.7])
def test_luck_mehta_1993_chatter_accumulation_time(e):
    """The closed-form sum t_inf = t0 + 2 w / (g_eff (1 - e)) against the bounces one by one,
    g_eff = 1 + z'' (no bridges), where the sum is allowed (its error bound CHATTER_REL D)."""
    gamma = 3.0
    c = head(sine_record(gamma, L=1e9, bridge=1, restitution=e))
    tau0 = 4.0  # z'' = -3 sin(4) = 2.27: the table presses the ball (g_eff = 3.27)
    g_eff = 1.0 - gamma * math.sin(tau0)
    for w in (1e-5, 1e-4):
        t_inf = chatter_end(0, tau0, w, e, c, None)
        D = 2 * w / (g_eff * (1 - e))
        assert t_inf == pytest.approx(tau0 + D, rel=1e-15)
        assert _explicit_chatter(gamma, tau0, w, e) == pytest.approx(t_inf, abs=CHATTER_REL * D)
    # a long chatter, or one where the wall releases the ball, is followed explicitly
    assert chatter_end(0, tau0, 1.0, e, c, None) == -math.inf
    assert chatter_end(0, 1.2, 1e-6, e, c, None) == -math.inf  # g_eff < 0: it leaves


def test_chatter_then_stick_from_rest_luck_mehta_1993_complete_chattering():
    """Luck and Mehta's complete chattering: just above Gamma = 1 a ball let go from rest
    comes back, chatters to rest within the cycle and locks: a sticking period-1 orbit."""
    p = wg.preset("A", surface_tension=0.0, container_height=100.0, restitution=0.3)
    r = wg.periodicity(p, 50.0, 1.2)
    assert (r.state, r.stick_period) == ("sticking", 1)
    kinds = [e.kind for e in wg.trajectory(p, 50.0, 1.2, cycles=2).events]
    i = kinds.index("chatter_bottom")
    assert kinds[i + 1] == "stick_bottom"
    assert kinds.count("impact_bottom") >= 2


def test_restitution_slots_and_default_are_zero():
    p = wg.preset("A")
    assert p.restitutions == (0.0, 0.0)
    K, _ = kernel_record(p, [60.0], [20.0])
    assert (K[0, K_REST_B], K[0, K_REST_L]) == (0.0, 0.0)
    q = wg.preset("A", restitution="bottom=0.5,lid=0.25")
    K, _ = kernel_record(q, [60.0], [20.0])
    assert (K[0, K_REST_B], K[0, K_REST_L]) == (0.5, 0.25)
    assert wg.preset("A", restitution=0.4).restitutions == (0.4, 0.4)
    assert wg.preset("A", restitution=0.4, restitution_lid=0.1).restitutions == (0.4, 0.1)
    assert wg.preset("A", restitution="lid=0.3").restitutions == (0.0, 0.3)


GOLDEN = Path(__file__).parent / "data" / "restitution_e0_main.npz"


def test_e0_is_bit_identical_to_the_model_before_restitution():
    """The diagrams (sine, instant, Fourier drive) and a trajectory with e = 0 against the
    results of main's code before the impact law was added (commit db58d8b, computed by
    the same calls; the full 201 x 601 benchmark grids are compared by
    benchmarks/bench_restitution.py)."""
    ref = np.load(GOLDEN)
    f, g = ref["f"], ref["gamma"]
    for name, kw in [("willett", {}), ("instant", {"rupture": "instant"}),
                     ("fourier", {"drive": "1/2:0.2:0"})]:  # fmt: skip
        ds = wg.diagram(wg.preset("A", restitution=0.0, **kw), f, g, progress=False)
        for v in ("state", "stick_period", "attractor_period", "lid_contact", "lyapunov"):
            np.testing.assert_array_equal(np.asarray(ds[v].values), ref[f"{name}:{v}"], err_msg=v)
    tr = wg.trajectory(wg.preset("A"), 60.0, 20.0, cycles=8)
    got = np.array([[e.time, e.phase, e.velocity, e.position] for e in tr.events])
    np.testing.assert_array_equal(got, ref["trajectory"])


def test_observables_of_the_holmes_orbit_dissipate_the_impact_law_energy():
    """On the period-1 orbit the approach speed is U = 2 pi / (1 + e) (the rebound e U, the
    table velocity pi (1 - e) / (1 + e), the ball leaving with pi); each cycle one impact
    dissipates (1 - e^2) U^2 / 2 and the ball is in flight all the time."""
    from wetgranular.core.orbits import N_OBS, observables

    e, gamma = 0.5, 1.3
    r = _from_orbit(gamma, e)
    k = sine_record(gamma, L=1e9, bridge=1, restitution=e)
    out = np.empty(N_OBS)
    end = r[7]
    ncyc = observables(k, r[0], r[2], end[0], end[1], end[2], end[3], end[4], out)
    U = TWO_PI / (1 + e)
    assert ncyc == pytest.approx(1.0, abs=1e-6)
    assert out[0] == pytest.approx(U, rel=1e-6)
    assert out[2] == pytest.approx(0.5 * (1 - e * e) * U * U, rel=1e-6)
    assert out[3] == pytest.approx(1.0, abs=1e-9)


def test_orbit_tools_step_the_rebounds_as_the_classifier_does():
    """core/orbits.py steps ruptures itself (for the gap rate of a failed one): with
    restitution its event stream (rebound ruptures from their gap rate, returns as impacts)
    must be the classifier's, event for event (phases to rounding)."""
    from wetgranular.core.orbits import fill_events

    for f, gamma in ((90.0, 12.0), (60.0, 10.0), (40.0, 9.0)):
        p = wg.preset("A", restitution=0.5)
        K, _ = kernel_record(p, [f], [gamma])
        k = K[0]
        kinds, taus, _, _ = B.simulate_events(k, 12.0, 5000)
        n = 200
        ko, to, ro = np.empty(n, dtype=np.int8), np.empty(n), np.empty(n)
        cnt = fill_events(k, np.int64(B.STUCK), np.int64(0), 0.0, 0.0, 0.0, taus[-1], ko, to, ro)
        m = min(cnt, len(kinds))
        assert m > 5
        np.testing.assert_array_equal(ko[:m], kinds[:m])
        # (the classifier folds phases into the drive period, the orbit tools do not: ulps)
        np.testing.assert_allclose(to[:m], taus[:m], rtol=1e-13, atol=0)
        assert B.EV_IMPACT_BOTTOM in kinds[:m]
