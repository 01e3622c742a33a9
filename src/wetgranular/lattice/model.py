"""The lattice of coupled bouncing columns: geometry, kernel constants, initial states, runs.

The wrappers validate once, build the dimensionless records of the kernels (core's record of
:mod:`wetgranular.core.record` through :func:`wetgranular.model.record.kernel_record`, the
same as every single-particle command, and the coupling record of
:mod:`wetgranular.lattice._kernels`) and call them; results come back as NumPy arrays on the
N x N grid (NaN outside the container).
"""

from __future__ import annotations

import logging
import math
import os
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..base.errors import InputError, bad_value
from ..model.params import Params
from ..model.point import check_point
from . import _kernels as kn
from .params import LatticeParams

__all__ = [
    "Geometry",
    "geometry",
    "records",
    "coupling_record",
    "LatticeState",
    "initial_state",
    "LatticeRun",
    "run_lattice",
    "INITS",
]

log = logging.getLogger(__name__)


def _prefer_omp() -> None:
    """Use numba's OpenMP threading layer unless the user chose one.

    The lattice launches two parallel regions per macro step; with the TBB layer the
    interpreter was measured to hang for many minutes in TBB's finalisation at exit on a
    loaded machine, which the OpenMP layer does not.  The layer is fixed at the first
    parallel launch of the process, so this only acts when nothing parallel ran before.
    """
    import numba

    if "NUMBA_THREADING_LAYER" not in os.environ and numba.config.THREADING_LAYER == "default":
        numba.config.THREADING_LAYER = "omp"


_prefer_omp()

TWO_PI = 2.0 * math.pi
#: Names of the initial states of :func:`initial_state` (or give an array of hold times).
INITS = ("uniform", "phases", "random", "kink", "spiral")


@dataclass(frozen=True)
class Geometry:
    """Columns of an N x N lattice inside the round container.

    Attributes
    ----------
    size : int
        N.
    spacing : float
        Column side a (m).
    x, y : numpy.ndarray
        Column-centre coordinates (m), shape (N,), origin at the container axis.
    mask : numpy.ndarray
        Boolean (N, N) ``[iy, ix]``: the column exists (centre inside the radius).
    index : numpy.ndarray
        Flat grid indices ``iy * N + ix`` of the columns, shape (m,).
    neighbours : numpy.ndarray
        int64 (m, 4): column indices of the -x, +x, -y, +y neighbours, -1 if absent.
    """

    size: int
    spacing: float
    x: np.ndarray
    y: np.ndarray
    mask: np.ndarray
    index: np.ndarray
    neighbours: np.ndarray

    @property
    def n_columns(self) -> int:
        """Number of columns m."""
        return int(self.index.size)

    def to_grid(self, values: np.ndarray, fill: float = np.nan) -> np.ndarray:
        """Scatter per-column values (..., m) onto the grid (..., N, N)."""
        values = np.asarray(values)
        out = np.full(values.shape[:-1] + (self.size * self.size,), fill, dtype=values.dtype)
        out[..., self.index] = values
        return out.reshape(values.shape[:-1] + (self.size, self.size))

    def from_grid(self, grid: np.ndarray) -> np.ndarray:
        """Gather per-column values from a grid (..., N, N)."""
        g = np.asarray(grid)
        return g.reshape(g.shape[:-2] + (-1,))[..., self.index]


def geometry(size: int, radius: float) -> Geometry:
    """Build the column lattice of side N = ``size`` in a container of ``radius`` (m)."""
    a = 2.0 * radius / size
    c = (np.arange(size) + 0.5) * a - radius
    mask = np.hypot(c[None, :], c[:, None]) < radius
    idx = np.flatnonzero(mask.ravel())
    lookup = np.full(size * size, -1, dtype=np.int64)
    lookup[idx] = np.arange(idx.size)
    iy, ix = np.divmod(idx, size)
    nb = np.full((idx.size, 4), -1, dtype=np.int64)
    for q, (dx, dy) in enumerate(((-1, 0), (1, 0), (0, -1), (0, 1))):
        jx, jy = ix + dx, iy + dy
        ok = (jx >= 0) & (jx < size) & (jy >= 0) & (jy < size)
        nb[ok, q] = lookup[jy[ok] * size + jx[ok]]
    return Geometry(size, a, c, c.copy(), mask, idx, nb)


def records(
    params: Params, lp: LatticeParams, f: float, gamma: float
) -> tuple[np.ndarray, np.ndarray]:
    """The two records of the lattice kernels at (f, Gamma): core's record and the coupling.

    The first is the single-particle record of ``wetgranular.model.record.kernel_record``
    (cohesion, lid, rupture distance, bridge law and the drive with its terms (q, r, phi)),
    the one every other command builds; the second holds the lattice's own constants
    (:func:`coupling_record`).

    Raises
    ------
    InputError
        The drive has more release windows or convexity changes per period than the record
        holds (the single-particle kernels would report the point unresolved).
    """
    from ..model.record import kernel_record

    K, ok = kernel_record(params, f, gamma)
    if not bool(ok[0]):
        raise InputError(
            f"drive={params.options.drive!r} is not allowed here: more release windows or "
            "convexity changes per period than the kernel record holds"
        )
    return np.ascontiguousarray(K[0]), coupling_record(params, lp, f)


def coupling_record(params: Params, lp: LatticeParams, f: float) -> np.ndarray:
    """Dimensionless coupling record (slots ``C_*`` of the kernel module) at frequency ``f``."""
    g = params.gravity
    omega = TWO_PI * f
    ell = g / omega**2  # length unit (m)
    r = params.bead_diameter / 2.0
    m_col = lp.column_mass(params)
    c = np.zeros(kn.N_COUPLING)
    c[kn.C_H] = TWO_PI / lp.steps_per_cycle
    c[kn.C_KS] = lp.stiffness(params) / (m_col * omega**2)
    c[kn.C_DC] = lp.shear_rupture(params) / ell
    c[kn.C_D] = params.bead_diameter / ell
    c[kn.C_KAPPA_S] = 0.5 * ell * math.sqrt(r / params.V_b)
    c[kn.C_ZETA] = lp.damping(params) / omega
    from .params import bridge_work

    e_break = lp.wall_bridges(params) * bridge_work(params)  # J per column
    c[kn.C_MOB_GAIN] = lp.mobility_share * m_col * (g / omega) ** 2 / e_break
    c[kn.C_MOB_DECAY] = math.exp(-c[kn.C_H] / (omega * lp.mobility_time))
    c[kn.C_MOB_MAX] = lp.mobility_max
    if lp.mechanism == "transport":
        a = lp.spacing(params)
        h = c[kn.C_H]
        c[kn.C_MECH] = 1.0
        c[kn.C_H0] = params.h / ell
        c[kn.C_HEAT] = lp.heat_share / 3.0
        c[kn.C_HAFF] = lp.haff_constant(params) * ell
        c[kn.C_DIFF] = lp.diffusion_factor(params) / ell * (ell / a) ** 2
        c[kn.C_MU] = lp.bond_friction
        # friction slope no stiffer than an explicit step of 4 faces can follow
        c[kn.C_VREG] = 4.0 * lp.bond_friction * c[kn.C_KS] * c[kn.C_D] * h
        c[kn.C_RECONTACT] = lp.recontact_distance(params) / ell
        c[kn.C_RMAX] = RATE_MAX
        c[kn.C_WFULL] = 1.0 + (params.L - params.bead_diameter) / params.h
        c[kn.C_WBAND] = params.bead_diameter / params.h
    return c


#: Largest share of a column's mass that crosses one face in one macro step: four faces
#: then take at most 0.8 of it, so no column mass becomes negative (explicit diffusion).
RATE_MAX = 0.2


@dataclass
class LatticeState:
    """Mutable state of all columns (dimensionless, see the kernel module).

    ``w`` is each column's mass over the uniform layer's column mass, ``temp`` its granular
    temperature ((g/omega)^2), ``rate`` its next-step diffusion rate, ``bond`` the face
    bond states (m, 4) and ``dzp`` the faces' previous height differences (mechanism
    ``transport``; ``w`` stays 1 otherwise).
    """

    mode: np.ndarray
    wall: np.ndarray
    z: np.ndarray
    v: np.ndarray
    mob: np.ndarray
    imp: np.ndarray
    hold: np.ndarray
    codes: np.ndarray
    step: int = 0
    w: np.ndarray | None = None
    temp: np.ndarray | None = None
    rate: np.ndarray | None = None
    bond: np.ndarray | None = None
    dzp: np.ndarray | None = None

    def __post_init__(self) -> None:
        m = self.z.shape[0]
        if self.w is None:
            self.w = np.ones(m)
        if self.temp is None:
            self.temp = np.zeros(m)
        if self.rate is None:
            self.rate = np.zeros(m)
        if self.bond is None:
            self.bond = np.ones((m, 4), dtype=np.int64)
        if self.dzp is None:
            self.dzp = np.zeros((m, 4))

    def copy(self) -> LatticeState:
        """Deep copy."""
        names = ("mode", "wall", "z", "v", "mob", "imp", "hold", "codes")
        extra = ("w", "temp", "rate", "bond", "dzp")
        return LatticeState(
            *(getattr(self, n).copy() for n in names),
            self.step,
            *(getattr(self, n).copy() for n in extra),
        )


def initial_state(
    geo: Geometry,
    params: Params,
    f: float,
    gamma: float,
    *,
    init: str | np.ndarray = "phases",
    k: int = 2,
    seed: int | np.random.Generator | None = 1,
) -> LatticeState:
    """Initial state of the columns.

    Parameters
    ----------
    geo : Geometry
        The lattice.
    params : Params
        Model parameters.
    f, gamma : float
        Drive frequency (Hz) and peak acceleration.
    init : str or numpy.ndarray
        ``uniform``: every column on the bottom at phase 0.  ``phases``: on the bottom, each
        held there for a random whole number of cycles 0..k-1 (random phases of a period-k
        orbit).  ``random``: free flight from a random height in (0, H - h) at rest.
        ``kink``: held 0 cycles for x < 0 and 1 cycle for x >= 0 (a straight kink along y).
        ``spiral``: held ``floor(k theta / 2 pi)`` cycles (k sectors meeting at the axis).
        An array (N, N): hold times in cycles per column.
    k : int
        Number of phases for ``phases`` and ``spiral``.
    seed : int or numpy.random.Generator
        Randomness of ``phases`` and ``random``.

    Returns
    -------
    LatticeState
    """
    m = geo.n_columns
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    mode = np.zeros(m, dtype=np.int64)
    wall = np.zeros(m, dtype=np.int64)
    # on the bottom at phase 0: its position and velocity (g / omega^2, g / omega)
    zw0, vw0 = _bottom_at_zero(params, gamma)
    z = np.full(m, zw0)
    v = np.full(m, vw0)
    hold = np.zeros(m)
    iy, ix = np.divmod(geo.index, geo.size)
    xs, ys = geo.x[ix], geo.y[iy]
    if isinstance(init, np.ndarray):
        arr = np.asarray(init, dtype=float)
        if arr.shape != (geo.size, geo.size):
            raise bad_value(
                "init", f"array of shape {arr.shape}", f"an array of shape {(geo.size,) * 2}"
            )
        held = geo.from_grid(arr)
        if not np.all(np.isfinite(held)) or np.any(held < 0):
            raise bad_value("init", "array", "finite hold times >= 0 (cycles) in the container")
        hold = TWO_PI * held
    elif init == "uniform":
        pass
    elif init == "phases":
        hold = TWO_PI * rng.integers(0, max(1, k), size=m).astype(float)
    elif init == "random":
        ell = params.gravity / (TWO_PI * f) ** 2
        mode[:] = kn.FLY
        z = rng.uniform(0.05, 0.95, size=m) * params.L / ell
        v = np.zeros(m)
    elif init == "kink":
        hold = np.where(xs >= 0.0, TWO_PI, 0.0)
    elif init == "spiral":
        th = np.mod(np.arctan2(ys, xs), TWO_PI)
        hold = TWO_PI * np.floor(max(1, k) * th / TWO_PI)
    else:
        raise bad_value("init", init, "one of " + ", ".join(INITS) + " or a .npy file")
    return LatticeState(
        mode=mode,
        wall=wall,
        z=z,
        v=v,
        mob=np.zeros(m),
        imp=np.zeros(m),
        hold=hold,
        codes=np.zeros(m, dtype=np.int64),
    )


def _bottom_at_zero(params: Params, gamma: float) -> tuple[float, float]:
    """Bottom position and velocity at phase 0 of the drive (0 and Gamma for a sine)."""
    from ..model.record import drive_shape, peak_factor

    amp = float(gamma) / peak_factor(params)
    _code, _period, terms = drive_shape(params)
    z = 0.0
    v = 1.0
    for q, r, ph in terms:
        z += r * math.sin(ph)
        v += r * q * math.cos(ph)
    return amp * z, amp * v


@dataclass
class LatticeRun:
    """Recorded output of a lattice run.

    Attributes
    ----------
    geo : Geometry
        The lattice.
    params : Params
    lattice : LatticeParams
    f, gamma : float
        Drive point (Hz, dimensionless).
    strobe : numpy.ndarray
        Height of every column above the bottom at the strobe phase of every cycle (m),
        float32 (cycles, m).
    phase_frames : numpy.ndarray
        Heights above the bottom (m) at ``frames_per_cycle`` phases per cycle for the last
        ``phase_cycles`` cycles, float32 (frames, m).
    phase_mobility : numpy.ndarray
        Mobility of each column at those frames, float32 (frames, m).
    phase_start_cycle : int
        Cycle of the first phase frame.
    strobe_mass : numpy.ndarray
        Mass of every column over the uniform layer's column mass at the strobe phase of
        every cycle (dimensionless, = its layer thickness over h), float32 (cycles, m); all
        1 with mechanism ``columns``.
    state : LatticeState
        Final state.
    codes : numpy.ndarray
        OR of the event bits of every column over the run.
    wall_time : float
        Seconds spent in the kernels.
    """

    geo: Geometry
    params: Params
    lattice: LatticeParams
    f: float
    gamma: float
    strobe: np.ndarray
    phase_frames: np.ndarray
    phase_mobility: np.ndarray
    phase_start_cycle: int
    state: LatticeState
    wall_time: float
    strobe_mass: np.ndarray | None = None
    info: dict[str, Any] = field(default_factory=dict)

    def __repr__(self) -> str:
        return (
            f"LatticeRun(f={self.f:.6g} Hz, gamma={self.gamma:.6g}, {self.geo.n_columns} "
            f"columns, {self.cycles} cycles, {self.wall_time:.3g} s)"
        )

    @property
    def length_unit(self) -> float:
        """Length unit g / omega^2 of the kernels (m)."""
        return self.params.gravity / (TWO_PI * self.f) ** 2

    @property
    def cycles(self) -> int:
        """Number of recorded cycles."""
        return int(self.strobe.shape[0])

    def strobe_grid(self, fill: float = np.nan) -> np.ndarray:
        """Stroboscopic heights on the grid (cycles, N, N) (m)."""
        return self.geo.to_grid(self.strobe, fill)


def run_lattice(
    params: Params,
    f: Any,
    gamma: Any,
    lattice: LatticeParams | None = None,
    *,
    cycles: int = 500,
    init: str | np.ndarray = "phases",
    k: int | None = None,
    seed: int | None = 1,
    phase_cycles: int = 6,
    chunk_cycles: int = 10,
    progress: bool = False,
    state: LatticeState | None = None,
) -> LatticeRun:
    """Run the lattice of coupled bouncing columns for ``cycles`` drive cycles.

    Parameters
    ----------
    params : Params
        Single-particle model parameters (preset).
    f : float
        Drive frequency (Hz).
    gamma : float
        Peak acceleration Gamma.
    lattice : LatticeParams, optional
        Lattice and coupling settings (default ``LatticeParams()``).
    cycles : int
        Drive cycles to run (>= 1).
    init : str or numpy.ndarray
        Initial state, see :func:`initial_state`.
    k : int, optional
        Number of phases of ``init='phases'``/``'spiral'``; default the attractor period of
        :func:`wetgranular.periodicity` at (f, Gamma) (2 if it has none).
    seed : int, optional
        Random seed.
    phase_cycles : int
        Last cycles recorded at ``frames_per_cycle`` phases per cycle.
    chunk_cycles : int
        Cycles per kernel call (progress is reported between chunks).
    progress : bool
        Show a tqdm bar on stderr.
    state : LatticeState, optional
        Continue from this state instead of ``init`` (its step counter gives the phase).

    Returns
    -------
    LatticeRun

    Raises
    ------
    InputError
        A bad ``f`` or ``gamma``, a count below its minimum, or a bad initial state.
    """
    from ..base.io import progress_bar

    fv, gv = check_point(f, gamma)
    lp = lattice if lattice is not None else LatticeParams()
    for name, value, low in (
        ("cycles", cycles, 1),
        ("phase_cycles", phase_cycles, 0),
        ("chunk_cycles", chunk_cycles, 1),
    ):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
            raise InputError(f"{name}={value!r} is not allowed: an integer >= {low}")
    if gv <= params.n + 1.0:
        log.info("Gamma=%g <= n + 1 = %g: no column ever leaves the bottom", gv, params.n + 1)
    geo = geometry(lp.size, params.container_radius)
    if k is None:
        from ..model.point import periodicity

        k = periodicity(params, fv, gv).attractor_period or 2
    st = (
        state.copy()
        if state is not None
        else initial_state(geo, params, fv, gv, init=init, k=k, seed=seed)
    )
    K, C = records(params, lp, fv, gv)
    M = lp.steps_per_cycle
    every = M // lp.frames_per_cycle
    strobe_offset = int(round(lp.strobe_phase / TWO_PI * M)) % M
    m = geo.n_columns
    strobe = np.zeros((cycles, m), dtype=np.float32)
    massrec = np.ones((cycles, m), dtype=np.float32)
    pc = min(phase_cycles, cycles)
    nphase = pc * lp.frames_per_cycle
    phases = np.zeros((max(nphase, 1), m), dtype=np.float32)
    mobrec = np.zeros_like(phases)
    c0 = st.step // M
    strobe0 = c0
    phase_start = c0 + cycles - pc
    phases0 = phase_start * lp.frames_per_cycle
    if nphase == 0:
        phases0 = -(10**12)
    bar = progress_bar(cycles, progress, "lattice", "cycle", delay=0.0)
    t0 = time.perf_counter()
    done = 0
    with bar:
        while done < cycles:
            n = min(chunk_cycles, cycles - done)
            st.step = kn.run_steps(
                st.mode,
                st.wall,
                st.z,
                st.v,
                st.mob,
                st.imp,
                st.hold,
                geo.neighbours,
                K,
                C,
                st.w,
                st.temp,
                st.rate,
                st.bond,
                st.dzp,
                massrec,
                st.step,
                n * M,
                M,
                strobe_offset,
                strobe,
                strobe0,
                every,
                phases,
                phases0,
                mobrec,
                st.codes,
            )
            done += n
            bar.update(n)
    wall = time.perf_counter() - t0
    ell = params.gravity / (TWO_PI * fv) ** 2
    strobe *= ell
    phases *= ell
    if not np.all(np.isfinite(strobe)):
        raise InputError(
            f"steps_per_cycle={lp.steps_per_cycle!r} is not allowed here: the run diverged "
            "(non-finite heights); use more steps per cycle or weaker coupling"
        )
    log.info(
        "lattice %d columns x %d cycles in %.2f s (%.3g us per column-cycle)",
        m,
        cycles,
        wall,
        1e6 * wall / max(1, m * cycles),
    )
    return LatticeRun(
        geo=geo,
        params=params,
        lattice=lp,
        f=fv,
        gamma=gv,
        strobe=strobe,
        phase_frames=phases[:nphase],
        phase_mobility=mobrec[:nphase],
        phase_start_cycle=int(phase_start),
        state=st,
        wall_time=wall,
        strobe_mass=massrec,
        info={
            "k_init": int(k),
            "init": init if isinstance(init, str) else "array",
            "seed": seed,
            "event_cap_hits": int(np.count_nonzero(st.codes & 8)),
            "threads": _threads(),
        },
    )


def _threads() -> int:
    try:
        import numba

        return int(numba.get_num_threads())
    except Exception:  # pragma: no cover
        return int(os.cpu_count() or 1)
