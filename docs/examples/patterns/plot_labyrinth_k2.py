"""
k = 2: a standing labyrinth of kinks
====================================

Where the bouncing model locks to periodicity 2, the layer's surface oscillates at f/2 and
neighbouring domains take turns (period doubling): the 2:1 forced complex Ginzburg-Landau
medium just inside the 2:1 tongue (gamma slightly above nu) forms Ising kinks that repel, so
the domains freeze into a labyrinth instead of coarsening.

Smaller than ``wetgranular pattern --k 2``: half the container (radius 23 length units
instead of 48) at the same resolution (128 x 128 cells in a box of 54, dx = 0.42), to
t = 150 instead of 250, in single precision, so that this page builds in seconds.
"""

import matplotlib.pyplot as plt
import numpy as np

from wetgranular.patterns import PatternParams, simulate

p = PatternParams.default(
    2, grid_size=128, box=54.0, radius=23.0, t_end=150.0, precision="single", seed=1
)
result = simulate(p)
s = result.summary
print(
    f"k = {s['k']}, detected strobe period {s['strobe_period_detected']}, "
    f"mean front speed at the end {s['mean_front_speed']:.4f} length units per tau, "
    f"front length {s['front_length']:.0f}"
)

# %%
# Two consecutive stroboscopic frames (the surface height at one phase of the drive) and the
# synthetic camera image, in which the kinks are bright:

x, y = result.coords
ext = [x.min(), x.max(), y.min(), y.max()]
fig, axes = plt.subplots(1, 3, figsize=(9, 3.2))
for c in range(2):
    axes[c].imshow(result.strobe[c], cmap="RdBu_r", extent=ext, origin="lower")
    axes[c].set_title(f"cycle {int(result.strobe_cycles[c])}")
axes[2].imshow(result.camera[0], cmap="gray", extent=ext, origin="lower")
axes[2].set_title("camera image")
for ax in axes:
    ax.set_xticks([])
    ax.set_yticks([])
fig.tight_layout()

# %%
# Period doubling: the frame two cycles later equals the first, the next one is its negative.

a, b, c = (result.strobe[i] for i in range(3))
print(
    f"corr(cycle 0, cycle 1) = {np.corrcoef(a.ravel(), b.ravel())[0, 1]:+.3f}, "
    f"corr(cycle 0, cycle 2) = {np.corrcoef(a.ravel(), c.ravel())[0, 1]:+.3f}"
)
