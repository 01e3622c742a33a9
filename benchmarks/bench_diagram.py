"""The main job's speed: a 201 x 601 diagram (f 20-120 Hz, Gamma 0-30) of preset A, willett.

Prints the wall time on all cores (median of 3), the per-point ratio against
``reference.py`` on a random subsample of the same grid, and the resident memory per grid
cell beyond the interpreter and libraries (peak RSS during the sweep minus the RSS after a
warm-up).  Run: ``python benchmarks/bench_diagram.py``.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _util import peak_rss_bytes  # noqa: E402

import wetgranular as wg  # noqa: E402
from wetgranular.model.reference import reference_periodicity  # noqa: E402


def main(n_ref: int = 80, seed: int = 1) -> None:
    import numba

    p = wg.preset("A")
    f = np.linspace(20, 120, 201)
    g = np.linspace(0, 30, 601)
    wg.diagram(p, f[:2], g[:20], progress=False)  # warm-up (cache load)
    base = peak_rss_bytes()
    times = []
    ds = None
    for _ in range(3):
        t = time.perf_counter()
        ds = wg.diagram(p, f, g, progress=False)
        times.append(time.perf_counter() - t)
    peak = peak_rss_bytes()
    wall = statistics.median(times)
    cells = f.size * g.size
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, cells, n_ref)
    ref_t = []
    for k in idx:
        i, j = divmod(int(k), g.size)
        t = time.perf_counter()
        reference_periodicity(p, f[i], g[j])
        ref_t.append(time.perf_counter() - t)
    ref_total = statistics.mean(ref_t) * cells
    print(
        f"bench_diagram: {f.size} x {g.size} = {cells} cells, preset A willett, "
        f"{numba.get_num_threads()} threads"
    )
    print(
        f"diagram wall time: median {wall:.2f} s (runs: "
        + ", ".join(f"{t:.2f}" for t in times)
        + ") -> target <= 5 s"
    )
    print(
        f"per cell: {wall / cells * 1e6:.2f} us wall; reference on {n_ref} random cells: "
        f"median {statistics.median(ref_t) * 1e6:.0f} us, mean {statistics.mean(ref_t) * 1e6:.0f}"
        f" us -> reference would need {ref_total:.0f} s: ratio {ref_total / wall:.0f}x "
        "(mean-based; target >= 1000x)"
    )
    print(
        f"per-cell ratio with the reference's median instead of its mean: "
        f"{statistics.median(ref_t) / (wall / cells):.0f}x (the mean estimates the total; "
        "the median ignores the slow chaotic cells)"
    )
    print(
        f"memory: peak RSS {peak / 2**20:.0f} MiB, after warm-up {base / 2**20:.0f} MiB -> "
        f"{(peak - base) / cells:.1f} bytes/cell beyond interpreter and libraries "
        "(target <= 100)"
    )
    counts = {s: int((ds.state.values == i).sum()) for i, s in enumerate(wg.sweep.diagram.STATE_FLAGS)}
    print("states:", counts)


if __name__ == "__main__":
    main()
