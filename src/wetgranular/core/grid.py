"""Parallel classification of a block of (f, Gamma) points (numba prange)."""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit, pjit, prange
from .bounce import N_OBS, STUCK, UNRESOLVED, classify, classify_from_c, classify_obs_c
from .drive import head, head_row, prepare, prepare_sine
from .laws import DRIVE_SINE
from .record import K_AMP, K_DRIVE, K_GAMMA, K_KAPPA, K_L, K_SC, MAX_BREAKS

__all__ = [
    "classify_grid",
    "classify_grid_sine",
    "classify_grid_obs",
    "prepare_records",
    "prepare_records_sine",
    "prepare_records_serial",
    "point_record",
    "classify_point",
]


@pjit
def prepare_records(K):
    """Fill the derived slots of every record (row) of ``K`` in place (:func:`.drive.prepare`).

    Returns a bool array: False where the drive has more windows or convexity changes than a
    record holds (such points are reported unresolved).
    """
    m = K.shape[0]
    ok = np.ones(m, dtype=np.bool_)
    for i in prange(m):
        if K[i, K_DRIVE] == DRIVE_SINE:
            prepare_sine(K[i])
        else:
            work = np.empty(2 * MAX_BREAKS)
            ok[i] = prepare(K[i], work)
    return ok


@pjit
def prepare_records_sine(K):
    """:func:`prepare_records` for records that all have the plain sine drive.

    It compiles only the closed-form windows (:func:`.drive.prepare_sine`); every row comes
    back ``True``.
    """
    m = K.shape[0]
    ok = np.ones(m, dtype=np.bool_)
    for i in prange(m):
        prepare_sine(K[i])
    return ok


@pjit
def classify_grid(K, ok):
    """Classify points given as records.

    Parameters
    ----------
    K : 2-D float array
        One record of kernel constants per row (:mod:`~wetgranular.core.record`), prepared by
        :func:`prepare_records`.
    ok : bool array
        Rows whose record could be prepared; the others are reported unresolved.

    Returns
    -------
    state : int8 array
    stick, attractor : int32 arrays (-1 if none)
    lid : bool array
    lyap : float64 array (NaN if none)
    """
    m = K.shape[0]
    state = np.empty(m, dtype=np.int8)
    stick = np.empty(m, dtype=np.int32)
    attr = np.empty(m, dtype=np.int32)
    lid = np.empty(m, dtype=np.bool_)
    lyap = np.empty(m, dtype=np.float64)
    for i in prange(m):
        if not ok[i]:
            state[i] = UNRESOLVED
            stick[i] = -1
            attr[i] = -1
            lid[i] = False
            lyap[i] = np.nan
            continue
        if K[i, K_DRIVE] == DRIVE_SINE:  # no view of the row, no array down the kernel
            s, sp, ap, lc, ly, _, _, _ = classify_from_c(
                head_row(K, i),
                None,
                np.int64(STUCK),
                np.int64(0),
                0.0,
                0.0,
                0.0,  # no literals: one specialisation
            )
        else:
            s, sp, ap, lc, ly, _, _ = classify(K[i])
        state[i] = s
        stick[i] = sp
        attr[i] = ap
        lid[i] = lc
        lyap[i] = ly
    return state, stick, attr, lid, lyap


@pjit
def classify_grid_sine(K, ok):
    """:func:`classify_grid` for records that all have the plain sine drive.

    The same results; it compiles only the sine branch (about half the compile time of
    :func:`classify_grid`, which also holds the Fourier-drive branch: the first diagram after
    an install is that much sooner).  The caller checks that every row is a sine drive
    (``K[:, K_DRIVE] == DRIVE_SINE``); a row that is not is reported unresolved.
    """
    m = K.shape[0]
    state = np.empty(m, dtype=np.int8)
    stick = np.empty(m, dtype=np.int32)
    attr = np.empty(m, dtype=np.int32)
    lid = np.empty(m, dtype=np.bool_)
    lyap = np.empty(m, dtype=np.float64)
    for i in prange(m):
        if not ok[i] or K[i, K_DRIVE] != DRIVE_SINE:
            state[i] = UNRESOLVED
            stick[i] = -1
            attr[i] = -1
            lid[i] = False
            lyap[i] = np.nan
            continue
        s, sp, ap, lc, ly, _, _, _ = classify_from_c(
            head_row(K, i), None, np.int64(STUCK), np.int64(0), 0.0, 0.0, 0.0
        )
        state[i] = s
        stick[i] = sp
        attr[i] = ap
        lid[i] = lc
        lyap[i] = ly
    return state, stick, attr, lid, lyap


@pjit
def classify_grid_obs(K, ok):
    """:func:`classify_grid` and the observables of every point, from one simulation each.

    The observables are accumulated inside the classifier's event loop
    (:func:`.bounce.classify_obs_c`); the five classification arrays are those of
    :func:`classify_grid` (the same operations).  ``K`` may hold only the scalar slots
    (``N_HEAD`` columns) when every row is a sine drive.

    Returns
    -------
    state, stick, attractor, lid, lyap
        As :func:`classify_grid`.
    obs : float64 array (m, N_OBS)
        The observables (``core.orbits.OBS_NAMES``, dimensionless); NaN rows where the
        record could not be prepared.
    """
    m = K.shape[0]
    state = np.empty(m, dtype=np.int8)
    stick = np.empty(m, dtype=np.int32)
    attr = np.empty(m, dtype=np.int32)
    lid = np.empty(m, dtype=np.bool_)
    lyap = np.empty(m, dtype=np.float64)
    obs = np.full((m, N_OBS), np.nan)
    for i in prange(m):
        if not ok[i]:
            state[i] = UNRESOLVED
            stick[i] = -1
            attr[i] = -1
            lid[i] = False
            lyap[i] = np.nan
            continue
        if K[i, K_DRIVE] == DRIVE_SINE:
            s, sp, ap, lc, ly, _, _, _ = classify_obs_c(
                head_row(K, i), None, np.int64(STUCK), np.int64(0), 0.0, 0.0, 0.0, obs[i]
            )
        else:
            s, sp, ap, lc, ly, _, _, _ = classify_obs_c(
                head(K[i]), K[i], np.int64(STUCK), np.int64(0), 0.0, 0.0, 0.0, obs[i]
            )
        state[i] = s
        stick[i] = sp
        attr[i] = ap
        lid[i] = lc
        lyap[i] = ly
    return state, stick, attr, lid, lyap, obs


@jit
def prepare_records_serial(K):
    """:func:`prepare_records` on one thread, for a few records (a point, a click).

    No parallel region is entered: under the TBB threading layer the parallel version's cost
    per call grew within a process (180 -> 900 us over 6000 single-point calls).
    """
    m = K.shape[0]
    ok = np.ones(m, dtype=np.bool_)
    work = np.empty(2 * MAX_BREAKS)
    for i in range(m):
        if K[i, K_DRIVE] == DRIVE_SINE:
            prepare_sine(K[i])
        else:
            ok[i] = prepare(K[i], work)
    return ok


@jit
def point_record(T, f, gamma, amp, g):
    """The prepared record of one point from a template ``T`` of its parameter set.

    ``T`` holds every slot that does not depend on the point, with ``K_L`` and ``K_SC`` in
    metres (L, s_c) and ``K_KAPPA`` = sqrt(r / V_b); ``f`` (Hz), ``gamma``, the fundamental's
    amplitude ``amp`` and gravity ``g`` (m/s^2) fill the rest with the same floating-point
    operations as ``wetgranular.model.record.kernel_record`` (bit-identical records).
    Returns (record, ok).
    """
    k = T.copy()
    w = 2.0 * math.pi * f
    omega2 = w * w
    k[K_GAMMA] = gamma
    k[K_AMP] = amp
    k[K_L] = T[K_L] * omega2 / g
    k[K_SC] = T[K_SC] * omega2 / g
    k[K_KAPPA] = 0.5 * (g / omega2) * T[K_KAPPA]
    ok = True
    if k[K_DRIVE] == DRIVE_SINE:
        prepare_sine(k)
    else:
        ok = prepare(k, np.empty(2 * MAX_BREAKS))
    return k, ok


@jit
def classify_point(T, f, gamma, amp, g):
    """:func:`.bounce.classify` of the point ``(f, gamma)`` of template ``T``.

    The record comes from :func:`point_record`; an unpreparable drive is unresolved
    (reason 2).
    """
    k, ok = point_record(T, f, gamma, amp, g)
    if not ok:
        return UNRESOLVED, -1, -1, False, math.nan, 0.0, 2
    return classify(k)
