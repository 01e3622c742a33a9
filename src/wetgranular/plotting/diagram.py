"""Periodicity diagram, region boundaries against f, and the Gamma~ collapse."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.legend_handler import HandlerTuple
from matplotlib.patches import Patch

from .figure import cell_image, plot_on_axes
from .style import (
    ABOVE_MAX_COLOUR,
    CHAOTIC_COLOUR,
    COLUMN_WIDTH,
    NO_DETACHMENT_COLOUR,
    UNRESOLVED_COLOUR,
    pale,
    period_colour,
    use_style,
)

__all__ = [
    "plot_diagram",
    "plot_boundaries",
    "plot_collapse",
    "plot_phase_diagram",
    "period_colour",
    "diagram_colours",
    "LegendEntry",
    "save_diagram_figure",
    "diagram_title",
]


@dataclass(frozen=True)
class LegendEntry:
    """One entry of the diagram legend: a label and the colours (sRGB, 0-1) it stands for."""

    label: str
    colours: tuple[tuple[float, float, float], ...]


def diagram_colours(ds, max_period: int = 16) -> tuple[np.ndarray, list[LegendEntry]]:
    """RGB image of a periodicity diagram and the legend entries of every colour in it.

    Saturated colour of the attractor periodicity for sticking orbits, its pale tint for
    non-sticking periodic orbits, near-black for chaotic points, maroon for unresolved ones,
    white for no detachment, grey for periodicities above ``max_period``.  Only colours that
    occur get an entry, and every colour that occurs has one (the explorer draws the same
    legend).

    Parameters
    ----------
    ds : xarray.Dataset
        Diagram with ``state`` and ``attractor_period`` on (f, gamma).
    max_period : int
        Highest periodicity with its own colour (at most 16 distinguishable colours).

    Returns
    -------
    image : ndarray, shape (n_f, n_gamma, 3)
        sRGB in [0, 1].
    entries : list of LegendEntry
        Per periodicity ``k`` the colours shown (sticking, then non-sticking), then
        ``> max_period``, ``chaotic``, ``unresolved`` and ``no detachment`` when present.
    """
    state = np.asarray(ds["state"].values)
    per = np.asarray(ds["attractor_period"].values)
    img = np.ones(state.shape + (3,))
    img[state == 3] = CHAOTIC_COLOUR
    img[state == 4] = UNRESOLVED_COLOUR
    img[state == 0] = NO_DETACHMENT_COLOUR
    entries: list[LegendEntry] = []
    moving = (state == 1) | (state == 2)
    present = sorted(int(k) for k in np.unique(per[moving & (per > 0)]) if k <= max_period)
    for k in present:
        c = period_colour(k)
        shown = []
        stick = (per == k) & (state == 1)
        free = (per == k) & (state == 2)
        if stick.any():
            img[stick] = c
            shown.append(c)
        if free.any():
            img[free] = pale(c)
            shown.append(pale(c))
        entries.append(LegendEntry(str(k), tuple(shown)))
    above = moving & (per > max_period)
    if above.any():
        img[above] = ABOVE_MAX_COLOUR
        entries.append(LegendEntry(f"> {max_period}", (ABOVE_MAX_COLOUR,)))
    if (state == 3).any():
        entries.append(LegendEntry("chaotic", (CHAOTIC_COLOUR,)))
    if (state == 4).any():
        entries.append(LegendEntry("unresolved", (UNRESOLVED_COLOUR,)))
    if (state == 0).any():
        entries.append(LegendEntry("no detachment", (NO_DETACHMENT_COLOUR,)))
    return img, entries


@plot_on_axes(figsize=(COLUMN_WIDTH * 1.45, COLUMN_WIDTH * 1.1), layout="constrained")
def plot_diagram(
    ds, *, boundaries: Any = None, ax: Any = None, max_period: int = 16, analytic: bool = True
) -> dict[str, Any]:
    """Periodicity diagram in the (f, Gamma) plane.

    Discrete colours per attractor periodicity (:data:`~wetgranular.plotting.style.PERIOD_COLOURS`,
    see :func:`diagram_colours`): saturated for sticking orbits, pale for non-sticking periodic
    orbits, dark for chaotic points, maroon for unresolved ones, white for no detachment; grey for
    periodicities above ``max_period``.  Every colour shown has a legend entry; a periodicity
    shown both sticking and non-sticking has a two-colour swatch.  The model's lid line (from
    ``boundaries``) and the analytic lid line and class I band edges of :doc:`/guide/model` are
    overlaid; the class I band edges are drawn only below the lid line (the model's, else the
    analytic one), where the class I bands are.

    Parameters
    ----------
    ds : xarray.Dataset
        Result of :func:`wetgranular.diagram`.
    boundaries : Boundaries, optional
        Result of :func:`wetgranular.boundaries`, for the model's lid line.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in (a new column-and-a-half figure when None).
    max_period : int
        Highest periodicity with its own colour.
    analytic : bool
        Overlay the analytic lid line and class I band edges.
    title, filename : optional
        Title; file to save (PNG at 300 dpi plus PDF, see
        :func:`~wetgranular.plotting.figure.plot_on_axes`).

    Returns
    -------
    dict
        Artists: ``image``, ``legend``, lines; plus ``ax`` and ``fig``.
    """
    import json

    from ..model.theory import class1_band_edge, lid_gamma

    use_style()
    fig = ax.figure
    f = ds["f"].values
    g = ds["gamma"].values
    img, entries = diagram_colours(ds, max_period)
    art: dict[str, Any] = {"ax": ax, "fig": fig}
    art["image"] = cell_image(ax, img, f, g)
    f0, f1, g0, g1 = art["image"].get_extent()  # the cells' outer edges
    derived = json.loads(ds.attrs.get("derived", "{}"))
    n, L = derived.get("n"), derived.get("L")
    handles: list[Any] = []
    labels: list[str] = []
    for e in entries:
        patches = tuple(Patch(facecolor=c, edgecolor="0.6", lw=0.3) for c in e.colours)
        handles.append(patches if len(patches) > 1 else patches[0])
        labels.append(e.label)
    from ..model.params import parse_drive

    drive = json.loads(ds.attrs.get("parameters", "{}")).get("drive", "")
    if analytic and any(r > 0.0 for _, r, _ in parse_drive(drive)):
        # the analytic lid line and class I edges (docs/model.md) hold for a pure sine
        analytic = False
        art["analytic_note"] = ax.text(
            0.99,
            0.01,
            "no analytic estimates: the drive is not a pure sine",
            transform=ax.transAxes,
            ha="right",
            va="bottom",
            fontsize=6,
        )
    if analytic and n is not None and L is not None:
        ff = np.linspace(f0, f1, 400)
        lid = np.asarray(lid_gamma(ff, L, n), dtype=float)
        art["lid_analytic"] = ax.plot(ff, lid, "k--", lw=0.9, label="lid line (analytic)")[0]
        if boundaries is not None:  # the bands end at the model's lid line where it is known
            lf = np.asarray(boundaries.lid_f, dtype=float)
            lg = np.asarray(boundaries.lid_gamma_model, dtype=float)
            ok = np.isfinite(lf) & np.isfinite(lg)
            if ok.sum() >= 2:
                lm = np.interp(ff, lf[ok], lg[ok], left=np.nan, right=np.nan)
                lid = np.where(np.isfinite(lm), lm, lid)
        art["class1_edges"] = []
        T = 1
        while True:
            edge = float(class1_band_edge(T, n))
            if edge > g[-1]:
                break
            below = np.where(lid > edge, edge, np.nan)  # class I lies below the lid line
            art["class1_edges"] += ax.plot(ff, below, color="k", lw=0.5, ls=":", zorder=3)
            T += 1
        handles.append(plt.Line2D([], [], color="k", ls=":", lw=0.6))
        labels.append("class I edges (analytic)")
        handles.append(art["lid_analytic"])
        labels.append("lid line (analytic)")
    if boundaries is not None:
        from matplotlib import patheffects

        stroke = [patheffects.Stroke(linewidth=2.2, foreground="k"), patheffects.Normal()]
        art["lid_model"] = ax.plot(
            boundaries.lid_f,
            boundaries.lid_gamma_model,
            color="w",
            lw=1.1,
            label="lid line (model)",
            path_effects=stroke,
        )[0]
        handles.append(art["lid_model"])
        labels.append("lid line (model)")
    ax.set_xlim(f0, f1)
    ax.set_ylim(g0, g1)
    ax.set_xlabel("frequency $f$ (Hz)")
    ax.set_ylabel(r"peak acceleration $\Gamma$")
    art["legend"] = ax.legend(
        handles,
        labels,
        handler_map={tuple: HandlerTuple(ndivide=None, pad=0.0)},
        title="periodicity\n(pale: no sticking)",
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        frameon=False,
        borderaxespad=0,
    )
    return art


def diagram_title(ds) -> str:
    """Title of a diagram figure: mass, container height and rupture law from the attrs."""
    import json

    if not ds.attrs.get("parameters"):
        return ""
    p = json.loads(ds.attrs["parameters"])
    return (
        f"m = {p['mass'] * 1e3:.4g} g, H = {p['container_height'] * 1e3:.4g} mm, "
        f"rupture: {p['rupture']}"
    )


def save_diagram_figure(
    ds,
    path,
    *,
    params: Any = None,
    boundaries: Any = None,
    overlay: str | None = None,
    observations: Any = None,
    pdf: bool = True,
):
    """Write the figure of ``wetgranular diagram --plot PATH`` (.png, .pdf or .svg).

    Parameters
    ----------
    ds : xarray.Dataset
        Diagram.
    path : str or PathLike
        Destination (written atomically by :func:`~wetgranular.plotting.figure.save_figure`).
    params : Params, optional
        Parameter set of the diagram (default: from its attrs), for the model's lid line.
    boundaries : Boundaries, optional
        Precomputed :func:`wetgranular.boundaries` of ``ds``; computed when None.
    overlay : str, optional
        An observable drawn over the diagram (``diagram --overlay``, see
        :func:`wetgranular.plotting.attractors.overlay_observable`).
    observations : StabilityDiagram, optional
        The stability diagram of a states table
        (:func:`wetgranular.experiment.stability_diagram`), whose observed pattern ranges are
        drawn over the diagram (``diagram --observations``, see
        :func:`wetgranular.plotting.observations.overlay_observations`).
    pdf : bool
        Write a ``.png``'s PDF twin too.

    Returns
    -------
    pathlib.Path
        The written file (a ``.png`` also gets its ``.pdf`` twin).
    """
    from pathlib import Path

    from .figure import close_figure, save_figure

    if boundaries is None:
        from ..sweep.regions import boundaries as find_boundaries

        boundaries = find_boundaries(ds, params=params)
    art = plot_diagram(ds, boundaries=boundaries, title=diagram_title(ds))
    if overlay is not None:
        from .attractors import overlay_observable

        overlay_observable(art["ax"], ds, overlay)
    if observations is not None:
        from .observations import overlay_observations

        overlay_observations(art["ax"], observations)
    try:
        return Path(save_figure(art["fig"], path, pdf=pdf)[0])
    finally:
        close_figure(art["fig"])


def _edge_lines(ax, region, x_of_f, colour, label, gmin=-np.inf, gmax=np.inf):
    e = region.edges
    fx = np.array([x_of_f(edge.f) for edge in e])
    lo = np.array([edge.gamma_low for edge in e])
    hi = np.array([edge.gamma_high for edge in e])
    # an edge on the border of the grid is not a boundary of the region: leave it out
    lo = np.where(lo <= gmin, np.nan, lo)
    hi = np.where(hi >= gmax, np.nan, hi)
    (l1,) = ax.plot(fx, lo, "-", color=colour, lw=1.0, label=label)
    (l2,) = ax.plot(fx, hi, "-", color=colour, lw=1.0)
    return l1, l2


@plot_on_axes(figsize=(COLUMN_WIDTH * 1.3, 0.8 * COLUMN_WIDTH), layout="constrained")
def plot_phase_diagram(ds, *, ax: Any = None, max_period: int = 16) -> dict[str, Any]:
    """Periodicity diagram over a drive phase (x, degrees) and Gamma (y).

    Same colours and legend as :func:`plot_diagram` (:func:`diagram_colours`).

    Parameters
    ----------
    ds : xarray.Dataset
        Result of :func:`wetgranular.sweep.phase.phase_diagram`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in.
    max_period : int
        Highest periodicity with its own colour.

    Returns
    -------
    dict
        ``fig``, ``ax``, ``image``, ``legend``.
    """
    fig = ax.figure
    img, entries = diagram_colours(ds, max_period=max_period)
    ph = np.asarray(ds["phase"].values, dtype=float)
    g = np.asarray(ds["gamma"].values, dtype=float)
    image = cell_image(ax, img, ph, g)
    handles = []
    for e in entries:
        patches = tuple(Patch(facecolor=c, edgecolor="0.6", lw=0.3) for c in e.colours)
        handles.append(patches if len(patches) > 1 else patches[0])
    legend = ax.legend(
        handles,
        [e.label for e in entries],
        handler_map={tuple: HandlerTuple(ndivide=None, pad=0)},
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        fontsize=6,
        frameon=False,
    )
    ax.set_xlabel(f"phase of drive term {ds.attrs.get('phase_term', 0)} (deg)")
    ax.set_ylabel(r"$\Gamma$ (peak of $|\ddot z|/g$)")
    ax.set_title(f"f = {ds.attrs.get('f', float('nan')):g} Hz, drive {ds.attrs.get('drive', '')}")
    return {"fig": fig, "ax": ax, "image": image, "legend": legend}


@plot_on_axes(figsize=(COLUMN_WIDTH, COLUMN_WIDTH * 0.85), layout="constrained")
def plot_boundaries(
    results: dict[str, Any],
    *,
    periods: tuple[int, ...] = (2, 3),
    orbit_class: str = "II",
    ax: Any = None,
    against: str = "f",
) -> dict[str, Any]:
    """Class II region boundaries of several parameter sets, against f or Gamma~.

    Parameters
    ----------
    results : dict
        Label -> :class:`~wetgranular.sweep.regions.Boundaries` (one per parameter set).
    periods : tuple of int
        Periodicities to draw.
    orbit_class : {'I', 'II'}
        Class of the regions drawn.
    ax : matplotlib.axes.Axes, optional
    against : {'f', 'gamma_tilde'}
        Abscissa: frequency (Hz) or Gamma~ = f^2 (H-h)/g.

    Returns
    -------
    dict
        Artists per (label, period), plus ``ax`` and ``fig``.
    """
    fig = ax.figure
    markers = ["-", "--", "-.", ":"]
    art: dict[str, Any] = {"ax": ax, "fig": fig}
    for s, (label, b) in enumerate(results.items()):
        p = b.params

        def x_of_f(fv, p=p):
            return fv if against == "f" else float(p.gamma_tilde(fv))

        for k in periods:
            regs = b.select(periodicity=k, orbit_class=orbit_class)
            if not regs:
                continue
            reg = max(regs, key=lambda r: r.n_cells)
            l1, l2 = _edge_lines(
                ax, reg, x_of_f, period_colour(k), f"{label}: {k}", b.gamma_min, b.gamma_max
            )
            l1.set_linestyle(markers[s % 4])
            l2.set_linestyle(markers[s % 4])
            art[(label, k)] = (l1, l2)
    if against == "f":
        ax.set_xlabel("frequency $f$ (Hz)")
    else:
        ax.set_xlabel(r"$\tilde\Gamma = f^2 (H-h)/g$")
    ax.set_ylabel(r"$\Gamma$")
    ax.legend(frameon=False, ncol=2, title=f"set: class {orbit_class} period")
    return art


@plot_on_axes(
    figsize=(COLUMN_WIDTH * 2, COLUMN_WIDTH * 0.85),
    ncols=2,
    axes_arg="axes",
    layout="constrained",
    sharey=True,
)
def plot_collapse(
    results: dict[str, Any],
    *,
    periods: tuple[int, ...] = (2, 3),
    orbit_class: str = "II",
    axes: Any = None,
) -> dict[str, Any]:
    """Two panels: class II boundaries against f and against Gamma~ (the collapse)."""
    a1, a2 = axes
    fig = a1.figure
    plot_boundaries(results, periods=periods, orbit_class=orbit_class, ax=a1, against="f")
    plot_boundaries(
        results, periods=periods, orbit_class=orbit_class, ax=a2, against="gamma_tilde"
    )
    a2.set_ylabel("")
    from ..model.theory import critical_gamma_tilde

    for k in periods:
        a2.axvline(float(critical_gamma_tilde(k + 1)), color=period_colour(k), lw=0.6, ls=":")
    a1.set_title("against frequency")
    a2.set_title(r"against $\tilde\Gamma$ (dotted: $\tilde\Gamma_c = T^2/8$)")
    return {"fig": fig, "axes": (a1, a2)}
