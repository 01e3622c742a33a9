"""Figures of the experiment analysis (matplotlib, no pyplot: safe in scripts and servers).

Every function takes ``ax=None`` (a new figure is made) and returns the artists it drew.
"""

from __future__ import annotations

import numpy as np

from .transitions import Transition

__all__ = ["new_axes", "plot_mobility", "plot_maps", "plot_transition", "plot_image"]


def new_axes(figsize=(6, 5), ncols: int = 1):
    """Make a new figure (not registered with pyplot) and its axes."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    axes = fig.subplots(1, ncols, squeeze=False)[0]
    return fig, (axes[0] if ncols == 1 else list(axes))


def plot_image(
    image: np.ndarray, ax=None, *, title: str | None = None, cmap: str = "gray", label: str = ""
):
    """Show a 2-D array with a colour bar; returns the image artist."""
    if ax is None:
        _, ax = new_axes()
    im = ax.imshow(image, cmap=cmap, interpolation="nearest", origin="upper")
    ax.figure.colorbar(im, ax=ax, shrink=0.8, label=label)
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)
    return im


def plot_mobility(
    mobility: np.ndarray, ax=None, *, normalized: bool = False, title: str | None = None
):
    """Show a mobility map (grey scale, bright = large C; see docs/experiment.md)."""
    label = "local correlation" if normalized else "C (intensity$^2$)"
    return plot_image(mobility, ax, title=title, label=label)


def plot_maps(
    maps: np.ndarray, *, normalized: bool = False, max_panels: int = 4, title: str = "cycle"
):
    """One panel per map (the first ``max_panels``), shared colour scale; returns the figure."""
    n = min(max_panels, maps.shape[0])
    fig, axes = new_axes(figsize=(3.2 * n + 1, 3.4), ncols=n)
    axes = axes if isinstance(axes, list) else [axes]
    lo, hi = np.nanpercentile(maps[:n], [1, 99])
    im = None
    for c, ax in enumerate(axes):
        im = ax.imshow(maps[c], cmap="gray", vmin=lo, vmax=hi, interpolation="nearest")
        ax.set_title(f"{title} {c}", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.colorbar(
        im, ax=axes, shrink=0.8, label="local correlation" if normalized else "C (intensity$^2$)"
    )
    return fig


def plot_transition(
    gammas,
    values,
    transition: Transition,
    ax=None,
    *,
    ylabel: str = "",
    title: str | None = None,
    logy: bool = True,
):
    """Quantity against Gamma with the detected transition and its uncertainty band."""
    if ax is None:
        _, ax = new_axes(figsize=(6, 4))
    g = np.asarray(gammas, dtype=float)
    order = np.argsort(g)
    line = ax.plot(g[order], np.asarray(values)[order], "o-", ms=4)
    band = ax.axvspan(
        transition.gamma - transition.uncertainty,
        transition.gamma + transition.uncertainty,
        color="C3",
        alpha=0.2,
    )
    vline = ax.axvline(
        transition.gamma,
        color="C3",
        lw=1.2,
        label=rf"$\Gamma$ = {transition.gamma:.3g} $\pm$ "
        f"{transition.uncertainty:.2g}",
    )
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return {"ax": ax, "line": line, "band": band, "vline": vline}
