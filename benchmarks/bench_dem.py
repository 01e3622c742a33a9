"""Yade speed on this machine: beads x steps per second with 1 and 2 threads, and the wall
time of a 2000-bead, 40-cycle point (preset A, 60 Hz, Gamma 17).

Each run settles the layer (a short relaxation, ``--settle-max``) and drives it for
``--cycles`` cycles; the rate is beads x driven steps / wall time of the driven part
(sampling at ``--samples-per-cycle`` included, settling excluded), measured in the same
run for 1 and 2 OpenMP threads.
The 40-cycle wall time is the default settling (at most 0.2 s of simulated time) plus 40
cycles, both at the measured 2-thread rate; ``--full`` runs that point for real.
Run: ``python benchmarks/bench_dem.py [--beads 500] [--cycles 1] [--full]``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
from pathlib import Path

import wetgranular as wg
from wetgranular.dem import DemConfig, YadeMissing, find_yade
from wetgranular.dem.run import run_point


def one(
    beads: int, cycles: float, threads: int, repeat: int, settle_max: float, samples: int
) -> dict:
    rates, settle, steps_cycle = [], [], 0
    for k in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            cfg = DemConfig(
                beads=beads,
                cycles=cycles,
                threads=threads,
                seed=1 + k,
                settle_max=settle_max,
                samples_per_cycle=samples,
            )
            res = run_point(wg.preset("A"), 60.0, 17.0, Path(tmp) / "run", config=cfg)
            m = res.trajectory.meta
            rates.append(beads * m["steps"] / m["drive_seconds"])
            settle.append(m["settle_seconds"])
            steps_cycle = m["steps"] / cycles
    return {
        "threads": threads,
        "beads": beads,
        "rate_median": statistics.median(rates),
        "rates": rates,
        "settle_seconds": statistics.median(settle),
        "steps_per_cycle": steps_cycle,
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--beads", type=int, default=500)
    ap.add_argument("--cycles", type=float, default=1.0)
    ap.add_argument("--settle-max", type=float, default=0.02, help="short relaxation (s)")
    ap.add_argument(
        "--samples-per-cycle", type=int, default=10, help="10: the engine; 100: with sampling"
    )
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--full", action="store_true", help="also run 2000 beads x 40 cycles")
    args = ap.parse_args()
    try:
        find_yade()
    except YadeMissing as exc:
        print(f"skipped: {exc}")
        return
    a = (args.beads, args.cycles)
    r1 = one(*a, 1, args.repeat, args.settle_max, args.samples_per_cycle)
    r2 = one(*a, 2, args.repeat, args.settle_max, args.samples_per_cycle)
    print(
        f"beads x steps per second, {args.beads} beads, 60 Hz, Gamma 17 (median of {args.repeat}):"
    )
    print(f"  1 thread : {r1['rate_median']:.3g}")
    print(
        f"  2 threads: {r2['rate_median']:.3g}  "
        f"(speed-up {r2['rate_median'] / r1['rate_median']:.2f})"
    )
    # settling of the default run: 0.05 s damped fall + up to 0.15 s relaxation
    settle_steps = (0.05 + 0.15) / (1 / 60.0 / r2["steps_per_cycle"])
    est = 2000 * (settle_steps + 40 * r2["steps_per_cycle"]) / r2["rate_median"]
    print(
        f"  2000 beads x 40 cycles on 2 threads, estimated: {est / 60:.1f} min (target <= 10 min)"
    )
    out = {"one_thread": r1, "two_threads": r2, "estimate_2000x40_seconds": est}
    if args.full:
        with tempfile.TemporaryDirectory() as tmp:
            cfg = DemConfig(beads=2000, cycles=40, threads=2)
            res = run_point(wg.preset("A"), 60.0, 17.0, Path(tmp) / "run", config=cfg)
            print(
                f"  2000 beads x 40 cycles on 2 threads, measured: {res.wall_seconds / 60:.1f} min"
            )
            out["measured_2000x40_seconds"] = res.wall_seconds
    print("json:", json.dumps(out))


if __name__ == "__main__":
    main()
