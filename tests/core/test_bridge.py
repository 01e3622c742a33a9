"""core/bridge.py: the kernel's bridge force against the registry's SI formula and model.md.

Willett et al. (2000): phi(s) = 1 / (1 + 2.1 S + 10 S^2), S = (s / 2) sqrt(r / V_b); the
kernel works with the dimensionless gap s omega^2 / g and kappa = (g / omega^2) sqrt(r / V_b)
/ 2, so that S = kappa s.  The rupture gap obeys s'' = sig (-1 - z''(tau)) - n phi(s).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from wetgranular.core import bridge as Bd
from wetgranular.core import record as R
from wetgranular.core.drive import acceleration, head
from wetgranular.core.laws import BRIDGE_LAWS, DRIVE_SINE
from wetgranular.model.record import fourier_record, sine_record

G = 9.81


@pytest.mark.parametrize("f", [20.0, 60.0, 150.0])
def test_kernel_force_factor_is_the_si_formula(f):
    """Same phi from the kernel (dimensionless) and from laws.willett_force_factor_si (SI)."""
    rng = np.random.default_rng(int(f))
    w2 = (2 * math.pi * f) ** 2
    for _ in range(50):
        r = rng.uniform(0.2e-3, 2e-3)  # bead radius (m)
        V_b = rng.uniform(1e-13, 1e-10)  # bridge volume (m^3)
        s_si = rng.uniform(0.0, 3e-4)  # gap (m)
        kappa = 0.5 * (G / w2) * math.sqrt(r / V_b)
        k = sine_record(10.0, n=2.0, kappa=kappa, bridge=BRIDGE_LAWS["willett"].code)
        want = BRIDGE_LAWS["willett"].si_formula(s_si, V_b, r)
        got = Bd.force_factor(s_si * w2 / G, k)
        assert got == pytest.approx(want, rel=1e-13, abs=0)
        assert Bd.pull(s_si * w2 / G, k) == pytest.approx(2.0 * want, rel=1e-13, abs=0)


def test_willett_values_at_and_away_from_contact():
    k = sine_record(10.0, n=3.0, kappa=2.0, bridge=Bd.BRIDGE_WILLETT)
    assert Bd.force_factor(0.0, k) == 1.0
    assert Bd.pull(0.0, k) == 3.0
    # S = kappa s = 1: phi = 1 / 13.1
    assert Bd.force_factor(0.5, k) == pytest.approx(1.0 / 13.1, rel=1e-15)
    assert Bd.pull(0.5, k) == pytest.approx(3.0 / 13.1, rel=1e-15)
    # inside the wall (rounding of a gap a hair below 0) the bridge is at contact strength
    assert Bd.force_factor(-1e-3, k) == 1.0
    assert Bd.pull(-1e-3, k) == 3.0


def test_instant_law_has_no_force_and_is_not_integrated():
    k = sine_record(10.0, n=3.0, kappa=2.0, bridge=Bd.BRIDGE_INSTANT)
    assert Bd.force_factor(0.1, k) == 0.0
    assert Bd.pull(0.1, k) == 0.0
    assert not Bd.integrates(k)
    assert Bd.integrates(sine_record(10.0, n=3.0, kappa=2.0, bridge=Bd.BRIDGE_WILLETT))
    assert not Bd.integrates(sine_record(10.0, n=0.0, kappa=2.0, bridge=Bd.BRIDGE_WILLETT))
    for name, law in BRIDGE_LAWS.items():
        assert law.integrates == bool(Bd.integrates(sine_record(5.0, n=1.0, bridge=law.code)))
        assert name in ("willett", "instant")


@pytest.mark.parametrize(
    "k",
    [
        sine_record(8.0, n=2.5, kappa=0.7),
        fourier_record(6.0, [(2, 0.3, 0.4)], n=2.5, kappa=0.7),
    ],
    ids=["sine", "fourier"],
)
@pytest.mark.parametrize("sig", [1.0, -1.0])
def test_rupture_acceleration_is_the_gap_equation(k, sig):
    rng = np.random.default_rng(4)
    for tau, s in zip(rng.uniform(0, 12, 40), rng.uniform(-0.01, 2.0, 40), strict=True):
        S = max(0.7 * s, 0.0)
        want = sig * (-1.0 - acceleration(tau, k)) - 2.5 / (1.0 + 2.1 * S + 10.0 * S * S)
        assert Bd.rupture_acc(tau, s, sig, k) == pytest.approx(want, rel=1e-13, abs=1e-13)
        kt = None if k[R.K_DRIVE] == DRIVE_SINE else k  # the sine passes no record
        got = Bd.rupture_acc_c(tau, s, sig, Bd.unpack(head(k)), kt)
        assert got == pytest.approx(want, rel=1e-13, abs=1e-13)
