"""Every function of the kernel modules goes through one of the decorators of core/_jit.py.

A kernel function that lost its ``@jit`` keeps working when Python calls it (interpreted
mode, NUMBA_DISABLE_JIT=1: the decorators are the identity there) and breaks only when a
compiled kernel calls it: numba refuses to call a plain Python function, or, if only Python
calls it, the sweep silently runs that function in the interpreter.  The decorators record
every function they are applied to (``_jit.KERNELS``) in every mode, so this holds in each.
"""

from __future__ import annotations

import importlib
import inspect

import pytest

from wetgranular.core import _jit

#: the modules whose every top-level function is a kernel (core/record.py and core/laws.py
#: are the Python side: the record builder and the SI formulas of the registry)
KERNEL_MODULES = (
    "wetgranular.core.drive",
    "wetgranular.core.bridge",
    "wetgranular.core.roots",
    "wetgranular.core.newton",
    "wetgranular.core.flight",
    "wetgranular.core.rupture",
    "wetgranular.core.impact",
    "wetgranular.core.bounce",
    "wetgranular.core.grid",
    "wetgranular.core.orbits",
    "wetgranular.lattice._kernels",
)


def _own_functions(modname: str) -> dict[str, object]:
    """Top-level functions defined in ``modname`` (compiled ones through their py_func)."""
    mod = importlib.import_module(modname)
    out = {}
    for name, obj in vars(mod).items():
        fn = getattr(obj, "py_func", obj)
        if inspect.isfunction(fn) and fn.__module__ == modname:
            out[name] = obj
    return out


@pytest.mark.parametrize("modname", KERNEL_MODULES)
def test_every_function_of_a_kernel_module_is_decorated(modname):
    funcs = _own_functions(modname)
    assert funcs, f"{modname} defines no function: the list above is stale"
    missing = sorted(n for n, obj in funcs.items() if f"{modname}.{n}" not in _jit.KERNELS)
    assert missing == [], f"{modname}: functions without @jit/@jit_inline/@pjit: {missing}"


@pytest.mark.skipif(_jit.JIT_DISABLED or _jit.INTERPRETED, reason="the kernels are plain Python")
@pytest.mark.parametrize("modname", KERNEL_MODULES)
def test_registered_kernels_are_numba_dispatchers(modname):
    from numba.core.dispatcher import Dispatcher

    for name, obj in _own_functions(modname).items():
        assert isinstance(obj, Dispatcher), f"{modname}.{name} is not compiled"


def test_the_registry_sees_an_undecorated_function():
    """The check above can fail: a function defined without the decorator is not recorded."""

    def plain(x):
        return x

    @_jit.jit
    def decorated(x):
        return x

    here = f"{__name__}.test_the_registry_sees_an_undecorated_function.<locals>"
    assert f"{here}.decorated" in _jit.KERNELS
    assert f"{here}.plain" not in _jit.KERNELS
