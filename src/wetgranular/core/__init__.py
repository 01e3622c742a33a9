"""Numba kernels of the bouncing model: floats and arrays in dimensionless units only.

No I/O, no units, no plotting, and no import of the package layers above (enforced by
``tests/core/test_core_imports.py``).  The pieces:

* :mod:`.record`: the slot layout of the record of kernel constants passed to every kernel;
* :mod:`.drive`: the wall motion (sine, Fourier series), release windows, convexity changes;
* :mod:`.bridge`: the bridge-force laws (registry by name);
* :mod:`.flight`: provably safe first-impact search; :mod:`.rupture`: DOP853 rupture
  integration; :mod:`.roots`: Brent's method;
* :mod:`.bounce`: the event-driven state machine and the orbit classification;
  :mod:`.grid`: the parallel sweep of many points.
"""

from .bounce import EVENT_NAMES, REASON_NAMES, STATE_CODES, classify, simulate_events
from .grid import classify_grid, prepare_records

__all__ = [
    "REASON_NAMES",
    "classify",
    "simulate_events",
    "classify_grid",
    "prepare_records",
    "STATE_CODES",
    "EVENT_NAMES",
]
