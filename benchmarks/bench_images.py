"""Benchmark of the mobility map (issue 5, part 9).

1. Speed of one 1024 x 1024 map (d = 6 px) for the numba kernel against two plain
   implementations measured in the same run: a NumPy summed-area table (``cumsum``) and
   ``scipy.ndimage.uniform_filter`` of the product.  Prints medians, Mpx/s and ratios.
2. Throughput and peak resident memory of ``mobility_stack`` on a 1024 x 1024 x 2000 8-bit
   TIFF stack (~2 GB) written to a temporary folder (deleted afterwards), run in a child
   process so that its peak RSS (``resource.getrusage``) is its own.

Usage::

    .venv/bin/python benchmarks/bench_images.py            # full run (~1-2 min)
    .venv/bin/python benchmarks/bench_images.py --quick    # 200 frames
    .venv/bin/python benchmarks/bench_images.py --on-the-fly   # frames generated, no file
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time

import numpy as np
from scipy import ndimage

from wetgranular.experiment import mobility_map, mobility_map_numpy


def uniform_filter_version(a, b, d):
    """Plain scipy.ndimage version: mean filter of the product, rescaled, valid part."""
    k = d + 1
    p = a.astype(np.float64) * b.astype(np.float64)
    full = ndimage.uniform_filter(p, size=k, mode="constant") * (k * k)
    lo = k // 2  # uniform_filter centres the window at i (for even k, at i - k//2 .. i + k//2 - 1)
    M, N = a.shape
    return full[lo : lo + M - d, lo : lo + N - d]


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def bench_speed(size, d, repeat):
    rng = np.random.default_rng(0)
    a = rng.integers(0, 256, size=(size, size), dtype=np.uint8)
    b = rng.integers(0, 256, size=(size, size), dtype=np.uint8)
    ref = mobility_map_numpy(a, b, d)
    assert np.array_equal(mobility_map(a, b, d), ref)
    assert np.allclose(uniform_filter_version(a, b, d), ref, rtol=1e-9)
    mobility_map(a, b, d, normalized=True)  # compile
    mpx = size * size / 1e6
    rows = [
        ("numba mobility_map", lambda: mobility_map(a, b, d)),
        ("numba mobility_map normalized", lambda: mobility_map(a, b, d, normalized=True)),
        ("numpy cumsum (summed-area table)", lambda: mobility_map_numpy(a, b, d)),
        ("scipy.ndimage.uniform_filter", lambda: uniform_filter_version(a, b, d)),
        ("numpy cumsum normalized", lambda: mobility_map_numpy(a, b, d, normalized=True)),
    ]
    res = {name: median_time(fn, repeat) for name, fn in rows}
    print(f"\n== one map, {size} x {size} px, d = {d} px, median of {repeat} ==")
    for name, t in res.items():
        print(f"  {name:34s} {t * 1e3:8.2f} ms   {mpx / t:8.1f} Mpx/s")
    fast = res["numba mobility_map"]
    print(
        f"  ratio numpy cumsum / numba        "
        f"{res['numpy cumsum (summed-area table)'] / fast:6.1f}x"
    )
    print(
        f"  ratio uniform_filter / numba      {res['scipy.ndimage.uniform_filter'] / fast:6.1f}x"
    )
    print(
        f"  ratio normalized numpy / numba    "
        f"{res['numpy cumsum normalized'] / res['numba mobility_map normalized']:6.1f}x"
    )
    return res


CHILD = textwrap.dedent(
    """
    import resource, sys, time, json
    import numpy as np
    from wetgranular.experiment import mobility_stack, GeneratorSource
    path = sys.argv[1]
    frames, size, d = (int(x) for x in sys.argv[2:5])
    fly = sys.argv[5] == "1"
    if fly:
        rng = np.random.default_rng(0)
        base = rng.integers(0, 256, size=(size, size), dtype=np.uint8)
        src = GeneratorSource(lambda i: np.roll(base, i, axis=1), frames, (size, size))
    else:
        src = path
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    m = mobility_stack(src, d, frames_per_cycle=10)
    t = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"seconds": t, "peak_rss_kib": rss, "rss_before_kib": rss0,
                      "mean": float(m.mean())}))
    """
)


def write_stack(path, frames, size):
    import tifffile

    rng = np.random.default_rng(1)
    base = rng.integers(0, 256, size=(size, size), dtype=np.uint8)

    def gen():
        for i in range(frames):
            yield np.roll(base, i, axis=1)

    with tifffile.TiffWriter(path, bigtiff=True) as w:
        w.write(gen(), shape=(frames, size, size), dtype=np.uint8, photometric="minisblack")


def bench_stack(frames, size, d, on_the_fly):
    print(f"\n== stack {size} x {size} x {frames} frames (uint8), d = {d} px ==")
    with tempfile.TemporaryDirectory(prefix="wg-bench-") as tmp:
        path = os.path.join(tmp, "stack.tif")
        if not on_the_fly:
            t0 = time.perf_counter()
            write_stack(path, frames, size)
            gb = os.path.getsize(path) / 1e9
            print(f"  wrote {path} ({gb:.2f} GB) in {time.perf_counter() - t0:.1f} s")
        out = subprocess.run(
            [
                sys.executable,
                "-c",
                CHILD,
                path,
                str(frames),
                str(size),
                str(d),
                "1" if on_the_fly else "0",
            ],
            capture_output=True,
            text=True,
            check=True,
        )
    import json

    r = json.loads(out.stdout.strip().splitlines()[-1])
    pairs = frames - 1
    mpx = pairs * size * size / 1e6
    print(f"  source: {'frames generated on the fly' if on_the_fly else 'TIFF on disk'}")
    print(
        f"  {pairs} maps in {r['seconds']:.1f} s: {mpx / r['seconds']:.0f} Mpx/s "
        f"({r['seconds'] / pairs * 1e3:.2f} ms per map, reading included)"
    )
    print(
        f"  peak RSS {r['peak_rss_kib'] / 1024:.0f} MiB (after imports "
        f"{r['rss_before_kib'] / 1024:.0f} MiB); limit 1024 MiB: "
        f"{'OK' if r['peak_rss_kib'] < 1024 * 1024 else 'EXCEEDED'}"
    )
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--bead-px", type=int, default=6)
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--frames", type=int, default=2000)
    ap.add_argument("--quick", action="store_true", help="200 frames, 7 repeats")
    ap.add_argument("--on-the-fly", action="store_true", help="generate frames, no TIFF")
    args = ap.parse_args()
    if args.quick:
        args.frames, args.repeat = 200, 7
    print(f"cpus: {os.cpu_count()}, numpy {np.__version__}")
    bench_speed(args.size, args.bead_px, args.repeat)
    bench_stack(args.frames, args.size, args.bead_px, args.on_the_fly)


if __name__ == "__main__":
    main()
