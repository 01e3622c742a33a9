"""Numba kernels for box sums over (d+1) x (d+1) windows (O(pixels), independent of d).

Kernels trust their inputs (2-D C-contiguous arrays of equal shape, 0 <= d < min(M, N),
``out`` of shape (M - d, N - d) float64).  Rows are processed in strips; inside a strip the
column sums slide down one row at a time (restarting every strip bounds rounding drift for
float input) and every output row is the difference of a prefix sum along the row, so the
cost per pixel does not depend on d.

The kernels are serial and release the GIL (``nogil``): parallelism comes from running
frame pairs on threads (:func:`~wetgranular.experiment.mobility_stack`).  Numba's
``parallel=True`` was measured slower here: its OpenMP layer costs ~8 ms per call on a
shared 2-core machine, more than a whole 1024 x 1024 map (~3 ms).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["box_product_sum", "box_correlation", "strip_height"]


@njit(cache=True)
def strip_height(d: int) -> int:
    """Rows per parallel strip: long enough that the strip start-up (d+1 rows) is cheap."""
    return max(64, 8 * (d + 1))


@njit(cache=True, nogil=True, fastmath=True)
def box_product_sum(a, b, d, out, accumulate):
    """out[i, j] (+)= sum_{p,q=0..d} a[i+p, j+q] * b[i+p, j+q]."""
    M, N = a.shape
    Mo = M - d
    No = N - d
    S = strip_height(d)
    nstrip = (Mo + S - 1) // S
    for s in range(nstrip):
        i0 = s * S
        i1 = min(i0 + S, Mo)
        col = np.zeros(N, np.float64)
        cs = np.empty(N + 1, np.float64)
        for r in range(i0, i0 + d + 1):
            for j in range(N):
                col[j] += np.float64(a[r, j]) * np.float64(b[r, j])
        for i in range(i0, i1):
            if i > i0:
                rn = i + d
                ro = i - 1
                for j in range(N):
                    col[j] += np.float64(a[rn, j]) * np.float64(b[rn, j]) - np.float64(
                        a[ro, j]
                    ) * np.float64(b[ro, j])
            acc = 0.0
            cs[0] = 0.0
            for j in range(N):
                acc += col[j]
                cs[j + 1] = acc
            if accumulate:
                for j in range(No):
                    out[i, j] += cs[j + d + 1] - cs[j]
            else:
                for j in range(No):
                    out[i, j] = cs[j + d + 1] - cs[j]


@njit(cache=True, nogil=True, fastmath=True)
def box_correlation(a, b, d, out, accumulate):
    """Local correlation coefficient of a and b over (d+1) x (d+1) windows.

    out[i, j] (+)= cov / sqrt(var_a var_b); windows where either variance vanishes
    (relative to the mean square, 1e-12) give 0.
    """
    M, N = a.shape
    Mo = M - d
    No = N - d
    S = strip_height(d)
    nstrip = (Mo + S - 1) // S
    inv_n = 1.0 / ((d + 1) * (d + 1))
    for s in range(nstrip):
        i0 = s * S
        i1 = min(i0 + S, Mo)
        ca = np.zeros(N, np.float64)
        cb = np.zeros(N, np.float64)
        caa = np.zeros(N, np.float64)
        cbb = np.zeros(N, np.float64)
        cab = np.zeros(N, np.float64)
        pa = np.empty(N + 1, np.float64)
        pb = np.empty(N + 1, np.float64)
        paa = np.empty(N + 1, np.float64)
        pbb = np.empty(N + 1, np.float64)
        pab = np.empty(N + 1, np.float64)
        for r in range(i0, i0 + d + 1):
            for j in range(N):
                x = np.float64(a[r, j])
                y = np.float64(b[r, j])
                ca[j] += x
                cb[j] += y
                caa[j] += x * x
                cbb[j] += y * y
                cab[j] += x * y
        for i in range(i0, i1):
            if i > i0:
                rn = i + d
                ro = i - 1
                for j in range(N):
                    x = np.float64(a[rn, j])
                    y = np.float64(b[rn, j])
                    u = np.float64(a[ro, j])
                    v = np.float64(b[ro, j])
                    ca[j] += x - u
                    cb[j] += y - v
                    caa[j] += x * x - u * u
                    cbb[j] += y * y - v * v
                    cab[j] += x * y - u * v
            sa = 0.0
            sb = 0.0
            saa = 0.0
            sbb = 0.0
            sab = 0.0
            pa[0] = 0.0
            pb[0] = 0.0
            paa[0] = 0.0
            pbb[0] = 0.0
            pab[0] = 0.0
            for j in range(N):
                sa += ca[j]
                sb += cb[j]
                saa += caa[j]
                sbb += cbb[j]
                sab += cab[j]
                pa[j + 1] = sa
                pb[j + 1] = sb
                paa[j + 1] = saa
                pbb[j + 1] = sbb
                pab[j + 1] = sab
            for j in range(No):
                k = j + d + 1
                ma = (pa[k] - pa[j]) * inv_n
                mb = (pb[k] - pb[j]) * inv_n
                qa = (paa[k] - paa[j]) * inv_n
                qb = (pbb[k] - pbb[j]) * inv_n
                va = qa - ma * ma
                vb = qb - mb * mb
                cov = (pab[k] - pab[j]) * inv_n - ma * mb
                r = 0.0
                if va > 1e-12 * qa and vb > 1e-12 * qb and va > 0.0 and vb > 0.0:
                    r = cov / np.sqrt(va * vb)
                    if r > 1.0:
                        r = 1.0
                    elif r < -1.0:
                        r = -1.0
                if accumulate:
                    out[i, j] += r
                else:
                    out[i, j] = r
