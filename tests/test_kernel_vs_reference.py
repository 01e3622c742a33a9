"""The numba kernel against the slow scipy reference (the oracle) on random points.

Points are drawn uniformly in f 20-120 Hz and Gamma 6-30 and kept when they lie outside the
chaotic strips: the kernel's state is not chaotic and its result is unchanged at
Gamma (1 +- 1e-4) (a point a hair away from a boundary is a coin toss for any two
integrators).  200 points per rupture law, half with the lid of set A, half without a lid.
"""

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.reference import reference_periodicity

N_PER_CASE = 100


def _robust(p, f, g):
    r = wg.periodicity(p, f, g)
    if r.state == "chaotic":
        return None
    key = (r.state, r.stick_period, r.attractor_period, r.lid_contact)
    for gg in (g * (1 - 1e-4), g * (1 + 1e-4)):
        q = wg.periodicity(p, f, gg)
        if (q.state, q.stick_period, q.attractor_period, q.lid_contact) != key:
            return None
    return r


@pytest.mark.slow
@pytest.mark.parametrize("rupture", ["willett", "instant"])
@pytest.mark.parametrize("lid", [True, False])
def test_kernel_equals_reference(rupture, lid):
    kw = {"rupture": rupture}
    if not lid:
        kw["container_height"] = 100.0
    p = wg.preset("A", **kw)
    rng = np.random.default_rng(2026 + 2 * (rupture == "instant") + lid)
    checked = 0
    mismatches = []
    while checked < N_PER_CASE:
        f, g = rng.uniform(20, 120), rng.uniform(6, 30)
        r = _robust(p, f, g)
        if r is None:
            continue
        ref = reference_periodicity(p, f, g)
        checked += 1
        got = (r.state, r.stick_period, r.attractor_period, r.lid_contact)
        want = (ref["state"], ref["stick_period"], ref["attractor_period"], ref["lid_contact"])
        if got != want:
            mismatches.append((f, g, got, want))
    assert not mismatches, mismatches
