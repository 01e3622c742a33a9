"""Numba kernels of the bouncing model: floats and arrays in dimensionless units only.

No I/O, no units, no plotting, and no import of the package layers above (enforced by
``tests/core/test_core_imports.py``).  The pieces:

* :mod:`~wetgranular.core.record`: the slot layout of the record of kernel constants passed to every kernel;
* :mod:`~wetgranular.core.drive`: the wall motion (sine, Fourier series), release windows,
  convexity changes;
* :mod:`.bridge`: the bridge-force laws (registry by name);
* :mod:`.flight`: provably safe first-impact search; :mod:`.rupture`: DOP853 rupture
  integration; :mod:`.roots`: Brent's method; :mod:`.newton`: the one safeguarded
  Newton step of every other root search (core and lattice);
* :mod:`.bounce`: the event-driven state machine and the orbit classification;
  :mod:`.grid`: the parallel sweep of many points.
"""

from typing import Any

__all__ = [
    "REASON_NAMES",
    "classify",
    "simulate_events",
    "classify_grid",
    "prepare_records",
    "STATE_CODES",
    "EVENT_NAMES",
]

# Lazy: importing ``core.record`` or ``core.laws`` (plain Python) must not load numba and the
# compiled kernels; the kernels load on first use.
_LAZY = {
    "REASON_NAMES": "bounce",
    "classify": "bounce",
    "simulate_events": "bounce",
    "STATE_CODES": "bounce",
    "EVENT_NAMES": "bounce",
    "classify_grid": "grid",
    "prepare_records": "grid",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
