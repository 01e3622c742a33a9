"""
Calibrating the bridge volume
=============================

The liquid bridge volume V_b is not measured; observed region edges pin it down. Here the
"observations" are edges computed by the model itself at V_b = 1.6 times preset A's value
(f = 60, 80, 100 Hz; lower and upper edges of the class I period-2 and -3 regions), with
Gaussian scatter of 0.05 in Gamma and rounded to a Gamma step of 0.05, as an observer stepping
Gamma would record them. :func:`wetgranular.calibration.calibrate` starts from preset A and
must find the planted value within its uncertainty.

Fewer points than the 21-point example of the user guide and
``tests/test_calibration.py``, so that this page builds in seconds.
"""

import matplotlib.pyplot as plt
import numpy as np

import wetgranular as wg
from wetgranular.calibration import ObservedEdges, calibrate, model_edge

p = wg.preset("A")
true_vb = 1.6 * p.V_b
truth = p.replace(bridge_volume=true_vb)

f = np.repeat([60.0, 80.0, 100.0], 4)
k = np.tile([2, 2, 3, 3], 3)
edge = np.tile(["lower", "upper", "lower", "upper"], 3)
near = np.tile([10.0, 12.5, 13.5, 15.5], 3)
exact = model_edge(truth, f, k, edge, near, edge_class=["I"] * f.size)
rng = np.random.default_rng(1)
gamma_obs = np.round((exact + rng.normal(0.0, 0.05, exact.size)) / 0.05) * 0.05
observed = ObservedEdges.from_arrays(
    f, gamma_obs, k, edge, edge_class=["I"] * f.size, sigma=np.full(f.size, 0.05)
)

result = calibrate(p, observed)
print(result.summary())
print(
    f"planted V_b = {true_vb:.4e} m^3: fitted / planted = {result.value / true_vb:.4f}, "
    f"{abs(result.value - true_vb) / result.uncertainty:.1f} standard uncertainties off"
)

# %%
# Model edges at the start (preset A), at the fit and the observations:

start = model_edge(p, f, k, edge, near, edge_class=["I"] * f.size)
fit = model_edge(
    p.replace(bridge_volume=result.value), f, k, edge, near, edge_class=["I"] * f.size
)
fig, ax = plt.subplots(figsize=(6, 3.5))
x = np.arange(f.size)
ax.plot(x, start, "s", mfc="none", color="0.5", label=f"preset A, V_b = {p.V_b:.2e} m^3")
ax.plot(x, fit, "o", color="C0", label=f"fit, V_b = {result.value:.3e} m^3")
ax.errorbar(x, gamma_obs, yerr=0.05, fmt="k+", label="observed (synthetic)")
ax.set_xticks(x, [f"{ff:g} Hz\nk={kk} {e[:2]}" for ff, kk, e in zip(f, k, edge)], fontsize=6)
ax.set_ylabel("edge Gamma")
ax.legend(fontsize=7)
fig.tight_layout()
