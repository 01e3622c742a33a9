"""One place for the numba flags of every kernel, and the interpreted mode.

The kernels are plain Python functions compiled by numba.  With the environment variable
``WETGRANULAR_KERNELS=interpreted`` (read once, when the first kernel module is imported) the
decorators return the functions unchanged and numba is not imported at all: the same source
runs in the Python interpreter, with the same floating-point operations in the same order, so
the results are the same (``tests/core/test_interpreted.py``).  That is faster for one point:
importing numba and loading the compiled kernels from the on-disk cache takes about 0.5 s on
the reference machine, a typical point about 1-20 ms interpreted (a chaotic point with the
default cap of 400 cycles about 0.2 s).  The CLI's ``point`` command uses it
(``wetgranular.cli.model_cmds``); sweeps always run compiled.
"""

from __future__ import annotations

import os

__all__ = ["jit", "jit_inline", "pjit", "prange", "JIT_DISABLED", "INTERPRETED", "KERNELS"]

JIT_DISABLED = os.environ.get("NUMBA_DISABLE_JIT", "0") == "1"

#: The kernels run as plain Python, without importing numba (see the module docstring).
INTERPRETED = os.environ.get("WETGRANULAR_KERNELS", "compiled") == "interpreted"

#: ``module.qualname`` of every function given to one of the decorators, in every mode.  A
#: kernel function that lost its decorator still runs as plain Python when called from
#: Python (interpreted mode, NUMBA_DISABLE_JIT=1) and fails to compile only when a compiled
#: kernel calls it: ``tests/core/test_jit_registry.py`` checks against this set that every
#: function of the kernel modules is decorated.
KERNELS: set[str] = set()


def _registering(decorate):
    """``decorate``, recording the name of each function it is applied to in KERNELS."""

    def apply(fn):
        KERNELS.add(f"{fn.__module__}.{fn.__qualname__}")
        return decorate(fn)

    return apply


if INTERPRETED:

    def _identity(fn):
        return fn

    jit = jit_inline = pjit = _registering(_identity)
    prange = range
else:
    from numba import njit, prange

    #: Serial kernels: cached on disk, no fastmath (impact times must be exact to 1e-12).
    jit = _registering(njit(cache=True, nogil=True, fastmath=False, error_model="numpy"))

    #: Small helpers that take arrays, inlined by numba itself (at the IR level) so that
    #: passing the arrays costs no reference counting in the hot loop.
    jit_inline = _registering(
        njit(cache=True, nogil=True, fastmath=False, error_model="numpy", inline="always")
    )

    #: Parallel sweep kernels (prange over grid cells).
    pjit = _registering(
        njit(cache=True, nogil=True, fastmath=False, error_model="numpy", parallel=True)
    )
