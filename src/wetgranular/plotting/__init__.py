"""Matplotlib figures from results and datasets (``ax=None`` creates a figure; artists returned).

The Agg backend is selected when no display is available, so figures render headless. The
figure functions of the diagrams, trajectories, orbit diagrams and observations are loaded on
first use (``wetgranular.plotting.plot_diagram`` imports ``plotting.diagram`` then).
"""

from __future__ import annotations

from typing import Any

from .figure import plot_on_axes, save_figure
from .style import use_style

__all__ = [
    "plot_on_axes",
    "save_figure",
    "use_style",
    "plot_diagram",
    "plot_boundaries",
    "plot_collapse",
    "plot_phase_diagram",
    "plot_trajectory",
    "plot_bifurcation",
    "plot_coexistence",
    "overlay_observable",
    "overlay_observations",
]

_LAZY = {
    "plot_diagram": "diagram",
    "plot_boundaries": "diagram",
    "plot_collapse": "diagram",
    "plot_phase_diagram": "diagram",
    "plot_trajectory": "trajectory",
    "plot_bifurcation": "attractors",
    "plot_coexistence": "attractors",
    "overlay_observable": "attractors",
    "overlay_observations": "observations",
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
