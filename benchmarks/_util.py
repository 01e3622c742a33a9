"""Small helpers shared by the benchmark scripts (timing medians, peak memory)."""

from __future__ import annotations

import resource
import statistics
import time


def median_time(fn, repeat: int = 5) -> float:
    """Median wall time of ``fn()`` over ``repeat`` runs (s)."""
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def peak_rss_bytes() -> int:
    """Peak resident set size of this process so far (bytes, Linux)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
