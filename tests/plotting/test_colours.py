"""Diagram colours: periodicities 1-12 pairwise distinguishable, every colour in the legend."""

from __future__ import annotations

import itertools

import matplotlib.pyplot as plt
import numpy as np
import pytest
import xarray as xr
from matplotlib.colors import to_rgb

from wetgranular.plotting.diagram import diagram_colours, plot_diagram
from wetgranular.plotting.style import (
    ABOVE_MAX_COLOUR,
    CHAOTIC_COLOUR,
    NO_DETACHMENT_COLOUR,
    PERIOD_COLOURS,
    UNRESOLVED_COLOUR,
    pale,
    period_colour,
)


def srgb_to_lab(rgb) -> np.ndarray:
    """CIELAB (D65) of sRGB colours in [0, 1] (IEC 61966-2-1 and CIE 15:2004)."""
    rgb = np.atleast_2d(np.asarray(rgb, dtype=float))
    lin = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    m = np.array(
        [[0.4124564, 0.3575761, 0.1804375], [0.2126729, 0.7151522, 0.0721750],
         [0.0193339, 0.1191920, 0.9503041]]
    )  # fmt: skip
    xyz = lin @ m.T / np.array([0.95047, 1.0, 1.08883])
    d = 6.0 / 29.0
    f = np.where(xyz > d**3, np.cbrt(xyz), xyz / (3 * d * d) + 4.0 / 29.0)
    return np.stack([116 * f[:, 1] - 16, 500 * (f[:, 0] - f[:, 1]), 200 * (f[:, 1] - f[:, 2])], 1)


def delta_e(a, b) -> float:
    """CIE76 colour difference between two sRGB colours."""
    return float(np.linalg.norm(srgb_to_lab(a)[0] - srgb_to_lab(b)[0]))


def test_lab_conversion_known_values():
    # reference values of the sRGB primaries and white in CIELAB (D65)
    np.testing.assert_allclose(srgb_to_lab([1, 0, 0])[0], [53.24, 80.09, 67.20], atol=0.05)
    np.testing.assert_allclose(srgb_to_lab([0, 0, 1])[0], [32.30, 79.19, -107.86], atol=0.05)
    np.testing.assert_allclose(srgb_to_lab([1, 1, 1])[0], [100.0, 0.0, 0.0], atol=0.01)


COLOURS = [period_colour(k) for k in range(1, 13)]
PALE = [pale(c) for c in COLOURS]
STATES = [NO_DETACHMENT_COLOUR, CHAOTIC_COLOUR, ABOVE_MAX_COLOUR, UNRESOLVED_COLOUR]


def test_state_colours_distinct_from_each_other():
    worst = min(delta_e(a, b) for a, b in itertools.combinations(STATES, 2))
    assert worst >= 25.0


def test_twelve_distinct_colours():
    assert len(PERIOD_COLOURS) == 12
    assert len({tuple(c) for c in COLOURS}) == 12


@pytest.mark.parametrize(
    ("name", "pairs", "threshold"),
    [
        ("periodicity vs periodicity", itertools.combinations(COLOURS, 2), 25.0),
        ("pale vs pale", itertools.combinations(PALE, 2), 12.0),
        ("periodicity vs pale", itertools.product(COLOURS, PALE), 25.0),
        ("any vs other states", itertools.product(COLOURS + PALE, STATES), 25.0),
    ],
)  # fmt: skip
def test_minimum_pairwise_delta_e(name, pairs, threshold):
    # Delta E (CIE76) ~ 2.3 is a just-noticeable difference; 25 is clearly different
    # colours side by side, 12 still clearly different tints.
    worst = min(delta_e(a, b) for a, b in pairs)
    assert worst >= threshold, f"{name}: smallest Delta E {worst:.1f}"


def test_previous_palette_fails_the_check():
    # the palette before issue 9: 5 and 12 (and 1 and 10) hard to tell apart
    old = ["#4477AA", "#EE6677", "#228833", "#CCBB44", "#66CCEE", "#AA3377", "#EE8866",
           "#44BB99", "#BBCC33", "#77AADD", "#FFAABB", "#99DDFF"]  # fmt: skip
    worst = min(delta_e(to_rgb(a), to_rgb(b)) for a, b in itertools.combinations(old, 2))
    assert worst < 25.0


def _synthetic(max_k: int = 14) -> xr.Dataset:
    """Every state and periodicities 1..max_k, each both sticking and non-sticking."""
    rows = []
    for k in range(1, max_k + 1):
        rows += [(1, k), (2, k)]
    rows += [(0, -1), (3, -1), (4, -1)]
    state = np.array([[s for s, _ in rows]], dtype="int8")
    per = np.array([[k for _, k in rows]], dtype="int16")
    g = np.arange(state.shape[1], dtype=float)
    return xr.Dataset(
        {"state": (("f", "gamma"), state), "attractor_period": (("f", "gamma"), per)},
        coords={"f": [50.0], "gamma": g},
    )


def test_every_colour_shown_has_a_legend_entry_and_back():
    ds = _synthetic()
    img, entries = diagram_colours(ds, max_period=12)
    shown = {tuple(np.round(c, 6)) for c in img.reshape(-1, 3)}
    legend = {tuple(np.round(c, 6)) for e in entries for c in e.colours}
    assert shown == legend
    labels = [e.label for e in entries]
    assert labels == [str(k) for k in range(1, 13)] + [
        "> 12",
        "chaotic",
        "unresolved",
        "no detachment",
    ]
    assert all(len(e.colours) == 2 for e in entries[:12])


def test_legend_lists_only_what_is_shown():
    ds = _synthetic(3)
    ds["state"][:] = np.where(ds["state"].values == 2, 1, ds["state"].values)  # no pale cells
    img, entries = diagram_colours(ds)
    assert [e.label for e in entries][:3] == ["1", "2", "3"]
    assert all(len(e.colours) == 1 for e in entries[:3])
    assert not np.isclose(img, pale(period_colour(1))).all(axis=-1).any()


def test_matplotlib_legend_has_the_entries():
    ds = _synthetic()
    art = plot_diagram(ds, analytic=False)
    texts = [t.get_text() for t in art["legend"].get_texts()]
    plt.close(art["fig"])
    _, entries = diagram_colours(ds)
    assert texts == [e.label for e in entries]
