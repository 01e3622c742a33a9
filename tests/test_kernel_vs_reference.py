"""The numba kernel against the slow scipy reference (the oracle) on random points.

Points are drawn uniformly in f 20-120 Hz and Gamma 6-30 and every one is compared: state,
stick period, attractor period, lid contact and, for periodic orbits, the Lyapunov exponent.
The oracle, never the kernel, decides which points are too close to a boundary to compare:
a disagreement is excused only where the reference itself changes its answer within
Gamma (1 +- 1e-4) (a point a hair away from a boundary is a coin toss for any two
integrators), and such points must stay rare.  Chaotic points and the cycle cap (a case with
a cap of 12 cycles, where long transients end as chaotic) are compared like the others, so
the recurrence test and the cap logic are checked against the reference.
"""

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.model.reference import reference_periodicity

N_PER_CASE = 100


def _kernel(p, f, g):
    r = wg.periodicity(p, f, g)
    return (r.state, r.stick_period, r.attractor_period, bool(r.lid_contact)), r.lyapunov


def _oracle(p, f, g):
    ref = reference_periodicity(p, f, g)
    key = (ref["state"], ref["stick_period"], ref["attractor_period"], bool(ref["lid_contact"]))
    return key, ref["lyapunov"]


CASES = [
    ("willett", True, 400),
    ("willett", False, 400),
    ("instant", True, 400),
    ("instant", False, 400),
    ("willett", False, 12),
    ("willett", True, 12),
]


@pytest.mark.slow
@pytest.mark.parametrize(("rupture", "lid", "cap"), CASES)
def test_kernel_equals_reference(rupture, lid, cap):
    kw = {"rupture": rupture, "cycle_cap": cap}
    if not lid:
        kw["container_height"] = 100.0
    p = wg.preset("A", **kw)
    rng = np.random.default_rng(2026 + 2 * (rupture == "instant") + lid + cap)
    mismatches, excused, states = [], [], {}
    for _ in range(N_PER_CASE if cap == 400 else N_PER_CASE // 2):
        f, g = rng.uniform(20, 120), rng.uniform(6, 30)
        got, lyap = _kernel(p, f, g)
        want, lyap_ref = _oracle(p, f, g)
        states[want[0]] = states.get(want[0], 0) + 1
        if got != want:
            near = [_oracle(p, f, g * (1 + s))[0] for s in (-1e-4, 1e-4)]
            if any(k != want for k in near):
                excused.append((f, g, got, want))
            else:
                mismatches.append((f, g, got, want))
        elif want[0] in ("sticking", "periodic") and lyap_ref is not None:
            assert lyap == pytest.approx(lyap_ref, rel=0.01, abs=1e-3), (f, g)
    assert not mismatches, mismatches
    assert len(excused) <= 3, excused
    assert states.get("sticking", 0) > 0.5 * sum(states.values())
    if cap == 12:
        assert states.get("chaotic", 0) >= 2, states  # the cap logic was exercised


@pytest.mark.parametrize("cap", [12, 400])
def test_lid_sticking_orbit_closes_at_repeated_lid_release_in_kernel_and_reference(cap):
    """Found by the comparison above (issue 11, aligned in issue 9): an orbit that sticks to
    the lid closes exactly when a release from the lid repeats its phase.  The reference used
    to wait for max(3p, 8) recurring impacts and, under a 12-cycle cap, called it chaotic."""
    p = wg.preset("A", cycle_cap=cap)
    want = ("periodic", None, 8, True)
    got, lyap = _kernel(p, 63.485, 22.258)
    ref, lyap_ref = _oracle(p, 63.485, 22.258)
    assert got == want
    assert ref == want
    assert lyap is None
    assert lyap_ref is None  # superstable
    assert wg.periodicity(p, 63.485, 22.258).cycles < 12
