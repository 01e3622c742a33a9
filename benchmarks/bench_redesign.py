"""The kernel before and after the redesign of issue 9, in the same run: CPU time per point.

Issue 9 turned the kernel into named pieces (a record of constants, a drive piece, a bridge
law registry) and asked that ``bench_point.py`` and ``bench_diagram.py`` be no slower than
before.  This script measures exactly their kernel workloads for this checkout and for an old
commit (default ``8c37e61``, the last commit before the redesign), in child processes that
alternate old, new, old, new ... so that a drift of the shared machine hits both alike, and
prints the medians and the ratio new / old pair by pair:

* ``point``: ``classify_grid`` on the 20000 random points of ``bench_point.py`` (preset A,
  f 20-120 Hz, Gamma 6-30), willett and instant, microseconds per point;
* ``diagram``: the 201 x 601 grid of ``bench_diagram.py`` (preset A, willett), microseconds
  per cell;
* ``records``: building the kernel's input for the 20000 points (``model.kernel_args``:
  loose arrays before, one record per point after), which both benchmarks leave out.

Times are CPU times of the kernel call on one numba thread (``time.process_time``, median of
3 calls in each child), so they do not depend on what else the two cores are doing as much
as wall clocks do; the first call (cache load or compilation) is excluded.  The old source is
extracted with ``git archive`` into a temporary folder (its numba cache is built there on the
first pair).  Run: ``python benchmarks/bench_redesign.py [--old REV] [--pairs N]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, sys, time
import numba
import numpy as np
numba.set_num_threads(1)
import wetgranular as wg
from wetgranular.core import classify_grid
from wetgranular.model.point import kernel_args

def cpu(args, reps=3):
    classify_grid(*args)
    ts = []
    for _ in range(reps):
        t = time.process_time()
        classify_grid(*args)
        ts.append(time.process_time() - t)
    return sorted(ts)[len(ts) // 2]

def cpu_records(p, f, g, reps=5):
    kernel_args(p, f, g)
    ts = []
    for _ in range(reps):
        t = time.process_time()
        kernel_args(p, f, g)
        ts.append(time.process_time() - t)
    return sorted(ts)[len(ts) // 2]

out = {}
rng = np.random.default_rng(0)  # the points of bench_point.py
for rupture in ("willett", "instant"):
    p = wg.preset("A", rupture=rupture)
    f = rng.uniform(20, 120, 20000)
    g = rng.uniform(6, 30, 20000)
    out["point " + rupture] = cpu(kernel_args(p, f, g)) / f.size * 1e6
    out["records " + rupture] = cpu_records(p, f, g) / f.size * 1e6
p = wg.preset("A")
ff, gg = np.meshgrid(np.linspace(20, 120, 201), np.linspace(0, 30, 601), indexing="ij")
out["diagram willett"] = cpu(kernel_args(p, ff.ravel(), gg.ravel()), 1) / ff.size * 1e6
print(json.dumps(out))
"""


def run_child(src: Path) -> dict[str, float]:
    """Kernel CPU times (us per point) of the source tree ``src`` in a fresh process."""
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_NUM_THREADS="1")
    res = subprocess.run(
        [sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", default="8c37e61", help="commit before the redesign")
    ap.add_argument("--pairs", type=int, default=5, help="old/new pairs (median over them)")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        old_root = Path(tmp)
        archive = subprocess.run(
            ["git", "-C", str(ROOT), "archive", a.old, "src"], capture_output=True, check=True
        )
        subprocess.run(["tar", "-x", "-C", str(old_root)], input=archive.stdout, check=True)
        old_src, new_src = old_root / "src", ROOT / "src"
        run_child(old_src)  # build the old tree's numba cache; not counted
        run_child(new_src)
        rows: dict[str, list[tuple[float, float]]] = {}
        for _ in range(a.pairs):
            o = run_child(old_src)
            n = run_child(new_src)
            for key in o:
                rows.setdefault(key, []).append((o[key], n[key]))
    print(
        f"bench_redesign: kernel CPU time, 1 numba thread, old = {a.old}, new = this "
        f"checkout, {a.pairs} alternating pairs (medians)"
    )
    for key, pairs in rows.items():
        old_med = statistics.median(o for o, _ in pairs)
        new_med = statistics.median(n for _, n in pairs)
        ratio = statistics.median(n / o for o, n in pairs)
        print(
            f"{key:>16}: old {old_med:6.2f} us, new {new_med:6.2f} us per point -> "
            f"new/old {ratio:.3f} (pairs: " + ", ".join(f"{n / o:.3f}" for o, n in pairs) + ")"
        )


if __name__ == "__main__":
    main()
