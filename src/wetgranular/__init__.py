"""wetgranular: wet granular matter under vertical vibration.

The single-particle bouncing model of a wet granular layer in a closed, vertically shaken
container (periodicity, attractors, chaos), periodicity diagrams at scale, experiment analysis
and simulated patterns.
"""

from __future__ import annotations

import logging
from typing import Any

from .errors import InputError
from .params import PARAM_NAMES, Container, Layer, Liquid, ModelOptions, Params
from .presets import preset, preset_names

logging.getLogger(__name__).addHandler(logging.NullHandler())


def _refresh_kernel_cache() -> None:
    from pathlib import Path

    from ._numba_cache import is_cold, refresh, say_before_compiling

    package = Path(__file__).parent
    if is_cold(package, refresh(package)):
        say_before_compiling()


_refresh_kernel_cache()

__all__ = [
    "InputError",
    "Params",
    "Layer",
    "Liquid",
    "Container",
    "ModelOptions",
    "PARAM_NAMES",
    "preset",
    "preset_names",
    "periodicity",
    "trajectory",
    "PointResult",
    "Trajectory",
    "diagram",
    "boundaries",
    "basins",
    "bifurcation",
    "observables",
    "calibration",
    "experiment",
    "patterns",
    "explore",
    "__version__",
]

_LAZY = {
    "periodicity": ("model", "periodicity"),
    "trajectory": ("model", "trajectory"),
    "PointResult": ("model", "PointResult"),
    "Trajectory": ("model", "Trajectory"),
    "diagram": ("sweep", "diagram"),
    "boundaries": ("regions", "boundaries"),
    "basins": ("attractors", "basins"),
    "bifurcation": ("attractors", "bifurcation"),
    "observables": ("attractors", "observables"),
}


#: Subpackages and modules imported on first attribute access (``wg.calibration`` etc.).
_LAZY_MODULES = (
    "calibration",
    "experiment",
    "patterns",
    "theory",
    "reference",
    "regions",
    "sweep",
    "plotting",
    "explore",
    "attractors",
)


def _version() -> str:
    """The installed distribution's version (read on first access: importlib.metadata is slow)."""
    from importlib import metadata

    try:
        return metadata.version("wetgranular")
    except metadata.PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "0.0.0+unknown"


def __getattr__(name: str) -> Any:
    if name == "__version__":
        value = _version()
        globals()[name] = value
        return value
    if name in _LAZY:
        import importlib

        mod, attr = _LAZY[name]
        value = getattr(importlib.import_module(f".{mod}", __name__), attr)
        globals()[name] = value
        return value
    if name in _LAZY_MODULES:
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    """Module attributes including the lazily imported names (for tab completion)."""
    return sorted(set(globals()) | set(_LAZY) | set(_LAZY_MODULES) | {"__version__"})
