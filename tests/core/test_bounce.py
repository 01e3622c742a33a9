"""The kernel's event loop against the readable reference, event by event.

Both start at rest on the bottom and are compared over the first cycles of the motion:
the same sequence of event kinds (ruptures, flights, impacts, sticks, failed ruptures, on
both walls) at the same phases.  The points are fixed, chosen by what they exercise (dry and
wet, both rupture laws, with and without the lid, sticking to the lid), not by either code.
"""

import math

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.core.bounce import EVENT_NAMES, simulate_events
from wetgranular.model.record import kernel_record
from wetgranular.model.reference import reference_events

CASES = [
    ({}, 60.0, 10.0),  # willett, lid far: sticking period 2
    ({}, 40.0, 20.0),  # willett, lid contact
    ({}, 90.0, 27.0),
    ({"rupture": "instant"}, 60.0, 10.0),
    ({"rupture": "instant"}, 40.0, 20.0),
    ({"container_height": 100.0}, 40.0, 20.0),  # no lid
    ({"surface_tension": "0 N/m", "rupture": "instant"}, 60.0, 10.0),  # dry
    ({"surface_tension": "0 N/m", "rupture": "instant", "container_height": 1.0}, 20.0, 3.5),
    ({}, 60.0, 6.8),  # just above detachment: failed ruptures
    ({}, 68.31747878497497, 21.59729792557675),  # the late landing of issue 9: a failure
]
CYCLES = 6.0


def _kernel_events(p, f, g):
    K, ok = kernel_record(p, f, g)
    assert ok[0]
    kinds, taus, _, _ = simulate_events(K[0], CYCLES, 100000)
    return [EVENT_NAMES[i] for i in kinds], np.asarray(taus)


@pytest.mark.parametrize(("kw", "f", "g"), CASES)
def test_kernel_events_are_the_reference_events(kw, f, g):
    p = wg.preset("A", **kw)
    names, taus = _kernel_events(p, f, g)
    ref = [e for e in reference_events(p, f, g, CYCLES) if e[1] <= 2 * math.pi * CYCLES]
    # the reference writes a stick_* event after every failed rupture (its docstring), the
    # kernel goes from fail_* straight to the next rupture_*: compared without those sticks
    ref = [
        e
        for i, e in enumerate(ref)
        if not (i and ref[i - 1][0].startswith("fail_") and e[0].startswith("stick_"))
    ]
    n = min(len(names), len(ref)) - 1  # the last event may fall either side of the end
    assert n >= 6, (names, ref)
    assert names[:n] == [e[0] for e in ref[:n]]
    if g in (6.8, 21.59729792557675):
        assert "fail_bottom" in names[:n]
    np.testing.assert_allclose(taus[:n], [e[1] for e in ref[:n]], rtol=0, atol=1e-6)


@pytest.mark.parametrize(("kw", "g"), [({}, 6.0), ({"rupture": "instant"}, 3.0), ({}, 0.5)])
def test_no_events_without_detachment(kw, g):
    """Gamma <= n + 1 (6.63 for preset A): the layer never leaves the bottom, no event."""
    names, taus = _kernel_events(wg.preset("A", **kw), 60.0, g)
    assert names == []
    assert taus.size == 0
    assert wg.trajectory(wg.preset("A", **kw), 60.0, g, 3).events == []
