"""Stability diagrams from observations: where each state appears and disappears.

For each sweep (run, direction, frequency) and state, the *lower edge* is the lowest Gamma
and the *upper edge* the highest Gamma of the steps at which the state was recorded.  In a
``down`` sweep a state appears at its upper edge and disappears at its lower edge; in an
``up`` sweep the other way round.  A boundary is the mean of an edge over the runs; its
uncertainty is the Gamma step of the sweeps, or the spread over runs (sample standard
deviation) when that is larger.  An edge that coincides with the first or last step of a
sweep is *censored*: the true boundary lies beyond the swept range.
"""

from __future__ import annotations

import logging
import math
import os
from dataclasses import asdict, dataclass, field

import numpy as np

from ..base.errors import bad_value
from ..plotting.figure import plot_on_axes
from ..plotting.style import STATE_COLORS
from .observations import Observations, Sweep

__all__ = [
    "Boundary",
    "StabilityDiagram",
    "stability_diagram",
    "plot_stability",
    "analyse_stability",
    "STATE_COLORS",
    "state_color",
]

log = logging.getLogger(__name__)

#: An up-minus-down edge difference is called significant hysteresis beyond this many
#: standard deviations (the two edge uncertainties added in quadrature).
HYSTERESIS_SIGMAS = 2.0
#: Colours of user states (outside the vocabulary), in order of appearance.
#: Longest figure title (characters): a longer one only slows the figure (57 s for 100 000).
MAX_TITLE = 500

USER_COLORS = ("#0072B2", "#F0E442", "#000000", "#882255", "#44AA99", "#999933")


def state_color(state: str, states: list[str] | None = None) -> str:
    """Colour of a state: its :data:`STATE_COLORS` entry, else the next user colour."""
    if state in STATE_COLORS:
        return STATE_COLORS[state]
    users = [s for s in (states or [state]) if s not in STATE_COLORS]
    i = users.index(state) if state in users else 0
    return USER_COLORS[i % len(USER_COLORS)]


@dataclass(frozen=True)
class Boundary:
    """A state's lower or upper Gamma edge at one frequency, averaged over runs.

    Attributes
    ----------
    f : float
        Drive frequency (Hz).
    state : str
        State name.
    edge : str
        ``"lower"`` or ``"upper"``.
    direction : str
        ``"down"``, ``"up"`` or ``"all"`` (both directions pooled).
    gamma : float
        Mean edge Gamma over runs (dimensionless).
    uncertainty : float
        max(Gamma step, spread over runs) (dimensionless).
    step : float
        Mean Gamma step of the contributing sweeps.
    spread : float
        Sample standard deviation of the edge over runs (0 for one run).
    n_runs : int
        Number of sweeps that contribute.
    values : tuple of float
        The per-sweep edge values.
    censored : bool
        True if in any contributing sweep the edge is at the end of the swept range.
    """

    f: float
    state: str
    edge: str
    direction: str
    gamma: float
    uncertainty: float
    step: float
    spread: float
    n_runs: int
    values: tuple[float, ...] = ()
    censored: bool = False

    @property
    def event(self) -> str:
        """What happens at this edge along the sweep: ``appears`` / ``disappears``."""
        if self.direction == "all":
            return "onset" if self.edge == "lower" else "end"
        appears = (self.direction == "down") == (self.edge == "upper")
        return "appears" if appears else "disappears"


@dataclass
class StabilityDiagram:
    """Boundaries of every observed state, per frequency and direction.

    Attributes
    ----------
    boundaries : list of Boundary
        All boundaries (directions ``down``, ``up`` and pooled ``all``).
    states : list of str
        States observed at least once, in vocabulary order.
    frequencies : numpy.ndarray
        Sorted frequencies (Hz).
    """

    boundaries: list[Boundary] = field(default_factory=list)
    states: list[str] = field(default_factory=list)
    frequencies: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def get(self, state: str, edge: str, direction: str = "all") -> list[Boundary]:
        """Boundaries of one state/edge/direction sorted by frequency."""
        out = [
            b
            for b in self.boundaries
            if b.state == state and b.edge == edge and b.direction == direction
        ]
        return sorted(out, key=lambda b: b.f)

    def region(self, state: str, direction: str = "all") -> dict[str, np.ndarray]:
        """Arrays ``f``, ``low``, ``high``, ``low_err``, ``high_err`` of a state's region."""
        lo = {b.f: b for b in self.get(state, "lower", direction)}
        hi = {b.f: b for b in self.get(state, "upper", direction)}
        fs = sorted(set(lo) & set(hi))
        return {
            "f": np.array(fs, dtype=float),
            "low": np.array([lo[f].gamma for f in fs]),
            "high": np.array([hi[f].gamma for f in fs]),
            "low_err": np.array([lo[f].uncertainty for f in fs]),
            "high_err": np.array([hi[f].uncertainty for f in fs]),
        }

    def onset(self, state: str, direction: str = "all") -> dict[str, np.ndarray]:
        """Lowest Gamma at which ``state`` is seen, per frequency: ``f``, ``gamma``, ``err``."""
        b = self.get(state, "lower", direction)
        return {
            "f": np.array([x.f for x in b]),
            "gamma": np.array([x.gamma for x in b]),
            "err": np.array([x.uncertainty for x in b]),
        }

    def hysteresis(self) -> list[dict]:
        """Edge differences up minus down for every state, edge and frequency.

        Returns
        -------
        list of dict
            Keys ``f``, ``state``, ``edge``, ``up``, ``down``, ``delta`` (= up - down) and
            ``uncertainty`` (the two uncertainties added in quadrature, one standard
            deviation); ``significant`` when ``|delta|`` exceeds :data:`HYSTERESIS_SIGMAS`
            (2) uncertainties, ``level`` that number of standard deviations.
        """
        out = []
        for state in self.states:
            for edge in ("lower", "upper"):
                up = {b.f: b for b in self.get(state, edge, "up")}
                down = {b.f: b for b in self.get(state, edge, "down")}
                for f in sorted(set(up) & set(down)):
                    d = up[f].gamma - down[f].gamma
                    u = math.hypot(up[f].uncertainty, down[f].uncertainty)
                    out.append(
                        {
                            "f": f,
                            "state": state,
                            "edge": edge,
                            "up": up[f].gamma,
                            "down": down[f].gamma,
                            "delta": d,
                            "uncertainty": u,
                            "significant": bool(abs(d) > HYSTERESIS_SIGMAS * u),
                            "level": HYSTERESIS_SIGMAS,
                        }
                    )
        return out

    def coexistence(self, direction: str = "all") -> list[dict]:
        """Pairs of states whose Gamma ranges overlap at a frequency.

        Returns
        -------
        list of dict
            Keys ``f``, ``states`` (the pair) and ``gamma_low``, ``gamma_high`` of the overlap.
        """
        out = []
        for f in self.frequencies:
            ranges = {}
            for s in self.states:
                r = self.region(s, direction)
                k = np.flatnonzero(r["f"] == f)
                if k.size:
                    ranges[s] = (float(r["low"][k[0]]), float(r["high"][k[0]]))
            names = list(ranges)
            for i, a in enumerate(names):
                for b in names[i + 1 :]:
                    lo = max(ranges[a][0], ranges[b][0])
                    hi = min(ranges[a][1], ranges[b][1])
                    if lo <= hi:
                        out.append(
                            {"f": float(f), "states": [a, b], "gamma_low": lo, "gamma_high": hi}
                        )
        return out

    def summary_lines(self) -> list[str]:
        """One text line per pooled boundary and per significant hysteresis."""
        out = []
        for b in self.boundaries:
            if b.direction != "all":
                continue
            flag = " (at the sweep limit: open)" if b.censored else ""
            out.append(
                f"f={b.f:g} Hz  {b.state:15s} {b.edge:5s} Gamma = {b.gamma:.3f} +- "
                f"{b.uncertainty:.3f}  ({b.n_runs} runs){flag}"
            )
        hyst = self.hysteresis()
        level = f"{HYSTERESIS_SIGMAS:g} sigma"
        for h in hyst:
            if h["significant"]:
                out.append(
                    f"hysteresis f={h['f']:g} Hz {h['state']} {h['edge']}: up - down = "
                    f"{h['delta']:+.3f} +- {h['uncertainty']:.3f} (1 sigma), significant at "
                    f"{level}"
                )
        if hyst and not any(h["significant"] for h in hyst):
            big = max(hyst, key=lambda h: abs(h["delta"]) / max(h["uncertainty"], 1e-300))
            out.append(
                f"hysteresis: none significant at {level} (largest: f={big['f']:g} Hz "
                f"{big['state']} {big['edge']}, up - down = {big['delta']:+.3f} +- "
                f"{big['uncertainty']:.3f})"
            )
        return out

    def columns(self) -> dict[str, list]:
        """The boundaries as table columns (names carry the units)."""
        keys = ("f", "state", "edge", "direction", "gamma", "uncertainty", "step", "spread")
        names = ("f_Hz", "state", "edge", "direction", "gamma", "uncertainty", "step", "spread")
        cols: dict[str, list] = {
            n: [getattr(b, k) for b in self.boundaries] for k, n in zip(keys, names)
        }
        cols["n_runs"] = [b.n_runs for b in self.boundaries]
        cols["censored"] = [int(b.censored) for b in self.boundaries]
        cols["event"] = [b.event for b in self.boundaries]
        return cols

    def to_dataframe(self):
        """The boundaries as a :class:`pandas.DataFrame` (one row per boundary)."""
        import pandas as pd

        return pd.DataFrame(self.columns())

    def __repr__(self) -> str:
        return (
            f"StabilityDiagram({len(self.boundaries)} boundaries, states={self.states}, "
            f"f={[float(x) for x in self.frequencies]} Hz)"
        )

    def to_dict(self) -> dict:
        """JSON-ready summary: boundaries, hysteresis, coexistence."""
        bnds = []
        for b in self.boundaries:
            d = asdict(b)
            d["values"] = list(b.values)
            d["event"] = b.event
            bnds.append(d)
        return {
            "units": {
                "f": "Hz",
                "gamma": "1",
                "uncertainty": "1",
                "step": "1",
                "spread": "1",
                "values": "1",
            },
            "states": self.states,
            "frequencies_Hz": [float(f) for f in self.frequencies],
            "boundaries": bnds,
            "hysteresis": self.hysteresis(),
            "coexistence": self.coexistence(),
        }


def _sweep_edges(sweep: Sweep, state: str) -> tuple[float, float, bool, bool] | None:
    mask = sweep.present(state)
    if not mask.any():
        return None
    g = sweep.gamma[mask]
    idx = np.flatnonzero(mask)
    if idx[-1] - idx[0] + 1 != idx.size:
        log.info(
            "run %s f=%g: %s seen in separate Gamma intervals; using the outer edges",
            sweep.run,
            sweep.f,
            state,
        )
    gmin, gmax = float(sweep.gamma.min()), float(sweep.gamma.max())
    lo, hi = float(g.min()), float(g.max())
    return lo, hi, lo == gmin, hi == gmax


def _combine(f, state, edge, direction, items) -> Boundary:
    values = np.array([v for v, _, _ in items])
    steps = np.array([s for _, s, _ in items])
    step = float(np.nanmean(steps)) if np.isfinite(steps).any() else 0.0
    spread = float(values.std(ddof=1)) if values.size > 1 else 0.0
    return Boundary(
        f=float(f),
        state=state,
        edge=edge,
        direction=direction,
        gamma=float(values.mean()),
        uncertainty=max(step, spread),
        step=step,
        spread=spread,
        n_runs=int(values.size),
        values=tuple(values.tolist()),
        censored=any(c for _, _, c in items),
    )


def stability_diagram(obs: Observations) -> StabilityDiagram:
    """Compute the boundaries of every state from observations.

    Parameters
    ----------
    obs : Observations
        Loaded observation table (:func:`~wetgranular.experiment.load_observations`).

    Returns
    -------
    StabilityDiagram
        Per frequency, state, edge and direction (down, up, pooled): mean Gamma over runs,
        uncertainty, censoring; plus hysteresis and coexistence summaries.

    Examples
    --------
    >>> from wetgranular.experiment import synthetic_observations, stability_diagram
    >>> d = stability_diagram(synthetic_observations(rng=1))
    >>> "spirals" in d.states
    True
    """
    table: dict[tuple, list] = {}
    names = obs.states
    for sw in obs.sweeps:
        for state in names:
            e = _sweep_edges(sw, state)
            if e is None:
                continue
            lo, hi, clo, chi = e
            for direction in (sw.direction, "all"):
                table.setdefault((sw.f, state, "lower", direction), []).append((lo, sw.step, clo))
                table.setdefault((sw.f, state, "upper", direction), []).append((hi, sw.step, chi))
    boundaries = [
        _combine(*k, v)
        for k, v in sorted(
            table.items(), key=lambda kv: (kv[0][0], names.index(kv[0][1]), kv[0][2], kv[0][3])
        )
    ]
    states = [s for s in names if any(b.state == s for b in boundaries)]
    return StabilityDiagram(boundaries, states, obs.frequencies)


_HATCHES = ("////", "\\\\\\\\", "||||", "----", "xxxx", "....", "++++", "oo")


def _label_positions(items: list[tuple[float, float]], span: float) -> list[float]:
    """Spread label heights so that labels at (nearly) the same x are >= span/18 apart."""
    gap = span / 18.0
    order = sorted(range(len(items)), key=lambda i: (round(items[i][0], 6), items[i][1]))
    ys = [y for _, y in items]
    placed: list[int] = []
    for i in order:
        for j in placed:
            if abs(items[j][0] - items[i][0]) < 1e-9 and abs(ys[i] - ys[j]) < gap:
                ys[i] = ys[j] + gap
        placed.append(i)
    return ys


def _draw_regions(diagram, ax, direction: str, width: float) -> tuple[dict, list, list]:
    """Regions of one direction (or pooled) with hatching and outlines, edges and labels."""
    from matplotlib.lines import Line2D  # noqa: F401  (imported for the legend users)

    regions, bars, labels, spots = {}, [], [], []
    span = 1.0
    all_hi = [b.gamma for b in diagram.boundaries if b.edge == "upper"]
    all_lo = [b.gamma for b in diagram.boundaries if b.edge == "lower"]
    if all_hi and all_lo:
        span = max(max(all_hi) - min(all_lo), 1.0)
    for i, state in enumerate(diagram.states):
        r = diagram.region(state, direction)
        if r["f"].size == 0:
            continue
        color = state_color(state, diagram.states)
        if r["f"].size == 1:
            fx = np.array([r["f"][0] - width, r["f"][0] + width])
            lo, hi = np.repeat(r["low"], 2), np.repeat(r["high"], 2)
        else:
            fx, lo, hi = r["f"], r["low"], r["high"]
        # hatching in the state's colour over a pale tint: overlaps (coexistence) show both
        # hatches, never a mixed colour that the legend lacks
        regions[state] = ax.fill_between(
            fx,
            lo,
            hi,
            facecolor="none",
            edgecolor=color,
            hatch=_HATCHES[i % len(_HATCHES)],
            lw=1.4,
            label=state.replace("_", " "),
        )
        k = r["f"].size // 2
        spots.append((float(r["f"][k]), 0.5 * (r["low"][k] + r["high"][k]), state, color))
        lo_b = {b.f: b for b in diagram.get(state, "lower", direction)}
        hi_b = {b.f: b for b in diagram.get(state, "upper", direction)}
        for edge, table in (("lower", lo_b), ("upper", hi_b)):
            fs = [f for f in r["f"] if f in table]
            closed = [table[f] for f in fs if not table[f].censored]
            open_ = [table[f] for f in fs if table[f].censored]
            if closed:
                bars.append(
                    ax.errorbar(
                        [b.f for b in closed],
                        [b.gamma for b in closed],
                        yerr=[b.uncertainty for b in closed],
                        fmt="o",
                        color=color,
                        mec="k",
                        mew=0.5,
                        ms=4,
                        capsize=2,
                        lw=0.8,
                    )
                )
            if open_:
                # the edge is at the end of the swept range: no data beyond, no error bar
                bars.append(
                    ax.plot(
                        [b.f for b in open_],
                        [b.gamma for b in open_],
                        ls="none",
                        marker="^" if edge == "upper" else "v",
                        mfc="w",
                        mec=color,
                        ms=6,
                    )[0]
                )
    ys = _label_positions([(x, y) for x, y, _, _ in spots], span)
    for (x, _, state, color), y in zip(spots, ys, strict=True):
        labels.append(
            ax.text(
                x,
                y,
                state.replace("_", " "),
                color="k",
                ha="center",
                va="center",
                fontsize=8,
                bbox=dict(boxstyle="round,pad=0.15", fc="w", ec=color, lw=0.8, alpha=0.85),
            )
        )
    return regions, bars, labels


def _stability_grid(diagram, *args, **kwargs) -> dict:
    """Figure of :func:`plot_stability`: two panels when the sweeps differ (hysteresis)."""
    split = any(h["significant"] for h in diagram.hysteresis())
    return {"ncols": 2 if split else 1, "figsize": (7.0 if split else 5.0, 3.8)}


@plot_on_axes(pyplot=False, layout="constrained", grid=_stability_grid, sharey=True, squeeze=False)
def plot_stability(diagram: StabilityDiagram, ax=None, *, title: str | None = None) -> dict:
    """Draw the stability diagram (Gamma against f) for a paper.

    Each state is a region between its lower and upper boundaries, drawn as a hatched outline
    in the state's colour (Okabe-Ito palette), so that coexisting states overlap as crossed
    hatches and no colour appears that the legend lacks.  Boundaries are dots with the Gamma
    step (or run spread) as error bar; a boundary at the end of the swept range is an open
    triangle without error bar pointing out of the range (no data beyond).  When the up and
    down sweeps differ significantly (hysteresis) they are shown in two panels instead of
    pooled.  Labels that would overlap are moved apart; a single frequency gets a narrow
    axis around it.

    Parameters
    ----------
    diagram : StabilityDiagram
        Result of :func:`stability_diagram`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in (one panel, pooled directions); a new figure is made when omitted
        (two panels with significant hysteresis).
    title : str, optional
        Figure title.

    Returns
    -------
    dict
        ``{"ax": ax, "axes": [...], "regions": {state: artist}, "errorbars": [...],
        "labels": [...]}`` (regions, errorbars and labels of the first panel).
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    freqs = diagram.frequencies
    width = 0.02 * (float(freqs.max()) if freqs.size else 1.0)
    if freqs.size > 1:
        width = 0.25 * float(np.min(np.diff(freqs)))
    axes = list(np.ravel(np.asarray(ax, dtype=object)))
    fig = axes[0].figure
    split = len(axes) == 2
    panels = [("down", "down sweeps"), ("up", "up sweeps")] if split else [("all", None)]
    out = None
    for a, (direction, name) in zip(axes, panels, strict=True):
        regions, bars, labels = _draw_regions(diagram, a, direction, width)
        if out is None:
            out = {"regions": regions, "errorbars": bars, "labels": labels}
        a.set_xlabel("f (Hz)")
        if name:
            a.set_title(name, fontsize=9)
        if freqs.size == 1:
            a.set_xlim(freqs[0] - 4 * width, freqs[0] + 4 * width)
            a.set_xticks([freqs[0]])
        elif freqs.size:
            pad = 0.6 * width
            a.set_xlim(freqs.min() - pad * 2, freqs.max() + pad * 2)
    axes[0].set_ylabel(r"$\Gamma$")
    if title:
        fig.suptitle(title, fontsize=10)
    handles = [
        Patch(
            facecolor="none",
            edgecolor=state_color(s, diagram.states),
            hatch=_HATCHES[i % len(_HATCHES)],
            label=s.replace("_", " ") + ("" if s in STATE_COLORS else " (user state)"),
        )
        for i, s in enumerate(diagram.states)
    ]
    handles += [
        Line2D([], [], ls="none", marker="o", color="0.5", mec="k", mew=0.5, label="boundary"),
        Line2D([], [], ls="none", marker="^", mfc="w", mec="0.3", label="at the sweep limit"),
    ]
    axes[-1].legend(
        handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False
    )
    out.update(ax=axes[0], axes=axes)
    return out


def analyse_stability(
    observations,
    *,
    figure=None,
    table=None,
    title: str | None = None,
):
    """Stability diagram of a states table with its text summary (``wetgranular stability``).

    Parameters
    ----------
    observations : path or Observations
        The states table.
    figure : path, optional
        Figure (``.png`` at 300 dpi plus a ``.pdf``, or ``.pdf``/``.svg``).
    table : path, optional
        CSV of the boundaries (``f_Hz,state,edge,direction,gamma,uncertainty,...``).
    title : str, optional
        Figure title (default: the table's file name).

    Returns
    -------
    Report
        ``data`` is :meth:`StabilityDiagram.to_dict`; one line per pooled boundary and per
        significant hysteresis.
    """
    from pathlib import Path

    from ._io import check_outputs
    from .figures import save_figure
    from .observations import Observations, load_observations
    from .workflows import FIGURE_SUFFIXES, Report, write_table

    if title is not None and (not isinstance(title, str) or len(title) > MAX_TITLE):
        shown = title if not isinstance(title, str) else f"{title[:20]}... ({len(title)} chars)"
        raise bad_value("title", shown, f"a text of at most {MAX_TITLE} characters")
    check_outputs(
        ("figure", figure, FIGURE_SUFFIXES),
        ("csv", table, (".csv",)),
        inputs={"observations": observations}
        if isinstance(observations, (str, os.PathLike))
        else None,
    )
    obs = (
        observations if isinstance(observations, Observations) else load_observations(observations)
    )
    diag = stability_diagram(obs)
    outputs: list[str] = []
    if figure:
        res = plot_stability(diag, title=title or f"stability diagram: {Path(obs.source).name}")
        outputs += save_figure(res["ax"].figure, figure)
    if table:
        write_table(table, diag.columns())
        outputs.append(str(table))
    lines = diag.summary_lines() + [f"wrote {o}" for o in outputs]
    data = diag.to_dict()
    data["outputs"] = outputs
    return Report(data, lines, outputs)
