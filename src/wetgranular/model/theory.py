"""Closed-form estimates of the single-particle bouncing model (:doc:`/guide/model`).

Plain NumPy, vectorised: every function accepts scalars or array-likes (broadcast against each
other) and returns a NumPy float (or int) for scalar input and an array otherwise.  Where an
estimate is undefined (no detachment, ``Gamma <= n + 1``) the float functions return NaN.

Conventions: ``f`` in Hz, ``L = H - h`` in m, ``g`` in m/s^2, ``gamma`` (Gamma) and ``n``
(cohesion number) dimensionless, ``T`` a (class I) periodicity in vibration periods.

Examples
--------
>>> from wetgranular.model import theory
>>> int(theory.class1_period(10.0, 5.63))
3
>>> round(float(theory.class1_band_edge(3, 5.63)), 4)
11.5232
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "departure_speed",
    "departure_phase",
    "class1_period",
    "class1_band_edge",
    "lid_gamma",
    "critical_frequency",
    "critical_gamma_tilde",
    "gamma_tilde",
]

#: Relative tolerance within which ``sqrt(Gamma^2 - (n+1)^2) / pi`` counts as an integer in
#: :func:`class1_period`, so that the period jumps exactly at :func:`class1_band_edge` despite
#: floating-point rounding (the edge itself belongs to the lower band).
PERIOD_ROUNDING_RTOL = 1e-12


def _out(x: NDArray) -> NDArray | np.floating | np.integer:
    """Return a 0-d array as a NumPy scalar, anything else unchanged."""
    return x[()] if x.ndim == 0 else x


def _departure_root(gamma: ArrayLike, n: ArrayLike) -> NDArray[np.float64]:
    """Return ``sqrt(Gamma^2 - (n+1)^2)``, NaN where ``Gamma <= n + 1``."""
    gamma = np.asarray(gamma, dtype=float)
    n1 = np.asarray(n, dtype=float) + 1.0
    with np.errstate(invalid="ignore"):
        arg = gamma**2 - n1**2
        root = np.sqrt(np.where(gamma > n1, arg, np.nan))
    return root


def departure_speed(
    f: ArrayLike, gamma: ArrayLike, n: ArrayLike, g: ArrayLike = 9.81
) -> NDArray[np.float64] | np.floating:
    """Container speed at the moment the layer leaves the bottom.

    ``v_c = (g / (2 pi f)) sqrt(Gamma^2 - (n+1)^2)``: the container velocity
    ``z0 omega cos(omega t_d)`` at the departure phase ``sin(omega t_d) = (n+1)/Gamma``.

    Parameters
    ----------
    f : array_like
        Vibration frequency (Hz), > 0.
    gamma : array_like
        Dimensionless peak acceleration Gamma = 4 pi^2 f^2 z0 / g.
    n : array_like
        Cohesion number (dimensionless, >= 0).
    g : array_like, optional
        Gravitational acceleration (m/s^2).

    Returns
    -------
    ndarray or float
        Departure speed (m/s); NaN where ``Gamma <= n + 1`` (no detachment).

    Examples
    --------
    >>> round(float(departure_speed(60.0, 10.0, 5.63)), 5)
    0.1948
    >>> departure_speed(60.0, [5.0, 10.0], 5.63).round(5)
    array([   nan, 0.1948])
    """
    f = np.asarray(f, dtype=float)
    g = np.asarray(g, dtype=float)
    return _out(g / (2.0 * np.pi * f) * _departure_root(gamma, n))


def departure_phase(gamma: ArrayLike, n: ArrayLike) -> NDArray[np.float64] | np.floating:
    """Phase of the drive at which the layer first leaves the bottom.

    ``tau_d = asin((n+1) / Gamma)``, the first phase of the cycle (container position
    ``z0 sin(tau)``) where the container acceleration falls to ``a_b = -(n+1) g``.

    Parameters
    ----------
    gamma : array_like
        Dimensionless peak acceleration Gamma.
    n : array_like
        Cohesion number (dimensionless, >= 0).

    Returns
    -------
    ndarray or float
        Departure phase in [0, pi/2] (rad); NaN where ``Gamma < n + 1``.  At ``Gamma = n + 1``
        exactly the phase is pi/2 (the layer touches the threshold but never leaves).

    Examples
    --------
    >>> round(float(departure_phase(2.0, 0.0)), 6)
    0.523599
    >>> departure_phase([0.5, 2.0], 0.0).round(6)
    array([     nan, 0.523599])
    """
    gamma = np.asarray(gamma, dtype=float)
    n1 = np.asarray(n, dtype=float) + 1.0
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(gamma >= n1, n1 / gamma, np.nan)
        return _out(np.arcsin(ratio))


def class1_period(gamma: ArrayLike, n: ArrayLike) -> NDArray[np.int64] | np.integer:
    """Class I periodicity ``T = ceil(sqrt(Gamma^2 - (n+1)^2) / pi)``, independent of f.

    With instant rupture and no lid the particle leaves the bottom with the container's
    velocity; the upper edge ``Gamma_T`` of :func:`class1_band_edge` is exact, and the stick
    periodicity equals T in the upper part of each band ``(Gamma_{T-1}, Gamma_T]`` (just above
    ``Gamma_{T-1}`` extra short hops give other periods; see :doc:`/guide/model`).  Values of
    ``sqrt(...)/pi`` within :data:`PERIOD_ROUNDING_RTOL` relative of an integer are taken as
    that integer.

    Parameters
    ----------
    gamma : array_like
        Dimensionless peak acceleration Gamma.
    n : array_like
        Cohesion number (dimensionless, >= 0).

    Returns
    -------
    ndarray of int64 or int
        Periodicity in vibration periods; **0 where Gamma <= n + 1** (no detachment), and also
        0 for NaN input.

    Examples
    --------
    >>> class1_period([1.0, 3.0, 4.0, 7.0], 0.0)
    array([0, 1, 2, 3])
    """
    x = _departure_root(gamma, n) / np.pi
    nearest = np.round(x)
    with np.errstate(invalid="ignore"):
        snap = np.abs(x - nearest) <= PERIOD_ROUNDING_RTOL * np.maximum(nearest, 1.0)
    t = np.where(snap, nearest, np.ceil(x))
    t = np.where(np.isfinite(t), t, 0.0).astype(np.int64)
    return _out(t)


def class1_band_edge(T: ArrayLike, n: ArrayLike) -> NDArray[np.float64] | np.floating:
    """Upper edge of the class I band of period T: ``Gamma_T = sqrt(pi^2 T^2 + (n+1)^2)``.

    Exact for instant rupture without a lid: leaving at the departure phase, the particle lands
    exactly one window start later after T periods.

    Parameters
    ----------
    T : array_like
        Periodicity (vibration periods, >= 0; T = 0 gives the detachment threshold n + 1).
    n : array_like
        Cohesion number (dimensionless, >= 0).

    Returns
    -------
    ndarray or float
        Gamma at the upper edge of the band (dimensionless).

    Examples
    --------
    >>> round(float(class1_band_edge(1, 0.0)), 6)
    3.296908
    >>> class1_band_edge([0, 1], 0.0).round(6)
    array([1.      , 3.296908])
    """
    T = np.asarray(T, dtype=float)
    n1 = np.asarray(n, dtype=float) + 1.0
    return _out(np.sqrt(np.pi**2 * T**2 + n1**2))


def lid_gamma(
    f: ArrayLike, L: ArrayLike, n: ArrayLike, g: ArrayLike = 9.81
) -> NDArray[np.float64] | np.floating:
    """Gamma at which the particle first reaches the lid: ``sqrt(8 pi^2 f^2 L / g + (n+1)^2)``.

    The departure speed ``v_c`` of :func:`departure_speed` lifts the particle by
    ``v_c^2 / (2 g)``; setting this equal to L gives the line (valid for ``z0 << L``).

    Parameters
    ----------
    f : array_like
        Vibration frequency (Hz).
    L : array_like
        Free height of travel L = H - h (m).
    n : array_like
        Cohesion number (dimensionless).
    g : array_like, optional
        Gravitational acceleration (m/s^2).

    Returns
    -------
    ndarray or float
        Gamma of the lid line (dimensionless); tends to ``n + 1`` as ``f -> 0``.

    Examples
    --------
    >>> round(float(lid_gamma(60.0, 7.0874e-3, 5.625)), 3)
    15.788
    """
    f = np.asarray(f, dtype=float)
    L = np.asarray(L, dtype=float)
    g = np.asarray(g, dtype=float)
    n1 = np.asarray(n, dtype=float) + 1.0
    return _out(np.sqrt(8.0 * np.pi**2 * f**2 * L / g + n1**2))


def critical_frequency(
    T: ArrayLike, L: ArrayLike, g: ArrayLike = 9.81
) -> NDArray[np.float64] | np.floating:
    """Frequency where the class II tongue of periodicity T - 1 begins: ``T sqrt(g / (8 L))``.

    Parameters
    ----------
    T : array_like
        Class I periodicity next to the tongue (vibration periods).
    L : array_like
        Free height of travel L = H - h (m).
    g : array_like, optional
        Gravitational acceleration (m/s^2).

    Returns
    -------
    ndarray or float
        Critical frequency f_c (Hz).

    Examples
    --------
    >>> round(float(critical_frequency(3, 7.0874e-3)), 3)
    39.461
    """
    T = np.asarray(T, dtype=float)
    L = np.asarray(L, dtype=float)
    g = np.asarray(g, dtype=float)
    return _out(T * np.sqrt(g / (8.0 * L)))


def critical_gamma_tilde(T: ArrayLike) -> NDArray[np.float64] | np.floating:
    """Scaling variable at the critical frequency: ``Gamma~_c = T^2 / 8``.

    Equal to ``gamma_tilde(critical_frequency(T, L), L)`` for every L: plotted against Gamma~
    the class II boundaries of different (m, H) collapse.

    Parameters
    ----------
    T : array_like
        Class I periodicity (vibration periods).

    Returns
    -------
    ndarray or float
        Gamma~_c (dimensionless).

    Examples
    --------
    >>> critical_gamma_tilde([1, 2, 4])
    array([0.125, 0.5  , 2.   ])
    """
    T = np.asarray(T, dtype=float)
    return _out(T**2 / 8.0)


def gamma_tilde(
    f: ArrayLike, L: ArrayLike, g: ArrayLike = 9.81
) -> NDArray[np.float64] | np.floating:
    """Scaling variable ``Gamma~ = f^2 L / g``.

    Parameters
    ----------
    f : array_like
        Vibration frequency (Hz).
    L : array_like
        Free height of travel L = H - h (m).
    g : array_like, optional
        Gravitational acceleration (m/s^2).

    Returns
    -------
    ndarray or float
        Gamma~ (dimensionless; Hz^2 m / (m/s^2)).

    Examples
    --------
    >>> round(float(gamma_tilde(60.0, 7.0874e-3)), 4)
    2.6009
    """
    f = np.asarray(f, dtype=float)
    L = np.asarray(L, dtype=float)
    g = np.asarray(g, dtype=float)
    return _out(f**2 * L / g)
