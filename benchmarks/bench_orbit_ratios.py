"""Issue 27: continuation both ways and observables against the plain diagram (one run).

The ratios of h-obs's in-loop observables and one-loop continuation; the basins part of
this file is superseded by ``bench_attractors.py`` (early stop), run it with ``--no-extras``.

All on preset A (willett) at the machine's numba threads:

* one-start diagram of the grid (the reference of the ratios), median of ``--repeat`` runs;
* continuation (Gamma stepped up; both ways, up and down in one compiled loop) of the same
  grid: ratio to the one-start diagram (target <= 1.5x);
* observables on (accumulated inside the classifier): ratio to the one-start diagram
  (target <= 1.3x); and both ways with observables;
* the variants interleaved in each repeat, wall and CPU time (medians);
* basins with 64 starts: measured on a subsample of rows and extrapolated to the grid
  (target <= 60 s for 201 x 601 on two cores; ``--full`` times the whole grid);
* a bifurcation diagram of 2401 Gamma values (6-30, 60 Hz) with 200 impacts each (target
  <= 5 s).

Run: ``python benchmarks/bench_attractors.py [--nf 201 --ng 601 --repeat 3 --full]``
(``--no-extras``: the ratios only, no basins or bifurcation).
"""

from __future__ import annotations

import argparse
import statistics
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
    ap.add_argument("--no-extras", action="store_true")
    a = ap.parse_args()
    p = wg.preset("A")
    f = np.linspace(20, 120, a.nf)
    g = np.linspace(0, 30, a.ng)
    cells = f.size * g.size
    # warm-up: load every compiled kernel
    wg.diagram(p, f[:2], g[:8], progress=False)
    wg.diagram(p, f[:2], g[:8], progress=False, continuation="up")
    wg.diagram(p, f[:2], g[:8], progress=False, observables=True)
    wg.diagram(p, f[:2], g[:8], progress=False, continuation="both", observables=True)
    basins_points(p, f[:2], g[:2], n=4)
    bifurcation(p, 60.0, np.linspace(6, 7, 5), impacts=5)
    print(
        f"bench_attractors: {f.size} x {g.size} = {cells} cells, preset A willett, "
        f"{numba.get_num_threads()} threads, medians of {a.repeat}"
    )
    runs = {
        "one-start diagram": {},
        "continuation up": {"continuation": "up"},
        "continuation both": {"continuation": "both"},
        "observables on": {"observables": True},
        "continuation both + observables": {"continuation": "both", "observables": True},
    }
    wall: dict[str, list[float]] = {k: [] for k in runs}
    cpu: dict[str, list[float]] = {k: [] for k in runs}
    for _ in range(a.repeat):  # interleaved: the load of the machine hits every variant
        for name, kw in runs.items():
            t, c = time.perf_counter(), time.process_time()
            wg.diagram(p, f, g, progress=False, **kw)
            wall[name].append(time.perf_counter() - t)
            cpu[name].append(time.process_time() - c)
    w0 = statistics.median(wall["one-start diagram"])
    c0 = statistics.median(cpu["one-start diagram"])
    t_one = w0
    targets = {"continuation up": 1.5, "continuation both": 1.5, "observables on": 1.3}
    for name in runs:
        w = statistics.median(wall[name])
        c = statistics.median(cpu[name])
        tgt = f" (target <= {targets[name]}x)" if name in targets else ""
        print(
            f"{name + ':':33s} wall {w:6.2f} s, CPU {c:6.2f} s -> ratio to the one-start "
            f"diagram: wall {w / w0:.2f}x, CPU {c / c0:.2f}x{tgt}"
        )
    if a.no_extras:
        return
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
