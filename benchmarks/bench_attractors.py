"""Speed of issue 13: basins, continuation, orbit diagrams, observables (ratios in one run).

All on preset A (willett) at the machine's numba threads:

* one-start diagram of the grid (the reference of the ratios), median of ``--repeat`` runs;
* continuation (Gamma stepped up) of the same grid: ratio to the one-start diagram
  (target <= 1.5x);
* observables on: ratio to the one-start diagram (target <= 1.3x);
* basins with 64 starts on a random sample of the grid's cells (``--basin-cells``),
  extrapolated to the grid: today's kernel with its early stop (defaults: confidence 0.95,
  basin fraction 0.1), the same kernel with every start (confidence 1), and the kernel of
  ``--baseline`` (a git commit, default the last one before the early stop; its ``src`` is
  extracted into a temporary folder and timed in a subprocess on the same cells, after a
  warm-up there), with the ratios and the share of cells whose attractor sets agree
  (target <= 30 s for 201 x 601 on two cores; ``--full`` times the whole grid);
* a bifurcation diagram of 2401 Gamma values (6-30, 60 Hz) with 200 impacts each (target
  <= 5 s).

Run: ``python benchmarks/bench_attractors.py [--nf 201 --ng 601 --repeat 3 --full]``;
``--only basins`` skips the rest.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _util import median_time  # noqa: E402

import wetgranular as wg  # noqa: E402
from wetgranular.model.attractors import basins_points, bifurcation  # noqa: E402

#: The last commit before the early stop and the scalar-form basin kernel.
BASELINE = "db58d8b"

_BASELINE_SCRIPT = """
import json, sys, time
import numpy as np
import wetgranular as wg
from wetgranular.model.attractors import basins_points
f, g = np.load(sys.argv[1])
p = wg.preset("A")
basins_points(p, f[:4], g[:4], n=4)
t = time.perf_counter()
c = time.process_time()
raw = basins_points(p, f, g, n=64)
out = {"wall": time.perf_counter() - t, "cpu": time.process_time() - c,
       "sets": [sorted((int(raw["state"][i, a]), int(raw["attractor_period"][i, a]),
                        int(raw["stick_period"][i, a]), bool(raw["lid_contact"][i, a]))
                       for a in range(int(raw["n_attractors"][i]))) for i in range(f.size)]}
print(json.dumps(out))
"""


def _sets(raw) -> list:
    return [
        sorted(
            (
                int(raw["state"][i, a]),
                int(raw["attractor_period"][i, a]),
                int(raw["stick_period"][i, a]),
                bool(raw["lid_contact"][i, a]),
            )
            for a in range(int(raw["n_attractors"][i]))
        )
        for i in range(raw["n_attractors"].size)
    ]


def baseline_basins(ref: str, f: np.ndarray, g: np.ndarray) -> dict | None:
    """Time the basins of commit ``ref`` on the cells (f, g) in a subprocess (None: no git)."""
    repo = Path(__file__).resolve().parent.parent
    with tempfile.TemporaryDirectory() as tmp:
        arch = subprocess.run(
            ["git", "-C", str(repo), "archive", ref, "src"], capture_output=True, check=False
        )
        if arch.returncode != 0:
            print(f"baseline {ref}: git archive failed: {arch.stderr.decode().strip()}")
            return None
        subprocess.run(["tar", "-x", "-C", tmp], input=arch.stdout, check=True)
        cells = Path(tmp) / "cells.npy"
        np.save(cells, np.stack([f, g]))
        script = Path(tmp) / "run.py"
        script.write_text(_BASELINE_SCRIPT)
        env = dict(os.environ, PYTHONPATH=str(Path(tmp) / "src"))
        res = subprocess.run(
            [sys.executable, str(script), str(cells)], env=env, capture_output=True, text=True
        )
        if res.returncode != 0:
            print(f"baseline {ref} failed: {res.stderr.strip().splitlines()[-1:]}")
            return None
        return json.loads(res.stdout.strip().splitlines()[-1])


def bench_basins(p, f: np.ndarray, g: np.ndarray, a) -> None:
    """Basins: early stop, every start and the baseline commit on the same random cells."""
    cells = f.size * g.size
    rng = np.random.default_rng(2027)
    m = min(a.basin_cells, cells)
    pick = rng.choice(cells, size=m, replace=False)
    ff = f[pick // g.size]
    gg = g[pick % g.size]

    def timed(**kw):
        t, c = time.perf_counter(), time.process_time()
        raw = basins_points(p, ff, gg, n=64, **kw)
        return raw, time.perf_counter() - t, time.process_time() - c

    early, t_e, c_e = timed()
    full, t_f, c_f = timed(confidence=1.0)
    est = t_e / m * cells
    used = early["starts_used"]
    print(
        f"basins 64 starts on {m} random cells, early stop (0.95, 0.1): {t_e:.2f} s "
        f"({c_e:.2f} CPU s) -> {est:.1f} s estimated for the grid (target <= 30 s); "
        f"{used.mean():.1f} starts per cell on average, "
        f"{100 * float((early['n_attractors'] >= 2).mean()):.1f} % with >= 2 attractors"
    )
    agree = np.mean([x == y for x, y in zip(_sets(early), _sets(full), strict=True)])
    print(
        f"  every start (confidence 1): {t_f:.2f} s ({c_f:.2f} CPU s) -> ratio early/full "
        f"{t_e / t_f:.2f}; sets equal in {100 * agree:.2f} % of the cells"
    )
    if a.baseline:
        b = baseline_basins(a.baseline, ff, gg)
        if b is not None:
            same = np.mean(
                [x == [tuple(t) for t in y] for x, y in zip(_sets(full), b["sets"], strict=True)]
            )
            print(
                f"  baseline {a.baseline} (every start): {b['wall']:.2f} s ({b['cpu']:.2f} CPU s)"
                f" -> {b['wall'] / m * cells:.1f} s estimated; ratios: early stop "
                f"{t_e / b['wall']:.3f}x, every start {t_f / b['wall']:.3f}x of the baseline; "
                f"sets of every start equal to the baseline's in {100 * same:.2f} % of the cells"
            )
    if a.full:
        t = time.perf_counter()
        ds = wg.diagram(p, f, g, progress=False, basins=64)
        t_full = time.perf_counter() - t
        multi = float((ds["n_attractors"].values >= 2).mean())
        print(
            f"basins 64 starts, whole grid {f.size} x {g.size} with the early stop: "
            f"{t_full:.1f} s (target <= 30 s); {100 * multi:.2f} % coexistence; "
            f"{float(ds['basin_starts'].values.mean()):.1f} starts per cell"
        )


def main() -> None:
    import numba

    ap = argparse.ArgumentParser()
    ap.add_argument("--nf", type=int, default=201)
    ap.add_argument("--ng", type=int, default=601)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--basin-cells", type=int, default=3000)
    ap.add_argument("--baseline", default=BASELINE, help="git commit to compare ('' : none)")
    ap.add_argument("--full", action="store_true")
    ap.add_argument("--only", choices=["basins"], default=None)
    a = ap.parse_args()
    p = wg.preset("A")
    f = np.linspace(20, 120, a.nf)
    g = np.linspace(0, 30, a.ng)
    cells = f.size * g.size
    if a.only == "basins":
        basins_points(p, f[:2], g[:2], n=4)
        print(f"bench_attractors (basins): {numba.get_num_threads()} threads")
        bench_basins(p, f, g, a)
        return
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
    bench_basins(p, f, g, a)
    gb = np.linspace(6, 30, 2401)
    t_bif = median_time(lambda: bifurcation(p, 60.0, gb, impacts=200, locate=False), a.repeat)
    t_loc = median_time(lambda: bifurcation(p, 60.0, gb, impacts=200), 1)
    print(
        f"bifurcation 2401 x 200 impacts: {t_bif:.2f} s (target <= 5 s); with the doublings "
        f"located by bisection: {t_loc:.2f} s"
    )


if __name__ == "__main__":
    main()
