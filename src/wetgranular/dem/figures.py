"""DEM against the model at one point: the layer's centre of mass over the model's particle."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from ..plotting.figure import close_figure, plot_on_axes
from ..plotting.style import COLUMN_WIDTH

__all__ = ["plot_dem_point", "point_figure"]


def _dem_period(row: dict) -> str:
    """The DEM's period with its evidence when the row has it ("1 (seen 6 times, low)")."""
    from .analysis import describe_period

    conf = row.get("dem_period_confidence")
    if conf is None:
        return str(row.get("dem_attractor_period"))
    return describe_period(
        row.get("dem_attractor_period"), int(row.get("dem_periods_seen") or 0), conf
    )


@plot_on_axes(
    figsize=(COLUMN_WIDTH * 2.0, COLUMN_WIDTH * 1.5),
    nrows=2,
    axes_arg="axes",
    layout="constrained",
    sharex=True,
    gridspec_kw={"height_ratios": [2.2, 1.0]},
)
def plot_dem_point(params: Any, tr: Any, row: dict | None = None, axes: Any = None) -> dict:
    """Draw a DEM trajectory over the model's trajectory (aligned by whole cycles).

    Top: lab-frame positions in mm against drive cycles: bottom and lid, the model's particle
    (lid at L = H - h), the DEM's centre of mass minus its rest height (so it rides on the
    bottom when the layer rests) and, dashed, the level at which the DEM layer's top meets
    the lid (lid - (H - h_DEM)).  Bottom: the DEM's normal forces on bottom and lid over the
    layer's weight.

    Parameters
    ----------
    params : Params
    tr : DemTrajectory
    row : dict, optional
        The comparison row (for the title).
    axes : pair of Axes, optional

    Returns
    -------
    dict
        Artists by name plus ``"fig"`` and ``"axes"``.
    """
    from .analysis import align_model

    fig = axes[0].figure
    ax, axf = axes
    mm = 1e3
    period = row.get("model_attractor_period", row.get("model_period")) if row else None
    t, zm, shift = align_model(params, tr, period)
    u = tr.cycles
    art: dict[str, Any] = {"fig": fig, "axes": axes}
    art["bottom"] = ax.plot(u, tr.bottom * mm, color="0.2", lw=1.0, label="bottom")[0]
    art["lid"] = ax.plot(
        u, (tr.bottom + params.L) * mm, color="0.45", lw=1.0, label="lid (model, L = H - h)"
    )[0]
    h_dem = float(tr.meta["h"])
    art["lid_dem"] = ax.plot(
        u,
        (tr.lid + params.container_height - h_dem) * mm,
        color="0.45",
        lw=0.8,
        ls="--",
        label="lid - h_DEM",
    )[0]
    art["model"] = ax.plot(
        u, zm * mm, color="C0", lw=1.3, label=f"model particle (shift {shift} cycles)"
    )[0]
    art["dem"] = ax.plot(
        u,
        (tr.com - float(tr.meta["com_rest"])) * mm,
        color="C3",
        lw=1.3,
        label="DEM centre of mass - rest",
    )[0]
    ax.set_ylabel("z (mm)")
    # legends beside the panels, never on the curves
    art["legend"] = ax.legend(
        loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="x-small", frameon=False
    )
    if row:
        ax.set_title(
            f"f = {row['f']:g} Hz, Gamma = {row['gamma']:g}: model {row['model_state']} "
            f"T={row['model_attractor_period']} class {row['model_orbit_class']}; "
            f"DEM {row['dem_state']} T={_dem_period(row)} class {row['dem_orbit_class']}",
            fontsize="small",
        )
    mg = float(tr.meta["mass"]) * float(tr.meta.get("gravity", 9.81))
    art["f_bottom"] = axf.plot(u, tr.force_bottom / mg, color="0.2", lw=0.8, label="bottom")[0]
    art["f_lid"] = axf.plot(u, tr.force_lid / mg, color="C2", lw=0.8, label="lid")[0]
    axf.set_ylabel("force / mg")
    axf.set_xlabel("drive cycles")
    art["legend_forces"] = axf.legend(
        loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="x-small", frameon=False
    )
    lo = max(0.0, math.floor(u[-1] / 3.0))
    ax.set_xlim(lo, u[-1])
    return art


def point_figure(params: Any, tr: Any, row: dict, path: str | Path) -> Path:
    """Write :func:`plot_dem_point` to ``path`` (atomically) and close the figure."""
    from ..plotting import figure  # looked up at call time (one writer of figures)

    art = plot_dem_point(params, tr, row)
    try:
        return Path(figure.save_figure(art["fig"], path)[0])
    finally:
        close_figure(art["fig"])
