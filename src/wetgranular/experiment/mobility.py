"""Mobility maps: spatially resolved covariance of consecutive frames (:doc:`/guide/experiment`).

For frames I_t and I_next of shape (M, N) and a bead diameter of d pixels,

    C[i, j] = sum_{a, b = 0..d} I_t[i + a, j + b] * I_next[i + a, j + b],

a box sum of the product over (d + 1) x (d + 1) pixels, of shape (M - d, N - d).  The
normalised variant is the local (Pearson) correlation coefficient of the two frames over the
same window, in [-1, 1]: about 1 where nothing moved, about 0 where the beads rearranged.
Box sums use sliding sums (an O(pixels) method independent of d) in a parallel numba kernel.
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..base.errors import InputError, bad_value
from . import _kernels
from .frames import FrameSource
from .images import opened
from .timing import Timing

__all__ = [
    "mobility_map",
    "mobility_map_reference",
    "mobility_map_numpy",
    "mobility_stack",
    "check_bead_px",
]

log = logging.getLogger(__name__)

_NATIVE = {np.dtype(t) for t in (np.uint8, np.uint16, np.int16, np.int32, np.float32, np.float64)}


def check_bead_px(bead_px, frame_shape: tuple[int, int], minimum: int = 0) -> int:
    """Validate the bead diameter in pixels against the frame shape; return it as int.

    Raises
    ------
    InputError
        If ``bead_px`` is not an integer >= ``minimum`` smaller than both frame sides.
    """
    try:
        if isinstance(bead_px, bool):
            raise TypeError
        x = float(bead_px)
        if not math.isfinite(x) or x != int(x):
            raise TypeError
        d = int(x)
    except (TypeError, ValueError):
        raise bad_value("bead_px", bead_px, f"a whole number of pixels >= {minimum}") from None
    if d < minimum:
        why = " (a 1-pixel window has no variance to normalise)" if minimum else ""
        raise bad_value("bead_px", bead_px, f"a whole number of pixels >= {minimum}{why}")
    M, N = frame_shape
    if d >= min(M, N):
        raise bad_value(
            "bead_px", bead_px, f"smaller than the frame ({M} x {N} px), at most {min(M, N) - 1}"
        )
    return d


def _prepare(frame_t, frame_next) -> tuple[np.ndarray, np.ndarray]:
    a = np.asarray(frame_t)
    b = np.asarray(frame_next)
    if a.ndim != 2 or b.ndim != 2:
        raise InputError(
            f"frames of shape {a.shape} and {b.shape} are not allowed: two 2-D "
            "frames of equal shape"
        )
    if a.shape != b.shape:
        raise InputError(
            f"frames of mixed shape: {a.shape} and {b.shape}; equal shapes are required"
        )
    for x in (a, b):
        if x.dtype.kind not in "uifb":
            raise InputError(f"frames of dtype {x.dtype} are not allowed: integer or float")
    if a.dtype != b.dtype or a.dtype not in _NATIVE:
        dt = np.result_type(a.dtype, b.dtype)
        dt = dt if dt in _NATIVE else np.dtype(np.float64)
        a, b = a.astype(dt), b.astype(dt)
    return np.ascontiguousarray(a), np.ascontiguousarray(b)


def mobility_map(frame_t, frame_next, bead_px, normalized: bool = False) -> np.ndarray:
    """Mobility map C of two frames (:doc:`/guide/experiment`).

    Parameters
    ----------
    frame_t, frame_next : array_like, shape (M, N)
        Frames at t and t + dt (intensity, any integer or float dtype).
    bead_px : int
        Bead diameter d in pixels; the window is (d + 1) x (d + 1) pixels.
    normalized : bool, default False
        If True return the local correlation coefficient over the window instead of the
        raw sum of products (windows of constant intensity give 0).

    Returns
    -------
    numpy.ndarray of float64, shape (M - d, N - d)
        ``C[i, j] = sum_{a,b=0..d} I_t[i+a, j+b] * I_next[i+a, j+b]`` (intensity^2), or the
        correlation coefficient (dimensionless) when ``normalized``.

    Raises
    ------
    InputError
        Frames not 2-D or of different shapes, or ``bead_px`` not smaller than the frame.

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.experiment import mobility_map
    >>> a = np.arange(12.0).reshape(3, 4)
    >>> mobility_map(a, np.ones((3, 4)), 1)
    array([[10., 14., 18.],
           [26., 30., 34.]])
    """
    a, b = _prepare(frame_t, frame_next)
    d = check_bead_px(bead_px, a.shape, int(bool(normalized)))
    out = np.empty((a.shape[0] - d, a.shape[1] - d), dtype=np.float64)
    kernel = _kernels.box_correlation if normalized else _kernels.box_product_sum
    kernel(a, b, d, out, False)
    return out


def mobility_map_reference(frame_t, frame_next, bead_px, normalized: bool = False) -> np.ndarray:
    """Slow, readable twin of :func:`mobility_map`: the definition as an explicit loop.

    Used by the tests as the oracle; same parameters and result.
    """
    a, b = (np.asarray(x, dtype=np.float64) for x in _prepare(frame_t, frame_next))
    d = check_bead_px(bead_px, a.shape, int(bool(normalized)))
    M, N = a.shape
    out = np.zeros((M - d, N - d))
    for i in range(M - d):
        for j in range(N - d):
            wa = a[i : i + d + 1, j : j + d + 1]
            wb = b[i : i + d + 1, j : j + d + 1]
            if not normalized:
                out[i, j] = float(np.sum(wa * wb))
                continue
            va, vb = wa.var(), wb.var()
            qa, qb = np.mean(wa * wa), np.mean(wb * wb)
            if va > 1e-12 * qa and vb > 1e-12 * qb and va > 0 and vb > 0:
                r = np.mean((wa - wa.mean()) * (wb - wb.mean())) / math.sqrt(va * vb)
                out[i, j] = min(1.0, max(-1.0, r))
    return out


def _box(x: np.ndarray, d: int) -> np.ndarray:
    s = np.zeros((x.shape[0] + 1, x.shape[1] + 1))
    np.cumsum(np.cumsum(x, axis=0, dtype=np.float64), axis=1, out=s[1:, 1:])
    k = d + 1
    return s[k:, k:] - s[:-k, k:] - s[k:, :-k] + s[:-k, :-k]


def mobility_map_numpy(frame_t, frame_next, bead_px, normalized: bool = False) -> np.ndarray:
    """Plain NumPy version of :func:`mobility_map` (summed-area table with ``cumsum``).

    The baseline of ``benchmarks/bench_images.py``; same parameters and result.
    """
    a, b = (np.asarray(x, dtype=np.float64) for x in _prepare(frame_t, frame_next))
    d = check_bead_px(bead_px, a.shape, int(bool(normalized)))
    if not normalized:
        return _box(a * b, d)
    n = (d + 1) ** 2
    ma, mb = _box(a, d) / n, _box(b, d) / n
    qa, qb = _box(a * a, d) / n, _box(b * b, d) / n
    va, vb = qa - ma * ma, qb - mb * mb
    cov = _box(a * b, d) / n - ma * mb
    ok = (va > 1e-12 * qa) & (vb > 1e-12 * qb) & (va > 0) & (vb > 0)
    r = np.zeros_like(cov)
    r[ok] = cov[ok] / np.sqrt(va[ok] * vb[ok])
    return np.clip(r, -1.0, 1.0)


def _workers(workers: int | None) -> int:
    if workers is None:
        return max(1, min(4, os.cpu_count() or 1))
    if isinstance(workers, bool) or int(workers) != workers or workers < 1:
        raise bad_value("workers", workers, "a whole number >= 1")
    return int(workers)


def mobility_stack(
    source,
    bead_px,
    *,
    dt: int = 1,
    frames_per_cycle: float | None = None,
    per_cycle: bool = False,
    normalized: bool = False,
    start: int = 0,
    stop: int | None = None,
    block: int = 64,
    out: np.ndarray | None = None,
    progress: Callable[[int, int], None] | None = None,
    workers: int | None = None,
    timing: Timing | None = None,
    phase_bins: int | None = None,
) -> np.ndarray:
    """Mobility maps of a whole stack, read lazily in blocks (bounded memory).

    Every frame pair (t, t + dt) with ``start <= t`` and ``t + dt < stop`` gives one map.

    Parameters
    ----------
    source : path, array or FrameSource
        The stack (see :func:`~wetgranular.experiment.open_frames`).
    bead_px : int
        Bead diameter d in pixels.
    dt : int, default 1
        Frame lag of the pairs (frames).
    frames_per_cycle : float, optional
        Frames per drive cycle, any positive real (fps / f); ``per_cycle`` and
        ``phase_bins`` need it or ``timing``.
    per_cycle : bool, default False
        If False return the mean map over all pairs; if True one map per cycle, the mean
        over the pairs whose first frame lies in that cycle (cycles counted from the cycle
        of frame ``start``).
    normalized : bool, default False
        Local correlation coefficient instead of the raw sum of products.
    start, stop : int, optional
        Frame range to use.
    block : int, default 64
        Frames read at a time.
    out : numpy.ndarray, optional
        Preallocated float64 result (e.g. a memory-mapped ``.npy``), shape (M - d, N - d) or
        (cycles, M - d, N - d).
    progress : callable, optional
        ``progress(done, total)`` in pairs, called after every block.
    workers : int, optional
        Threads computing maps (the kernels release the GIL); default: the number of CPUs,
        at most 4.  One more thread reads the next block meanwhile.
    timing : Timing, optional
        Frame rate, drive frequency and phase offset of the stack
        (:class:`~wetgranular.experiment.timing.Timing`); replaces ``frames_per_cycle``.
    phase_bins : int, optional
        Bin the pairs by the drive phase of their first frame into this many equal bins and
        return one mean map per bin (phase-resolved mobility over all cycles).

    Returns
    -------
    numpy.ndarray of float64
        Shape (M - d, N - d), (cycles, M - d, N - d) with ``per_cycle``, or
        (phase_bins, M - d, N - d) with ``phase_bins``.

    Raises
    ------
    InputError
        Bad ``bead_px``, ``dt``, ``frames_per_cycle`` or range; unreadable frames.
    """
    with opened(source) as src:
        return _stack(
            src,
            bead_px,
            dt=dt,
            frames_per_cycle=frames_per_cycle,
            per_cycle=per_cycle,
            normalized=normalized,
            start=start,
            stop=stop,
            block=block,
            out=out,
            progress=progress,
            workers=workers,
            timing=timing,
            phase_bins=phase_bins,
        )


def pair_groups(
    src: FrameSource,
    bead_px,
    *,
    dt=1,
    frames_per_cycle=None,
    per_cycle=False,
    normalized=False,
    start=0,
    stop=None,
    timing: Timing | None = None,
    phase_bins: int | None = None,
):
    """Validate the options of :func:`mobility_stack` and group its frame pairs.

    Returns
    -------
    tuple
        ``(d, dt, start, stop, groups, shape)``: bead size (px), lag, frame range, the group
        (cycle or phase bin) of every pair in ``start .. stop - dt - 1`` (None when all pairs
        are averaged together) and the shape of the result.
    """
    d = check_bead_px(bead_px, src.frame_shape, int(bool(normalized)))
    if isinstance(dt, bool) or int(dt) != dt or dt < 1:
        raise bad_value("dt", dt, "a whole number of frames >= 1")
    dt = int(dt)
    stop = len(src) if stop is None else int(stop)
    start = int(start)
    if not 0 <= start < stop <= len(src):
        raise bad_value(
            "start:stop", f"{start}:{stop}", f"a range inside the {len(src)} frames of the stack"
        )
    if stop - start <= dt:
        raise InputError(
            f"stack {src.name!r}: {stop - start} frames are not enough for "
            f"frame pairs with dt={dt}; at least {dt + 1} are needed"
        )
    if per_cycle and phase_bins is not None:
        raise InputError("per_cycle=True is not allowed together with phase_bins: choose one")
    if timing is None and frames_per_cycle is not None:
        # cycles given only by their length start at frame ``start``
        fpc = Timing.resolve(frames_per_cycle=frames_per_cycle).frames_per_cycle
        timing = Timing.resolve(frames_per_cycle=fpc, phase_offset=-start / fpc)
    if (per_cycle or phase_bins is not None) and timing is None:
        what = "per_cycle" if per_cycle else "phase_bins"
        raise bad_value("frames_per_cycle", None, f"a number > 0 (or fps and f) with {what}")
    Mo, No = src.frame_shape[0] - d, src.frame_shape[1] - d
    pairs = np.arange(start, stop - dt)
    if per_cycle:
        groups = timing.cycle_of(pairs) - int(timing.cycle_of(start))
        _check_maps("per_cycle", True, (int(groups.max()) + 1) * Mo * No)
        return d, dt, start, stop, groups, (int(groups.max()) + 1, Mo, No)
    if phase_bins is not None:
        if isinstance(phase_bins, bool) or int(phase_bins) != phase_bins or phase_bins < 1:
            raise bad_value("phase_bins", phase_bins, "an integer >= 1")
        if phase_bins > pairs.size:  # more bins than pairs: empty maps, checked before any
            raise bad_value(
                "phase_bins",
                phase_bins,
                f"at most {pairs.size} bins for the {pairs.size} frame pairs of the stack "
                "(a bin without a pair is an empty map)",
            )
        _check_maps("phase_bins", phase_bins, int(phase_bins) * Mo * No)
        groups = timing.phase_bin(pairs, phase_bins)
        return d, dt, start, stop, groups, (int(phase_bins), Mo, No)
    return d, dt, start, stop, None, (Mo, No)


def _check_maps(name: str, value: object, cells: float) -> None:
    """Refuse maps (float64, plus the sums of the pairs) that would not fit in memory."""
    from ..base.limits import check_memory

    check_memory(name, 3 * 8 * float(cells), value=value, what=f"maps of {cells:.3g} pixels")


def _stack(
    src: FrameSource,
    bead_px,
    *,
    dt,
    frames_per_cycle,
    per_cycle,
    normalized,
    start,
    stop,
    block,
    out,
    progress,
    workers,
    timing=None,
    phase_bins=None,
) -> np.ndarray:
    d, dt, start, stop, groups, shape = pair_groups(
        src,
        bead_px,
        dt=dt,
        frames_per_cycle=frames_per_cycle,
        per_cycle=per_cycle,
        normalized=normalized,
        start=start,
        stop=stop,
        timing=timing,
        phase_bins=phase_bins,
    )
    grouped = groups is not None
    n_pairs = stop - start - dt
    kernel = _kernels.box_correlation if normalized else _kernels.box_product_sum
    if out is None:
        out = np.zeros(shape, dtype=np.float64)
    else:
        if out.shape != shape or out.dtype != np.float64:
            raise bad_value("out", f"array {out.shape} {out.dtype}", f"float64 of shape {shape}")
        out[...] = 0.0
    counts = np.zeros(shape[0] if grouped else 1, dtype=np.int64)
    block = max(int(block), dt + 1)
    workers = _workers(workers)
    accs = [out] + [np.zeros(shape[-2:]) for _ in range(workers - 1)] if not grouped else []

    def run(buf: np.ndarray, base: int, w: int) -> int:
        n = 0
        for k in range(buf.shape[0] - dt):
            t = base + k
            if grouped:
                c = int(groups[t - start])
                if c % workers != w:
                    continue
                kernel(buf[k], buf[k + dt], d, out[c], True)
                counts[c] += 1
            else:
                if k % workers != w:
                    continue
                kernel(buf[k], buf[k + dt], d, accs[w], True)
            n += 1
        return n

    prev: np.ndarray | None = None  # last dt frames of the previous block
    done = 0
    with ThreadPoolExecutor(max_workers=workers + 1) as pool:
        starts = list(range(start, stop, block))
        pending = pool.submit(src.read, starts[0], min(starts[0] + block, stop))
        for bi, first in enumerate(starts):
            frames = pending.result()
            if bi + 1 < len(starts):
                nxt = starts[bi + 1]
                pending = pool.submit(src.read, nxt, min(nxt + block, stop))
            frames = np.ascontiguousarray(frames)
            if frames.dtype not in _NATIVE:
                frames = frames.astype(np.float64)
            if prev is not None:
                if prev.dtype != frames.dtype:
                    frames = frames.astype(np.result_type(prev.dtype, frames.dtype))
                buf = np.concatenate([prev, frames])
                base = first - prev.shape[0]
            else:
                buf, base = frames, first
            jobs = [pool.submit(run, buf, base, w) for w in range(workers)]
            done += sum(j.result() for j in jobs)
            prev = buf[-dt:].copy()
            del buf, frames
            if progress is not None:
                progress(done, n_pairs)
    if grouped:
        for c in range(shape[0]):
            out[c] /= max(counts[c], 1)
    else:
        for extra in accs[1:]:
            out += extra
        out /= max(done, 1)
    log.info("mobility: %d pairs of %s, d=%d px", done, src.name, d)
    return out
