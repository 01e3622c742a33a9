"""
Class II boundaries of sets A-D, against f and against Gamma~
=============================================================

The second model figure of the original study. Sets A-D differ in mass and container height;
above the lid line their period-2 and period-3 class II tongues open at different frequencies
f_c and rise with f (left). Against Gamma~ = f^2 (H - h)/g they collapse (right): the onsets
sit near Gamma~_c = T^2/8 with T = k + 1, the analytic value where an orbit of T periods first
reaches the lid.

Grid: f = 20-120 Hz by 1 Hz and Gamma = 6-30 by 0.1 for each set, twice as coarse in f and
in Gamma as the study (and as ``wetgranular reproduce``) so that this page builds in seconds;
the edges are refined on the model by bisection (to 1e-3 in Gamma), so the curves barely
change with the grid.
"""

import time

import numpy as np

import wetgranular as wg
from wetgranular.model import theory
from wetgranular.plotting import plot_collapse

f = np.arange(20.0, 120.5, 1.0)
gamma = np.arange(6.0, 30.05, 0.1)

results = {}
t0 = time.perf_counter()
for name in ("A", "B", "C", "D"):
    p = wg.preset(name)
    results[name] = wg.boundaries(wg.diagram(p, f, gamma))
print(
    f"4 diagrams of {f.size} x {gamma.size} cells with boundaries: "
    f"{time.perf_counter() - t0:.1f} s"
)

art = plot_collapse(results)

# %%
# Onsets: the lowest frequency at which each class II sticking region covers at least 0.5
# in Gamma, next to the analytic estimate.

print(" set  k  f_min (Hz)  f_c analytic  Gamma~_c  T^2/8")
for name, b in results.items():
    p = b.params
    for k in (2, 3):
        regs = [r for r in b.select(periodicity=k, orbit_class="II", sticking=True) if r.f_min]
        if not regs:
            continue
        r = max(regs, key=lambda r: r.n_cells)
        fc = theory.critical_frequency(k + 1, p.L, p.gravity)
        print(
            f"   {name}  {k}  {r.f_min:10.1f}  {fc:12.1f}  {r.gamma_tilde_c:8.3f}  "
            f"{theory.critical_gamma_tilde(k + 1):5.3f}"
        )
