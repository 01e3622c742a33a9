"""Output files of a lattice run: the same kinds as ``wetgranular pattern`` writes.

``strobe.png`` (k consecutive stroboscopic frames, domains, tips), ``strobe.tif`` (heights
of consecutive cycles), ``camera.tif`` (synthetic camera images, one per cycle: input of
``wetgranular strobe``), ``camera_phases.tif`` (``frames_per_cycle`` images per cycle: input
of ``wetgranular mobility``), ``movie.gif|mp4``, ``fields.nc|zarr`` (heights, layer
thickness, order parameter and mobility with units), ``tips.csv`` and ``summary.json``.
Each file is written under a temporary name and renamed
(:func:`wetgranular.patterns.io.atomic_path`).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError
from .analysis import camera_frames, order_parameter
from .model import LatticeRun

__all__ = ["write_outputs", "strobe_figure", "check_out"]

N_STROBE = 24


def check_out(out: str | os.PathLike, movie: str = "gif", fields: str = "nc") -> Path:
    """Validate the output folder and formats before any computation (InputError if bad)."""
    if movie not in ("gif", "mp4"):
        raise InputError(f"movie={movie!r} is not allowed: gif or mp4")
    if fields not in ("nc", "zarr"):
        raise InputError(f"fields={fields!r} is not allowed: nc or zarr")
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise InputError(f"out={str(path)!r} is not allowed: it exists and is not a folder")
    parent = path.parent if str(path.parent) else Path(".")
    if not path.exists() and not parent.is_dir():
        raise InputError(
            f"out={str(path)!r} is not allowed: the folder {str(parent)!r} does not exist"
        )
    if not os.access(path if path.exists() else parent, os.W_OK):
        raise InputError(f"out={str(path)!r} is not allowed: not writable")
    # every file of the run, checked before it computes (a folder in the way of one of them
    # was noticed only after the run, issue 26)
    for name in (f"fields.{fields}", "strobe.png", "strobe.pdf", "summary.json", "strobe.tif",
                 "camera.tif", "camera_phases.tif", f"movie.{movie}", "tips.csv"):  # fmt: skip
        q = path / name
        if q.is_dir() and not name.endswith(".zarr"):
            raise InputError(
                f"out={str(q)!r} is not allowed: it is a directory (give a file name)"
            )
    return path


def strobe_figure(run: LatticeRun, summary: dict[str, Any], path: str | os.PathLike) -> Path:
    """PNG (300 dpi, plus a PDF) of k consecutive strobe height frames and the domains with tips.

    Page-wide (7 inch) whatever k: the panels shrink as k grows.
    """
    from ..patterns.analysis import label_domains
    from ..plotting.figure import close_figure, new_figure, save_figure

    k = max(1, int(summary["k"]))
    grid = run.strobe_grid()
    nc = grid.shape[0]
    nshow = min(k, nc)
    R = run.params.container_radius * 100.0
    ext = (-R, R, -R, R)
    w = 7.0 / (nshow + 1)
    fig, axes = new_figure((7.0, 0.95 * w + 0.95), 1, nshow + 1, layout="constrained")
    vmax = float(np.nanmax(grid[-nshow:])) * 1e3 if nc else 1.0
    for j in range(nshow):
        c = nc - nshow + j
        ax = axes[j]
        im = ax.imshow(grid[c] * 1e3, origin="lower", extent=ext, cmap="gray", vmin=0, vmax=vmax)
        ax.set_title(f"cycle {c}: height (mm)", fontsize=7)
        ax.set_xlabel("x (cm)")
    fig.colorbar(im, ax=axes[nshow - 1], shrink=0.8, label="height (mm)")
    axes[0].set_ylabel("y (cm)")
    ax = axes[nshow]
    if k >= 2 and nc >= k:
        A = order_parameter(grid, nc - 1, k)
        lab = label_domains(A, k, mask=np.isfinite(grid[-1])).astype(float)
        lab[lab < 0] = np.nan
    else:
        lab = np.where(np.isfinite(grid[-1]), 0.0, np.nan)
    ax.imshow(lab, origin="lower", extent=ext, cmap="viridis", vmin=0, vmax=max(k - 1, 1))
    n = run.geo.size
    scale = 2 * R / n
    for tr in summary.get("tracks", []):
        if tr["alive"] and len(tr["t"]):
            ax.plot(np.asarray(tr["x"]) * scale, np.asarray(tr["y"]) * scale, "-", lw=0.8, c="w")
            ax.plot(
                tr["x"][-1] * scale,
                tr["y"][-1] * scale,
                "o",
                ms=4,
                color="r" if tr["charge"] > 0 else "c",
            )
    rot = summary.get("rotation_frequency_hz", float("nan"))
    title = f"phases (k={k}), {summary['n_domains']} domains, {summary['n_tips']} tips"
    if rot is not None and math.isfinite(rot):
        title += f"\nf_rot = {rot:.3g} Hz"
    ax.set_title(title, fontsize=7)
    ax.set_xlabel("x (cm)")
    sp = summary.get("mean_front_speed_m_per_s", float("nan"))
    sp_txt = f"{sp * 1e3:.3g} mm/s" if sp is not None and math.isfinite(sp) else "none"
    fig.suptitle(
        f"lattice of bouncing columns, {n}x{n}, f = {run.f:g} Hz, \u0393 = {run.gamma:g}, "
        f"{nc} cycles; kink speed {sp_txt}",
        fontsize=8,
    )
    try:
        save_figure(fig, path)
    finally:
        close_figure(fig)
    return Path(path)


def write_outputs(
    run: LatticeRun,
    summary: dict[str, Any],
    out: str | os.PathLike,
    *,
    movie: str = "gif",
    fields: str = "nc",
    camera_noise: float = 0.03,
) -> dict[str, str]:
    """Write all outputs of a run into ``out`` (created); return kind -> path."""
    import xarray as xr

    from ..base.io import make_folder
    from ..base.version import __version__
    from ..patterns.io import atomic_path, to_uint8, write_json, write_movie, write_tiff_stack

    out = check_out(out, movie, fields)
    make_folder(out)  # removed again if an all-or-nothing run fails before its files land
    grid = run.strobe_grid()
    nc = grid.shape[0]
    k = max(1, int(summary["k"]))
    L = run.params.L
    dc = run.lattice.shear_rupture(run.params)
    paths: dict[str, str] = {}
    paths["png"] = str(strobe_figure(run, summary, out / "strobe.png"))
    last = grid[max(0, nc - N_STROBE) :]
    c_first = max(0, nc - N_STROBE)
    desc = f"wetgranular lattice f={run.f:g}Hz gamma={run.gamma:g} cycles {c_first}.."
    paths["strobe_tiff"] = str(
        write_tiff_stack(out / "strobe.tif", np.nan_to_num(last / L), description=desc)
    )
    cam = camera_frames(last, dc=dc, scale=L, noise=camera_noise, rng=0)
    paths["camera_tiff"] = str(
        write_tiff_stack(out / "camera.tif", cam, description=desc + " camera")
    )
    if run.phase_frames.shape[0]:
        pg = run.geo.to_grid(run.phase_frames)
        pcam = camera_frames(pg, dc=dc, scale=L, noise=camera_noise, rng=1)
        paths["camera_phases_tiff"] = str(
            write_tiff_stack(
                out / "camera_phases.tif",
                pcam,
                description=f"{desc} {run.lattice.frames_per_cycle} frames per cycle from "
                f"cycle {run.phase_start_cycle}",
            )
        )
    step = max(1, nc // 100)
    mv = camera_frames(grid[::step], dc=dc, scale=L, noise=0.0)
    paths["movie"] = str(write_movie(out / f"movie.{movie}", to_uint8(mv, 0, 1)))
    # fields
    a_m = run.geo.spacing
    x = run.geo.x
    snaps = list(range(k - 1, nc, k)) if k >= 2 else []
    ds = xr.Dataset(
        {"height": (("cycle", "y", "x"), grid.astype(np.float32))},
        coords={"cycle": np.arange(nc), "y": x, "x": x},
    )
    ds["height"].attrs.update(
        units="m", long_name="column height above the bottom at the strobe phase"
    )
    if run.strobe_mass is not None:
        thick = run.geo.to_grid(run.strobe_mass) * run.params.h
        ds["layer_thickness"] = (("cycle", "y", "x"), thick.astype(np.float32))
        ds["layer_thickness"].attrs.update(
            units="m", long_name="layer thickness of the column (its mass per area / rho eta)"
        )
    if snaps:
        A = np.stack([order_parameter(grid, c, k) for c in snaps])
        ds = ds.assign_coords(snapshot=np.array(snaps))
        ds["A_real"] = (("snapshot", "y", "x"), A.real.astype(np.float32))
        ds["A_imag"] = (("snapshot", "y", "x"), A.imag.astype(np.float32))
        ds["A_real"].attrs.update(units="1", long_name="order parameter A, real part")
        ds["A_imag"].attrs.update(units="1", long_name="order parameter A, imaginary part")
        ds["snapshot"].attrs.update(units="cycle", long_name="last cycle of the k-cycle window")
    if run.phase_frames.shape[0]:
        fpc = run.lattice.frames_per_cycle
        t = run.phase_start_cycle + np.arange(run.phase_frames.shape[0]) / fpc
        ds = ds.assign_coords(phase_time=t)
        ds["phase_height"] = (("phase_time", "y", "x"), run.geo.to_grid(run.phase_frames))
        ds["phase_height"].attrs.update(units="m", long_name="column height above the bottom")
        ds["mobility"] = (("phase_time", "y", "x"), run.geo.to_grid(run.phase_mobility))
        ds["mobility"].attrs.update(units="1", long_name="fraction of wall cohesion removed")
        ds["phase_time"].attrs.update(units="cycle", long_name="time in drive cycles")
    ds["cycle"].attrs.update(units="cycle", long_name="drive cycle")
    ds["x"].attrs.update(units="m", long_name="x of the column centre")
    ds["y"].attrs.update(units="m", long_name="y of the column centre")
    attrs: dict[str, Any] = {
        "wetgranular_version": __version__,
        "f_hz": run.f,
        "gamma": run.gamma,
        "lattice_spacing_m": a_m,
    }
    for key, val in {**run.params.to_dict(), **run.lattice.to_dict()}.items():
        attrs[key] = "derived" if val is None else val
    for key, val in run.lattice.derived(run.params).items():
        attrs[f"derived_{key}"] = val
    ds.attrs.update({key: (int(v) if isinstance(v, bool) else v) for key, v in attrs.items()})
    fpath = out / f"fields.{fields}"
    if fields == "nc":
        with atomic_path(fpath) as tmp:
            ds.to_netcdf(tmp, engine="h5netcdf")
    else:
        with atomic_path(fpath, directory=True) as tmp:
            from ..base.io import write_zarr

            write_zarr(ds, tmp)
    paths["fields"] = str(fpath)
    lines = ["track,charge,t_cycle,x_m,y_m"]
    for i, tr in enumerate(summary.get("tracks", [])):
        for t, xx, yy in zip(tr["t"], tr["x"], tr["y"], strict=False):
            lines.append(f"{i},{tr['charge']},{t:.6g},{xx * a_m:.6g},{yy * a_m:.6g}")
    with atomic_path(out / "tips.csv") as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    paths["tips"] = str(out / "tips.csv")
    full = {key: v for key, v in summary.items() if key != "tracks"}
    full["files"] = dict(paths, summary=str(out / "summary.json"))
    from ..base.io import json_document

    units = dict(full.get("coupling_units") or {})
    write_json(out / "summary.json", json_document(full, "lattice", units=units))
    paths["summary"] = str(out / "summary.json")
    return paths
