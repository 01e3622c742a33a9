"""Yade speed: beads x steps per second at 1 and 2 threads, before and after (issue 29).

"before" is the old time stepping (dt = t_c / 16 throughout, settling included), "after" the
default of today (dt = t_c / ``steps_per_contact`` while driven, t_c /
``settle_steps_per_contact`` while settling); both at 1 and 2 OpenMP threads, measured in
the same run on the same point (preset A, 60 Hz, Gamma 17, ``--beads`` beads, ``--cycles``
driven cycles, the default settling), and "after" at 2 threads once more with
``OMP_WAIT_POLICY=PASSIVE`` (idle threads sleep instead of spinning: what a shared machine
needs).

The rates are beads x time steps per second of the driven part (sampling included) and of
the settling, by **CPU time** of the Yade process (``time.process_time`` in the script: what
a run costs, independent of the load of a shared machine) and by wall time (what a quiet
machine would show; on a loaded one the wall rate of 2 threads says little).  The time of a
2000-bead, 40-cycle point is extrapolated from the CPU rates per bead and step (settling
and drive separately; the cost per bead-step is nearly independent of the bead count):
on one core of a quiet machine that is its wall time.  ``--full`` also runs that point with
the defaults on 1 thread and reports its CPU and wall time.

Run: ``python benchmarks/bench_dem.py [--beads 500] [--cycles 3] [--full]`` (through
``/work/bin/heavy`` on the shared machine).
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
from pathlib import Path

import wetgranular as wg
from wetgranular.dem import DemConfig, YadeMissing, find_yade
from wetgranular.dem.run import run_point

OLD = {"steps_per_contact": 16.0, "settle_steps_per_contact": 0.0}  # before issue 29
FULL_BEADS, FULL_CYCLES = 2000, 40


def one(beads: int, cycles: float, threads: int, old: bool, passive: bool = False) -> dict:
    extra = OLD if old else {}
    saved = os.environ.get("OMP_WAIT_POLICY")
    if passive:  # idle OpenMP threads sleep instead of spinning (a shared machine)
        os.environ["OMP_WAIT_POLICY"] = "PASSIVE"
    try:
        with tempfile.TemporaryDirectory() as tmp:
            cfg = DemConfig(beads=beads, cycles=cycles, threads=threads, **extra)
            res = run_point(wg.preset("A"), 60.0, 17.0, Path(tmp) / "run", config=cfg)
            m = res.trajectory.meta
    finally:
        if passive:
            os.environ.pop("OMP_WAIT_POLICY", None)
            if saved is not None:
                os.environ["OMP_WAIT_POLICY"] = saved
    return {
        "threads": threads,
        "beads": beads,
        "variant": ("before" if old else "after") + (" passive" if passive else ""),
        "settle_steps": m["settle_steps"],
        "steps": m["steps"],
        "steps_per_cycle": m["steps"] / cycles,
        "settle_cpu": m["settle_cpu"],
        "drive_cpu": m["drive_cpu"],
        "sample_cpu": m["sample_cpu"],
        "settle_wall": m["settle_seconds"],
        "drive_wall": m["drive_seconds"],
        "rate_drive_cpu": beads * m["steps"] / m["drive_cpu"],
        "rate_drive_wall": beads * m["steps"] / m["drive_seconds"],
        "rate_settle_cpu": beads * m["settle_steps"] / m["settle_cpu"],
    }


def estimate_full(r: dict, cycles: float) -> float:
    """CPU seconds of a 2000-bead, 40-cycle point from the per bead-step costs of ``r``."""
    settle = FULL_BEADS * r["settle_steps"] / r["rate_settle_cpu"]
    drive = FULL_BEADS * FULL_CYCLES * r["steps_per_cycle"] / r["rate_drive_cpu"]
    return settle + drive


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--beads", type=int, default=500)
    ap.add_argument("--cycles", type=float, default=3.0)
    ap.add_argument("--full", action="store_true", help="also run 2000 beads x 40 cycles")
    args = ap.parse_args()
    try:
        find_yade()
    except YadeMissing as exc:
        print(f"skipped: {exc}")
        return
    load = os.getloadavg()[0]
    rows = [one(args.beads, args.cycles, t, old) for old in (True, False) for t in (1, 2)]
    rows.append(one(args.beads, args.cycles, 2, False, passive=True))
    print(
        f"{args.beads} beads, 60 Hz, Gamma 17, {args.cycles:g} cycles; load average {load:.1f} "
        "at the start; beads x steps per second:"
    )
    print(
        "  variant        threads  drive/CPU-s  drive/wall-s  settle/CPU-s  steps/cycle"
        "  settle steps"
    )
    for r in rows:
        print(
            f"  {r['variant']:<13}  {r['threads']:>7}  {r['rate_drive_cpu']:11.3g}  "
            f"{r['rate_drive_wall']:12.3g}  {r['rate_settle_cpu']:12.3g}  "
            f"{r['steps_per_cycle']:11.0f}  {r['settle_steps']:12d}"
        )
    b1, a1 = rows[0], rows[2]
    b2, a2 = rows[1], rows[3]
    est_b, est_a = estimate_full(b1, args.cycles), estimate_full(a1, args.cycles)
    wall_b = b2["rate_drive_wall"] / b1["rate_drive_wall"]
    wall_a = a2["rate_drive_wall"] / a1["rate_drive_wall"]
    cpu_b = b1["rate_drive_cpu"] / b2["rate_drive_cpu"]
    cpu_a = a1["rate_drive_cpu"] / a2["rate_drive_cpu"]
    print(
        f"  2 threads / 1 thread, wall rate of the drive: before {wall_b:.2f}, after "
        f"{wall_a:.2f}; CPU per bead-step on 2 threads: {cpu_b:.2f} and {cpu_a:.2f} x 1 thread"
    )
    print(
        f"  2000 beads x 40 cycles, 1 thread, CPU (= wall on a quiet core): before "
        f"{est_b / 60:.1f} min, after {est_a / 60:.1f} min (x{est_b / est_a:.2f}; "
        "target <= 10 min)"
    )
    out = {"rows": rows, "load": load, "estimate_before_s": est_b, "estimate_after_s": est_a}
    if args.full:
        with tempfile.TemporaryDirectory() as tmp:
            cfg = DemConfig(beads=FULL_BEADS, cycles=FULL_CYCLES, threads=1)
            res = run_point(wg.preset("A"), 60.0, 17.0, Path(tmp) / "run", config=cfg)
            m = res.trajectory.meta
        print(
            f"  2000 beads x 40 cycles, 1 thread, measured: CPU {m['cpu_seconds'] / 60:.1f} min, "
            f"wall {m['wall_seconds'] / 60:.1f} min"
        )
        out["measured_full"] = {k: m[k] for k in ("cpu_seconds", "wall_seconds", "steps")}
    print("json:", json.dumps(out))


if __name__ == "__main__":
    main()
