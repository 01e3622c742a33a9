"""The drive pushes kinks (issue 12 section 2): a term at f/k biases the k:1 medium."""

from __future__ import annotations

import math

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.patterns import PatternParams
from wetgranular.patterns._kernels import nonlinear
from wetgranular.patterns.drift import drift_curve, kink_drift_velocity
from wetgranular.patterns.link import bias_from_term, drive_bias
from wetgranular.patterns.solver import nonlinear_numpy


def test_bias_enters_kernel_and_numpy_twin_alike():
    p = PatternParams.default(2, radius="none", bias=0.3, bias_phase=0.7)
    rng = np.random.default_rng(1)
    a = (rng.normal(size=64) + 1j * rng.normal(size=64)).astype(complex)
    out = np.empty_like(a)
    h = 0.3 * np.exp(0.7j)
    nonlinear(a, out, np.ones(64), np.zeros(64, complex), p.beta, p.forcing, 2, h.real, h.imag)
    assert np.allclose(out, nonlinear_numpy(a, p), rtol=1e-12, atol=1e-12)


def test_mapping_from_the_drive_term():
    # r sin(w t/2 + phi) = Re(r exp(i (phi - pi/2)) exp(i w t / 2))
    b, ph = bias_from_term(0.2, 0.3, 2.0)
    assert b == pytest.approx(0.4)
    assert ph == pytest.approx(0.3 - math.pi / 2)
    p = wg.preset("A", drive="1/2:0.05:90deg,2:0.3:0")
    assert drive_bias(p, 2) == pytest.approx((0.05, 0.0))
    assert drive_bias(p, 3) == (0.0, 0.0)  # no term at f/3
    assert drive_bias(wg.preset("A"), 2) == (0.0, 0.0)


def test_no_field_no_drift():
    p = PatternParams.default(2, radius="none")
    assert kink_drift_velocity(p, t_end=30.0) == 0.0


def test_drift_grows_with_r_and_flips_with_phi_plus_pi():
    p = PatternParams.default(2, radius="none")
    r = np.array([0.0, 0.02, 0.05])
    v = drift_curve(p, r, phase=math.pi / 2, t_end=40.0)
    assert v[0] == 0.0
    assert 0.0 < v[1] < v[2]
    # linear response at small field: v(0.05) / v(0.02) close to 2.5
    assert v[2] / v[1] == pytest.approx(2.5, rel=0.15)
    flipped = drift_curve(p, r[1:], phase=math.pi / 2 + math.pi, t_end=40.0)
    assert np.allclose(flipped, -v[1:], rtol=1e-6, atol=1e-9)


def test_variational_medium_drift_matches_the_phi4_front_speed():
    """Real GL limit (nu = alpha = beta = 0): dA/dt = (mu + g) A + A'' - A^3 + h for real A
    near the locked axis; a small field h moves the wall at v = Delta V / int u_x^2 dx =
    2 a h / ((2 sqrt(2) / 3) a^3) = 3 h / (sqrt(2) a^2), a^2 = mu + g (the phi^4 kink)."""
    p = PatternParams.default(2, radius="none", nu=0.0, alpha=0.0, beta=0.0, forcing=0.5)
    h = 0.01
    v = kink_drift_velocity(
        PatternParams.default(
            2, radius="none", nu=0.0, alpha=0.0, beta=0.0, forcing=0.5, bias=h, bias_phase=0.0
        ),
        t_end=80.0,
    )
    a = math.sqrt(p.mu + p.forcing)
    assert v == pytest.approx(3 * h / (math.sqrt(2) * a**2), rel=0.1)
