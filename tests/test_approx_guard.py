"""The suite-wide guard against pytest.approx on tiny SI quantities (tests/conftest.py)."""

from __future__ import annotations

import numpy as np
import pytest
from pytest import approx  # noqa: PT013 - imported by name on purpose (the guard must catch it)


def test_default_approx_would_pass_an_80_percent_error_on_a_bridge_volume():
    # the bug the guard exists for: abs=1e-12 dominates rel on a 1e-12 m^3 volume
    raw_approx = pytest.approx.__wrapped__
    assert 1.8e-12 == raw_approx(1.0e-12, rel=1e-12)


@pytest.mark.parametrize("expected", [1.3e-12, -4e-9, [1.0, 2e-7], np.array([0.0, 5e-10])])
def test_tiny_quantity_without_abs_is_refused(expected):
    with pytest.raises(AssertionError, match="abs="):
        pytest.approx(expected, rel=1e-9)
    with pytest.raises(AssertionError, match="abs="):
        approx(expected)


def test_tiny_quantity_with_explicit_abs_compares_relatively():
    assert 1.3e-12 * (1 + 1e-13) == pytest.approx(1.3e-12, rel=1e-12, abs=0)
    assert 1.8e-12 != pytest.approx(1.0e-12, rel=1e-12, abs=0)
    assert {"v": 2e-9} == approx({"v": 2e-9 * (1 + 1e-12)}, rel=1e-9, abs=0)


def test_ordinary_quantities_and_zero_are_untouched():
    assert 0.1 + 0.2 == pytest.approx(0.3)
    assert 0.0 == pytest.approx(0.0)
    assert [1e-6, 3.0] == approx([1e-6, 3.0])
    assert "text" == pytest.approx("text")
