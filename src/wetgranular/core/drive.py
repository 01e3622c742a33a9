"""The wall motion as one piece (numba).

Position, velocity, acceleration, release windows, convexity changes of the flight gap, and
the drive period.

Dimensionless units: phase tau = omega t of the fundamental, lengths in g / omega^2, so the
bottom is at ``position(tau, k)`` and the lid at ``position(tau, k) + L``; accelerations are
in units of g.

Drives, chosen by the code in slot ``K_DRIVE`` of the record (see :mod:`~wetgranular.core.record`):

* ``DRIVE_SINE``: z = A sin(tau), A = Gamma.  Windows and convexity
  changes in closed form.
* ``DRIVE_FOURIER``: z = A [sin(tau) + sum_j r_j sin(q_j tau + phi_j)], q_j positive
  rationals; period ``K_PERIOD`` = 2 pi x the least common multiple of the denominators of
  the q_j.  Windows and convexity changes are the roots of z''(tau) - c, isolated once per
  point by :func:`prepare` with a rigorous Lipschitz test (``|z'''| <= A (1 + sum r_j q_j^3)``)
  and polished by bisection to 1e-13 rad.

Release windows (:doc:`/guide/model`): the bottom releases where z'' <= -(n + 1), the lid
where z'' >= n - 1.  The bottom gap of a free flight, z - position, has second derivative
-1 - z'', the lid gap the opposite: both change convexity only where z'' = -1.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import jit
from .newton import newton_step
from .record import (
    K_AMP,
    K_BREAK,
    K_DRIVE,
    K_GAMMA,
    K_N,
    K_NBREAK,
    K_NTERMS,
    K_NWIN_B,
    K_NWIN_L,
    K_PERIOD,
    K_SINFL,
    K_SLEN_B,
    K_SLEN_L,
    K_SWIN_B,
    K_SWIN_L,
    K_TERMS,
    K_WIN_B,
    K_WIN_L,
    MAX_BREAKS,
    MAX_WINDOWS,
)

__all__ = [
    "DRIVE_SINE",
    "DRIVE_FOURIER",
    "DRIVE_NAMES",
    "position",
    "velocity",
    "acceleration",
    "motion",
    "jerk_bound",
    "has_window",
    "in_window",
    "next_start",
    "next_start_after",
    "next_break",
    "bottom_convex",
    "prepare",
    "prepare_sine",
    "head",
    "head_row",
    "position_c",
    "velocity_c",
    "acceleration_c",
    "has_window_c",
    "in_window_c",
    "next_start_c",
    "next_start_after_c",
    "sine_inflection",
    "sine_break",
    "sine_windows",
]

TWO_PI = 2.0 * math.pi

from .laws import DRIVE_FOURIER, DRIVE_NAMES, DRIVE_SINE  # noqa: E402,F401


@jit
def head(k):
    """The scalar slots of a record (indices below ``N_HEAD``) as a tuple, same slot names.

    The event loop works on this tuple ``c`` and on ``kt``: None for the sine drive, the record
    itself for any other drive.  Numba prunes every ``if kt is None`` branch at compile time,
    so the sine loop passes no array between functions (an array argument costs a reference
    count increment and decrement at every inlined call and blocks the reuse of loaded slots;
    measured 20-45 % of a point) and needs nothing of the record beyond these scalars.
    """
    return (
        k[0], k[1], k[2], k[3], k[4], k[5], k[6], k[7], k[8], k[9], k[10], k[11], k[12],
        k[13], k[14], k[15], k[16], k[17], k[18], k[19],
    )  # fmt: skip


@jit
def head_row(K, i):
    """:func:`head` of row ``i`` of a 2-D array of records, without making a view of the row."""
    return (
        K[i, 0], K[i, 1], K[i, 2], K[i, 3], K[i, 4], K[i, 5], K[i, 6], K[i, 7], K[i, 8],
        K[i, 9], K[i, 10], K[i, 11], K[i, 12], K[i, 13], K[i, 14], K[i, 15], K[i, 16],
        K[i, 17], K[i, 18], K[i, 19],
    )  # fmt: skip


@jit
def _fourier(tau, k, deriv):
    """The Fourier sum of a record: its ``deriv``-th derivative up to the factor and sign.

    ``deriv`` 0: sin(tau) + sum r_j sin(q_j tau + phi_j); 1: cos(tau) + sum r_j q_j cos(.);
    2: sin(tau) + sum r_j q_j^2 sin(.).
    """
    z = math.cos(tau) if deriv == 1 else math.sin(tau)
    for j in range(int(k[K_NTERMS])):
        q = k[K_TERMS + 3 * j]
        ph = q * tau + k[K_TERMS + 3 * j + 2]
        r = k[K_TERMS + 3 * j + 1]
        if deriv == 0:
            z += r * math.sin(ph)
        elif deriv == 1:
            z += r * q * math.cos(ph)
        else:
            z += r * q * q * math.sin(ph)
    return z


@jit
def position_c(tau, c, kt):
    """Bottom position (g / omega^2) at phase ``tau`` from the scalars ``c`` and ``kt``."""
    if kt is None:
        return c[K_AMP] * math.sin(tau)
    return c[K_AMP] * _fourier(tau, kt, 0)


@jit
def velocity_c(tau, c, kt):
    """Bottom velocity (g / omega)."""
    if kt is None:
        return c[K_AMP] * math.cos(tau)
    return c[K_AMP] * _fourier(tau, kt, 1)


@jit
def acceleration_c(tau, c, kt):
    """Bottom acceleration z'' (units of g)."""
    if kt is None:
        return -c[K_AMP] * math.sin(tau)
    return -c[K_AMP] * _fourier(tau, kt, 2)


@jit
def position(tau, k):
    """Bottom position (g / omega^2) at phase ``tau`` of the drive of record ``k``."""
    if k[K_DRIVE] == DRIVE_SINE:
        return position_c(tau, head(k), None)
    return position_c(tau, head(k), k)


@jit
def velocity(tau, k):
    """Bottom velocity (g / omega)."""
    if k[K_DRIVE] == DRIVE_SINE:
        return velocity_c(tau, head(k), None)
    return velocity_c(tau, head(k), k)


@jit
def acceleration(tau, k):
    """Bottom acceleration z'' (units of g)."""
    if k[K_DRIVE] == DRIVE_SINE:
        return acceleration_c(tau, head(k), None)
    return acceleration_c(tau, head(k), k)


@jit
def motion(tau, k):
    """Position, velocity, acceleration and jerk of the bottom at phase ``tau``, in one pass.

    For kernels that need all four at once (the lattice's release and impact searches): one
    sine and cosine of each term instead of one per quantity.  Reads the same slots as
    :func:`position` (``K_AMP``, ``K_NTERMS``, the terms (q, r, phi) of ``K_TERMS``; a sine
    record has no term) and rounds the same way as :func:`position`, :func:`velocity` and
    :func:`acceleration`.

    Returns
    -------
    z, v, a, j : float
        Position (g / omega^2), velocity (g / omega), acceleration (g), jerk (g omega).
    """
    s = math.sin(tau)
    c = math.cos(tau)
    z = s
    v = c
    a = -s
    jk = -c
    for j in range(int(k[K_NTERMS])):
        q = k[K_TERMS + 3 * j]
        r = k[K_TERMS + 3 * j + 1]
        arg = q * tau + k[K_TERMS + 3 * j + 2]
        sj = math.sin(arg)
        cj = math.cos(arg)
        z += r * sj
        v += r * q * cj
        a -= r * q * q * sj
        jk -= r * q * q * q * cj
    amp = k[K_AMP]
    return amp * z, amp * v, amp * a, amp * jk


@jit
def jerk_bound(k):
    """Upper bound of ``|z'''|`` over all phases (units of g omega): A (1 + sum r_j q_j^3)."""
    b = 1.0
    if k[K_DRIVE] != DRIVE_SINE:
        for j in range(int(k[K_NTERMS])):
            q = k[K_TERMS + 3 * j]
            b += abs(k[K_TERMS + 3 * j + 1]) * q * q * q
    return abs(k[K_AMP]) * b


# --- release windows --------------------------------------------------------------------------


@jit
def sine_windows(gam, n):
    """Start phases and lengths (rad) of the release windows of the sine drive.

    Returns (bottom start, bottom length, lid start, lid length): the bottom releases where
    Gamma sin(tau) >= n + 1, the lid where Gamma sin(tau) <= 1 - n.
    """
    if gam > 0.0:
        rb = (n + 1.0) / gam
        rl = (1.0 - n) / gam
    else:  # no drive (the limits of the ratios, without a division by zero)
        rb = math.inf
        rl = math.inf if n <= 1.0 else -math.inf
    td = math.asin(min(1.0, rb))
    q = math.asin(max(-1.0, min(1.0, rl)))
    return td, math.pi - 2.0 * td, math.pi - q, math.pi + 2.0 * q


@jit
def _sine_window(wall, c):
    """Start phase and length (rad) of the one release window of ``wall`` (sine drive).

    ``c`` is a prepared record or its scalars :func:`head` (slots ``K_SWIN_*``, ``K_SLEN_*``).
    """
    if wall == 0:
        return c[K_SWIN_B], c[K_SLEN_B]
    return c[K_SWIN_L], c[K_SLEN_L]


@jit
def _slots(wall):
    if wall == 0:
        return K_NWIN_B, K_WIN_B
    return K_NWIN_L, K_WIN_L


@jit
def has_window_c(wall, c, kt):
    """Whether ``wall`` has a release window at all (a particle stuck there can leave)."""
    if kt is None:
        if wall == 0:
            return c[K_GAMMA] > c[K_N] + 1.0
        return c[K_GAMMA] > c[K_N] - 1.0 or c[K_N] <= 1.0
    ns, _ = _slots(wall)
    return kt[ns] > 0.0


@jit
def in_window_c(wall, tau, c, kt):
    """Whether phase ``tau`` lies in a release window of ``wall`` (0 bottom, 1 lid)."""
    if kt is None:
        if not has_window_c(wall, c, None):
            return False  # the empty window: not the point of length 0 at its phase
        start, length = _sine_window(wall, c)
        return (tau - start) % TWO_PI <= length
    P = c[K_PERIOD]
    ns, ws = _slots(wall)
    for i in range(int(kt[ns])):
        if (tau - kt[ws + 2 * i]) % P <= kt[ws + 2 * i + 1]:
            return True
    return False


@jit
def next_start_c(wall, tau, c, kt):
    """``tau`` if it lies in a release window of ``wall``, else the next window start.

    +inf when the wall has no window (:func:`has_window_c`), for every drive.
    """
    if kt is None:
        if not has_window_c(wall, c, None):
            return math.inf
        start, length = _sine_window(wall, c)
        if (tau - start) % TWO_PI <= length:
            return tau
        ph = tau % TWO_PI
        base = tau - ph
        if ph < start:
            return base + start
        return base + TWO_PI + start
    if in_window_c(wall, tau, c, kt):
        return tau
    return next_start_after_c(wall, tau, c, kt)


@jit
def next_start_after_c(wall, tau, c, kt):
    """Start of the next release window of ``wall`` strictly after ``tau``.

    A window that contains ``tau`` is skipped (used after a failed rupture: the particle is
    never restarted at the phase at which it just failed).  +inf when the wall has no window.
    """
    if kt is None:
        if not has_window_c(wall, c, None):
            return math.inf
        start, length = _sine_window(wall, c)
        return tau + TWO_PI - (tau - start) % TWO_PI
    P = c[K_PERIOD]
    ns, ws = _slots(wall)
    best = math.inf
    for i in range(int(kt[ns])):
        d = (kt[ws + 2 * i] - tau) % P
        if d <= 0.0:
            d = P
        best = min(best, d)
    return tau + best


@jit
def has_window(wall, k):
    """:func:`has_window_c` of the record ``k``."""
    if k[K_DRIVE] == DRIVE_SINE:
        return has_window_c(wall, head(k), None)
    return has_window_c(wall, head(k), k)


@jit
def in_window(wall, tau, k):
    """:func:`in_window_c` of the record ``k``."""
    if k[K_DRIVE] == DRIVE_SINE:
        return in_window_c(wall, tau, head(k), None)
    return in_window_c(wall, tau, head(k), k)


@jit
def next_start(wall, tau, k):
    """:func:`next_start_c` of the record ``k``."""
    if k[K_DRIVE] == DRIVE_SINE:
        return next_start_c(wall, tau, head(k), None)
    return next_start_c(wall, tau, head(k), k)


@jit
def next_start_after(wall, tau, k):
    """:func:`next_start_after_c` of the record ``k``."""
    if k[K_DRIVE] == DRIVE_SINE:
        return next_start_after_c(wall, tau, head(k), None)
    return next_start_after_c(wall, tau, head(k), k)


# --- convexity changes of the flight gap ------------------------------------------------------


@jit
def sine_inflection(amp):
    """Phase in [0, pi/2] where the sine drive's z'' = -1, or -1 when there is none."""
    return math.asin(1.0 / amp) if amp > 1.0 else -1.0


@jit
def sine_break(a, cs):
    """Next convexity change after ``a`` for the sine with inflection phase ``cs``.

    ``cs`` from :func:`sine_inflection` (computed once per flight); with no inflection the
    bottom gap is concave everywhere and the pieces are half periods.
    """
    base = a - (a % TWO_PI)
    if cs >= 0.0:
        b = base + cs
        if b <= a:
            b = base + math.pi - cs
            if b <= a:
                b = base + TWO_PI + cs
                if b <= a:
                    b = base + TWO_PI + math.pi - cs
        return b
    b = base + math.pi
    if b <= a:
        b = base + TWO_PI
        if b <= a:
            b = base + TWO_PI + math.pi
    return b


@jit
def next_break(a, k):
    """First phase after ``a`` where the flight gaps may change convexity (z'' = -1).

    Between ``a`` and the returned phase the bottom gap (and the lid gap) is either convex or
    concave; the flight search of :mod:`.flight` relies on this.
    """
    if k[K_DRIVE] == DRIVE_SINE:
        return sine_break(a, k[K_SINFL])
    P = k[K_PERIOD]
    nb = int(k[K_NBREAK])
    base = a - (a % P)
    if nb == 0:
        b = base + 0.5 * P
        if b <= a:
            b = base + P
            if b <= a:
                b = base + 1.5 * P
        return b
    for rep in range(3):
        for i in range(nb):
            b = base + rep * P + k[K_BREAK + i]
            if b > a:
                return b
    return a + P


@jit
def bottom_convex(a, b, k):
    """Whether the bottom gap is convex on the piece [a, b] between two convexity changes."""
    return -1.0 - acceleration(0.5 * (a + b), k) > 0.0


# --- preparation of a Fourier drive ------------------------------------------------------------


@jit
def _root(k, c, a, b, fa):
    """Root of z''(tau) - c in [a, b] given f(a) = fa and a sign change.

    Newton's method on the jerk, safeguarded by bisection (:func:`.newton.newton_step`).
    """
    x = 0.5 * (a + b)
    for _ in range(100):
        fx = acceleration_c(x, k, k) - c
        if fx == 0.0:
            return x
        xn, a, b = newton_step(x, fx, _jerk(x, k), a, b, fa)
        if abs(xn - x) <= 1e-14 or b - a <= 1e-13:
            return xn
        x = xn
    return x


@jit
def _jerk(tau, k):
    """Third derivative z''' (units of g omega)."""
    a = math.cos(tau)
    for j in range(int(k[K_NTERMS])):
        q = k[K_TERMS + 3 * j]
        a += k[K_TERMS + 3 * j + 1] * q * q * q * math.cos(q * tau + k[K_TERMS + 3 * j + 2])
    return -k[K_AMP] * a


@jit
def _snap_bound(k):
    """Upper bound of the fourth derivative: A (1 + sum r_j q_j^4)."""
    b = 1.0
    for j in range(int(k[K_NTERMS])):
        q = k[K_TERMS + 3 * j]
        b += abs(k[K_TERMS + 3 * j + 1]) * q * q * q * q
    return abs(k[K_AMP]) * b


@jit
def _crossings(k, c, out, cap):
    """Phases in [0, period) where z'' - c changes sign, ascending; returns their number.

    Rigorous isolation on intervals [x, x + h]: no root when |f(x)| + |f(x + h)| > J h
    (J bounds |f'|, the jerk); exactly one when f changes sign and |f'(x)| > S h (S bounds
    |f''|, so f is monotone there); otherwise the interval is halved, down to 1e-12 rad,
    where a sign change counts as one root and a tangency without sign change (a window of
    zero length) is ignored.  Returns -1 when more than ``cap`` roots exist.
    """
    P = k[K_PERIOD]
    J = jerk_bound(k)
    S = _snap_bound(k)
    m = 0
    n0 = 64
    h0 = P / n0
    sa = np.empty(n0 + 256)
    sh = np.empty(n0 + 256)
    top = 0
    for i in range(n0 - 1, -1, -1):
        sa[top] = i * h0
        sh[top] = h0
        top += 1
    while top > 0:
        top -= 1
        x = sa[top]
        h = sh[top]
        fx = acceleration_c(x, k, k) - c
        fy = acceleration_c(x + h, k, k) - c
        if (fx > 0.0) != (fy > 0.0):
            if h <= 1e-12 or abs(_jerk(x, k)) > S * h:
                if m >= cap:
                    return -1
                out[m] = _root(k, c, x, x + h, fx)
                m += 1
                continue
        elif h <= 1e-12 or abs(fx) + abs(fy) > J * h:
            continue
        if top + 2 > sa.shape[0]:
            return -1
        sa[top] = x + 0.5 * h
        sh[top] = 0.5 * h
        top += 1
        sa[top] = x
        sh[top] = 0.5 * h
        top += 1
    return m


@jit
def _fill_windows(k, wall, c, below, work):
    """Windows of ``wall`` where z'' <= c (``below``) or z'' >= c, into the record."""
    P = k[K_PERIOD]
    ns, ws = _slots(wall)
    m = _crossings(k, c, work, work.shape[0])
    if m < 0:
        return False
    cnt = 0
    if m == 0:
        inside = (acceleration_c(0.0, k, k) <= c) if below else (acceleration_c(0.0, k, k) >= c)
        if inside:
            k[ns] = 1.0
            k[ws] = 0.0
            k[ws + 1] = P
        else:
            k[ns] = 0.0
        return True
    for i in range(m):
        a = work[i]
        b = work[i + 1] if i + 1 < m else work[0] + P
        mid = 0.5 * (a + b)
        am = acceleration_c(mid, k, k)
        inside = (am <= c) if below else (am >= c)
        if inside:
            if cnt >= MAX_WINDOWS:
                return False
            k[ws + 2 * cnt] = a
            k[ws + 2 * cnt + 1] = b - a
            cnt += 1
    k[ns] = float(cnt)
    return True


@jit
def prepare_sine(k):
    """Fill the closed-form derived slots of a sine record: its two windows and inflection."""
    wb, lb, wl, ll = sine_windows(k[K_GAMMA], k[K_N])
    k[K_SWIN_B] = wb
    k[K_SLEN_B] = lb
    k[K_SWIN_L] = wl
    k[K_SLEN_L] = ll
    k[K_SINFL] = sine_inflection(k[K_AMP])


@jit
def prepare(k, work):
    """Fill the derived slots (windows, convexity changes) of a Fourier-drive record.

    ``work`` is a float array of length >= 2 * MAX_BREAKS.  Returns False when the drive has
    more windows or convexity changes than the record holds (the point is then unresolved).
    A sine record gets its closed forms: the two windows and the inflection phase.
    """
    if k[K_DRIVE] == DRIVE_SINE:
        prepare_sine(k)
        return True
    n = k[K_N]
    if not _fill_windows(k, 0, -(n + 1.0), True, work):
        return False
    if not _fill_windows(k, 1, n - 1.0, False, work):
        return False
    m = _crossings(k, -1.0, work, MAX_BREAKS)
    if m < 0:
        return False
    k[K_NBREAK] = float(m)
    for i in range(m):
        k[K_BREAK + i] = work[i]
    return True
