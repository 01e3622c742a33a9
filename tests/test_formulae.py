"""Liquid-bridge formulae: dimensions (pint), published values, agreement with the kernel."""

import math

import pint
import pytest

from wetgranular.core.bridge import rupture_acc
from wetgranular.model.formulae import rupture_distance, willett_force_factor
from wetgranular.model.record import sine_record

ureg = pint.UnitRegistry()


@pytest.mark.parametrize("law", ["willett", "lian"])
def test_rupture_distance_is_a_length(law):
    sc = rupture_distance(law, 1.3e-12 * ureg.m**3, 0.39 * ureg.mm, 0.0)
    assert sc.check("[length]")


def test_force_factor_is_dimensionless_and_one_at_contact():
    phi = willett_force_factor(50 * ureg.um, 1.3e-12 * ureg.m**3, 0.39 * ureg.mm)
    assert phi.check("[]")
    assert willett_force_factor(0.0, 1.3e-12, 0.39e-3) == 1.0


def test_willett_2000_values():
    # S = (s/2) sqrt(r/V_b) = 1 -> phi = 1/(1 + 2.1 + 10)
    V_b, r = 1e-12, 1e-3
    s = 2.0 / math.sqrt(r / V_b)
    assert willett_force_factor(s, V_b, r) == pytest.approx(1 / 13.1)
    # Lian (1993): s_c = (1 + theta/2) V_b^(1/3)
    assert rupture_distance("lian", V_b, r, 0.2) == pytest.approx(1.1 * 1e-4)


def test_kernel_force_law_matches_formula():
    V_b, r, unit = 1.3e-12, 0.39e-3, 7e-5  # unit: g / omega^2 (m)
    kappa = 0.5 * unit * math.sqrt(r / V_b)
    gam, n, tau = 12.0, 5.6, 0.7
    for s in (0.0, 0.3, 1.0, 2.5):
        base = gam * math.sin(tau) - 1.0
        phi = (base - rupture_acc(tau, s, 1.0, sine_record(gam, n=n, kappa=kappa))) / n
        assert phi == pytest.approx(willett_force_factor(s * unit, V_b, r), rel=1e-12)
