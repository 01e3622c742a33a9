"""Cost of any periodic drive: biharmonic and subharmonic drives against the pure sine.

Preset A (willett), the grid of ``bench_diagram.py`` restricted to Gamma 6-30 and thinned to
every 4th frequency and 2nd Gamma (51 x 241 cells, f 20-120 Hz), one core.  For each drive
the same cells are classified through ``kernel_record`` + ``classify_grid`` (the record
preparation, which isolates the release windows and convexity changes of a Fourier drive,
is included), interleaved repetitions, medians.  Target (issue 12): a biharmonic drive
costs <= 2x the pure sine per point.  The first call (compile/cache load) is excluded.
Run: ``python benchmarks/bench_drive.py``.
"""

from __future__ import annotations

import statistics
import time

import numba
import numpy as np

import wetgranular as wg
from wetgranular.core import classify_grid
from wetgranular.model.record import kernel_record

DRIVES = {
    "sine": "",
    "biharmonic 2f (r 0.3, 90 deg)": "2:0.3:90deg",
    "subharmonic f/2 (r 0.2)": "1/2:0.2:0",
    "two terms 3f/2 + f/3": "3/2:0.2:30deg,1/3:0.1:0",
}


def run(params, f, g):
    K, ok = kernel_record(params, f, g)
    return classify_grid(K, ok)


def main(repeat: int = 5) -> None:
    numba.set_num_threads(1)
    ff, gg = np.meshgrid(
        np.linspace(20, 120, 201)[::4], np.arange(6.0, 30.0001, 0.1), indexing="ij"
    )
    f, g = ff.ravel(), gg.ravel()
    n = f.size
    ps = {name: wg.preset("A", drive=d) for name, d in DRIVES.items()}
    for p in ps.values():  # warm-up: cache load / compile
        run(p, f[:20], g[:20])
    times = {name: [] for name in ps}
    prep = {name: [] for name in ps}
    for _ in range(repeat):  # interleaved, so a load change hits every drive alike
        for name, p in ps.items():
            t = time.perf_counter()
            K, ok = kernel_record(p, f, g)
            t1 = time.perf_counter()
            classify_grid(K, ok)
            t2 = time.perf_counter()
            times[name].append((t2 - t) / n * 1e6)
            prep[name].append((t1 - t) / n * 1e6)
    base = statistics.median(times["sine"])
    print(f"bench_drive: {n} grid cells of preset A (f 20-120 Hz, Gamma 6-30), 1 core")
    print(f"{'drive':34s} {'us/point':>9s} {'of which record':>16s} {'ratio to sine':>14s}")
    for name in ps:
        med = statistics.median(times[name])
        print(f"{name:34s} {med:9.2f} {statistics.median(prep[name]):16.2f} {med / base:14.2f}")


if __name__ == "__main__":
    main()
