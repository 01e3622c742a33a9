"""The impact law's cost at e = 0: this tree against main's code, in the same run.

The benchmark grid of bench_diagram.py (201 x 601 cells, f 20-120 Hz, Gamma 0-30, preset A,
willett) is swept on one numba thread by this tree and by a checkout of main (the code before
the restitution was added), alternately, each in its own process; the CPU time of the sweep
(``time.process_time``, median of the runs) is compared, and the results of the two must be
equal bit for bit (state, periods, lid contact, Lyapunov exponent).  Also printed: the cost of
the same grid with e = 0.5 (the impact law at work), for information.

Run: ``python benchmarks/bench_restitution.py --baseline-src /path/to/main/src``.  The
baseline process gets a numba cache directory of its own (nothing is written into the
baseline checkout).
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

HERE_SRC = Path(__file__).resolve().parent.parent / "src"

CHILD = r"""
import json, sys, time
import numpy as np
import numba
numba.set_num_threads(1)
import wetgranular as wg
kw = json.loads(sys.argv[1])
f = np.linspace(20, 120, 201)
g = np.linspace(0, 30, 601)
p = wg.preset("A", **kw)
wg.diagram(p, f[:2], g[:20], progress=False)  # load the compiled kernels
t = time.process_time()
ds = wg.diagram(p, f, g, progress=False)
cpu = time.process_time() - t
out = sys.argv[2]
if out:
    np.savez(out, **{v: np.asarray(ds[v].values) for v in
             ("state", "stick_period", "attractor_period", "lid_contact", "lyapunov")})
print(json.dumps({"cpu": cpu}))
"""


def run(src: Path, kw: dict, out: str, cache: str | None) -> float:
    """CPU seconds of one sweep by the code under ``src`` (a fresh process)."""
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1")
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = cache
    res = subprocess.run(
        [sys.executable, "-c", CHILD, json.dumps(kw), out],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(res.stdout.strip().splitlines()[-1])["cpu"]


def main() -> None:
    import numpy as np

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline-src", type=Path, required=True, help="main's src directory")
    ap.add_argument("--src", type=Path, default=HERE_SRC, help="this tree's src directory")
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    here = args.src
    with tempfile.TemporaryDirectory() as tmp:
        cache = os.path.join(tmp, "numba-baseline")
        t_main, t_here = [], []
        for i in range(args.runs):
            t_main.append(run(args.baseline_src, {}, os.path.join(tmp, f"main{i}.npz"), cache))
            t_here.append(run(here, {}, os.path.join(tmp, f"here{i}.npz"), None))
        a = np.load(os.path.join(tmp, "main0.npz"))
        b = np.load(os.path.join(tmp, "here0.npz"))
        same = all(np.array_equal(a[k], b[k], equal_nan=True) for k in a.files)
        t_rest = [run(here, {"restitution": 0.5}, "", None) for _ in range(args.runs)]
    m, h, r = (statistics.median(x) for x in (t_main, t_here, t_rest))
    print("bench_restitution: 201 x 601 cells, preset A willett, 1 numba thread, CPU s")
    for name, med, runs in (("main", m, t_main), ("here", h, t_here)):
        print(
            f"{name}  e=0  : median {med:.2f} s (runs " + ", ".join(f"{x:.2f}" for x in runs) + ")"
        )
    print(f"ratio here/main at e=0: {h / m:.3f}")
    print(f"results bit-identical to main at e=0: {same}")
    print(f"here  e=0.5: median {r:.2f} s (ratio to e=0: {r / h:.2f})")


if __name__ == "__main__":
    main()
