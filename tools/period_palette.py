"""Search the diagram's 16 periodicity colours (src/wetgranular/plotting/style.py).

Farthest-point search on an sRGB grid (lightness 35-80, chroma 25-75, so no neon and no
greys), then swaps that raise the worst pair, with the CIEDE2000 colour difference, which
follows perception better than CIE76 (under CIE76 the old 5 / 12 magenta / purple and 6 / 9
mint / green pairs looked far apart).  Every pair of the 16 saturated colours, every pair of
their pale tints (0.45 colour + 0.55 white: non-sticking orbits), saturated against pale, and
each against white, near-black, grey and maroon (the other states) counts; pale pairs count
at twice their difference (tints are closer by construction).  The first four are pinned to
blue, red, green and yellow, as in most published diagrams.

Run: ``python tools/period_palette.py`` (about a minute); prints the palette and the worst
differences.  tests/plotting/test_colours.py checks the result.
"""

from __future__ import annotations

import itertools
import sys

import numpy as np

sys.path.insert(0, "tests/plotting")
from test_colours import delta_e2000, srgb_to_lab  # noqa: E402


def pale(rgb: np.ndarray) -> np.ndarray:
    """The diagram's pale tint (0.45 colour + 0.55 white), vectorised."""
    return 0.45 * np.asarray(rgb, dtype=float) + 0.55


STATES = np.array([(1.0, 1.0, 1.0), (0.12, 0.12, 0.12), (0.55, 0.55, 0.55), (0.412, 0.086, 0.059)])
N = 16


def candidates(step: int = 24) -> np.ndarray:
    """SRGB grid points inside the lightness and chroma limits."""
    v = np.linspace(0, 1, step + 1)
    rgb = np.array(list(itertools.product(v, v, v)))
    lab = srgb_to_lab(rgb)
    chroma = np.hypot(lab[:, 1], lab[:, 2])
    keep = (lab[:, 0] >= 35) & (lab[:, 0] <= 80) & (chroma >= 25) & (chroma <= 75)
    return rgb[keep]


def score_matrix(rgb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pairwise cost matrix (min over the four comparisons) and each colour's state margin."""
    lab = srgb_to_lab(rgb)
    plab = srgb_to_lab(pale(rgb))
    ss = delta_e2000(lab[:, None, :], lab[None, :, :])
    pp = 2.0 * delta_e2000(plab[:, None, :], plab[None, :, :])
    sp = delta_e2000(lab[:, None, :], plab[None, :, :])
    pair = np.minimum.reduce([ss, pp, sp, sp.T])
    slab = srgb_to_lab(STATES)
    st = np.minimum(
        delta_e2000(lab[:, None, :], slab[None, :, :]).min(1),
        delta_e2000(plab[:, None, :], slab[None, :, :]).min(1),
    )
    own = np.diag(sp).copy()  # a colour against its own tint
    np.fill_diagonal(pair, np.inf)
    return pair, np.minimum(st, own)


def main() -> None:
    """Search and print the palette."""
    cand = candidates()
    anchors = np.array([[0.0, 0.45, 0.85], [0.85, 0.2, 0.25], [0.2, 0.55, 0.1], [0.9, 0.75, 0.1]])
    rgb = np.vstack([anchors, cand])
    pair, single = score_matrix(rgb)
    chosen = [0, 1, 2, 3]
    while len(chosen) < N:
        worst = np.minimum(pair[:, chosen].min(1), single)
        worst[chosen] = -1
        worst[:4] = -1
        chosen.append(int(np.argmax(worst)))

    def objective(idx):
        sub = pair[np.ix_(idx, idx)]
        return min(sub.min(), single[idx].min())

    best = objective(chosen)
    improved = True
    while improved:
        improved = False
        for pos in range(4, N):
            others = chosen[:pos] + chosen[pos + 1 :]
            m = np.minimum(pair[:, others].min(1), single)
            m[others] = -1
            m[:4] = -1
            j = int(np.argmax(m))
            trial = others[:pos] + [j] + others[pos:]
            val = objective(trial)
            if val > best + 1e-9:
                chosen, best, improved = trial, val, True
    hexes = ["#{:02X}{:02X}{:02X}".format(*(np.round(rgb[i] * 255).astype(int))) for i in chosen]
    print("objective (min Delta E 2000):", round(best, 2))
    print(hexes)


if __name__ == "__main__":
    main()
