"""Matplotlib figures from results and datasets (``ax=None`` creates a figure; artists returned).

The Agg backend is selected when no display is available, so figures render headless.
"""

from __future__ import annotations

from .figure import plot_on_axes, save_figure
from .style import use_style

__all__ = ["plot_on_axes", "save_figure", "use_style"]
