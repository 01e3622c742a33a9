"""Numba kernels of the bouncing model: floats and arrays in dimensionless units only.

No I/O, no units, no plotting, and no import of the package layers above (enforced by
``tests/core/test_core_imports.py``).
"""

from .bounce import EVENT_NAMES, STATE_CODES, classify, simulate_events
from .grid import classify_grid

__all__ = ["classify", "simulate_events", "classify_grid", "STATE_CODES", "EVENT_NAMES"]
