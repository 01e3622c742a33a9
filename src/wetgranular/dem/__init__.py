"""The wet layer in DEM (Yade), side by side with the single-particle model.

A laterally periodic patch of beads with Willett liquid bridges bead-bead and bead-wall,
between a bottom and a lid that move with the drive, run by Debian's ``yade`` as a
subprocess on a generated script (no Yade import here).  See :doc:`/guide/dem`.

* :func:`run_point` - one shaken point: trajectory and its analysis in the model's terms;
* :func:`pull_off` - the quasi-static pull-off: the DEM's effective cohesion number;
* :func:`compare` - model against DEM at many points (table and figures, resumable);
* :func:`find_yade` - where Yade is, or the one-line message that it is missing.

Examples
--------
>>> from wetgranular.dem import DemConfig
>>> DemConfig(beads=200, cycles=10).cycles
10.0
"""

from __future__ import annotations

from typing import Any

from .config import DemConfig, Drive, drive_for
from .runner import MISSING, YadeFailed, YadeMissing, find_yade

__all__ = [
    "DemConfig",
    "Drive",
    "drive_for",
    "find_yade",
    "YadeMissing",
    "YadeFailed",
    "MISSING",
    "run_point",
    "pull_off",
    "compare",
    "auto_points",
]

_LAZY = {
    "run_point": "run",
    "pull_off": "run",
    "compare": "compare",
    "auto_points": "compare",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
