"""
Periodicity diagram of set A
============================

The first model figure of the original study: the attractor periodicity of the bouncing model
of set A (m = 113 g, H = 10.6 mm, water, 1.6 % liquid content) over f = 20-120 Hz and
Gamma = 0-30, on the study's grid (0.5 Hz by 0.05 in Gamma, 201 x 601 = 120,801 cells).
This is what ``make run`` and ``wetgranular reproduce`` draw.

Saturated colours are sticking orbits (the original "stick periodicity"), pale ones
non-sticking periodic orbits, dark cells chaotic or unresolved; white: no detachment. Below the
model's lid line (white) lie the class I bands, above it the class II tongues that open at f_c.
"""

import time

import numpy as np

import wetgranular as wg
from wetgranular.plotting import plot_diagram

p = wg.preset("A")
f = np.arange(20.0, 120.25, 0.5)
gamma = np.arange(0.0, 30.025, 0.05)

t0 = time.perf_counter()
ds = wg.diagram(p, f, gamma)
b = wg.boundaries(ds)
print(
    f"{ds.sizes['f']} x {ds.sizes['gamma']} cells and boundaries in "
    f"{time.perf_counter() - t0:.1f} s"
)

# %%
# The figure, with the analytic lid line (dashed) and class I band edges (dotted):

art = plot_diagram(ds, boundaries=b, title="set A (m = 113 g, H = 10.6 mm), willett rupture")

# %%
# Share of the cells in each state:

for code, name in enumerate(ds["state"].attrs["flag_meanings"].split()):
    print(f"{name:>14s}: {float((ds['state'] == code).mean()):6.1%}")
