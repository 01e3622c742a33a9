"""Publication defaults and the diagram colours (figures are saved by :mod:`.figure`)."""

from __future__ import annotations

import sys

import matplotlib

# Headless by default (the CLI and scripts only save files), but never inside Jupyter/IPython,
# where switching away from the inline backend would hide every figure.
if "IPython" not in sys.modules:
    matplotlib.use("Agg", force=False)

__all__ = [
    "use_style",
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

#: Colours of the attractor periodicities 1..16 (sRGB hex), from tools/period_palette.py: a
#: farthest-point search on an sRGB grid (lightness 35-80, chroma 25-75: no neon, no greys)
#: maximising the smallest CIEDE2000 colour difference between any two of them, between
#: their pale tints (non-sticking orbits), between a colour and any tint, and against white,
#: near-black, grey and maroon (the other states).  CIEDE2000 follows perception (CIE76 rated
#: the previous palette's 5 / 12 magenta / purple and 6 / 9 greens as far apart): smallest
#: difference between two periodicities 17.3 (previously 13.9 among 12 colours); checked by
#: tests/plotting/test_colours.py.  Ordered so that 1-4 are blue, red, green and yellow, as in
#: most published diagrams.
PERIOD_COLOURS = (
    "#0073D9",
    "#D93340",
    "#338C1A",
    "#E6BF1A",
    "#BF2A9F",
    "#0B8A80",
    "#D46A20",
    "#5540B5",
    "#80752A",
    "#804A00",
    "#206035",
    "#8A4055",
    "#806A95",
    "#95AA20",
    "#2A95B5",
    "#B56AEA",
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
    """Colour (sRGB, 0-1) of attractor periodicity ``k`` >= 1 (cycled after 16)."""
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
