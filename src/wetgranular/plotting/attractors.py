"""Figures of issue 13: orbit (bifurcation) diagrams, coexistence maps, observable overlays."""

from __future__ import annotations

from typing import Any

import numpy as np

from .figure import cell_image, plot_on_axes
from .style import COLUMN_WIDTH, period_colour, use_style

__all__ = ["plot_bifurcation", "plot_coexistence", "overlay_observable"]

_WALL_COLOUR = {0: "#0087FF", 1: "#F04B69"}


@plot_on_axes(
    figsize=(COLUMN_WIDTH * 1.6, COLUMN_WIDTH * 1.9),
    nrows=3,
    axes_arg="axes",
    layout="constrained",
    sharex=True,
    gridspec_kw={"height_ratios": [3, 1, 1]},
)
def plot_bifurcation(bif: Any, *, axes: Any = None) -> dict[str, Any]:
    """Orbit diagram: impact phases against the swept parameter, period and Lyapunov panels.

    Bottom impacts blue, lid impacts red; filled where the layer then sticks to the wall,
    small dots where it leaves at once.  The lid line (first value with lid contact, solid),
    the class I sticking edges (dotted) and the period doublings (dashed) are marked in every
    panel and named in the legend.  The period panel has a log scale (base 2), so that
    periods 1-6 stay apart when a chaotic window reaches a period of 150.

    Parameters
    ----------
    bif : wetgranular.model.attractors.Bifurcation
    axes : sequence of three Axes, optional

    Returns
    -------
    dict
        ``fig``, ``axes`` and the scatter artists.
    """
    fig = axes[0].figure
    x = np.repeat(bif.values[:, None], bif.phase.shape[1], axis=1)
    art: dict[str, Any] = {"fig": fig, "axes": axes}
    for w in (0, 1):
        for stk, size in ((False, 0.6), (True, 2.5)):
            m = (bif.wall == w) & (bif.stuck == stk)
            if not m.any():
                continue
            label = ("bottom" if w == 0 else "lid") + (", sticks" if stk else "")
            art[label] = axes[0].scatter(
                x[m], bif.phase[m], s=size, color=_WALL_COLOUR[w], lw=0, label=label
            )
    axes[0].set_ylabel("impact phase (rad)")
    axes[0].set_ylim(0, float(np.nanmax(bif.phase)) if np.isfinite(bif.phase).any() else 6.3)
    per = np.where(bif.attractor_period > 0, bif.attractor_period, np.nan)
    axes[1].plot(bif.values, per, ".", ms=1.5, color="k")
    # log scale: periods 1-6 stay apart even when a chaotic window reaches 150
    axes[1].set_yscale("log", base=2)
    top = float(np.nanmax(per)) if np.isfinite(per).any() else 4.0
    ticks = [t for t in (1, 2, 3, 4, 6, 8, 12, 16, 32, 64, 128, 256) if t <= max(top, 4.0)]
    axes[1].set_yticks(ticks, [str(t) for t in ticks])
    axes[1].minorticks_off()
    axes[1].set_ylim(0.8, max(top, 4.0) * 1.25)
    axes[1].set_ylabel("period\n(log scale)")
    axes[2].plot(bif.values, bif.lyapunov, ".", ms=1.5, color="k")
    axes[2].axhline(0.0, color="0.5", lw=0.5)
    axes[2].set_ylabel("Lyapunov\n(1/cycle)")
    xlabel = r"peak acceleration $\Gamma$" if bif.parameter == "gamma" else r"frequency $f$ (Hz)"
    axes[2].set_xlabel(xlabel)
    marks = []
    if bif.lid_line is not None:
        marks.append(
            ("lid line (first lid contact)", dict(color="k", lw=0.8, ls="-"), [bif.lid_line])
        )
    if len(bif.class_edges):
        marks.append(("class I sticking edges", dict(color="k", lw=0.5, ls=":"), bif.class_edges))
    if bif.doublings:
        marks.append(
            (
                "period doublings",
                dict(color="0.4", lw=0.6, ls="--"),
                [d.value for d in bif.doublings],
            )
        )
    for ax in axes:
        for _, style, values in marks:
            for v in values:
                ax.axvline(v, **style)
    from matplotlib.lines import Line2D

    handles, _ = axes[0].get_legend_handles_labels()
    handles += [Line2D([], [], label=label, **style) for label, style, _ in marks]
    art["legend"] = axes[0].legend(
        handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, markerscale=3
    )
    fixed = f"f = {bif.fixed:g} Hz" if bif.parameter == "gamma" else rf"$\Gamma$ = {bif.fixed:g}"
    axes[0].set_title(fixed + (f", continuation {bif.continuation}" if bif.continuation else ""))
    return art


@plot_on_axes(figsize=(COLUMN_WIDTH * 1.45, COLUMN_WIDTH * 1.1), layout="constrained")
def plot_coexistence(ds, *, ax: Any = None, max_period: int = 16) -> dict[str, Any]:
    """Cells with more than one attractor, coloured by the pair of periods of the two largest.

    Each such cell is drawn in the colour of the largest basin's period (left half of the
    legend swatch) with a marker in the colour of the second's; cells with one attractor are
    white.  Needs a diagram computed with ``basins``.
    """
    from matplotlib.patches import Patch

    use_style()
    if "n_attractors" not in ds:
        from ..base.errors import InputError

        raise InputError("dataset is not allowed: it has no basins (compute it with --basins N)")
    fig = ax.figure
    f = ds["f"].values
    g = ds["gamma"].values
    na = ds["n_attractors"].values
    per = ds["basin_period"].values
    state = ds["basin_state"].values
    img = np.ones(na.shape + (3,))
    multi = na >= 2

    def colour(p: int, s: int) -> tuple[float, float, float]:
        if s == 3:
            return (0.15, 0.15, 0.15)
        if s == 0:
            return (0.8, 0.8, 0.8)
        if p < 1 or p > max_period:
            return (0.6, 0.6, 0.6)
        return period_colour(int(p))

    pairs: dict[tuple, int] = {}
    xs, ys, cs = [], [], []
    for i, j in zip(*np.nonzero(multi)):
        c1 = colour(int(per[i, j, 0]), int(state[i, j, 0]))
        c2 = colour(int(per[i, j, 1]), int(state[i, j, 1]))
        img[i, j] = c1
        xs.append(f[i])
        ys.append(g[j])
        cs.append(c2)
        key = (int(per[i, j, 0]), int(state[i, j, 0]), int(per[i, j, 1]), int(state[i, j, 1]))
        pairs[key] = pairs.get(key, 0) + 1
    art: dict[str, Any] = {"fig": fig, "ax": ax}
    art["image"] = cell_image(ax, img, f, g)
    f0, f1, g0, g1 = art["image"].get_extent()  # the cells' outer edges
    if xs:
        art["second"] = ax.scatter(xs, ys, s=1.0, c=cs, lw=0, marker="s")
    names = {0: "rest", 3: "chaotic", 4: "unresolved"}
    handles, labels = [], []
    for key, count in sorted(pairs.items(), key=lambda kv: -kv[1])[:10]:
        p1, s1, p2, s2 = key
        handles.append(
            (
                Patch(facecolor=colour(p1, s1), edgecolor="0.6", lw=0.3),
                Patch(facecolor=colour(p2, s2), edgecolor="0.6", lw=0.3),
            )
        )
        labels.append(f"{names.get(s1, p1)} + {names.get(s2, p2)} ({count})")
    from matplotlib.legend_handler import HandlerTuple

    if handles:
        art["legend"] = ax.legend(
            handles,
            labels,
            handler_map={tuple: HandlerTuple(ndivide=None, pad=0.0)},
            title="largest + second basin",
            loc="upper left",
            bbox_to_anchor=(1.01, 1.0),
            frameon=False,
        )
    frac = float(multi.mean()) if multi.size else 0.0
    ax.set_title(f"coexisting attractors: {100 * frac:.1f} % of cells")
    ax.set_xlim(f0, f1)
    ax.set_ylim(g0, g1)
    ax.set_xlabel("frequency $f$ (Hz)")
    ax.set_ylabel(r"peak acceleration $\Gamma$")
    return art


def overlay_observable(ax: Any, ds, name: str, *, levels: int = 6) -> Any:
    """Contour lines of an observable (e.g. ``lid_impact_velocity``) over a diagram axes."""
    from ..base.errors import InputError

    if name not in ds:
        raise InputError(
            f"overlay={name!r} is not allowed: the dataset has no such variable "
            "(compute the diagram with --observables)"
        )
    f = ds["f"].values
    g = ds["gamma"].values
    z = np.asarray(ds[name].values, dtype=float).T
    if not np.isfinite(z).any() or f.size < 2 or g.size < 2:
        return None
    cs = ax.contour(f, g, np.ma.masked_invalid(z), levels=levels, colors="k", linewidths=0.6)
    units = ds[name].attrs.get("units", "")
    ax.clabel(cs, fontsize=5, fmt=lambda v: f"{v:.3g}")
    ax.text(
        0.99,
        0.01,
        f"contours: {name} ({units})",
        transform=ax.transAxes,
        ha="right",
        va="bottom",
        fontsize=6,
    )
    return cs
