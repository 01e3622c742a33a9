"""One figure helper: make the figure when no axes are given, title it, save it, close it.

Modelled on py-pde's ``plot_on_axes``: a plotting function decorated with
:func:`plot_on_axes` draws into the axes it is given and returns its artists (a dict); the
decorator adds the keyword arguments

* ``ax`` (or ``axes`` for multi-panel figures): draw there; when None a new figure of the
  function's default size is made (and closed again after saving);
* ``title``: the axes' title (of the first panel; ``suptitle`` for a figure of several);
* ``filename``: save the figure with :func:`save_figure` (PNG at 300 dpi plus a PDF twin);
  the files written are returned under ``"files"``.

:func:`save_figure` is the one way figures reach the disk: atomically, through the package's
file writer, a ``.png`` at :data:`DPI` with a vector ``.pdf`` of the same name beside it, or
a ``.pdf`` / ``.svg`` alone.
"""

from __future__ import annotations

import functools
import inspect
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from . import style as _style  # noqa: F401  (selects the headless backend first)

__all__ = [
    "DPI",
    "FIGURE_SUFFIXES",
    "save_figure",
    "new_figure",
    "close_figure",
    "plot_on_axes",
    "cell_image",
]

#: Resolution of every raster figure (dots per inch).
DPI = 300
#: Suffixes a figure may be written as.
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def save_figure(fig, path: str | os.PathLike, *, pdf: bool = True, dpi: int = DPI) -> list[str]:
    """Save ``fig`` atomically: a PNG at 300 dpi plus its PDF twin, or a PDF / SVG.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or os.PathLike
        ``.png``, ``.pdf`` or ``.svg``.  A ``.png`` is written at ``dpi`` and, with ``pdf``,
        the same figure as a vector ``.pdf`` next to it (same name).
    pdf : bool
        Also write the PDF of a PNG.
    dpi : int
        Resolution of the PNG.

    Returns
    -------
    list of str
        The files written, the requested one first.

    Raises
    ------
    InputError
        ``path`` has another suffix.
    """
    from ..base.errors import InputError
    from ..base.io import atomic_path

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FIGURE_SUFFIXES:
        raise InputError(f"out={str(path)!r} is not allowed: use a .png, .pdf or .svg file")
    targets = [path]
    if pdf and suffix == ".png":
        targets.append(path.with_suffix(".pdf"))
    for t in targets:
        with atomic_path(t) as tmp:
            fig.savefig(tmp, dpi=dpi, format=t.suffix.lower().lstrip("."), bbox_inches="tight")
    return [str(t) for t in targets]


def cell_image(ax, rgb, x, y):
    """Draw one colour per grid cell: ``rgb[i, j]`` centred on ``(x[i], y[j])``.

    The diagrams' image (frequency or phase across, Gamma up), each cell a rectangle
    reaching half way to its neighbours (a single cell spans +-0.5).

    The colours are made 8-bit RGBA here, once per cell, exactly as matplotlib does it
    (``(c * 255).astype(uint8)``; a colour with a NaN is transparent); given floats,
    matplotlib converts every pixel of the resampled image at each draw instead.  The PNG
    is pixel for pixel the same; a diagram's PNG and PDF at 300 dpi took 0.83 s to write,
    0.59 s now.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    rgb : array_like, shape (nx, ny, 3) or (nx, ny, 4)
        Colours in [0, 1].
    x, y : array_like
        Cell centres along the two axes (evenly spaced, axis units).

    Returns
    -------
    matplotlib.image.AxesImage
    """
    import numpy as np

    c = np.asarray(rgb, dtype=float)
    if c.shape[-1] == 3:
        c = np.concatenate([c, np.ones(c.shape[:-1] + (1,))], axis=-1)
    bad = np.isnan(c).any(axis=-1)
    c = np.where(bad[..., None], 0.0, c)
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    dx = (x[1] - x[0]) / 2 if x.size > 1 else 0.5
    dy = (y[1] - y[0]) / 2 if y.size > 1 else 0.5
    return ax.imshow(
        np.transpose((c * 255).astype(np.uint8), (1, 0, 2)),
        origin="lower",
        aspect="auto",
        interpolation="nearest",
        extent=(x[0] - dx, x[-1] + dx, y[0] - dy, y[-1] + dy),
    )


def new_figure(
    figsize: tuple[float, float],
    nrows: int = 1,
    ncols: int = 1,
    *,
    pyplot: bool = True,
    layout: str | None = None,
    **subplots: Any,
):
    """A new figure and its axes (one Axes, or an array for several panels).

    ``pyplot=False`` makes a bare :class:`~matplotlib.figure.Figure` that pyplot does not
    know (safe in servers; shown in notebooks as the cell's value); otherwise
    ``plt.subplots`` (shown inline in notebooks).  ``subplots`` go to ``subplots``
    (``sharex``, ``gridspec_kw``, ``squeeze`` ...).
    """
    from .style import use_style

    use_style()
    if pyplot:
        import matplotlib.pyplot as plt

        return plt.subplots(nrows, ncols, figsize=figsize, layout=layout, **subplots)
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout=layout)
    return fig, fig.subplots(nrows, ncols, **subplots)


def close_figure(fig) -> None:
    """Release a figure (pyplot's, or a bare one: nothing to do)."""
    if getattr(fig.canvas, "manager", None) is not None:
        import matplotlib.pyplot as plt

        plt.close(fig)


def plot_on_axes(
    func: Callable | None = None,
    *,
    figsize: tuple[float, float] | Callable[..., tuple[float, float]] = (3.4, 2.6),
    nrows: int = 1,
    ncols: int = 1,
    axes_arg: str = "ax",
    pyplot: bool = True,
    layout: str | None = None,
    grid: Callable[..., dict] | None = None,
    **subplots: Any,
):
    """Decorator: the function draws into ``ax``; the wrapper makes, titles, saves the figure.

    Parameters
    ----------
    func : callable
        ``func(*args, ax=..., **kwargs) -> dict`` of artists.
    figsize : pair of float or callable
        Size (inch) of the figure made when no axes are given.
    nrows, ncols, subplots
        Panels of that figure (``plt.subplots`` arguments).
    axes_arg : str
        Name of the axes argument (``"ax"``, or ``"axes"`` for several panels).
    pyplot : bool
        Make the figure with pyplot (see :func:`new_figure`).
    layout : str, optional
        Matplotlib layout engine (``"constrained"``).
    grid : callable, optional
        ``grid(*args, **kwargs) -> dict`` overriding ``figsize``/``nrows``/``ncols``/...
        from the data (e.g. two panels when there is hysteresis).

    Returns
    -------
    callable
        The wrapped function, with the keyword arguments ``ax``/``axes``, ``title`` and
        ``filename``; its dict gains ``"fig"`` and, when saved, ``"files"``.
    """

    def decorate(f: Callable) -> Callable:
        sig = inspect.signature(f)
        own_title = "title" in sig.parameters  # the function titles its figure itself

        @functools.wraps(f)
        def wrapper(*args: Any, filename=None, **kwargs: Any):
            title = None if own_title else kwargs.pop("title", None)
            bound = sig.bind_partial(*args, **kwargs)
            created = bound.arguments.get(axes_arg) is None
            if created:
                spec = {
                    "figsize": figsize,
                    "nrows": nrows,
                    "ncols": ncols,
                    "layout": layout,
                    **subplots,
                }
                if grid is not None:
                    spec.update(grid(*args, **kwargs))
                if callable(spec["figsize"]):
                    spec["figsize"] = spec["figsize"](*args, **kwargs)
                _, bound.arguments[axes_arg] = new_figure(
                    spec.pop("figsize"), spec.pop("nrows"), spec.pop("ncols"), pyplot=pyplot,
                    **spec,
                )  # fmt: skip
            target = bound.arguments[axes_arg]
            art = f(*bound.args, **bound.kwargs)
            panels = [target] if hasattr(target, "figure") else list(_flat(target))
            fig = panels[0].figure
            if isinstance(art, dict):
                art.setdefault("fig", fig)
            if title is not None:
                if len(panels) > 1:
                    fig.suptitle(title)
                else:
                    panels[0].set_title(title)
            if filename is not None:
                try:
                    files = save_figure(fig, filename)
                finally:
                    if created:
                        close_figure(fig)
                if isinstance(art, dict):
                    art["files"] = files
            return art

        return wrapper

    return decorate(func) if func is not None else decorate


def _flat(axes):
    import numpy as np

    return np.ravel(np.asarray(axes, dtype=object))
