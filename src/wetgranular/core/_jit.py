"""One place for the numba flags of every kernel."""

from __future__ import annotations

import os

from numba import njit

__all__ = ["jit", "jit_inline", "pjit", "JIT_DISABLED"]

JIT_DISABLED = os.environ.get("NUMBA_DISABLE_JIT", "0") == "1"

#: Serial kernels: cached on disk, no fastmath (impact times must be exact to 1e-12).
jit = njit(cache=True, nogil=True, fastmath=False, error_model="numpy")

#: Small helpers that take arrays, inlined by numba itself (at the IR level) so that passing
#: the arrays costs no reference counting in the hot loop.
jit_inline = njit(cache=True, nogil=True, fastmath=False, error_model="numpy", inline="always")

#: Parallel sweep kernels (prange over grid cells).
pjit = njit(cache=True, nogil=True, fastmath=False, error_model="numpy", parallel=True)
