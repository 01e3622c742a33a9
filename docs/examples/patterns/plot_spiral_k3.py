"""
k = 3: a rotating three-armed spiral
====================================

Where the bouncing model locks to periodicity 3, the 3:1 forced medium has three equivalent
phases; its chiral fronts propagate and wind around a phase singularity into a rotating
three-armed spiral, the period-tripling spirals seen in wet granular layers.

Smaller than ``wetgranular pattern --k 3``: half the container (radius 23 length units
instead of 48) at the same resolution (128 x 128 cells in a box of 54), to t = 150 instead of
250, in single precision, so that this page builds in seconds. The run starts from one seeded
vortex (``init = "vortex"``, the default for k = 3).
"""

import matplotlib.pyplot as plt
import numpy as np

from wetgranular.patterns import PatternParams, simulate

p = PatternParams.default(
    3, grid_size=128, box=54.0, radius=23.0, t_end=150.0, precision="single", seed=1
)
result = simulate(p)
s = result.summary
print(
    f"k = {s['k']}, detected strobe period {s['strobe_period_detected']}, "
    f"{s['n_tips']} spiral tip(s), rotation period {s['rotation_period']:.1f} tau, "
    f"front speed {s['mean_front_speed']:.3f} length units per tau"
)

# %%
# The phase of A at the end (three arms of the three locked phases) and the track of the
# spiral tip:

x, y = result.coords
ext = [x.min(), x.max(), y.min(), y.max()]
fig, axes = plt.subplots(1, 2, figsize=(7, 3.4))
axes[0].imshow(np.angle(result.fields[-1]), cmap="twilight", extent=ext, origin="lower")
axes[0].set_title(f"phase of A at t = {result.times[-1]:.0f}")
for tr in result.tracks:
    axes[0].plot(tr["x"], tr["y"], "k-", lw=1)
axes[1].imshow(result.camera[0], cmap="gray", extent=ext, origin="lower")
axes[1].set_title("camera image")
for ax in axes:
    ax.set_xticks([])
    ax.set_yticks([])
fig.tight_layout()

# %%
# Period tripling: the stroboscopic frame repeats after three cycles.

f0, f1, f3 = (result.strobe[i] for i in (0, 1, 3))
print(
    f"corr(cycle 0, cycle 1) = {np.corrcoef(f0.ravel(), f1.ravel())[0, 1]:+.3f}, "
    f"corr(cycle 0, cycle 3) = {np.corrcoef(f0.ravel(), f3.ravel())[0, 1]:+.3f}"
)
