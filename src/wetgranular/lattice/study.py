"""One lattice study: run, analyse, write every output, and return the summary.

The domain work of ``wetgranular lattice`` (the command only parses its options and prints
the summary): read an initial state given as a file, run the lattice, analyse the pattern
against the single-particle model at the same point, and write the figures, stacks, fields,
tips and summary into one folder.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..base.errors import InputError
from ..model.params import Params
from .analysis import analyse
from .model import run_lattice
from .output import check_out, write_outputs
from .params import LatticeParams

__all__ = ["load_init", "study"]


def load_init(init: str | np.ndarray) -> str | np.ndarray:
    """The ``init`` of :func:`~wetgranular.lattice.model.run_lattice` from a name or a file.

    A name ending in ``.npy`` is read as an (N, N) array of hold times in cycles; any other
    string is an initial-state name (lower-cased); an array is returned as it is.
    """
    if not isinstance(init, str):
        return init
    if init.lower().endswith(".npy"):
        try:
            return np.load(init, allow_pickle=False)
        except (OSError, ValueError) as exc:
            raise InputError(f"init={init!r} is not allowed: cannot read it ({exc})") from None
    return init.lower()


def study(
    params: Params,
    f: float,
    gamma: float,
    lattice: LatticeParams,
    out: str,
    *,
    cycles: int = 500,
    init: str | np.ndarray = "phases",
    k: int | None = None,
    seed: int = 1,
    movie: str = "gif",
    fields: str = "nc",
    camera_noise: float = 0.03,
    progress: bool = False,
) -> dict[str, Any]:
    """Run the lattice at (f, Gamma), analyse it and write its outputs into the folder ``out``.

    Parameters
    ----------
    params : Params
        Single-particle model parameters (with the drive terms).
    f, gamma : float
        Drive frequency (Hz) and peak acceleration (checked values).
    lattice : LatticeParams
        Lattice and coupling settings.
    out : str
        Output folder (checked by the caller, see :func:`wetgranular.lattice.output.check_out`).
    cycles, init, k, seed
        As in :func:`~wetgranular.lattice.model.run_lattice`; ``init`` may name a ``.npy``
        file (:func:`load_init`).  ``k`` is also the number of phases of the analysis
        (default the model's attractor period at the point).
    movie, fields : str
        Movie format (gif, mp4) and field file format (nc, zarr).
    camera_noise : float
        Noise of the synthetic camera frames (0..1).
    progress : bool
        Show a progress bar on stderr.

    Returns
    -------
    dict
        The analysis summary (:func:`wetgranular.lattice.analysis.analyse`, without the
        tracks) with the model point, timing, threads, initial state, seed, event-cap hits,
        the derived coupling (SI) and ``files``: the paths written.
    """
    from ..model.point import periodicity

    movie = movie.lower()
    fields = fields.lower()
    check_out(out, movie, fields)
    run = run_lattice(
        params, f, gamma, lattice, cycles=cycles, init=load_init(init), k=k, seed=seed,
        progress=progress,
    )  # fmt: skip
    pt = periodicity(params, f, gamma)
    summary = analyse(run, k if k is not None else pt.attractor_period)
    summary["model_point"] = pt.to_dict()
    summary["wall_time_s"] = run.wall_time
    summary["us_per_column_cycle"] = 1e6 * run.wall_time / (run.geo.n_columns * cycles)
    summary["threads"] = run.info["threads"]
    summary["init"] = run.info["init"]
    summary["seed"] = seed
    summary["event_cap_hits"] = run.info["event_cap_hits"]
    summary["coupling"] = lattice.derived(params)
    summary["coupling_units"] = dict(LatticeParams.DERIVED_UNITS)
    paths = write_outputs(run, summary, out, movie=movie, fields=fields, camera_noise=camera_noise)
    summary = {key: v for key, v in summary.items() if key != "tracks"}
    summary["files"] = paths
    return summary
