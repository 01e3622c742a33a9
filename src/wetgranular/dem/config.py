"""Parameters of a DEM run and the JSON set-up handed to the generated Yade script.

The layer's physical parameters (bead diameter and density, liquid, bridge volume, mass per
area, container height) come from the model's :class:`~wetgranular.model.params.Params`; the
DEM adds
the numerical and contact parameters of :class:`DemConfig`.  :func:`build_spec` turns both
into the flat dictionary (SI units) that :mod:`wetgranular.dem.script` embeds in the script.

Examples
--------
>>> import wetgranular as wg
>>> from wetgranular.dem.config import DemConfig, cell_side
>>> p = wg.preset("A")
>>> round(cell_side(p, 2000, 0.1) * 1e3, 2)  # mm: a patch holding the preset's mass per area
14.94
>>> DemConfig(beads=100).beads
100
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any

import numpy as np

from ..base.errors import InputError, bad_value
from ..model.params import Params

__all__ = [
    "DemConfig",
    "DEM_INFO",
    "Drive",
    "build_spec",
    "cell_side",
    "drive_for",
    "harmonic_engines",
    "model_drive",
]


def _num(unit: str, description: str, default: Any, low: float, high: float | None = None):
    return field(
        default=default,
        metadata={"unit": unit, "description": description, "low": low, "high": high},
    )


@dataclass(frozen=True, kw_only=True)
class DemConfig:
    """Numerical and contact parameters of one DEM run (the physics comes from Params).

    Parameters
    ----------
    beads : int
        Number of beads in the laterally periodic patch (the patch's side follows from the
        preset's mass per area, :func:`cell_side`).
    cycles : float
        Drive cycles simulated after settling.
    threads : int
        OpenMP threads of Yade.
    seed : int
        Seed of the initial random cloud (the run is deterministic for a seed and a thread
        count; OpenMP summation order can differ between thread counts).
    polydispersity : float
        Bead radii uniform in r (1 +- polydispersity); 0.1 is the study's 10 %.
    friction : float
        Coulomb friction coefficient bead-bead and bead-wall (glass: 0.2-0.4).
    restitution : float
        Normal restitution coefficient e_n of a binary collision (ViscElMat ``en``).
    restitution_tangential : float
        Tangential restitution e_t (ViscElMat ``et``).
    contact_time : float
        Duration t_c of a binary collision (s); sets the normal stiffness (ViscElMat ``tc``).
    steps_per_contact : float
        Time steps per contact duration while driven (and pulled); dt <= t_c /
        steps_per_contact.
    settle_steps_per_contact : float
        Time steps per contact duration while the layer settles (stability only, not
        accuracy: the velocities are zeroed at the end); 0: ``steps_per_contact``.
    samples_per_cycle : int
        Trajectory samples per drive cycle.
    patches : int
        Patches per side of the lateral grid of centre-of-mass heights (0: automatic, about
        three bead diameters each).
    cloud_fraction : float
        Volume fraction of the initial random cloud the beads settle from.
    settle_min : float
        Time (s) the initial cloud falls into a layer, with numerical damping.
    settle_max : float
        Longest relaxation after that (s), without numerical damping, until the bottom
        carries the layer's weight within 10 % and every bead is slower than
        ``settle_vtol``.
    settle_vtol : float
        Speed tolerance of the relaxation (m/s).
    settle_damping : float
        Cundall numerical damping of the fall only (0 afterwards: it would carry part of the
        weight of a creeping cohesive packing).
    verlet : float
        Verlet distance of the collider in bead radii.
    pull_ramp : float
        Pull-off: time (s) over which the effective pull grows by one g (quasi-static: >> the
        layer's elastic and bridge time scales).
    """

    beads: int = _num("", "beads in the periodic patch", 2000, 8)
    cycles: float = _num("", "drive cycles after settling", 40.0, 0.5, 10000)
    threads: int = _num("", "OpenMP threads of Yade", 2, 1, 256)
    seed: int = _num("", "seed of the initial cloud", 1, 0)
    polydispersity: float = _num("", "bead radius spread r(1 +- p)", 0.1, 0.0, 0.5)
    friction: float = _num("", "Coulomb friction coefficient", 0.3, 0.0, 10.0)
    restitution: float = _num("", "normal restitution coefficient e_n", 0.5, 0.0, 1.0)
    restitution_tangential: float = _num("", "tangential restitution e_t", 0.5, 0.0, 1.0)
    contact_time: float = _num("s", "binary contact duration t_c", 2e-4, 0.0)
    steps_per_contact: float = _num("", "time steps per contact duration", 8.0, 5.0)
    settle_steps_per_contact: float = _num(
        "", "time steps per contact duration while settling (0: steps_per_contact)", 6.0, 0.0
    )
    samples_per_cycle: int = _num("", "trajectory samples per drive cycle", 100, 10, 10000)
    patches: int = _num("", "lateral patches per side (0 automatic)", 0, 0, 64)
    cloud_fraction: float = _num("", "volume fraction of the initial cloud", 0.3, 0.01, 0.5)
    settle_min: float = _num("s", "damped fall of the initial cloud", 0.05, 0.0)
    settle_max: float = _num("s", "longest undamped relaxation", 0.15, 0.0)
    settle_vtol: float = _num("m/s", "settling speed tolerance", 5e-3, 0.0)
    settle_damping: float = _num("", "numerical damping while settling", 0.5, 0.0, 0.99)
    verlet: float = _num("", "collider Verlet distance in radii", 0.3, 0.0, 10.0)
    pull_ramp: float = _num("s", "pull-off time per g of pull", 0.01, 0.0)

    def __post_init__(self) -> None:
        for fl in fields(self):
            meta = fl.metadata
            value = getattr(self, fl.name)
            integer = fl.type in ("int", int)
            try:
                if isinstance(value, bool):
                    raise TypeError
                x = float(value)
            except (TypeError, ValueError):
                raise bad_value(fl.name, value, "a number") from None
            if not math.isfinite(x):
                raise bad_value(fl.name, value, "a finite number")
            if integer and x != int(x):
                raise bad_value(fl.name, value, "an integer")
            low, high = meta["low"], meta["high"]
            if x < low or (high is not None and x > high):
                rng = f">= {low:g}" + (f" and <= {high:g}" if high is not None else "")
                raise bad_value(fl.name, value, f"a number {rng} ({meta['unit'] or '1'})")
            object.__setattr__(self, fl.name, int(x) if integer else x)
        if self.contact_time <= 0:
            raise bad_value("contact_time", self.contact_time, "a duration > 0 s")
        if 0 < self.settle_steps_per_contact < 5:
            raise bad_value(
                "settle_steps_per_contact", self.settle_steps_per_contact, "0 or a number >= 5"
            )
        if self.pull_ramp <= 0:
            raise bad_value("pull_ramp", self.pull_ramp, "a duration > 0 s")

    def to_dict(self) -> dict[str, Any]:
        """Plain dictionary of the parameters."""
        return asdict(self)


#: Unit and description of every DemConfig field (drives the docs and the CLI help).
DEM_INFO = {fl.name: dict(fl.metadata) for fl in fields(DemConfig)}


@dataclass(frozen=True)
class Drive:
    """Vertical container motion z(phi) = z0 [sin(phi) + sum_j r_j sin(q_j phi + phi_j)].

    Attributes
    ----------
    f : float
        Fundamental frequency (Hz).
    gamma : float
        Peak ``|z''|`` / g over a period (what an accelerometer reads).
    z0 : float
        Amplitude of the fundamental (m).
    terms : tuple of (float, float, float)
        Extra terms (r_j, q_j, phi_j): relative amplitude, multiple of f (q_j > 0, e.g. 0.5
        for f/2), phase (rad).
    """

    f: float
    gamma: float
    z0: float
    terms: tuple[tuple[float, float, float], ...] = ()

    def all_terms(self) -> list[tuple[float, float, float]]:
        """(amplitude m, multiple, phase rad) of every term, the fundamental first."""
        return [(self.z0, 1.0, 0.0)] + [(self.z0 * r, q, p) for r, q, p in self.terms]

    def period_cycles(self) -> int:
        """Fundamental cycles after which the drive repeats (1 for a sine)."""
        k = 1
        for _, q, _ in self.terms:
            frac = _rational(q)
            k = math.lcm(k, frac[1])
        return k

    def z(self, phi: np.ndarray) -> np.ndarray:
        """Position (m) at drive phase ``phi`` (rad, of the fundamental)."""
        phi = np.asarray(phi, dtype=float)
        return sum(a * np.sin(q * phi + p) for a, q, p in self.all_terms())

    def acc(self, phi: np.ndarray) -> np.ndarray:
        """Acceleration z'' (m/s^2) at drive phase ``phi``."""
        w = 2.0 * math.pi * self.f
        phi = np.asarray(phi, dtype=float)
        return sum(-a * (q * w) ** 2 * np.sin(q * phi + p) for a, q, p in self.all_terms())

    def vel(self, phi: np.ndarray) -> np.ndarray:
        """Velocity z' (m/s) at drive phase ``phi``."""
        w = 2.0 * math.pi * self.f
        phi = np.asarray(phi, dtype=float)
        return sum(a * q * w * np.cos(q * phi + p) for a, q, p in self.all_terms())

    def start_phase(self) -> float:
        """Phase (rad) of the highest point of the drive: velocity zero, the run starts there."""
        phi = np.linspace(0.0, 2.0 * math.pi * self.period_cycles(), 20001)
        return float(phi[int(np.argmax(self.z(phi)))])


def _rational(q: float) -> tuple[int, int]:
    from fractions import Fraction

    fr = Fraction(q).limit_denominator(12)
    if abs(float(fr) - q) > 1e-9:
        raise bad_value("drive term multiple", q, "a ratio of integers with denominator <= 12")
    return fr.numerator, fr.denominator


def drive_for(f: float, gamma: float, terms: Any = (), *, gravity: float = 9.81) -> Drive:
    """The drive of peak acceleration ``gamma`` g at frequency ``f`` with extra ``terms``.

    Parameters
    ----------
    f : float
        Fundamental frequency (Hz, > 0).
    gamma : float
        Peak ``|z''|`` / g (> 0).
    terms : sequence of (r, q, phi)
        Extra Fourier terms (see :class:`Drive`); empty for the pure sine z0 sin(w t).
    gravity : float
        g (m/s^2) of Gamma.

    Returns
    -------
    Drive
    """
    from ..model.point import check_point

    fv, gv = check_point(f, gamma)
    if gv <= 0:
        raise bad_value("gamma", gamma, "a number > 0 for a DEM run")
    clean = []
    for t in terms:
        try:
            r, q, p = (float(x) for x in t)
        except (TypeError, ValueError):
            raise bad_value("term", t, "three numbers r,q,phi") from None
        if not all(math.isfinite(x) for x in (r, q, p)) or q <= 0:
            raise bad_value("term", t, "finite r, q > 0 and phi")
        _rational(q)
        clean.append((r, q, p))
    unit = Drive(fv, 1.0, 1.0, tuple(clean))
    phi = np.linspace(0.0, 2.0 * math.pi * unit.period_cycles(), 20001)
    peak = float(np.max(np.abs(unit.acc(phi))))
    z0 = gv * gravity / peak
    return Drive(fv, gv, z0, tuple(clean))


def harmonic_engines(terms: list, f: float, start_phase: float, dt: float) -> list[list[float]]:
    """``HarmonicMotionEngine`` (A, f, fi) of each drive term, for a drive starting at t = 0.

    Yade's engine sets the velocity -A w sin(w t + fi) at the start of a step, and the
    integrator moves the wall by that velocity times dt.  The term A sin(q phi + p) of
    z(phi), phi = phi_s + 2 pi f t, has the velocity A q w cos(q phi + p) =
    -A q w sin(q w t + q phi_s + p - pi/2); evaluating it half a step later (+ q w dt/2)
    makes the integrated position exact to second order in dt.  The script subtracts
    q w t_0 for a drive that starts at simulation time t_0.

    Parameters
    ----------
    terms : list of (amplitude m, multiple q, phase rad)
    f : float
        Fundamental frequency (Hz).
    start_phase : float
        Drive phase at t = 0 (rad).
    dt : float
        Time step (s).

    Returns
    -------
    list of [A, f_q, fi]
    """
    out = []
    for a, q, p in terms:
        wq = 2.0 * math.pi * f * q
        out.append([a, f * q, q * start_phase + p - 0.5 * math.pi + 0.5 * wq * dt])
    return out


def model_drive(params: Params, f: float, gamma: float) -> Drive:
    """The model's drive of ``params`` (its ``drive`` terms q:r:phi) at (f, Gamma).

    Parameters
    ----------
    params : Params
        Parameter set; ``params.drive_terms`` holds (q, r, phi) per extra term (none: a sine).
    f : float
        Fundamental frequency (Hz).
    gamma : float
        Peak acceleration over a drive period, in g (the model's Gamma).

    Returns
    -------
    Drive
    """
    terms = [(float(r), float(q), float(ph)) for q, r, ph in getattr(params, "drive_terms", ())]
    return drive_for(f, gamma, [t for t in terms if t[0] != 0.0], gravity=params.gravity)


def cell_side(params: Params, beads: int, polydispersity: float) -> float:
    """Side (m) of the square periodic cell holding ``beads`` at the preset's mass per area.

    The mean bead volume of radii uniform in r (1 +- p) is V_p (1 + p^2).
    """
    mass_per_area = params.mass / (math.pi * params.container_radius**2)
    bead_mass = params.bead_density * params.bead_volume * (1.0 + polydispersity**2)
    return math.sqrt(beads * bead_mass / mass_per_area)


def build_spec(
    params: Params,
    config: DemConfig,
    *,
    mode: str,
    out: str,
    yade_libdir: str,
    drive: Drive | None = None,
    pull_gmax: float | None = None,
) -> dict[str, Any]:
    """The flat JSON set-up of one run (SI units), embedded in the generated script.

    Parameters
    ----------
    params : Params
        Physics of the layer (bead size and density, liquid, V_b, mass per area, H).
    config : DemConfig
        Numerical and contact parameters.
    mode : {'shake', 'pulloff'}
        A driven run, or the quasi-static pull-off.
    out : str
        Path of the ``.npz`` trajectory the script writes.
    yade_libdir : str
        Yade's Python library directory (from :func:`wetgranular.dem.runner.find_yade`).
    drive : Drive, optional
        Required for ``shake``.
    pull_gmax : float, optional
        Pull-off stops when the effective pull exceeds this (m/s^2); default 3 (n + 1) g.

    Returns
    -------
    dict
    """
    if mode not in ("shake", "pulloff"):
        raise bad_value("mode", mode, "'shake' or 'pulloff'")
    if mode == "shake" and drive is None:
        raise InputError("drive is required for a shaken DEM run")
    g = params.gravity
    d = params.bead_diameter
    side = cell_side(params, config.beads, config.polydispersity)
    if side < 3.0 * d:
        raise bad_value(
            "beads", config.beads, f"enough for a cell of >= 3 bead diameters (got {side / d:.2f})"
        )
    dt_max = config.contact_time / config.steps_per_contact
    if mode == "shake":
        period = 1.0 / drive.f
        every = max(1, math.ceil(period / (config.samples_per_cycle * dt_max)))
        dt = period / (config.samples_per_cycle * every)
        terms = [list(t) for t in drive.all_terms()]
        f = drive.f
        start = drive.start_phase()
    else:
        dt = min(dt_max, config.pull_ramp / 400.0)
        every = max(1, int(config.pull_ramp / 100.0 / dt))
        terms, f, start = [], 0.0, 0.0
    gmax = pull_gmax if pull_gmax is not None else 3.0 * (params.n + 1.0) * g
    patches = config.patches or max(1, int(round(side / (3.0 * d))))
    if side / patches < d:
        raise bad_value("patches", config.patches, f"<= {int(side / d)} (one bead per patch)")
    return {
        "mode": mode,
        "out": str(out),
        "yade_libdir": str(yade_libdir),
        "seed": int(config.seed),
        "beads": int(config.beads),
        "d": d,
        "poly": config.polydispersity,
        "rho": params.bead_density,
        "sigma": params.surface_tension,
        "theta_deg": math.degrees(params.contact_angle),
        "Vb": params.V_b,
        "capillar_type": "Willett_analytic",
        "tc": config.contact_time,
        "en": config.restitution,
        "et": config.restitution_tangential,
        "friction": config.friction,
        "gravity": g,
        "cell_side": side,
        "H": params.container_height,
        "f": f,
        "gamma": drive.gamma if mode == "shake" else 0.0,
        "terms": terms,
        "engines": harmonic_engines(terms, f, start, dt),
        "start_phase": start,
        "cycles": config.cycles,
        "steps_per_cycle": config.samples_per_cycle * every if mode == "shake" else 0,
        "sample_every": every,
        "dt": dt,
        "settle_dt": config.contact_time / config.settle_steps_per_contact
        if config.settle_steps_per_contact
        else dt,
        "patches": patches,
        "cloud_fraction": config.cloud_fraction,
        "settle_min": config.settle_min,
        "settle_max": config.settle_max,
        "settle_vtol": config.settle_vtol,
        "settle_damping": config.settle_damping,
        "settle_chunk": 200,
        "verlet": config.verlet,
        "pull_jerk": g / config.pull_ramp,
        "pull_gmax": gmax,
        "pull_gap": params.s_c,
        "pull_max_steps": int(math.ceil((gmax + g) / (g / config.pull_ramp) / dt)) + 1,
    }
