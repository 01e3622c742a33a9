"""Numba kernels of the pattern solver: plain arrays in, plain arrays out, no validation.

Every kernel has a NumPy twin in :mod:`wetgranular.patterns.solver` (``nonlinear_numpy``) and a
test that they agree.
"""

from __future__ import annotations

from numba import njit

__all__ = ["nonlinear", "stage", "stage_c", "etdrk4_final", "etd2_update"]

# serial on purpose: at 256^2 the threaded version measured 6x slower (thread start-up)
_JIT = dict(fastmath=True, cache=True, nogil=True)


@njit(**_JIT)
def nonlinear(a, out, w, cw, beta, gamma, k, hr=0.0, hi=0.0):  # pragma: no cover - compiled
    """Real-space nonlinear term of the k:1 forced CGLE with the wall penalisation.

    ``out = w (-(1 + i beta)|a|^2 a + gamma conj(a)^(k-1) + h) - cw a`` element-wise on flat
    arrays; ``w = 1 - chi`` (float), ``cw = chi (mu + i nu + c)`` (complex), h = hr + i hi the
    direct resonant forcing of a drive term at f/k.
    """
    for i in range(a.size):
        zr = a[i].real
        zi = a[i].imag
        r2 = zr * zr + zi * zi
        nr = -r2 * (zr - beta * zi)
        ni = -r2 * (zi + beta * zr)
        if k == 1:
            fr = gamma
            fi = 0.0
        elif k == 2:
            fr = gamma * zr
            fi = -gamma * zi
        elif k == 3:
            fr = gamma * (zr * zr - zi * zi)
            fi = -2.0 * gamma * zr * zi
        else:
            fr = gamma * (zr * zr * zr - 3.0 * zr * zi * zi)
            fi = gamma * (zi * zi * zi - 3.0 * zr * zr * zi)
        out[i] = w[i] * complex(nr + fr + hr, ni + fi + hi) - cw[i] * a[i]


@njit(**_JIT)
def stage(out, e, v, q, nv):  # pragma: no cover - compiled
    """``out = e v + q nv`` element-wise."""
    for i in range(out.size):
        out[i] = e[i] * v[i] + q[i] * nv[i]


@njit(**_JIT)
def stage_c(out, e, a, q, nb, nv):  # pragma: no cover - compiled
    """``out = e a + q (2 nb - nv)`` element-wise."""
    for i in range(out.size):
        out[i] = e[i] * a[i] + q[i] * (2.0 * nb[i] - nv[i])


@njit(**_JIT)
def etdrk4_final(v, e, f1, f2, f3, nv, na, nb, nc):  # pragma: no cover - compiled
    """``v = e v + f1 nv + 2 f2 (na + nb) + f3 nc`` in place."""
    for i in range(v.size):
        v[i] = e[i] * v[i] + f1[i] * nv[i] + 2.0 * f2[i] * (na[i] + nb[i]) + f3[i] * nc[i]


@njit(**_JIT)
def etd2_update(v, e, g1, g2, nv, nprev):  # pragma: no cover - compiled
    """``v = e v + g1 nv + g2 (nv - nprev)`` in place; then ``nprev = nv``."""
    for i in range(v.size):
        v[i] = e[i] * v[i] + g1[i] * nv[i] + g2[i] * (nv[i] - nprev[i])
        nprev[i] = nv[i]
