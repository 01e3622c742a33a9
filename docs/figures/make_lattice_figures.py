"""Regenerate the lattice figures of docs/lattice.md (kink track, Gamma sweep).

Run from the repository root: ``python docs/figures/make_lattice_figures.py [--size 48]``.
Writes docs/figures/lattice_kink_track.png, lattice_sweep_p3.png and lattice_sweep_p3.json.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import wetgranular as wg  # noqa: E402
from wetgranular.lattice import LatticeParams, run_lattice  # noqa: E402
from wetgranular.lattice.analysis import mean_kink_position  # noqa: E402
from wetgranular.lattice.sweep import gamma_sweep, sweep_figure  # noqa: E402

HERE = Path(__file__).parent


def kink_track(size: int, cycles: int) -> None:
    p = wg.preset("A")
    fig, ax = plt.subplots(figsize=(6.5, 3.4), constrained_layout=True)
    for share, style in ((0.0, "o-"), (0.001, "s-"), (0.004, "^-")):
        run = run_lattice(
            p,
            50.0,
            17.3,
            LatticeParams(size=size, mobility_share=share),
            cycles=cycles,
            init="kink",
        )
        x = mean_kink_position(run.strobe_grid()) - (size / 2 - 0.5)
        ax.plot(np.arange(x.size), x, style, ms=3, lw=0.8, label=f"mobility share {share:g}")
    ax.set_xlabel("drive cycle")
    ax.set_ylabel("kink position - planted (spacings)")
    ax.set_title(
        f"planted straight kink, preset A, 50 Hz, \u0393 = 17.3, {size}x{size}", fontsize=9
    )
    ax.legend(fontsize=8)
    fig.savefig(HERE / "lattice_kink_track.png", dpi=110)


def sweep(size: int, cycles: int) -> None:
    p = wg.preset("A")
    rows = gamma_sweep(
        p,
        70.0,
        np.arange(21.0, 25.01, 1.0),
        LatticeParams(size=size),
        cycles=cycles,
        init="spiral",
        k=3,
    )
    (HERE / "lattice_sweep_p3.json").write_text(json.dumps(rows, indent=1, default=float))
    sweep_figure(rows, HERE / "lattice_sweep_p3.png")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=int, default=48)
    ap.add_argument("--cycles", type=int, default=200)
    ap.add_argument("--only", choices=("kink", "sweep"), default=None)
    a = ap.parse_args()
    if a.only in (None, "kink"):
        kink_track(24, 60)
    if a.only in (None, "sweep"):
        sweep(a.size, a.cycles)
