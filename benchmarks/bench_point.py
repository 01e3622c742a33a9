"""Microseconds per point: numba kernel vs the scipy reference, on the same random points.

Preset A, f uniform in 20-120 Hz, Gamma uniform in 6-30.  The kernel is timed on one core
(numba threads = 1) through ``classify_grid`` over all points (median of 5 runs), the
reference point by point.  Compilation is cached (``cache=True``); the first call (load or
compile) is reported separately and excluded.  First, the time to an answer of
``wetgranular point`` from the shell (whole processes, interpreted and compiled kernels).
Run: ``python benchmarks/bench_point.py``.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _util import median_time  # noqa: E402

import wetgranular as wg  # noqa: E402
from wetgranular.core import classify_grid  # noqa: E402
from wetgranular.model.point import kernel_args  # noqa: E402
from wetgranular.model.reference import reference_periodicity  # noqa: E402


def cold_compile_seconds() -> float:
    """Wall time of the first point in a fresh process with an empty numba cache (s)."""
    import os
    import subprocess
    import tempfile

    code = (
        "import time, wetgranular as wg; p = wg.preset('A'); t = time.perf_counter(); "
        "wg.periodicity(p, 60.0, 20.0); print(time.perf_counter() - t)"
    )
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=tmp)
        out = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
        )
    return float(out.stdout.strip().splitlines()[-1])


def cli_seconds(args: list[str], kernels: str | None, runs: int = 7) -> float:
    """Median wall time of ``python -m wetgranular ARGS`` as a whole process (s).

    ``kernels`` sets ``WETGRANULAR_KERNELS`` (None: the command's own choice).
    """
    import os
    import subprocess

    env = {k: v for k, v in os.environ.items() if k != "WETGRANULAR_KERNELS"}
    if kernels is not None:
        env["WETGRANULAR_KERNELS"] = kernels
    cmd = [sys.executable, "-m", "wetgranular", *args]
    subprocess.run(cmd, env=env, capture_output=True, check=True)  # warm caches
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        subprocess.run(cmd, env=env, capture_output=True, check=True)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def cli_startup() -> None:
    """Time to an answer of ``wetgranular point`` from the shell (issue 9: <= 0.3 s).

    The command runs the kernels interpreted for one point (no numba import, see
    ``wetgranular.core._jit``); the compiled path and a bare ``python -c pass`` are timed in
    the same run for comparison, as well as a chaotic point (it runs to the cycle cap).
    """
    import subprocess

    t_py = []
    for _ in range(7):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        t_py.append(time.perf_counter() - t)
    print(f"cli: bare interpreter start {statistics.median(t_py):.3f} s")
    for label, args in (
        ("point --f 60 --gamma 20 (sticking)", ["point", "--f", "60", "--gamma", "20"]),
        ("point --f 103.5 --gamma 18.09 (chaotic)", ["point", "--f", "103.5", "--gamma", "18.09"]),
    ):
        t_i = cli_seconds(args, None)
        t_c = cli_seconds(args, "compiled")
        print(
            f"cli: wetgranular {label}: {t_i:.3f} s (interpreted kernels, the default) vs "
            f"{t_c:.3f} s compiled -> ratio compiled/interpreted {t_c / t_i:.2f}x "
            "(target <= 0.3 s; medians of 7)"
        )


def main(n_kernel: int = 20000, n_ref: int = 60, seed: int = 0) -> None:
    cli_startup()
    rng = np.random.default_rng(seed)
    print(
        f"cold compilation (empty cache, fresh process): {cold_compile_seconds():.1f} s "
        "for the first point; excluded from the figures below"
    )
    numba.set_num_threads(1)
    print(
        f"bench_point: {n_kernel} random points (kernel), {n_ref} of them (reference); "
        "f 20-120 Hz, Gamma 6-30, preset A; 1 core"
    )
    for rupture in ("willett", "instant"):
        p = wg.preset("A", rupture=rupture)
        f = rng.uniform(20, 120, n_kernel)
        g = rng.uniform(6, 30, n_kernel)
        args = kernel_args(p, f, g)
        t0 = time.perf_counter()
        classify_grid(*[a[:2] if isinstance(a, np.ndarray) else a for a in args])
        first = time.perf_counter() - t0
        out = classify_grid(*args)
        t_all = median_time(lambda args=args: classify_grid(*args), 5) / n_kernel
        nonchaotic = out[0] != 3
        a_nc = kernel_args(p, f[nonchaotic], g[nonchaotic])
        t_nc = median_time(lambda a_nc=a_nc: classify_grid(*a_nc), 5) / nonchaotic.sum()
        by_state = []
        for code, name in enumerate(("no_detachment", "sticking", "periodic", "chaotic")):
            sel = out[0] == code
            if sel.sum() == 0:
                continue
            a_s = kernel_args(p, f[sel], g[sel])
            t_s = median_time(lambda a_s=a_s: classify_grid(*a_s), 3) / sel.sum()
            by_state.append(f"{name} {t_s * 1e6:.1f} us ({sel.mean():.1%})")
        # public API, one call per point (includes Python overhead)
        sub = slice(0, 2000)
        t_api = (
            median_time(
                lambda p=p, fs=f[sub], gs=g[sub]: [
                    wg.periodicity(p, a, b) for a, b in zip(fs, gs)
                ],
                3,
            )
            / 2000
        )
        # reference, point by point, on the first n_ref points
        ref_t = []
        agree = 0
        for i in range(n_ref):
            t = time.perf_counter()
            r = reference_periodicity(p, f[i], g[i])
            ref_t.append(time.perf_counter() - t)
            agree += int(r["attractor_period"] == (out[2][i] if out[2][i] >= 0 else None))
        ref_med = statistics.median(ref_t)
        # kernel per point, timed one by one (includes ~0.5 us of Python dispatch)
        from wetgranular.core.bounce import classify

        ker_t = []
        for i in range(n_ref):
            a = (args[0][i],)
            classify(*a)
            reps = []
            for _ in range(7):
                t = time.perf_counter()
                classify(*a)
                reps.append(time.perf_counter() - t)
            ker_t.append(statistics.median(reps))
        per_point_ratio = statistics.median(r / k for r, k in zip(ref_t, ker_t))
        ref_sub = kernel_args(p, f[:n_ref], g[:n_ref])
        k_sub = median_time(lambda ref_sub=ref_sub: classify_grid(*ref_sub), 9) / n_ref
        print(f"[{rupture}] first call (cache load/compile) {first:.2f} s, excluded")
        print(
            f"[{rupture}] kernel: {t_all * 1e6:.2f} us/point (all), "
            f"{t_nc * 1e6:.2f} us/point (non-chaotic, {nonchaotic.mean():.1%} of points); "
            f"public periodicity(): {t_api * 1e6:.1f} us/call"
        )
        print(f"[{rupture}] by state: " + ", ".join(by_state))
        print(
            f"[{rupture}] reference: median {ref_med * 1e6:.0f} us/point; kernel median "
            f"{statistics.median(ker_t) * 1e6:.2f} us/point on the same {n_ref} points -> "
            f"ratio reference/kernel: median of per-point ratios {per_point_ratio:.0f}x, "
            f"total time {sum(ref_t) / (k_sub * n_ref):.0f}x; agreement {agree}/{n_ref}"
        )


if __name__ == "__main__":
    main()
