"""First-impact detection: exact roots, never a skipped (grazing) impact."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wetgranular.core.flight import first_impact
from wetgranular.core.record import sine_record


def dense_first_crossing(t0, z0, v0, gam, L, tmax, m=400000):
    t = t0 + np.linspace(0.0, tmax, m)
    d = t - t0
    z = z0 + v0 * d - 0.5 * d * d
    gb = z - gam * np.sin(t)
    gl = gam * np.sin(t) + L - z
    bad = np.nonzero((gb < 0) | (gl < 0))[0]
    return None if len(bad) == 0 else t[bad[0]]


@settings(max_examples=150, deadline=None)
@given(
    gam=st.floats(1.2, 30.0),
    L=st.floats(2.0, 200.0),
    t0=st.floats(0.0, 2 * math.pi),
    frac=st.floats(0.0, 1.0),
    dv=st.floats(-3.0, 30.0),
)
def test_first_impact_is_first_crossing(gam, L, t0, frac, dv):
    # launch from inside the gap with any velocity relative to the bottom
    zb = gam * math.sin(t0)
    z0 = zb + frac * L * 0.5
    v0 = gam * math.cos(t0) + dv
    tmax = 60.0
    wall, th = first_impact(t0, z0, v0, sine_record(gam, L=L), tmax)
    d = th - t0
    if wall >= 0:
        z = z0 + v0 * d - 0.5 * d * d
        wall_z = gam * math.sin(th) + (L if wall == 1 else 0.0)
        assert abs(z - wall_z) < 1e-9 * max(1.0, gam, L)
    # no crossing before the reported impact (dense sampling, with slack for sampling error)
    tdense = dense_first_crossing(t0, z0, v0, gam, L, min(d, tmax) if wall >= 0 else tmax)
    if tdense is not None:
        assert tdense >= th - 2 * tmax / 400000


def test_grazing_impact_not_skipped():
    # particle at rest relative to the bottom just above it, at the phase where the bottom
    # accelerates upward: it is hit a moment later after a near-tangent approach
    gam = 5.0
    t0 = 1.5 * math.pi  # bottom at its lowest, accelerating up (gap'' = -1 - 5 sin < 0)
    z0 = gam * math.sin(t0) + 1e-9
    v0 = gam * math.cos(t0)
    wall, th = first_impact(t0, z0, v0, sine_record(gam, L=100.0), 20.0)
    assert wall == 0
    # g(d) ~ 1e-9 - (gam + 1) d^2/2 (gap'' = -1 + gam sin(3 pi/2))
    assert abs((th - t0) - math.sqrt(2e-9 / (gam + 1.0))) < 1e-9


def test_impact_time_accuracy_free_fall_on_fixed_phase():
    # A flight launched exactly at the band edge lands after exactly T periods (model.md 5):
    # v = pi T launched from the detachment phase of n = 0 -> lands at t0 + 2 pi T.
    for T in (1, 2, 3):
        gam = math.sqrt(math.pi**2 * T**2 + 1.0)
        t0 = math.asin(1.0 / gam)
        z0 = gam * math.sin(t0)
        v0 = gam * math.cos(t0)
        wall, th = first_impact(t0, z0, v0, sine_record(gam, L=1e6), 100.0)
        assert wall == 0
        assert abs(th - (t0 + 2 * math.pi * T)) < 1e-12 * 2 * math.pi
