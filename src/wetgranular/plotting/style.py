"""Publication defaults, the diagram colours and atomic figure saving."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import matplotlib

# Headless by default (the CLI and scripts only save files), but never inside Jupyter/IPython,
# where switching away from the inline backend would hide every figure.
if "IPython" not in sys.modules:
    matplotlib.use("Agg", force=False)

__all__ = [
    "use_style",
    "save_figure",
    "COLUMN_WIDTH",
    "PERIOD_COLOURS",
    "NO_DETACHMENT_COLOUR",
    "CHAOTIC_COLOUR",
    "ABOVE_MAX_COLOUR",
    "UNRESOLVED_COLOUR",
    "period_colour",
    "pale",
]

#: Width of one journal column (inch).
COLUMN_WIDTH = 3.4

#: Colours of the attractor periodicities 1..12 (sRGB hex).  Chosen by a farthest-point search
#: in CIELAB over an sRGB grid (lightness 30-85, chroma < 70, so no neon colours), maximising
#: the smallest colour difference (CIE76 Delta E) between any two of them, between their pale
#: tints (non-sticking orbits) and against white, near-black and grey (the other states).
#: Smallest Delta E: 29.8 between two periodicities (the previous palette had 10.7, with 5 and
#: 12 nearly equal); tests/plotting/test_colours.py checks it.  Ordered so that 1-4 are blue,
#: red, green and yellow, as in most published diagrams.
PERIOD_COLOURS = (
    "#0087FF",
    "#F04B69",
    "#3C8700",
    "#F0D24B",
    "#B40078",
    "#00F0A5",
    "#C36900",
    "#B478F0",
    "#009669",
    "#A5E169",
    "#87871E",
    "#781E87",
)
#: No detachment (Gamma <= n + 1): white.
NO_DETACHMENT_COLOUR = (1.0, 1.0, 1.0)
#: Chaotic or unresolved points: near-black.
CHAOTIC_COLOUR = (0.12, 0.12, 0.12)
#: Orbits that could not be followed (state ``unresolved``): dark maroon, distinct from the
#: chaotic near-black (Delta E 45) and from every periodicity colour and tint (Delta E >= 45).
UNRESOLVED_COLOUR = (0.412, 0.086, 0.059)
#: Periodicities above the highest one with its own colour: mid grey.
ABOVE_MAX_COLOUR = (0.55, 0.55, 0.55)


def period_colour(k: int) -> tuple[float, float, float]:
    """Colour (sRGB, 0-1) of attractor periodicity ``k`` >= 1 (cycled after 12)."""
    from matplotlib.colors import to_rgb

    return to_rgb(PERIOD_COLOURS[(int(k) - 1) % len(PERIOD_COLOURS)])


def pale(colour) -> tuple[float, float, float]:
    """Pale tint of ``colour`` (0.45 colour + 0.55 white): non-sticking periodic orbits."""
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(colour)
    return (0.45 * r + 0.55, 0.45 * g + 0.55, 0.45 * b + 0.55)


_STYLE = {
    "font.size": 8,
    "axes.labelsize": 8,
    "axes.titlesize": 8,
    "legend.fontsize": 6.5,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "lines.linewidth": 1.0,
    "axes.linewidth": 0.6,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "figure.dpi": 150,
    "savefig.dpi": 300,
    "savefig.bbox": "tight",
}


def use_style() -> None:
    """Apply the package's publication defaults to matplotlib's rcParams."""
    matplotlib.rcParams.update(_STYLE)


def save_figure(fig, path: str | os.PathLike) -> Path:
    """Save ``fig`` to ``path`` (format from the suffix: .png, .pdf, .svg) atomically.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Figure to save.
    path : str or PathLike
        Destination; written with the package's atomic writer (:mod:`wetgranular.base.io`).

    Returns
    -------
    Path
        The final path.
    """
    from ..base.errors import InputError

    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in ("png", "pdf", "svg"):
        raise InputError(f"out={str(path)!r} is not allowed: use a .png, .pdf or .svg file")
    from ..base.io import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt)
    return path


#: Colour of each state in the figures: the Okabe-Ito palette (distinguishable with the
#: common colour-vision deficiencies), grey for the solid layer.
STATE_COLORS = {
    "solid": "#7f7f7f",
    "liquid": "#56B4E9",
    "standing_waves": "#009E73",
    "spirals": "#D55E00",
    "gas_bubbles": "#CC79A7",
    "gas": "#E69F00",
}
#: Marker of each observed pattern state drawn over a diagram.
OBS_MARKERS = {"standing_waves": "D", "spirals": "*"}
