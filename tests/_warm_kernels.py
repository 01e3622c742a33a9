"""Compile the package's main numba kernels once, serially, into the on-disk cache.

Run by ``tests/conftest.py`` in the xdist controller before the workers start: on a cold
cache (a fresh clone) the two workers and the command-line tests' child processes would
otherwise each compile the same kernels at the same moment (numba has no cross-process
compile lock), which cost several minutes of the suite's wall time. Each call is small; a
failure here is reported and ignored (the tests then compile what they need).
"""

from __future__ import annotations

import sys
import time

import numpy as np


def main(group: int | None = None) -> int:
    """Run the warm-up calls of ``group`` (0 or 1: the two halves run side by side), or all."""
    import wetgranular as wg
    from wetgranular.lattice import LatticeParams, run_lattice

    t0 = time.process_time()
    a = wg.preset("A")
    fourier = wg.preset("A", drive=[("1/2", 0.2, 0.0)])
    bouncy = a.replace(restitution=0.3)
    f, g = np.array([50.0, 60.0]), np.array([10.0, 20.0])
    steps = [
        lambda: wg.periodicity(a, 60.0, 20.0),
        lambda: wg.periodicity(fourier, 60.0, 20.0),
        lambda: wg.diagram(a, f, g, progress=False),
        lambda: wg.diagram(fourier, f, g, progress=False),
        lambda: wg.diagram(bouncy, f, g, progress=False),
        lambda: wg.diagram(a, f, g, progress=False, observables=True),
        lambda: wg.diagram(a, f, g, progress=False, continuation="both"),
        lambda: wg.diagram(a, f, g, progress=False, basins=4),
        lambda: wg.trajectory(a, 60.0, 20.0, 2),
        lambda: wg.trajectory(fourier, 60.0, 20.0, 2),
        lambda: wg.basins(a, 60.0, 20.0, n=4),
        lambda: wg.observables(a, 60.0, 20.0),
        lambda: wg.bifurcation(a, 60.0, np.array([18.0, 20.0]), impacts=8),
        lambda: run_lattice(a, 50.0, 17.3, LatticeParams(size=8), cycles=2),
    ]
    if group is not None:  # the sine diagram's kernels in one process, the rest in the other
        half = (0, 2, 4, 5, 6, 7) if group == 0 else (1, 3, 8, 9, 10, 11, 12, 13)
        steps = [steps[i] for i in half]
    for step in steps:
        try:
            step()
        except Exception as exc:  # noqa: BLE001 - a warm-up never fails the suite
            print(f"warm-up step failed (ignored): {type(exc).__name__}: {exc}", file=sys.stderr)
    print(f"kernels warmed in {time.process_time() - t0:.1f} CPU s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else None))
