"""Parallel classification of a block of (f, Gamma) points (numba prange)."""

from __future__ import annotations

import numpy as np

from ._jit import pjit, prange
from .bounce import STUCK, UNRESOLVED, classify, classify_from_c
from .drive import head_row, prepare, prepare_sine
from .laws import DRIVE_SINE
from .record import K_DRIVE, MAX_BREAKS

__all__ = ["classify_grid", "classify_grid_sine", "prepare_records", "prepare_records_sine"]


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
        One record of kernel constants per row (:mod:`.record`), prepared by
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
