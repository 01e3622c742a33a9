"""Parallel classification of a block of (f, Gamma) points (numba prange)."""

from __future__ import annotations

import numpy as np
from numba import prange

from ._jit import pjit
from .bounce import classify

__all__ = ["classify_grid"]


@pjit
def classify_grid(gam, n, L, sc, kappa, instant, rtol, cap, rectol):
    """Classify points given as flat arrays.

    Parameters
    ----------
    gam, L, sc, kappa : float arrays of equal length
        Per point: Gamma and the frequency-dependent dimensionless lengths (see
        :func:`wetgranular.core.bounce.classify`).
    n : float
        Cohesion number.
    instant : bool
        Instant rupture.
    rtol, cap, rectol
        As in :func:`~wetgranular.core.bounce.classify`.

    Returns
    -------
    state : int8 array
    stick, attractor : int32 arrays (-1 if none)
    lid : bool array
    lyap : float64 array (NaN if none)
    """
    m = gam.shape[0]
    state = np.empty(m, dtype=np.int8)
    stick = np.empty(m, dtype=np.int32)
    attr = np.empty(m, dtype=np.int32)
    lid = np.empty(m, dtype=np.bool_)
    lyap = np.empty(m, dtype=np.float64)
    for i in prange(m):
        s, sp, ap, lc, ly, _ = classify(
            gam[i], n, L[i], sc[i], kappa[i], instant, rtol, cap, rectol
        )
        state[i] = s
        stick[i] = sp
        attr[i] = ap
        lid[i] = lc
        lyap[i] = ly
    return state, stick, attr, lid, lyap
