"""The public single-point call: its cost above the kernel's, and that it stays constant.

Issue 27: ``wg.periodicity()`` cost 78 us per call on one thread (the kernel 2.5-12 us of it)
and, with the default threads, grew from 180 to 900 us per call within one process (the
single-point path ran the parallel ``prepare_records`` under the TBB threading layer).  This
script times, in one run and on the default threads:

* the kernel alone (``core.bounce.classify`` on a prepared record), per point;
* ``wg.periodicity`` over 10^5 calls, the median of the first and of the last thousand;
* the same for the old path (``kernel_record`` + ``classify``), as the peer;

for a sticking point (60 Hz, Gamma 20) and a periodic one (dry ball, Gamma 3.4).  Target: the
kernel's time plus <= 5 us, the last thousand as cheap as the first.  Run:
``python benchmarks/bench_point_call.py [calls]``.
"""

from __future__ import annotations

import statistics
import sys
import time

import wetgranular as wg
from wetgranular.core.bounce import classify
from wetgranular.model.record import kernel_record


def _per_call(fn, n):
    out = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return out


def main(calls: int = 100_000) -> None:
    import numba

    cases = {
        "sticking (A, 60 Hz, Gamma 20)": (wg.preset("A"), 60.0, 20.0),
        "periodic (dry ball, 20 Hz, Gamma 3.4)": (
            wg.preset("A", surface_tension=0.0, container_height="1 m", rupture="instant"),
            20.0,
            3.4,
        ),
    }
    print(f"bench_point_call: {calls} calls per case, {numba.get_num_threads()} threads")
    for name, (p, f, g) in cases.items():
        K, _ = kernel_record(p, f, g)
        k = K[0]
        classify(k)
        wg.periodicity(p, f, g)
        kern = statistics.median(_per_call(lambda k=k: classify(k), 5000))
        ts = _per_call(lambda p=p, f=f, g=g: wg.periodicity(p, f, g), calls)
        first, last = statistics.median(ts[:1000]), statistics.median(ts[-1000:])

        def old(p=p, f=f, g=g):
            K, ok = kernel_record(p, f, g)
            return classify(K[0])

        peer = statistics.median(_per_call(old, 5000))
        print(f"{name}:")
        print(f"  kernel alone           {kern * 1e6:7.1f} us")
        print(
            f"  wg.periodicity         first 1000 {first * 1e6:7.1f} us, last 1000 "
            f"{last * 1e6:7.1f} us (last/first {last / first:.2f}); above the kernel "
            f"{(last - kern) * 1e6:.1f} us -> target <= 5 us"
        )
        print(f"  kernel_record+classify {peer * 1e6:7.1f} us (the old path; ratio "
              f"{peer / last:.1f}x the new)")  # fmt: skip


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100_000)
