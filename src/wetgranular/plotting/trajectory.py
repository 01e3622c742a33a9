"""The classic bouncing-ball figure: particle, bottom and lid against time in periods."""

from __future__ import annotations

from typing import Any

from .figure import plot_on_axes
from .style import COLUMN_WIDTH

__all__ = ["plot_trajectory"]


@plot_on_axes(figsize=(COLUMN_WIDTH * 1.6, COLUMN_WIDTH), layout="constrained")
def plot_trajectory(traj: Any, ax: Any = None) -> dict[str, Any]:
    """Plot a :class:`~wetgranular.model.point.Trajectory`.

    Positions in mm against time in vibration periods; impacts marked (triangles: bottom,
    inverted triangles: lid) and stick intervals shaded (orange: bottom, green: lid; an
    interval shorter than 0.4 % of the window is widened to that, so that it shows).  The
    legend sits beside the axes.

    Parameters
    ----------
    traj : Trajectory
        Result of :func:`wetgranular.trajectory`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new column-width figure when None.

    Returns
    -------
    dict
        The artists by name, plus ``"ax"`` and ``"fig"``.
    """
    fig = ax.figure
    x = traj.periods
    mm = 1e3
    art: dict[str, Any] = {"ax": ax, "fig": fig}
    art["lid"] = ax.plot(x, traj.lid * mm, color="0.45", lw=1.2, label="lid")[0]
    art["bottom"] = ax.plot(x, traj.bottom * mm, color="k", lw=1.2, label="bottom")[0]
    art["particle"] = ax.plot(x, traj.z * mm, color="C0", lw=1.0, label="layer")[0]
    f = traj.f
    # stick intervals: shaded, at least 0.4 % of the window wide (a stick of a few
    # microseconds would be invisible), one legend entry per wall
    min_width = 0.004 * float(x[-1] - x[0]) if len(x) > 1 else 0.0
    shade = {"bottom": "#E69F00", "lid": "#009E73"}
    art["stuck"] = []
    labelled: set[str] = set()
    for wall, t0, t1 in traj.stick_intervals():
        a, b = t0 * f, t1 * f
        if b - a < min_width:
            mid = 0.5 * (a + b)
            a, b = mid - 0.5 * min_width, mid + 0.5 * min_width
        art["stuck"].append(
            ax.axvspan(
                a,
                b,
                color=shade.get(wall, "0.5"),
                alpha=0.35,
                lw=0,
                label=None if wall in labelled else "stuck on " + wall,
            )
        )
        labelled.add(wall)
    imp_b = [(e.time * f, e.position * mm) for e in traj.events if e.kind == "impact_bottom"]
    imp_l = [(e.time * f, e.position * mm) for e in traj.events if e.kind == "impact_lid"]
    if imp_b:
        art["impacts_bottom"] = ax.plot(
            *zip(*imp_b), "^", color="C3", ms=3.5, label="impact (bottom)"
        )[0]
    if imp_l:
        art["impacts_lid"] = ax.plot(*zip(*imp_l), "v", color="C4", ms=3.5, label="impact (lid)")[
            0
        ]
    ax.set_xlabel("time $t f$ (periods)")
    ax.set_ylabel("position $z$ (mm)")
    p = traj.params
    title = f"f = {traj.f:g} Hz, $\\Gamma$ = {traj.gamma:g}"
    if p is not None:
        title += f", n = {p.n:.2f}, rupture: {p.rupture}"
    ax.set_title(title)
    handles, labels = ax.get_legend_handles_labels()
    uniq = dict(zip(labels, handles))
    # beside the axes, never on the curves
    art["legend"] = ax.legend(
        uniq.values(), uniq.keys(), loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False
    )
    ax.set_xlim(x[0], x[-1])
    return art
