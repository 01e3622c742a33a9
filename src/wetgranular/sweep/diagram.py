"""Grid sweeps of the bouncing model into self-describing xarray datasets.

:func:`diagram` classifies every (f, Gamma) cell, block by block (a block is a run of
frequencies times all Gamma values, one zarr chunk), in parallel on all cores (numba threads)
or on a Dask cluster, with a progress bar, optional checkpointed storage and resume.
"""

from __future__ import annotations

import json
import logging
import math
import os
from collections.abc import Callable
from typing import Any

import numpy as np

from ..base.errors import bad_value, check_values, to_number
from ..base.io import is_no_space, locked_outputs
from ..base.limits import check_memory
from ..model.params import Params
from ..model.record import peak_factor
from .blocks import DIAGRAM_BYTES_PER_CELL, VARIABLES, block_slices, compute_block
from .distributed import join_columns, join_rows, split_columns, split_rows
from .orbits import check_orbit_options, compute_block_orbits, extra_variables
from .runner import Task, run
from .store import SIGNATURE_ATTR, SweepStore, read_dataset, signature, write_dataset

log = logging.getLogger(__name__)

__all__ = ["diagram", "read_dataset", "write_dataset", "STATE_FLAGS", "MAX_CELLS"]

STATE_FLAGS = ("no_detachment", "sticking", "periodic", "chaotic", "unresolved")
#: Grids larger than this need ``force=True`` (soft cap; the hard cap is the free memory).
MAX_CELLS = 25_000_000
#: Target number of cells per block.
BLOCK_CELLS = 16384


def check_axis(
    name: str, a: Any, low: float | None = None, allow_equal: bool = True
) -> np.ndarray:
    """A grid axis: finite, strictly increasing, inside the kernel's range.

    ``f`` and ``gamma`` take their range from :data:`wetgranular.model.params.DRIVE_RANGES`; other
    axes (a drive phase) are bounded below by ``low`` (excluded unless ``allow_equal``).
    """
    from ..model.params import DRIVE_RANGES

    if name in DRIVE_RANGES:
        r = DRIVE_RANGES[name]
    else:
        lo = None if low is None or not math.isfinite(low) else low
        r = {"low": lo, "high": None}
        if lo is not None and not allow_equal:
            return check_values(name, a, low=lo, low_open=True, increasing=True)
    try:
        arr = np.atleast_1d(np.asarray(a, dtype=float))
    except (TypeError, ValueError):
        raise bad_value(name, a, "a 1-D array of numbers") from None
    shown = f"{arr.size} values" if arr.size > 4 else a
    if arr.size and arr.ndim == 1:
        bad = ~np.isfinite(arr)
        if r["low"] is not None:
            bad |= arr < r["low"]
        if r["high"] is not None:
            bad |= arr > r["high"]
        if name == "f":
            bad |= arr <= 0
        if bad.any():
            shown = float(arr[bad][0])
    return check_values(
        name,
        arr,
        low=r["low"],
        low_open=False,
        high=r["high"],
        increasing=True,
        shown=shown,
    )


def _template(
    params: Params,
    f: np.ndarray,
    gamma: np.ndarray,
    rows: int,
    options: dict,
    extra: dict | None = None,
):
    import dask.array as da
    import xarray as xr

    from ..base.version import __version__

    shape = (f.size, gamma.size)
    chunks = (rows, gamma.size)
    data_vars = {}
    specs = {name: spec + (None,) for name, spec in VARIABLES.items()}
    specs.update(extra or {})
    n_att = options.get("max_attractors", 0)
    for name, (dtype, fill, units, long_name, dims) in specs.items():
        dims = dims or ("f", "gamma")
        if len(dims) == 3:
            arr = da.full(shape + (n_att,), fill, dtype=dtype, chunks=chunks + (n_att,))
        else:
            arr = da.full(shape, fill, dtype=dtype, chunks=chunks)
        attrs = {"long_name": long_name, "units": units}
        if name in ("state", "state_down"):
            attrs["flag_values"] = np.arange(len(STATE_FLAGS), dtype="int8")
            attrs["flag_meanings"] = " ".join(STATE_FLAGS)
        if name in ("stick_period", "attractor_period"):
            attrs["missing_value_meaning"] = "-1: not defined for this state"
        data_vars[name] = (dims, arr, attrs)
    coords = {
        "f": ("f", f, {"units": "Hz", "long_name": "vibration frequency f"}),
        "gamma": (
            "gamma",
            gamma,
            {"units": "1", "long_name": "peak acceleration Gamma = 4 pi^2 f^2 z0 / g"},
        ),
        "gamma_tilde": (
            "f",
            params.gamma_tilde(f),
            {"units": "1", "long_name": "scaling variable Gamma~ = f^2 (H - h) / g"},
        ),
        "gamma_fundamental": (
            "gamma",
            gamma / peak_factor(params),
            {
                "units": "1",
                "long_name": "peak acceleration of the fundamental term alone, z0 omega^2 / g",
            },
        ),
    }
    if n_att:
        coords["attractor"] = (
            "attractor",
            np.arange(n_att),
            {"units": "1", "long_name": "attractor rank (largest basin first)"},
        )
    ds = xr.Dataset(data_vars, coords=coords)
    pdict = params.to_dict()
    ds.attrs.update(
        {
            "title": "Periodicity diagram of the single-particle bouncing model",
            "source": f"wetgranular {__version__}",
            "wetgranular_version": __version__,
            "parameters": json.dumps(pdict, sort_keys=True),
            "derived": json.dumps(params.derived(), sort_keys=True),
            "options": json.dumps(options, sort_keys=True),
            "drive": params.drive or "sine",
            "Conventions": "CF-1.10",
            SIGNATURE_ATTR: signature(pdict, options, f, gamma),
        }
    )
    return ds


class _GridStore:
    """The runner's store of a diagram: block ``index`` is rows ``slices[index]`` of the grid.

    Written into the checkpointed :class:`~wetgranular.sweep.store.SweepStore` or, without
    ``out``, into arrays in memory.
    """

    def __init__(self, slices, store: SweepStore | None, arrays: dict[str, np.ndarray] | None):
        self.slices = slices
        self.store = store
        self.arrays = arrays
        self._done = store.done() if store is not None else set()

    def done(self) -> set[int]:
        return set(self._done)

    def write(self, index: int, data: dict[str, np.ndarray]) -> None:
        i0, i1 = self.slices[index]
        if self.store is not None:
            self.store.write_block(index, i0, i1, data)
        else:
            for name, arr in data.items():
                self.arrays[name][i0:i1] = arr
        self._done.add(index)

    def discard(self) -> None:
        if self.store is not None:
            self.store.discard()


@locked_outputs()  # the output and its checkpoint are locked for the whole sweep
def diagram(
    params: Params,
    f: Any,
    gamma: Any,
    *,
    workers: int | None = None,
    out: str | os.PathLike | None = None,
    resume: bool = False,
    progress: bool | None = None,
    callback: Callable[[int, int], None] | None = None,
    block_cells: int = BLOCK_CELLS,
    force: bool = False,
    scheduler: Any = None,
    connect_timeout: float | None = None,
    basins: int | None = None,
    continuation: str | None = None,
    continuation_axis: str = "gamma",
    observables: Any = None,
    max_attractors: int = 4,
    basin_confidence: float | None = None,
    basin_min_fraction: float | None = None,
):
    """Periodicity diagram of the bouncing model on an (f, Gamma) grid.

    Parameters
    ----------
    params : Params
        Parameter set.
    f : array_like
        Frequencies (Hz), strictly increasing, > 0.
    gamma : array_like
        Peak accelerations Gamma, strictly increasing, >= 0.
    workers : int, optional
        Cores used locally (numba threads); default all.
    out : path, optional
        ``.nc`` (NetCDF via h5netcdf) or ``.zarr``; written chunk by chunk into a hidden
        partial store beside it and moved into place when complete.
    resume : bool
        Continue a killed sweep of ``out`` with identical parameters and grid.
    progress : bool, optional
        Show a tqdm bar (default: only on a terminal; it appears after one second).
    callback : callable, optional
        ``callback(cells_done, cells_total)`` after every block.
    block_cells : int
        Target cells per block (a block is whole frequencies times all Gamma).
    force : bool
        Allow grids above :data:`MAX_CELLS`.
    scheduler : str or distributed.Client, optional
        Run the blocks on Dask: ``"local"`` (a LocalCluster of processes), an address
        ``"tcp://host:port"`` or a ``distributed.Client``.  Default: local numba threads.
    connect_timeout : float, optional
        Seconds to wait for a scheduler address to answer the Dask handshake (default
        :data:`wetgranular.sweep.distributed.CONNECT_TIMEOUT`, 10 s); a port that accepts
        but never answers, or answers another protocol, is refused in one line.
    basins : int, optional
        Also find the coexisting attractors from this many starts per cell
        (:func:`wetgranular.basins`): variables ``n_attractors`` and, along a dimension
        ``attractor`` of length ``max_attractors`` (largest basin first), ``basin_fraction``,
        ``basin_state``, ``basin_period``, ``basin_stick_period``, ``basin_lid_contact``.
    continuation : {"up", "down", "both"}, optional
        Step the parameter of ``continuation_axis`` (``"gamma"`` or ``"f"``) in that
        direction, each cell starting from the final state of the previous one.  ``both``:
        the main variables are the up sweep, ``*_down`` the down sweep, ``hysteresis``
        where they differ.
    observables : True, list of str or str, optional
        Averages over the attractor (:data:`wetgranular.model.attractors.OBSERVABLES`; True or
        ``"all"``: every one).
    max_attractors : int
        Attractors stored per cell with ``basins``.
    basin_confidence, basin_min_fraction : float, optional
        Early stop of ``basins`` (:func:`wetgranular.model.attractors.early_stop`; defaults
        0.95 and 0.1): a cell stops taking starts once that many in a row found no new
        attractor that the chance of having missed one with a basin fraction >=
        ``basin_min_fraction`` is below 1 - ``basin_confidence`` (1: every start).  Variables
        ``basin_starts`` (starts used) and ``basin_confidence`` (the confidence reached).

    Returns
    -------
    xarray.Dataset
        Dimensions ``f`` and ``gamma``; variables ``state`` (flags), ``stick_period``,
        ``attractor_period``, ``lid_contact``, ``lyapunov``; every cell equals
        :func:`wetgranular.periodicity` at that point.

    Raises
    ------
    InputError
        An axis that is empty, not finite or not increasing, ``workers`` or ``block_cells``
        < 1, bad orbit options (``basins``, ``continuation``, ``observables``), an unreachable
        ``scheduler``, or a grid that does not fit in the free memory (one line naming the
        parameter, the value and what is allowed).

    Examples
    --------
    >>> import numpy as np
    >>> import wetgranular as wg
    >>> ds = wg.diagram(wg.preset("A"), f=[40.0, 60.0], gamma=np.arange(5.0, 25.0, 5.0))
    >>> dict(ds.sizes)
    {'f': 2, 'gamma': 4}
    >>> ds["stick_period"].sel(f=60.0).values.tolist()
    [-1, 2, 4, 4]
    >>> ds["state"].attrs["flag_meanings"]
    'no_detachment sticking periodic chaotic unresolved'
    """
    f = check_axis("f", f)
    gamma = check_axis("gamma", gamma)
    ncell = f.size * gamma.size
    check_memory(
        "grid",
        ncell * DIAGRAM_BYTES_PER_CELL,
        value=f"{f.size}x{gamma.size}",
        what=f"the diagram of {ncell:.3g} cells",
        soft=MAX_CELLS * DIAGRAM_BYTES_PER_CELL,
        force=force,
    )
    if workers is not None and (int(workers) != workers or workers < 1):
        raise bad_value("workers", workers, "an integer >= 1")
    if block_cells < 1:
        raise bad_value("block_cells", block_cells, "an integer >= 1")
    if scheduler is not None:  # a bad or unreachable scheduler fails before the store is touched
        from .distributed import check_scheduler

        if connect_timeout is not None:
            connect_timeout = to_number("connect_timeout", connect_timeout, low=0, low_open=True)
        check_scheduler(scheduler, timeout=connect_timeout)
    orbit_opts = check_orbit_options(
        basins,
        continuation,
        continuation_axis,
        observables,
        max_attractors,
        basin_confidence,
        basin_min_fraction,
    )
    rows = max(1, min(f.size, int(math.ceil(block_cells / gamma.size))))
    along_f = orbit_opts.get("continuation_axis") == "f"
    if along_f:
        rows = f.size  # the continuation runs along the whole f axis: one block
    options = {"block_rows": rows, **orbit_opts}
    extra = extra_variables(orbit_opts)
    template = _template(params, f, gamma, rows, options, extra)
    slices = block_slices(f.size, rows)
    store = None
    arrays: dict[str, np.ndarray] | None = None
    if out is not None:
        store = SweepStore(out, template, len(slices), resume=resume)
        if store.already_complete:
            return store.finalize()
    else:
        arrays = {
            name: np.full(template[name].shape, VARIABLES[name][1], dtype=VARIABLES[name][0])
            for name in VARIABLES
        }
        for name, spec in extra.items():
            arrays[name] = np.full(template[name].shape, spec[1], dtype=spec[0])
    # a task is a block of whole lines (rows of f x all Gamma; with a continuation along f,
    # all f x Gamma columns on Dask): continuation lines never cross a task
    if orbit_opts:
        compute, extra_args = compute_block_orbits, (orbit_opts,)
    else:
        compute, extra_args = compute_block, ()
    tasks = [
        Task(i, (params, f[i0:i1], gamma, *extra_args), (i1 - i0) * gamma.size)
        for i, (i0, i1) in enumerate(slices)
    ]
    try:
        report = run(
            compute,
            tasks,
            _GridStore(slices, store, arrays),
            scheduler=scheduler,
            workers=workers,
            connect_timeout=connect_timeout,
            split=split_columns if along_f else split_rows,
            join=join_columns if along_f else join_rows,
            progress=progress,
            desc="diagram",
            callback=callback,
        )
    except BaseException as exc:
        if store is not None and store.created and is_no_space(exc, store.partial):
            store.discard()  # a full disk: free what this run wrote (issue 26)
        raise
    log.info("diagram: %d of %d blocks in %.2f s", report.computed, report.total, report.wall_s)
    if store is not None:
        try:
            return store.finalize()
        except BaseException as exc:
            if store.created and is_no_space(exc, out):
                store.discard()  # a full disk: free what this run wrote
            raise
    ds = template.copy()
    for name, arr in arrays.items():
        ds[name] = (template[name].dims, arr, template[name].attrs)
    return ds
