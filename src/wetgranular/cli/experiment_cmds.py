"""CLI commands of the experiment analysis.

Commands: stability, compare, mobility, strobe, accel, melt, synth.

Every command validates its input once, writes outputs atomically (temporary file in the same
folder, then rename) and reports bad input as one line with exit code 2.
"""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

import numpy as np
import typer

from ..errors import InputError, bad_value, check_values
from ._common import app, echo_json, fail, number_option, parse_float, parse_range


def _save_figure(fig, out: str) -> None:
    from ..experiment._io import atomic_path

    suffix = Path(out).suffix.lower()
    if suffix not in (".png", ".pdf", ".svg", ".jpg", ".jpeg"):
        fail(f"out={out!r} is not allowed: a .png, .pdf, .svg or .jpg file name")
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=120)


def _check_outputs(*outs: tuple, inputs: dict | None = None) -> None:
    """Validate output names up front, before any work is done (shared checks in ``_io``)."""
    from .._io import check_outputs

    check_outputs([o for o in outs if o[1] is not None], inputs=inputs)


FIG = (".png", ".pdf", ".svg", ".jpg", ".jpeg")


def _parse_gammas(text: str) -> np.ndarray:
    if ":" in text:
        return parse_range("gamma", text)
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise bad_value("gamma", text, "start:stop:step or a comma-separated list") from None
    if not vals or len(vals) != len(text.split(",")):
        raise bad_value("gamma", text, "start:stop:step or a comma-separated list")
    return check_values("gamma", vals, low=0.0, high=1000.0, unique=True, shown=text)


def _positive_int(name: str, value: int, low: int = 1) -> int:
    if value < low:
        raise bad_value(name, value, f"a whole number >= {low}")
    return value


# ---------------------------------------------------------------------------------- stability
@app.command()
def stability(
    observations: str = typer.Argument(..., help="Observation CSV (docs/experiment.md)."),
    out: str | None = typer.Option(None, "--out", help="Figure file (.png/.pdf/.svg)."),
    json_out: bool = typer.Option(False, "--json", help="Print boundaries as JSON."),
    title: str | None = typer.Option(None, "--title", help="Figure title."),
) -> None:
    """Stability diagram from observations: boundaries, hysteresis, coexistence, figure."""
    from ..experiment import load_observations, plot_stability, stability_diagram

    _check_outputs(("out", out, FIG), inputs={"observations": observations})
    obs = load_observations(observations)
    diag = stability_diagram(obs)
    if out:
        res = plot_stability(diag, title=title)
        _save_figure(res["ax"].figure, out)
    if json_out:
        echo_json(diag.to_dict())
    else:
        for b in diag.boundaries:
            if b.direction != "all":
                continue
            flag = " (censored)" if b.censored else ""
            typer.echo(
                f"f={b.f:g} Hz  {b.state:15s} {b.edge:5s} Gamma = {b.gamma:.3f} +- "
                f"{b.uncertainty:.3f}  ({b.n_runs} runs){flag}"
            )
        for h in diag.hysteresis():
            if h["significant"]:
                typer.echo(
                    f"hysteresis f={h['f']:g} Hz {h['state']} {h['edge']}: up - down = "
                    f"{h['delta']:+.3f} +- {h['uncertainty']:.3f}"
                )
        if out:
            typer.echo(f"wrote {out}")


# ---------------------------------------------------------------------------------- compare
PRESET_OPT = typer.Option(None, "--preset", help="Parameter set (A-D or TOML); repeatable.")


@app.command()
def compare(
    observations: str = typer.Argument(..., help="Observation CSV (docs/experiment.md)."),
    preset: list[str] = PRESET_OPT,
    presets: str | None = typer.Option(None, "--presets", help="Comma-separated sets."),
    experiment_preset: str | None = typer.Option(
        None,
        "--experiment-preset",
        help="Parameter set of the experiment (rows without a preset column; default: first).",
    ),
    gamma: str = typer.Option("5:40:0.1", "--gamma", help="Model Gamma grid start:stop:step."),
    gamma_tilde: str = typer.Option(
        "0.3:5:0.05", "--gamma-tilde", help="Model Gamma~ grid start:stop:step."
    ),
    refine: bool = typer.Option(
        True, "--refine/--no-refine", help="Refine model edges by bisection."
    ),
    out: str | None = typer.Option(None, "--out", help="Figure (.png/.pdf/.svg)."),
    json_out: bool = typer.Option(False, "--json", help="Print the comparison as JSON."),
) -> None:
    """Pattern onsets against the model's class II period-2 and period-3 boundaries.

    Standing waves (k=2) and spirals (k=3) are drawn with the model regions in the
    Gamma - Gamma~ plane for every parameter set given.
    """
    from ..experiment import load_observations
    from ..experiment.compare import compare as run_compare
    from ..experiment.compare import plot_compare

    names = list(preset or [])
    if presets:
        names += [x.strip() for x in presets.split(",") if x.strip()]
    _check_outputs(
        ("out", out, FIG),
        inputs={"observations": observations}
        | {f"preset {n}": n for n in names if n.lower().endswith(".toml")},
    )
    if not names:
        names = ["A"]
    g = parse_range("gamma", gamma)
    gt = parse_range("gamma_tilde", gamma_tilde)
    if g.size < 2:
        fail(f"gamma={gamma!r} is not allowed: a grid start:stop:step of at least 2 values")
    if gt.size < 2 or gt[0] <= 0:
        fail(
            f"gamma_tilde={gamma_tilde!r} is not allowed: a grid start:stop:step of at "
            "least 2 values > 0"
        )
    obs = load_observations(observations)
    comp = run_compare(
        obs, names, experiment_preset=experiment_preset, gamma=g, gamma_tilde=gt, refine=refine
    )
    if out:
        res = plot_compare(comp, title="experiment vs model (class II)")
        _save_figure(res["ax"].figure, out)
    if json_out:
        echo_json(comp.to_dict())
        return
    for m in comp.model:
        gc = "-" if m.gamma_tilde_c is None else f"{m.gamma_tilde_c:.2f}"
        typer.echo(
            f"model {m.preset}: class II period {m.periodicity} from Gamma~ = {gc}, "
            f"lower edge Gamma {m.gamma_low.min():.1f} .. {m.gamma_low.max():.1f}"
        )
    for o in comp.onsets:
        dev = (
            ""
            if not np.isfinite(o.model_low)
            else (f"  model class II low {o.model_low:.2f} (diff {o.deviation:+.2f})")
        )
        typer.echo(
            f"{o.preset} {o.state:15s} f={o.f:g} Hz Gamma~={o.gamma_tilde:.2f}: onset "
            f"{o.onset:.2f} +- {o.onset_err:.2f}{dev}"
        )
    if out:
        typer.echo(f"wrote {out}")


# ---------------------------------------------------------------------------------- mobility
@app.command()
def mobility(
    stack: str = typer.Argument(..., help="TIFF stack, .npy, image folder or video."),
    bead_px: int = number_option(
        "--bead-px", ..., "Bead diameter d in pixels", low=1, integer=True
    ),
    frames_per_cycle: int | None = number_option(
        "--frames-per-cycle",
        None,
        "Frames per drive cycle (needed for --per-cycle)",
        low=1,
        integer=True,
        optional=True,
    ),
    dt: int = number_option("--dt", 1, "Frame lag of the pairs (frames)", low=1, integer=True),
    per_cycle: bool = typer.Option(False, "--per-cycle", help="One map per cycle."),
    normalized: bool = typer.Option(
        False, "--normalized", help="Local correlation coefficient instead of C."
    ),
    start: int = number_option("--start", 0, "First frame", low=0, integer=True),
    stop: int | None = number_option(
        "--stop", None, "Stop frame (exclusive)", low=1, integer=True, optional=True
    ),
    out: str | None = typer.Option(None, "--out", help="Figure (.png/.pdf/.svg)."),
    npy: str | None = typer.Option(None, "--npy", help="Write the map(s) as .npy."),
    nc: str | None = typer.Option(None, "--nc", help="Write the map(s) as NetCDF (.nc)."),
    json_out: bool = typer.Option(False, "--json", help="Print a summary as JSON."),
    progress: bool = typer.Option(False, "--progress", help="Show a progress bar (stderr)."),
) -> None:
    """Mobility map(s) C(x, y) of consecutive frames (model.md section 6)."""
    from ..experiment import mobility_stack, open_frames
    from ..experiment._io import atomic_path
    from ..experiment.figures import new_axes, plot_maps, plot_mobility

    if not (out or npy or nc):
        fail("no output requested: give --out FIGURE, --npy FILE and/or --nc FILE")
    _check_outputs(
        ("out", out, FIG), ("npy", npy, (".npy",)), ("nc", nc, (".nc",)), inputs={"stack": stack}
    )
    if per_cycle and frames_per_cycle is None:
        fail("--per-cycle needs --frames-per-cycle")
    src = open_frames(stack)
    bar = None
    report = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=max(len(src) - dt, 0), unit="pair", desc="mobility", leave=False)

        def report(done: int, total: int) -> None:
            bar.n = done
            bar.refresh()

    try:
        if npy and per_cycle:
            # large per-cycle output: straight into a memory-mapped .npy (temp name)
            from ..experiment.mobility import check_bead_px

            d = check_bead_px(bead_px, src.frame_shape, int(normalized))
            n = (stop if stop is not None else len(src)) - start - dt
            cycles = max(0, (n + (frames_per_cycle or 1) - 1) // (frames_per_cycle or 1))
            shape = (cycles, src.frame_shape[0] - d, src.frame_shape[1] - d)
            with atomic_path(npy) as tmp:
                mm = (
                    np.lib.format.open_memmap(tmp, mode="w+", dtype=np.float64, shape=shape)
                    if cycles > 0
                    else None
                )
                maps = mobility_stack(
                    src,
                    bead_px,
                    dt=dt,
                    frames_per_cycle=frames_per_cycle,
                    per_cycle=True,
                    normalized=normalized,
                    start=start,
                    stop=stop,
                    out=mm,
                    progress=report,
                )
                maps.flush()
        else:
            maps = mobility_stack(
                src,
                bead_px,
                dt=dt,
                frames_per_cycle=frames_per_cycle,
                per_cycle=per_cycle,
                normalized=normalized,
                start=start,
                stop=stop,
                progress=report,
            )
            if npy:
                with atomic_path(npy) as tmp, open(tmp, "wb") as fh:
                    np.save(fh, maps)
        if nc:
            import xarray as xr

            import wetgranular

            dims = ("cycle", "y", "x") if per_cycle else ("y", "x")
            da = xr.DataArray(np.asarray(maps), dims=dims, name="mobility")
            da.attrs.update(
                units="1" if normalized else "intensity^2",
                long_name="local correlation of consecutive frames"
                if normalized
                else "box sum of I_t * I_t+dt over (d+1)^2 pixels",
            )
            ds = da.to_dataset()
            for dim in ("y", "x"):
                ds = ds.assign_coords({dim: np.arange(ds.sizes[dim])})
                ds[dim].attrs.update(units="pixel", long_name=f"{dim} of the window corner")
            if per_cycle:
                ds = ds.assign_coords(cycle=np.arange(ds.sizes["cycle"]))
                ds["cycle"].attrs.update(units="1", long_name="drive cycle")
            ds.attrs.update(
                source=str(stack),
                bead_px=int(bead_px),
                dt=int(dt),
                frames_per_cycle=int(frames_per_cycle or 0),
                normalized=int(normalized),
                start=int(start),
                wetgranular_version=wetgranular.__version__,
            )
            with atomic_path(nc) as tmp:
                ds.to_netcdf(tmp, engine="h5netcdf")
        if out:
            if per_cycle:
                fig = plot_maps(np.asarray(maps), normalized=normalized)
            else:
                fig, ax = new_axes()
                plot_mobility(
                    maps,
                    ax,
                    normalized=normalized,
                    title=f"mobility {Path(stack).name}, d = {bead_px} px",
                )
            _save_figure(fig, out)
    finally:
        if bar is not None:
            bar.close()
        src.close()
    summary = {
        "stack": str(stack),
        "frames": len(src),
        "frame_shape": list(src.frame_shape),
        "bead_px": bead_px,
        "map_shape": list(np.shape(maps)),
        "mean": float(np.mean(maps)),
        "min": float(np.min(maps)),
        "max": float(np.max(maps)),
        "outputs": [x for x in (out, npy, nc) if x],
    }
    if json_out:
        echo_json(summary)
    else:
        typer.echo(
            f"mobility map(s) {tuple(summary['map_shape'])} from {len(src)} frames; "
            "wrote " + ", ".join(summary["outputs"])
        )


# ---------------------------------------------------------------------------------- strobe
@app.command()
def strobe(
    stack: str = typer.Argument(..., help="TIFF stack, .npy, image folder or video."),
    frames_per_cycle: int = number_option(
        "--frames-per-cycle", 1, "Frames per cycle (1: already stroboscopic)", low=1, integer=True
    ),
    phase_index: int = number_option(
        "--phase-index", 0, "Frame of each cycle to use", low=0, integer=True
    ),
    max_period: int = number_option(
        "--max-period", 6, "Largest period tried (cycles)", low=1, high=1000, integer=True
    ),
    max_cycles: int | None = number_option(
        "--max-cycles", None, "Use at most N cycles", low=2, integer=True, optional=True
    ),
    average_out: str | None = typer.Option(
        None, "--average-out", help="Figure of the k-cycle average (contrast enhanced)."
    ),
    json_out: bool = typer.Option(False, "--json", help="Print the result as JSON."),
) -> None:
    """Stroboscopic periodicity k (cycles) of a stack, with a confidence in [0, 1]."""
    from ..experiment import (
        cycle_average,
        lag_differences,
        open_frames,
        strobe_frames,
        strobe_period,
    )
    from ..experiment.figures import new_axes, plot_image
    from ..experiment.strobe import auto_block

    _check_outputs(("average_out", average_out, FIG), inputs={"stack": stack})
    with open_frames(stack) as src:
        # coarse-grain while reading: memory stays small for any number of cycles
        blk = auto_block(src.frame_shape)
        frames = strobe_frames(
            src, frames_per_cycle, phase_index, max_cycles=max_cycles, block=blk
        )
        n_cycles = frames.shape[0]
        k, conf = strobe_period(frames, max_period, block=1)
        D = lag_differences(frames, min(max_period, frames.shape[0] - 1), block=1)
        if average_out:
            full = strobe_frames(src, frames_per_cycle, phase_index, max_cycles=k)
    if average_out:
        avg = cycle_average(full, k)
        frames = full
        fig, axes = new_axes(figsize=(9, 4), ncols=2)
        plot_image(frames[0], axes[0], title="stroboscopic frame 0")
        plot_image(avg[0], axes[1], title=f"average of {k} consecutive cycles")
        _save_figure(fig, average_out)
    res = {
        "stack": str(stack),
        "period": k,
        "confidence": conf,
        "cycles": n_cycles,
        "frames_per_cycle": frames_per_cycle,
        "phase_index": phase_index,
        "lag_differences": [float(x) for x in D],
    }
    if json_out:
        echo_json(res)
    else:
        typer.echo(
            f"period k = {k} cycles (confidence {conf:.2f}) from {n_cycles} stroboscopic frames"
        )


# ---------------------------------------------------------------------------------- accel
TRACES_ARG = typer.Argument(
    ..., help="Trace file(s), CSV or NPY, or one folder of traces; several = a sweep."
)


@app.command()
def accel(
    traces: list[str] = TRACES_ARG,
    f: str = typer.Option(..., "--f", help="Drive frequency (Hz, e.g. 60 or 60Hz)."),
    unit: str = typer.Option("m/s^2", "--unit", help="Acceleration unit of the files: m/s^2|g."),
    harmonics: int = number_option(
        "--harmonics", 5, "Harmonics removed with the drive", low=0, high=100, integer=True
    ),
    refine: bool = typer.Option(False, "--refine", help="Refine f within +-1 %."),
    min_ratio: float = number_option("--min-ratio", 1.5, "Noise jump counted if >= this", low=1.0),
    out: str | None = typer.Option(None, "--out", help="Figure of noise vs Gamma (sweep)."),
    json_out: bool = typer.Option(False, "--json", help="Print the result as JSON."),
) -> None:
    """Gamma and noise level from accelerometer trace(s); with several, the gas transition."""
    from ..experiment import fit_drive, gas_transition, load_trace
    from ..experiment.figures import plot_transition

    freq = parse_float("f", f, "Hz")
    if freq <= 0:
        fail(f"f={f!r} is not allowed: a frequency > 0 (Hz)")
    _positive_int("harmonics", harmonics)
    _check_outputs(("out", out, FIG), inputs={f"trace {t}": t for t in traces})
    if unit not in ("m/s^2", "g"):
        raise bad_value("unit", unit, "m/s^2 or g")
    if len(traces) == 1 and Path(traces[0]).is_dir():
        folder = Path(traces[0])
        traces = sorted(
            str(p)
            for p in folder.iterdir()
            if p.suffix.lower() in (".csv", ".npy")
            and p.name != "manifest.csv"
            and not p.name.startswith(".")
        )
        if not traces:
            fail(f"traces={str(folder)!r} is not allowed: the folder holds no .csv/.npy traces")
    data = [load_trace(p, unit=unit) for p in traces]
    if len(traces) == 1:
        if out:
            fail("--out needs a sweep (several traces)")
        fit = fit_drive(*data[0], freq, harmonics=harmonics, refine=refine, name=traces[0])
        if json_out:
            echo_json({"trace": traces[0], **fit.to_dict()})
        else:
            typer.echo(
                f"Gamma = {fit.gamma:.4f} +- {fit.gamma_err:.2g}, noise = "
                f"{fit.noise:.4g} g (f = {fit.f:.4f} Hz, {fit.cycles:.1f} cycles)"
            )
        return
    fits, tr = gas_transition(
        data, freq, harmonics=harmonics, refine=refine, min_ratio=min_ratio, names=list(traces)
    )
    if out:
        from ..experiment.figures import new_axes

        fig, ax = new_axes(figsize=(6, 4))
        plot_transition(
            [x.gamma for x in fits],
            [x.noise for x in fits],
            tr,
            ax,
            ylabel="noise level (g)",
            title="liquid-to-gas transition",
        )
        _save_figure(fig, out)
    if json_out:
        echo_json(
            {
                "steps": [{"trace": n, **x.to_dict()} for n, x in zip(traces, fits, strict=True)],
                "gas_transition": tr.to_dict(),
            }
        )
    else:
        for n, x in zip(traces, fits, strict=True):
            typer.echo(f"{n}: Gamma = {x.gamma:.4f}, noise = {x.noise:.4g} g")
        word = "" if tr.significant else " (not significant)"
        typer.echo(
            f"liquid-to-gas transition at Gamma = {tr.gamma:.3f} +- "
            f"{tr.uncertainty:.3f} (noise x{tr.ratio:.2f}){word}"
        )


# ---------------------------------------------------------------------------------- melt
def _read_manifest(path: Path) -> tuple[list[str], np.ndarray]:
    from .._io import check_input

    check_input(path, "manifest")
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
        from ..experiment._io import one_line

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


STACKS_ARG = typer.Argument(
    ..., help="One stack per Gamma step, or one manifest CSV with columns gamma,path."
)


@app.command()
def melt(
    stacks: list[str] = STACKS_ARG,
    gamma: str | None = typer.Option(
        None, "--gamma", help="Gamma of the stacks: start:stop:step or a,b,c."
    ),
    min_ratio: float = number_option("--min-ratio", 1.5, "Jump counted if >= this", low=1.0),
    out: str | None = typer.Option(None, "--out", help="Figure of the indicator vs Gamma."),
    json_out: bool = typer.Option(False, "--json", help="Print the result as JSON."),
) -> None:
    """Melting indicator per Gamma step and the solid-to-liquid Gamma."""
    from ..experiment import melting_transition
    from ..experiment.figures import new_axes, plot_transition

    _check_outputs(("out", out, FIG), inputs={f"stack {t}": t for t in stacks})
    if len(stacks) == 1 and stacks[0].lower().endswith(".csv"):
        files, g = _read_manifest(Path(stacks[0]))
        _check_outputs(("out", out, FIG), inputs={f"stack {t}": t for t in files})
        if gamma is not None:
            fail("--gamma is not allowed with a manifest (it holds the Gamma values)")
    else:
        if gamma is None:
            fail("--gamma is required (one value per stack) unless a manifest CSV is given")
        files, g = list(stacks), _parse_gammas(gamma)
        if g.size != len(files):
            fail(f"gamma={gamma!r} is not allowed: {g.size} values for {len(files)} stacks")
    ind, tr = melting_transition(files, g, min_ratio=min_ratio)
    if out:
        fig, ax = new_axes(figsize=(6, 4))
        plot_transition(
            g,
            ind,
            tr,
            ax,
            ylabel="melting indicator <|dI|>/<I>",
            title="solid-to-liquid transition",
        )
        _save_figure(fig, out)
    if json_out:
        echo_json(
            {
                "steps": [
                    {"stack": s, "gamma": float(x), "indicator": float(v)}
                    for s, x, v in zip(files, g, ind, strict=True)
                ],
                "melting_transition": tr.to_dict(),
            }
        )
    else:
        word = "" if tr.significant else " (not significant)"
        typer.echo(
            f"solid-to-liquid transition at Gamma = {tr.gamma:.3f} +- "
            f"{tr.uncertainty:.3f} (indicator x{tr.ratio:.2f}){word}"
        )


# ---------------------------------------------------------------------------------- synth
SYNTH_KINDS = ("observations", "stack", "accel", "accel-sweep", "melt")


def _atomic_dir(final: Path):
    """Create a temporary sibling folder; the caller commits it onto ``final``."""
    from .._io import check_output, recover, temp_path

    check_output(final, "out", folder=True)
    if final.exists() and any(final.iterdir()):
        fail(f"out={str(final)!r} is not allowed: the folder exists and is not empty")
    recover(final)
    return temp_path(final, directory=True)


def _commit_dir(tmp: Path, final: Path) -> None:
    from .._io import commit

    commit(tmp, final)


def _write_trace(path: Path, t: np.ndarray, a: np.ndarray) -> None:
    with open(path, "w", newline="") as fh:
        fh.write("t_s,a_m_s2\n")
        np.savetxt(fh, np.column_stack([t, a]), delimiter=",", fmt="%.9g")


@app.command()
def synth(
    kind: str = typer.Argument(..., help="observations | stack | accel | accel-sweep | melt"),
    out: str = typer.Option(..., "--out", help="Output file (.csv/.tif/.npy) or folder."),
    seed: int = number_option("--seed", 0, "Random seed", low=0, integer=True),
    period: int = number_option(
        "--period", 2, "stack: period k of the mobile regions", low=1, high=100, integer=True
    ),
    cycles: int = number_option(
        "--cycles", 12, "stack: number of cycles", low=1, high=100000, integer=True
    ),
    frames_per_cycle: int = number_option(
        "--frames-per-cycle", 10, "stack: frames/cycle", low=1, high=10000, integer=True
    ),
    size: int = number_option(
        "--size", 96, "stack/melt: frame side (px)", low=8, high=65536, integer=True
    ),
    bead_px: int = number_option(
        "--bead-px", 4, "stack/melt: bead diameter (px)", low=1, high=1000, integer=True
    ),
    dtype: str = typer.Option("uint8", "--dtype", help="stack: uint8 | uint16 | float32."),
    f: str = typer.Option("60", "--f", help="accel: drive frequency (Hz)."),
    gamma: str = typer.Option("12", "--gamma", help="accel: Gamma; sweeps: start:stop:step."),
    gamma_gas: float = number_option(
        "--gamma-gas", 15.2, "accel-sweep: noise jump Gamma", low=0.0, high=1000.0
    ),
    gamma_melt: float = number_option(
        "--gamma-melt", 6.6, "melt: melting Gamma", low=0.0, high=1000.0
    ),
    duration: float = number_option(
        "--duration", 0.5, "accel: trace length (s)", low=0.0, low_open=True, high=1e6, unit="s"
    ),
) -> None:
    """Write synthetic data with known ground truth (for tests, examples and demos)."""
    from ..experiment import (
        synthetic_accel_sweep,
        synthetic_accel_trace,
        synthetic_melting,
        synthetic_observations,
        synthetic_stack,
        write_observations,
    )
    from ..experiment._io import atomic_path

    if kind not in SYNTH_KINDS:
        raise bad_value("kind", kind, "one of " + ", ".join(SYNTH_KINDS))
    outp = Path(out)
    if kind == "observations":
        _check_outputs(("out", out, (".csv",)))
        write_observations(synthetic_observations(rng=seed), outp)
    elif kind == "stack":
        _check_outputs(("out", out, (".tif", ".tiff", ".npy")))
        _positive_int("period", period)
        _positive_int("cycles", cycles)
        _positive_int("frames_per_cycle", frames_per_cycle)
        s = synthetic_stack(
            (size, size),
            cycles=cycles,
            frames_per_cycle=frames_per_cycle,
            period=period,
            bead_px=bead_px,
            dtype=dtype,
            rng=seed,
        )
        with atomic_path(outp) as tmp:
            if outp.suffix.lower() == ".npy":
                with open(tmp, "wb") as fh:
                    np.save(fh, s.frames)
            else:
                import tifffile

                tifffile.imwrite(tmp, s.frames, photometric="minisblack")
    elif kind == "accel":
        _check_outputs(("out", out, (".csv", ".npy")))
        freq = parse_float("f", f, "Hz")
        t, a = synthetic_accel_trace(
            freq, parse_float("gamma", gamma), duration=duration, rng=seed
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
            gs = _parse_gammas(
                gamma
                if ":" in gamma or "," in gamma
                else ("10:20:0.5" if kind == "accel-sweep" else "4:9:0.25")
            )
            names = []
            if kind == "accel-sweep":
                traces = synthetic_accel_sweep(
                    parse_float("f", f, "Hz"), gs, gamma_gas, duration=duration, rng=seed
                )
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
            _commit_dir(tmp, outp)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
    typer.echo(f"wrote {out}")
