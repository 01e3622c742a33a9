"""One coupled-map study: run, analyse with the lattice tools, write the outputs, summarise.

The domain work of ``wetgranular lattice --route cml``: the same analysis
(:func:`wetgranular.lattice.analysis.analyse`) and the same kinds of files as the lattice
route, so the two can be held against each other: ``strobe.png``, ``fields.nc|zarr``
(heights per cycle, phase-resolved heights, final impact states, with units),
``camera.tif`` and ``camera_phases.tif`` (:mod:`wetgranular.lattice.readout`, read by
``wetgranular strobe`` and ``wetgranular mobility``) and ``summary.json``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError
from ..model.params import Params
from .analysis import analyse
from .cml import CmlRun, run_cml
from .readout import movie_from_run, write_camera_stacks

__all__ = ["cml_study", "write_cml_fields", "check_cml_out"]


def check_cml_out(out: str | os.PathLike, fields: str = "nc") -> Path:
    """Validate the output folder and the field format before any computation."""
    from .output import check_out

    return check_out(out, "gif", fields)


def write_cml_fields(run: CmlRun, path: str | os.PathLike, fields: str = "nc") -> Path:
    """Write the fields of a coupled-map run (NetCDF or zarr, SI units in the attributes)."""
    import xarray as xr

    from ..base.version import __version__
    from ..patterns.io import atomic_path

    grid = run.strobe_grid()
    nc = grid.shape[0]
    x = run.geo.x
    ds = xr.Dataset(
        {"height": (("cycle", "y", "x"), grid.astype(np.float32))},
        coords={"cycle": np.arange(nc), "y": x, "x": x},
    )
    ds["height"].attrs.update(units="m", long_name="site height above the bottom at the strobe")
    if run.phase_frames.shape[0]:
        t = run.phase_start_cycle + np.arange(run.phase_frames.shape[0]) / run.frames_per_cycle
        ds = ds.assign_coords(phase_time=t)
        ds["phase_height"] = (("phase_time", "y", "x"), run.geo.to_grid(run.phase_frames))
        ds["phase_height"].attrs.update(units="m", long_name="site height above the bottom")
        ds["phase_time"].attrs.update(units="cycle", long_name="time in drive cycles")
    ell = run.length_unit
    omega = run.params.gravity / ell
    ds["impact_time"] = (("y", "x"), run.geo.to_grid(run.state.impact / omega))
    ds["impact_time"].attrs.update(units="s", long_name="time of the last impact")
    ds["impact_wall"] = (("y", "x"), run.geo.to_grid(run.state.wall.astype(float)))
    ds["impact_wall"].attrs.update(
        units="1", long_name="wall of the last impact (0 bottom, 1 lid)"
    )
    ds["cycle"].attrs.update(units="cycle", long_name="drive cycle")
    ds["x"].attrs.update(units="m", long_name="x of the site centre")
    ds["y"].attrs.update(units="m", long_name="y of the site centre")
    attrs: dict[str, Any] = {
        "wetgranular_version": __version__,
        "route": "cml",
        "f_hz": run.f,
        "gamma": run.gamma,
        "coupling": run.coupling,
        "lattice_spacing_m": run.geo.spacing,
        "free_height_m": run.params.L,
    }
    for key, val in run.params.to_dict().items():
        attrs[key] = "derived" if val is None else val
    ds.attrs.update(
        {k: (int(v) if isinstance(v, bool) else v) for k, v in attrs.items() if _plain(v)}
    )
    path = Path(path)
    if fields == "nc":
        with atomic_path(path) as tmp:
            ds.to_netcdf(tmp, engine="h5netcdf")
    else:
        from ..base.io import write_zarr

        with atomic_path(path, directory=True) as tmp:
            write_zarr(ds, tmp)
    return path


def _plain(v: Any) -> bool:
    return isinstance(v, (str, int, float, bool, np.integer, np.floating))


def cml_study(
    params: Params,
    f: float,
    gamma: float,
    out: str | os.PathLike,
    *,
    size: int = 48,
    coupling: float = 0.1,
    cycles: int = 300,
    init: str | np.ndarray = "phases",
    k: int | None = None,
    seed: int = 1,
    strobe_phase: float = 0.0,
    fields: str = "nc",
) -> dict[str, Any]:
    """Run the coupled-map lattice at (f, Gamma), analyse it and write its outputs.

    Parameters are those of :func:`~wetgranular.lattice.cml.run_cml`; ``out`` is the
    folder written (created) and ``fields`` the field format (nc or zarr).

    Returns
    -------
    dict
        The summary of :func:`~wetgranular.lattice.analysis.analyse` (without the tracks),
        with ``route``, ``coupling``, ``model_point``, timing and ``files``.
    """
    from ..base.io import json_document, make_folder
    from ..model.point import periodicity
    from ..patterns.io import write_json
    from .output import strobe_figure

    fields = fields.lower()
    outp = check_cml_out(out, fields)
    if isinstance(init, str) and init.lower().endswith(".npy"):
        try:
            init = np.load(init, allow_pickle=False)
        except (OSError, ValueError) as exc:
            raise InputError(f"init={init!r} is not allowed: cannot read it ({exc})") from None
    run = run_cml(
        params, f, gamma, size=size, coupling=coupling, cycles=cycles, init=init, k=k,
        seed=seed, strobe_phase=strobe_phase,
    )  # fmt: skip
    pt = periodicity(params, f, gamma)
    summary = analyse(run, k, default_k=pt.attractor_period or 2)
    summary["route"] = "cml"
    summary["coupling"] = run.coupling
    summary["model_point"] = pt.to_dict()
    summary["wall_time_s"] = run.wall_time
    summary["us_per_site_cycle"] = 1e6 * run.wall_time / (run.geo.n_columns * cycles)
    summary.update({key: v for key, v in run.info.items() if key != "seed"})
    summary["seed"] = seed
    make_folder(outp)
    paths: dict[str, str] = {}
    paths["png"] = str(strobe_figure(run, summary, outp / "strobe.png"))
    paths["fields"] = str(write_cml_fields(run, outp / f"fields.{fields}", fields))
    cam = write_camera_stacks(movie_from_run(run), outp)
    summary["camera_bead_px"] = int(cam.pop("bead_px"))
    paths.update(cam)
    full = {key: v for key, v in summary.items() if key != "tracks"}
    full["files"] = dict(paths, summary=str(outp / "summary.json"))
    write_json(outp / "summary.json", json_document(full, "lattice", units={"coupling": "1"}))
    full["files"] = dict(paths, summary=str(outp / "summary.json"))
    return full
