"""
A lab workflow: observed states and a camera stack, against the model
=====================================================================

What a session at the shaker produces, from notes to the model comparison, on synthetic data
with known answers (``wetgranular experiment synth`` makes the same files):

1. a table of observed states per Gamma step, swept down and up at four frequencies
   (``run, direction, f_Hz, gamma, states``), with planted boundaries, hysteresis and
   observer scatter;
2. its stability diagram: where each state begins and ends, with hysteresis;
3. a high-speed camera stack of the layer, written as a TIFF and read back lazily: the
   mobility map shows which regions move in which cycle, and stroboscopic frames give the
   pattern's period k;
4. the observed onsets of standing waves (k = 2) and spirals (k = 3) in the Gamma-Gamma~
   plane, against the class II period-2/3 regions of the bouncing model.

The camera stack is small (128 x 128 pixels, 12 cycles of 10 frames) and the model regions of
step 4 come from a coarse grid (Gamma by 0.25, Gamma~ by 0.1, both refined by bisection),
coarser than the ``wetgranular experiment compare`` defaults (0.1 and 0.05) so that this page builds in
seconds.
"""

import tempfile
from pathlib import Path

import numpy as np
import tifffile

import wetgranular.experiment as ex
from wetgranular.experiment.figures import plot_maps

work = Path(tempfile.mkdtemp(prefix="wetgranular-lab-"))

# %%
# 1. The observation table (as a CSV file, the way it comes from the lab notebook):

obs = ex.synthetic_observations((35.0, 45.0, 55.0, 65.0), runs=2, preset="A", rng=0)
ex.write_observations(obs, work / "obs.csv")
print("\n".join((work / "obs.csv").read_text().splitlines()[:6]))
obs = ex.load_observations(work / "obs.csv")
print(f"... {len(obs.sweeps)} sweeps")

# %%
# 2. The stability diagram, with the mean hysteresis (up minus down sweep) of every boundary:

diag = ex.stability_diagram(obs)
art = ex.plot_stability(diag, title="observed states (synthetic, set A)")
diag.hysteresis()

# %%
# 3. A camera stack of a period-3 pattern, as a TIFF file read in blocks. The mobility map of
# consecutive cycles shows the mobile regions taking turns; the stroboscopic frames repeat
# every k = 3 cycles.

st = ex.synthetic_stack((128, 128), cycles=12, frames_per_cycle=10, period=3, bead_px=4, rng=2)
tifffile.imwrite(work / "stack.tif", st.frames)
maps = ex.mobility_stack(
    work / "stack.tif", 4, frames_per_cycle=10, per_cycle=True, normalized=True
)
fig = plot_maps(maps, normalized=True, max_panels=3)
k, confidence = ex.strobe_period(ex.strobe_frames(work / "stack.tif", 10, 0))
print(f"pattern period k = {k} (planted {st.period}), confidence {confidence:.2f}")

# %%
# How well the maps find the planted mobile regions, away from region edges:

for cycle in range(3):
    mask, interior = st.map_mask(cycle)
    m = maps[cycle]
    thr = 0.5 * (m[mask & interior].mean() + m[~mask & interior].mean())
    agree = ((m < thr) == mask)[interior].mean()
    print(f"cycle {cycle}: {agree:.1%} of interior pixels classified as planted")

# %%
# 4. Observed pattern onsets against the model's class II regions of set A. The boundaries
# planted in the synthetic table are round numbers, not the model's, so the deviations
# printed here say nothing about the model; with a real table this is the test of it.

comp = ex.compare(
    obs, ["A"], gamma=np.arange(5.0, 40.01, 0.25), gamma_tilde=np.arange(0.3, 5.01, 0.1)
)
art = ex.plot_compare(comp, title="onsets against the model, set A")
for o in comp.onsets:
    print(
        f"{o.state:>14s} at f = {o.f:4.0f} Hz (Gamma~ = {o.gamma_tilde:.2f}): onset "
        f"{o.onset:5.2f} +- {o.onset_err:.2f}, model lower edge {o.model_low:5.2f}"
    )
