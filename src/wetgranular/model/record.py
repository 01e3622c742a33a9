"""Fill the kernel's record of constants (:mod:`wetgranular.core.record`) from a parameter set.

The one place where the dimensional parameters become the kernel's dimensionless record:
phase tau = omega t with omega = 2 pi f of the fundamental, lengths in g / omega^2.  Private:
the public wrappers in :mod:`wetgranular.model.point` and :mod:`wetgranular.sweep` call it.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from ..core import record as R
from ..core.laws import BRIDGE_LAWS, DRIVE_FOURIER, DRIVE_SINE
from .params import Params

__all__ = ["kernel_record", "drive_shape", "peak_factor", "drive_position", "sine_record"]

TWO_PI = 2.0 * math.pi
#: Fewer points than this are prepared on one thread (no parallel region per call).
SERIAL_BELOW = 256


def drive_shape(
    params: Params, *, force_fourier: bool = False
) -> tuple[int, float, tuple[tuple[float, float, float], ...]]:
    """Drive code, period (rad of the fundamental) and extra terms (q, r, phi) of ``params``.

    Terms with r = 0 are dropped; a drive without terms is the sine (code 0) unless
    ``force_fourier`` (tests: the general path must reproduce the sine).
    """
    terms = tuple((float(q), float(r), float(ph)) for q, r, ph in params.drive_terms if r > 0.0)
    if not terms and not force_fourier:
        return DRIVE_SINE, TWO_PI, ()
    return DRIVE_FOURIER, TWO_PI * params.drive_period, terms


def peak_factor(params: Params) -> float:
    """Max over a drive period of ``|sin(tau) + sum r_j q_j^2 sin(q_j tau + phi_j)|`` (1: sine).

    Gamma (the peak acceleration) = peak_factor x Gamma_fundamental.
    """
    code, period, terms = drive_shape(params)
    if code == DRIVE_SINE:
        return 1.0
    return _peak(period, terms)


@functools.lru_cache(maxsize=256)
def _peak(period: float, terms: tuple) -> float:
    """Peak of |sin(tau) + sum r q^2 sin(q tau + phi)| over a period (sampled, then refined)."""
    from scipy.optimize import minimize_scalar

    tau = np.linspace(0.0, period, 20001)
    a = np.sin(tau)
    for q, r, ph in terms:
        a = a + r * q * q * np.sin(q * tau + ph)
    i = int(np.argmax(np.abs(a)))
    h = period / 20000

    def neg(t: float) -> float:
        v = math.sin(t) + sum(r * q * q * math.sin(q * t + ph) for q, r, ph in terms)
        return -abs(v)

    res = minimize_scalar(
        neg, bounds=(tau[i] - h, tau[i] + h), method="bounded", options={"xatol": 1e-12}
    )
    return max(float(abs(a[i])), -float(res.fun))


def fourier_record(
    amp: float,
    terms: Any,
    *,
    gamma: float | None = None,
    **slots: Any,
) -> np.ndarray:
    """A prepared record of the drive z = amp [sin tau + sum r_j sin(q_j tau + phi_j)].

    For tests and notebooks, beside :func:`wetgranular.model.record.sine_record`; parameter
    sets get their records from :func:`kernel_record`.

    Parameters
    ----------
    amp : float
        Amplitude of the fundamental term, z0 omega^2 / g (dimensionless).
    terms : sequence of (q, r, phi)
        At most MAX_TERMS extra terms: q a positive rational (int, :class:`fractions.Fraction`
        or a float equal to one, in units of the fundamental), r the amplitude relative to
        ``amp``, phi the phase (rad).
    gamma : float, optional
        Slot K_GAMMA, the peak ``abs(z'')`` over a period (units of g); default: ``amp``
        times the drive's peak factor (as :func:`kernel_record` computes it).
    **slots
        The other slots, as the keywords of ``sine_record`` (n, L, sc, kappa, rtol, rectol,
        cap, bridge).

    Returns
    -------
    numpy.ndarray
        The record, shape (NK,), with its windows and convexity changes prepared.

    Raises
    ------
    ValueError
        More terms than MAX_TERMS, or more windows or convexity changes than the record holds.
    """
    from fractions import Fraction

    from ..core.drive import prepare

    if len(terms) > R.MAX_TERMS:
        raise ValueError(f"terms: {len(terms)} given, at most {R.MAX_TERMS} allowed")
    floats = tuple((float(q), float(r), float(ph)) for q, r, ph in terms)
    den = 1
    for q, _, _ in terms:
        den = math.lcm(den, Fraction(q).limit_denominator(1000).denominator)
    k = sine_record(amp, **slots)
    k[R.K_DRIVE] = DRIVE_FOURIER
    k[R.K_PERIOD] = TWO_PI * den
    k[R.K_NTERMS] = len(floats)
    for j, term in enumerate(floats):
        k[R.K_TERMS + 3 * j : R.K_TERMS + 3 * j + 3] = term
    k[R.K_GAMMA] = abs(amp) * _peak(k[R.K_PERIOD], floats) if gamma is None else gamma
    if not prepare(k, np.empty(2 * R.MAX_BREAKS)):
        raise ValueError("terms: more windows or convexity changes than a record holds")
    return k


def kernel_record(
    params: Params, f: Any, gamma: Any, *, force_fourier: bool = False, head_only: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Records of kernel constants for flat arrays of points.

    Parameters
    ----------
    params : Params
        Parameter set.
    f, gamma : array_like
        Frequencies of the fundamental (Hz) and peak accelerations Gamma (``max |z''| / g`` over
        a drive period) of the points, broadcast to equal length.

    force_fourier : bool
        Use the general (Fourier) drive code even for a pure sine (tests).
    head_only : bool
        For a pure sine, return only the scalar slots (shape (m, N_HEAD)): everything
        :func:`wetgranular.core.grid.classify_grid` reads of a sine record (its derived slots
        are scalar slots too), at 160 instead of 1096 bytes per point.  Other drives and
        other kernels need the whole record; the flag is ignored for them.

    Returns
    -------
    K : ndarray, shape (m, NK)
        One prepared record per point (C-contiguous float64).
    ok : ndarray of bool, shape (m,)
        False where the drive has more release windows or convexity changes per period than a
        record holds (such points are reported unresolved).
    """
    from ..core.grid import prepare_records, prepare_records_sine

    f_arr, g_arr = np.broadcast_arrays(
        np.asarray(f, dtype=float).ravel(), np.asarray(gamma, dtype=float).ravel()
    )
    m = f_arr.size
    g = params.gravity
    omega2 = (TWO_PI * f_arr) ** 2
    r = params.bead_diameter / 2.0
    code, period, terms = drive_shape(params, force_fourier=force_fourier)
    if head_only and code == DRIVE_SINE:
        return _sine_heads(params, f_arr, g_arr, omega2, r, g, m)
    # the scalar slots are filled slot by slot in a (N_HEAD, m) array (contiguous writes),
    # then copied into the records row by row
    H = np.zeros((R.N_HEAD, m))
    H[R.K_GAMMA] = g_arr
    H[R.K_N] = float(params.n)
    H[R.K_L] = params.L * omega2 / g
    H[R.K_SC] = params.s_c * omega2 / g
    H[R.K_KAPPA] = 0.5 * (g / omega2) * math.sqrt(r / params.V_b)
    H[R.K_RTOL] = float(params.rupture_rtol)
    H[R.K_RECTOL] = float(params.recurrence_tol)
    H[R.K_CAP] = float(params.cycle_cap)
    H[R.K_BRIDGE] = float(BRIDGE_LAWS[params.rupture].code)
    H[R.K_DRIVE] = float(code)
    H[R.K_PERIOD] = period
    H[R.K_REST_B], H[R.K_REST_L] = params.restitutions
    if code == DRIVE_SINE:
        H[R.K_AMP] = g_arr
    else:
        H[R.K_AMP] = g_arr / _peak(period, terms)
        H[R.K_NTERMS] = float(len(terms))
    K = np.zeros((m, R.NK))
    K[:, : R.N_HEAD] = H.T
    if code != DRIVE_SINE:
        for j, (q, rr, ph) in enumerate(terms):
            K[:, R.K_TERMS + 3 * j] = q
            K[:, R.K_TERMS + 3 * j + 1] = rr
            K[:, R.K_TERMS + 3 * j + 2] = ph
    if m < SERIAL_BELOW:  # a point or a click: no parallel region (see prepare_records_serial)
        return K, _prepare_few(K, code == DRIVE_SINE)
    if code == DRIVE_SINE:  # closed-form windows: cheaper than finding the distinct Gammas
        return K, prepare_records_sine(K)  # compiles only the sine branch
    # windows and convexity changes depend on Gamma (and the drive shape and n) only, not on
    # f: prepare one record per distinct Gamma and copy its derived slots (a diagram has as
    # many distinct Gammas as rows of its Gamma axis)
    uniq, inverse = np.unique(g_arr, return_inverse=True)
    if uniq.size < m:
        first = np.zeros(uniq.size, dtype=np.int64)
        first[inverse[::-1]] = np.arange(m)[::-1]
        Ku = np.ascontiguousarray(K[first])
        ok_u = prepare_records(Ku)
        K[:, R.K_NWIN_B :] = Ku[inverse, R.K_NWIN_B :]
        return K, ok_u[inverse]
    return K, prepare_records(K)


def _prepare_few(K: np.ndarray, sine: bool) -> np.ndarray:
    """Prepare a few records on one thread (no parallel region); returns ``ok``.

    Sine records row by row with :func:`wetgranular.core.drive.prepare_sine` (the same
    closed forms as :func:`wetgranular.core.grid.prepare_records_serial`, which also compiles
    the Fourier windows' root finding: a few seconds of the first call after an install).
    """
    if not sine:
        from ..core.grid import prepare_records_serial

        return prepare_records_serial(K)
    from ..core.drive import prepare_sine

    for row in K:
        prepare_sine(row)
    return np.ones(K.shape[0], dtype=bool)


def _sine_heads(params, f_arr, g_arr, omega2, r, g, m):
    """The scalar slots of sine records, (m, N_HEAD), filled and prepared in place.

    The same values as the first N_HEAD columns of :func:`kernel_record`'s records (the same
    floating-point expressions), without the (N_HEAD, m) staging array.
    """
    K = np.zeros((m, R.N_HEAD))
    K[:, R.K_GAMMA] = g_arr
    K[:, R.K_N] = float(params.n)
    K[:, R.K_L] = params.L * omega2 / g
    K[:, R.K_SC] = params.s_c * omega2 / g
    K[:, R.K_KAPPA] = 0.5 * (g / omega2) * math.sqrt(r / params.V_b)
    K[:, R.K_RTOL] = float(params.rupture_rtol)
    K[:, R.K_RECTOL] = float(params.recurrence_tol)
    K[:, R.K_CAP] = float(params.cycle_cap)
    K[:, R.K_BRIDGE] = float(BRIDGE_LAWS[params.rupture].code)
    K[:, R.K_DRIVE] = float(DRIVE_SINE)
    K[:, R.K_PERIOD] = TWO_PI
    K[:, R.K_AMP] = g_arr
    K[:, R.K_REST_B], K[:, R.K_REST_L] = params.restitutions
    if m < SERIAL_BELOW:
        return K, _prepare_few(K, True)
    from ..core.grid import prepare_records_sine

    return K, prepare_records_sine(K)  # compiles only the sine branch


def drive_position(k: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Bottom position (g / omega^2) of record ``k`` at phases ``tau``.

    The vectorised twin of :func:`wetgranular.core.drive.position`.
    """
    tau = np.asarray(tau, dtype=float)
    if int(k[R.K_DRIVE]) == DRIVE_SINE:
        return k[R.K_AMP] * np.sin(tau)
    z = np.sin(tau)
    for j in range(int(k[R.K_NTERMS])):
        q, rr, ph = k[R.K_TERMS + 3 * j : R.K_TERMS + 3 * j + 3]
        z = z + rr * np.sin(q * tau + ph)
    return k[R.K_AMP] * z


def sine_record(
    gamma: float,
    *,
    n: float = 0.0,
    L: float = 1e9,
    sc: float = 0.0,
    kappa: float = 0.0,
    rtol: float = 1e-8,
    rectol: float = 1e-7,
    cap: float = 400.0,
    bridge: int = 0,
    restitution: float = 0.0,
    restitution_lid: float | None = None,
):
    """A record for the sine drive from dimensionless scalars (tests, reference, notebooks).

    Parameters are the slots of the same names (see the module docstring); ``bridge`` is the
    code of :mod:`wetgranular.core.bridge` (0 Willett, 1 instant); ``restitution`` the
    coefficient of restitution at the bottom and, unless ``restitution_lid``, at the lid.
    """
    import math

    import numpy as np

    from ..core.drive import prepare  # numba, on first use only
    from ..core.record import (
        K_AMP,
        K_BRIDGE,
        K_CAP,
        K_DRIVE,
        K_GAMMA,
        K_KAPPA,
        K_L,
        K_N,
        K_PERIOD,
        K_RECTOL,
        K_RTOL,
        K_SC,
        MAX_BREAKS,
        NK,
    )

    k = np.zeros(NK)
    k[K_GAMMA] = gamma
    k[K_AMP] = gamma
    k[K_N] = n
    k[K_L] = L
    k[K_SC] = sc
    k[K_KAPPA] = kappa
    k[K_RTOL] = rtol
    k[K_RECTOL] = rectol
    k[K_CAP] = cap
    k[K_BRIDGE] = bridge
    k[K_DRIVE] = 0.0
    k[K_PERIOD] = 2.0 * math.pi
    k[R.K_REST_B] = restitution
    k[R.K_REST_L] = restitution if restitution_lid is None else restitution_lid
    prepare(k, np.empty(2 * MAX_BREAKS))
    return k


#: Attribute under which a parameter set keeps its point template (see point_template).
_TEMPLATE_ATTR = "_wg_point_template"


def point_template(params: Params) -> tuple[np.ndarray, float, float]:
    """The record template of a parameter set for single points, computed once per set.

    Returns ``(T, peak, g)``: the record with every slot that does not depend on the point
    (``K_L`` and ``K_SC`` in metres, ``K_KAPPA`` = sqrt(r / V_b), for
    :func:`wetgranular.core.grid.point_record`), the drive's peak factor and gravity (m/s^2).
    Kept on the (frozen) parameter set itself, so that a loop over points of one set pays
    for it once.
    """
    cached = params.__dict__.get(_TEMPLATE_ATTR)
    if cached is not None:
        return cached
    code, period, terms = drive_shape(params)
    T = np.zeros(R.NK)
    T[R.K_N] = float(params.n)
    T[R.K_L] = params.L
    T[R.K_SC] = params.s_c
    T[R.K_KAPPA] = math.sqrt(params.bead_diameter / 2.0 / params.V_b)
    T[R.K_RTOL] = float(params.rupture_rtol)
    T[R.K_RECTOL] = float(params.recurrence_tol)
    T[R.K_CAP] = float(params.cycle_cap)
    T[R.K_BRIDGE] = float(BRIDGE_LAWS[params.rupture].code)
    T[R.K_DRIVE] = float(code)
    T[R.K_PERIOD] = period
    T[R.K_REST_B], T[R.K_REST_L] = params.restitutions
    peak = 1.0
    if code != DRIVE_SINE:
        peak = _peak(period, terms)
        T[R.K_NTERMS] = float(len(terms))
        for j, (q, rr, ph) in enumerate(terms):
            T[R.K_TERMS + 3 * j] = q
            T[R.K_TERMS + 3 * j + 1] = rr
            T[R.K_TERMS + 3 * j + 2] = ph
    out = (T, peak, float(params.gravity))
    object.__setattr__(params, _TEMPLATE_ATTR, out)
    return out
