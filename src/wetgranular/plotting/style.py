"""Publication defaults and atomic figure saving."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg", force=False)

__all__ = ["use_style", "save_figure", "COLUMN_WIDTH"]

#: Width of one journal column (inch).
COLUMN_WIDTH = 3.4

_STYLE = {
    "font.size": 8,
    "axes.labelsize": 8,
    "axes.titlesize": 8,
    "legend.fontsize": 6.5,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "lines.linewidth": 1.0,
    "axes.linewidth": 0.6,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "figure.dpi": 150,
    "savefig.dpi": 300,
    "savefig.bbox": "tight",
}


def use_style() -> None:
    """Apply the package's publication defaults to matplotlib's rcParams."""
    matplotlib.rcParams.update(_STYLE)


def save_figure(fig, path: str | os.PathLike) -> Path:
    """Save ``fig`` to ``path`` (format from the suffix: .png, .pdf, .svg) atomically.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Figure to save.
    path : str or PathLike
        Destination; written with the package's atomic writer (:mod:`wetgranular._io`).

    Returns
    -------
    Path
        The final path.
    """
    from ..errors import InputError

    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in ("png", "pdf", "svg"):
        raise InputError(f"out={str(path)!r} is not allowed: use a .png, .pdf or .svg file")
    from .._io import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt)
    return path
