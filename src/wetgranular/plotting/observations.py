"""Observed pattern ranges drawn over a model diagram (``diagram --observations``).

The observations are analysed by :mod:`wetgranular.experiment` (states table -> stability
diagram); this module only draws the result.
"""

from __future__ import annotations

__all__ = ["overlay_observations"]


def overlay_observations(ax, diagram, *, states=("standing_waves", "spirals")) -> list:
    """Draw observed pattern ranges on an (f, Gamma) model diagram; returns the artists.

    For each pattern state, frequency and sweep direction the observed onset (lowest Gamma
    at which the state is recorded) and end (highest) are marked, joined by a thin line,
    with the Gamma step as error bar: filled markers for down sweeps, open for up sweeps,
    white-edged black so that they stand out on any periodicity colour.  Their legend (only
    these entries) goes below the axes, inside the figure; a legend already on the axes (the
    periodicity legend) stays.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes of a periodicity diagram (x: f in Hz, y: Gamma).
    diagram : StabilityDiagram
        The observed stability diagram
        (:func:`wetgranular.experiment.stability.stability_diagram` of a states table;
        anything with its ``region(state, direction)``).
    states : sequence of str
        States drawn.
    """
    from matplotlib import patheffects

    from .style import OBS_MARKERS

    halo = [patheffects.withStroke(linewidth=2.5, foreground="w")]
    artists: list = []
    handles: list = []
    lo, hi = ax.get_xlim()
    shift = 0.006 * abs(hi - lo)  # down sweeps left, up sweeps right of the frequency
    for state in states:
        mk = OBS_MARKERS.get(state, "o")
        for direction, face, sgn in (("down", "k", -1), ("up", "w", 1)):
            r = diagram.region(state, direction)
            if r["f"].size == 0:
                continue
            r = dict(r, f=r["f"] + sgn * shift)
            lab = f"observed {state.replace('_', ' ')} ({direction} sweeps)"
            for key, err in (("low", "low_err"), ("high", "high_err")):
                eb = ax.errorbar(
                    r["f"],
                    r[key],
                    yerr=r[err],
                    fmt=mk,
                    ms=7 if mk == "*" else 5,
                    mfc=face,
                    mec="k",
                    ecolor="k",
                    elinewidth=0.8,
                    capsize=2,
                    label=lab if key == "low" else None,
                    zorder=5,
                )
                for line in eb.lines[:1]:
                    line.set_path_effects(halo)
                artists.append(eb)
                if key == "low":
                    handles.append(eb)
            artists += (ax.vlines(r["f"], r["low"], r["high"], color="k", lw=0.6, zorder=4),)
    if handles:
        previous = ax.get_legend()
        ax.legend(
            handles=handles,
            loc="upper center",
            bbox_to_anchor=(0.5, -0.16),
            ncol=1,
            frameon=False,
            borderaxespad=0,
        )
        if previous is not None:  # keep the periodicity legend next to the observations'
            ax.add_artist(previous)
            # add_artist clips to the axes, which drops the legend from the layout: undo
            previous.set_clip_on(False)
    return artists
