"""Figures of the experiment analysis (matplotlib, no pyplot: safe in scripts and servers).

Every function takes ``ax=None`` (a new figure is made, see
:func:`wetgranular.plotting.figure.plot_on_axes`) and returns the artists it drew.  This
module draws; it imports no analysis (the state colours live in :mod:`wetgranular.plotting.style`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..plotting.figure import DPI, new_figure, plot_on_axes, save_figure
from ..plotting.style import STATE_COLORS

if TYPE_CHECKING:
    from .transitions import Transition

__all__ = [
    "new_axes",
    "plot_mobility",
    "plot_maps",
    "plot_transition",
    "plot_image",
    "save_figure",
    "plot_residuals",
    "describe_params",
    "DPI",
]


def _extent(shape, px_size, offset: float = 0.0):
    """Imshow extent in mm for a pixel size in m (None without a scale)."""
    if not px_size:
        return None
    mm = px_size * 1e3
    M, N = shape[-2:]
    return (offset * mm, (offset + N) * mm, (offset + M) * mm, offset * mm)


def _axes_scale(ax, px_size) -> None:
    if px_size:
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
    else:
        ax.set_xticks([])
        ax.set_yticks([])


def new_axes(figsize=(6, 5), ncols: int = 1):
    """Make a new figure (not registered with pyplot) and its axes."""
    fig, axes = new_figure(figsize, 1, ncols, pyplot=False, layout="constrained", squeeze=False)
    axes = axes[0]
    return fig, (axes[0] if ncols == 1 else list(axes))


@plot_on_axes(figsize=(6, 5), pyplot=False, layout="constrained")
def plot_image(
    image: np.ndarray,
    ax=None,
    *,
    title: str | None = None,
    cmap: str = "gray",
    label: str = "",
    px_size: float | None = None,
    offset: float = 0.0,
    vmin: float | None = None,
    vmax: float | None = None,
):
    """Show a 2-D array with a colour bar; returns the image artist.

    With ``px_size`` (m per pixel) the axes are in millimetres (``offset`` pixels shift the
    origin, e.g. half a window for mobility maps); without it they carry no ticks.
    """
    im = ax.imshow(
        image,
        cmap=cmap,
        interpolation="nearest",
        origin="upper",
        extent=_extent(np.shape(image), px_size, offset),
        vmin=vmin,
        vmax=vmax,
    )
    ax.figure.colorbar(im, ax=ax, shrink=0.8, label=label)
    _axes_scale(ax, px_size)
    if title:
        ax.set_title(title, fontsize=9)
    return im


def _mobility_scale(maps: np.ndarray, normalized: bool, raw_scale: bool):
    """(values to show, colour-bar label): C / <C> by default, raw units on request."""
    if normalized:
        return maps, "local correlation (1)"
    if raw_scale:
        return maps, "C (intensity$^2$)"
    mean = float(np.nanmean(maps))
    return (maps / mean if mean > 0 else maps), r"mobility $C / \langle C \rangle$ (1)"


@plot_on_axes(figsize=(6, 5), pyplot=False, layout="constrained")
def plot_mobility(
    mobility: np.ndarray,
    ax=None,
    *,
    normalized: bool = False,
    title: str | None = None,
    px_size: float | None = None,
    raw_scale: bool = False,
):
    """Show a mobility map (grey scale, bright = mobile; see :doc:`/guide/experiment`).

    The colour bar shows C divided by its mean over the map (1 = average mobility) unless
    ``raw_scale`` asks for C in intensity^2, or the map is already a correlation.
    """
    img, label = _mobility_scale(np.asarray(mobility, dtype=float), normalized, raw_scale)
    return plot_image(img, ax, title=title, label=label, px_size=px_size, offset=0.0)


def plot_maps(
    maps: np.ndarray,
    *,
    normalized: bool = False,
    max_panels: int = 4,
    title: str = "cycle",
    px_size: float | None = None,
    raw_scale: bool = False,
):
    """One panel per map (the first ``max_panels``), shared colour scale; returns the figure."""
    n = min(max_panels, maps.shape[0])
    fig, axes = new_axes(figsize=(7.0, min(6.0 / n, 3.2) + 0.8), ncols=n)  # page-wide
    axes = axes if isinstance(axes, list) else [axes]
    shown, label = _mobility_scale(np.asarray(maps[:n], dtype=float), normalized, raw_scale)
    lo, hi = np.nanpercentile(shown, [1, 99])
    im = None
    for c, ax in enumerate(axes):
        im = ax.imshow(
            shown[c],
            cmap="gray",
            vmin=lo,
            vmax=hi,
            interpolation="nearest",
            extent=_extent(shown.shape, px_size),
        )
        ax.set_title(f"{title} {c}", fontsize=9)
        _axes_scale(ax, px_size)
    fig.colorbar(im, ax=axes, shrink=0.8, label=label)
    return fig


@plot_on_axes(figsize=(6, 4), pyplot=False, layout="constrained")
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


def describe_params(p) -> str:
    """Short name of a parameter set by its values (m, H, V_b), for figure titles."""
    return (
        f"m = {p.mass * 1e3:.4g} g, H = {p.container_height * 1e3:.4g} mm, "
        f"V_b = {p.V_b * 1e9:.4g} mm\u00b3"
    )


#: Units shown for a fitted value (SI unit -> shown unit, factor): one unit style per figure,
#: the one :func:`describe_params` uses.
_SHOWN_UNITS = {"m^3": ("mm\u00b3", 1e9), "m": ("mm", 1e3), "kg": ("g", 1e3), "1": ("", 1.0)}


@plot_on_axes(
    figsize=(6.5, 5.2),
    nrows=2,
    axes_arg="axes",
    pyplot=False,
    layout="constrained",
    sharex=True,
    height_ratios=[3, 1.4],
)
def plot_residuals(result, *, label: str = "", title: str | None = None, axes=None):
    """Observed against model edges of a calibration, and the residuals; returns the figure.

    Lower edges are circles drawn just left of their frequency, upper edges squares just
    right of it, so that the two edges of one frequency never hide each other in the residual
    panel; the legend lists only the kinds of point shown.  Values are in the units of
    :func:`describe_params` (a bridge volume in mm^3).

    Parameters
    ----------
    result : wetgranular.calibration.CalibrationResult
        A finished fit.
    label : str
        Name of the starting parameter set (for the title).
    title : str, optional
        Figure title (default names the fitted parameter, its value and the parameter set).
    axes : pair of Axes, optional
        Edges and residual panels (a new figure when None).
    """
    import math

    from matplotlib.lines import Line2D

    o = result.observed
    ax, axr = axes
    fig = ax.figure
    colors = {2: STATE_COLORS["standing_waves"], 3: STATE_COLORS["spirals"]}
    markers = {"lower": "o", "upper": "s"}
    sig = o.sigma if o.has_sigma else np.zeros(len(o))
    fs = np.asarray(o.f, dtype=float)
    span = float(np.ptp(fs)) if fs.size > 1 and np.ptp(fs) > 0 else max(float(np.max(fs)), 1.0)
    shift = {"lower": -0.012 * span, "upper": 0.012 * span}
    shown_edges = []
    for i in range(len(o)):
        c = colors.get(int(o.periodicity[i]), "0.3")
        e = str(o.edge[i])
        m = markers[e]
        if e not in shown_edges:
            shown_edges.append(e)
        x = o.f[i] + shift[e]
        ax.errorbar(x, o.gamma[i], yerr=sig[i], fmt=m, color=c, mfc="none", ms=6, capsize=2)
        if math.isfinite(result.model_gamma[i]):
            ax.plot(x, result.model_gamma[i], "x", color=c, ms=7, mew=1.5)
            axr.errorbar(x, result.residuals[i], yerr=sig[i], fmt=m, color=c, ms=5, capsize=2)
        else:
            axr.plot(x, 0, marker=m, color="k", mfc="none", ls="none")
    axr.axhline(0, color="0.4", lw=0.8)
    ax.set_ylabel(r"$\Gamma$ of the edge")
    axr.set_ylabel(r"model $-$ observed")
    axr.set_xlabel("f (Hz)")
    handles = [
        Line2D(
            [], [], ls="none", marker=markers[e], mfc="none", color="0.2",
            label=f"observed {e} edge",
        )
        for e in ("lower", "upper")
        if e in shown_edges
    ] + [Line2D([], [], ls="none", marker="x", color="0.2", label="model edge (fitted)")] + [
        Line2D([], [], ls="none", marker="o", color=c, label=f"period {k}")
        for k, c in colors.items()
        if k in set(int(x) for x in o.periodicity)
    ]  # fmt: skip
    ax.legend(handles=handles, fontsize=8, loc="best", frameon=False)
    name = label or describe_params(result.params)
    unit, factor = _SHOWN_UNITS.get(result.unit, (result.unit, 1.0))
    ax.set_title(
        title
        or f"calibration: {result.parameter} = {result.value * factor:.4g} +- "
        f"{result.uncertainty * factor:.2g} {unit} (rms {result.rms:.3g})\n{name}".replace(
            "  (", " ("
        ),
        fontsize=9,
    )
    return fig
