"""The kernel with restitution e > 0 against the slow reference (the oracle) on random points.

The reference (model/reference.py) follows every rebound event by event and resolves the
chatter bounce by bounce down to a remaining series of 1e-5 rad; the kernel sums whole
chatters of up to 1e-2 rad in closed form (core/impact.py).  Compared exactly: state, stick
period, attractor period, lid contact and, for periodic orbits, the Lyapunov exponent (the
2-D impact map's multiplier), wherever the reference finds no detachment or a period of at
most 20 cycles.  A finite restitution brings long chaotic transients that lock after tens
of cycles; where the reference's answer is such a long period, chaotic or unresolved, the
answer depends on the cycle cap and the tolerances (the kernel tightens them for periods
above 20 cycles, the reference does not), so there both must only agree that the orbit is
not a short one.  As in tests/test_kernel_vs_reference.py a disagreement on a short orbit
is excused only where the reference itself changes its answer within Gamma (1 +- 1e-4).
"""

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.model.reference import reference_periodicity


def _kernel(p, f, g):
    r = wg.periodicity(p, f, g)
    return (r.state, r.stick_period, r.attractor_period, bool(r.lid_contact)), r


def _oracle(p, f, g):
    ref = reference_periodicity(p, f, g)
    key = (ref["state"], ref["stick_period"], ref["attractor_period"], bool(ref["lid_contact"]))
    return key, ref["lyapunov"]


CASES = [
    # (parameters, Gamma range, points)
    ({"restitution": 0.5}, (6.0, 30.0), 14),
    ({"restitution": 0.3, "rupture": "instant"}, (6.0, 30.0), 14),
    ({"restitution": "bottom=0.4,lid=0.2", "container_height": 100.0}, (6.0, 16.0), 10),
    ({"restitution": 0.5, "surface_tension": 0.0, "container_height": 100.0}, (1.2, 5.0), 14),
]


def _short(key):
    """No detachment, or a sticking or periodic orbit of at most 20 cycles."""
    return key[0] == "no_detachment" or (key[0] in ("sticking", "periodic") and key[2] <= 20)


def _compare(kw, grange, npts, seed):
    p = wg.preset("A", cycle_cap=120, **kw)
    rng = np.random.default_rng(seed)
    mismatches, excused, states = [], [], {"short": 0}
    for _ in range(npts):
        f, g = rng.uniform(20, 120), rng.uniform(*grange)
        got, res = _kernel(p, f, g)
        want, lyap_ref = _oracle(p, f, g)
        states[want[0]] = states.get(want[0], 0) + 1
        states["short"] += _short(want)
        if not _short(want):  # a long transient: cap- and tolerance-dependent
            if _short(got):
                mismatches.append((f, g, got, want))
            continue
        if got != want:
            near = [_oracle(p, f, g * (1 + s))[0] for s in (-1e-4, 1e-4)]
            if any(k != want for k in near):
                excused.append((f, g, got, want))
            else:
                mismatches.append((f, g, got, want))
        elif want[0] == "periodic" and lyap_ref is not None:
            assert res.lyapunov == pytest.approx(lyap_ref, rel=1e-3, abs=1e-4), (f, g)
    return mismatches, excused, states


def test_kernel_equals_reference_with_restitution_fixed_points():
    """Three points of preset A at e = 0.5: a sticking and two periodic orbits (fast)."""
    p = wg.preset("A", restitution=0.5)
    for f, g in ((90.0, 12.0), (40.0, 9.0), (71.182, 28.8111)):
        got, res = _kernel(p, f, g)
        want, lyap_ref = _oracle(p, f, g)
        assert got == want, (f, g)
        if lyap_ref is not None:
            assert res.lyapunov == pytest.approx(lyap_ref, rel=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize(("kw", "grange", "npts"), CASES)
def test_kernel_equals_reference_with_restitution(kw, grange, npts):
    mismatches, excused, states = _compare(kw, grange, npts, seed=29 + npts)
    assert not mismatches, mismatches
    assert len(excused) <= 1, excused
    assert states["short"] >= npts // 3, states  # most points are compared exactly
