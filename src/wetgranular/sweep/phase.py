"""Diagrams over a drive parameter: the phase of one extra drive term against Gamma."""

from __future__ import annotations

import json
import logging
import math
import os
from typing import Any

import numpy as np

from ..base.errors import InputError, bad_value
from ..model.params import Params, format_drive
from .blocks import VARIABLES
from .runner import MemoryStore, Task, run

log = logging.getLogger(__name__)

__all__ = ["phase_diagram", "phase_chunk"]

#: Cells classified per kernel call (bounds the memory of the records, ~0.9 kB per cell).
CHUNK_CELLS = 16384


def phase_chunk(rows: list[Params], f: float, gamma: np.ndarray) -> dict[str, np.ndarray]:
    """Classify every (row, Gamma) cell at frequency ``f``: one parameter set per row.

    The task of :func:`phase_diagram` (one chunk of phases); arrays of shape
    (len(rows), gamma.size), one per entry of :data:`~wetgranular.sweep.blocks.VARIABLES`.
    """
    from ..core import classify_grid
    from ..model.record import kernel_record

    Ks, oks = [], []
    for p in rows:
        K, ok = kernel_record(p, np.full(gamma.size, f), gamma)
        Ks.append(K)
        oks.append(ok)
    out_k = classify_grid(np.ascontiguousarray(np.vstack(Ks)), np.concatenate(oks))
    return {
        name: arr.reshape(len(rows), gamma.size).astype(VARIABLES[name][0], copy=False)
        for name, arr in zip(VARIABLES, out_k, strict=True)
    }


def phase_diagram(
    params: Params,
    f: float,
    phase: Any,
    gamma: Any,
    *,
    term: int = 0,
    out: str | os.PathLike | None = None,
    progress: bool | None = None,
    scheduler: Any = None,
    workers: int | None = None,
    callback: Any = None,
):
    """Periodicity diagram over the phase of one extra drive term and Gamma, at fixed f.

    Parameters
    ----------
    params : Params
        Parameter set with at least ``term + 1`` extra drive terms (the phase of term ``term``
        is replaced by each value of ``phase``).
    f : float
        Frequency of the fundamental (Hz).
    phase : array_like
        Phases of the swept term (degrees), strictly increasing.
    gamma : array_like
        Peak accelerations Gamma (max ``|z''|/g`` over a drive period), strictly increasing, >= 0.
    term : int
        Index of the swept extra term (0 = the first one after the fundamental).
    out : path, optional
        ``.nc`` or ``.zarr``, written atomically when complete.
    progress : bool, optional
        Show a tqdm bar (default: off).
    scheduler : str or distributed.Client, optional
        Run the chunks of phases on Dask (see :func:`wetgranular.sweep.runner.run`).
    workers : int, optional
        Numba threads here, or the worker processes of ``scheduler="local"``.
    callback : callable, optional
        ``callback(cells_done, cells_total)`` after every chunk.

    Returns
    -------
    xarray.Dataset
        Dimensions ``phase`` (degree) and ``gamma``; the variables of
        :func:`wetgranular.diagram`, a ``gamma_fundamental`` coordinate (phase, gamma) and the
        drive (with the swept term's phase written ``PHI``) in the attributes.

    Raises
    ------
    InputError
        A bad ``f``, ``term`` or axis (``phase``, ``gamma``), more than 25e6 cells, or an
        unreachable ``scheduler``.

    Examples
    --------
    >>> import numpy as np
    >>> import wetgranular as wg
    >>> p = wg.preset("A", drive="1/2:0.2:0")
    >>> ds = phase_diagram(p, 60.0, [0.0, 90.0], np.array([10.0, 20.0]), progress=False)
    >>> ds["state"].dims
    ('phase', 'gamma')
    """
    import xarray as xr

    from ..base.version import __version__
    from ..model.point import check_point
    from ..model.record import peak_factor
    from .diagram import STATE_FLAGS, check_axis

    terms = params.drive_terms
    if not (0 <= int(term) < len(terms)) or int(term) != term:
        raise bad_value(
            "phase_term",
            term,
            f"the index of an extra drive term (0..{len(terms) - 1}); the drive has "
            f"{len(terms)} extra term(s)",
        )
    fv, _ = check_point(f, 0.0)
    ph = check_axis("phase", phase, -math.inf, allow_equal=True)
    gam = check_axis("gamma", gamma, 0.0, allow_equal=True)
    if ph.size * gam.size > 25_000_000:
        raise InputError(f"grid={ph.size}x{gam.size} is not allowed: above 25e6 cells")
    rows = []
    for phi in ph:
        t = list(terms)
        q, r, _ = t[term]
        t[term] = (q, r, math.radians(float(phi)))
        rows.append(params.replace(drive=format_drive(tuple(t))))
    peaks = np.array([peak_factor(p) for p in rows])
    per_chunk = max(1, CHUNK_CELLS // gam.size)
    starts = range(0, ph.size, per_chunk)
    tasks = [
        Task(
            k, (rows[i0 : i0 + per_chunk], fv, gam), (min(ph.size, i0 + per_chunk) - i0) * gam.size
        )
        for k, i0 in enumerate(starts)
    ]
    if scheduler is not None:
        from .distributed import check_scheduler

        check_scheduler(scheduler)
    store = MemoryStore()
    run(
        phase_chunk,
        tasks,
        store,
        scheduler=scheduler,
        workers=workers,
        progress=bool(progress),
        desc="phase diagram",
        callback=callback,
        name="chunk",
    )
    results = {
        name: np.concatenate([store.results[k][name] for k in range(len(tasks))])
        for name in VARIABLES
    }
    shown = list(terms)
    data_vars = {}
    for name, (dtype, _, units, long_name) in VARIABLES.items():
        attrs = {"long_name": long_name, "units": units}
        if name == "state":
            attrs["flag_values"] = np.arange(len(STATE_FLAGS), dtype="int8")
            attrs["flag_meanings"] = " ".join(STATE_FLAGS)
        data_vars[name] = (("phase", "gamma"), results[name].astype(dtype), attrs)
    drive_text = ",".join(
        f"{q}:{r!r}:{'PHI' if j == term else repr(p)}" for j, (q, r, p) in enumerate(shown)
    )
    ds = xr.Dataset(
        data_vars,
        coords={
            "phase": (
                "phase",
                ph,
                {"units": "degree", "long_name": f"phase phi of drive term {term}"},
            ),
            "gamma": ("gamma", gam, {"units": "1", "long_name": "peak acceleration Gamma"}),
            "gamma_fundamental": (
                ("phase", "gamma"),
                gam[None, :] / peaks[:, None],
                {"units": "1", "long_name": "peak acceleration of the fundamental term alone"},
            ),
        },
        attrs={
            "title": "Periodicity diagram over a drive phase (single-particle bouncing model)",
            "source": f"wetgranular {__version__}",
            "wetgranular_version": __version__,
            "f": fv,
            "drive": drive_text,
            "phase_term": int(term),
            "parameters": json.dumps(params.to_dict(), sort_keys=True),
            "derived": json.dumps(params.derived(), sort_keys=True),
            "Conventions": "CF-1.10",
        },
    )
    if out is not None:
        from .store import write_dataset

        write_dataset(ds, out)
    return ds
