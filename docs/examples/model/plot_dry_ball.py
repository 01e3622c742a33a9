"""
The dry bouncing ball: a textbook check
=======================================

Without liquid (surface tension 0, so the cohesion number n = 0) and without a lid in reach
(H = 1 m), the model is the completely inelastic bouncing ball on a sinusoidally vibrating
plate (Mehta and Luck, Phys. Rev. Lett. 65, 393, 1990; Luck and Mehta, Phys. Rev. E 48,
3988, 1993). The ball leaves the plate where the plate's deceleration exceeds g, at
sin(phi_d) = 1/Gamma, lands with zero rebound and sticks until the next departure. The flight
lasts T periods with

    T = ceil( sqrt(Gamma^2 - 1) / pi ),

so the locked bands end at Gamma_T = sqrt(1 + (pi T)^2): 3.297 for T = 1, 6.362 for T = 2,
9.478 for T = 3. Just above Gamma_T the ball lands inside the next take-off window (the plate
still accelerates downward faster than g) and leaves again at once: non-sticking orbits and
chaos fill a window above each edge before the next sticking band begins (the band structure
of Mehta and Luck). The model's event-driven kernel must reproduce the upper edges, and the
flight time of each orbit must equal the root of the free-flight parabola meeting the plate.
"""

import math

import matplotlib.pyplot as plt
import numpy as np
from scipy.optimize import brentq

import wetgranular as wg
from wetgranular.model import theory

dry = wg.preset("A", surface_tension=0.0, container_height="1 m", rupture="instant")
print(f"cohesion number n = {dry.n}")

f = 30.0
gamma = np.arange(1.2, 16.0, 0.02)
points = [wg.periodicity(dry, f, g) for g in gamma]
stick = np.array([r.stick_period or 0 for r in points])
state = np.array([r.state for r in points])

# %%
# The model's stick periodicity (red dots: sticking orbits; grey crosses: non-sticking or
# chaotic, drawn at 0) against the closed-form staircase T = ceil(sqrt(Gamma^2 - 1)/pi):

fig, ax = plt.subplots(figsize=(6, 3.5))
ax.step(
    gamma,
    theory.class1_period(gamma, 0.0),
    where="post",
    color="0.7",
    lw=3,
    label="ceil(sqrt(Gamma^2 - 1) / pi)",
)
s = state == "sticking"
ax.plot(gamma[s], stick[s], ".", ms=3, color="C3", label="model: sticking, n = 0, no lid")
ax.plot(gamma[~s], stick[~s], "x", ms=3, color="0.4", label="model: not sticking")
for T in (1, 2, 3, 4):
    ax.axvline(math.sqrt(1 + (math.pi * T) ** 2), color="0.8", lw=0.8, ls=":")
ax.set_xlabel("Gamma")
ax.set_ylabel("stick periodicity T")
ax.legend(loc="upper left", fontsize=8)
fig.tight_layout()

# %%
# The upper band edges, probed 1e-6 below and above Gamma_T:

print(" T  Gamma_T     below: state, T      above: state, T")
for T in (1, 2, 3, 4):
    edge = float(theory.class1_band_edge(T, 0.0))
    lo = wg.periodicity(dry, f, edge - 1e-6)
    hi = wg.periodicity(dry, f, edge + 1e-6)
    print(
        f" {T}  {edge:.6f}  {lo.state:>9s}, {lo.stick_period}   {hi.state:>9s}, {hi.stick_period}"
    )
    assert lo.state == "sticking" and lo.stick_period == T
    assert not (hi.state == "sticking" and hi.stick_period == T)

# %%
# Flight time against the parabola. The ball leaves at phase phi_d with the plate's
# position and velocity; it lands at the first phase phi > phi_d where the free-flight
# parabola meets the plate (in units of the plate amplitude and 1/omega:
# y(phi) = sin(phi_d) + cos(phi_d) (phi - phi_d) - (phi - phi_d)^2 / (2 Gamma)).


def flight_phase(G):
    """Flight duration in periods of the completely inelastic ball at Gamma = G."""
    pd = math.asin(1.0 / G)

    def gap(phi):
        dp = phi - pd
        return math.sin(pd) + math.cos(pd) * dp - dp**2 / (2.0 * G) - math.sin(phi)

    # the parabola is above the plate right after departure; bracket its first crossing
    grid = pd + np.linspace(1e-3, 8 * math.pi * G, 20000)
    vals = np.array([gap(p) for p in grid])
    i = int(np.argmax(vals < 0))
    return (brentq(gap, grid[i - 1], grid[i], xtol=1e-13) - pd) / (2 * math.pi)


print(" Gamma  model flight (periods)  parabola root  difference")
for G in (2.0, 3.0, 5.0, 8.0, 12.0):
    tr = wg.trajectory(dry, f, G, cycles=8)
    kinds = [e.kind for e in tr.events]
    i0 = kinds.index("flight")
    i1 = next(i for i in range(i0 + 1, len(kinds)) if kinds[i] == "impact_bottom")
    model = (tr.events[i1].time - tr.events[i0].time) * f
    exact = flight_phase(G)
    print(f"{G:6.1f}  {model:22.9f}  {exact:13.9f}  {model - exact:10.1e}")
    assert abs(model - exact) < 1e-9
