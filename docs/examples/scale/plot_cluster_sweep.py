"""
A sweep on a Dask cluster
=========================

The periodicity diagram of set A computed as Dask tasks on a LocalCluster of two
single-threaded worker processes (what ``wetgranular diagram --scheduler local`` starts:
scheduler and workers on the loopback interface, no dashboard), and the same sweep on the
local threads. With a ``distributed.Client`` of a SLURM or PBS cluster (dask-jobqueue) or of a
scheduler started by hand, nothing else changes.

Grid: f = 20-120 Hz by 1 Hz and Gamma = 6-30 by 0.1 (101 x 241 cells), a quarter of the
study's grid, cut into blocks of about 4,000 cells (``block_cells``; the default 16,384
would give only two tasks here) so that there are tasks to share; on this 2-core machine the
cluster cannot be faster than the local run, it only shows that the result is the same.
"""

import time

import numpy as np
from distributed import Client

import wetgranular as wg
from wetgranular.plotting import plot_diagram
from wetgranular.sweep.distributed import local_cluster

p = wg.preset("A")
f = np.arange(20.0, 120.5, 1.0)
gamma = np.arange(6.0, 30.05, 0.1)

t0 = time.perf_counter()
local = wg.diagram(p, f, gamma)
t_local = time.perf_counter() - t0

t0 = time.perf_counter()
with local_cluster(2) as cluster, Client(cluster) as client:
    t_start = time.perf_counter() - t0
    t1 = time.perf_counter()
    remote = wg.diagram(p, f, gamma, scheduler=client, block_cells=4096)
    t_remote = time.perf_counter() - t1
    workers = len(client.scheduler_info()["workers"])

same = all(
    bool(((remote[v] == local[v]) | (remote[v].isnull() & local[v].isnull())).all())
    for v in ("state", "stick_period", "attractor_period", "lid_contact", "lyapunov")
)
print(
    f"local threads: {t_local:.2f} s; cluster of {workers} workers: {t_remote:.2f} s "
    f"(+ {t_start:.1f} s to start it)"
)
print("every variable identical:", same)

# %%
# The cluster's diagram:

art = plot_diagram(remote, title="set A on a LocalCluster (101 x 241 cells)")
