"""The one validation layer (wetgranular.base.errors) and its users outside the CLI."""

import math

import numpy as np
import pytest

from wetgranular.base.errors import (
    InputError,
    check_choice,
    check_values,
    grid_count,
    range_text,
    to_int,
    to_number,
)


@pytest.mark.parametrize(
    "value", ["nan", float("nan"), "inf", -math.inf, "x", None, True, "1e400"]
)
def test_to_number_refuses_non_finite_and_non_numbers(value):
    with pytest.raises(InputError, match=r"^q=.* is not allowed: a finite number"):
        to_number("q", value, low=0)


def test_to_number_bounds_and_text():
    assert to_number("q", "0.5", low=0, high=1) == 0.5
    assert to_number("q", 1, low=0, high=1) == 1.0
    with pytest.raises(InputError, match="> 0 and < 1"):
        to_number("q", 1, low=0, low_open=True, high=1, high_open=True)
    with pytest.raises(InputError, match="> 0"):
        to_number("q", 0, low=0, low_open=True)


@pytest.mark.parametrize(("value", "ok"), [(3, 3), (3.0, 3), ("3", 3), ("-2", -2), ("3.0", 3)])
def test_to_int_accepts_whole_numbers(value, ok):
    assert to_int("k", value) == ok


@pytest.mark.parametrize("value", [3.5, "3.5", "nan", True, None, "three", 1e400])
def test_to_int_refuses_the_rest(value):
    with pytest.raises(InputError, match="an integer"):
        to_int("k", value)


def test_check_choice():
    assert check_choice("law", " Willett", ("willett", "instant")) == "willett"
    with pytest.raises(InputError, match="one of willett, instant"):
        check_choice("law", "quick", ("willett", "instant"))


def test_grid_count_checks_before_allocating():
    assert grid_count("f", 20, 120, 0.5) == 201
    assert grid_count("f", 1, 1, 1) == 1
    for args, words in [
        ((0, 1, 0), "step must be > 0"),
        ((0, 1, -1), "step must be > 0"),
        ((1, 0, 1), "stop must be >= start"),
        ((0, math.inf, 1), "finite"),
        ((0, 1, math.nan), "finite"),
        ((20, 120, 1e-9), "per axis"),
    ]:
        with pytest.raises(InputError, match=words):
            grid_count("f", *args)


def test_check_values_duplicates_order_and_range():
    np.testing.assert_array_equal(check_values("g", [1, 2]), [1.0, 2.0])
    with pytest.raises(InputError, match="duplicate"):
        check_values("g", [1, 1], unique=True)
    with pytest.raises(InputError, match="strictly increase"):
        check_values("g", [2, 1], increasing=True)
    with pytest.raises(InputError, match="every value"):
        check_values("g", [1, np.nan])
    with pytest.raises(InputError, match="at least 2"):
        check_values("g", [1], min_size=2)


def test_range_text_is_the_help_wording():
    assert range_text(low=1, integer=True) == "an integer >= 1"
    assert range_text(low=0, high=1, unit="s") == "a finite number >= 0 and <= 1 (s)"


def test_reference_and_formulae_raise_input_error():
    import wetgranular as wg
    from wetgranular.model import formulae, reference

    with pytest.raises(InputError, match="gamma="):
        reference.reference_periodicity(wg.preset("A"), 60.0, 1e300)
    with pytest.raises(InputError, match="rupture_distance="):
        formulae.rupture_distance("nope", 1e-12, 4e-4, 0.0)
