"""The coupled-map route: a lattice of single-particle impact maps coupled by their impact times.

A second form of the same physics as :func:`~wetgranular.lattice.model.run_lattice`, in the
spirit of Venkataramani and Ott's coupled-map model of vibrated dry sand (Venkataramani & Ott,
Phys. Rev. Lett. 80, 3495 (1998); Phys. Rev. E 63, 046202 (2001)): a local map followed by a
diffusive coupling.  Here the local map is the single-particle impact map of
:func:`wetgranular.core.bounce.impact_map_c` (the record of ``wetgranular point``: same
cohesion, lid, bridge law, rupture and drive), the state of a site is its impact state
``(w_i, T_i)`` (wall and absolute phase of its most recent impact) and the coupling acts on
the impact times once per drive cycle::

    T_i <- T_i + (eps / 4) sum_{j in nn(i)} (T_j - T_i)

``eps`` (dimensionless, 0..1) is the fraction of the mean impact-time difference to its four
neighbours that a site adopts per cycle: a neighbour that landed later holds the site back,
one that landed earlier pulls it forward (the shared face transmits the impact).  See
:doc:`/guide/lattice`, "Coupled-map route", and :mod:`wetgranular.lattice._cml_kernels`.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..base.errors import InputError, bad_value
from ..model.params import Params
from . import _cml_kernels as ck
from .model import Geometry, geometry

__all__ = [
    "CML_INITS",
    "CmlRun",
    "CmlState",
    "attractor_impact",
    "cml_records",
    "cml_initial_state",
    "periodic_neighbours",
    "run_cml",
]

log = logging.getLogger(__name__)
TWO_PI = 2.0 * math.pi
EV_IMPACT_BOTTOM = 3
EV_IMPACT_LID = 4
#: Initial states of :func:`cml_initial_state`.
CML_INITS = ("uniform", "phases", "random", "kink", "spiral")


def cml_records(params: Params, f: float, gamma: float) -> np.ndarray:
    """Core's record of the single-particle kernels at (f, Gamma) (the one of ``point``)."""
    from ..model.record import kernel_record

    K, ok = kernel_record(params, f, gamma)
    if not bool(ok[0]):
        raise InputError(
            f"drive={params.options.drive!r} is not allowed here: more release windows or "
            "convexity changes per period than the kernel record holds"
        )
    return np.ascontiguousarray(K[0])


def attractor_impact(K: np.ndarray, cycles: int = 200) -> tuple[int, float]:
    """Wall and absolute phase (rad) of the last bottom impact of the motion from rest.

    The single particle is followed for ``cycles`` cycles with core's event kernel
    (:func:`wetgranular.core.bounce.simulate_events`); after the transient its impacts are
    those of the attractor.  Falls back to the last impact on either wall; raises
    InputError when there is none (no detachment).
    """
    from ..core.bounce import simulate_events

    kinds, taus, _z, _v = simulate_events(K, float(cycles), 50 * cycles + 100)
    kinds = np.asarray(kinds)
    for code in (EV_IMPACT_BOTTOM, EV_IMPACT_LID):
        hit = np.flatnonzero(kinds == code)
        if hit.size:
            return code - EV_IMPACT_BOTTOM, float(taus[hit[-1]])
    raise InputError(
        "f, gamma: the single particle never leaves the bottom here (no impact), so the "
        "coupled-map lattice has no impact state; choose Gamma > n + 1"
    )


@dataclass
class CmlState:
    """Impact states of all sites and their cached next impacts (dimensionless phases)."""

    wall: np.ndarray
    impact: np.ndarray
    next_wall: np.ndarray
    next_impact: np.ndarray
    codes: np.ndarray
    t: float

    def copy(self) -> CmlState:
        """Deep copy."""
        return CmlState(
            self.wall.copy(),
            self.impact.copy(),
            self.next_wall.copy(),
            self.next_impact.copy(),
            self.codes.copy(),
            self.t,
        )


def periodic_neighbours(n: int) -> np.ndarray:
    """Neighbour table (n*n, 4) of an n x n square with periodic boundaries (-x, +x, -y, +y).

    For tests of the translation symmetry of the update (the container's table is
    :attr:`~wetgranular.lattice.model.Geometry.neighbours`).
    """
    idx = np.arange(n * n)
    iy, ix = np.divmod(idx, n)
    nb = np.empty((n * n, 4), dtype=np.int64)
    nb[:, 0] = iy * n + (ix - 1) % n
    nb[:, 1] = iy * n + (ix + 1) % n
    nb[:, 2] = ((iy - 1) % n) * n + ix
    nb[:, 3] = ((iy + 1) % n) * n + ix
    return nb


def cml_initial_state(
    geo: Geometry,
    K: np.ndarray,
    *,
    init: str | np.ndarray = "phases",
    k: int = 2,
    seed: int | np.random.Generator | None = 1,
    strobe_phase: float = 0.0,
) -> CmlState:
    """Initial impact states: the single particle's attractor, shifted by whole cycles.

    Every site starts from the last bottom impact ``T*`` of the single particle
    (:func:`attractor_impact`) shifted back by ``p_i`` cycles: ``T_i = T* - 2 pi p_i``.
    ``uniform``: p = 0; ``phases``: p random in 0..k-1; ``kink``: p = 0 for x < 0, 1 for
    x >= 0; ``spiral``: p = floor(k theta / 2 pi) (k sectors meeting at the axis);
    ``random``: a bottom impact at a random phase in the k cycles before the start.  An
    (N, N) array gives p per site (cycles, whole numbers >= 0).  Every site is then advanced
    to its last impact before the start ``t0`` (the first strobe instant after ``T*``).
    """
    m = geo.n_columns
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    w0, tstar = attractor_impact(K)
    t0 = TWO_PI * math.floor(tstar / TWO_PI) + strobe_phase
    while t0 < tstar:
        t0 += TWO_PI
    iy, ix = np.divmod(geo.index, geo.size)
    xs, ys = geo.x[ix], geo.y[iy]
    wall = np.full(m, w0, dtype=np.int64)
    if isinstance(init, np.ndarray):
        arr = np.asarray(init, dtype=float)
        if arr.shape != (geo.size, geo.size):
            raise bad_value(
                "init", f"array of shape {arr.shape}", f"an array of shape {(geo.size,) * 2}"
            )
        p = geo.from_grid(arr)
        if not np.all(np.isfinite(p)) or np.any(p < 0) or np.any(p != np.round(p)):
            raise bad_value("init", "array", "whole numbers of cycles >= 0 in the container")
        T = tstar - TWO_PI * p
    elif init == "uniform":
        T = np.full(m, tstar)
    elif init == "phases":
        T = tstar - TWO_PI * rng.integers(0, max(1, k), size=m)
    elif init == "kink":
        T = tstar - TWO_PI * (xs >= 0.0)
    elif init == "spiral":
        th = np.mod(np.arctan2(ys, xs), TWO_PI)
        T = tstar - TWO_PI * np.floor(max(1, k) * th / TWO_PI)
    elif init == "random":
        wall[:] = 0
        T = t0 - rng.uniform(0.0, TWO_PI * max(1, k), size=m)
    else:
        raise bad_value("init", init, "one of " + ", ".join(CML_INITS) + " or a .npy file")
    T = np.ascontiguousarray(T, dtype=float)
    st = CmlState(
        wall=wall,
        impact=T,
        next_wall=np.zeros(m, dtype=np.int64),
        next_impact=np.zeros(m),
        codes=np.zeros(m, dtype=np.int64),
        t=float(t0),
    )
    ck.settle(st.wall, st.impact, st.next_wall, st.next_impact, K, st.t, st.codes)
    return st


@dataclass
class CmlRun:
    """Recorded output of a coupled-map run (the attributes the lattice analysis reads).

    Attributes
    ----------
    geo : Geometry
        The sites (the columns of :func:`~wetgranular.lattice.model.geometry`).
    params : Params
    f, gamma : float
        Drive point (Hz, dimensionless).
    coupling : float
        eps (dimensionless).
    strobe : numpy.ndarray
        Height of every site above the bottom at the strobe phase of every cycle (m),
        float32 (cycles, m).
    phase_frames : numpy.ndarray
        Heights (m) at ``frames_per_cycle`` phases of each of the last cycles (frames, m).
    frames_per_cycle : int
    phase_start_cycle : int
        Cycle of the first phase frame.
    state : CmlState
        Final impact states.
    wall_time : float
        Seconds spent in the kernels.
    """

    geo: Geometry
    params: Params
    f: float
    gamma: float
    coupling: float
    strobe: np.ndarray
    phase_frames: np.ndarray
    frames_per_cycle: int
    phase_start_cycle: int
    state: CmlState
    wall_time: float
    info: dict[str, Any] = field(default_factory=dict)

    route = "cml"

    def __repr__(self) -> str:
        return (
            f"CmlRun(f={self.f:.6g} Hz, gamma={self.gamma:.6g}, eps={self.coupling:g}, "
            f"{self.geo.n_columns} sites, {self.cycles} cycles, {self.wall_time:.3g} s)"
        )

    @property
    def cycles(self) -> int:
        """Number of recorded cycles."""
        return int(self.strobe.shape[0])

    @property
    def length_unit(self) -> float:
        """Length unit g / omega^2 of the kernels (m)."""
        return self.params.gravity / (TWO_PI * self.f) ** 2

    def strobe_grid(self, fill: float = np.nan) -> np.ndarray:
        """Stroboscopic heights on the grid (cycles, N, N) (m)."""
        return self.geo.to_grid(self.strobe, fill)


def _check_int(name: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise InputError(f"{name}={value!r} is not allowed: an integer >= {low}")
    return int(value)


def run_cml(
    params: Params,
    f: Any,
    gamma: Any,
    *,
    size: int = 48,
    coupling: float = 0.1,
    cycles: int = 300,
    init: str | np.ndarray = "phases",
    k: int | None = None,
    seed: int | None = 1,
    strobe_phase: float = 0.0,
    frames_per_cycle: int = 10,
    phase_cycles: int = 6,
    state: CmlState | None = None,
    neighbours: np.ndarray | None = None,
) -> CmlRun:
    """Run the coupled-map lattice for ``cycles`` drive cycles.

    Parameters
    ----------
    params : Params
        Single-particle parameters (preset, model options, drive terms).
    f : float
        Drive frequency (Hz).
    gamma : float
        Peak acceleration Gamma.
    size : int
        Sites N across the container diameter (the columns of the lattice route).
    coupling : float
        eps in [0, 1] (dimensionless): fraction of the mean impact-time difference to the
        neighbours adopted per cycle.
    cycles : int
        Drive cycles (>= 1).
    init : str or numpy.ndarray
        See :func:`cml_initial_state`.
    k : int, optional
        Phases of ``phases``/``spiral``/``random``; default the attractor period of
        :func:`wetgranular.periodicity` (2 if it has none).
    seed : int, optional
        Random seed.
    strobe_phase : float
        Drive phase of the strobe frames (rad).
    frames_per_cycle : int
        Phase-resolved frames per cycle for the last ``phase_cycles`` cycles.
    phase_cycles : int
        Cycles recorded phase-resolved.
    state : CmlState, optional
        Continue from this state.
    neighbours : numpy.ndarray, optional
        Neighbour table (m, 4) instead of the container's (tests: periodic squares).

    Returns
    -------
    CmlRun
    """
    from ..model.point import check_point

    fv, gv = check_point(f, gamma)
    if not (isinstance(coupling, (int, float)) and 0.0 <= float(coupling) <= 1.0):
        raise InputError(f"coupling={coupling!r} is not allowed: a number in [0, 1]")
    size = _check_int("size", size, 4)
    cycles = _check_int("cycles", cycles, 1)
    frames_per_cycle = _check_int("frames_per_cycle", frames_per_cycle, 1)
    phase_cycles = _check_int("phase_cycles", phase_cycles, 0)
    if gv <= params.n + 1.0:
        raise InputError(
            f"gamma={gv:g} is not allowed here: at most n + 1 = {params.n + 1:g} the particle "
            "never leaves the bottom (no impact state)"
        )
    geo = geometry(size, params.container_radius)
    K = cml_records(params, fv, gv)
    if k is None:
        from ..model.point import periodicity

        k = periodicity(params, fv, gv).attractor_period or 2
    st = (
        state.copy()
        if state is not None
        else cml_initial_state(geo, K, init=init, k=k, seed=seed, strobe_phase=strobe_phase)
    )
    nb = geo.neighbours if neighbours is None else np.ascontiguousarray(neighbours, np.int64)
    if nb.shape != (st.impact.size, 4):
        raise bad_value("neighbours", f"shape {nb.shape}", f"shape {(st.impact.size, 4)}")
    m = st.impact.size
    strobe = np.zeros((cycles, m))
    pc = min(phase_cycles, cycles)
    phases = np.zeros((max(pc * frames_per_cycle, 1), m))
    phase_from = cycles - pc if pc else cycles + 1
    c0 = int(round((st.t - strobe_phase) / TWO_PI))
    t0 = time.perf_counter()
    ck.run_cycles(
        st.wall, st.impact, st.next_wall, st.next_impact, nb, K, float(coupling), st.t,
        cycles, strobe, frames_per_cycle, phases, phase_from, st.codes,
    )  # fmt: skip
    wall_time = time.perf_counter() - t0
    st.t += TWO_PI * cycles
    ell = params.gravity / (TWO_PI * fv) ** 2
    log.info(
        "cml %d sites x %d cycles in %.2f s (%.3g us per site-cycle)",
        m, cycles, wall_time, 1e6 * wall_time / max(1, m * cycles),
    )  # fmt: skip
    return CmlRun(
        geo=geo,
        params=params,
        f=fv,
        gamma=gv,
        coupling=float(coupling),
        strobe=(strobe * ell).astype(np.float32),
        phase_frames=(phases[: pc * frames_per_cycle] * ell).astype(np.float32),
        frames_per_cycle=frames_per_cycle,
        phase_start_cycle=int(cycles - pc),
        state=st,
        wall_time=wall_time,
        info={
            "k_init": int(k),
            "init": init if isinstance(init, str) else "array",
            "seed": seed,
            "start_cycle": c0,
            "unresolved_sites": int(np.count_nonzero(st.codes & ck.CODE_UNRESOLVED)),
            "impact_cap_hits": int(np.count_nonzero(st.codes & ck.CODE_CAP)),
        },
    )
