"""Speed of issue 13: basins, continuation, orbit diagrams, observables (ratios in one run).

All on preset A (willett) at the machine's numba threads:

* one-start diagram of the grid (the reference of the ratios), median of ``--repeat`` runs;
* continuation (Gamma stepped up) of the same grid: ratio to the one-start diagram
  (target <= 1.5x);
* observables on: ratio to the one-start diagram (target <= 1.3x);
* basins with 64 starts: measured on a subsample of rows and extrapolated to the grid
  (target <= 60 s for 201 x 601 on two cores; ``--full`` times the whole grid);
* a bifurcation diagram of 2401 Gamma values (6-30, 60 Hz) with 200 impacts each (target
  <= 5 s).

Run: ``python benchmarks/bench_attractors.py [--nf 201 --ng 601 --repeat 3 --full]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _util import median_time  # noqa: E402

import wetgranular as wg  # noqa: E402
from wetgranular.model.attractors import basins_points, bifurcation  # noqa: E402


def main() -> None:
    import numba

    ap = argparse.ArgumentParser()
    ap.add_argument("--nf", type=int, default=201)
    ap.add_argument("--ng", type=int, default=601)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--basin-rows", type=int, default=4)
    ap.add_argument("--full", action="store_true")
    a = ap.parse_args()
    p = wg.preset("A")
    f = np.linspace(20, 120, a.nf)
    g = np.linspace(0, 30, a.ng)
    cells = f.size * g.size
    # warm-up: load every compiled kernel
    wg.diagram(p, f[:2], g[:8], progress=False)
    wg.diagram(p, f[:2], g[:8], progress=False, continuation="up")
    wg.diagram(p, f[:2], g[:8], progress=False, observables=True)
    basins_points(p, f[:2], g[:2], n=4)
    bifurcation(p, 60.0, np.linspace(6, 7, 5), impacts=5)
    print(
        f"bench_attractors: {f.size} x {g.size} = {cells} cells, preset A willett, "
        f"{numba.get_num_threads()} threads, medians of {a.repeat}"
    )
    t_one = median_time(lambda: wg.diagram(p, f, g, progress=False), a.repeat)
    t_cont = median_time(lambda: wg.diagram(p, f, g, progress=False, continuation="up"), a.repeat)
    t_obs = median_time(lambda: wg.diagram(p, f, g, progress=False, observables=True), a.repeat)
    print(f"one-start diagram: {t_one:.2f} s")
    print(f"continuation up:   {t_cont:.2f} s -> ratio {t_cont / t_one:.2f}x (target <= 1.5x)")
    print(f"observables on:    {t_obs:.2f} s -> ratio {t_obs / t_one:.2f}x (target <= 1.3x)")
    rows = np.linspace(0, f.size - 1, min(a.basin_rows, f.size)).astype(int)
    ff, gg = np.meshgrid(f[rows], g, indexing="ij")
    t = time.perf_counter()
    raw = basins_points(p, ff.ravel(), gg.ravel(), n=64)
    t_b = time.perf_counter() - t
    est = t_b / ff.size * cells
    multi = float((raw["n_attractors"] >= 2).mean())
    print(
        f"basins 64 starts: {ff.size} cells ({rows.size} rows) in {t_b:.2f} s -> "
        f"{est:.0f} s estimated for the grid ({est / t_one:.0f}x one start; target <= 60 s); "
        f"{100 * multi:.1f} % of the sampled cells have >= 2 attractors"
    )
    if a.full:
        t = time.perf_counter()
        ds = wg.diagram(p, f, g, progress=False, basins=64)
        t_full = time.perf_counter() - t
        multi = float((ds["n_attractors"].values >= 2).mean())
        print(f"basins 64 starts, whole grid: {t_full:.1f} s; {100 * multi:.2f} % coexistence")
    gb = np.linspace(6, 30, 2401)
    t_bif = median_time(lambda: bifurcation(p, 60.0, gb, impacts=200, locate=False), a.repeat)
    t_loc = median_time(lambda: bifurcation(p, 60.0, gb, impacts=200), 1)
    print(
        f"bifurcation 2401 x 200 impacts: {t_bif:.2f} s (target <= 5 s); with the doublings "
        f"located by bisection: {t_loc:.2f} s"
    )


if __name__ == "__main__":
    main()
