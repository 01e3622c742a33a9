"""The original study's numbers: one complete table, each value with unit and source."""

from __future__ import annotations

import math

import pytest

import wetgranular as wg
from wetgranular.model.published import CLASS1_FREQUENCY, CLASS1_SET, PUBLISHED, published
from wetgranular.model.theory import critical_frequency, critical_gamma_tilde, lid_gamma

#: What issue 23 quotes from the study, key -> (value, unit).
EXPECTED = {
    "h/A": (3.5, "mm"),
    "h/B": (3.0, "mm"),
    "h/C": (3.5, "mm"),
    "h/D": (2.5, "mm"),
    "filling_fraction/A": (0.21, "1"),
    "filling_fraction/B": (0.18, "1"),
    "filling_fraction/C": (0.18, "1"),
    "filling_fraction/D": (0.18, "1"),
    "gamma_lid_fc/T2": (9.1, "1"),
    "gamma_lid_fc/T3": (11.5, "1"),
    "class1_low/T2": (8.2, "1"),
    "class1_high/T2": (10.2, "1"),
    "class1_low/T3": (10.8, "1"),
    "class1_high/T3": (12.8, "1"),
    "gamma_tilde_c/k2": (1.0, "1"),
    "gamma_tilde_c/k3": (1.8, "1"),
    "gamma_tilde_c_analytic/T3": (1.1, "1"),
    "gamma_tilde_c_analytic/T4": (2.0, "1"),
}


def test_table_is_complete_and_nothing_else():
    assert set(PUBLISHED) == set(EXPECTED)
    for key, (value, unit) in EXPECTED.items():
        v = published(key)
        assert v.key == key
        assert v.value == value
        assert v.unit == unit


@pytest.mark.parametrize("key", sorted(EXPECTED))
def test_every_entry_has_unit_resolution_and_source(key):
    v = PUBLISHED[key]
    assert v.unit in ("mm", "1")
    assert v.quantity.strip()
    assert len(v.source) > 30  # a sentence, not a placeholder
    assert v.resolution > 0
    # the value is written to its resolution (the rounding the report's note relies on)
    steps = v.value / v.resolution
    assert steps == pytest.approx(round(steps), abs=1e-9)


def test_unknown_key_names_the_known_ones():
    with pytest.raises(KeyError, match="class1_low/T2"):
        published("class1_low/T9")


def test_published_values_agree_with_their_own_formulas():
    """The values that follow from formulas are those formulas, rounded (set A, model.md)."""
    p = wg.preset(CLASS1_SET)
    for T in (2, 3):
        v = published(f"gamma_lid_fc/T{T}")
        fc = critical_frequency(T, p.L, p.gravity)
        g = float(lid_gamma(fc, p.L, p.n, p.gravity))
        assert g == pytest.approx(math.sqrt(math.pi**2 * T**2 + (p.n + 1) ** 2), rel=1e-12)
        assert abs(g - v.value) <= v.resolution / 2
    for T in (3, 4):
        v = published(f"gamma_tilde_c_analytic/T{T}")
        assert abs(float(critical_gamma_tilde(T)) - v.value) <= v.resolution / 2
    for s in "ABCD":
        q = wg.preset(s)
        h, phi = published(f"h/{s}"), published(f"filling_fraction/{s}")
        assert abs(q.h * 1e3 - h.value) <= h.resolution / 2 + 1e-9
        assert abs(q.filling_fraction - phi.value) <= phi.resolution / 2 + 1e-9


def test_comparison_frequency_is_documented():
    assert CLASS1_FREQUENCY == 60.0
    assert "CLASS1_FREQUENCY" in published("class1_low/T2").source
