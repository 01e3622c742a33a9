"""Parameters of the k:1 resonantly forced complex Ginzburg-Landau medium.

The equation (:doc:`/guide/patterns`), in dimensionless amplitude-equation units::

    dA/dt = (mu + i nu) A + (1 + i alpha) lap A - (1 + i beta) |A|^2 A + forcing conj(A)^(k-1)
            + bias exp(i bias_phase)

The last term is the direct resonant forcing of a drive term at f/k (``bias = 0`` by default):
it favours one of the k phase-locked states (for k = 2 a field on the Ising-like walls, so
kinks drift towards the disfavoured phase); see :func:`wetgranular.patterns.link.drive_bias`.

Lengths are in units of the diffusion length ``ell`` and times in units of the slow time
``tau``; :attr:`PatternParams.length_unit` and :attr:`PatternParams.cycle_time` tie them to the
real container (radius 8 cm by default) and to the drive cycle.

Examples
--------
>>> from wetgranular.patterns import PatternParams
>>> p = PatternParams.default(3)
>>> p.k, p.grid_size
(3, 256)
>>> round(p.length_unit * 1e3, 3)  # metres per length unit, times 1000
1.667
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..base.errors import InputError, bad_value

__all__ = ["PatternParams", "SCHEMES", "PRECISIONS", "INITS", "DEFAULTS", "amplitude_bound"]

SCHEMES = ("etdrk4", "etd2")
PRECISIONS = ("double", "single")
INITS = ("random", "vortex")

#: Stability limit of ``dt * rate`` for the explicitly treated part, per scheme (the
#: ETDRK4 limit is close to classical RK4's 2.78 on the negative real axis, the ETD2 one to
#: Adams-Bashforth 2's 1.0); measured on the default media, runs blow up only beyond
#: 1.5-2 times these limits.
STABILITY_LIMIT = {"etdrk4": 2.5, "etd2": 1.0}

#: Per-k defaults: medium coefficients, run length and initial condition.  Chosen so that a
#: container of the original size (R = 8 cm = 48 length units) shows, for k = 2, a standing
#: labyrinth of Ising kinks and, for k = 3, a rotating three-armed spiral (:doc:`/guide/patterns`).
DEFAULTS: dict[int, dict[str, Any]] = {
    1: dict(mu=1.0, nu=0.5, alpha=0.0, beta=0.0, forcing=0.6, init="random", t_end=100.0, dt=0.2),
    2: dict(mu=1.0, nu=1.5, alpha=2.0, beta=0.0, forcing=1.6, init="random", t_end=250.0, dt=0.2),
    3: dict(mu=1.0, nu=0.5, alpha=0.5, beta=0.0, forcing=0.8, init="vortex", t_end=250.0, dt=0.2),
    4: dict(mu=1.0, nu=0.0, alpha=0.0, beta=0.0, forcing=0.5, init="random", t_end=150.0, dt=0.2),
}


def amplitude_bound(mu: float, forcing: float, k: int) -> float:
    """Upper bound of the saturated amplitude ``|A|`` of a uniform state.

    The largest positive root of ``mu R - R^3 + |forcing| R^(k-1) = 0`` (for k = 1 the forcing
    term is the constant ``|forcing|``), i.e. where the growth of ``|A|`` stops for the most
    favourable phase.

    Parameters
    ----------
    mu : float
        Linear growth rate (1/tau).
    forcing : float
        Forcing strength (dimensionless).
    k : int
        Resonance order.

    Returns
    -------
    float
        Bound on ``|A|`` (dimensionless); at least 1e-12.

    Examples
    --------
    >>> from wetgranular.patterns.params import amplitude_bound
    >>> round(amplitude_bound(1.0, 0.0, 2), 6)
    np.float64(1.0)
    >>> round(amplitude_bound(1.0, 1.6, 2), 4)
    np.float64(1.6125)
    """
    g = abs(forcing)
    # coefficients of -R^3 + ... in descending powers
    coeffs = np.zeros(4)
    coeffs[0] = -1.0
    coeffs[2] += mu
    coeffs[3 - (k - 1)] += g
    roots = np.roots(coeffs)
    real = [r.real for r in roots if abs(r.imag) < 1e-9 and r.real > 0]
    return max(real + [1e-12])


@dataclass(frozen=True, kw_only=True)
class PatternParams:
    """Coefficients, geometry, grid and time stepping of one pattern simulation.

    Parameters
    ----------
    k : int
        Resonance order k of the k:1 forcing (1..4).
    mu : float
        Distance from the Hopf bifurcation, linear growth rate (1/tau).
    nu : float
        Detuning of the response frequency from f/k (1/tau).
    alpha : float
        Linear dispersion coefficient (dimensionless).
    beta : float
        Nonlinear frequency shift (dimensionless).
    forcing : float
        Forcing strength gamma of the k:1 term (dimensionless); real forcing > 0 locks A
        to phases 2 pi j / k.
    bias : float
        Magnitude ``|h|`` of the direct resonant forcing h = bias exp(i bias_phase) (1/tau) of a
        drive term at f/k; 0 (default) for a pure-sine drive.
    bias_phase : float
        Phase of h (rad).
    box : float
        Side length L of the square, periodic computational box (ell).
    grid_size : int
        Grid points per side (even, >= 8).
    radius : float or None
        Radius of the circular container (ell) centred in the box; ``None`` is the bare
        periodic box.  Must satisfy ``radius + 3 wall_width < box / 2``.
    wall_width : float
        Width of the smooth wall mask (ell).
    wall_damping : float
        Damping rate c of the medium outside the wall (1/tau); A decays there like exp(-c t).
    dt : float
        Time step (tau).
    t_end : float
        Duration of the run (tau).
    scheme : str
        Time stepper: ``"etdrk4"`` (4th order, default) or ``"etd2"`` (2nd order multistep,
        one nonlinear evaluation per step).
    precision : str
        ``"double"`` (complex128) or ``"single"`` (complex64, about twice as fast).
    init : str
        Initial condition: ``"random"`` (seeded noise of amplitude ``noise``) or ``"vortex"``
        (one phase singularity of winding +1 at the container centre plus noise).
    noise : float
        Amplitude of the random initial noise (dimensionless).
    seed : int
        Seed of the random initial condition.
    cycle_time : float
        Slow time per drive cycle (tau per cycle): the amplitude equation's time step between
        two stroboscopic frames.
    container_radius_m : float
        Real container radius the container maps onto (m), for the length unit.
    workers : int or None
        Threads for scipy.fft (``None``: all cores; -1 also means all cores).

    Examples
    --------
    >>> from wetgranular.base.errors import InputError
    >>> from wetgranular.patterns import PatternParams
    >>> p = PatternParams.default(2)
    >>> p.k, p.forcing, p.grid_size, round(p.dx, 4)
    (2, 1.6, 256, 0.4219)
    >>> q = p.replace(grid_size=128, box=54.0, radius=23.0)
    >>> round(q.dx, 4) == round(p.dx, 4)
    True
    >>> try:
    ...     PatternParams.default(5)
    ... except InputError as err:
    ...     print(err)
    k=5 is not allowed: an integer in 1..4
    """

    k: int = 3
    mu: float = 1.0
    nu: float = 0.0
    alpha: float = 0.0
    beta: float = 0.0
    forcing: float = 0.5
    bias: float = 0.0
    bias_phase: float = 0.0
    box: float = 108.0
    grid_size: int = 256
    radius: float | None = 48.0
    wall_width: float = 1.0
    wall_damping: float = 3.0
    dt: float = 0.25
    t_end: float = 200.0
    scheme: str = "etdrk4"
    precision: str = "double"
    init: str = "random"
    noise: float = 0.1
    seed: int = 0
    cycle_time: float = 0.05
    container_radius_m: float = 0.08
    workers: int | None = None

    def __post_init__(self) -> None:
        def num(name: str, *, positive: bool = False, nonneg: bool = False) -> float:
            value = getattr(self, name)
            try:
                if isinstance(value, bool):
                    raise TypeError
                x = float(value)
            except (TypeError, ValueError):
                raise bad_value(name, value, "a finite number") from None
            if not math.isfinite(x):
                raise bad_value(name, value, "a finite number")
            if positive and x <= 0:
                raise bad_value(name, value, "a number > 0")
            if nonneg and x < 0:
                raise bad_value(name, value, "a number >= 0")
            object.__setattr__(self, name, x)
            return x

        def integer(name: str, low: int, high: int | None = None) -> int:
            value = getattr(self, name)
            try:
                if isinstance(value, bool):
                    raise TypeError
                x = float(value)
                if not math.isfinite(x) or x != int(x):
                    raise TypeError
            except (TypeError, ValueError):
                raise bad_value(name, value, "an integer") from None
            x = int(x)
            if x < low or (high is not None and x > high):
                rng = f"an integer in {low}..{high}" if high is not None else f">= {low}"
                raise bad_value(name, value, rng)
            object.__setattr__(self, name, x)
            return x

        def choice(name: str, options: tuple[str, ...]) -> None:
            value = getattr(self, name)
            if not isinstance(value, str) or value.lower() not in options:
                raise bad_value(name, value, "one of " + ", ".join(options))
            object.__setattr__(self, name, value.lower())

        integer("k", 1, 4)
        for name in ("mu", "nu", "alpha", "beta", "forcing", "bias_phase"):
            num(name)
        num("bias", nonneg=True)
        num("box", positive=True)
        n = integer("grid_size", 8)
        if n % 2:
            raise bad_value("grid_size", n, "an even integer >= 8")
        if self.radius is not None:
            r = num("radius", positive=True)
        num("wall_width", positive=True)
        num("wall_damping", positive=True)
        num("dt", positive=True)
        num("t_end", positive=True)
        choice("scheme", SCHEMES)
        choice("precision", PRECISIONS)
        choice("init", INITS)
        num("noise", nonneg=True)
        integer("seed", 0)
        num("cycle_time", positive=True)
        num("container_radius_m", positive=True)
        if self.workers is not None:
            w = integer("workers", -1)
            if w == 0:
                raise bad_value("workers", w, "a positive integer, -1 or None (all cores)")
        if self.radius is not None and r + 3 * self.wall_width >= self.box / 2:
            raise InputError(
                f"radius={r:g} is not allowed: the container (radius + 3 wall_width = "
                f"{r + 3 * self.wall_width:g}) must fit inside the box (half side "
                f"{self.box / 2:g})"
            )
        if self.k == 4 and abs(self.forcing) >= abs(complex(1.0, self.beta)):
            raise bad_value(
                "forcing",
                self.forcing,
                f"|forcing| < |1 + i beta| = {abs(complex(1.0, self.beta)):.3g} for k = 4 "
                "(stronger 4:1 forcing makes the amplitude blow up)",
            )
        if self.dt > self.t_end:
            raise bad_value("dt", self.dt, f"a number <= t_end={self.t_end:g}")
        limit = self.dt_max
        if self.dt > limit:
            raise bad_value(
                "dt",
                self.dt,
                f"a number <= {limit:.3g} (stability limit of {self.scheme} for these "
                "coefficients)",
            )

    # ------------------------------------------------------------------ constructors
    @classmethod
    def default(cls, k: int, **overrides: Any) -> PatternParams:
        """Return the per-k defaults (see :data:`DEFAULTS`) with ``overrides`` applied.

        Parameters
        ----------
        k : int
            Resonance order (1..4).
        **overrides
            Any field of :class:`PatternParams`; None means "keep the default" (use
            ``radius="none"`` for the bare periodic box).

        Returns
        -------
        PatternParams
            Validated parameters.
        """
        try:
            kk = int(k)
        except (TypeError, ValueError):
            raise bad_value("k", k, "an integer in 1..4") from None
        if isinstance(k, bool) or kk != k or kk not in DEFAULTS:
            raise bad_value("k", k, "an integer in 1..4")
        values = dict(DEFAULTS[kk])
        values.update({key: v for key, v in overrides.items() if v is not None})
        if isinstance(values.get("radius"), str) and values["radius"].lower() == "none":
            values["radius"] = None  # the bare periodic box
        unknown = set(values) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            name = sorted(unknown)[0]
            raise bad_value(name, values[name], "a field of PatternParams")
        return cls(k=kk, **values)

    def replace(self, **changes: Any) -> PatternParams:
        """Return a validated copy with ``changes`` applied."""
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------------ derived
    @property
    def dx(self) -> float:
        """Grid spacing (ell)."""
        return self.box / self.grid_size

    @property
    def n_steps(self) -> int:
        """Number of time steps of the run."""
        return int(round(self.t_end / self.dt))

    @property
    def amplitude(self) -> float:
        """Bound on the saturated amplitude ``|A|`` (dimensionless)."""
        return amplitude_bound(self.mu, self.forcing, self.k)

    @property
    def explicit_rate(self) -> float:
        """Largest rate of the explicitly treated terms (1/tau).

        The larger of the wall damping ``mu + c`` (outside the container) and the Jacobian
        bound ``3 |1 + i beta| R^2 + (k-1) |forcing| R^(k-2)`` of the nonlinear terms at the
        amplitude bound ``R``.
        """
        r = max(self.amplitude, 1.0)
        nonlin = 3 * abs(complex(1.0, self.beta)) * r**2
        if self.k >= 2:
            nonlin += (self.k - 1) * abs(self.forcing) * r ** (self.k - 2)
        wall = abs(complex(self.mu + self.wall_damping, self.nu)) if self.radius else 0.0
        return max(nonlin, wall)

    @property
    def dt_max(self) -> float:
        """Largest time step the chosen scheme takes stably (tau)."""
        return STABILITY_LIMIT[self.scheme] / self.explicit_rate

    @property
    def length_unit(self) -> float:
        """Metres per length unit ell: the container radius maps onto the real radius (m)."""
        ref = self.radius if self.radius is not None else self.box / 2
        return self.container_radius_m / ref

    def to_attrs(self) -> dict[str, Any]:
        """Flat dictionary of all fields (None as the string ``"none"``) for file attrs."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = "none" if v is None else v
        out["length_unit_m"] = self.length_unit
        return out
