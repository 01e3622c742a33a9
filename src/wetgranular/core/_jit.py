"""One place for the numba flags of every kernel."""

from __future__ import annotations

import os

from numba import njit

__all__ = ["jit", "pjit", "JIT_DISABLED"]

JIT_DISABLED = os.environ.get("NUMBA_DISABLE_JIT", "0") == "1"

#: Serial kernels: cached on disk, no fastmath (impact times must be exact to 1e-12).
jit = njit(cache=True, nogil=True, fastmath=False, error_model="numpy")

#: Parallel sweep kernels (prange over grid cells).
pjit = njit(cache=True, nogil=True, fastmath=False, error_model="numpy", parallel=True)
