"""Stroboscopic periodicity: the number of cycles after which the pattern repeats.

Frames taken at one fixed phase of consecutive drive cycles repeat every k cycles (k = 1
for a steady layer, 2 for standing waves, 3 for spirals).  :func:`strobe_period` coarse-grains
the frames (block means, which suppress the bead-scale texture and camera noise), removes
each frame's mean (illumination flicker), and measures the mean squared difference
D(p) = < (F_c - F_{c+p})^2 > for lags p = 1..max_period.  The period is the lag k whose
multiples all differ less than every non-multiple does; the confidence is the relative gap
1 - max_{p multiple of k} D(p) / min_{p not multiple of k} D(p) (for k = 1, the reproducible
fraction of the frame variance, 1 - D(1) / (2 var)).
"""

from __future__ import annotations

import logging
import math

import numpy as np

from ..base.errors import InputError, bad_value
from .frames import FrameSource
from .images import opened
from .timing import Timing

__all__ = [
    "ALREADY_STROBOSCOPIC",
    "TIMING_WAYS",
    "strobe_timing",
    "strobe_period",
    "lag_differences",
    "cycle_average",
    "strobe_frames",
    "strobe_indices",
    "auto_block",
    "coarse_grain",
]

log = logging.getLogger(__name__)

#: The three ways to place a stack's frames in drive cycles (named when none is given).
TIMING_WAYS = (
    "--fps R with --f F (frame rate and drive frequency), --frames-per-cycle N (1 if the "
    "stack is already stroboscopic: one frame per cycle, all at the same phase), or a "
    "recording that stores its frame interval (ImageJ TIFF finterval, Photron .cihx/.cih, "
    "Phantom .cine) with --f F"
)

#: What ``strobe`` says of a stack of one frame per cycle.
ALREADY_STROBOSCOPIC = (
    "frames_per_cycle = 1: the stack is already stroboscopic (one frame per cycle, all at the "
    "same drive phase); its frames are compared as they are"
)


def strobe_timing(
    source: str = "the stack",
    *,
    fps=None,
    f=None,
    frames_per_cycle=None,
    phase_offset=0.0,
    recorded_fps=None,
) -> Timing:
    """The timing of a stack for :func:`strobe_period`; without any, an error, never k = 1.

    Parameters
    ----------
    source : str
        Name of the stack for messages.
    fps, f, frames_per_cycle, phase_offset, recorded_fps
        As :meth:`Timing.resolve <wetgranular.experiment.timing.Timing.resolve>`.

    Returns
    -------
    Timing
        With ``stroboscopic`` True when a cycle holds exactly one frame.

    Raises
    ------
    InputError
        When nothing places the frames in cycles (no ``fps``, no ``frames_per_cycle`` and no
        frame rate in the file): the one line names the three ways (:data:`TIMING_WAYS`);
        and every error of :meth:`Timing.resolve`.

    Examples
    --------
    >>> from wetgranular.experiment.strobe import strobe_timing
    >>> strobe_timing(frames_per_cycle=1).stroboscopic
    True
    >>> try:
    ...     strobe_timing("'rec.tif'")
    ... except ValueError as err:
    ...     print(str(err)[:60])
    frames_per_cycle=None is not allowed: 'rec.tif' records no f
    """
    from dataclasses import replace

    timing = Timing.resolve(
        fps=fps,
        f=f,
        frames_per_cycle=frames_per_cycle,
        phase_offset=phase_offset,
        recorded_fps=recorded_fps,
        source=source,
    )
    if timing is None:
        raise InputError(
            f"frames_per_cycle=None is not allowed: {source} records no frame interval and "
            "neither --fps nor --frames-per-cycle was given, so its frames cannot be put in "
            f"drive cycles (k = 1 would be a guess); give {TIMING_WAYS}"
        )
    if abs(timing.frames_per_cycle - 1.0) < 1e-9:
        timing = replace(timing, stroboscopic=True)
    return timing


def _int(name: str, value, low: int) -> int:
    if isinstance(value, bool):
        raise bad_value(name, value, f"a whole number >= {low}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise bad_value(name, value, f"a whole number >= {low}") from None
    if not math.isfinite(x) or x != int(x) or x < low:
        raise bad_value(name, value, f"a whole number >= {low}")
    return int(x)


def coarse_grain(frames: np.ndarray, block: int) -> np.ndarray:
    """Block means over ``block`` x ``block`` pixels of frames (cycles, M, N) (float64)."""
    f = np.asarray(frames, dtype=np.float64)
    if block <= 1:
        return f
    C, M, N = f.shape
    m, n = M // block, N // block
    f = f[:, : m * block, : n * block]
    return f.reshape(C, m, block, n, block).mean(axis=(2, 4))


def _auto_block(shape: tuple[int, int]) -> int:
    return max(1, min(shape) // 48)


def lag_differences(frames, max_period: int = 6, *, block: int | None = None) -> np.ndarray:
    """Mean squared difference D(p) between strobe frames p cycles apart, p = 1..max_period.

    Parameters
    ----------
    frames : array_like, shape (cycles, M, N)
        Stroboscopic frames (one per cycle, same phase).
    max_period : int
        Largest lag (cycles).
    block : int, optional
        Coarse-graining block (pixels); default ``min(M, N) // 48`` (at least 1).

    Returns
    -------
    numpy.ndarray, shape (max_period,)
        D(1), ..., D(max_period) in intensity^2 (of the coarse-grained, mean-removed frames).
    """
    f = np.asarray(frames)
    blk = _auto_block(f.shape[1:]) if block is None else int(block)
    g = coarse_grain(f, blk)
    g = g - g.mean(axis=(1, 2), keepdims=True)
    return np.array([np.mean((g[p:] - g[:-p]) ** 2) for p in range(1, max_period + 1)])


def strobe_period(
    frames, max_period: int = 6, *, block: int | None = None, min_contrast: float = 0.1
) -> tuple[int, float]:
    """Period k (cycles) at which stroboscopic frames repeat, with a confidence in [0, 1].

    Parameters
    ----------
    frames : array_like, shape (cycles, M, N)
        Frames at one fixed phase of consecutive cycles (any real dtype; a
        :class:`~wetgranular.experiment.FrameSource` is read whole).
    max_period : int, default 6
        Largest period tried (cycles).  At least ``max_period + 1`` frames are required;
        ``2 * max_period`` or more make the test of the multiples of k meaningful.
    block : int, optional
        Coarse-graining block in pixels (default ``min(M, N) // 48``).
    min_contrast : float, default 0.1
        A period k >= 2 is accepted only if its relative gap exceeds this; otherwise the
        pattern is reported as k = 1 (steady, or no detectable repetition).

    Returns
    -------
    k : int
        The period (1, 2, 3, ...).
    confidence : float
        For k >= 2 the relative gap 1 - max D(multiples of k) / min D(other lags); for
        k = 1 the reproducible fraction of the frame variance 1 - D(1) / (2 var), 0 for pure
        noise and 1 for identical frames.

    Raises
    ------
    InputError
        Frames not of shape (cycles, M, N), fewer than ``max_period + 1`` cycles, or bad
        ``max_period``.

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.experiment import strobe_period
    >>> x = np.linspace(0, 6 * np.pi, 64)
    >>> pattern = np.sin(x)[:, None] * np.cos(x)[None, :]
    >>> frames = np.array([pattern * (-1) ** c for c in range(12)])
    >>> strobe_period(frames)
    (2, 1.0)
    """
    if isinstance(frames, FrameSource):
        frames = frames.read(0, len(frames))
    f = np.asarray(frames)
    if f.ndim != 3 or f.dtype.kind not in "uifb":
        raise InputError(
            f"frames of shape {f.shape} and dtype {f.dtype} are not allowed: a "
            "real array of shape (cycles, M, N)"
        )
    max_period = _int("max_period", max_period, 1)
    if f.shape[0] < max_period + 1:
        raise InputError(
            f"{f.shape[0]} stroboscopic frames are too few for "
            f"max_period={max_period}: at least {max_period + 1} (better "
            f"{2 * max_period}) are needed"
        )
    if block is not None:
        block = _int("block", block, 1)
        if block > min(f.shape[1:]):
            raise bad_value("block", block, f"at most the frame size {min(f.shape[1:])} px")
    if not (isinstance(min_contrast, (int, float)) and 0.0 <= min_contrast < 1.0):
        raise bad_value("min_contrast", min_contrast, "a number in [0, 1)")
    P = min(max_period, f.shape[0] - 1)
    D = lag_differences(f, P, block=block)
    blk = _auto_block(f.shape[1:]) if block is None else block
    g = coarse_grain(f, blk)
    var = float(np.mean((g - g.mean(axis=(1, 2), keepdims=True)) ** 2))
    if not np.all(np.isfinite(D)):
        raise InputError("frames contain NaN or inf values")
    scale = max(float(D.max()), var, np.finfo(float).tiny)
    # exactly constant stack (the coarse-grained variance is not a test: the rounding of the
    # frame means leaves about 1e-33 for grey levels such as 0.1)
    if float(np.ptp(f)) == 0.0:
        raise InputError(
            "stack=(constant frames) is not allowed: every stroboscopic frame is one grey "
            "level (no contrast), so no period can be measured"
        )
    if D.max() <= 1e-12 * scale:
        return 1, 1.0  # identical frames: period 1
    best_k, best_gap = 1, -np.inf
    for k in range(2, P + 1):
        lags = np.arange(1, P + 1)
        mult = lags % k == 0
        other = ~mult
        lo_other = float(D[other].min())
        if lo_other <= 0.0:
            continue
        gap = 1.0 - float(D[mult].max()) / lo_other
        if gap > best_gap + 1e-9:
            best_k, best_gap = k, gap
    if best_gap >= min_contrast:
        log.info("strobe period %d (gap %.3f), D=%s", best_k, best_gap, D)
        return best_k, float(min(1.0, best_gap))
    conf = float(np.clip(1.0 - D[0] / (2.0 * var), 0.0, 1.0))
    log.info("strobe period 1 (best k>=2 gap %.3f), D=%s", best_gap, D)
    return 1, conf


def cycle_average(frames, k: int) -> np.ndarray:
    """Average k consecutive stroboscopic frames, running (contrast enhancement).

    Parameters
    ----------
    frames : array_like, shape (cycles, M, N)
        Stroboscopic frames.
    k : int
        Number of consecutive frames averaged (the period, e.g. 3 for spirals).

    Returns
    -------
    numpy.ndarray of float64, shape (cycles - k + 1, M, N)
        ``out[c] = mean(frames[c:c + k])``.
    """
    f = np.asarray(frames, dtype=np.float64)
    if f.ndim != 3:
        raise InputError(f"frames of shape {f.shape} are not allowed: (cycles, M, N)")
    k = _int("k", k, 1)
    if k > f.shape[0]:
        raise bad_value("k", k, f"at most the number of frames ({f.shape[0]})")
    cs = np.cumsum(f, axis=0)
    out = cs[k - 1 :].copy()
    out[1:] -= cs[:-k]
    return out / k


def strobe_indices(
    n_frames: int,
    frames_per_cycle: float = 1,
    phase_index: int = 0,
    *,
    timing: Timing | None = None,
    phase: float | None = None,
    name: str = "the stack",
) -> list[int]:
    """Frame indices of :func:`strobe_frames` (one per cycle) for a stack of ``n_frames``."""
    if timing is None:
        timing = Timing.resolve(frames_per_cycle=frames_per_cycle)
    fpc = timing.frames_per_cycle
    if phase is None:
        ph = _int("phase_index", phase_index, 0)
        if ph >= math.ceil(fpc - 1e-9):
            raise bad_value(
                "phase_index",
                phase_index,
                f"0 .. {math.ceil(fpc - 1e-9) - 1} (frames per cycle - 1)",
            )
        if timing.integer and timing.phase_offset == 0.0:
            idx = list(range(ph, n_frames, round(fpc)))
        else:
            idx = timing.strobe_indices(n_frames, (ph / fpc) % 1.0).tolist()
    else:
        idx = timing.strobe_indices(n_frames, float(phase)).tolist()
    if not idx:
        raise InputError(
            f"stack {name!r} has {n_frames} frames: none at the chosen phase with "
            f"{fpc:.6g} frames per cycle"
        )
    return idx


def strobe_frames(
    source,
    frames_per_cycle: float = 1,
    phase_index: int = 0,
    *,
    max_cycles: int | None = None,
    block: int | None = None,
    timing: Timing | None = None,
    phase: float | None = None,
) -> np.ndarray:
    """Frames at one fixed drive phase of every cycle.

    With a whole number of frames per cycle and no ``phase`` this is
    ``frames[phase_index::frames_per_cycle]``; otherwise (any positive real frames per
    cycle, e.g. 1000 fps at 60 Hz = 16.667, or a ``timing`` with a phase offset) it is, for
    every complete cycle, the frame nearest to the drive phase ``phase`` (an error of at most
    half a frame, 1 / (2 frames_per_cycle) cycle).

    Parameters
    ----------
    source : path, array or FrameSource
        The stack.
    frames_per_cycle : float, default 1
        Frames per drive cycle (1 if the stack is already stroboscopic).
    phase_index : int, default 0
        Which frame of each cycle, for a whole number of frames per cycle
        (0 <= phase_index < frames_per_cycle).
    max_cycles : int, optional
        Use at most this many cycles.
    block : int, optional
        Coarse-grain every frame as it is read (block means over ``block`` x ``block``
        pixels, float64): memory then stays small for any number of cycles, and
        ``strobe_period(result, block=1)`` equals ``strobe_period(full, block=block)``.
    timing : Timing, optional
        Frame rate, frequency and phase offset (replaces ``frames_per_cycle``).
    phase : float, optional
        Drive phase to sample (cycles, in [0, 1)); default ``phase_index / frames_per_cycle``.

    Returns
    -------
    numpy.ndarray, shape (cycles, M, N) (or coarse-grained)
        The stroboscopic frames (read one at a time).
    """
    with opened(source) as src:
        idx = strobe_indices(
            len(src), frames_per_cycle, phase_index, timing=timing, phase=phase, name=src.name
        )
        if max_cycles is not None:
            idx = idx[: _int("max_cycles", max_cycles, 1)]
        if block is None:
            out = np.empty((len(idx), *src.frame_shape), dtype=src.dtype)
            for k, i in enumerate(idx):
                out[k] = src.frame(i)
            return out
        blk = _int("block", block, 1)
        M, N = src.frame_shape
        if blk > min(M, N):
            raise bad_value("block", block, f"at most the frame size {min(M, N)} px")
        out = np.empty((len(idx), M // blk, N // blk))
        for k, i in enumerate(idx):
            out[k] = coarse_grain(src.frame(i)[None], blk)[0]
        return out


def auto_block(frame_shape: tuple[int, int]) -> int:
    """Default coarse-graining block of :func:`strobe_period` for frames of this shape (px)."""
    return _auto_block(frame_shape)
