"""Cost of the lattice of coupled bouncing columns per column-cycle, against one column.

Anchor (measured in the same run): one single-particle cycle of the event-driven core
kernel (``wetgranular.core.simulate_events``, the engine of ``wetgranular.periodicity``) at
the same (f, Gamma), 1 thread, median of 5 runs of 2000 cycles.  The lattice is timed with
1 and 2 numba threads (median of ``--repeat`` runs; compilation excluded); CPU time per
column-cycle is reported next to wall time because the machine may be shared.  ``--full``
also times the issue's case, 128 x 128 columns for 500 cycles with 2 threads (issue 28:
limit 60 s wall on a quiet 2-core machine), and its ratio per column-cycle to the single
particle of the same run.  ``--mechanism`` picks the lattice (default: transport).

Run: ``python benchmarks/bench_lattice.py [--size 64] [--cycles 40] [--full] [--only-full]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numba
import numpy as np

import wetgranular as wg
from wetgranular.core import simulate_events
from wetgranular.lattice import LatticeParams, run_lattice
from wetgranular.model.point import kernel_args


def single_particle_us_per_cycle(p, f: float, gamma: float, cycles: float = 2000.0):
    """Median CPU and wall microseconds per cycle of the event-driven core kernel."""
    rec, _ok = kernel_args(p, [f], [gamma])
    k = np.ascontiguousarray(rec[0])
    simulate_events(k, 10.0, 100000)
    cpu, wall = [], []
    for _ in range(5):
        c, t = time.process_time(), time.perf_counter()
        simulate_events(k, cycles, 1_000_000)
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - t)
    return 1e6 * statistics.median(cpu) / cycles, 1e6 * statistics.median(wall) / cycles


def lattice_us_per_column_cycle(p, f, gamma, size, cycles, repeat, mechanism="transport"):
    """Median CPU and wall microseconds per column-cycle of the lattice, and the wall time."""
    lp = LatticeParams(size=size, mechanism=mechanism)
    run_lattice(p, f, gamma, LatticeParams(size=8, mechanism=mechanism), cycles=2)  # compile
    cpu, wall = [], []
    m = 0
    for _ in range(repeat):
        c, t = time.process_time(), time.perf_counter()
        r = run_lattice(p, f, gamma, lp, cycles=cycles, init="phases", phase_cycles=0)
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - t)
        m = r.geo.n_columns
    n = m * cycles
    return (
        1e6 * statistics.median(cpu) / n,
        1e6 * statistics.median(wall) / n,
        statistics.median(wall),
        m,
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=int, default=64)
    ap.add_argument("--cycles", type=int, default=40)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--full", action="store_true", help="also 128 x 128 for 500 cycles")
    ap.add_argument("--only-full", action="store_true", help="only the 128 x 128 case")
    ap.add_argument("--mechanism", default="transport", choices=("transport", "columns"))
    a = ap.parse_args()
    p = wg.preset("A")
    print(
        f"bench_lattice: preset A, steps_per_cycle={LatticeParams().steps_per_cycle}, "
        f"mechanism={a.mechanism}"
    )
    cases = () if a.only_full else ((50.0, 17.3, "period 2"), (70.0, 22.0, "period 3, II"))
    for f, gamma, label in cases:
        numba.set_num_threads(1)
        ref_cpu, ref_wall = single_particle_us_per_cycle(p, f, gamma)
        print(
            f"  f={f:g} Hz Gamma={gamma:g} ({label}): single particle "
            f"{ref_cpu:.2f} us CPU / {ref_wall:.2f} us wall per cycle (median)"
        )
        for threads in (1, 2):
            numba.set_num_threads(threads)
            cpu, wall, total, m = lattice_us_per_column_cycle(
                p, f, gamma, a.size, a.cycles, a.repeat, a.mechanism
            )
            print(
                f"    lattice {a.size}x{a.size} ({m} columns) x {a.cycles} cycles, "
                f"{threads} thread(s): {cpu:.2f} us CPU, {wall:.2f} us wall per column-cycle "
                f"(median); ratio to one single-particle cycle: CPU {cpu / ref_cpu:.2f}x, "
                f"wall {wall / ref_wall:.2f}x"
            )
    if a.full or a.only_full:
        numba.set_num_threads(1)
        ref_cpu, ref_wall = single_particle_us_per_cycle(p, 50.0, 17.3)
        threads = min(2, numba.config.NUMBA_NUM_THREADS)
        numba.set_num_threads(threads)
        lp = LatticeParams(size=128, mechanism=a.mechanism)
        run_lattice(p, 50.0, 17.3, LatticeParams(size=8, mechanism=a.mechanism), cycles=2)
        c, t = time.process_time(), time.perf_counter()
        r = run_lattice(p, 50.0, 17.3, lp, cycles=500, init="phases")
        total = time.perf_counter() - t
        cpu = time.process_time() - c
        n = r.geo.n_columns * 500
        print(
            f"  full: 128x128 ({r.geo.n_columns} columns) x 500 cycles, {threads} thread(s): "
            f"{total:.1f} s wall (limit 60 s), {cpu:.1f} s CPU, kernels {r.wall_time:.1f} s; "
            f"per column-cycle {1e6 * total / n:.2f} us wall, {1e6 * cpu / n:.2f} us CPU; "
            f"single particle {ref_cpu:.2f} us CPU per cycle: ratio CPU "
            f"{1e6 * cpu / n / ref_cpu:.2f}x, wall {1e6 * total / n / ref_wall:.2f}x"
        )


if __name__ == "__main__":
    main()
