"""Analysis of k:1 patterns: locked states, domains, kinks, spiral tips and their rotation.

Conventions: fields are complex arrays ``a[iy, ix]`` on the cell-centred grid of
:func:`wetgranular.patterns.container.coordinates`; positions are ``(x, y)`` in length units
ell; times in tau.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from .container import coordinates, inside
from .params import PatternParams

__all__ = [
    "uniform_states",
    "locked_phase_offset",
    "label_domains",
    "front_mask",
    "front_length",
    "front_normal_velocity",
    "phase_singularities",
    "TipTracker",
    "PatternAnalyzer",
]

log = logging.getLogger(__name__)


def uniform_states(p: PatternParams, *, t_end: float = 200.0) -> np.ndarray:
    """Stable spatially uniform (phase-locked) states of the k:1 medium.

    Integrates the ODE ``dA/dt = (mu + i nu) A - (1 + i beta)|A|^2 A + forcing conj(A)^(k-1)``
    from 4k starting points on a circle of radius 0.1 and keeps the distinct end points.

    Parameters
    ----------
    p : PatternParams
        Coefficients (k, mu, nu, beta, forcing).
    t_end : float
        Integration time (tau).

    Returns
    -------
    numpy.ndarray
        Complex amplitudes of the locked states sorted by phase in [0, 2 pi); empty when no
        stable fixed point is reached (unlocked oscillation).

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns import PatternParams
    >>> from wetgranular.patterns.analysis import uniform_states
    >>> states = uniform_states(PatternParams.default(2))
    >>> len(states)
    2
    >>> np.round(np.abs(states), 3).tolist() == [round(float(abs(states[0])), 3)] * 2
    True
    """

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        a = complex(y[0], y[1])
        da = (
            complex(p.mu, p.nu) * a
            - complex(1, p.beta) * abs(a) ** 2 * a
            + p.forcing * np.conj(a) ** (p.k - 1)
        )
        return np.array([da.real, da.imag])

    found: list[complex] = []
    for phi in 2 * np.pi * (np.arange(4 * p.k) + 0.5) / (4 * p.k):
        sol = solve_ivp(
            rhs, (0, t_end), [0.1 * np.cos(phi), 0.1 * np.sin(phi)], rtol=1e-10, atol=1e-12
        )
        a = complex(sol.y[0, -1], sol.y[1, -1])
        if np.linalg.norm(rhs(0, sol.y[:, -1])) > 1e-6:
            continue
        if all(abs(a - b) > 1e-4 for b in found):
            found.append(a)
    out = np.array(found, dtype=complex)
    return out[np.argsort(np.mod(np.angle(out), 2 * np.pi))]


def locked_phase_offset(a: np.ndarray, k: int, mask: np.ndarray | None = None) -> float:
    """Return the common phase offset phi0 of the k locked states in ``a`` (rad).

    The locked states sit at ``phi0 + 2 pi j / k``; their k-th powers coincide, so
    ``phi0 = arg(sum A^k) / k`` (weighted by ``|A|^k``), folded into ``(-pi/k, pi/k]``.

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns.analysis import locked_phase_offset
    >>> a = np.exp(1j * (0.3 + np.pi * np.array([0, 1, 0, 1])))
    >>> round(locked_phase_offset(a, 2), 6)
    0.3
    """
    vals = a[mask] if mask is not None else a.ravel()
    s = np.sum(vals.astype(complex) ** k)
    if s == 0:
        return 0.0
    return float(np.angle(s) / k)


def label_domains(
    a: np.ndarray, k: int, *, mask: np.ndarray | None = None, phase0: float | None = None
) -> np.ndarray:
    """Label every point with the phase-locked state it is closest to.

    Parameters
    ----------
    a : numpy.ndarray
        Complex field.
    k : int
        Resonance order.
    mask : numpy.ndarray of bool, optional
        Points to label (inside the container); others get -1.
    phase0 : float, optional
        Phase offset of the locked states (rad); default :func:`locked_phase_offset`.

    Returns
    -------
    numpy.ndarray
        Integer labels 0..k-1 (state j has phase ``phase0 + 2 pi j / k``), -1 outside.

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns.analysis import label_domains
    >>> a = np.array([[1.0, 1.0, -1.0, -1.0]], dtype=complex)
    >>> label_domains(a, 2, phase0=0.0).tolist()
    [[0, 0, 1, 1]]
    """
    if phase0 is None:
        phase0 = locked_phase_offset(a, k, mask)
    lab = np.mod(np.rint((np.angle(a) - phase0) * k / (2 * np.pi)), k).astype(np.int64)
    if mask is not None:
        lab[~mask] = -1
    return lab


def _neighbour_pairs(labels: np.ndarray, periodic: bool):
    """Yield (here, there) label arrays for the +x and +y neighbours."""
    for axis in (0, 1):
        if periodic:
            yield labels, np.roll(labels, -1, axis=axis)
        else:
            sl_a = [slice(None), slice(None)]
            sl_b = [slice(None), slice(None)]
            sl_a[axis] = slice(None, -1)
            sl_b[axis] = slice(1, None)
            yield labels[tuple(sl_a)], labels[tuple(sl_b)]


def front_mask(labels: np.ndarray, *, periodic: bool = False) -> np.ndarray:
    """Points with a 4-neighbour of another (valid) label: the kink lines, one point thick.

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns.analysis import front_mask
    >>> labels = np.array([[0, 0, 1, 1], [0, 0, 1, 1]])
    >>> front_mask(labels).astype(int).tolist()
    [[0, 1, 1, 0], [0, 1, 1, 0]]
    """
    out = np.zeros(labels.shape, dtype=bool)
    for axis in (0, 1):
        for shift in (-1, 1):
            other = np.roll(labels, shift, axis=axis)
            diff = (labels >= 0) & (other >= 0) & (other != labels)
            if not periodic:
                edge = [slice(None), slice(None)]
                edge[axis] = slice(0, 1) if shift == 1 else slice(-1, None)
                diff[tuple(edge)] = False
            out |= diff
    return out


def front_length(labels: np.ndarray, dx: float, *, periodic: bool = False) -> float:
    """Total length of the kink lines (ell).

    Counts grid edges between different valid labels; the count of a straight line at a
    random angle exceeds its length by 4/pi on average, which is divided out.

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns.analysis import front_length
    >>> labels = np.zeros((16, 16), int)
    >>> labels[:, 8:] = 1
    >>> round(front_length(labels, dx=0.5), 3)
    6.283
    """
    edges = 0
    for here, there in _neighbour_pairs(labels, periodic):
        edges += int(np.count_nonzero((here >= 0) & (there >= 0) & (here != there)))
    return edges * dx * math.pi / 4


def front_normal_velocity(
    a0: np.ndarray,
    a1: np.ndarray,
    dt: float,
    k: int,
    dx: float,
    *,
    mask: np.ndarray | None = None,
    phase0: float | None = None,
) -> np.ndarray:
    """Compute the normal velocity of the kinks between two snapshots (ell/tau).

    For a front point in domain j next to domain j', the level-set function
    ``u = Re(A conj(e_j - e_j'))`` (``e_j = exp(i(phi0 + 2 pi j / k))``) is positive in j,
    negative in j' and zero on the front; its normal velocity, positive when domain j'
    invades j, is ``v_n = -u_t / |grad u|`` at the midpoint of the two snapshots.

    Parameters
    ----------
    a0, a1 : numpy.ndarray
        Complex fields at times t and t + dt.
    dt : float
        Time between the snapshots (tau).
    k : int
        Resonance order.
    dx : float
        Grid spacing (ell).
    mask : numpy.ndarray of bool, optional
        Points to analyse.
    phase0 : float, optional
        Phase offset of the locked states (rad).

    Returns
    -------
    numpy.ndarray
        ``v_n`` on the front points of the midpoint field, NaN elsewhere.

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns.analysis import front_normal_velocity
    >>> x = np.arange(64) * 0.25
    >>> a0 = np.tile(np.tanh(x - 6.0), (8, 1)).astype(complex)
    >>> a1 = np.tile(np.tanh(x - 6.5), (8, 1)).astype(complex)
    >>> v = front_normal_velocity(a0, a1, 1.0, 2, 0.25, phase0=0.0)
    >>> round(float(np.nanmedian(np.abs(v))), 2)
    0.44
    """
    mid = 0.5 * (a0 + a1)
    if phase0 is None:
        phase0 = locked_phase_offset(mid, k, mask)
    lab = label_domains(mid, k, mask=mask, phase0=phase0)
    periodic = mask is None
    fm = front_mask(lab, periodic=periodic)
    # the neighbouring label across the front (first differing 4-neighbour)
    other = np.full(lab.shape, -1)
    for axis in (0, 1):
        for shift in (-1, 1):
            nb = np.roll(lab, shift, axis=axis)
            take = fm & (other < 0) & (nb >= 0) & (nb != lab)
            other[take] = nb[take]
    e = np.exp(1j * (phase0 + 2 * np.pi * np.arange(k) / k))
    here = np.where(lab >= 0, lab, 0)
    there = np.where(other >= 0, other, 0)
    w = np.conj(e[here] - e[there])
    u0 = np.real(a0 * w)
    u1 = np.real(a1 * w)
    # gradient of u with w fixed per point: the field gradient projected on w
    ay, ax = np.gradient(mid, dx)
    gx = np.real(ax * w)
    gy = np.real(ay * w)
    grad = np.hypot(gx, gy)
    out = np.full(lab.shape, np.nan)
    ok = fm & (other >= 0) & (grad > 1e-12)
    out[ok] = -(u1[ok] - u0[ok]) / dt / grad[ok]
    return out


def phase_singularities(
    a: np.ndarray,
    *,
    mask: np.ndarray | None = None,
    min_area: float = 0.3,
) -> tuple[np.ndarray, np.ndarray]:
    """Phase singularities (spiral tips) from the winding of arg A around grid plaquettes.

    The phase differences along the four edges of each plaquette are wrapped into
    (-pi, pi] and summed; a sum of +-2 pi marks a tip of charge +-1.  A plaquette across an
    Ising kink (A changes sign through zero while staying nearly real) has edge jumps near pi
    whose wrap is decided by noise; such plaquettes are recognised because their four corner
    values span almost no area in the complex plane, and are not counted: the polygon area of
    the corner values must exceed ``min_area`` times the largest squared corner modulus.
    For a locally linear zero ``A ~ (x - x0) + i eps (y - y0)`` the ratio is about
    ``eps / 2`` or more: isotropic vortices (spiral cores) give 0.5 to 2, while the near-real
    crossings of Ising kinks and the strongly anisotropic zeros along slightly twisted 2:1
    kinks (measured: all below 0.3 on the default k = 2 labyrinth) are rejected.

    Parameters
    ----------
    a : numpy.ndarray
        Complex field ``a[iy, ix]``.
    mask : numpy.ndarray of bool, optional
        Points allowed as plaquette corners (all four must be in the mask); ``None`` treats
        the grid as periodic.
    min_area : float
        Smallest accepted normalised area of the corner polygon (dimensionless).

    Returns
    -------
    ij : numpy.ndarray
        Float array (m, 2) of plaquette centres in grid index units ``(ix + 1/2, iy + 1/2)``.
    charge : numpy.ndarray
        Integer array (m,) of winding numbers (+1 counter-clockwise in x-y).

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns.analysis import phase_singularities
    >>> from wetgranular.patterns.container import coordinates
    >>> x1, y1 = coordinates(20.0, 32)
    >>> x, y = np.meshgrid(x1, y1, indexing="xy")
    >>> r = np.hypot(x, y)
    >>> a = np.tanh(r / 2) * np.exp(1j * np.arctan2(y, x))
    >>> ij, charge = phase_singularities(a, mask=r < 8.0)
    >>> ij.tolist(), charge.tolist()
    ([[15.5, 15.5]], [1])
    """
    z00 = a
    z10 = np.roll(a, -1, axis=1)  # x + 1
    z11 = np.roll(z10, -1, axis=0)  # x + 1, y + 1
    z01 = np.roll(a, -1, axis=0)  # y + 1
    loop = [z00, z10, z11, z01]
    total = np.zeros(a.shape)
    area = np.zeros(a.shape)
    for i in range(4):
        za, zb = loop[i], loop[(i + 1) % 4]
        total += np.angle(zb * np.conj(za))  # wrapped phase difference
        area += np.imag(np.conj(za) * zb)
    area = 0.5 * np.abs(area)
    big = np.maximum.reduce([np.abs(z) ** 2 for z in loop])
    ok = area > min_area * np.maximum(big, 1e-300)
    if mask is not None:
        m = mask & np.roll(mask, -1, 1) & np.roll(mask, -1, 0)
        m &= np.roll(np.roll(mask, -1, 0), -1, 1)
        m[-1, :] = False
        m[:, -1] = False
        ok &= m
    wind = np.rint(total / (2 * math.pi)).astype(np.int64)
    sel = ok & (wind != 0)
    iy, ix = np.nonzero(sel)
    ij = np.column_stack([ix + 0.5, iy + 0.5]).astype(float)
    return ij, wind[sel]


def _bilinear(a: np.ndarray, fx: np.ndarray, fy: np.ndarray) -> np.ndarray:
    """Periodic bilinear interpolation of ``a[iy, ix]`` at fractional indices (fx, fy)."""
    ny, nx = a.shape
    x0 = np.floor(fx).astype(int)
    y0 = np.floor(fy).astype(int)
    tx = fx - x0
    ty = fy - y0
    x0 %= nx
    y0 %= ny
    x1 = (x0 + 1) % nx
    y1 = (y0 + 1) % ny
    return (
        a[y0, x0] * (1 - tx) * (1 - ty)
        + a[y0, x1] * tx * (1 - ty)
        + a[y1, x0] * (1 - tx) * ty
        + a[y1, x1] * tx * ty
    )


@dataclass
class _Track:
    charge: int
    times: list[float] = field(default_factory=list)
    xs: list[float] = field(default_factory=list)
    ys: list[float] = field(default_factory=list)
    ring_phase: np.ndarray | None = None
    ring_centre: tuple[float, float] = (0.0, 0.0)
    omegas: list[tuple[float, float]] = field(default_factory=list)  # (t, omega)
    alive: bool = True


class TipTracker:
    """Track phase singularities between snapshots and measure each spiral's rotation.

    Tips are linked to the nearest tip of equal charge of the previous snapshot within
    ``max_link``.  The rotation is measured on a ring of radius ``ring_radius`` around each
    tip: for a pattern rotating rigidly at angular frequency Omega around a tip of winding W,
    the ring average of d(arg A)/dt is ``-Omega W``, so ``Omega = -<d arg A / dt> / W`` (the
    ring is kept fixed between two snapshots and then re-centred on the tip).

    Parameters
    ----------
    box : float
        Box side (ell).
    n : int
        Grid points per side.
    ring_radius : float
        Ring radius (ell).
    max_link : float
        Largest tip displacement between two snapshots (ell).
    ring_points : int
        Points on the ring.

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns.analysis import TipTracker
    >>> from wetgranular.patterns.container import coordinates
    >>> x, y = np.meshgrid(*coordinates(20.0, 32), indexing="xy")
    >>> tracker = TipTracker(20.0, 32)
    >>> for t in (0.0, 1.0, 2.0):
    ...     th = 0.5 * t
    ...     a = np.tanh(np.hypot(x, y) / 2) * np.exp(1j * (np.arctan2(y, x) - th))
    ...     _ = tracker.update(t, a, np.hypot(x, y) < 8.0)
    ...
    >>> [(tr["charge"], len(tr["t"])) for tr in tracker.trajectories()]
    [(1, 3)]
    """

    def __init__(
        self,
        box: float,
        n: int,
        *,
        ring_radius: float = 2.5,
        max_link: float = 3.0,
        ring_points: int = 32,
    ):
        self.box = box
        self.n = n
        self.dx = box / n
        self.ring_radius = ring_radius
        self.max_link = max_link
        self._theta = 2 * np.pi * np.arange(ring_points) / ring_points
        self.tracks: list[_Track] = []
        self._t_last: float | None = None

    def _ring(self, a: np.ndarray, centre: tuple[float, float]) -> np.ndarray:
        x, y = coordinates(self.box, self.n)
        px = centre[0] + self.ring_radius * np.cos(self._theta)
        py = centre[1] + self.ring_radius * np.sin(self._theta)
        fx = (px - x[0]) / self.dx
        fy = (py - y[0]) / self.dx
        return np.angle(_bilinear(a, fx, fy))

    def update(self, t: float, a: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
        """Add the snapshot ``a`` at time ``t``; return the tips found as (m, 3) x, y, charge."""
        ij, charge = phase_singularities(a, mask=mask)
        x0 = coordinates(self.box, self.n)[0][0]
        # plaquette centre between cells ix and ix + 1: x[ix] + dx / 2
        pos = x0 + ij * self.dx if len(ij) else np.zeros((0, 2))
        alive = [tr for tr in self.tracks if tr.alive]
        used = np.zeros(len(pos), dtype=bool)
        dt = None if self._t_last is None else t - self._t_last
        for tr in alive:
            best, dbest = -1, self.max_link
            for i in range(len(pos)):
                if used[i] or charge[i] != tr.charge:
                    continue
                d = math.hypot(pos[i, 0] - tr.xs[-1], pos[i, 1] - tr.ys[-1])
                if d <= dbest:
                    best, dbest = i, d
            if best < 0:
                tr.alive = False
                continue
            used[best] = True
            if dt and tr.ring_phase is not None:
                new = self._ring(a, tr.ring_centre)
                dphi = np.angle(np.exp(1j * (new - tr.ring_phase)))
                tr.omegas.append((t, -float(np.mean(dphi)) / dt / tr.charge))
            tr.times.append(t)
            tr.xs.append(float(pos[best, 0]))
            tr.ys.append(float(pos[best, 1]))
            tr.ring_centre = (tr.xs[-1], tr.ys[-1])
            tr.ring_phase = self._ring(a, tr.ring_centre)
        for i in np.nonzero(~used)[0]:
            tr = _Track(charge=int(charge[i]))
            tr.times.append(t)
            tr.xs.append(float(pos[i, 0]))
            tr.ys.append(float(pos[i, 1]))
            tr.ring_centre = (tr.xs[-1], tr.ys[-1])
            tr.ring_phase = self._ring(a, tr.ring_centre)
            self.tracks.append(tr)
        self._t_last = t
        return np.column_stack([pos, charge]) if len(pos) else np.zeros((0, 3))

    def trajectories(self) -> list[dict[str, np.ndarray | int]]:
        """All tracks as dicts with ``charge``, ``t``, ``x``, ``y`` arrays and ``alive``."""
        return [
            dict(
                charge=tr.charge,
                t=np.array(tr.times),
                x=np.array(tr.xs),
                y=np.array(tr.ys),
                alive=tr.alive,
            )
            for tr in self.tracks
        ]

    def rotation_frequencies(self, *, t_from: float = -np.inf) -> list[float]:
        """Rotation frequency (1/tau, positive counter-clockwise) of each tip still alive.

        The mean of the ring estimates of Omega / (2 pi) after ``t_from``; NaN if none.
        """
        out = []
        for tr in self.tracks:
            if not tr.alive:
                continue
            vals = [w for (tt, w) in tr.omegas if tt >= t_from]
            out.append(float(np.mean(vals) / (2 * np.pi)) if vals else float("nan"))
        return out


class PatternAnalyzer:
    """Accumulate the on-the-fly analysis of a run: tips, rotation and front speed.

    Parameters
    ----------
    p : PatternParams
        Parameters of the run.
    wall_margin : float
        Points closer than this to the wall are left out (ell).

    Examples
    --------
    >>> from wetgranular.patterns import PatternParams
    >>> from wetgranular.patterns.analysis import PatternAnalyzer
    >>> from wetgranular.patterns.solver import Solver
    >>> p = PatternParams.default(3, grid_size=64, box=27.0, radius=10.0, t_end=4.0, seed=1)
    >>> solver, analyzer = Solver(p), PatternAnalyzer(p)
    >>> for t in (1.0, 2.0):
    ...     solver.run(t)
    ...     analyzer.update(t, solver.field)
    ...
    >>> s = analyzer.summary()
    >>> s["k"], s["n_tips"]
    (3, 1)
    """

    def __init__(self, p: PatternParams, *, wall_margin: float = 3.0):
        self.p = p
        self.mask = None if p.radius is None else inside(p.box, p.grid_size, p.radius, wall_margin)
        self.tracker = TipTracker(p.box, p.grid_size)
        self.times: list[float] = []
        self.n_tips: list[int] = []
        self.front_speed: list[tuple[float, float]] = []
        self.front_len: list[float] = []
        self._prev: tuple[float, np.ndarray] | None = None

    def update(self, t: float, a: np.ndarray) -> None:
        """Analyse the snapshot ``a`` at time ``t`` (tau)."""
        a = np.asarray(a, dtype=complex)
        tips = self.tracker.update(t, a, self.mask)
        self.times.append(t)
        self.n_tips.append(len(tips))
        lab = label_domains(a, self.p.k, mask=self.mask)
        self.front_len.append(front_length(lab, self.p.dx, periodic=self.mask is None))
        if self._prev is not None and self.p.k >= 2:
            t0, a0 = self._prev
            v = front_normal_velocity(a0, a, t - t0, self.p.k, self.p.dx, mask=self.mask)
            vals = np.abs(v[np.isfinite(v)])
            if vals.size:
                self.front_speed.append((t, float(np.mean(vals))))
        self._prev = (t, a)

    def summary(self) -> dict[str, object]:
        """Summary of the run (averages over the second half of it).

        Returns
        -------
        dict
            ``k``; ``n_tips`` at the end; ``rotation_frequency`` (1/tau, signed, + counter-
            clockwise; the median over the spirals alive at the end, None without tips);
            ``rotation_frequencies`` per spiral; ``rotation_period`` (tau);
            ``mean_front_speed`` (ell/tau); ``front_length`` (ell) at the end.
        """
        t_half = self.times[-1] / 2 if self.times else 0.0
        freqs = [f for f in self.tracker.rotation_frequencies(t_from=t_half) if math.isfinite(f)]
        rot = float(np.median(freqs)) if freqs else float("nan")
        speeds = [s for (t, s) in self.front_speed if t >= t_half]
        return {
            "k": self.p.k,
            "n_tips": int(self.n_tips[-1]) if self.n_tips else 0,
            "rotation_frequency": rot,
            "rotation_frequencies": freqs,
            "rotation_period": 1 / abs(rot) if math.isfinite(rot) and rot != 0 else float("nan"),
            "mean_front_speed": float(np.mean(speeds)) if speeds else float("nan"),
            "front_length": self.front_len[-1] if self.front_len else float("nan"),
        }
