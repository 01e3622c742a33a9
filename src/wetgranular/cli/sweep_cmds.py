"""CLI commands of the diagrams: diagram, boundaries, collapse, calibrate, reproduce."""

from __future__ import annotations

import csv
import io
import logging
from pathlib import Path

import numpy as np
import typer

from ..base.errors import InputError
from ..base.io import all_or_nothing, check_input, check_outputs
from ..model.params import Params
from ._common import (
    app,
    check_basins,
    echo_json,
    json_option,
    number_option,
    param_command,
    parse_phase_range,
    parse_range,
    preset_input,
    progress_on,
    quantity,
    quiet_option,
    range_size,
)

log = logging.getLogger(__name__)

DEFAULT_F = "20:120:0.5"
DEFAULT_GAMMA = "0:30:0.05"


def _check_out(
    out: Path | None, suffixes: tuple[str, ...], name: str = "out", *, directory: bool = False
) -> None:
    if out is None:
        return
    from ..base.io import check_output

    check_output(out, name, suffixes=suffixes, directory=directory)


def check_cells(
    f: str,
    gamma: str,
    force: bool,
    copies: int = 1,
    *,
    params: Params | None = None,
    basins: int | None = None,
    continuation: str | None = None,
    workers: int | None = None,
) -> None:
    """Refuse a grid whose diagram would not fit in memory or in an hour, before its axes."""
    from ..base.limits import check_budget, orbit_seconds
    from ..sweep.blocks import DIAGRAM_BYTES_PER_CELL
    from ..sweep.diagram import MAX_CELLS

    nf, ng = range_size("f", f, "Hz"), range_size("gamma", gamma)
    cap = params.cycle_cap if params is not None else 400
    runs = 2 if continuation == "both" else 1
    check_budget(
        "f/gamma",
        value=f"{f} x {gamma}",
        what=f"the diagram of {nf}x{ng} cells",
        nbytes=copies * nf * ng * DIAGRAM_BYTES_PER_CELL,
        seconds=0.0 if basins else orbit_seconds(runs * nf * ng, cycle_cap=cap, workers=workers),
        soft=MAX_CELLS * DIAGRAM_BYTES_PER_CELL,
        force=force,
        hint="use larger steps",
    )
    if basins and params is not None:
        # per cell: max_attractors (8) x (fraction, state, periods, lid) and their kernels
        check_basins(
            basins,
            nf * ng,
            params,
            force=force,
            workers=workers,
            cell_bytes=nf * ng * (copies * DIAGRAM_BYTES_PER_CELL + 8 * 12 + 2),
            copies=runs,
        )


def _is_zarr(out: Path | None) -> bool:
    return out is not None and out.suffix.lower() == ".zarr"


def _save_plot(ds, boundaries, plot: Path, overlay: str | None = None, observations=None) -> None:
    from ..plotting.diagram import save_diagram_figure

    if observations is not None:  # the analysis here, the drawing in plotting
        from ..experiment.observations import Observations, load_observations
        from ..experiment.stability import stability_diagram

        if not isinstance(observations, Observations):
            observations = load_observations(observations)
        observations = stability_diagram(observations)
    save_diagram_figure(
        ds, plot, boundaries=boundaries, overlay=overlay, observations=observations
    )


@app.command("diagram", rich_help_panel="Diagrams", renamed={"--plot": "--figure"})
@param_command
@all_or_nothing()  # the dataset and the figure appear together (the checkpoint stays)
def diagram_cmd(
    params: Params,
    f: str = typer.Option(
        DEFAULT_F, "--f", help="Frequencies start:stop:step (Hz, stop inclusive) or one value."
    ),
    gamma: str = typer.Option(DEFAULT_GAMMA, "--gamma", help="Gamma values start:stop:step."),
    out: Path | None = typer.Option(
        None, "--out", help="Dataset written: a .nc file or a .zarr folder."
    ),
    plot: Path | None = typer.Option(
        None, "--figure", help="Figure written (.png, .pdf or .svg)."
    ),
    resume: bool = typer.Option(False, "--resume", help="Continue a killed sweep of --out."),
    workers: int | None = typer.Option(None, "--workers", help="Cores to use (default all)."),
    scheduler: str | None = typer.Option(
        None, "--scheduler", help="Dask scheduler: 'local' or tcp://HOST:PORT."
    ),
    connect_timeout: float | None = number_option(
        "--connect-timeout",
        None,
        "Seconds to wait for a --scheduler address to answer [10]",
        low=0.0,
        low_open=True,
        high=3600.0,
        unit="s",
        optional=True,
    ),
    quiet: bool = quiet_option(),
    json_out: bool = json_option("the cell counts and the files written"),
    force: bool = typer.Option(False, "--force", help="Allow grids above the memory cap."),
    observations: Path | None = typer.Option(
        None, "--observations", help="States table: observed pattern ranges on the figure."
    ),
    basins: str | None = number_option(
        "--basins",
        None,
        "Find coexisting attractors from N starts per cell",
        low=1,
        integer=True,
        optional=True,
    ),
    basin_confidence: float | None = number_option(
        "--basin-confidence",
        None,
        "Early stop of --basins: a cell stops once no attractor with a basin >= "
        "--basin-min-fraction can have been missed at this confidence (1: every start) [0.95]",
        low=0.0,
        low_open=True,
        high=1.0,
        optional=True,
    ),
    basin_min_fraction: float | None = number_option(
        "--basin-min-fraction",
        None,
        "Smallest basin fraction the --basin-confidence answers for [0.1]",
        low=0.0,
        low_open=True,
        high=1.0,
        high_open=True,
        optional=True,
    ),
    continuation: str | None = typer.Option(
        None, "--continuation", help="up|down|both: each cell starts where the previous stopped."
    ),
    continuation_axis: str = typer.Option(
        "gamma", "--continuation-axis", help="gamma|f: the parameter stepped."
    ),
    observables: str | None = typer.Option(
        None, "--observables", help="Orbit observables: all or a comma-separated list."
    ),
    overlay: str | None = typer.Option(
        None, "--overlay", help="Contour an observable on --figure (e.g. lid_impact_velocity)."
    ),
    phase: str | None = typer.Option(
        None,
        "--phase",
        help="Sweep the phase of the drive term written q:r:PHI in --drive against Gamma "
        "at one --f: start:stop:step in cycles or with a unit (0:360:5deg; a bare number is "
        "read as degrees, deprecated).",
    ),
    phase_term: int | None = None,
) -> None:
    """Periodicity diagram on an (f, Gamma) grid; optional dataset and figure."""
    from ..sweep.diagram import STATE_FLAGS, diagram
    from ..sweep.regions import boundaries

    if workers is not None and workers < 1:
        raise InputError(f"workers={workers!r} is not allowed: an integer >= 1")
    check_cells(
        f,
        gamma,
        force,
        params=params,
        basins=basins,
        continuation=continuation,
        workers=workers,
    )
    fa = parse_range("f", f, "Hz")
    ga = parse_range("gamma", gamma)
    check_outputs(
        [
            ("out", out, (".nc", ".zarr"), "directory" if _is_zarr(out) else "file"),
            ("figure", plot, (".png", ".pdf", ".svg")),
        ],
        inputs={"preset": preset_input(), "observations": observations},
    )
    if out is not None:  # the checkpoint store and the final file exist together at the end
        from ..base.io import check_space
        from ..sweep.blocks import DIAGRAM_BYTES_PER_CELL

        per_cell = DIAGRAM_BYTES_PER_CELL / 3 + (8 * 12 + 2 if basins else 0)
        check_space([("out", out, 2 * fa.size * ga.size * per_cell + 65536)])
    if phase is not None or phase_term is not None:
        for opt, val in (
            ("basins", basins),
            ("basin_confidence", basin_confidence),
            ("basin_min_fraction", basin_min_fraction),
            ("continuation", continuation),
            ("observables", observables),
            ("overlay", overlay),
            ("observations", observations),
        ):
            if val is not None:  # not silently ignored
                raise InputError(
                    f"{opt}={str(val)!r} is not allowed with --phase: a phase diagram has one "
                    "start per cell (drop --phase, or this option)"
                )
        _phase_diagram(
            params, fa, ga, phase, phase_term, out, plot, resume, scheduler, quiet, json_out
        )
        return
    if workers is not None and workers < 1:
        raise InputError(f"workers={workers!r} is not allowed: an integer >= 1")
    if resume and out is None:
        raise InputError("resume=True is not allowed: --resume needs --out")
    if observations is not None:
        if plot is None:
            raise InputError("observations is not allowed without --figure: it is drawn on it")
        from ..experiment.observations import load_observations

        observations = load_observations(observations)  # validated before the sweep
    if basins is not None and basins < 1:
        raise InputError(f"basins={basins!r} is not allowed: an integer >= 1")
    if observables is not None:  # '' or ',,' is refused, not taken as none or all
        from ..model.attractors import check_observables

        check_observables(observables)
    if overlay is not None:
        from ..model.attractors import check_observables

        check_observables(overlay)
        if plot is None:
            raise InputError(f"overlay={overlay!r} is not allowed: --overlay needs --figure")
        names = set(check_observables(observables)) if observables else set()
        observables = ",".join(sorted(names | {overlay}))
    ds = diagram(
        params,
        fa,
        ga,
        workers=workers,
        out=out,
        resume=resume,
        progress=progress_on(quiet),
        force=force,
        scheduler=scheduler,
        connect_timeout=connect_timeout,
        basins=basins,
        continuation=continuation,
        continuation_axis=continuation_axis,
        observables=observables,
        basin_confidence=basin_confidence,
        basin_min_fraction=basin_min_fraction,
    )
    counts = {name: int((ds["state"].values == i).sum()) for i, name in enumerate(STATE_FLAGS)}
    if json_out:
        summary = {"cells": [int(fa.size), int(ga.size)], "states": counts, "files": []}
        if "n_attractors" in ds:
            summary["coexisting_fraction"] = float((ds["n_attractors"].values >= 2).mean())
        if "hysteresis" in ds:
            summary["hysteresis_cells"] = int(ds["hysteresis"].values.sum())
        if out is not None:
            summary["files"].append(str(out))
        if plot is not None:
            _save_plot(ds, boundaries(ds, params=params), plot, overlay, observations)
            summary["files"].append(str(plot))
        echo_json(summary, "diagram")
        return
    typer.echo(
        f"diagram {fa.size} x {ga.size} cells: " + ", ".join(f"{k} {v}" for k, v in counts.items())
    )
    if "n_attractors" in ds:
        frac = float((ds["n_attractors"].values >= 2).mean())
        typer.echo(f"cells with coexisting attractors: {100 * frac:.2f} %")
    if "hysteresis" in ds:
        typer.echo(f"cells where up and down differ: {int(ds['hysteresis'].values.sum())}")
    if out is not None:
        typer.echo(f"wrote {out}")
    if plot is not None:
        b = boundaries(ds, params=params)
        _save_plot(ds, b, plot, overlay, observations)
        typer.echo(f"wrote {plot}")


def _phase_diagram(
    params, fa, ga, phase, phase_term, out, plot, resume, scheduler, quiet, json_out=False
):
    from ..sweep.diagram import STATE_FLAGS
    from ..sweep.phase import phase_diagram

    if phase is None:
        raise InputError("phase=None is not allowed: a drive term q:r:PHI needs --phase")
    if phase_term is None:
        raise InputError(
            f"phase={phase!r} is not allowed: --phase needs --drive with one term q:r:PHI"
        )
    if fa.size != 1:
        raise InputError(
            f"f={fa.size} values is not allowed: a phase diagram is at one frequency (--f 60)"
        )
    if resume:
        raise InputError(
            "phase=... is not allowed with --resume: phase diagrams are small and run in one pass"
        )
    pa = parse_phase_range("phase", phase, bare="deg", to="deg")
    ds = phase_diagram(
        params,
        float(fa[0]),
        pa,
        ga,
        term=phase_term,
        out=out,
        progress=progress_on(quiet),
        scheduler=scheduler,
    )
    counts = {name: int((ds["state"].values == i).sum()) for i, name in enumerate(STATE_FLAGS)}
    say = typer.echo if not json_out else (lambda text: None)
    say(
        f"phase diagram {pa.size} x {ga.size} cells at f = {float(fa[0]):g} Hz, drive "
        f"{ds.attrs['drive']}: " + ", ".join(f"{k} {v}" for k, v in counts.items())
    )
    if out is not None:
        say(f"wrote {out}")
    if plot is not None:
        from ..plotting.diagram import plot_phase_diagram

        plot_phase_diagram(ds, filename=plot)
        say(f"wrote {plot}")
    if json_out:
        files = [str(p) for p in (out, plot) if p is not None]
        echo_json(
            {"cells": [int(pa.size), int(ga.size)], "f": float(fa[0]), "drive": ds.attrs["drive"],
             "states": counts, "files": files}, "phase-diagram"
        )  # fmt: skip


@app.command("boundaries", rich_help_panel="Diagrams")
def boundaries_cmd(
    dataset: Path = typer.Argument(..., help="Diagram file (.nc or .zarr) from `diagram`."),
    json_out: bool = json_option("the regions"),
    csv_out: bool = typer.Option(False, "--csv", help="Print the edges as CSV."),
    tol: float = number_option(
        "--tol", 1e-3, "Bisection tolerance of edges in Gamma", low=1e-12, high=1.0
    ),
    min_width: float = number_option(
        "--min-width", 0.5, "Gamma coverage for the onset", low=0.0, high=1000.0
    ),
    min_cells: int = number_option(
        "--min-cells", 10, "Ignore smaller regions", low=1, integer=True
    ),
    direction: str | None = typer.Option(
        None, "--direction", help="up|down: the sweep of a --continuation both diagram."
    ),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar or lines."),
) -> None:
    """Regions of equal periodicity and class, their refined edges and onsets."""
    from ..sweep.diagram import read_dataset
    from ..sweep.regions import boundaries

    if json_out and csv_out:
        raise InputError("json=True is not allowed together with --csv: choose one")
    if min_cells < 1:
        raise InputError(f"min_cells={min_cells!r} is not allowed: an integer >= 1")
    ds = read_dataset(dataset)
    if direction is not None:
        from ..model.attractors import direction_view

        ds = direction_view(ds, direction)
    b = boundaries(
        ds, tol=tol, min_width=min_width, min_cells=min_cells, progress=progress_on(quiet)
    )
    if json_out:
        echo_json(b.to_list(), "boundaries", key="regions")
        return
    if csv_out:
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow(
            # "class" repeats orbit_class under its old name (deprecated, for one release)
            ["region", "periodicity", "orbit_class", "sticking", "f_Hz", "gamma_low", "gamma_high"]
            + ["class"]
        )
        for i, r in enumerate(b.regions):
            for e in r.edges:
                w.writerow(
                    [
                        i,
                        r.periodicity,
                        r.orbit_class,
                        int(r.sticking),
                        f"{e.f:.10g}",
                        f"{e.gamma_low:.10g}",
                        f"{e.gamma_high:.10g}",
                        r.orbit_class,
                    ]
                )
        typer.echo(buf.getvalue().rstrip("\n"))
        return
    typer.echo("periodicity class sticking  cells   f_min(Hz)  Gamma~_c")
    for r in b.regions:
        fm = "-" if r.f_min is None else f"{r.f_min:.4g}"
        gc = "-" if r.gamma_tilde_c is None else f"{r.gamma_tilde_c:.4g}"
        typer.echo(
            f"{r.periodicity:<11d} {r.orbit_class:<5} {str(r.sticking):<9} {r.n_cells:<7d} "
            f"{fm:<10} {gc}"
        )


def _preset_list(text: str) -> list[str]:
    from ..model.presets import preset_names

    names = [s.strip() for s in text.split(",")]
    if not all(names):
        raise InputError(f"presets={text!r} is not allowed: a comma-separated list like A,B")
    if len({n.upper() for n in names}) != len(names):
        raise InputError(f"presets={text!r} is not allowed: a preset named twice")
    for n in names:
        if n.upper() not in preset_names() and not n.endswith(".toml"):
            raise InputError(
                f"presets={text!r} is not allowed: {n!r} is not one of "
                + ", ".join(preset_names())
            )
    return names


def compute_collapse(
    names: list[str],
    fa: np.ndarray,
    ga: np.ndarray,
    *,
    overrides: dict,
    progress: bool | None = None,
) -> dict:
    """Diagram + boundaries for each preset name; returns label -> Boundaries."""
    from ..base.io import inner_progress, progress_bar
    from ..model.presets import preset
    from ..sweep.diagram import diagram
    from ..sweep.regions import boundaries

    results = {}
    bar = progress_bar(len(names), progress, "collapse", "preset")
    for name in names:
        p = preset(name, **overrides)
        ds = diagram(p, fa, ga, progress=inner_progress(progress))
        results[name.upper() if len(name) == 1 else Path(name).stem] = boundaries(ds, params=p)
        bar.update(1)
    bar.close()
    return results


@app.command("collapse", rich_help_panel="Diagrams", renamed={"--out": "--figure"})
def collapse_cmd(
    presets: str = typer.Option("A,B,C,D", "--presets", help="Comma-separated preset names."),
    f: str = typer.Option("20:120:1", "--f", help="Frequencies start:stop:step (Hz)."),
    gamma: str = typer.Option("0:30:0.05", "--gamma", help="Gamma values start:stop:step."),
    out: Path = typer.Option(
        Path("collapse.png"), "--figure", help="Figure written (.png, .pdf or .svg)."
    ),
    rupture: str | None = typer.Option(None, "--rupture", help="willett|instant"),
    quiet: bool = quiet_option(),
    json_out: bool = json_option("the boundaries' onsets and the figure written"),
) -> None:
    """Class II boundaries of several parameter sets against f and against Gamma~."""
    from ..plotting.diagram import plot_collapse

    names = _preset_list(presets)
    fa = parse_range("f", f, "Hz")
    ga = parse_range("gamma", gamma)
    _check_out(out, (".png", ".pdf", ".svg"), "figure")
    overrides = {} if rupture is None else {"rupture": rupture}
    results = compute_collapse(names, fa, ga, overrides=overrides, progress=progress_on(quiet))
    plot_collapse(results, filename=out)
    if json_out:
        echo_json(
            {"presets": {k: b.to_list() for k, b in results.items()}, "files": [str(out)]},
            "collapse",
        )
        return
    typer.echo(f"wrote {out}")


@app.command("reproduce", rich_help_panel="Design and reproduction")
def reproduce_cmd(
    out: Path = typer.Option(
        Path("reproduce"), "--out", help="Folder written (figures and report.md)."
    ),
    f_step: float = typer.Option(
        0.5, "--f-step", help="Frequency step (Hz).", click_type=quantity("f_step", "Hz")
    ),
    gamma_step: float = typer.Option(
        0.05, "--gamma-step", help="Gamma step.", click_type=quantity("gamma_step")
    ),
    quiet: bool = quiet_option(),
    json_out: bool = json_option("the files written"),
) -> None:
    """Every model figure of the original study plus report.md (model vs analytic and paper)."""
    from ..apps.reproduce import reproduce

    written = reproduce(out, f_step=f_step, gamma_step=gamma_step, progress=progress_on(quiet))
    if json_out:
        echo_json({name: str(written[name]) for name in sorted(written)}, "reproduce")
        return
    for name in sorted(written):
        typer.echo(f"wrote {written[name]}")


@app.command("calibrate", rich_help_panel="Experiment", renamed={"--plot": "--figure"})
@param_command
def calibrate_cmd(
    params: Params,
    observed: Path = typer.Argument(
        ..., help="Edge CSV (f_Hz,gamma,periodicity,edge) or states table (run,...,states)."
    ),
    parameter: str = typer.Option(
        "bridge_volume", "--parameter", help="Parameter fitted: bridge_volume|bridges_per_bead."
    ),
    write_preset: Path | None = typer.Option(
        None, "--write-preset", help="Fitted parameter set written as a preset TOML file."
    ),
    json_out: bool = json_option("the fit"),
    plot: Path | None = typer.Option(
        None,
        "--figure",
        help="Figure written of observed against model edges (.png [+ .pdf], .pdf or .svg).",
    ),
    quiet: bool = quiet_option(),
) -> None:
    """Fit the bridge volume (or N_b) to observed region edges by least squares.

    A states table contributes the onsets of standing waves (class II period 2) and
    spirals (class II period 3) per frequency and direction, with the Gamma step as sigma.
    """
    from ..calibration import calibrate
    from ..experiment.observations import read_calibration_table

    if parameter not in ("bridge_volume", "bridges_per_bead"):
        raise InputError(
            f"parameter={parameter!r} is not allowed: one of bridge_volume, bridges_per_bead"
        )
    check_input(observed, "observed")
    check_outputs(
        [
            ("write_preset", write_preset, (".toml",)),
            ("figure", plot, (".png", ".pdf", ".svg")),
        ],
        inputs={"observed": observed, "preset": preset_input()},
    )
    obs = read_calibration_table(observed)
    res = calibrate(params, obs, parameter=parameter, progress=progress_on(quiet))
    if write_preset is not None:
        res.write_preset(write_preset)
    if plot is not None:
        from ..experiment.figures import plot_residuals, save_figure

        save_figure(plot_residuals(res), plot)
    if json_out:
        echo_json(res.to_dict(), "calibrate", units=res.json_units())
    else:
        typer.echo(res.summary())
    if write_preset is not None and not json_out:
        typer.echo(f"wrote {write_preset}")
