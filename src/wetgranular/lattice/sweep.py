"""Gamma sweep of the lattice: rotation frequency and kink speed against Gamma, and the figure."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ..model.params import Params
from .analysis import analyse
from .model import run_lattice
from .params import LatticeParams

__all__ = ["gamma_sweep", "sweep_figure"]


def gamma_sweep(
    params: Params,
    f: float,
    gammas: Any,
    lattice: LatticeParams | None = None,
    *,
    cycles: int = 300,
    init: str = "spiral",
    k: int | None = 3,
    seed: int = 1,
) -> list[dict[str, Any]]:
    """Run the lattice at each Gamma and return the analysis summaries (tracks dropped).

    Parameters
    ----------
    params : Params
        Model parameters.
    f : float
        Drive frequency (Hz).
    gammas : array_like
        Peak accelerations.
    lattice : LatticeParams, optional
        Lattice settings.
    cycles : int
        Cycles per run.
    init : str
        Initial state (``spiral``: k sectors meeting at the axis).
    k : int, optional
        Phases of the start and the analysis.
    seed : int
        Random seed.

    Returns
    -------
    list of dict
        One summary per Gamma (see :func:`wetgranular.lattice.analysis.analyse`), with
        ``model_period`` and ``model_class`` of :func:`wetgranular.periodicity` added.
    """
    from ..model.point import periodicity

    out = []
    for g in np.atleast_1d(np.asarray(gammas, dtype=float)):
        run = run_lattice(params, f, float(g), lattice, cycles=cycles, init=init, k=k, seed=seed)
        s = analyse(run, k, period_tol=1e-4)
        s.pop("tracks", None)
        pt = periodicity(params, f, float(g))
        s["model_period"] = pt.attractor_period
        s["model_class"] = pt.orbit_class
        s["wall_time_s"] = run.wall_time
        out.append(s)
    return out


def sweep_figure(rows: list[dict[str, Any]], path: str | os.PathLike) -> Path:
    """Two panels: rotation frequency (Hz) and mean kink speed (mm/s) against Gamma."""
    from ..plotting.figure import close_figure, new_figure, save_figure

    g = np.array([r["gamma"] for r in rows])
    rot = np.array(
        [
            np.nan if r["rotation_frequency_hz"] is None else r["rotation_frequency_hz"]
            for r in rows
        ],
        dtype=float,
    )
    sp = np.array(
        [
            np.nan if r["mean_front_speed_m_per_s"] is None else r["mean_front_speed_m_per_s"]
            for r in rows
        ],
        dtype=float,
    )
    tips = np.array([r["n_tips"] for r in rows])
    fig, axes = new_figure((7.0, 2.9), 1, 2, layout="constrained")
    ax = axes[0]
    ax.plot(g, np.abs(rot), "o-")
    for gi, ri, ti in zip(g, np.abs(rot), tips, strict=True):
        ax.annotate(
            f"{ti} tips",
            (gi, ri if np.isfinite(ri) else 0.0),
            fontsize=7,
            textcoords="offset points",
            xytext=(2, 4),
        )
    ax.set_xlabel("\u0393")
    ax.set_ylabel("|rotation frequency| (Hz)")
    ax.set_title("spiral/defect rotation (median over tips)", fontsize=7)
    ax = axes[1]
    ax.plot(g, sp * 1e3, "s-", color="C1")
    ax.set_xlabel("\u0393")
    ax.set_ylabel("mean kink speed (mm/s)")
    ax.set_title("mean |normal velocity| of the kinks", fontsize=7)
    f = rows[0]["drive_frequency_hz"] if rows else float("nan")
    fig.suptitle(f"lattice of bouncing columns, preset A, f = {f:g} Hz", fontsize=8)
    try:
        save_figure(fig, path)
    finally:
        close_figure(fig)
    return Path(path)
