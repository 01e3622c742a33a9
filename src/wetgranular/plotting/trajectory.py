"""The classic bouncing-ball figure: particle, bottom and lid against time in periods."""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt

from .style import COLUMN_WIDTH, use_style

__all__ = ["plot_trajectory"]


def plot_trajectory(traj: Any, ax: Any = None) -> dict[str, Any]:
    """Plot a :class:`~wetgranular.model.point.Trajectory`.

    Positions in mm against time in vibration periods; impacts marked (triangles: bottom,
    inverted triangles: lid) and stick intervals shaded.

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
    use_style()
    if ax is None:
        fig, ax = plt.subplots(figsize=(COLUMN_WIDTH * 1.6, COLUMN_WIDTH))
    else:
        fig = ax.figure
    x = traj.periods
    mm = 1e3
    art: dict[str, Any] = {"ax": ax, "fig": fig}
    art["lid"] = ax.plot(x, traj.lid * mm, color="0.45", lw=1.2, label="lid")[0]
    art["bottom"] = ax.plot(x, traj.bottom * mm, color="k", lw=1.2, label="bottom")[0]
    art["particle"] = ax.plot(x, traj.z * mm, color="C0", lw=1.0, label="layer")[0]
    f = traj.f
    for k, (wall, t0, t1) in enumerate(traj.stick_intervals()):
        ax.axvspan(
            t0 * f,
            t1 * f,
            color="C1" if wall == "bottom" else "C2",
            alpha=0.15,
            lw=0,
            label=("stuck on " + wall) if k < 2 else None,
        )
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
    ax.legend(uniq.values(), uniq.keys(), loc="upper left", ncol=3, frameon=False)
    ax.set_xlim(x[0], x[-1])
    return art
