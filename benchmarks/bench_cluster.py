"""The Dask backend against the local one: same sweep, 1 and 2 worker processes.

Preset A (willett rupture), f 20:120:1 Hz x Gamma 0:30:0.05 by default, default blocks
(one task per block).  Measured in the same run, compilation excluded (every backend does one
warm-up sweep first; LocalCluster start-up is reported separately):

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
import logging
import os
import statistics
import time

import numpy as np


def _range(text: str) -> np.ndarray:
    a, b, s = (float(x) for x in text.split(":"))
    return a + s * np.arange(int(round((b - a) / s)) + 1)


def _median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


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

    import wetgranular as wg
    from wetgranular.sweep import BLOCK_CELLS
    from wetgranular.sweep.blocks import block_slices
    from wetgranular.sweep.distributed import local_cluster, run_blocks

    params = wg.preset("A")
    f, gamma = _range(args.f), _range(args.gamma)
    block_cells = args.block_cells or BLOCK_CELLS
    rows = max(1, min(f.size, -(-block_cells // gamma.size)))
    slices = block_slices(f.size, rows)
    ncell = f.size * gamma.size
    print(
        f"preset A ({params.options.rupture}), {f.size} x {gamma.size} = {ncell} cells, "
        f"{len(slices)} tasks of {rows} x {gamma.size} cells; {os.cpu_count()} cores; "
        f"median of {args.repeat}"
    )

    def sweep(scheduler=None):
        return wg.diagram(
            params, f, gamma, block_cells=block_cells, progress=False, scheduler=scheduler
        )

    ref = sweep()  # warm-up (JIT cache)
    t_local = _median_time(sweep, args.repeat)
    print(
        f"local backend (numba threads)   {t_local:7.3f} s   {1e6 * t_local / ncell:6.2f} us/cell"
    )

    results = {}
    for n in (1, 2):
        t0 = time.perf_counter()
        with (
            local_cluster(n) as cluster,
            distributed.Client(cluster, set_as_default=False) as client,
        ):
            t_start = time.perf_counter() - t0
            ds = sweep(client)  # warm-up: every worker loads the JIT cache
            assert all((ds[v] == ref[v]).all() or v == "lyapunov" for v in ref.data_vars)
            np.testing.assert_array_equal(ds["lyapunov"].values, ref["lyapunov"].values)
            wall = _median_time(lambda c=client: sweep(c), args.repeat)
            stats = [
                run_blocks(client, params, f, gamma, slices, range(len(slices)), lambda i, d: None)
                for _ in range(args.repeat)
            ]
            noop = None
            if n == 1:
                client.gather(client.map(_noop, range(50)))
                t0 = time.perf_counter()
                client.gather(client.map(_noop, range(args.noop_tasks), pure=False))
                noop = (time.perf_counter() - t0) / args.noop_tasks
        results[n] = (wall, stats, noop, t_start)
        s = min(stats, key=lambda s: s.wall_s)
        print(
            f"LocalCluster, {n} worker process{'es' if n > 1 else '  '} {wall:7.3f} s   "
            f"{1e6 * wall / ncell:6.2f} us/cell   local/this = {t_local / wall:5.2f}   "
            f"(start-up {t_start:.1f} s; run_blocks only: {s.wall_s:.3f} s wall, "
            f"{s.compute_s:.3f} s in {s.tasks} tasks)"
        )

    t1, t2 = results[1][0], results[2][0]
    print(f"scaling efficiency t1 / (2 t2) = {t1 / (2 * t2):6.1%}   (target >= 80 %)")
    s1 = min(results[1][1], key=lambda s: s.wall_s)
    per_task = (s1.wall_s - s1.compute_s) / s1.tasks
    mean_task = s1.compute_s / s1.tasks
    print(
        f"per-task overhead, 1 worker: {1e3 * per_task:6.2f} ms per task = "
        f"{per_task / mean_task:5.2%} of a task's {1e3 * mean_task:.0f} ms compute "
        f"(target < 5 %)"
    )
    print(
        f"no-op task round trip, 1 worker: {1e3 * results[1][2]:6.3f} ms per task "
        f"({args.noop_tasks} tasks)"
    )
    s2 = min(results[2][1], key=lambda s: s.wall_s)
    print(
        f"2 workers busy {s2.efficiency:6.1%} of the run_blocks wall time "
        f"(the rest: waiting for the last block)"
    )


if __name__ == "__main__":
    main()
