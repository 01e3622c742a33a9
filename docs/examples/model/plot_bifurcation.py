"""
Orbit diagram and coexisting attractors
=======================================

Beyond one orbit from one start (:mod:`wetgranular.model.attractors`): the impact phases of the
attractor of set A at f = 60 Hz against Gamma (an orbit or bifurcation diagram, with the
period doublings located by bisection on the cycle multiplier), and the distinct attractors
reached from many starts at one point, with their basin fractions.

Smaller than the command-line defaults: 241 values of Gamma (6-30 by 0.1) with 100 impacts
recorded each, and 32 starts for the basins, so that this page builds in seconds.
"""

import numpy as np

import wetgranular as wg
from wetgranular.plotting import plot_bifurcation

p = wg.preset("A")
bif = wg.attractors.bifurcation(p, 60.0, np.arange(6.0, 30.05, 0.1), impacts=100)
art = plot_bifurcation(bif)
print(
    f"lid line at Gamma = {bif.lid_line:.3f}; period doublings at Gamma =",
    [round(d.value, 4) for d in bif.doublings] if bif.doublings else "none",
)

# %%
# Coexisting attractors at one point, from 32 starts (rest on either wall at several
# phases, and moving starts):

r = wg.attractors.basins(p, 60.0, 18.5, n=32)
for a in r.attractors:
    print(
        f"{a.state:>9s}, period {a.attractor_period}, class {a.orbit_class}: "
        f"basin fraction {a.basin_fraction:.2f}"
    )
