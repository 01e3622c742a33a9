"""One function per experiment command: read, analyse, write the outputs, report.

The command-line interface (``wetgranular strobe|mobility|accel|melt|synth``) only parses
its options and calls one of these; a notebook user calls the same functions.  Each returns a
:class:`Report`: a JSON-ready ``data`` dict (every key with a dimension carries its unit in
its name or in ``data["units"]``) and the text ``lines`` the command prints.

All outputs are checked before any work starts (suffix, existing folder) and written
atomically (temporary file in the target folder, then rename).
"""

from __future__ import annotations

import csv
import logging
import math
import os
import shutil
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError, bad_value
from ..base.io import check_space, reserve_file
from ._io import atomic_path, check_outputs, one_line

__all__ = [
    "Report",
    "FIGURE_SUFFIXES",
    "analyse_strobe",
    "analyse_mobility",
    "analyse_accel",
    "analyse_melt",
    "read_manifest",
    "write_synthetic",
    "SYNTH_KINDS",
    "mobility_dataset",
    "write_table",
]

log = logging.getLogger(__name__)

FIGURE_SUFFIXES = (".png", ".pdf", ".svg")
SYNTH_KINDS = ("observations", "stack", "accel", "accel-sweep", "melt")


@dataclass
class Report:
    """What a command reports: JSON data and the text lines it prints.

    Attributes
    ----------
    data : dict
        JSON-ready results.
    lines : list of str
        Human-readable summary, one line each.
    outputs : list of str
        Files written.
    notes : list of str
        Information the command line prints on stderr (``info: ...``), also with ``--json``.
    """

    data: dict[str, Any]
    lines: list[str] = field(default_factory=list)
    outputs: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def __repr__(self) -> str:
        head = self.lines[0] if self.lines else ", ".join(list(self.data)[:4])
        return f"Report({head!r}, outputs={self.outputs})"


def _timing(src, *, fps, f, frames_per_cycle, phase_offset, required=False):
    from .timing import Timing

    return Timing.resolve(
        fps=fps,
        f=f,
        frames_per_cycle=frames_per_cycle,
        phase_offset=phase_offset,
        recorded_fps=getattr(src, "fps", None),
        source=f"the stack {src.name!r}",
        required=required,
    )


def write_table(path: str | os.PathLike, columns: dict[str, Sequence]) -> Path:
    """Write a CSV table atomically; the column names carry the units (``gamma``, ``f_Hz``).

    Parameters
    ----------
    path : str or os.PathLike
        Output ``.csv``.
    columns : dict
        Column name -> values (all of one length).

    Returns
    -------
    pathlib.Path
        The written file.
    """
    names = list(columns)
    n = {len(v) for v in columns.values()}
    if len(n) > 1:
        raise ValueError(f"columns of different lengths: {n}")
    with atomic_path(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in zip(*columns.values(), strict=True):
            w.writerow([f"{x:.9g}" if isinstance(x, float) else x for x in row])
    return Path(path)


# ---------------------------------------------------------------------------------- strobe
def analyse_strobe(
    stack,
    *,
    fps: float | None = None,
    f: float | None = None,
    frames_per_cycle: float | None = None,
    phase_offset: float = 0.0,
    phase: float | None = None,
    phase_index: int = 0,
    max_period: int = 6,
    max_cycles: int | None = None,
    average_figure: str | os.PathLike | None = None,
    px_size: float | None = None,
) -> Report:
    """Stroboscopic periodicity k of a stack (``wetgranular strobe``).

    Parameters
    ----------
    stack : path, array or FrameSource
        The recording.
    fps, f, frames_per_cycle, phase_offset
        Timing of the frames (:func:`~wetgranular.experiment.strobe.strobe_timing`): with none
        of them and no frame rate in the file an error names the ways to give it (the stack
        is never silently taken as stroboscopic); ``frames_per_cycle=1`` for a stack that is
        (the report then says so: ``data["note"]``, ``notes``).
    phase : float, optional
        Drive phase sampled in every cycle (cycles, in [0, 1)).
    phase_index : int
        Frame of each cycle, for a whole number of frames per cycle.
    max_period : int
        Largest period tried (cycles).
    max_cycles : int, optional
        Use at most this many cycles.
    average_figure : path, optional
        Figure of one stroboscopic frame and the k-cycle average.
    px_size : float, optional
        Pixel size (m) for the figure's axes.

    Returns
    -------
    Report
        ``period``, ``confidence``, ``cycles``, the timing, ``stroboscopic`` and
        ``lag_differences``.

    Raises
    ------
    InputError
        Without timing (see above), and for a bad value of any option.
    """
    from .figures import new_axes, plot_image, save_figure
    from .images import opened
    from .strobe import (
        ALREADY_STROBOSCOPIC,
        auto_block,
        cycle_average,
        lag_differences,
        strobe_frames,
        strobe_period,
        strobe_timing,
    )

    check_outputs(
        ("figure", average_figure, FIGURE_SUFFIXES),
        inputs={"stack": stack} if isinstance(stack, (str, os.PathLike)) else None,
    )
    outputs = []
    with opened(stack) as src:
        timing = strobe_timing(
            f"the stack {src.name!r}",
            fps=fps,
            f=f,
            frames_per_cycle=frames_per_cycle,
            phase_offset=phase_offset,
            recorded_fps=getattr(src, "fps", None),
        )
        blk = auto_block(src.frame_shape)
        opts = dict(timing=timing, phase=phase, phase_index=phase_index)
        frames = strobe_frames(src, max_cycles=max_cycles, block=blk, **opts)
        n_cycles = frames.shape[0]
        k, conf = strobe_period(frames, max_period, block=1)
        lags = lag_differences(frames, min(max_period, frames.shape[0] - 1), block=1)
        if average_figure:
            full = strobe_frames(src, max_cycles=max(k, 1), **opts)
            avg = cycle_average(full, k)
            fig, axes = new_axes(figsize=(9, 4), ncols=2)
            plot_image(full[0], axes[0], title="stroboscopic frame 0", px_size=px_size)
            plot_image(
                avg[0], axes[1], title=f"average of {k} consecutive cycles", px_size=px_size
            )
            fig.suptitle(f"{Path(str(src.name)).name}: period k = {k}", fontsize=10)
            outputs += save_figure(fig, average_figure)
        name = src.name
    data = {
        "stack": str(name),
        "period": k,
        "period_unit": "drive cycles",
        "confidence": conf,
        "cycles": n_cycles,
        "frames_per_cycle": timing.frames_per_cycle,
        "phase_index": phase_index,
        "phase_cycles": phase,
        "timing": timing.to_dict(),
        "stroboscopic": timing.stroboscopic,
        "lag_differences": [float(x) for x in lags],
        "units": {"lag_differences": "intensity^2 (coarse-grained, mean removed)"},
        "outputs": outputs,
    }
    notes = []
    if timing.stroboscopic:
        data["note"] = ALREADY_STROBOSCOPIC
        notes.append(ALREADY_STROBOSCOPIC)
    where = "" if timing.stroboscopic else f", {timing.frames_per_cycle:.4g} frames per cycle"
    line = (
        f"period k = {k} cycles (confidence {conf:.2f}) from {n_cycles} stroboscopic frames{where}"
    )
    return Report(data, [line] + [f"wrote {o}" for o in outputs], outputs, notes)


# ---------------------------------------------------------------------------------- mobility
def mobility_dataset(
    maps: np.ndarray,
    *,
    bead_px: int,
    grouping: str = "all",
    normalized: bool = False,
    px_size: float | None = None,
    attrs: dict | None = None,
):
    """Mobility map(s) as a self-describing :class:`xarray.Dataset`.

    Parameters
    ----------
    maps : numpy.ndarray
        (M', N') or (groups, M', N') maps.
    bead_px : int
        Bead diameter d (px); map pixel (i, j) covers frame pixels i..i+d, j..j+d.
    grouping : {"all", "cycle", "phase_bin"}
        What the first axis of a stack of maps is.
    normalized : bool
        Correlation coefficients (dimensionless) instead of raw products (intensity^2).
    px_size : float, optional
        Pixel size (m): the x, y coordinates are then the window centres in mm.
    attrs : dict, optional
        Extra attributes (source, options, version).

    Returns
    -------
    xarray.Dataset
        Variable ``mobility`` with units and long names on it and on every coordinate.
    """
    import xarray as xr

    arr = np.asarray(maps)
    dims = ("y", "x") if arr.ndim == 2 else (grouping, "y", "x")
    da = xr.DataArray(arr, dims=dims, name="mobility")
    da.attrs.update(
        units="1" if normalized else "intensity^2",
        long_name="local correlation of consecutive frames"
        if normalized
        else "box sum of I_t * I_t+dt over (d+1)^2 pixels",
    )
    ds = da.to_dataset()
    half = bead_px / 2.0
    for dim in ("y", "x"):
        pix = np.arange(ds.sizes[dim]) + half
        if px_size:
            ds = ds.assign_coords({dim: pix * px_size * 1e3})
            ds[dim].attrs.update(units="mm", long_name=f"{dim} of the window centre")
        else:
            ds = ds.assign_coords({dim: pix})
            ds[dim].attrs.update(units="pixel", long_name=f"{dim} of the window centre")
    if arr.ndim == 3:
        ds = ds.assign_coords({grouping: np.arange(arr.shape[0])})
        ds[grouping].attrs.update(
            units="1",
            long_name="drive cycle" if grouping == "cycle" else "drive phase bin",
        )
    ds.attrs.update(attrs or {})
    if px_size:
        ds.attrs["px_size_m"] = float(px_size)
    return ds


def analyse_mobility(
    stack,
    bead_px: int,
    *,
    fps: float | None = None,
    f: float | None = None,
    frames_per_cycle: float | None = None,
    phase_offset: float = 0.0,
    dt: int = 1,
    per_cycle: bool = False,
    phase_bins: int | None = None,
    normalized: bool = False,
    start: int = 0,
    stop: int | None = None,
    figure: str | os.PathLike | None = None,
    npy: str | os.PathLike | None = None,
    nc: str | os.PathLike | None = None,
    px_size: float | None = None,
    raw_scale: bool = False,
    progress: Callable[[int, int], None] | None = None,
    title: str | None = None,
) -> Report:
    """Mobility map(s) of a stack and their outputs (``wetgranular mobility``).

    Parameters
    ----------
    stack : path, array or FrameSource
        The recording.
    bead_px : int
        Bead diameter d (px).
    fps, f, frames_per_cycle, phase_offset
        Timing; needed for ``per_cycle`` and ``phase_bins``.
    dt : int
        Frame lag of the pairs (frames).
    per_cycle : bool
        One map per drive cycle.
    phase_bins : int, optional
        One map per drive-phase bin (averaged over all cycles).
    normalized : bool
        Local correlation coefficient instead of C.
    start, stop : int
        Frame range.
    figure, npy, nc : path, optional
        Figure, ``.npy`` array (memory-mapped while computed for per-cycle maps) and
        NetCDF dataset.
    px_size : float, optional
        Pixel size (m): millimetre axes and coordinates.
    raw_scale : bool
        Colour bar in raw units (intensity^2) instead of C / <C>.
    progress : callable, optional
        ``progress(done, total)`` in frame pairs.
    title : str, optional
        Figure title.

    Returns
    -------
    Report
        Map shape, statistics (``units`` map), timing and outputs.
    """
    from ..base.version import __version__
    from .figures import new_axes, plot_maps, plot_mobility, save_figure
    from .images import opened
    from .mobility import mobility_stack, pair_groups

    if not (figure or npy or nc):
        raise InputError("no output requested: give --figure FILE, --npy FILE and/or --nc FILE")
    check_outputs(
        ("figure", figure, FIGURE_SUFFIXES),
        ("npy", npy, (".npy",)),
        ("nc", nc, (".nc",)),
        inputs={"stack": stack} if isinstance(stack, (str, os.PathLike)) else None,
    )
    grouping = "cycle" if per_cycle else ("phase_bin" if phase_bins is not None else "all")
    outputs: list[str] = []
    with opened(stack) as src:
        wanted = grouping != "all" or any(x is not None for x in (fps, f, frames_per_cycle))
        timing = (
            _timing(
                src,
                fps=fps,
                f=f,
                frames_per_cycle=frames_per_cycle,
                phase_offset=phase_offset,
                required=grouping != "all",
            )
            if wanted
            else None  # the mean map over all pairs needs no cycles
        )
        if timing is not None and frames_per_cycle is not None and fps is None and f is None:
            timing = None  # cycles given by their length alone start at frame ``start``
        opts = dict(
            dt=dt,
            frames_per_cycle=frames_per_cycle if timing is None else None,
            per_cycle=per_cycle,
            phase_bins=phase_bins,
            normalized=normalized,
            start=start,
            stop=stop,
            timing=timing,
        )
        *_, shape = pair_groups(src, bead_px, **opts)
        nbytes = 8.0 * math.prod(shape)
        check_space([("npy", npy, nbytes + 128), ("nc", nc, nbytes + 65536)])
        if npy and grouping != "all":
            # large per-cycle output: straight into a memory-mapped .npy (temporary name),
            # whose blocks are reserved first: a full disk is an error here, never a SIGBUS
            with atomic_path(npy, name="npy") as tmp:
                mm = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.float64, shape=shape)
                reserve_file(tmp)
                maps = mobility_stack(src, bead_px, out=mm, progress=progress, **opts)
                maps.flush()
            maps = np.load(npy, mmap_mode="r")
            outputs.append(str(npy))
        else:
            maps = mobility_stack(src, bead_px, progress=progress, **opts)
            if npy:
                with atomic_path(npy, name="npy") as tmp, open(tmp, "wb") as fh:
                    np.save(fh, maps)
                outputs.append(str(npy))
        tinfo = None if timing is None else timing.to_dict()
        if nc:
            ds = mobility_dataset(
                np.asarray(maps),
                bead_px=int(bead_px),
                grouping=grouping,
                normalized=normalized,
                px_size=px_size,
                attrs=dict(
                    source=str(src.name),
                    bead_px=int(bead_px),
                    dt=int(dt),
                    frames_per_cycle=float(
                        timing.frames_per_cycle if timing else (frames_per_cycle or 0)
                    ),
                    fps=float((timing.fps if timing else None) or 0),
                    f_Hz=float((timing.f if timing else None) or 0),
                    normalized=int(normalized),
                    start=int(start),
                    wetgranular_version=__version__,
                ),
            )
            with atomic_path(nc, name="nc") as tmp:
                ds.to_netcdf(tmp, engine="h5netcdf")
            outputs.append(str(nc))
        if figure:
            label = title or f"mobility of {Path(str(src.name)).name}, d = {bead_px} px"
            if grouping != "all":
                fig = plot_maps(
                    np.asarray(maps),
                    normalized=normalized,
                    title="cycle" if per_cycle else "phase bin",
                    px_size=px_size,
                    raw_scale=raw_scale,
                )
                fig.suptitle(label, fontsize=10)
            else:
                fig, ax = new_axes()
                plot_mobility(
                    maps,
                    ax,
                    normalized=normalized,
                    title=label,
                    px_size=px_size,
                    raw_scale=raw_scale,
                )
            outputs += save_figure(fig, figure)
        n_frames, frame_shape, name = len(src), src.frame_shape, src.name
    m = np.asarray(maps)
    unit = "1" if normalized else "intensity^2"
    data = {
        "stack": str(name),
        "frames": n_frames,
        "frame_shape_px": list(frame_shape),
        "bead_px": bead_px,
        "grouping": grouping,
        "map_shape": list(m.shape),
        "mean": float(np.mean(m)),
        "min": float(np.min(m)),
        "max": float(np.max(m)),
        "px_size_m": px_size,
        "timing": tinfo,
        "units": {"mean": unit, "min": unit, "max": unit},
        "outputs": outputs,
    }
    line = f"mobility map(s) {tuple(m.shape)} from {n_frames} frames; wrote " + ", ".join(outputs)
    return Report(data, [line], outputs)


# ---------------------------------------------------------------------------------- accel
def _trace_files(traces: Sequence[str]) -> list[str]:
    if len(traces) == 1 and Path(traces[0]).is_dir():
        folder = Path(traces[0])
        files = sorted(
            str(p)
            for p in folder.iterdir()
            if p.suffix.lower() in (".csv", ".npy")
            and p.name != "manifest.csv"
            and not p.name.startswith(".")
        )
        if not files:
            raise InputError(
                f"traces={str(folder)!r} is not allowed: the folder holds no .csv/.npy traces"
            )
        return files
    return [str(t) for t in traces]


def analyse_accel(
    traces: Sequence[str],
    f: float,
    *,
    unit: str = "m/s^2",
    harmonics: int = 5,
    refine: bool = False,
    min_ratio: float = 1.5,
    figure: str | os.PathLike | None = None,
    table: str | os.PathLike | None = None,
) -> Report:
    """Gamma and noise level of accelerometer traces; the gas transition of a sweep.

    Parameters
    ----------
    traces : sequence of str
        Trace files (CSV/NPY) or one folder of them; several make a sweep.
    f : float
        Drive frequency (Hz).
    unit : {"m/s^2", "g"}
        Acceleration unit of the files.
    harmonics : int
        Harmonics removed with the drive.
    refine : bool
        Refine f within +-1 %.
    min_ratio : float
        Noise jump counted if >= this.
    figure : path, optional
        Figure of noise against Gamma (sweep only).
    table : path, optional
        CSV table of the sweep (``trace,gamma,gamma_err,noise_g,f_Hz``).

    Returns
    -------
    Report
        Per-trace fits and (sweep) the transition.
    """
    from .accel import fit_drive, gas_transition, load_trace
    from .figures import new_axes, plot_transition, save_figure

    if not (f > 0):
        raise bad_value("f", f, "a frequency > 0 (Hz)")
    if isinstance(harmonics, bool) or int(harmonics) != harmonics or harmonics < 1:
        raise bad_value("harmonics", harmonics, "a whole number >= 1")
    if unit not in ("m/s^2", "g"):
        raise bad_value("unit", unit, "m/s^2 or g")
    check_outputs(
        ("figure", figure, FIGURE_SUFFIXES),
        ("csv", table, (".csv",)),
        inputs={f"trace {t}": t for t in traces},
    )
    files = _trace_files(traces)
    if len(files) == 1 and (figure or table):
        raise InputError("--out and --csv need a sweep (several traces)")
    data = [load_trace(p, unit=unit) for p in files]
    if len(files) == 1:
        fit = fit_drive(*data[0], f, harmonics=harmonics, refine=refine, name=files[0])
        d = {"trace": files[0], **fit.to_dict(), "units": _ACCEL_UNITS}
        line = (
            f"Gamma = {fit.gamma:.4f} +- {fit.gamma_err:.2g}, noise = "
            f"{fit.noise:.4g} g (f = {fit.f:.4f} Hz, {fit.cycles:.1f} cycles)"
        )
        return Report(d, [line])
    fits, tr = gas_transition(
        data, f, harmonics=harmonics, refine=refine, min_ratio=min_ratio, names=files
    )
    outputs: list[str] = []
    if figure:
        fig, ax = new_axes(figsize=(6, 4))
        plot_transition(
            [x.gamma for x in fits],
            [x.noise for x in fits],
            tr,
            ax,
            ylabel="noise level (g)",
            title=f"liquid-to-gas transition, f = {f:g} Hz",
        )
        outputs += save_figure(fig, figure)
    if table:
        write_table(
            table,
            {
                "trace": files,
                "gamma": [x.gamma for x in fits],
                "gamma_err": [x.gamma_err for x in fits],
                "noise_g": [x.noise for x in fits],
                "f_Hz": [x.f for x in fits],
            },
        )
        outputs.append(str(table))
    d = {
        "steps": [{"trace": n, **x.to_dict()} for n, x in zip(files, fits, strict=True)],
        "gas_transition": tr.to_dict(),
        "units": _ACCEL_UNITS,
        "outputs": outputs,
    }
    lines = [f"{n}: Gamma = {x.gamma:.4f}, noise = {x.noise:.4g} g" for n, x in zip(files, fits)]
    word = "" if tr.significant else " (not significant)"
    lines.append(
        f"liquid-to-gas transition at Gamma = {tr.gamma:.3f} +- "
        f"{tr.uncertainty:.3f} (noise x{tr.ratio:.2f}){word}"
    )
    lines += [f"wrote {o}" for o in outputs]
    return Report(d, lines, outputs)


_ACCEL_UNITS = {
    "gamma": "1",
    "gamma_err": "1",
    "noise": "g (9.81 m/s^2)",
    "f": "Hz",
    "level_below": "g",
    "level_above": "g",
    "phase": "rad",
    "offset": "g",
    "harmonics": "g",
    "sample_rate": "1/s",
    "samples": "1",
}


# ---------------------------------------------------------------------------------- melt
def read_manifest(path: str | os.PathLike) -> tuple[list[str], np.ndarray]:
    """Read a manifest CSV with columns ``gamma,path`` (paths relative to its folder).

    Returns
    -------
    files : list of str
        Stack paths.
    gammas : numpy.ndarray
        Gamma of each stack.
    """
    path = Path(path)
    try:
        rows = list(
            csv.DictReader(
                [
                    r
                    for r in path.read_text(encoding="utf-8-sig").splitlines()
                    if r.strip() and not r.lstrip().startswith("#")
                ]
            )
        )
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"manifest={str(path)!r} cannot be read: {one_line(exc)}") from None
    if not rows or not {"gamma", "path"} <= set(rows[0]):
        raise InputError(f"manifest={str(path)!r}: columns gamma,path are required")
    files, gammas = [], []
    for i, r in enumerate(rows, start=2):
        try:
            gammas.append(float(r["gamma"]))
        except (TypeError, ValueError):
            raise InputError(f"{path} line {i}: gamma={r['gamma']!r} is not a number") from None
        files.append(str(path.parent / r["path"]))
    return files, np.array(gammas)


def analyse_melt(
    stacks: Sequence[str],
    gamma=None,
    *,
    min_ratio: float = 1.5,
    figure: str | os.PathLike | None = None,
    table: str | os.PathLike | None = None,
    fps: float | None = None,
    f: float | None = None,
    frames_per_cycle: float | None = None,
    phase: float = 0.0,
) -> Report:
    """Melting indicator per Gamma step and the solid-to-liquid Gamma (``wetgranular melt``).

    Parameters
    ----------
    stacks : sequence of str
        One stack per Gamma step, or one manifest CSV (``gamma,path``).
    gamma : array_like, optional
        Gamma of each stack (not with a manifest).
    min_ratio : float
        Jump counted if >= this.
    figure, table : path, optional
        Figure of the indicator against Gamma; CSV table ``stack,gamma,indicator``.
    fps, f, frames_per_cycle : float, optional
        Timing of high-speed stacks: the indicator then compares frames at the same drive
        phase of consecutive cycles (the shaking itself is not counted as melting).
    phase : float
        Drive phase compared (cycles).

    Returns
    -------
    Report
        Indicator per step and the transition.
    """
    from .figures import new_axes, plot_transition, save_figure
    from .transitions import melting_transition

    check_outputs(
        ("figure", figure, FIGURE_SUFFIXES),
        ("csv", table, (".csv",)),
        inputs={f"stack {t}": t for t in stacks},
    )
    if len(stacks) == 1 and str(stacks[0]).lower().endswith(".csv"):
        if gamma is not None:
            raise InputError("--gamma is not allowed with a manifest (it holds the Gamma values)")
        files, g = read_manifest(stacks[0])
    else:
        if gamma is None:
            raise InputError(
                "--gamma is required (one value per stack) unless a manifest CSV is given"
            )
        files, g = [str(s) for s in stacks], np.asarray(gamma, dtype=float).ravel()
        if g.size != len(files):
            raise bad_value("gamma", g.tolist(), f"{len(files)} values, one per stack")
    timed = any(x is not None for x in (fps, f, frames_per_cycle))
    ind, tr = melting_transition(
        files,
        g,
        min_ratio=min_ratio,
        timing=dict(fps=fps, f=f, frames_per_cycle=frames_per_cycle, phase=phase)
        if timed
        else None,
    )
    outputs: list[str] = []
    if figure:
        fig, ax = new_axes(figsize=(6, 4))
        plot_transition(
            g,
            ind,
            tr,
            ax,
            ylabel="melting indicator <|dI|>/<I>",
            title="solid-to-liquid transition",
        )
        outputs += save_figure(fig, figure)
    if table:
        write_table(table, {"stack": files, "gamma": list(map(float, g)), "indicator": ind})
        outputs.append(str(table))
    data = {
        "steps": [
            {"stack": s, "gamma": float(x), "indicator": float(v)}
            for s, x, v in zip(files, g, ind, strict=True)
        ],
        "melting_transition": tr.to_dict(),
        "compared": "same drive phase of consecutive cycles" if timed else "consecutive frames",
        "units": {
            "gamma": "1",
            "indicator": "1 (mean |dI| / mean I)",
            "level_below": "1 (mean |dI| / mean I)",
            "level_above": "1 (mean |dI| / mean I)",
        },
        "outputs": outputs,
    }
    word = "" if tr.significant else " (not significant)"
    lines = [
        f"solid-to-liquid transition at Gamma = {tr.gamma:.3f} +- "
        f"{tr.uncertainty:.3f} (indicator x{tr.ratio:.2f}){word}"
    ] + [f"wrote {o}" for o in outputs]
    return Report(data, lines, outputs)


# ---------------------------------------------------------------------------------- synth
def _atomic_dir(final: Path) -> Path:
    """Create a temporary sibling folder (shared output checks of ``wetgranular.base.io``)."""
    from ..base.io import check_output, recover, temp_path

    check_output(final, "out", folder=True)
    if final.exists() and any(final.iterdir()):
        raise InputError(f"out={str(final)!r} is not allowed: the folder exists and is not empty")
    recover(final)
    return temp_path(final, directory=True)


def _write_trace(path: Path, t: np.ndarray, a: np.ndarray) -> None:
    with open(path, "w", newline="") as fh:
        fh.write("t_s,a_m_s2\n")
        np.savetxt(fh, np.column_stack([t, a]), delimiter=",", fmt="%.9g")


def _positive_int(name: str, value: int, low: int = 1) -> int:
    if isinstance(value, bool) or int(value) != value or value < low:
        raise bad_value(name, value, f"a whole number >= {low}")
    return int(value)


def write_synthetic(
    kind: str,
    out: str | os.PathLike,
    *,
    seed: int = 0,
    period: int = 2,
    cycles: int = 12,
    frames_per_cycle: float = 10,
    fps: float | None = None,
    size: int = 96,
    bead_px: int = 4,
    dtype: str = "uint8",
    f: float = 60.0,
    gamma: float | None = None,
    gammas: np.ndarray | None = None,
    gamma_gas: float = 15.2,
    gamma_melt: float = 6.6,
    duration: float = 0.5,
    observations: dict | None = None,
) -> Report:
    """Write synthetic data with known ground truth (``wetgranular synth KIND``).

    Parameters
    ----------
    kind : {"observations", "stack", "accel", "accel-sweep", "melt"}
        What to write.
    out : path
        Output file (``.csv``; ``.tif``/``.npy``/``.cih`` for stacks) or folder (sweeps).
    seed : int
        Random seed.
    period, cycles, frames_per_cycle, size, bead_px, dtype
        Stack options (:func:`~wetgranular.experiment.synthetic_stack`).
    fps : float, optional
        Stack frame rate (frames/s): frames_per_cycle becomes fps / f and the file records
        the rate (ImageJ TIFF frame interval, Photron .cih record rate).
    f : float
        Drive frequency (Hz) of stacks with ``fps`` and of accelerometer traces.
    gamma, gammas, gamma_gas, gamma_melt, duration
        Accelerometer and melting options.
    observations : dict, optional
        Keyword arguments of :func:`~wetgranular.experiment.synthetic.model_observations`
        (``preset``, ``frequencies``, ``offset``, ``hysteresis``, ``jitter``, ...); without
        them (or with only ``step``, ``hysteresis``, ``jitter``: keyword arguments of
        :func:`~wetgranular.experiment.synthetic_observations`) the observation table comes
        from :data:`PLANTED_BOUNDARIES`.

    Returns
    -------
    Report
        What was written.
    """
    from .synthetic import (
        synthetic_accel_sweep,
        synthetic_accel_trace,
        synthetic_melting,
        synthetic_observations,
        synthetic_stack,
    )

    if kind not in SYNTH_KINDS:
        raise bad_value("kind", kind, "one of " + ", ".join(SYNTH_KINDS))
    outp = Path(out)
    data: dict[str, Any] = {"kind": kind, "out": str(out), "seed": seed}
    if kind == "observations":
        from .observations import write_observations

        check_outputs(("out", out, (".csv",)))
        from .synthetic import check_table

        o = observations or {}
        sweeps = 4 * len(o.get("frequencies", (0,) * 4))
        rows = check_table(4.0, 40.0, o.get("step", 0.5), sweeps)  # memory and time first
        check_space([("out", out, 40.0 * rows + 4096)])
        if observations is not None and "preset" in observations:
            from .synthetic import model_observations

            obs = model_observations(rng=seed, **observations)
            data["planted"] = obs.planted
        else:  # the planted boundaries, with the sweep options given (step, hysteresis, ...)
            obs = synthetic_observations(rng=seed, **(observations or {}))
        write_observations(obs, outp)
    elif kind == "stack":
        check_outputs(("out", out, (".tif", ".tiff", ".npy", ".cih")))
        if outp.suffix.lower() == ".cih":  # its .mraw data beside it is an output as well
            check_outputs(("out", outp.with_suffix(".mraw"), (".mraw",)))
        _positive_int("period", period)
        _positive_int("cycles", cycles)
        if fps is not None:
            if not (fps > 0 and f > 0):
                raise bad_value("fps", fps, "a frame rate > 0 (frames/s) with --f > 0")
            frames_per_cycle = fps / f
        itemsize = {"uint8": 1, "uint16": 2}.get(str(dtype), 4)
        frames = float(cycles) * float(frames_per_cycle)
        if math.isfinite(frames) and frames > 0:  # else synthetic_stack says what is wrong
            from ..base.limits import check_memory

            # the memory first (as synthetic_stack checks it), then the disk
            check_memory(
                "size", float(size) ** 2 * (frames * 16 + 64), value=size, what="the stack"
            )
            check_space([("out", out, (frames + 1) * size * size * itemsize + 65536)])
        s = synthetic_stack(
            (size, size),
            cycles=cycles,
            frames_per_cycle=frames_per_cycle,
            period=period,
            bead_px=bead_px,
            dtype=dtype,
            rng=seed,
        )
        data.update(
            frames=int(s.frames.shape[0]),
            frames_per_cycle=s.frames_per_cycle,
            period=s.period,
            fps_frames_per_s=fps,
            f_Hz=f if fps is not None else None,
        )
        suffix = outp.suffix.lower()
        if suffix == ".cih":
            _write_photron(outp, s.frames, fps)
        else:
            with atomic_path(outp) as tmp:
                if suffix == ".npy":
                    with open(tmp, "wb") as fh:
                        np.save(fh, s.frames)
                else:
                    import tifffile

                    if fps is not None and s.frames.dtype != np.float32:
                        tifffile.imwrite(
                            tmp, s.frames, imagej=True, metadata={"finterval": 1.0 / fps}
                        )
                    else:
                        tifffile.imwrite(tmp, s.frames, photometric="minisblack")
    elif kind == "accel":
        check_outputs(("out", out, (".csv", ".npy")))
        t, a = synthetic_accel_trace(
            f, 12.0 if gamma is None else gamma, duration=duration, rng=seed
        )
        with atomic_path(outp) as tmp:
            if outp.suffix.lower() == ".npy":
                with open(tmp, "wb") as fh:
                    np.save(fh, np.column_stack([t, a]))
            else:
                _write_trace(tmp, t, a)
    else:
        tmp = _atomic_dir(outp)
        try:
            gs = np.asarray(
                gammas
                if gammas is not None
                else (
                    np.arange(10, 20.0001, 0.5)
                    if kind == "accel-sweep"
                    else np.arange(4, 9.0001, 0.25)
                ),
                dtype=float,
            )
            names = []
            if kind == "accel-sweep":
                traces = synthetic_accel_sweep(f, gs, gamma_gas, duration=duration, rng=seed)
                for i, (t, a) in enumerate(traces):
                    names.append(f"trace_{i:03d}.csv")
                    _write_trace(tmp / names[-1], t, a)
            else:
                import tifffile

                stacks = synthetic_melting(
                    gs, gamma_melt, shape=(size, size), bead_px=bead_px, rng=seed
                )
                for i, s in enumerate(stacks):
                    names.append(f"stack_{i:03d}.tif")
                    tifffile.imwrite(tmp / names[-1], s, photometric="minisblack")
            with open(tmp / "manifest.csv", "w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(["gamma", "path"])
                for g_, n in zip(gs, names, strict=True):
                    w.writerow([f"{g_:.6g}", n])
            from ..base.io import commit

            commit(tmp, outp)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
    return Report(data, [f"wrote {out}"], [str(out)])


def _write_photron(path: Path, frames: np.ndarray, fps: float | None) -> None:
    """Write a Photron .cih + .mraw pair with pyMRAW (8 or 16 bit), atomically."""
    import warnings

    import pyMRAW

    if frames.dtype not in (np.uint8, np.uint16):
        raise bad_value("dtype", str(frames.dtype), "uint8 or uint16 for a Photron .cih file")
    bits = 8 if frames.dtype == np.uint8 else 16
    folder = path.parent if str(path.parent) else Path(".")
    tmpdir = Path(tempfile.mkdtemp(prefix=f".{path.stem}.", dir=folder))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mraw, cih = pyMRAW.save_mraw(
                frames,
                str(tmpdir / path.name),
                bit_depth=bits,
                info_dict={"Record Rate(fps)": f"{fps:g}" if fps else "0"},
            )
        from ._io import umask

        for p in (mraw, cih):
            os.chmod(p, 0o666 & ~umask())
        os.replace(mraw, path.with_suffix(".mraw"))
        os.replace(cih, path)
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
