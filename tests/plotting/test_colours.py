"""Diagram colours: periodicities 1-16 pairwise distinguishable, every colour in the legend."""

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


def delta_e2000(lab1, lab2) -> np.ndarray:
    """CIEDE2000 colour difference of CIELAB arrays (broadcast over leading axes).

    Sharma, Wu and Dalal, Color Res. Appl. 30, 21 (2005), with kL = kC = kH = 1.
    """
    lab1 = np.asarray(lab1, dtype=float)
    lab2 = np.asarray(lab2, dtype=float)
    L1, a1, b1 = np.moveaxis(lab1, -1, 0)
    L2, a2, b2 = np.moveaxis(lab2, -1, 0)
    C1 = np.hypot(a1, b1)
    C2 = np.hypot(a2, b2)
    Cm = 0.5 * (C1 + C2)
    G = 0.5 * (1 - np.sqrt(Cm**7 / (Cm**7 + 25.0**7)))
    a1p, a2p = (1 + G) * a1, (1 + G) * a2
    C1p, C2p = np.hypot(a1p, b1), np.hypot(a2p, b2)
    h1p = np.degrees(np.arctan2(b1, a1p)) % 360
    h2p = np.degrees(np.arctan2(b2, a2p)) % 360
    dLp = L2 - L1
    dCp = C2p - C1p
    dh = h2p - h1p
    dh = np.where(dh > 180, dh - 360, np.where(dh < -180, dh + 360, dh))
    dh = np.where(C1p * C2p == 0, 0.0, dh)
    dHp = 2 * np.sqrt(C1p * C2p) * np.sin(np.radians(dh) / 2)
    Lm = 0.5 * (L1 + L2)
    Cmp = 0.5 * (C1p + C2p)
    hs = h1p + h2p
    hm = np.where(
        C1p * C2p == 0,
        hs,
        np.where(
            np.abs(h1p - h2p) <= 180, hs / 2, np.where(hs < 360, (hs + 360) / 2, (hs - 360) / 2)
        ),
    )
    T = (
        1
        - 0.17 * np.cos(np.radians(hm - 30))
        + 0.24 * np.cos(np.radians(2 * hm))
        + 0.32 * np.cos(np.radians(3 * hm + 6))
        - 0.20 * np.cos(np.radians(4 * hm - 63))
    )
    dtheta = 30 * np.exp(-(((hm - 275) / 25) ** 2))
    Rc = 2 * np.sqrt(Cmp**7 / (Cmp**7 + 25.0**7))
    Sl = 1 + 0.015 * (Lm - 50) ** 2 / np.sqrt(20 + (Lm - 50) ** 2)
    Sc = 1 + 0.045 * Cmp
    Sh = 1 + 0.015 * Cmp * T
    Rt = -np.sin(np.radians(2 * dtheta)) * Rc
    return np.sqrt(
        (dLp / Sl) ** 2 + (dCp / Sc) ** 2 + (dHp / Sh) ** 2 + Rt * (dCp / Sc) * (dHp / Sh)
    )


def delta_e(a, b) -> float:
    """CIEDE2000 colour difference between two sRGB colours (follows perception)."""
    return float(delta_e2000(srgb_to_lab(a)[0], srgb_to_lab(b)[0]))


def test_ciede2000_reference_pairs():
    # Sharma, Wu and Dalal (2005), table 1
    for lab1, lab2, want in [
        ((50, 2.6772, -79.7751), (50, 0, -82.7485), 2.0425),
        ((50, 2.5, 0), (73, 25, -18), 27.1492),
        ((90.8027, -2.0831, 1.441), (91.1528, -1.6435, 0.0447), 1.4441),
        ((2.0776, 0.0795, -1.135), (0.9033, -0.0636, -0.5514), 0.9082),
    ]:
        assert float(delta_e2000(np.array(lab1), np.array(lab2))) == pytest.approx(want, abs=1e-4)


def test_lab_conversion_known_values():
    # reference values of the sRGB primaries and white in CIELAB (D65)
    np.testing.assert_allclose(srgb_to_lab([1, 0, 0])[0], [53.24, 80.09, 67.20], atol=0.05)
    np.testing.assert_allclose(srgb_to_lab([0, 0, 1])[0], [32.30, 79.19, -107.86], atol=0.05)
    np.testing.assert_allclose(srgb_to_lab([1, 1, 1])[0], [100.0, 0.0, 0.0], atol=0.01)


COLOURS = [period_colour(k) for k in range(1, 17)]
PALE = [pale(c) for c in COLOURS]
STATES = [NO_DETACHMENT_COLOUR, CHAOTIC_COLOUR, ABOVE_MAX_COLOUR, UNRESOLVED_COLOUR]


def test_state_colours_distinct_from_each_other():
    worst = min(delta_e(a, b) for a, b in itertools.combinations(STATES, 2))
    assert worst >= 20.0


def test_sixteen_distinct_colours():
    assert len(PERIOD_COLOURS) == 16
    assert len({tuple(c) for c in COLOURS}) == 16


@pytest.mark.parametrize(
    ("name", "pairs", "threshold"),
    [
        ("periodicity vs periodicity", itertools.combinations(COLOURS, 2), 17.0),
        ("pale vs pale", itertools.combinations(PALE, 2), 8.5),
        ("periodicity vs pale", itertools.product(COLOURS, PALE), 13.0),
        ("any vs other states", itertools.product(COLOURS + PALE, STATES), 17.0),
    ],
)  # fmt: skip
def test_minimum_pairwise_delta_e(name, pairs, threshold):
    # CIEDE2000 ~ 1 is a just-noticeable difference; 17 is clearly different colours side by
    # side (the palette of issue 9 had 13.9 between its 5 and 12), 8.5 still distinct tints.
    worst = min(delta_e(a, b) for a, b in pairs)
    assert worst >= threshold, f"{name}: smallest Delta E {worst:.1f}"


@pytest.mark.parametrize(
    "old",
    [
        # the palette before issue 9: 5 and 12 (and 1 and 10) hard to tell apart
        ["#4477AA", "#EE6677", "#228833", "#CCBB44", "#66CCEE", "#AA3377", "#EE8866",
         "#44BB99", "#BBCC33", "#77AADD", "#FFAABB", "#99DDFF"],
        # the palette of issue 9 (a CIE76 search): 5 / 12 magenta / purple alike (issue 25)
        ["#0087FF", "#F04B69", "#3C8700", "#F0D24B", "#B40078", "#00F0A5", "#C36900",
         "#B478F0", "#009669", "#A5E169", "#87871E", "#781E87"],
    ],
)  # fmt: skip
def test_previous_palettes_fail_the_check(old):
    worst = min(delta_e(to_rgb(a), to_rgb(b)) for a, b in itertools.combinations(old, 2))
    assert worst < 17.0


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
