"""Slow, readable SciPy implementation of the bouncing model: the oracle for tests.

An independent implementation of the model (:doc:`/guide/model`), written for clarity, not
speed.  The rupture phase is integrated with :func:`scipy.integrate.solve_ivp` (DOP853,
``rtol = 1e-11`` or the parameter's ``rupture_rtol`` if smaller, terminal events), impacts are
located with :func:`scipy.optimize.brentq` on brackets found by dense sampling of the flight
(2000 samples per period) with a provably safe refinement of every sampled interval that comes
close to the wall, so grazing impacts are never missed.

Dimensionless form
------------------
Phase ``tau = omega t`` (rad, ``omega = 2 pi f``), lengths in units of ``g / omega^2``:

- container (bottom) position ``Gamma sin(tau)``, its velocity ``Gamma cos(tau)``, its
  acceleration ``-Gamma sin(tau)``; gravity is 1; the lid is at ``Ltil = L omega^2 / g`` above
  the bottom;
- bottom detachment window ``Gamma sin(tau) >= n + 1`` (container acceleration ``<= a_b``);
  lid release window ``Gamma sin(tau) <= 1 - n`` (container acceleration ``>= a_l``);
- rupture: gap ``s`` to the wall, ``s'' = -1 + Gamma sin(tau) - n phi(s)`` from the bottom and
  ``s'' = 1 - Gamma sin(tau) - n phi(s)`` from the lid, ``phi(s) = 1/(1 + 2.1 S + 10 S^2)``,
  ``S = (s g / omega^2 / 2) sqrt(r / V_b)``, until ``s = s_c omega^2 / g`` (flight) or
  ``s = 0`` again (failed rupture: the particle sticks to that wall).

Restitution (:doc:`/guide/model`, "Restitution")
--------------------------------------------------
With a coefficient of restitution e > 0 at a wall the gap rate reverses to -e times its value
at an impact there.  The rebound is followed event by event: a free flight (no bridge force
after separation) or a rupture that starts with the rebound's gap rate.  The chatter that
follows is resolved bounce by bounce, each one a root of the flight gap on a window scaled to
the bounce (or a terminal event of the rupture), until the rest of the geometric series
would last less than :data:`CHATTER_TAIL` rad; only that tail is summed (2 w / (g_eff (1 - e))
with the effective gravity g_eff at its start), then the particle rests on the wall.  The
kernel sums whole series of up to 1e-2 rad in closed form (:mod:`wetgranular.core.impact`);
this explicit integration is its check.

Classification (``state``): ``no_detachment``, ``sticking`` (stuck back on the bottom within
``cycle_cap`` cycles; ``stick_period`` integer), ``periodic`` (a non-sticking periodic orbit of
the impact map; ``attractor_period``), ``chaotic`` (nothing of the above within the cap).  See
:func:`reference_periodicity` for the exact rules.

Examples
--------
>>> import wetgranular as wg
>>> p = wg.preset("A", rupture="instant", container_height=100.0)
>>> reference_periodicity(p, 60.0, 10.0)["stick_period"]
3
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

from .formulae import willett_force_factor

__all__ = ["reference_periodicity", "reference_events", "Event"]

log = logging.getLogger(__name__)

TWO_PI = 2.0 * math.pi
BOTTOM, LID = "bottom", "lid"

#: Samples per vibration period used to bracket impacts during a flight.
SAMPLES_PER_PERIOD = 2000
#: Largest impact-map period (in impacts) looked for by the recurrence detection.
MAX_ORBIT_IMPACTS = 32
#: Number of impacts used for the finite-time Lyapunov exponent of a chaotic point.
LYAPUNOV_IMPACTS = 128
#: Phase perturbation (rad) of the finite-difference derivative of the impact map.
LYAPUNOV_STEP = 1e-7
#: Absolute tolerance of the rupture integration (dimensionless gap).
RUPTURE_ATOL = 1e-14
#: Largest relative tolerance of the rupture integration.
RUPTURE_RTOL = 1e-11
#: Remaining chatter duration (rad) below which the geometric series of bounces is summed.
CHATTER_TAIL = 1e-5
#: Explicit bounces followed at most in one chatter (then the point is an error).
MAX_BOUNCES = 100_000

#: An event of the motion: (kind, tau, z, v) with tau the absolute dimensionless phase and z, v
#: the particle's dimensionless lab-frame position and velocity.
Event = tuple[str, float, float, float]


def _x_minus_sin_series(x):
    """``x - sin(x)`` by its Taylor series for |x| < 0.1 (no cancellation); a float or an array."""
    x2 = x * x
    return x * x2 / 6.0 * (1 - x2 / 20 * (1 - x2 / 42 * (1 - x2 / 72 * (1 - x2 / 110))))


@dataclass(frozen=True)
class _Departure:
    """Result of a rupture: flight start (``failed=False``) or failed rupture."""

    failed: bool
    tau: float
    #: gap to the departure wall and its rate (particle moving away is positive); for a
    #: failed rupture the gap rate at re-contact (<= 0)
    s: float = 0.0
    u: float = 0.0


class _Model:
    """The dimensionless bouncing model at one point (f, Gamma)."""

    def __init__(self, params: Any, f: float, gamma: float) -> None:
        from .record import peak_factor

        omega = TWO_PI * f
        unit = params.gravity / omega**2  # length unit g / omega^2 (m)
        self.G = float(gamma)
        self.f = float(f)
        self.n = float(params.n)
        self.Ltil = params.L / unit
        self.sctil = params.s_c / unit
        self.unit = unit
        self.r = params.bead_diameter / 2.0
        self.V_b = params.V_b
        self.bridged = params.rupture == "willett" and self.n > 0.0
        e_b, e_l = params.restitutions
        self.e = {BOTTOM: float(e_b), LID: float(e_l)}
        self.rtol = min(RUPTURE_RTOL, float(params.rupture_rtol))
        self.cycle_cap = int(params.cycle_cap)
        self.recurrence_tol = float(params.recurrence_tol)
        # the drive: z = A [sin(tau) + sum r sin(q tau + phi)], Gamma = peak |z''|
        self.terms = [(float(q), r, ph) for q, r, ph in params.drive_terms if r > 0.0]
        self.sine = not self.terms
        self.A = self.G / peak_factor(params)
        self.P = TWO_PI * (1 if self.sine else params.drive_period)  # drive period (rad)
        if self.sine:
            self.detaches = self.G > self.n + 1.0
            if self.detaches:
                self.tau_d = math.asin((self.n + 1.0) / self.G)  # bottom window start
                self.tau_l = math.pi - math.asin((1.0 - self.n) / self.G)  # lid window start
        else:
            self.starts = {w: self._window_starts(w) for w in (BOTTOM, LID)}
            self.detaches = bool(self.starts[BOTTOM]) or self.in_window(BOTTOM, 0.0)
            if self.detaches:
                self.tau_d = 0.0 if self.in_window(BOTTOM, 0.0) else self.starts[BOTTOM][0]

    # ------------------------------------------------------------------ walls (the drive)
    def _series(self, tau: float, power: int, trig) -> float:
        """Sum over the terms (fundamental first) of r q^power trig(q tau + phi)."""
        total = trig(tau)
        for q, r, ph in self.terms:
            total += r * q**power * trig(q * tau + ph)
        return total

    def wall_z(self, wall: str, tau: float) -> float:
        """Position of a wall (dimensionless)."""
        z = self.G * math.sin(tau) if self.sine else self.A * self._series(tau, 0, math.sin)
        return z + (self.Ltil if wall == LID else 0.0)

    def wall_v(self, tau: float) -> float:
        """Velocity of the walls (dimensionless)."""
        return self.G * math.cos(tau) if self.sine else self.A * self._series(tau, 1, math.cos)

    def wall_a(self, tau: float) -> float:
        """Acceleration of the walls z'' (units of g)."""
        return -self.G * math.sin(tau) if self.sine else -self.A * self._series(tau, 2, math.sin)

    def _wall_a_many(self, tau: np.ndarray) -> np.ndarray:
        """:meth:`wall_a` on an array of phases (the same sum, with numpy)."""
        if self.sine:
            return -self.G * np.sin(tau)
        total = np.sin(tau)
        for q, r, ph in self.terms:
            total = total + r * q**2 * np.sin(q * tau + ph)
        return -self.A * total

    def in_window(self, wall: str, tau: float) -> bool:
        """Whether the particle on ``wall`` at phase ``tau`` leaves it at once."""
        a = -self.wall_a(tau)
        return a >= self.n + 1.0 if wall == BOTTOM else a <= 1.0 - self.n

    def _window_starts(self, wall: str) -> list[float]:
        """Phases in [0, P) where a release window of ``wall`` begins (dense sampling, brentq)."""
        m = 8192 * int(round(self.P / TWO_PI))
        tau = np.linspace(0.0, self.P, m + 1)
        c = self.n + 1.0 if wall == BOTTOM else 1.0 - self.n

        def excess(t: float) -> float:  # >= 0 inside the window
            a = -self.wall_a(t)
            return a - c if wall == BOTTOM else c - a

        a = -self._wall_a_many(tau)  # the samples at once; brentq refines with excess()
        e = a - c if wall == BOTTOM else c - a
        up = np.flatnonzero((e[:-1] < 0.0) & (e[1:] >= 0.0))  # e[i] < 0 <= e[i + 1]
        return [brentq(excess, tau[i], tau[i + 1], xtol=1e-14) for i in up]

    def next_window_start(self, wall: str, tau: float) -> float:
        """First start of the wall's release window strictly after ``tau``."""
        if self.sine:
            start = self.tau_d if wall == BOTTOM else self.tau_l
            t = start + TWO_PI * math.ceil((tau - start) / TWO_PI)
            return t + TWO_PI if t <= tau else t
        base = self.P * math.floor(tau / self.P)
        for rep in range(3):
            for st in self.starts[wall]:
                if base + rep * self.P + st > tau:
                    return base + rep * self.P + st
        raise RuntimeError(f"the {wall} has no release window")

    # ------------------------------------------------------------------ rupture
    def phi(self, s: float) -> float:
        """Willett force factor of the bridges at gap ``s`` (dimensionless)."""
        return willett_force_factor(max(s, 0.0) * self.unit, self.V_b, self.r)

    def rupture(self, wall: str, tau0: float, u0: float = 0.0) -> _Departure:
        """Integrate the rupture from ``wall`` starting at ``tau0`` with zero gap and rate ``u0``.

        ``u0`` > 0 after a rebound (restitution); a failed rupture then carries the gap rate
        at re-contact.
        """
        if not self.bridged:
            return _Departure(False, tau0, 0.0, u0)
        sign = 1.0 if wall == BOTTOM else -1.0
        n, sctil = self.n, self.sctil

        def rhs(t: float, y: np.ndarray) -> list[float]:
            return [y[1], sign * (-1.0 - self.wall_a(t)) - n * self.phi(y[0])]

        def reached(t: float, y: np.ndarray) -> float:
            return y[0] - sctil

        def closed(t: float, y: np.ndarray) -> float:
            return y[0]

        reached.terminal, reached.direction = True, 1.0
        closed.terminal, closed.direction = True, -1.0

        t, y = tau0, np.array([0.0, u0])
        # a rebound's excursion may be short: the first step resolves it
        first = None
        if u0 > 0.0:
            g0 = abs(sign * (1.0 + self.wall_a(tau0)) + n) + 1.0
            first = max(1e-13, 0.05 * u0 / g0)
        for _ in range(100):
            sol = solve_ivp(
                rhs,
                (t, t + TWO_PI),
                y,
                method="DOP853",
                rtol=self.rtol,
                atol=RUPTURE_ATOL,
                events=(reached, closed),
                first_step=first,
            )
            first = None
            if sol.t_events[0].size:
                return _Departure(
                    False, float(sol.t_events[0][0]), sctil, float(sol.y_events[0][0][1])
                )
            if sol.t_events[1].size:
                return _Departure(
                    True, float(sol.t_events[1][0]), 0.0, min(0.0, float(sol.y_events[1][0][1]))
                )
            t, y = sol.t[-1], sol.y[:, -1]
        raise RuntimeError(f"rupture from the {wall} at tau={tau0!r} did not end in 100 cycles")

    # ------------------------------------------------------------------ flight
    def _gaps(self, wall: str, dep: _Departure):
        """Gap functions g(dt) to bottom and lid for a flight starting at ``dep``.

        Written relative to the walls' motion at the start so that a gap that starts at zero
        is computed without cancellation: with ``D(dt) = Gamma sin(tau0 + dt) - Gamma sin(tau0)
        - Gamma cos(tau0) dt`` the bottom gap is ``b0 + bv dt - dt^2/2 - D`` and the lid gap
        ``l0 + lv dt + dt^2/2 + D``.
        """
        tau0 = dep.tau
        if wall == BOTTOM:
            b0, bv, l0, lv = dep.s, dep.u, self.Ltil - dep.s, -dep.u
        else:
            b0, bv, l0, lv = self.Ltil - dep.s, -dep.u, dep.s, dep.u
        # each term a sin(q tau + phi) of the drive, as (amplitude, q, phase at launch)
        if self.sine:
            parts = [(self.G, 1.0, tau0)]
        else:
            parts = [(self.A, 1.0, tau0)] + [
                (self.A * r, q, q * tau0 + ph) for q, r, ph in self.terms
            ]

        def drive_at(dt: float) -> float:
            """:func:`drive` at one offset, in scalar arithmetic (the root finders' calls)."""
            total = 0.0
            for amp, q, th0 in parts:
                x = q * dt
                s0, c0 = math.sin(th0), math.cos(th0)
                x_minus_sin = _x_minus_sin_series(x) if abs(x) < 0.1 else x - math.sin(x)
                total = total - amp * c0 * x_minus_sin - 2.0 * amp * s0 * math.sin(x / 2.0) ** 2
            return total

        def drive(dt):
            if isinstance(dt, float):
                return drive_at(dt)
            dt = np.asarray(dt, dtype=float)
            total = np.zeros_like(dt)
            for amp, q, th0 in parts:
                x = q * dt
                s0, c0 = math.sin(th0), math.cos(th0)
                small = np.abs(x) < 0.1
                series = _x_minus_sin_series(np.where(small, x, 0.0))
                x_minus_sin = np.where(small, series, x - np.sin(x))
                total = total - amp * c0 * x_minus_sin - 2.0 * amp * s0 * np.sin(x / 2.0) ** 2
            return total

        def bottom_gap(dt):
            return b0 + bv * dt - dt * dt / 2.0 - drive(dt)

        def lid_gap(dt):
            return l0 + lv * dt + dt * dt / 2.0 + drive(dt)

        return bottom_gap, lid_gap

    def _first_root(self, gap, a: float, b: float) -> float | None:
        """First root of ``gap`` in ``(a, b]`` given ``gap(a) >= 0``; None if it stays >= 0.

        Over one sampling interval the gap is close to a parabola (|gap''| <= Gamma + 1), so
        its minimum is located with a bounded scalar minimisation and the first root lies
        between ``a`` and that minimum.
        """
        ga, gb = float(gap(a)), float(gap(b))
        res = minimize_scalar(
            lambda t: float(gap(t)), bounds=(a, b), method="bounded", options={"xatol": 1e-14}
        )
        tmin, gmin = (float(res.x), float(res.fun)) if res.fun < gb else (b, gb)
        if gmin >= 0.0:
            return None
        lo = a
        if ga <= 0.0:  # the flight starts on this wall: step past the positive excursion
            res = minimize_scalar(
                lambda t: -float(gap(t)),
                bounds=(a, tmin),
                method="bounded",
                options={"xatol": 1e-14},
            )
            lo = float(res.x)
            if gap(lo) <= 0.0:
                return a
        return brentq(lambda t: float(gap(t)), lo, tmin, xtol=1e-15, rtol=4 * np.finfo(float).eps)

    def _first_crossing(self, gap, dts: np.ndarray, tol: float) -> float | None:
        """First root of ``gap`` on the sampled range ``dts`` (sample values checked)."""
        g = gap(dts)
        g[0] = max(g[0], 0.0)
        negative = np.flatnonzero(g[1:] < 0.0)
        last = negative[0] if negative.size else len(dts) - 2  # last interval to examine
        # an interval whose ends are both >= tol cannot contain a root (|gap''| bound)
        near = np.flatnonzero(np.minimum(g[:-1], g[1:])[: last + 1] < tol)
        for i in near:
            root = self._first_root(gap, dts[i], dts[i + 1])
            if root is not None:
                return root
        return None

    def flight(self, wall: str, dep: _Departure) -> tuple[str, float]:
        """Fly from a departure and return the wall and absolute phase of the first impact."""
        bottom_gap, lid_gap = self._gaps(wall, dep)
        if dep.s == 0.0 and dep.u > 0.0:
            # a rebound from the wall: first a window scaled to the bounce, 2 u / g_eff
            g_eff = self.pressing(wall, dep.tau, bridges=False)
            span = TWO_PI if g_eff <= 0.0 else min(TWO_PI, 8.0 * dep.u / g_eff)
            dts = np.linspace(0.0, span, SAMPLES_PER_PERIOD + 1)
            hs = span / SAMPLES_PER_PERIOD
            tol_s = 1.5 * (self.G + 1.0) * hs * hs / 8.0
            hits = []
            for w, gap in ((BOTTOM, bottom_gap), (LID, lid_gap)):
                root = self._first_crossing(gap, dts, tol_s)
                if root is not None:
                    hits.append((root, w))
            if hits:
                dt, w = min(hits)
                return w, dep.tau + dt
        h = TWO_PI / SAMPLES_PER_PERIOD
        tol = 1.5 * (self.G + 1.0) * h * h / 8.0 + 1e-12
        for k in range(100_000):
            dts = np.linspace(k * TWO_PI, (k + 1) * TWO_PI, SAMPLES_PER_PERIOD + 1)
            hits = []
            for w, gap in ((BOTTOM, bottom_gap), (LID, lid_gap)):
                root = self._first_crossing(gap, dts, tol)
                if root is not None:
                    hits.append((root, w))
            if hits:
                dt, w = min(hits)
                return w, dep.tau + dt
        raise RuntimeError("flight did not end")  # pragma: no cover - gravity always wins

    def pressing(self, wall: str, tau: float, *, bridges: bool) -> float:
        """Effective gravity pushing the particle onto ``wall`` (units of g), > 0 if pressed.

        ``1 + z''`` at the bottom, ``-(1 + z'')`` at the lid, plus n (the bridge force at
        contact) when ``bridges`` act after separation.
        """
        g = (1.0 + self.wall_a(tau)) * (1.0 if wall == BOTTOM else -1.0)
        return g + (self.n if bridges else 0.0)

    def _impact(self, wall: str, tau: float, v_before: float) -> tuple[Event, float]:
        """The impact event (lab velocity after it) and the rebound speed w (0: inelastic)."""
        vw = self.wall_v(tau)
        sgn = 1.0 if wall == BOTTOM else -1.0
        approach = sgn * (v_before - vw)  # gap rate, < 0 approaching
        w = -self.e[wall] * approach if (self.e[wall] > 0.0 and approach < 0.0) else 0.0
        return ("impact_" + wall, tau, self.wall_z(wall, tau), vw + sgn * w), w

    # ------------------------------------------------------------------ the motion
    def walk(
        self, wall: str, tau: float, *, after_impact: bool, w: float = 0.0
    ) -> Iterator[Event]:
        """Generate the events of the motion, forever, from the particle on ``wall`` at ``tau``.

        ``after_impact=False`` starts a rupture from ``wall`` at ``tau`` at once (the initial
        departure); ``after_impact=True`` applies the impact rule first: with a rebound speed
        ``w`` > 0 (restitution) the rebound, else leave at once inside the release window or
        stick until the next window start.
        """
        sgn = {BOTTOM: 1.0, LID: -1.0}
        if not after_impact:
            state: tuple = ("rupture", tau, 0.0)
        elif w > 0.0:
            state = ("rebound", tau, w)
        else:
            state = ("rest", tau)
        bounces = 0
        while True:
            kind = state[0]
            if kind == "rest":  # on the wall at rest relative to it
                t = state[1]
                if self.in_window(wall, t):
                    state = ("rupture", t, 0.0)
                else:
                    yield ("stick_" + wall, t, self.wall_z(wall, t), self.wall_v(t))
                    state = ("rupture", self.next_window_start(wall, t), 0.0)
            elif kind == "rupture":
                t, u0 = state[1], state[2]
                if u0 == 0.0:
                    yield ("rupture_" + wall, t, self.wall_z(wall, t), self.wall_v(t))
                else:  # the rebound of an impact, with bridges
                    yield (
                        "rupture_" + wall,
                        t,
                        self.wall_z(wall, t),
                        self.wall_v(t) + sgn[wall] * u0,
                    )
                dep = self.rupture(wall, t, u0)
                if dep.failed:
                    z, v = self.wall_z(wall, dep.tau), self.wall_v(dep.tau)
                    if self.e[wall] > 0.0 and dep.u < 0.0:  # back with a gap rate: an impact
                        event, w = self._impact(wall, dep.tau, v + sgn[wall] * dep.u)
                        yield event
                        state = ("rebound", dep.tau, w) if w > 0.0 else ("rest", dep.tau)
                        continue
                    yield ("fail_" + wall, dep.tau, z, v)
                    yield ("stick_" + wall, dep.tau, z, v)
                    state = ("rupture", self.next_window_start(wall, dep.tau), 0.0)
                    continue
                z0 = self.wall_z(wall, dep.tau) + sgn[wall] * dep.s
                v0 = self.wall_v(dep.tau) + sgn[wall] * dep.u
                if u0 == 0.0 or self.bridged:
                    yield ("flight", dep.tau, z0, v0)
                state = ("fly", dep, v0)
            elif kind == "fly":
                dep, v0 = state[1], state[2]
                wall, tau_i = self.flight(wall, dep)
                event, w = self._impact(wall, tau_i, v0 - (tau_i - dep.tau))
                yield event
                state = ("rebound", tau_i, w) if w > 0.0 else ("rest", tau_i)
            else:  # rebound: follow the bounce, or sum the chatter's tail
                t, w = state[1], state[2]
                e = self.e[wall]
                g = self.pressing(wall, t, bridges=self.bridged)
                if g > 0.0 and 2.0 * w / (g * (1.0 - e)) < CHATTER_TAIL:
                    t_end = t + 2.0 * w / (g * (1.0 - e))
                    yield ("chatter_" + wall, t_end, self.wall_z(wall, t_end), self.wall_v(t_end))
                    bounces = 0
                    state = ("rest", t_end)
                    continue
                bounces += 1
                if bounces > MAX_BOUNCES:
                    raise RuntimeError(f"more than {MAX_BOUNCES} bounces at tau={t!r}")
                if self.bridged:
                    state = ("rupture", t, w)
                else:
                    v0 = self.wall_v(t) + sgn[wall] * w
                    yield ("flight", t, self.wall_z(wall, t), v0)
                    state = ("fly", _Departure(False, t, 0.0, w), v0)

    def next_impact(self, wall: str, tau: float) -> tuple[str, float] | None:
        """Impact map: next impact after an impact on ``wall`` at ``tau``; None if it sticks."""
        for kind, t, _, _ in self.walk(wall, tau, after_impact=True):
            if kind.startswith("stick"):
                return None
            if kind.startswith("impact"):
                return kind[len("impact_") :], t
        raise AssertionError("unreachable")  # pragma: no cover

    def next_impact_rest(self, wall: str, tau: float, v: float) -> tuple[str, float, float] | None:
        """The impact map with restitution: (wall, tau, v) after the next impact.

        From the particle on ``wall`` at ``tau`` with lab velocity ``v`` just after an
        impact; None if it sticks or chatters in between.
        """
        w = max(0.0, (v - self.wall_v(tau)) * (1.0 if wall == BOTTOM else -1.0))
        for kind, t, _, vv in self.walk(wall, tau, after_impact=True, w=w):
            if kind.startswith(("stick", "chatter")):
                return None
            if kind.startswith("impact"):
                return kind[len("impact_") :], t, vv
        raise AssertionError("unreachable")  # pragma: no cover


def _phase(tau: float, period: float = TWO_PI) -> float:
    return tau % period


def _circular_distance(a: np.ndarray, b: np.ndarray, period: float = TWO_PI) -> np.ndarray:
    d = np.abs(a - b) % period
    return np.minimum(d, period - d)


def _orbit_period(
    walls: list[str], taus: list[float], tol: float, period: float = TWO_PI
) -> int | None:
    """Smallest impact-map period p <= 32 recurring over the last max(3p, 8) impacts.

    Phases are compared modulo the drive period ``period`` (rad).
    """
    w = np.array([x == LID for x in walls])
    ph = np.array([_phase(t, period) for t in taus])
    N = len(walls)
    for p in range(1, MAX_ORBIT_IMPACTS + 1):
        R = max(3 * p, 8)
        if N < R + p:
            return None
        j = np.arange(N - R, N)
        if np.all(w[j] == w[j - p]) and np.all(_circular_distance(ph[j], ph[j - p], period) < tol):
            return _minimal_period(w, ph, p, tol, period)
    return None


def _minimal_period(
    w: np.ndarray, ph: np.ndarray, p: int, tol: float, period: float = TWO_PI
) -> int:
    """The smallest divisor d of the recurring period p (impacts) that is a period too.

    d counts if the orbit recurs at lag d within ``tol`` over the last p impacts, or if its
    lag-d differences (largest over each of the last three blocks of p impacts) shrink
    geometrically to zero: Aitken's extrapolation of the three block values is below 1 % of
    the last one (which implies that the ratios e1/e0 and e2/e1 of the block values agree
    within 1 %).  (A stable orbit of period d with a negative
    multiplier approaches it from alternating sides, so lag 2d recurs first.)
    """
    N = len(w)
    for d in range(1, p):
        if p % d or N < 3 * p + d + 1:
            continue
        blocks = []
        for b in range(3):  # b = 0 is the most recent block
            j = np.arange(N - (b + 1) * p, N - b * p)
            if not np.all(w[j] == w[j - d]):
                break
            blocks.append(float(np.max(_circular_distance(ph[j], ph[j - d], period))))
        if len(blocks) < 3:
            continue
        e2, e1, e0 = blocks
        if e2 < tol:
            return d
        if not (e0 > e1 > e2) or e2 - 2 * e1 + e0 <= 0:
            continue
        # the limit below 1 % of e2 implies consistent ratios: |e2/e1 - e1/e0| < 0.01 e2/e1
        limit = e2 - (e2 - e1) ** 2 / (e2 - 2 * e1 + e0)
        if abs(limit) < 0.01 * e2:
            return d
    return p


def _lyapunov(model: _Model, walls: list[str], taus: list[float], m: int) -> float | None:
    """Finite-time Lyapunov exponent (per cycle) over the last ``m`` impact-map steps."""
    m = min(m, len(walls) - 1)
    if m < 1:
        return None
    total = 0.0
    for i in range(len(walls) - 1 - m, len(walls) - 1):
        nxt = model.next_impact(walls[i], taus[i] + LYAPUNOV_STEP)
        if nxt is None:  # sticks on a wall: the map is locally constant
            return None
        deriv = (nxt[1] - taus[i + 1]) / LYAPUNOV_STEP
        if deriv == 0.0:
            return None
        total += math.log(abs(deriv))
    cycles = (taus[-1] - taus[-1 - m]) / TWO_PI
    return total / cycles


def _lyapunov_rest(
    model: _Model, walls: list[str], taus: list[float], vels: list[float], m: int, periodic: bool
) -> float | None:
    """Lyapunov exponent (per cycle) of the 2-D impact map (tau, v) with restitution.

    The product of the forward-difference Jacobians of the last ``m`` steps: for a periodic
    orbit the log of its largest abs(eigenvalue) (the multiplier of the cycle), else of its
    largest singular value; None when a perturbed step sticks or chatters.
    """
    m = min(m, len(walls) - 1)
    if m < 1:
        return None
    M = np.eye(2)
    scale = 0.0
    h = LYAPUNOV_STEP
    for i in range(len(walls) - 1 - m, len(walls) - 1):
        base = (taus[i + 1], vels[i + 1])
        J = np.empty((2, 2))
        for col, (dt, dv) in enumerate(((h, 0.0), (0.0, h))):
            nxt = model.next_impact_rest(walls[i], taus[i] + dt, vels[i] + dv)
            if nxt is None or nxt[0] != walls[i + 1]:
                return None
            J[0, col] = (nxt[1] - base[0]) / h
            J[1, col] = (nxt[2] - base[1]) / h
        M = J @ M
        c = float(np.max(np.abs(M)))
        if c == 0.0:
            return None
        scale += math.log(c)
        M = M / c
    if periodic:
        top = float(np.max(np.abs(np.linalg.eigvals(M))))
    else:
        top = float(np.linalg.svd(M, compute_uv=False)[0])
    if top == 0.0:
        return None
    return (scale + math.log(top)) / ((taus[-1] - taus[-1 - m]) / TWO_PI)


def _check_point(f: float, gamma: float) -> tuple[float, float]:
    """The drive ranges of :data:`wetgranular.model.params.DRIVE_RANGES`, as for the kernel."""
    from ..base.errors import to_number
    from .params import DRIVE_RANGES

    return (
        to_number("f", f, **DRIVE_RANGES["f"]),
        to_number("gamma", gamma, **DRIVE_RANGES["gamma"]),
    )


def reference_periodicity(params: Any, f: float, gamma: float) -> dict[str, Any]:
    """Classify the motion at one point (f, Gamma) of the bouncing model (:doc:`/guide/model`).

    The particle starts on the bottom at the departure phase ``asin((n+1)/Gamma)`` of cycle 0
    and ruptures from there at once.

    The labels are read off the events of the closing period (:doc:`/guide/model`, "Labels
    read off the orbit's events"):

    - ``Gamma <= n + 1``, or a release phase after sticking to the bottom repeats with no
      flight since its first occurrence (the bridges never break from any release phase the
      motion reaches; a first rupture that fails re-sticks and tries the next window):
      ``no_detachment`` -- unless, on a drive with several bottom windows per period, the
      rupture from rest at another window start reaches s_c: the label is then the one
      from rest at the first such start (phase order) whose orbit is not held on the
      bottom again.
    - It becomes stuck on the bottom (impact outside the detachment window, or a failed rupture)
      at a phase less than ``cycle_cap`` cycles after the first departure: ``sticking``, with
      ``stick_period = attractor_period`` = the whole number of cycles between the first
      departure and the next one; ``lid_contact`` = the excursion hit the lid; ``lyapunov``
      None (a superstable orbit).
    - Otherwise, after each impact, the smallest p <= 32 (in impacts) such that each of the
      last ``max(3p, 8)`` impacts is on the same wall as, and within ``recurrence_tol``
      (circular phase distance, rad) of, the impact p before it: ``periodic`` with
      ``attractor_period = round((tau_j - tau_{j-p}) / 2 pi)``, ``lid_contact`` = a lid impact
      among the last p, ``lyapunov`` over the last p impact-map steps.
      p is the minimal period: a divisor d of p whose lag-d differences are within the
      tolerance or shrink geometrically to zero is reported instead (:func:`_minimal_period`).
    - It becomes stuck on the lid and a release from the lid repeats the phase (mod the drive
      period) of an earlier release from the lid: ``periodic`` and superstable, with
      ``attractor_period`` = the whole cycles between the two releases, ``lid_contact`` True,
      ``lyapunov`` None.  A periodic orbit (closed by a lid release or by impacts) whose
      period holds a bottom stick is ``sticking`` with ``stick_period = attractor_period``.
    - Nothing of the above before ``cycle_cap`` cycles: ``chaotic`` if the Lyapunov exponent
      is positive; ``lid_contact`` = a lid impact among the last 128 impacts, ``lyapunov``
      over the last up to 128 steps (``unresolved`` when no Lyapunov exponent can be
      estimated or it is <= 0: a contracting orbit that has not closed yet).

    The Lyapunov exponent is ``sum log|d tau_{i+1} / d tau_i|`` over the steps divided by the
    number of vibration cycles they span (per cycle), the derivative by a forward difference of
    1e-7 rad; None if a perturbed step sticks to a wall (derivative zero).

    Parameters
    ----------
    params : wetgranular.Params
        Parameter set (uses n, L, s_c, V_b, bead_diameter, gravity, rupture, cycle_cap,
        recurrence_tol, rupture_rtol).
    f : float
        Vibration frequency (Hz), > 0.
    gamma : float
        Dimensionless peak acceleration Gamma, >= 0.

    Returns
    -------
    dict
        Keys ``state`` (str), ``stick_period`` (int or None), ``attractor_period`` (int or
        None), ``lid_contact`` (bool), ``lyapunov`` (float per cycle, or None).

    Examples
    --------
    >>> import wetgranular as wg
    >>> dry = wg.preset("A", surface_tension=0.0, container_height=100.0, rupture="instant")
    >>> out = reference_periodicity(dry, 20.0, 3.4)
    >>> out["state"], out["attractor_period"], out["lid_contact"]
    ('periodic', 1, False)
    """
    f, gamma = _check_point(f, gamma)
    model = _Model(params, f, gamma)
    result = _periodicity_from(model, model.tau_d if model.detaches else None)
    if result["state"] != "no_detachment" or model.sine or len(model.starts[BOTTOM]) < 2:
        return result
    # several bottom windows per period: the first rupture may fail and outlast the next
    # window's start, which the motion from tau_d then never tries.  Try each window start
    # of the period (phase order) from rest; the first that flies and does not end held on
    # the bottom again gives the label.
    for start in model.starts[BOTTOM]:
        if model.rupture(BOTTOM, start).failed:
            continue
        other = _periodicity_from(model, start)
        if other["state"] != "no_detachment":
            return other
    return result


def _periodicity_from(model: _Model, tau_first: float | None) -> dict[str, Any]:
    """:func:`reference_periodicity` from a rupture from rest on the bottom at ``tau_first``.

    ``tau_first`` None: the layer never detaches (no bottom window).
    """
    f, gamma = model.f, model.G
    result: dict[str, Any] = {
        "state": "no_detachment",
        "stick_period": None,
        "attractor_period": None,
        "lid_contact": False,
        "lyapunov": None,
    }
    if tau_first is None:
        return result
    tau_cap = tau_first + TWO_PI * model.cycle_cap
    walls: list[str] = []
    taus: list[float] = []
    vels: list[float] = []  # lab velocities just after the impacts (restitution)
    bouncy = model.e[BOTTOM] > 0.0 or model.e[LID] > 0.0
    releases = [tau_first]  # departures from a stuck state
    lid_releases: list[float] = []  # departures from the lid after sticking there
    flights: list[float] = []  # phases of the flight starts
    bottom_sticks: list[float] = []  # phases of the bottom sticks (landings, failed ruptures)
    for kind, tau, _, vel in model.walk(BOTTOM, tau_first, after_impact=False):
        if kind == "flight":
            flights.append(tau)
        elif kind == "stick_bottom" and tau < tau_cap:
            bottom_sticks.append(tau)
            release = model.next_window_start(BOTTOM, tau)
            # the orbit closes when a release after sticking repeats its phase (mod the drive
            # period): with one window per period (a sine) that is the next release
            earlier = [t for t in releases if _circular_distance(t, release, model.P) < 1e-9]
            if earlier:
                if not any(t >= earlier[0] for t in flights):
                    return result  # no flight from any release phase reached: no detachment
                period = round((release - earlier[0]) / TWO_PI)
                since = [w for w, t in zip(walls, taus, strict=True) if t > earlier[0]]
                result.update(
                    state="sticking",
                    stick_period=period,
                    attractor_period=period,
                    lid_contact=LID in since,
                )
                return result
            releases.append(release)
        elif kind == "stick_lid" and tau < tau_cap:
            # a release after sticking to the lid happens at a window start, a fixed phase:
            # when it repeats, the orbit is closed exactly (superstable); it is 'sticking'
            # when the period also holds a bottom stick
            release = model.next_window_start(LID, tau)
            earlier = [t for t in lid_releases if _circular_distance(t, release, model.P) < 1e-9]
            if earlier and round((release - earlier[0]) / TWO_PI) >= 1:
                period = round((release - earlier[0]) / TWO_PI)
                both = any(t >= earlier[0] for t in bottom_sticks)
                result.update(
                    state="sticking" if both else "periodic",
                    stick_period=period if both else None,
                    attractor_period=period,
                    lid_contact=True,
                )
                return result
            lid_releases.append(release)
        elif kind.startswith("impact"):
            walls.append(kind[len("impact_") :])
            taus.append(tau)
            vels.append(vel)
            p = _orbit_period(walls, taus, model.recurrence_tol, model.P)
            if p is not None:
                period = round((taus[-1] - taus[-1 - p]) / TWO_PI)
                both = any(t >= taus[-1 - p] for t in bottom_sticks)
                if both:
                    lyap = None
                elif bouncy:
                    lyap = _lyapunov_rest(model, walls, taus, vels, p, True)
                else:
                    lyap = _lyapunov(model, walls, taus, p)
                result.update(
                    state="sticking" if both else "periodic",
                    stick_period=period if both else None,
                    attractor_period=period,
                    lid_contact=LID in walls[-1 - p : -1],
                    lyapunov=lyap,
                )
                return result
        if tau >= tau_cap:
            break
    log.debug("f=%g gamma=%g unresolved after %d cycles", f, gamma, model.cycle_cap)
    if bouncy:
        lyap = _lyapunov_rest(model, walls, taus, vels, LYAPUNOV_IMPACTS, False)
    else:
        lyap = _lyapunov(model, walls, taus, LYAPUNOV_IMPACTS)
    result.update(
        state="chaotic" if lyap is not None and lyap > 0.0 else "unresolved",
        lid_contact=LID in walls[-LYAPUNOV_IMPACTS:],
        lyapunov=lyap,
    )
    return result


def reference_events(params: Any, f: float, gamma: float, cycles: float) -> list[Event]:
    """Events of the motion from the first departure until phase ``2 pi cycles``.

    Parameters
    ----------
    params : wetgranular.Params
        Parameter set.
    f : float
        Vibration frequency (Hz), > 0.
    gamma : float
        Dimensionless peak acceleration Gamma, >= 0.
    cycles : float
        Number of vibration cycles from tau = 0 to simulate.

    Returns
    -------
    list of (kind, tau, z, v)
        ``kind`` one of ``rupture_bottom``, ``rupture_lid``, ``flight``, ``impact_bottom``,
        ``impact_lid``, ``stick_bottom``, ``stick_lid``, ``fail_bottom``, ``fail_lid``;
        ``tau`` the absolute dimensionless phase (rad), ``z`` and ``v`` the particle's position
        and velocity in the lab frame in units of g/omega^2 and g/omega.  A ``stick_*`` event
        follows every impact outside the release window and every ``fail_*``; the stick lasts
        until the next ``rupture_*``.  Empty without detachment.

    Examples
    --------
    >>> import wetgranular as wg
    >>> p = wg.preset("A", rupture="instant", container_height=100.0)
    >>> [e[0] for e in reference_events(p, 60.0, 10.0, 3)]
    ['rupture_bottom', 'flight', 'impact_bottom', 'stick_bottom']
    """
    f, gamma = _check_point(f, gamma)
    model = _Model(params, f, gamma)
    if not model.detaches:
        return []
    tau_end = TWO_PI * float(cycles)
    events: list[Event] = []
    for event in model.walk(BOTTOM, model.tau_d, after_impact=False):
        if event[1] > tau_end:
            break
        events.append(event)
    return events
