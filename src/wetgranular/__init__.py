"""wetgranular: wet granular matter under vertical vibration.

The single-particle bouncing model of a wet granular layer in a closed, vertically shaken
container (periodicity, attractors, chaos), periodicity diagrams at scale, experiment analysis
and simulated patterns.

This module is a face: it hands on the public names of the packages below it (``base`` the
errors, units, files and limits; ``core`` the numba kernels; ``model`` parameters, presets and
the single point; ``sweep`` diagrams and their regions; then ``calibration``, ``experiment``,
``patterns``, ``lattice``, ``dem``, ``plotting``, ``explore``, ``apps`` and ``cli``), loading
each on first use (lazy_loader).
"""

from __future__ import annotations

import logging

import lazy_loader as lazy

from .base.errors import InputError
from .model.params import PARAM_NAMES, Container, Layer, Liquid, ModelOptions, Params
from .model.presets import preset, preset_names

logging.getLogger(__name__).addHandler(logging.NullHandler())


def _refresh_kernel_cache() -> None:
    from pathlib import Path

    from .base.numba_cache import refresh

    refresh(Path(__file__).parent)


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

__getattr__, _lazy_dir, _ = lazy.attach(
    __name__,
    submodules=[
        "apps",
        "base",
        "calibration",
        "cli",
        "core",
        "dem",
        "experiment",
        "explore",
        "lattice",
        "model",
        "patterns",
        "plotting",
        "sweep",
    ],
    submod_attrs={
        "model.point": ["periodicity", "trajectory", "PointResult", "Trajectory"],
        "sweep.diagram": ["diagram"],
        "sweep.regions": ["boundaries"],
        "model.attractors": ["basins", "bifurcation", "observables"],
        "base.version": ["__version__"],
        # the modules the face has always handed on under their short names
        "model": ["theory", "reference", "attractors"],
        "sweep": ["regions"],
    },
)


def __dir__() -> list[str]:
    """The face's names: the eager ones and those loaded on first use (tab completion)."""
    return sorted(set(globals()) | set(_lazy_dir()) | set(__all__))
