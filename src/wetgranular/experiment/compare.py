"""Model against experiment: pattern onsets against the model's class II regions.

Standing waves lock at period 2 and spirals at period 3 (:doc:`/guide/experiment`,
:doc:`/guide/patterns`), so their observed Gamma ranges are compared with the model's class II
(lid-touching) period-2 and period-3 regions.  Both are drawn in the Gamma - Gamma~ plane, Gamma~ =
f^2 (H - h) / g, where the class II boundaries of different parameter sets collapse
(:doc:`/guide/model`).

The model side is a coarse periodicity diagram per parameter set
(:func:`wetgranular.diagram` on a grid uniform in Gamma~) and its regions
(:func:`wetgranular.boundaries`).  By default the model is swept the way each observation
was (its ``direction`` column): an ``up`` onset is held against the model's continuation with
Gamma stepped up, a ``down`` onset against the one stepped down (the model's hysteresis;
edges on the grid, since a bisection from rest would leave the continuation's attractor), and
every observed onset is placed on the model's observables there (lid impact velocity,
dissipated energy, ...: :mod:`.onset_observables`, the continuation along the observed
frequency up to the onset).  ``by_direction=False`` is the former comparison: one diagram from
rest, its edges refined by bisection, the observations pooled over both directions.  The
experimental Gamma~ of an observation uses the parameter set of the experiment: the
``preset`` column of the CSV if present, else ``experiment_preset`` (by default the first
parameter set compared).
"""

from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass, field

import numpy as np

from ..base.errors import InputError, bad_value
from ..plotting.figure import plot_on_axes
from ..plotting.style import STATE_COLORS
from .observations import Observations
from .onset_observables import load_params, onset_observables
from .stability import stability_diagram

__all__ = [
    "PATTERN_PERIODS",
    "ModelBoundary",
    "ExperimentOnset",
    "Comparison",
    "model_class2_boundaries",
    "compare",
    "plot_compare",
]

log = logging.getLogger(__name__)

#: Periodicity locked by each pattern state.
PATTERN_PERIODS = {"standing_waves": 2, "spirals": 3}


@dataclass
class ModelBoundary:
    """Edges of one class II region of the model.

    Attributes
    ----------
    preset : str
        Parameter set label.
    periodicity : int
        Attractor periodicity of the region.
    f : numpy.ndarray
        Frequencies of the edges (Hz).
    gamma_tilde : numpy.ndarray
        Gamma~ = f^2 (H - h) / g of the edges (dimensionless).
    gamma_low, gamma_high : numpy.ndarray
        Lower and upper Gamma edge (dimensionless).
    gamma_tilde_c : float or None
        Onset Gamma~ of the region.
    direction : str or None
        ``up`` / ``down``: the region of the model's continuation in that direction; None:
        of the diagram from rest.
    """

    preset: str
    periodicity: int
    f: np.ndarray
    gamma_tilde: np.ndarray
    gamma_low: np.ndarray
    gamma_high: np.ndarray
    gamma_tilde_c: float | None = None
    direction: str | None = None

    def to_dict(self) -> dict:
        """Plain dict for JSON."""
        return {
            "preset": self.preset,
            "periodicity": self.periodicity,
            "direction": self.direction,
            "gamma_tilde_c": self.gamma_tilde_c,
            "edges": [
                {
                    "f": float(a),
                    "gamma_tilde": float(b),
                    "gamma_low": float(c),
                    "gamma_high": float(d),
                }
                for a, b, c, d in zip(
                    self.f, self.gamma_tilde, self.gamma_low, self.gamma_high, strict=True
                )
            ],
        }


@dataclass
class ExperimentOnset:
    """Observed Gamma range of a pattern state at one frequency (pooled over runs).

    Attributes
    ----------
    preset : str
        Parameter set of the experiment (for Gamma~).
    state : str
        ``standing_waves`` or ``spirals``.
    f, gamma_tilde : float
        Frequency (Hz) and Gamma~.
    onset, onset_err : float
        Lowest Gamma at which the state is seen, and its uncertainty.
    end, end_err : float
        Highest Gamma at which it is seen, and its uncertainty.
    model_low : float
        The model's class II lower edge of the matching periodicity interpolated at this
        Gamma~ (same parameter set, the continuation of the same direction), NaN where the
        model has none.
    direction : str
        ``up`` or ``down`` (the sweep direction of the observation), ``all`` when pooled.
    model_state : str or None
        State of the model's attractor at the onset (the continuation in ``direction``
        along ``f`` up to ``onset``); None when pooled.
    model_period : int or None
        Its attractor period (cycles).
    observables : dict
        The model's observables there (:data:`wetgranular.model.attractors.OBSERVABLES`,
        SI; None where not defined); empty when pooled.
    """

    preset: str
    state: str
    f: float
    gamma_tilde: float
    onset: float
    onset_err: float
    end: float
    end_err: float
    model_low: float = math.nan
    direction: str = "all"
    model_state: str | None = None
    model_period: int | None = None
    observables: dict = field(default_factory=dict)

    @property
    def deviation(self) -> float:
        """Return onset - model_low (NaN without a model edge)."""
        return self.onset - self.model_low


@dataclass
class Comparison:
    """Experimental onsets and model class II boundaries of several parameter sets."""

    onsets: list[ExperimentOnset] = field(default_factory=list)
    model: list[ModelBoundary] = field(default_factory=list)
    presets: list[str] = field(default_factory=list)

    def to_dataframe(self):
        """Observed onsets with the model's edge at the same Gamma~, as a DataFrame.

        The observables at each onset are columns of their own (``lid_impact_velocity``, ...).
        """
        import pandas as pd

        rows = []
        for r in self.to_dict()["experiment"]:
            obs = r.pop("observables")
            rows.append({**r, **obs})
        return pd.DataFrame(rows)

    def __repr__(self) -> str:
        states = sorted({o.state for o in self.onsets})
        return (
            f"Comparison({len(self.onsets)} observed onsets of {states}, "
            f"{len(self.model)} model regions of {self.presets})"
        )

    def to_dict(self) -> dict:
        """JSON-ready form."""
        from ..model.attractors import OBSERVABLE_UNITS

        return {
            "units": {
                "f": "Hz",
                "gamma_tilde": "1",
                "onset": "1",
                "end": "1",
                "gamma_low": "1",
                "gamma_high": "1",
                "model_period": "cycle",
                **{k: v[0] for k, v in OBSERVABLE_UNITS.items()},
            },
            "presets": self.presets,
            "experiment": [
                {
                    "preset": o.preset,
                    "state": o.state,
                    "direction": o.direction,
                    "f": o.f,
                    "gamma_tilde": o.gamma_tilde,
                    "onset": o.onset,
                    "onset_err": o.onset_err,
                    "end": o.end,
                    "end_err": o.end_err,
                    "model_class2_low": o.model_low,
                    "deviation": o.deviation,
                    "model_state": o.model_state,
                    "model_period": o.model_period,
                    "observables": dict(o.observables),
                }
                for o in self.onsets
            ],
            "model": [m.to_dict() for m in self.model],
        }


def model_class2_boundaries(
    params,
    *,
    label: str = "",
    periods=(2, 3),
    gamma=None,
    gamma_tilde=None,
    refine: bool = True,
    directions=None,
) -> list[ModelBoundary]:
    """Class II regions of the given periodicities from a coarse model diagram.

    Parameters
    ----------
    params : Params or str
        Parameter set or preset name.
    label : str
        Label of the set in the results (default: the preset name).
    periods : tuple of int
        Periodicities to keep.
    gamma : array_like, optional
        Gamma grid (default 5 to 40 in steps of 0.1).
    gamma_tilde : array_like, optional
        Gamma~ grid; the frequencies are f = sqrt(Gamma~ g / (H - h)) (default 0.3 to 5 in
        steps of 0.05).
    refine : bool
        Refine the edges by bisection on the model (the diagram from rest only: a
        bisection classifies from rest, which is not a continuation's attractor).
    directions : sequence of {"up", "down"}, optional
        The model's continuations in Gamma (:func:`wetgranular.diagram` with
        ``continuation``), one set of regions per direction (``direction`` set); None: the
        diagram from rest.

    Returns
    -------
    list of ModelBoundary
        One per class II region of a kept periodicity (a periodicity may have several).
    """
    from ..model.attractors import direction_view
    from ..sweep.diagram import diagram

    p = load_params(params)
    label = label or str(params)
    gam = np.arange(5.0, 40.0001, 0.1) if gamma is None else np.asarray(gamma, float)
    gt = np.arange(0.3, 5.0001, 0.05) if gamma_tilde is None else np.asarray(gamma_tilde, float)
    if gt.size < 2 or np.any(gt <= 0) or np.any(np.diff(gt) <= 0):
        raise bad_value("gamma_tilde", gt.tolist(), "an increasing grid of values > 0")
    g = p.options.gravity
    f = np.sqrt(gt * g / p.L)
    if not directions:
        ds = diagram(p, f=f, gamma=gam, progress=False)
        return _class2_regions(ds, p, label, periods, refine, None)
    dirs = [d for d in ("up", "down") if d in set(directions)]
    if len(dirs) != len(set(directions)):
        raise bad_value("directions", list(directions), "up and/or down")
    cont = dirs[0] if len(dirs) == 1 else "both"
    ds = diagram(p, f=f, gamma=gam, progress=False, continuation=cont)
    out = []
    for d in dirs:
        out += _class2_regions(direction_view(ds, d), p, label, periods, False, d)
    return out


def _class2_regions(ds, p, label, periods, refine, direction) -> list[ModelBoundary]:
    from ..sweep.regions import boundaries

    b = boundaries(ds, params=p, refine=refine)
    out = []
    for r in b.regions:
        if r.orbit_class != "II" or r.periodicity not in periods or not r.edges:
            continue
        fe = np.array([e.f for e in r.edges])
        out.append(
            ModelBoundary(
                preset=label,
                periodicity=int(r.periodicity),
                f=fe,
                gamma_tilde=np.asarray(p.gamma_tilde(fe), float),
                gamma_low=np.array([e.gamma_low for e in r.edges]),
                gamma_high=np.array([e.gamma_high for e in r.edges]),
                gamma_tilde_c=r.gamma_tilde_c,
                direction=direction,
            )
        )
    log.info(
        "preset %s%s: %d class II regions of periods %s",
        label,
        f" ({direction})" if direction else "",
        len(out),
        periods,
    )
    return out


def _model_low_at(
    model: list[ModelBoundary], preset: str, period: int, gt: float, direction: str | None = None
) -> float:
    """The lowest model lower edge at ``gt`` (regions of ``direction`` when given)."""
    best = math.nan
    for m in model:
        if m.preset != preset or m.periodicity != period or m.gamma_tilde.size == 0:
            continue
        if direction is not None and m.direction not in (direction, None):
            continue
        x = m.gamma_tilde
        if m.gamma_tilde.size == 1:
            ok = abs(gt - x[0]) <= 1e-9 * max(1.0, x[0])
            val = float(m.gamma_low[0]) if ok else math.nan
        elif x[0] <= gt <= x[-1]:
            val = float(np.interp(gt, x, m.gamma_low))
        else:
            val = math.nan
        if math.isfinite(val) and not (math.isfinite(best) and best <= val):
            best = val
    return best


def compare(
    obs: Observations,
    presets,
    *,
    experiment_preset=None,
    gamma=None,
    gamma_tilde=None,
    refine: bool = True,
    progress: bool | None = None,
    by_direction: bool = True,
    step: float = 0.05,
    gamma_max: float = 40.0,
    force: bool = False,
) -> Comparison:
    """Compare observed pattern onsets with the model's class II boundaries.

    Parameters
    ----------
    obs : Observations
        Observation table.
    presets : sequence of str
        Parameter sets (preset names or TOML files) whose model boundaries are drawn.
    experiment_preset : str, optional
        Parameter set of the experiment for rows without a ``preset`` column value
        (default: the first of ``presets``).
    gamma, gamma_tilde, refine
        Model grid, see :func:`model_class2_boundaries` (``refine`` applies to
        ``by_direction=False`` only).
    progress : bool, optional
        Progress over the parameter sets (:func:`wetgranular.base.io.progress_bar`).
    by_direction : bool
        Use the table's ``direction`` column: each onset against the model's continuation
        in the same direction, and placed on the model's observables there (see the module
        docstring).  False: the diagram from rest, the directions pooled, no observables.
    step, gamma_max, force
        The continuations along the observed frequencies to each onset
        (:func:`wetgranular.experiment.onset_observables.onset_observables`).

    Returns
    -------
    Comparison
        Experimental onsets (with the model's lower edge at the same Gamma~ and the
        observables at the onset) and model boundaries.

    Raises
    ------
    InputError
        No parameter set, a set given twice, or observations without the pattern states
        compared.
    """
    presets = [str(x) for x in presets]
    if not presets:
        raise bad_value("preset", presets, "at least one parameter set (A, B, C, D or a TOML)")
    if len(set(presets)) != len(presets):
        raise bad_value("preset", presets, "distinct parameter sets")
    default_exp = str(experiment_preset or presets[0])
    for name in [*presets, default_exp, *[x for x in obs.presets if x]]:
        load_params(name)  # validate every parameter set before the model runs
    from ..base.io import progress_bar

    directions = sorted({s.direction for s in obs.sweeps}, key=("up", "down").index)
    placed: dict = {}
    if by_direction:
        # checks step and the size of the continuations before any model runs
        for r in onset_observables(
            obs, experiment_preset=default_exp, step=step, gamma_max=gamma_max, force=force
        ):
            placed[(r.preset, r.state, r.direction, r.f)] = r
    model = []
    with progress_bar(len(presets), progress, "compare", "preset") as bar:
        for name in presets:
            model += model_class2_boundaries(
                name,
                label=name,
                gamma=gamma,
                gamma_tilde=gamma_tilde,
                refine=refine,
                directions=directions if by_direction else None,
            )
            bar.update(1)
    onsets = []
    for exp_preset in obs.presets:
        label = exp_preset or default_exp
        p = load_params(label)
        diag = stability_diagram(obs.select(preset=exp_preset))
        for state, k in PATTERN_PERIODS.items():
            for direction in directions if by_direction else ["all"]:
                lo = {b.f: b for b in diag.get(state, "lower", direction)}
                hi = {b.f: b for b in diag.get(state, "upper", direction)}
                for f in sorted(lo):
                    gt = float(p.gamma_tilde(f))
                    end = hi.get(f)
                    at = placed.get((str(label), state, direction, float(f)))
                    onsets.append(
                        ExperimentOnset(
                            preset=label,
                            state=state,
                            f=f,
                            gamma_tilde=gt,
                            onset=lo[f].gamma,
                            onset_err=lo[f].uncertainty,
                            end=math.nan if end is None else end.gamma,
                            end_err=math.nan if end is None else end.uncertainty,
                            model_low=_model_low_at(
                                model, label, k, gt, direction if by_direction else None
                            ),
                            direction=direction,
                            model_state=None if at is None else at.model_state,
                            model_period=None if at is None else at.model_period,
                            observables={} if at is None else dict(at.observables),
                        )
                    )
    if not onsets:
        raise InputError(
            "the observations contain neither standing_waves nor spirals: "
            "nothing to compare with the model"
        )
    return Comparison(onsets, model, presets)


def main_regions(model: list[ModelBoundary], *, min_share: float = 0.25) -> list[ModelBoundary]:
    """The model regions worth drawing, without the small fragments near a tongue's edge.

    Per parameter set, periodicity and direction, the regions with at least 3 edges and at
    least ``min_share`` of the edges of the largest one.
    """
    best: dict[tuple, int] = {}
    for m in model:
        key = (m.preset, m.periodicity, m.direction)
        best[key] = max(best.get(key, 0), m.f.size)
    return [
        m
        for m in model
        if m.f.size >= 3 and m.f.size >= min_share * best[(m.preset, m.periodicity, m.direction)]
    ]


_LINESTYLES = ("-", "--", ":", "-.")
_MARKERS = ("o", "s", "D", "^", "v", "P")


@plot_on_axes(figsize=(7.0, 4.6), pyplot=False, layout="constrained")
def plot_compare(comp: Comparison, ax=None, *, title: str | None = None) -> dict:
    """Gamma against Gamma~: model class II period-2/3 regions and observed onsets.

    Model regions are translucent bands between their lower and upper edges (green for
    period 2, red for period 3; one line style per parameter set); observed onsets are filled
    markers and ends open markers, with error bars, in the colour of the state.

    Returns
    -------
    dict
        ``{"ax": ax, "model": [...], "experiment": [...]}``.
    """
    colors = {2: STATE_COLORS["standing_waves"], 3: STATE_COLORS["spirals"]}
    model_art, exp_art = [], []
    labelled = set()
    for m in main_regions(comp.model):
        i = comp.presets.index(m.preset) if m.preset in comp.presets else 0
        ls = _LINESTYLES[i % len(_LINESTYLES)]
        c = colors.get(m.periodicity, "k")
        key = (m.preset, m.periodicity, m.direction)
        way = f" ({m.direction})" if m.direction else ""
        lab = (
            None if key in labelled else f"model {m.preset}{way}: class II period {m.periodicity}"
        )
        labelled.add(key)
        if m.direction == "down":  # the down sweep: its own line style
            ls = _LINESTYLES[(i + 1) % len(_LINESTYLES)]
        x = m.gamma_tilde
        if x.size == 1:
            model_art.append(
                ax.vlines(x, m.gamma_low, m.gamma_high, color=c, ls=ls, lw=2, label=lab)
            )
            continue
        model_art.append(ax.fill_between(x, m.gamma_low, m.gamma_high, color=c, alpha=0.12))
        model_art.append(ax.plot(x, m.gamma_low, color=c, ls=ls, lw=1.5, label=lab)[0])
        model_art.append(ax.plot(x, m.gamma_high, color=c, ls=ls, lw=0.8)[0])
    exp_presets = sorted({o.preset for o in comp.onsets})
    for state in PATTERN_PERIODS:
        for j, ep in enumerate(exp_presets):
            pts = [o for o in comp.onsets if o.state == state and o.preset == ep]
            if not pts:
                continue
            c = STATE_COLORS[state]
            mk = _MARKERS[j % len(_MARKERS)]
            x = np.array([o.gamma_tilde for o in pts])
            exp_art.append(
                ax.errorbar(
                    x,
                    [o.onset for o in pts],
                    yerr=[o.onset_err for o in pts],
                    fmt=mk,
                    color=c,
                    ms=6,
                    capsize=2,
                    label=f"experiment ({ep}): {state.replace('_', ' ')} onset",
                )
            )
            exp_art.append(
                ax.errorbar(
                    x,
                    [o.end for o in pts],
                    yerr=[o.end_err for o in pts],
                    fmt=mk,
                    color=c,
                    mfc="none",
                    ms=6,
                    capsize=2,
                    lw=0.8,
                )
            )
    ax.set_xlabel(r"$\tilde\Gamma = f^2 (H - h) / g$")
    ax.set_ylabel(r"$\Gamma$")
    from matplotlib.lines import Line2D

    handles, _ = ax.get_legend_handles_labels()
    handles += [
        Line2D([], [], color="0.3", lw=1.5, label="model lower edge (thick), upper (thin)"),
        Line2D([], [], ls="none", marker="o", color="0.3", label="observed onset"),
        Line2D([], [], ls="none", marker="o", mfc="none", color="0.3", label="observed end"),
    ]
    ax.legend(
        handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False
    )
    if title:
        ax.set_title(title)
    return {"ax": ax, "model": model_art, "experiment": exp_art}


def summary_lines(comp: Comparison) -> list[str]:
    """Concise text summary: one line per pattern state and model parameter set.

    Each line gives the observed onsets (frequency range, Gamma~ range) and, where the model
    has the matching class II region at the same Gamma~, the mean observed-minus-model
    onset and its largest magnitude.
    """
    lines = []
    for state, k in PATTERN_PERIODS.items():
        pts = [o for o in comp.onsets if o.state == state]
        if not pts:
            continue
        fs = [o.f for o in pts]
        gts = [o.gamma_tilde for o in pts]
        for preset in comp.presets:
            dev = np.array(
                [
                    o.onset
                    - _model_low_at(
                        comp.model,
                        preset,
                        k,
                        o.gamma_tilde,
                        None if o.direction == "all" else o.direction,
                    )
                    for o in pts
                ]
            )
            ok = np.isfinite(dev)
            regions = [
                m for m in main_regions(comp.model) if m.preset == preset and m.periodicity == k
            ]
            gc = [m.gamma_tilde_c for m in regions if m.gamma_tilde_c is not None]
            model_txt = (
                f"model {preset} class II period {k} from Gamma~ = {min(gc):.2f}"
                if gc
                else f"model {preset}: no class II period-{k} region on the grid"
            )
            if ok.any():
                cmp_txt = (
                    f"observed - model onset {np.mean(dev[ok]):+.2f} (max |.| "
                    f"{np.max(np.abs(dev[ok])):.2f}) at {int(ok.sum())}/{len(pts)} frequencies"
                )
            else:
                cmp_txt = "no model edge at the observed Gamma~"
            lines.append(
                f"{state.replace('_', ' ')} (k={k}): observed f = {min(fs):g}..{max(fs):g} Hz, "
                f"Gamma~ = {min(gts):.2f}..{max(gts):.2f}, onset Gamma "
                f"{min(o.onset for o in pts):.1f}..{max(o.onset for o in pts):.1f}; "
                f"{model_txt}; {cmp_txt}"
            )
    return lines


def analyse_compare(
    observations,
    presets,
    *,
    experiment_preset=None,
    gamma=None,
    gamma_tilde=None,
    refine: bool = True,
    figure=None,
    title: str | None = None,
    progress: bool | None = None,
    by_direction: bool = True,
    step: float = 0.05,
    force: bool = False,
):
    """Compare a states table with the model (``wetgranular compare``).

    Parameters
    ----------
    observations : path or Observations
        The states table.
    presets : sequence of str
        Parameter sets of the model.
    experiment_preset, gamma, gamma_tilde, refine, progress, by_direction, step, force
        See :func:`compare`.
    figure : path, optional
        Figure (``.png`` at 300 dpi plus ``.pdf``, or ``.pdf``/``.svg``).
    title : str, optional
        Figure title (default names the table and the parameter sets).

    Returns
    -------
    Report
        :meth:`Comparison.to_dict` and the concise :func:`summary_lines`.
    """
    from pathlib import Path

    from ._io import check_outputs
    from .figures import save_figure
    from .observations import Observations, load_observations
    from .workflows import FIGURE_SUFFIXES, Report

    check_outputs(
        ("figure", figure, FIGURE_SUFFIXES),
        inputs={"observations": observations}
        if isinstance(observations, (str, os.PathLike))
        else None,
    )
    obs = (
        observations if isinstance(observations, Observations) else load_observations(observations)
    )
    comp = compare(
        obs,
        presets,
        experiment_preset=experiment_preset,
        gamma=gamma,
        gamma_tilde=gamma_tilde,
        refine=refine,
        progress=progress,
        by_direction=by_direction,
        step=step,
        force=force,
    )
    outputs: list[str] = []
    if figure:
        names = ", ".join(comp.presets)
        res = plot_compare(
            comp,
            title=title or f"{Path(obs.source).name} against the model ({names}), class II",
        )
        outputs += save_figure(res["ax"].figure, figure)
    data = comp.to_dict()
    data["outputs"] = outputs
    return Report(
        data,
        summary_lines(comp) + onset_lines(comp) + [f"wrote {o}" for o in outputs],
        outputs,
    )


def onset_lines(comp: Comparison) -> list[str]:
    """One line per observed onset placed on the model's observables (empty when pooled)."""
    rows = [o for o in comp.onsets if o.model_state is not None]
    if not rows:
        return []
    out = [
        "onsets on the model's observables (continuation in the sweep's direction):",
        "  preset state           dir   f_Hz    Gamma   model        v_lid(m/s)  E_diss(J/kg)",
    ]
    for o in rows:
        v = o.observables.get("lid_impact_velocity")
        e = o.observables.get("dissipated_energy")
        out.append(
            f"  {o.preset:<6} {o.state:<15} {o.direction:<5} {o.f:<7.4g} {o.onset:<7.4g} "
            f"{o.model_state[:8]:<8} {str(o.model_period):<3} "
            f"{'-' if v is None else f'{v:.4g}':<11} {'-' if e is None else f'{e:.4g}'}"
        )
    return out
