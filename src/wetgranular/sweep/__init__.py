"""Grid sweeps of the bouncing model into self-describing xarray datasets.

``diagram`` (the periodicity diagram: blocks, local threads or Dask, progress, resume),
``blocks`` and ``store`` (its pieces), ``distributed`` (the Dask backend), ``orbits`` (basins,
continuation and observables on the grid), ``phase`` (the phase diagram of a drive term) and
``regions`` (what a diagram means: regions, boundaries, onsets, the Gamma~ collapse).
"""

import lazy_loader as lazy

__getattr__, __dir__, __all__ = lazy.attach(
    __name__,
    submodules=["blocks", "diagram", "distributed", "orbits", "phase", "regions", "store"],
)
