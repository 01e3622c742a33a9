"""Matplotlib figures from results and datasets (``ax=None`` creates a figure; artists returned).

The Agg backend is selected when no display is available, so figures render headless.
"""

from __future__ import annotations

from .style import save_figure, use_style

__all__ = ["save_figure", "use_style"]
