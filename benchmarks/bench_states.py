"""Cost per point by orbit state, and the plain diagram against another source tree.

On the benchmark grid (preset A, willett, f 20-120 Hz x Gamma 0-30, 201 x 601 cells; one
numba thread) the cells are classified once and up to ``--per-state`` of each state are
timed again through ``classify_grid_sine`` (median of ``--repeat``): microseconds per
point for no_detachment, sticking, periodic, chaotic and unresolved cells, with the mean
cycles simulated per cell of that state.

With ``--against SRC`` (for example ``/work/main/src``) the same measurement runs in a child
process on that source tree, on the same cells, and the ratios this tree / that tree are
printed (same run); the plain diagram's five outputs are also compared bit for bit on the
benchmark grids of presets A and B (sine drive) and of preset A with a general drive
(``--drive 2:0.3:40deg``, 101 x 301 cells).

Run: ``python benchmarks/bench_states.py [--against /work/main/src]``.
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

NAMES = ("no_detachment", "sticking", "periodic", "chaotic", "unresolved")
GRIDS = {
    "A": ("A", None, 201, 601),
    "B": ("B", None, 201, 601),
    "A_fourier": ("A", "2:0.3:40deg", 101, 301),
}


def _cpu_median(fn, repeat):
    ts = []
    for _ in range(repeat):
        t = time.process_time()
        fn()
        ts.append(time.process_time() - t)
    return float(np.median(ts))


def measure(per_state: int, repeat: int, seed: int, grids: bool) -> dict:
    """Timings per state (us per point) and, with ``grids``, the plain diagrams' outputs."""
    import numba

    import wetgranular as wg
    from wetgranular.core import classify_grid, classify_grid_sine
    from wetgranular.core.bounce import STUCK, classify_from
    from wetgranular.model.record import kernel_record

    numba.set_num_threads(1)
    p = wg.preset("A")
    f = np.linspace(20, 120, 201)
    g = np.linspace(0, 30, 601)
    ff, gg = np.meshgrid(f, g, indexing="ij")
    F, G = ff.ravel(), gg.ravel()
    K, ok = kernel_record(p, F[:4], G[:4], head_only=True)
    classify_grid_sine(K, ok)  # load the kernels
    K, ok = kernel_record(p, F, G, head_only=True)
    t_grid = _cpu_median(lambda: classify_grid_sine(K, ok), 1)
    state = classify_grid_sine(K, ok)[0]
    rng = np.random.default_rng(seed)
    out: dict = {"grid_cpu_s": t_grid, "cells": int(F.size), "states": {}}
    Kf, _ = kernel_record(p, F, G)
    for code, name in enumerate(NAMES):
        idx = np.flatnonzero(state == code)
        if idx.size == 0:
            continue
        idx = np.sort(rng.choice(idx, min(per_state, idx.size), replace=False))
        Ks, oks = kernel_record(p, F[idx], G[idx], head_only=True)
        t = _cpu_median(lambda Ks=Ks, oks=oks: classify_grid_sine(Ks, oks), repeat)
        cyc = [classify_from(Kf[i], STUCK, 0, 0.0, 0.0, 0.0)[5] for i in idx[:300]]
        out["states"][name] = {
            "share": float((state == code).mean()),
            "us": 1e6 * t / idx.size,
            "cycles": float(np.mean(cyc)),
            "n": int(idx.size),
        }
    if grids:
        res = {}
        for key, (preset, drive, nf, ng) in GRIDS.items():
            q = wg.preset(preset, drive=drive) if drive else wg.preset(preset)
            fa = np.linspace(20, 120, nf)
            ga = np.linspace(0, 30, ng)
            f2, g2 = np.meshgrid(fa, ga, indexing="ij")
            Kq, okq = kernel_record(q, f2.ravel(), g2.ravel())
            res[key] = classify_grid(Kq, okq)
        out["grids"] = res
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--per-state", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--against", default=None, help="another source tree (its src/)")
    ap.add_argument("--emit", default=None, help=argparse.SUPPRESS)
    a = ap.parse_args()
    grids = a.against is not None or a.emit is not None
    if a.emit:  # child process: write the measurement and stop
        r = measure(a.per_state, a.repeat, a.seed, grids)
        arrays = {f"{k}_{i}": v for k, outs in r.pop("grids").items() for i, v in enumerate(outs)}
        np.savez(a.emit, meta=json.dumps(r), **arrays)
        return
    mine = measure(a.per_state, a.repeat, a.seed, grids)
    theirs = None
    if a.against:
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "other.npz")
            env = dict(os.environ, PYTHONPATH=a.against)
            cmd = [sys.executable, str(Path(__file__).resolve()), "--emit", path]
            cmd += ["--per-state", str(a.per_state), "--repeat", str(a.repeat)]
            cmd += ["--seed", str(a.seed)]
            subprocess.run(cmd, env=env, check=True, cwd=tmp)
            z = np.load(path)
            theirs = json.loads(str(z["meta"]))
            theirs["grids"] = {
                k: [z[f"{k}_{i}"] for i in range(5)] for k in GRIDS if f"{k}_0" in z.files
            }
    print(
        f"bench_states: benchmark grid {mine['cells']} cells (preset A willett), 1 thread, "
        f"CPU time; plain classification of the grid {mine['grid_cpu_s']:.2f} s"
        + (f" (other tree {theirs['grid_cpu_s']:.2f} s)" if theirs else "")
    )
    for name, d in mine["states"].items():
        line = (
            f"  {name:13s} {100 * d['share']:5.1f} % of cells: {d['us']:7.1f} us/point, "
            f"{d['cycles']:6.1f} cycles/point"
        )
        if theirs and name in theirs["states"]:
            o = theirs["states"][name]
            line += f" | other tree {o['us']:7.1f} us -> ratio this/other {d['us'] / o['us']:.2f}"
        print(line)
    st = mine["states"]
    if "sticking" in st and "periodic" in st:
        print(f"  periodic / sticking cost: {st['periodic']['us'] / st['sticking']['us']:.1f}x")
    if theirs:
        for key in GRIDS:
            n_diff = sum(
                _differing(x, y) for x, y in zip(mine["grids"][key], theirs["grids"][key])
            )
            print(
                f"  plain diagram {key}: "
                + ("bit-identical" if n_diff == 0 else f"DIFFERS ({n_diff} values)")
                + " to the other tree (state, stick, attractor, lid, lyapunov)"
            )


def _differing(x: np.ndarray, y: np.ndarray) -> int:
    """Entries that differ (NaN equals NaN; floats compared bit for bit otherwise)."""
    if x.shape != y.shape:
        return max(x.size, y.size)
    if x.dtype.kind == "f":
        same = (x.view(np.int64) == y.view(np.int64)) | (np.isnan(x) & np.isnan(y))
    else:
        same = x == y
    return int((~same).sum())


if __name__ == "__main__":
    main()
