"""Analysis of a lattice run with the pattern tools of :mod:`wetgranular.patterns.analysis`.

A period-k column repeats its stroboscopic height every k cycles; which of the k cycles it
lands in is its phase.  The complex order parameter of column i at cycle c is::

    A_i(c) = sum_{j=0}^{k-1} (h_i(c - j) - <h>) exp(-2 pi i (c - j) / k)

It is invariant under c -> c + 1 for a column locked to period k and is multiplied by
exp(2 pi i / k) when the column's orbit is shifted by one cycle, so the k domains of the
lattice are the k locked states of the k:1 pattern tools: domains, kinks, defects (points
where three or more phases meet), tip rotation and front velocities are measured on A with
:func:`~wetgranular.patterns.analysis.label_domains`,
:func:`~wetgranular.patterns.analysis.front_length`,
:func:`~wetgranular.patterns.analysis.front_normal_velocity`,
:func:`~wetgranular.patterns.analysis.phase_singularities` and
:class:`~wetgranular.patterns.analysis.TipTracker`.  Lengths are in lattice spacings and times
in drive cycles inside this module; the summary converts to metres and seconds.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy import ndimage

from ..patterns.analysis import TipTracker, front_length, front_normal_velocity, label_domains
from .model import LatticeRun

__all__ = [
    "order_parameter",
    "column_periods",
    "domain_count",
    "multi_phase_points",
    "kink_positions",
    "mean_kink_position",
    "kink_swing",
    "domain_sizes",
    "planted_contrast",
    "analyse",
    "camera_frames",
]


def order_parameter(strobe_grid: np.ndarray, c: int, k: int) -> np.ndarray:
    """Complex order parameter A(c) (N, N) from stroboscopic heights (cycles, N, N).

    NaN outside the container becomes 0.  Heights are taken relative to the mean over the
    k cycles and the container, and scaled by their standard deviation.
    """
    win = np.asarray(strobe_grid[c - k + 1 : c + 1], dtype=float)
    if win.shape[0] != k:
        raise ValueError(f"cycle c={c} needs k={k} earlier cycles")
    ok = np.isfinite(win[0])
    mean = float(np.nanmean(win))
    sd = float(np.nanstd(win)) or 1.0
    cyc = np.arange(c - k + 1, c + 1)
    ph = np.exp(-2j * np.pi * cyc / k).reshape(-1, 1, 1)
    a = np.sum((np.nan_to_num(win - mean) / sd) * ph, axis=0)
    a[~ok] = 0.0
    return a


def column_periods(strobe: np.ndarray, *, pmax: int = 12, tol: float = 1e-6) -> np.ndarray:
    """Smallest period p <= pmax of each column's stroboscopic heights over the last cycles.

    A column has period p when ``|h(c) - h(c - p)| <= tol`` (m) for every c of the last
    ``max(2 pmax, 3 p)`` recorded cycles; 0 when no p qualifies.

    Parameters
    ----------
    strobe : numpy.ndarray
        Heights (cycles, m) (m).
    pmax : int
        Longest period tried (cycles).
    tol : float
        Height tolerance (m).

    Returns
    -------
    numpy.ndarray
        int array (m,).
    """
    s = np.asarray(strobe, dtype=float)
    nc = s.shape[0]
    out = np.zeros(s.shape[1], dtype=np.int64)
    for p in range(pmax, 0, -1):
        w = max(2 * pmax, 3 * p)
        if nc < w + p:
            continue
        tail = s[nc - w :]
        prev = s[nc - w - p : nc - p]
        ok = np.all(np.abs(tail - prev) <= tol, axis=0)
        out[ok] = p  # smaller p overwrite larger ones
    return out


def domain_count(labels: np.ndarray, *, min_size: int = 4) -> int:
    """Connected domains (4-connectivity) of equal label with at least ``min_size`` columns."""
    total = 0
    for lab in np.unique(labels[labels >= 0]):
        comp, n = ndimage.label(labels == lab)
        if n:
            sizes = np.bincount(comp.ravel())[1:]
            total += int(np.count_nonzero(sizes >= min_size))
    return total


def multi_phase_points(labels: np.ndarray) -> int:
    """Plaquettes (2 x 2 columns, all inside) whose corners carry three or more phases."""
    c = [labels[:-1, :-1], labels[1:, :-1], labels[:-1, 1:], labels[1:, 1:]]
    inside = np.logical_and.reduce([x >= 0 for x in c])
    distinct = np.zeros(c[0].shape, dtype=np.int64)
    for lab in np.unique(labels[labels >= 0]):
        distinct += np.logical_or.reduce([x == lab for x in c]).astype(np.int64)
    return int(np.count_nonzero(inside & (distinct >= 3)))


def kink_positions(heights: np.ndarray) -> np.ndarray:
    """Position of a kink along x in every row and cycle (lattice spacings, sub-column).

    For each frame and row, the kink is where the height crosses the midpoint between the
    mean heights of the left and right quarters of the row (linear interpolation at the
    largest jump); NaN when the row has no such crossing.

    Parameters
    ----------
    heights : numpy.ndarray
        Heights (cycles, N, N) (any unit), NaN outside.

    Returns
    -------
    numpy.ndarray
        (cycles, N) positions in column indices (x index, fractional).
    """
    h = np.asarray(heights, dtype=float)
    nc, ny, nx = h.shape
    out = np.full((nc, ny), np.nan)
    for c in range(nc):
        for iy in range(ny):
            row = h[c, iy]
            ok = np.flatnonzero(np.isfinite(row))
            if ok.size < 8:
                continue
            r = row[ok]
            q = max(2, ok.size // 4)
            left, right = np.mean(r[:q]), np.mean(r[-q:])
            if abs(right - left) <= 0:
                continue
            mid = 0.5 * (left + right)
            s = np.sign(r - mid)
            cross = np.flatnonzero(s[:-1] * s[1:] < 0)
            if cross.size == 0:
                continue
            j = cross[np.argmax(np.abs(np.diff(r)[cross]))]
            x0, x1 = ok[j], ok[j + 1]
            y0, y1 = r[j] - mid, r[j + 1] - mid
            out[c, iy] = x0 + (x1 - x0) * y0 / (y0 - y1)
    return out


def mean_kink_position(heights: np.ndarray) -> np.ndarray:
    """Row average of :func:`kink_positions` per cycle (lattice spacings; NaN if no kink)."""
    x = kink_positions(heights)
    ok = np.isfinite(x)
    cnt = ok.sum(axis=1)
    tot = np.where(ok, x, 0.0).sum(axis=1)
    return np.where(cnt > 0, tot / np.maximum(cnt, 1), np.nan)


def kink_swing(x: np.ndarray) -> dict[str, float]:
    """Swing and drift of a kink track x(c) (one position per cycle, any length unit).

    The swing is the distance between the kink's mean positions in even and odd cycles,
    ``2 |mean((-1)^c (x_c - <x>))|`` (a period-2 kink alternating between two places); the
    drift is the slope of a least-squares line through x(c) with its standard error
    (length per cycle).  NaN entries (no kink found) are left out.

    Parameters
    ----------
    x : numpy.ndarray
        Kink position per cycle.

    Returns
    -------
    dict
        ``swing``, ``drift``, ``drift_error``, ``mean_step`` (mean |x_c - x_{c-1}|), ``n``.
    """
    x = np.asarray(x, dtype=float)
    c = np.arange(x.size, dtype=float)
    ok = np.isfinite(x)
    x, c = x[ok], c[ok]
    if x.size < 4:
        nan = float("nan")
        return {"swing": nan, "drift": nan, "drift_error": nan, "mean_step": nan, "n": x.size}
    sgn = np.where(c.astype(np.int64) % 2 == 0, 1.0, -1.0)
    swing = 2.0 * abs(float(np.mean(sgn * (x - x.mean()))))
    (slope, icpt), cov = np.polyfit(c, x, 1, cov=True)
    return {
        "swing": swing,
        "drift": float(slope),
        "drift_error": float(math.sqrt(max(cov[0, 0], 0.0))),
        "mean_step": float(np.mean(np.abs(np.diff(x)))),
        "n": int(x.size),
    }


def domain_sizes(run: LatticeRun, k: int, cycles: Any, *, wall_margin: float = 2.0) -> np.ndarray:
    """Typical domain size, analysed area / kink length, at the given cycles (m).

    The domains are the k locked states of the order parameter
    (:func:`~wetgranular.patterns.analysis.label_domains`); for parallel stripes of width
    W the ratio is W (each stripe has area W l and, shared with its neighbour, one kink of
    length l).  Inf when no kink is left.

    Parameters
    ----------
    run : LatticeRun
        A finished run.
    k : int
        Number of phases.
    cycles : iterable of int
        Cycles at which to measure (each >= k - 1).
    wall_margin : float
        Columns closer than this to the side wall are left out (lattice spacings).

    Returns
    -------
    numpy.ndarray
        Sizes (m), one per cycle.
    """
    grid = run.strobe_grid()
    n = run.geo.size
    xs = run.geo.x / run.geo.spacing
    mask = np.hypot(xs[None, :], xs[:, None]) < n / 2 - wall_margin
    area = float(np.count_nonzero(mask))
    out = []
    for c in cycles:
        A = order_parameter(grid, int(c), k)
        flen = front_length(label_domains(A, k, mask=mask), 1.0)
        out.append(area / flen * run.geo.spacing if flen > 0 else math.inf)
    return np.asarray(out)


def planted_contrast(run: LatticeRun, p: int) -> np.ndarray:
    """Height contrast between the two halves (x < 0, x >= 0) per cycle, over H - h.

    ``max over the last p cycles of |<h>_right - <h>_left| / (H - h)`` for every cycle c
    >= p - 1 (NaN before): a planted kink between two phases of a period-p orbit shows in
    at least one of p consecutive strobe frames; a uniform layer gives 0.

    Parameters
    ----------
    run : LatticeRun
        A run started with a kink along the y axis.
    p : int
        Period of the orbit (cycles).

    Returns
    -------
    numpy.ndarray
        (cycles,) dimensionless.
    """
    iy, ix = np.divmod(run.geo.index, run.geo.size)
    right = run.geo.x[ix] >= 0.0
    s = np.asarray(run.strobe, dtype=float)
    d = np.abs(s[:, right].mean(axis=1) - s[:, ~right].mean(axis=1)) / run.params.L
    out = np.full(d.size, np.nan)
    p = max(1, int(p))
    for c in range(p - 1, d.size):
        out[c] = d[c - p + 1 : c + 1].max()
    return out


def broken_fraction(grid: np.ndarray, dc: float) -> np.ndarray:
    """Fraction of each column's neighbours with a height difference beyond ``dc``."""
    g = np.asarray(grid, dtype=float)
    cnt = np.zeros(g.shape)
    brk = np.zeros(g.shape)
    for axis in (-1, -2):
        for shift in (1, -1):
            nb = np.roll(g, shift, axis=axis)
            edge = [slice(None)] * g.ndim
            edge[axis] = slice(0, 1) if shift == 1 else slice(-1, None)
            nb[tuple(edge)] = np.nan
            ok = np.isfinite(nb) & np.isfinite(g)
            cnt += ok
            brk += ok & (np.abs(nb - g) > dc)
    return np.where(cnt > 0, brk / np.maximum(cnt, 1), 0.0)


def camera_frames(
    grids: np.ndarray,
    *,
    dc: float,
    scale: float,
    noise: float = 0.03,
    rng: int | np.random.Generator | None = 0,
    height_contrast: float = 0.3,
    kink_contrast: float = 0.45,
) -> np.ndarray:
    """Synthetic top-view camera images of lattice heights (frames, N, N) in [0, 1].

    ``I = 0.35 + height_contrast (h - <h>) / scale + kink_contrast b + noise`` inside the
    container (0.02 outside): a raised column reflects more light and the loose beads of a
    broken face (``b`` the fraction of a column's faces whose bonds are broken) scatter
    more, so kinks look bright as in the original photographs.

    Parameters
    ----------
    grids : numpy.ndarray
        Heights above the bottom (frames, N, N) (m), NaN outside.
    dc : float
        Shear rupture distance (m).
    scale : float
        Height scale (m), e.g. the free height H - h.
    noise : float
        Gaussian noise standard deviation (intensity).
    rng : int or numpy.random.Generator
        Noise seed.
    height_contrast, kink_contrast : float
        Weights (intensity).

    Returns
    -------
    numpy.ndarray
        float32 (frames, N, N).
    """
    g = np.asarray(grids, dtype=float)
    inside = np.isfinite(g)
    mean = float(np.nanmean(g)) if np.any(inside) else 0.0
    b = broken_fraction(g, dc)
    img = 0.35 + height_contrast * np.nan_to_num(g - mean) / scale + kink_contrast * b
    if noise > 0:
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        img = img + noise * gen.standard_normal(img.shape)
    img = np.where(inside, img, 0.02)
    return np.clip(img, 0.0, 1.0).astype(np.float32)


def analyse(
    run: LatticeRun,
    k: int | None = None,
    *,
    every: int | None = None,
    wall_margin: float = 2.0,
    period_tol: float = 1e-4,
    default_k: int = 2,
) -> dict[str, Any]:
    """Summary of a run: k, domains, kinks, multi-phase points, rotation, front speed.

    Parameters
    ----------
    run : LatticeRun
        A finished run.
    k : int, optional
        Number of phases; default the most common column period (>= 2), else ``default_k``.
    every : int, optional
        Cycles between analysis snapshots (default k).
    wall_margin : float
        Columns closer than this to the side wall are left out (lattice spacings).
    period_tol : float
        Height tolerance of the column periods (m; 0.1 mm: a column whose stroboscopic
        height repeats to within 0.1 mm counts as locked).
    default_k : int
        Number of phases when ``k`` is None and no column is locked to a period >= 2 (the
        single-particle period, say); ``k_source`` says which rule chose ``k``.

    Returns
    -------
    dict
        Values with their units in the key names (``_per_m``, ``_hz``, ``_m_per_s`` ...).
    """
    grid = run.strobe_grid()
    nc = grid.shape[0]
    periods = column_periods(run.strobe, tol=period_tol)
    counts = np.bincount(periods, minlength=13)
    source = "given"
    if k is None:
        locked = counts[2:]
        source = "lattice" if locked.sum() > 0 else "default"
        k = int(np.argmax(locked) + 2) if locked.sum() > 0 else int(default_k)
    k = max(int(k), 1)
    every = k if every is None else max(1, int(every))
    n = run.geo.size
    a_m = run.geo.spacing
    xs = run.geo.x / a_m
    mask = np.hypot(xs[None, :], xs[:, None]) < n / 2 - wall_margin
    area_cols = float(np.count_nonzero(mask))
    tracker = TipTracker(float(n), n, ring_radius=3.0, max_link=4.0 * every)
    snaps = list(range(k - 1, nc, every))
    if not snaps:
        snaps = [nc - 1]
    speeds: list[tuple[int, float]] = []
    flen: list[float] = []
    ntip: list[int] = []
    prev = None
    for c in snaps:
        if c < k - 1:
            continue
        A = order_parameter(grid, c, k) if k >= 2 else np.ones(grid.shape[1:], complex)
        tips = tracker.update(float(c), A, mask)
        ntip.append(len(tips))
        lab = label_domains(A, k, mask=mask)
        flen.append(front_length(lab, 1.0))
        if prev is not None and k >= 2:
            vn = front_normal_velocity(prev[1], A, float(c - prev[0]), k, 1.0, mask=mask)
            vals = np.abs(vn[np.isfinite(vn)])
            if vals.size:
                speeds.append((c, float(np.mean(vals))))
        prev = (c, A)
    A_end = order_parameter(grid, nc - 1, k) if k >= 2 and nc >= k else None
    lab_end = (
        label_domains(A_end, k, mask=mask)
        if A_end is not None
        else np.where(mask, 0, -1).astype(np.int64)
    )
    half = nc / 2
    freqs = [x for x in tracker.rotation_frequencies(t_from=half) if math.isfinite(x)]
    rot = float(np.median(freqs)) if freqs else float("nan")
    late = [s for (c, s) in speeds if c >= half]
    speed = float(np.mean(late)) if late else float("nan")
    f = run.f
    kink_len_cols = flen[-1] if flen else float("nan")
    area_m2 = area_cols * a_m * a_m
    uniform = bool(np.nanmax(np.nanstd(grid[-k:], axis=(1, 2))) < 1e-7) if nc >= k else False
    hist = {str(p): int(c) for p, c in enumerate(counts) if c}
    out = {
        "k": int(k),
        "k_source": source,
        "column_period_histogram": hist,
        "column_period_histogram_note": "columns per period in cycles (0: none <= 12)",
        "locked_fraction": float(counts[k] / max(1, periods.size)) if k < counts.size else 0.0,
        "uniform": uniform,
        "n_domains": domain_count(lab_end),
        "kink_length_m": kink_len_cols * a_m,
        "kink_length_per_area_per_m": kink_len_cols * a_m / area_m2 if area_m2 else float("nan"),
        "defects_three_phases": multi_phase_points(lab_end) if k >= 3 else 0,
        "n_tips": int(ntip[-1]) if ntip else 0,
        "rotation_frequency_per_cycle": rot,
        "rotation_frequency_hz": rot * f,
        "rotation_frequencies_per_cycle": freqs,
        "mean_front_speed_columns_per_cycle": speed,
        "mean_front_speed_m_per_s": speed * a_m * f,
        "mean_front_speed_m_per_cycle": speed * a_m,
        "analysed_area_m2": area_m2,
        "snapshot_every_cycles": int(every),
        "lattice_spacing_m": a_m,
        "drive_frequency_hz": f,
        "gamma": run.gamma,
        "cycles": int(nc),
        "columns": int(run.geo.n_columns),
        "tracks": tracker.trajectories(),
    }
    lat = getattr(run, "lattice", None)  # a coupled-map run (lattice.cml) has no columns' mass
    w = getattr(run.state, "w", None)
    if lat is not None and w is not None:
        out["mechanism"] = lat.mechanism
        out["mass_relative_error"] = float(abs(w.sum() - w.size) / w.size)
        out["layer_thickness_min_m"] = float(w.min() * run.params.h)
        out["layer_thickness_max_m"] = float(w.max() * run.params.h)
    return out
