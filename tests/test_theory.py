"""Tests of the closed-form estimates (model.md section 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wetgranular.model import theory

G = 9.81
N_A = 5.625479766159749  # preset A cohesion number
L_A = 7.087400670042153e-3  # preset A free height H - h (m)


def test_departure_speed_value():
    f, gamma, n = 60.0, 10.0, N_A
    expected = G / (2 * math.pi * f) * math.sqrt(gamma**2 - (n + 1) ** 2)
    assert theory.departure_speed(f, gamma, n) == pytest.approx(expected, rel=1e-14)


def test_departure_speed_nan_without_detachment():
    out = theory.departure_speed(60.0, [0.0, N_A + 1.0, N_A + 0.5], N_A)
    assert np.all(np.isnan(out))


def test_departure_phase_value_and_nan():
    assert theory.departure_phase(2.0, 0.0) == pytest.approx(math.pi / 6, rel=1e-14)
    assert theory.departure_phase(1.0, 0.0) == pytest.approx(math.pi / 2)
    assert np.isnan(theory.departure_phase(0.5, 0.0))


def test_departure_phase_is_where_acceleration_reaches_threshold():
    gamma = np.linspace(7.0, 30.0, 17)
    tau = theory.departure_phase(gamma, N_A)
    np.testing.assert_allclose(gamma * np.sin(tau), N_A + 1.0, rtol=1e-14)


def test_class1_period_values():
    # n = 0: edges at sqrt(pi^2 T^2 + 1) = 3.2969, 6.3623, 9.4777
    out = theory.class1_period([0.0, 1.0, 1.01, 3.29, 3.30, 6.36, 6.37, 9.47], 0.0)
    np.testing.assert_array_equal(out, [0, 0, 1, 1, 2, 2, 3, 3])
    assert out.dtype == np.int64


def test_class1_period_scalar_returns_scalar():
    out = theory.class1_period(10.0, N_A)
    assert np.ndim(out) == 0
    assert int(out) == math.ceil(math.sqrt(100.0 - (N_A + 1) ** 2) / math.pi)


@pytest.mark.parametrize("n", [0.0, 1.0, N_A, 12.3])
@pytest.mark.parametrize("T", [1, 2, 3, 5, 8, 13])
def test_class1_period_jumps_exactly_at_band_edge(T, n):
    edge = theory.class1_band_edge(T, n)
    assert theory.class1_period(edge, n) == T
    assert theory.class1_period(edge * (1 - 1e-11), n) == T
    assert theory.class1_period(edge * (1 + 1e-11), n) == T + 1


@given(
    T=st.integers(min_value=1, max_value=60),
    n=st.floats(min_value=0.0, max_value=50.0, allow_nan=False),
)
def test_band_edge_identity_property(T, n):
    edge = theory.class1_band_edge(T, n)
    assert theory.class1_period(np.nextafter(edge, 0.0) * (1 - 1e-11), n) == T
    assert theory.class1_period(edge * (1 + 1e-11), n) == T + 1


def test_band_edge_zero_is_detachment_threshold():
    assert theory.class1_band_edge(0, N_A) == pytest.approx(N_A + 1.0, rel=1e-15)


def test_lid_gamma_value_and_small_f_limit():
    f = 60.0
    expected = math.sqrt(8 * math.pi**2 * f**2 * L_A / G + (N_A + 1) ** 2)
    assert theory.lid_gamma(f, L_A, N_A) == pytest.approx(expected, rel=1e-14)
    small = theory.lid_gamma(np.array([1e-3, 1e-6, 0.0]), L_A, N_A)
    np.testing.assert_allclose(small, N_A + 1.0, rtol=1e-6)
    assert small[-1] == N_A + 1.0


def test_lid_gamma_equals_departure_speed_lift():
    # at Gamma_lid the ballistic lift v_c^2 / (2 g) is exactly L
    f = np.array([20.0, 60.0, 120.0])
    gamma = theory.lid_gamma(f, L_A, N_A)
    v = theory.departure_speed(f, gamma, N_A)
    np.testing.assert_allclose(v**2 / (2 * G), L_A, rtol=1e-12)


def test_critical_frequency_and_gamma_tilde_collapse():
    T = np.arange(1, 9)
    for L in (L_A, 5e-3, 9.5e-3):
        fc = theory.critical_frequency(T, L)
        np.testing.assert_allclose(
            theory.gamma_tilde(fc, L), theory.critical_gamma_tilde(T), rtol=1e-14
        )


def test_gamma_tilde_value_and_custom_gravity():
    assert theory.gamma_tilde(60.0, L_A) == pytest.approx(3600 * L_A / G, rel=1e-15)
    assert theory.gamma_tilde(60.0, L_A, g=1.62) == pytest.approx(3600 * L_A / 1.62, rel=1e-15)


def test_vectorisation_broadcasts():
    f = np.linspace(20.0, 120.0, 5)[:, None]
    gamma = np.linspace(6.0, 30.0, 7)[None, :]
    v = theory.departure_speed(f, gamma, N_A)
    assert v.shape == (5, 7)
    assert theory.class1_period(gamma, N_A).shape == (1, 7)
    assert theory.lid_gamma(f, L_A, N_A).shape == (5, 1)
    n = np.array([0.0, 1.0, N_A])
    assert theory.class1_band_edge(np.arange(4)[:, None], n).shape == (4, 3)
    assert theory.departure_phase(gamma, n[:, None]).shape == (3, 7)


def test_scalar_inputs_give_scalars():
    for value in (
        theory.departure_speed(60.0, 10.0, N_A),
        theory.departure_phase(10.0, N_A),
        theory.class1_band_edge(2, N_A),
        theory.lid_gamma(60.0, L_A, N_A),
        theory.critical_frequency(2, L_A),
        theory.critical_gamma_tilde(2),
        theory.gamma_tilde(60.0, L_A),
    ):
        assert np.ndim(value) == 0
        assert isinstance(value, np.floating)


def test_class1_period_nan_input_gives_zero():
    np.testing.assert_array_equal(theory.class1_period([np.nan, 10.0], N_A), [0, 3])


@settings(max_examples=200, deadline=None)
@given(
    T=st.integers(min_value=1, max_value=10**6),
    n=st.floats(min_value=0.0, max_value=50.0, allow_nan=False),
)
def test_band_edge_belongs_to_its_band_for_large_periods(T, n):
    """Rounding of sqrt(Gamma_T^2 - (n+1)^2) / pi grows like T * eps: the integer snap
    tolerance must be relative (PERIOD_ROUNDING_RTOL * T), not absolute."""
    assert theory.class1_period(theory.class1_band_edge(T, n), n) == T
    assert theory.class1_period(theory.class1_band_edge(T, n) * (1 + 1e-9), n) == T + 1


def test_scalars_in_scalars_out_arrays_keep_their_shape():
    """Every formula returns a NumPy scalar for scalar input (not a 0-d array) and an array
    of the input's shape for array input."""
    scalar_calls = [
        theory.departure_speed(60.0, 5.0, 0.5),
        theory.departure_phase(5.0, 0.5),
        theory.class1_period(5.0, 0.5),
        theory.class1_band_edge(2, 0.5),
        theory.lid_gamma(60.0, 7e-3, 0.5),
        theory.critical_frequency(3, 7e-3),
        theory.critical_gamma_tilde(3),
        theory.gamma_tilde(60.0, 7e-3),
    ]
    for value in scalar_calls:
        assert isinstance(value, np.generic), type(value)
    g = np.array([[5.0, 6.0, 7.0]])
    assert theory.class1_period(g, 0.5).shape == (1, 3)
    assert theory.departure_speed(60.0, g, 0.5).shape == (1, 3)
