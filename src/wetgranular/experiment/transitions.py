"""Transitions from a Gamma sweep: melting from images, and jump detection in general.

- Melting (solid to liquid): the *melting indicator* of a stack is the mean absolute change
  between subsequent frames, divided by the mean intensity (dimensionless).  It sits at the
  camera-noise floor while the layer is solid and jumps when the beads start to move.
- :func:`detect_jump` finds the Gamma at which a sequence (indicator, accelerometer noise)
  jumps: the split of the Gamma-sorted values into a low and a high level that minimises
  the squared deviations (of the logarithms by default, since the jumps are multiplicative).
  The transition Gamma is the midpoint between the last step below and the first step
  above; its uncertainty is half their distance (combined in quadrature with the Gamma
  uncertainty of the two steps, if given).
"""

from __future__ import annotations

import logging
import math
from dataclasses import asdict, dataclass

import numpy as np

from ..base.errors import InputError, bad_value
from .images import opened

__all__ = ["Transition", "detect_jump", "melting_indicator", "melting_transition"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Transition:
    """A jump of a quantity along a Gamma sweep.

    Attributes
    ----------
    gamma : float
        Transition Gamma (dimensionless), midpoint between the bracketing steps.
    uncertainty : float
        Half the distance of the bracketing steps, with their Gamma errors in quadrature.
    gamma_below, gamma_above : float
        The bracketing steps.
    level_below, level_above : float
        Median of the quantity below and above the jump.
    ratio : float
        level_above / level_below.
    significant : bool
        ``ratio >= min_ratio``.
    """

    gamma: float
    uncertainty: float
    gamma_below: float
    gamma_above: float
    level_below: float
    level_above: float
    ratio: float
    significant: bool

    def to_dict(self) -> dict:
        """Plain dict for JSON."""
        return asdict(self)


def detect_jump(
    gammas, values, *, gamma_err=None, log_scale: bool = True, min_ratio: float = 1.5
) -> Transition:
    """Locate the upward jump of ``values`` along ``gammas``.

    Parameters
    ----------
    gammas : array_like
        Gamma of each step (any order; duplicates allowed).
    values : array_like
        The quantity at each step (> 0 when ``log_scale``).
    gamma_err : array_like, optional
        Uncertainty of each Gamma.
    log_scale : bool, default True
        Fit the two levels to log(values).
    min_ratio : float, default 1.5
        Jump ratio above which the transition counts as significant.

    Returns
    -------
    Transition
        The best split.

    Raises
    ------
    InputError
        Fewer than 2 steps, mismatched lengths or non-positive values on a log scale.
    """
    x = np.asarray(gammas, dtype=float).ravel()
    y = np.asarray(values, dtype=float).ravel()
    if x.size != y.size:
        raise InputError(f"{x.size} Gamma values but {y.size} measurements: one per step")
    if x.size < 2:
        raise InputError(f"{x.size} Gamma step(s) are too few to find a transition: at least 2")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise InputError("Gamma values and measurements must be finite")
    ex = np.zeros_like(x) if gamma_err is None else np.asarray(gamma_err, dtype=float).ravel()
    order = np.argsort(x, kind="stable")
    x, y, ex = x[order], y[order], ex[order]
    if log_scale:
        if np.any(y <= 0):
            raise InputError("measurements must be > 0 to find a jump on a log scale")
        z = np.log(y)
    else:
        z = y
    best, best_k = np.inf, 1
    for k in range(1, x.size):
        if x[k] == x[k - 1]:
            continue
        lo, hi = z[:k], z[k:]
        cost = ((lo - lo.mean()) ** 2).sum() + ((hi - hi.mean()) ** 2).sum()
        if hi.mean() <= lo.mean():
            cost += 1e300  # only upward jumps
        if cost < best:
            best, best_k = cost, k
    k = best_k
    below, above = float(np.median(y[:k])), float(np.median(y[k:]))
    ratio = above / below if below > 0 else math.inf
    g = 0.5 * (x[k - 1] + x[k])
    u = math.sqrt((0.5 * (x[k] - x[k - 1])) ** 2 + 0.25 * (ex[k - 1] ** 2 + ex[k] ** 2))
    return Transition(
        gamma=float(g),
        uncertainty=float(u),
        gamma_below=float(x[k - 1]),
        gamma_above=float(x[k]),
        level_below=below,
        level_above=above,
        ratio=float(ratio),
        significant=bool(ratio >= min_ratio),
    )


def melting_indicator(
    stack, *, normalize: bool = True, block: int = 64, timing=None, phase: float = 0.0
) -> float:
    """Mean absolute change between subsequent frames of a stack.

    Parameters
    ----------
    stack : path, array or FrameSource
        Frames at one Gamma (read lazily in blocks).
    normalize : bool, default True
        Divide by the mean intensity (dimensionless result); else grey levels.
    block : int
        Frames read at a time.
    timing : Timing or dict, optional
        Timing of a high-speed stack (a :class:`~wetgranular.experiment.timing.Timing`, or
        the keywords ``fps``, ``f``, ``frames_per_cycle`` of :meth:`Timing.resolve`, with the
        frame rate recorded in the file as default): the subsequent frames compared are then
        the frames at drive phase ``phase`` of consecutive cycles, so that the shaking of a
        still, solid layer is not counted as change.
    phase : float
        Drive phase compared (cycles, in [0, 1)).

    Returns
    -------
    float
        ``mean_t mean_xy |I_{t+1} - I_t|`` (/ mean I).

    Raises
    ------
    InputError
        Fewer than 2 frames, unreadable file.
    """
    with opened(stack) as src:
        if timing is None:
            return _indicator(src, normalize, block)
        from .images import ArraySource
        from .strobe import strobe_frames
        from .timing import Timing

        if not isinstance(timing, Timing):
            timing = Timing.resolve(
                **timing, recorded_fps=src.fps, source=f"the stack {src.name!r}", required=True
            )
        frames = strobe_frames(src, timing=timing, phase=phase)
        return _indicator(ArraySource(frames, name=src.name), normalize, block)


def _indicator(src, normalize: bool, block: int) -> float:
    if len(src) < 2:
        raise InputError(
            f"stack {src.name!r} has {len(src)} frame(s): the melting indicator needs at least 2"
        )
    total, pairs, mean_sum = 0.0, 0, 0.0
    prev = None
    for _, fr in src.blocks(block):
        f = fr.astype(np.float64)
        mean_sum += float(f.mean(axis=(1, 2)).sum())
        if prev is not None:
            f = np.concatenate([prev[None], f])
        if f.shape[0] > 1:
            total += float(np.abs(np.diff(f, axis=0)).mean(axis=(1, 2)).sum())
            pairs += f.shape[0] - 1
        prev = f[-1]
    value = total / pairs
    if normalize:
        m = mean_sum / len(src)
        if m <= 0:
            raise InputError(
                f"stack {src.name!r} is black (mean intensity {m:g}): cannot "
                "normalise the melting indicator"
            )
        value /= m
    return value


def melting_transition(
    stacks, gammas, *, normalize: bool = True, min_ratio: float = 1.5, timing=None
) -> tuple[np.ndarray, Transition]:
    """Melting indicator per Gamma step and the detected solid-to-liquid Gamma.

    Parameters
    ----------
    stacks : sequence of (path, array or FrameSource)
        One stack per Gamma step.
    gammas : array_like
        Gamma of each stack.
    normalize : bool
        See :func:`melting_indicator`.
    min_ratio : float
        See :func:`detect_jump`.
    timing : Timing or dict, optional
        See :func:`melting_indicator` (a dict may hold ``phase`` too).

    Returns
    -------
    indicator : numpy.ndarray
        Melting indicator per stack (order of ``stacks``).
    transition : Transition
        The detected melting Gamma with its uncertainty.
    """
    g = np.asarray(gammas, dtype=float).ravel()
    if len(stacks) != g.size:
        raise bad_value("gamma", f"{g.size} values", f"one per stack ({len(stacks)})")
    opts: dict = {}
    if isinstance(timing, dict):
        timing = dict(timing)
        opts["phase"] = timing.pop("phase", 0.0) or 0.0
    ind = np.array(
        [melting_indicator(s, normalize=normalize, timing=timing, **opts) for s in stacks]
    )
    floor = max(float(ind.max()) * 1e-9, 1e-300)
    return ind, detect_jump(g, np.maximum(ind, floor), min_ratio=min_ratio)
