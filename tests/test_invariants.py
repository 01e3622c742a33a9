"""Property tests (hypothesis): the layer stays between the walls; impacts are first ones."""

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import wetgranular as wg
from wetgranular.core import EVENT_NAMES, simulate_events
from wetgranular.model.point import kernel_args, kernel_constants

_PRESETS = {}


@settings(max_examples=60, deadline=None)
@given(
    f=st.floats(20.0, 120.0),
    gam=st.floats(7.0, 30.0),
    rupture=st.sampled_from(["willett", "instant"]),
    height=st.sampled_from(["10.6 mm", "9 mm", "14 mm"]),
)
def test_between_walls_and_first_impacts(f, gam, rupture, height):
    key = (rupture, height)
    if key not in _PRESETS:  # built once: pint makes the preset the slow part
        _PRESETS[key] = wg.preset("A", rupture=rupture, container_height=height)
    p = _PRESETS[key]
    k = kernel_constants(p, f)
    L = float(k["L"])
    K, _ = kernel_args(p, f, gam)
    kinds, taus, zs, vs = simulate_events(K[0], 12.0, 10000)
    names = [EVENT_NAMES[i] for i in kinds]
    flights = [i for i, name in enumerate(names) if name == "flight" and i + 1 < len(names)]
    assume(flights)  # an example without a flight would check nothing
    for i, name in enumerate(names):
        if name != "flight" or i + 1 >= len(names):
            continue
        assert names[i + 1] in ("impact_bottom", "impact_lid")
        t0, t1 = taus[i], taus[i + 1]
        t = np.linspace(t0, t1, 20001)[1:-1]
        d = t - t0
        z = zs[i] + vs[i] * d - 0.5 * d * d
        gb = z - gam * np.sin(t)
        gl = gam * np.sin(t) + L - z
        scale = 1e-9 * max(gam, L)
        assert gb.min() >= -scale, "flew through the bottom: an impact was skipped"
        assert gl.min() >= -scale, "flew through the lid: an impact was skipped"
        # the reported impact is on the reported wall
        zi = zs[i] + vs[i] * (t1 - t0) - 0.5 * (t1 - t0) ** 2
        wall = gam * math.sin(t1) + (L if names[i + 1] == "impact_lid" else 0.0)
        assert abs(zi - wall) < 1e-8 * max(1.0, gam, L)
