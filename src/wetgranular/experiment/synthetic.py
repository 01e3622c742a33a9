"""Synthetic experiment data with known ground truth, for tests, examples and demos.

- :func:`synthetic_observations`: an observation table from planted state boundaries with
  hysteresis between down and up sweeps and run-to-run scatter.
- :func:`synthetic_stack`: high-speed frames (``frames_per_cycle`` per drive cycle) of a
  textured bead layer in which one of k regions is mobile (its texture rearranges from frame
  to frame, and it is brighter) during each cycle, cycling through the regions with period k:
  k = 2 swaps two labyrinth-like domains every cycle, k = 3 rotates three spiral arms.
- :func:`synthetic_melting`: short stacks per Gamma step, static below the melting Gamma.
- :func:`synthetic_accel_trace` / :func:`synthetic_accel_sweep`: accelerometer traces with
  harmonics and a noise level that jumps at a chosen Gamma.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..base.errors import InputError, bad_value
from .observations import Observations, Sweep

__all__ = [
    "PLANTED_BOUNDARIES",
    "planted_range",
    "synthetic_observations",
    "model_observations",
    "model_pattern_regions",
    "SyntheticStack",
    "synthetic_stack",
    "synthetic_melting",
    "synthetic_accel_trace",
    "synthetic_accel_sweep",
    "bead_texture",
]

G = 9.81

#: Planted state ranges (Gamma_low, Gamma_high) as linear functions a + b (f - 50 Hz).
PLANTED_BOUNDARIES: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {
    "solid": ((0.0, 0.0), (6.5, 0.01)),
    "liquid": ((6.5, 0.01), (13.0, 0.05)),
    "standing_waves": ((9.0, 0.12), (14.5, 0.12)),
    "spirals": ((14.0, 0.12), (19.0, 0.12)),
    "gas_bubbles": ((18.0, 0.1), (22.0, 0.1)),
    "gas": ((21.0, 0.1), (1e9, 0.0)),
}


def _rng(rng) -> np.random.Generator:
    return rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)


def planted_range(state: str, f: float) -> tuple[float, float]:
    """Planted (Gamma_low, Gamma_high) of ``state`` at frequency ``f`` (Hz)."""
    (a0, a1), (b0, b1) = PLANTED_BOUNDARIES[state]
    return a0 + a1 * (f - 50.0), b0 + b1 * (f - 50.0)


#: Bytes of one row of a states table in memory (a Gamma value and its frozenset of states).
ROW_BYTES = 260

#: Seconds to build one row of a synthetic states table (a Python loop).
ROW_SECONDS = 3e-6


def _sweep_grid(gamma_min: float, gamma_max: float, step: float, sweeps: int) -> np.ndarray:
    """The swept Gamma values, after checking the step and the table's size."""
    check_table(gamma_min, gamma_max, step, sweeps)
    return np.round(np.arange(gamma_min, gamma_max + step / 2, step), 10)


def check_table(gamma_min: float, gamma_max: float, step: float, sweeps: int) -> float:
    """Check a synthetic states table's sweep options and size; return its number of rows."""
    from ..base.limits import check_budget

    for name, x in (("gamma_min", gamma_min), ("gamma_max", gamma_max)):
        if not (isinstance(x, (int, float)) and math.isfinite(x)):
            raise bad_value(name, x, "a finite Gamma")
    if not (isinstance(step, (int, float)) and math.isfinite(step) and step > 0):
        raise bad_value("step", step, "a finite Gamma step > 0")
    if gamma_max < gamma_min:
        raise bad_value("gamma_max", gamma_max, f"a Gamma >= gamma_min = {gamma_min:g}")
    rows = (math.floor((gamma_max - gamma_min) / step + 0.5) + 1.0) * sweeps
    check_budget(
        "step",
        value=step,
        what=f"the states table of {rows:.3g} rows",
        nbytes=rows * ROW_BYTES,
        seconds=rows * ROW_SECONDS,
        hint="use a larger step",
    )
    return rows


def _check_spread(hysteresis: float, jitter: float, offset: float = 0.0) -> None:
    for name, x, low in (("hysteresis", hysteresis, None), ("jitter", jitter, 0.0),
                         ("offset", offset, None)):  # fmt: skip
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise bad_value(name, x, "a finite number" + (" >= 0" if low is not None else ""))
        if low is not None and x < low:
            raise bad_value(name, x, "a finite number >= 0")


def synthetic_observations(
    frequencies=(35.0, 45.0, 55.0, 65.0),
    *,
    runs: int = 2,
    gamma_min: float = 4.0,
    gamma_max: float = 24.0,
    step: float = 0.5,
    hysteresis: float = 0.5,
    jitter: float = 0.1,
    preset: str | None = None,
    rng=0,
) -> Observations:
    """Make an observation table from :data:`PLANTED_BOUNDARIES`.

    In down sweeps every range is shifted by ``-hysteresis / 2``, in up sweeps by
    ``+hysteresis / 2``; each run adds Gaussian scatter ``jitter`` to every boundary.  Runs
    alternate down and up sweeps at every frequency (``runs`` of each).

    Parameters
    ----------
    frequencies : sequence of float
        Drive frequencies (Hz).
    runs : int
        Number of down and of up sweeps per frequency.
    gamma_min, gamma_max, step : float
        Swept Gamma range and step (dimensionless).
    hysteresis : float
        Up-minus-down shift of every boundary (dimensionless).
    jitter : float
        Run-to-run scatter of the boundaries (dimensionless).
    preset : str, optional
        Value of the optional ``preset`` column.
    rng : int or numpy.random.Generator
        Seed or generator.

    Returns
    -------
    Observations
        The table; write it with :func:`~wetgranular.experiment.write_observations`.
    """
    _check_spread(hysteresis, jitter)
    grid = _sweep_grid(gamma_min, gamma_max, step, 2 * runs * len(frequencies))
    r = _rng(rng)
    sweeps = []
    run = 0
    for f in frequencies:
        for direction in ("down", "up"):
            for _ in range(runs):
                run += 1
                shift = (-0.5 if direction == "down" else 0.5) * hysteresis
                ranges = {}
                for s in PLANTED_BOUNDARIES:
                    lo, hi = planted_range(s, f)
                    ranges[s] = (
                        lo + shift + r.normal(0, jitter),
                        hi + shift + r.normal(0, jitter),
                    )
                g = grid[::-1] if direction == "down" else grid
                states = []
                for x in g:
                    st = frozenset(s for s, (lo, hi) in ranges.items() if lo <= x < hi)
                    states.append(st or frozenset({"liquid"}))
                sweeps.append(
                    Sweep(
                        run=str(run),
                        direction=direction,
                        f=float(f),
                        gamma=g.copy(),
                        states=tuple(states),
                        preset=preset,
                    )
                )
    return Observations(sweeps)


def model_pattern_regions(
    params, frequencies, *, gamma_min: float = 2.0, gamma_max: float = 40.0, step: float = 0.05
) -> dict[str, dict[float, tuple[float, float]]]:
    """The model's class II period-2 and period-3 regions at each frequency (main run).

    Parameters
    ----------
    params : Params or str
        Parameter set (or preset name).
    frequencies : sequence of float
        Drive frequencies (Hz).
    gamma_min, gamma_max, step : float
        Gamma scan of the attractor periodicity (dimensionless).

    Returns
    -------
    dict
        ``{"standing_waves": {f: (low, high)}, "spirals": {f: (low, high)}}``: the longest
        run of class II (lid-touching) attractor period 2, resp. 3, cells on the scan, its
        ends refined by bisection on the model as the calibration's model edges are
        (:func:`wetgranular.calibration.model_edge`; an end at the scan limit stays the
        grid value); a frequency without such a run is left out.
    """
    from ..calibration.fit import model_edge
    from ..model.params import Params
    from ..model.presets import preset as load_preset
    from ..sweep.blocks import compute_points

    p = params if isinstance(params, Params) else load_preset(str(params))
    grid = np.round(np.arange(gamma_min, gamma_max + step / 2, step), 10)
    out: dict[str, dict[float, tuple[float, float]]] = {"standing_waves": {}, "spirals": {}}
    for f in frequencies:
        res = compute_points(p, np.full(grid.size, float(f)), grid)
        per, lid = res["attractor_period"], res["lid_contact"].astype(bool)
        for state, k in (("standing_waves", 2), ("spirals", 3)):
            idx = np.flatnonzero((per == k) & lid)
            if idx.size == 0:
                continue
            runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
            best = max(runs, key=len)
            lo, hi = float(grid[best[0]]), float(grid[best[-1]])
            ends = model_edge(
                p,
                [float(f), float(f)],
                [k, k],
                ["lower", "upper"],
                [lo, hi],
                edge_class=["II", "II"],
                gamma_range=(gamma_min, gamma_max),
                step=step,
            )
            lo = float(ends[0]) if np.isfinite(ends[0]) else lo
            hi = float(ends[1]) if np.isfinite(ends[1]) else hi
            out[state][float(f)] = (lo, hi)
    return out


def model_observations(
    preset="A",
    frequencies=(40.0, 50.0, 60.0, 70.0),
    *,
    params=None,
    runs: int = 2,
    gamma_min: float = 4.0,
    gamma_max: float = 40.0,
    step: float = 0.5,
    offset: float = 0.0,
    hysteresis: float = 0.5,
    jitter: float = 0.1,
    rng=0,
) -> Observations:
    """A states table whose patterns are the model's own class II regions.

    Standing waves are recorded where the model's attractor has period 2 and touches the lid
    (class II), spirals where it has period 3 (class II) (the main run of each at every
    frequency, :func:`model_pattern_regions`), so that ``compare`` of this table with the
    same parameter set shows like against like.  Below the detachment threshold
    Gamma = n + 1 the layer is recorded ``solid``, elsewhere ``liquid`` (no gas: the model
    has none).

    Parameters
    ----------
    preset : str
        Parameter set (A-D or a TOML file); also the ``preset`` column of the table.
    frequencies : sequence of float
        Drive frequencies (Hz).
    params : Params, optional
        Use these parameters instead of the preset's (e.g. a planted bridge volume).
    runs : int
        Down and up sweeps per frequency.
    gamma_min, gamma_max, step : float
        Swept Gamma range and step (dimensionless).
    offset : float
        Shift of every pattern onset and end (dimensionless): the patterns of a real layer
        need more energy than the model's orbit, an energy threshold.
    hysteresis : float
        Up-minus-down shift of every edge.
    jitter : float
        Run-to-run scatter of the edges (standard deviation).
    rng : int or numpy.random.Generator
        Seed.

    Returns
    -------
    Observations
        The table; ``planted`` holds the model regions, the offset and hysteresis.
    """
    from ..model.presets import preset as load_preset

    _check_spread(hysteresis, jitter, offset)
    _sweep_grid(gamma_min, gamma_max, step, 2 * runs * len(frequencies))
    p = params if params is not None else load_preset(str(preset))
    r = _rng(rng)
    regions = model_pattern_regions(p, frequencies, gamma_min=gamma_min, gamma_max=gamma_max)
    if not any(regions.values()):
        raise InputError(
            f"preset={preset!r}: the model has no class II period-2 or period-3 region at "
            f"f = {list(frequencies)} Hz, Gamma {gamma_min:g}..{gamma_max:g}; choose higher "
            "frequencies"
        )
    detach = p.n + 1.0
    grid = np.round(np.arange(gamma_min, gamma_max + step / 2, step), 10)
    sweeps, run = [], 0
    for f in frequencies:
        for direction in ("down", "up"):
            for _ in range(runs):
                run += 1
                shift = offset + (-0.5 if direction == "down" else 0.5) * hysteresis
                shift += float(r.normal(0, jitter)) if jitter > 0 else 0.0
                g = grid[::-1] if direction == "down" else grid
                states = []
                for x in g:
                    st = {"solid"} if x <= detach else {"liquid"}
                    for state, per_f in regions.items():
                        lo_hi = per_f.get(float(f))
                        if lo_hi and lo_hi[0] + shift <= x <= lo_hi[1] + shift:
                            st = (st - {"liquid"}) | {state}
                    states.append(frozenset(st))
                sweeps.append(
                    Sweep(
                        run=str(run),
                        direction=direction,
                        f=float(f),
                        gamma=g.copy(),
                        states=tuple(states),
                        preset=str(preset),
                    )
                )
    planted = {
        "preset": str(preset),
        "regions": {s: {str(k): v for k, v in d.items()} for s, d in regions.items()},
        "offset": offset,
        "hysteresis": hysteresis,
        "jitter": jitter,
        "bridge_volume_m3": float(p.V_b),
    }
    return Observations(sweeps, source=f"<model {preset}>", planted=planted)


def bead_texture(shape: tuple[int, int], bead_px: float, rng=0) -> np.ndarray:
    """Random texture with bead-sized blobs, scaled to [-1, 1] (dimensionless)."""
    r = _rng(rng)
    x = ndimage.gaussian_filter(r.standard_normal(shape), max(bead_px, 1) / 2.5, mode="wrap")
    return x / max(np.abs(x).max(), 1e-12)


def _regions(shape: tuple[int, int], period: int, wavelength: float) -> np.ndarray:
    """Integer label map in 0..period-1 of the k regions that take turns being mobile."""
    M, N = shape
    y, x = np.mgrid[0:M, 0:N].astype(float)
    if period == 1:
        r = np.hypot(y - M / 2, x - N / 2)
        return np.where(r < 0.3 * min(M, N), 0, -1)
    if period == 2:
        u = np.sin(2 * np.pi * x / wavelength + 1.5 * np.sin(2 * np.pi * y / (1.7 * wavelength)))
        return (u < 0).astype(int)
    theta = np.arctan2(y - M / 2, x - N / 2)
    rad = np.hypot(y - M / 2, x - N / 2)
    arm = (theta + 2 * np.pi * rad / (2 * wavelength)) % (2 * np.pi)
    return (np.floor(arm / (2 * np.pi) * period).astype(int)) % period


@dataclass
class SyntheticStack:
    """A synthetic high-speed stack and what was planted.

    Attributes
    ----------
    frames : numpy.ndarray, shape (round(cycles * frames_per_cycle), M, N)
        The frames.
    labels : numpy.ndarray of int, shape (M, N)
        Region label 0..period-1 (-1 never mobile).
    period : int
        Cycles after which the mobile region recurs.
    frames_per_cycle : float
        Frames per drive cycle (any positive real, fps / f).
    bead_px : int
        Bead diameter (pixels).
    phase_offset : float
        Drive phase of frame 0 (cycles).
    """

    frames: np.ndarray
    labels: np.ndarray
    period: int
    frames_per_cycle: float
    bead_px: int
    phase_offset: float = 0.0

    @property
    def timing(self):
        """The :class:`~wetgranular.experiment.timing.Timing` of the frames."""
        from .timing import Timing

        return Timing.resolve(
            frames_per_cycle=self.frames_per_cycle, phase_offset=self.phase_offset
        )

    def __repr__(self) -> str:
        return (
            f"SyntheticStack(frames={self.frames.shape}, period={self.period}, "
            f"frames_per_cycle={self.frames_per_cycle:g}, bead_px={self.bead_px})"
        )

    def mobile_mask(self, cycle: int) -> np.ndarray:
        """Boolean (M, N): where the layer is mobile during ``cycle``."""
        return self.labels == (cycle % self.period)

    def map_mask(self, cycle: int, *, margin: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Planted mobile mask aligned with a mobility map of this stack (window centres).

        Map pixel (i, j) covers frame pixels i..i+d, j..j+d, so its centre is at
        (i + d // 2, j + d // 2).

        Parameters
        ----------
        cycle : int
            Drive cycle.
        margin : int, optional
            Pixels closer than this to a region edge are excluded from ``interior``
            (default the bead diameter d).

        Returns
        -------
        mask : numpy.ndarray of bool, shape (M - d, N - d)
            Mobile during ``cycle``.
        interior : numpy.ndarray of bool, shape (M - d, N - d)
            Farther than ``margin`` from a region edge.
        """
        d = self.bead_px
        M, N = self.labels.shape
        full = self.mobile_mask(cycle)
        k = self.bead_px if margin is None else int(margin)
        st = np.ones((2 * k + 1, 2 * k + 1), bool)
        inner = ndimage.binary_erosion(full, st, border_value=1) | ndimage.binary_erosion(
            ~full, st, border_value=1
        )
        sl = (slice(d // 2, d // 2 + M - d), slice(d // 2, d // 2 + N - d))
        return full[sl], inner[sl]

    def strobe(self, phase_index: int = 0, *, phase: float | None = None) -> np.ndarray:
        """Frames at one fixed phase of every cycle (see :func:`strobe_frames`)."""
        from .strobe import strobe_indices

        idx = strobe_indices(
            len(self.frames), timing=self.timing, phase=phase, phase_index=phase_index
        )
        return self.frames[idx]


def synthetic_stack(
    shape: tuple[int, int] = (96, 96),
    *,
    cycles: int = 12,
    frames_per_cycle: float = 10,
    period: int = 2,
    bead_px: int = 4,
    wavelength: float | None = None,
    contrast: float = 40.0,
    mobile_brightness: float = 25.0,
    noise: float = 3.0,
    dtype: str = "uint8",
    rng=0,
    phase_offset: float = 0.0,
) -> SyntheticStack:
    """High-speed frames with mobile regions that take turns with period ``period``.

    Every pixel shows a bead texture (amplitude ``contrast`` around 100 grey levels) plus
    camera noise (standard deviation ``noise``).  During cycle c the region labelled
    ``c % period`` is mobile: its texture is displaced at random from frame to frame and it
    is ``mobile_brightness`` brighter; elsewhere the texture is still.

    Parameters
    ----------
    shape : tuple of int
        Frame shape (M, N) in pixels.
    cycles : int
        Number of drive cycles.
    frames_per_cycle : float
        Frames per cycle, any positive real (fps / f); the stack has
        ``round(cycles * frames_per_cycle)`` frames and frame t lies in cycle
        ``floor(phase_offset + t / frames_per_cycle)``.
    period : int
        1 (one disc always mobile), 2 (two labyrinth domains swap every cycle), >= 3 (k
        spiral arms take turns, i.e. the pattern rotates).
    bead_px : int
        Bead diameter in pixels (texture scale).
    wavelength : float, optional
        Pattern scale in pixels (default a third of the smaller side).
    contrast, mobile_brightness, noise : float
        Grey levels (8-bit scale).
    dtype : {"uint8", "uint16", "float32"}
        Frame dtype (16-bit scales by 256, float by 1/255).
    rng : int or numpy.random.Generator
        Seed or generator.
    phase_offset : float
        Drive phase of frame 0 (cycles).

    Returns
    -------
    SyntheticStack
        Frames and the planted regions.
    """
    if isinstance(period, bool) or int(period) != period or period < 1:
        raise bad_value("period", period, "a whole number >= 1")
    if dtype not in ("uint8", "uint16", "float32"):
        raise bad_value("dtype", dtype, "uint8, uint16 or float32")
    M, N = (int(shape[0]), int(shape[1]))
    if min(M, N) < 8 or bead_px >= min(M, N):
        raise bad_value("shape", shape, "at least 8 px per side and larger than bead_px")
    from ..base.limits import check_memory

    # the frames as float64 while they are built, the texture and the result dtype
    nframes = float(cycles) * float(frames_per_cycle)
    check_memory("size", float(M) * N * (nframes * (8 + 8) + 64), value=M, what="the stack")
    r = _rng(rng)
    wl = wavelength or min(M, N) / 3
    labels = _regions((M, N), int(period), wl)
    tex = bead_texture((M, N), bead_px, r)
    from .timing import Timing

    timing = Timing.resolve(frames_per_cycle=frames_per_cycle, phase_offset=phase_offset)
    n = int(round(cycles * timing.frames_per_cycle))
    cyc = timing.cycle_of(np.arange(n))
    out = np.empty((n, M, N), dtype=np.dtype(dtype))
    scale = {"uint8": 1.0, "uint16": 256.0, "float32": 1.0 / 255.0}[dtype]
    hi = {"uint8": 255, "uint16": 65535, "float32": 1.0}[dtype]
    for t in range(n):
        c = int(cyc[t])
        mob = labels == (c % period)
        dy, dx = r.integers(bead_px, max(bead_px + 1, min(M, N) - bead_px), size=2)
        moved = np.roll(tex, (int(dy), int(dx)), axis=(0, 1))
        img = 100.0 + contrast * np.where(mob, moved, tex) + mobile_brightness * mob
        img += r.normal(0.0, noise, size=(M, N))
        img = np.clip(img * scale, 0, hi)
        out[t] = img if dtype == "float32" else np.rint(img)
    return SyntheticStack(
        out, labels, int(period), timing.frames_per_cycle, int(bead_px), timing.phase_offset
    )


def synthetic_melting(
    gammas,
    gamma_melt: float,
    *,
    shape: tuple[int, int] = (64, 64),
    frames: int = 4,
    bead_px: int = 4,
    noise: float = 2.0,
    rng=0,
) -> list[np.ndarray]:
    """One short stack per Gamma step; the layer melts at ``gamma_melt``.

    Below ``gamma_melt`` the texture is still (only camera noise changes); at and above it a
    growing fraction of the beads moves by about a bead diameter between frames.

    Returns
    -------
    list of numpy.ndarray (uint8), each of shape (frames, M, N)
        The stacks in the order of ``gammas``.
    """
    r = _rng(rng)
    tex = bead_texture(shape, bead_px, r)
    stacks = []
    gmax = max(float(np.max(gammas)), gamma_melt + 1e-9)
    for g in gammas:
        fr = np.empty((frames, *shape), dtype=np.uint8)
        cur = tex
        frac = (
            0.0 if g < gamma_melt else 0.3 + 0.7 * (g - gamma_melt) / (gmax - gamma_melt + 1e-12)
        )
        for t in range(frames):
            if frac > 0:
                moved = np.roll(
                    cur,
                    (int(r.integers(1, bead_px + 1)), int(r.integers(1, bead_px + 1))),
                    axis=(0, 1),
                )
                mask = r.random(shape) < frac
                mask = ndimage.maximum_filter(mask, size=2)
                cur = np.where(mask, moved, cur)
            img = 110.0 + 50.0 * cur + r.normal(0.0, noise, size=shape)
            fr[t] = np.clip(np.rint(img), 0, 255)
        stacks.append(fr)
    return stacks


def synthetic_accel_trace(
    f: float,
    gamma: float,
    *,
    duration: float = 0.5,
    sample_rate: float = 20000.0,
    noise: float = 0.02,
    harmonics: tuple[float, ...] = (0.03, 0.01),
    phase: float = 0.3,
    rng=0,
) -> tuple[np.ndarray, np.ndarray]:
    """Accelerometer trace of the container: drive, harmonics and broadband noise.

    Parameters
    ----------
    f : float
        Drive frequency (Hz).
    gamma : float
        Peak acceleration of the fundamental in units of g.
    duration : float
        Trace length (s).
    sample_rate : float
        Samples per second (Hz).
    noise : float
        Standard deviation of the white noise in units of g.
    harmonics : tuple of float
        Amplitudes of harmonics 2, 3, ... relative to the fundamental.
    phase : float
        Drive phase (rad).
    rng : int or numpy.random.Generator
        Seed or generator.

    Returns
    -------
    t : numpy.ndarray
        Time (s).
    a : numpy.ndarray
        Acceleration (m/s^2).
    """
    r = _rng(rng)
    if f <= 0 or duration <= 0 or sample_rate <= 0:
        raise InputError("f, duration and sample_rate must be > 0")
    from ..base.limits import check_memory

    check_memory("duration", duration * sample_rate * 8 * 6, value=duration, what="the trace")
    t = np.arange(int(round(duration * sample_rate))) / sample_rate
    w = 2 * np.pi * f
    a = gamma * np.sin(w * t + phase)
    for h, amp in enumerate(harmonics, start=2):
        a += amp * gamma * np.sin(h * (w * t + phase) + 0.7 * h)
    a += r.normal(0.0, noise, size=t.size)
    return t, a * G


def synthetic_accel_sweep(
    f: float,
    gammas,
    gamma_gas: float,
    *,
    noise_low: float = 0.02,
    noise_high: float = 0.15,
    duration: float = 0.5,
    sample_rate: float = 20000.0,
    rng=0,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Make one trace per Gamma step with a noise jump at ``gamma_gas``.

    The noise level jumps from about ``noise_low`` to ``noise_high`` (units of g, slowly
    rising with Gamma) at ``gamma_gas``.

    Returns
    -------
    list of (t, a)
        Traces in the order of ``gammas`` (s, m/s^2).
    """
    r = _rng(rng)
    out = []
    for g in gammas:
        base = noise_low if g < gamma_gas else noise_high
        lvl = base * (1.0 + 0.02 * (g - gamma_gas))
        out.append(
            synthetic_accel_trace(
                f,
                float(g),
                duration=duration,
                sample_rate=sample_rate,
                noise=max(lvl, 1e-6),
                rng=r,
            )
        )
    return out
