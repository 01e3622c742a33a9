"""The first of many evenly spaced phases at which a flight is outside the container.

Shared by the first-impact oracles of ``tests/core/test_flight.py`` (sine drive) and
``tests/test_drive.py`` (Fourier drives): the dense sampling they compare the kernel's root
finding against, computed only where the particle can be outside.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

#: Samples per block (the blocks bound the gap in between).
DENSE_BLOCK = 100


def first_outside(
    t0: float,
    tmax: float,
    m: int,
    gaps: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
    curvature: float,
    tol: float = 0.0,
) -> float | None:
    """The first of ``m`` evenly spaced phases in [t0, t0 + tmax] where a gap is below -tol.

    ``gaps(tau)`` gives the gaps to the bottom and to the lid at the phases ``tau``;
    ``curvature`` bounds |gap''|. Only the samples where the particle can be outside are
    computed; the answer is that of all ``m``: on a block of :data:`DENSE_BLOCK` samples and
    length H whose end samples have the gaps g1, g2 to a wall, the gap stays above
    min(g1, g2) - curvature H^2 / 8; a block where that is positive for both walls holds no
    sample outside. None if no sample is outside.
    """
    step = tmax / (m - 1)

    def phase(i):  # t0 + np.linspace(0.0, tmax, m)[i], without the m-array
        return t0 + np.where(i == m - 1, tmax, i * step)

    # every block is kept when all samples are one phase (tmax = 0, an impact at the
    # launch): then the first sample is the answer
    nodes = np.unique(np.append(np.arange(0, m, DENSE_BLOCK), m - 1)) if tmax else np.arange(2)
    sag = curvature * np.diff(phase(nodes)) ** 2 / 8.0
    low = np.inf
    for g in gaps(phase(nodes)):
        low = np.minimum(low, np.minimum(g[:-1], g[1:]) - sag)
    # the samples of the blocks kept, in order (a block's end is the next one's start)
    starts = nodes[np.flatnonzero(low <= 0.0)]
    idx = np.minimum(starts[:, None] + np.arange(DENSE_BLOCK + 1), m - 1).ravel()
    gb, gl = gaps(phase(idx))
    bad = np.nonzero((gb < -tol) | (gl < -tol))[0]
    return None if len(bad) == 0 else float(phase(idx[bad[0]]))
