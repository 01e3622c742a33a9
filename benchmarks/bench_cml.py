"""Cost of the coupled-map route per site-cycle, against one single-particle cycle.

Anchor (measured in the same run): one cycle of the event-driven core kernel
(``wetgranular.core.simulate_events``) at the same (f, Gamma), median of 5 runs of 2000
cycles.  The coupled-map lattice (``wetgranular.lattice.run_cml``, serial) is timed over
``--cycles`` cycles of an N x N lattice (median of ``--repeat`` runs, compilation excluded),
without phase-resolved frames; CPU time is reported next to wall time (shared machine).

Run: ``python benchmarks/bench_cml.py [--size 48] [--cycles 100] [--coupling 0.1]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import wetgranular as wg
from wetgranular.core import simulate_events
from wetgranular.lattice import run_cml
from wetgranular.model.point import kernel_args


def single_particle_us_per_cycle(p, f, gamma, cycles=2000.0):
    rec, _ok = kernel_args(p, [f], [gamma])
    k = np.ascontiguousarray(rec[0])
    simulate_events(k, 10.0, 100000)
    cpu = []
    for _ in range(5):
        c = time.process_time()
        simulate_events(k, cycles, 1_000_000)
        cpu.append(time.process_time() - c)
    return 1e6 * statistics.median(cpu) / cycles


def cml_us_per_site_cycle(p, f, gamma, size, cycles, coupling, repeat):
    run_cml(p, f, gamma, size=8, cycles=2)  # load the compiled kernels
    cpu, wall = [], []
    m = 0
    for _ in range(repeat):
        c, t = time.process_time(), time.perf_counter()
        r = run_cml(p, f, gamma, size=size, cycles=cycles, coupling=coupling, phase_cycles=0)
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - t)
        m = r.geo.n_columns
    n = m * cycles
    return 1e6 * statistics.median(cpu) / n, 1e6 * statistics.median(wall) / n, m


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=48)
    ap.add_argument("--cycles", type=int, default=100)
    ap.add_argument("--coupling", type=float, default=0.1)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    p = wg.preset("A")
    print("case | CML CPU us/site-cycle | wall | single particle CPU us/cycle | ratio")
    for f, g in ((50.0, 17.3), (70.0, 22.0), (80.0, 23.0)):
        sp = single_particle_us_per_cycle(p, f, g)
        cpu, wall, m = cml_us_per_site_cycle(p, f, g, a.size, a.cycles, a.coupling, a.repeat)
        print(f"{f:g} Hz / {g:g}, {m} sites x {a.cycles} | {cpu:.3g} | {wall:.3g} | "
              f"{sp:.3g} | {cpu / sp:.2f}x")  # fmt: skip


if __name__ == "__main__":
    main()
