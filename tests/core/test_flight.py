"""First-impact detection: exact roots, never a skipped (grazing) impact."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wetgranular as wg
from wetgranular.core import record as R
from wetgranular.core.drive import position, velocity
from wetgranular.core.flight import first_impact
from wetgranular.core.laws import DRIVE_SINE
from wetgranular.model.record import kernel_record, sine_record

sys.path.append(str(Path(__file__).resolve().parents[1]))  # for _first_crossing (no shadowing)
from _first_crossing import first_outside  # noqa: E402


def dense_first_crossing(t0, z0, v0, gam, L, tmax, m=400000):
    """The first of ``m`` evenly spaced phases in [t0, t0 + tmax] at which the particle is
    below the bottom or above the lid; None if there is none (|gap''| = |-1 + gam sin| <=
    1 + gam bounds the blocks that are skipped, ``tests/_first_crossing.py``).
    """

    def gaps(tt):
        d = tt - t0
        z = z0 + v0 * d - 0.5 * d * d
        return z - gam * np.sin(tt), gam * np.sin(tt) + L - z

    return first_outside(t0, tmax, m, gaps, 1.0 + gam)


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


def test_no_impact_within_tmax_is_wall_minus_one_at_the_end_of_the_span():
    """The documented 'none' answer: wall -1 and the phase t0 + tmax (not any negative)."""
    gam, L = 3.0, 50.0
    t0 = 0.3
    K, ok = kernel_record(wg.preset("A", drive="2:0.1:0.5"), 60.0, gam)
    fourier = K[0]
    assert ok[0]
    assert fourier[R.K_DRIVE] != DRIVE_SINE
    assert fourier[R.K_L] > 20.0
    for k in (sine_record(gam, L=L), fourier):
        z0 = position(t0, k)
        v0 = velocity(t0, k) + 6.0  # 6 g/omega faster than the bottom: flies about 12 rad
        wall, th = first_impact(t0, z0, v0, k, 2.0)
        assert (wall, th) == (-1, t0 + 2.0)
        wall, th = first_impact(t0, z0, v0, k, 40.0)  # the same flight lands
        assert wall == 0
        assert 2.0 < th - t0 < 40.0


@pytest.mark.parametrize("gam", [1.5, 5.0])
def test_dip_into_the_bottom_inside_a_convex_piece_is_an_impact(gam):
    """Launched a hair above the bottom, a little slower than it, late in a convex piece
    (z'' < -1, the bottom decelerating): the gap falls below zero and would rise above it
    again before the piece ends, so neither end of the piece shows the crossing.  The
    impact is the first root of the gap (dense sampling), at both a weak (Gamma = 1.5, the
    gap's curvature 0.2) and a strong convexity."""
    b = math.pi - math.asin(1.0 / gam)  # the piece ends where z'' = -1 again
    t0 = b - 0.2
    curv = gam * math.sin(t0) - 1.0  # the gap's second derivative, -1 - z''
    dv = 0.05 * curv  # relative speed: the minimum of the gap at 0.05 rad after the launch
    z0 = gam * math.sin(t0) + 0.5 * 0.5 * 0.05 * dv  # half of the depth the dip would reach
    v0 = gam * math.cos(t0) - dv
    gap_end = z0 - gam * math.sin(t0) - dv * 0.2 + 0.5 * curv * 0.04
    assert gap_end > 0.0  # (about) back above the bottom at the end of the piece
    wall, th = first_impact(t0, z0, v0, sine_record(gam, L=100.0), 20.0)
    assert wall == 0
    td = dense_first_crossing(t0, z0, v0, gam, 100.0, 0.2, m=2000001)
    assert td is not None
    assert th == pytest.approx(td, abs=2e-7)
    assert th - t0 < 0.05  # before the minimum of the gap
