"""The Dask backend against the local one: same sweep, 1 and 2 worker processes.

Preset A (willett rupture), f 20:120:1 Hz x Gamma 0:30:0.05 by default, default blocks (one
task per block, cut into row ranges when there are fewer than 4 blocks per worker).  Measured
in the same run, compilation excluded (every backend does one warm-up sweep first;
LocalCluster start-up is reported separately), the backends interleaved in every repetition
so that load from other processes on the machine hits them alike:

* wall time of ``wetgranular.diagram`` (median of ``--repeat``) on the local backend (numba
  threads on all cores), on a LocalCluster with 1 worker process and with 2 worker processes;
* the scaling efficiency t1 / (2 t2) (target >= 80 % on a 2-core machine);
* the per-task overhead: (1-worker wall - summed in-task compute) / tasks, i.e. what Dask,
  pickling, transfer and the client-side sink add per block, as a fraction of a block's
  compute time (target < 5 %); and the round trip of tiny no-op tasks on 1 worker.

Run: ``python benchmarks/bench_cluster.py [--f 20:120:1] [--gamma 0:30:0.05] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import statistics
import time

import numpy as np


def _range(text: str) -> np.ndarray:
    a, b, s = (float(x) for x in text.split(":"))
    return a + s * np.arange(int(round((b - a) / s)) + 1)


def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def _median_stats(runs):
    """The run with the median wall time."""
    return sorted(runs, key=lambda s: s.wall_s)[len(runs) // 2]


def _noop(i):
    return i


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--f", default="20:120:1", help="start:stop:step (Hz), stop inclusive")
    ap.add_argument("--gamma", default="0:30:0.05", help="start:stop:step, stop inclusive")
    ap.add_argument("--block-cells", type=int, default=None, help="cells per task")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--noop-tasks", type=int, default=1000)
    args = ap.parse_args()
    logging.basicConfig(level=logging.WARNING)

    import distributed
    import xarray as xr

    logging.getLogger("distributed").setLevel(logging.WARNING)  # after dask configured it

    import wetgranular as wg
    from wetgranular.sweep.blocks import block_slices
    from wetgranular.sweep.diagram import BLOCK_CELLS
    from wetgranular.sweep.distributed import local_cluster, run_blocks

    params = wg.preset("A")
    f, gamma = _range(args.f), _range(args.gamma)
    block_cells = args.block_cells or BLOCK_CELLS
    rows = max(1, min(f.size, -(-block_cells // gamma.size)))
    slices = block_slices(f.size, rows)
    todo = list(range(len(slices)))
    ncell = f.size * gamma.size
    print(
        f"preset A ({params.options.rupture}), {f.size} x {gamma.size} = {ncell} cells, "
        f"{len(slices)} blocks of {rows} x {gamma.size} cells; {os.cpu_count()} cores; "
        f"median of {args.repeat}"
    )

    def sweep(scheduler=None, workers=None):
        return wg.diagram(
            params,
            f,
            gamma,
            block_cells=block_cells,
            progress=False,
            scheduler=scheduler,
            workers=workers,
        )

    load0 = os.getloadavg()[0]
    ref = sweep()  # warm-up (JIT cache)
    with contextlib.ExitStack() as stack:
        clients, t_start = {}, {}
        for n in (1, 2):
            t0 = time.perf_counter()
            cluster = stack.enter_context(local_cluster(n))
            clients[n] = stack.enter_context(distributed.Client(cluster, set_as_default=False))
            t_start[n] = time.perf_counter() - t0
            ds = sweep(clients[n])  # warm-up: every worker loads the JIT cache
            xr.testing.assert_identical(ds, ref)
        # interleaved repetitions, so that load from other processes hits every backend alike
        walls = {"local": [], "local1": [], 1: [], 2: []}
        stats = {1: [], 2: [], "fine": []}
        fine = block_slices(f.size, max(1, rows // 4))  # 4x more, 4x smaller tasks
        for _ in range(args.repeat):
            walls["local"].append(_timed(sweep))
            walls["local1"].append(_timed(lambda: sweep(workers=1)))
            for n in (1, 2):
                walls[n].append(_timed(lambda c=clients[n]: sweep(c)))
                stats[n].append(
                    run_blocks(clients[n], params, f, gamma, slices, todo, lambda i, d: None)
                )
            stats["fine"].append(
                run_blocks(clients[1], params, f, gamma, fine, range(len(fine)), lambda i, d: None)
            )
        c1 = clients[1]
        c1.gather(c1.map(_noop, range(50)))
        t0 = time.perf_counter()
        c1.gather(c1.map(_noop, range(args.noop_tasks), pure=False))
        noop = (time.perf_counter() - t0) / args.noop_tasks
    load1 = os.getloadavg()[0]

    t_local = statistics.median(walls["local"])
    print(f"load average (1 min) {load0:.1f} at start, {load1:.1f} at end")
    print(
        f"local backend (numba threads)    {t_local:7.3f} s   {1e6 * t_local / ncell:6.2f} us/cell"
    )
    t_local1 = statistics.median(walls["local1"])
    print(
        f"local backend, 1 numba thread    {t_local1:7.3f} s   "
        f"(control: the machine gives 2 threads t(1) / (2 t(2)) = "
        f"{t_local1 / (2 * t_local):6.1%})"
    )
    t = {}
    for n in (1, 2):
        t[n] = statistics.median(walls[n])
        s = _median_stats(stats[n])
        print(
            f"LocalCluster, {n} worker process{'es' if n > 1 else '  '} {t[n]:7.3f} s   "
            f"{1e6 * t[n] / ncell:6.2f} us/cell   local/this = {t_local / t[n]:5.2f}   "
            f"({s.tasks} tasks; cluster start-up {t_start[n]:.1f} s, not included)"
        )
    print(f"scaling efficiency t1 / (2 t2) = {t[1] / (2 * t[2]):6.1%}   (target >= 80 %)")
    # on 1 worker, wall - compute = fixed latency of a run + overhead x tasks; two task sizes
    # separate the two
    s1, sf = _median_stats(stats[1]), _median_stats(stats["fine"])
    idle1, idlef = s1.wall_s - s1.compute_s, sf.wall_s - sf.compute_s
    per_task = (idlef - idle1) / (sf.tasks - s1.tasks)
    fixed = idle1 - per_task * s1.tasks
    mean_task = s1.compute_s / s1.tasks
    print(
        f"1 worker, wall - compute: {1e3 * idle1:5.1f} ms for {s1.tasks} tasks "
        f"({idle1 / s1.wall_s:5.2%} of the run), {1e3 * idlef:5.1f} ms for {sf.tasks} tasks"
    )
    print(
        f"per-task overhead: {1e3 * per_task:6.2f} ms per task = "
        f"{per_task / mean_task:5.2%} of a default task's {1e3 * mean_task:.0f} ms compute "
        f"(target < 5 %); fixed latency per run {1e3 * fixed:5.1f} ms"
    )
    print(
        f"no-op task round trip, 1 worker: {1e3 * noop:6.3f} ms per task "
        f"({args.noop_tasks} tasks, sequential latency, an upper bound of the cost)"
    )
    s2 = _median_stats(stats[2])
    print(
        f"2 workers: busy {s2.efficiency:6.1%} of the wall time "
        f"({s2.compute_s:.3f} s in {s2.tasks} tasks over {s2.wall_s:.3f} s wall)"
    )


if __name__ == "__main__":
    main()
