"""Publication defaults and atomic figure saving."""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import matplotlib

# Headless by default (the CLI and scripts only save files), but never inside Jupyter/IPython,
# where switching away from the inline backend would hide every figure.
if "IPython" not in sys.modules:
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
        Destination; written to a temporary file in the same folder, then renamed.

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
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(
            f"out={str(path)!r} is not allowed: folder {str(folder)!r} does not exist"
        )
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=f".{fmt}")
    os.close(fd)
    try:
        fig.savefig(tmp, format=fmt)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path
