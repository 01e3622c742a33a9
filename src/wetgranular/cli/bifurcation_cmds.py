"""CLI commands of issue 13: ``bifurcation`` (orbit diagrams) and ``coexistence`` (figure)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import typer

from ..base.errors import InputError
from ..base.io import all_or_nothing, check_outputs, check_space, write_text
from ..model.params import Params
from ._common import (
    app,
    echo_json,
    json_option,
    number_option,
    param_command,
    parse_range,
    preset_input,
    quantity,
    quiet_option,
    range_size,
)

__all__ = ["bifurcation_cmd", "coexistence_cmd"]


def _zarr(path: Path | None) -> bool:
    return path is not None and path.suffix.lower() == ".zarr"


#: Bytes per recorded impact: phase (8), wall (1), stick flag (1), and the dataset's copies.
IMPACT_BYTES = 30

#: Core-seconds per recorded impact beyond the orbit's classification.
IMPACT_SECONDS = 2e-6


def _check_bifurcation_size(
    axis: str, shown: str, values: int, impacts: int, params: Params, continuation, force: bool
) -> None:
    """Refuse an orbit diagram whose arrays or run time are too large, before allocating.

    The message names the swept axis, or ``impacts`` when they are the larger factor.
    """
    from ..base.limits import check_budget, cores, orbit_seconds
    from ..core.record import NK

    used = 1 if continuation is not None else min(cores(), values)  # a continuation is serial
    seconds = orbit_seconds(values, cycle_cap=params.cycle_cap, workers=used)
    seconds += float(values) * impacts * IMPACT_SECONDS / used
    by_impacts = impacts > values
    check_budget(
        "impacts" if by_impacts else axis,
        value=impacts if by_impacts else shown,
        what=f"the orbit diagram of {values:.3g} values x {impacts:.3g} impacts",
        nbytes=float(values) * (impacts * IMPACT_BYTES + 8 * NK + 64),
        seconds=seconds,
        force=force,
        hint="use fewer values or impacts",
    )


@app.command("bifurcation", rich_help_panel="Diagrams", renamed={"--out": "--figure"})
@param_command
@all_or_nothing()  # the figure, dataset and CSV appear together or not at all
def bifurcation_cmd(
    params: Params,
    f: str = typer.Option("60", "--f", help="Frequency (Hz) or a range start:stop:step."),
    gamma: str = typer.Option(
        "6:30:0.01", "--gamma", help="Gamma range start:stop:step, or one value with an f range."
    ),
    impacts: str = number_option(
        "--impacts", 200, "Impacts recorded per value", low=1, integer=True
    ),
    continuation: str | None = typer.Option(
        None, "--continuation", help="up|down: each value starts where the previous stopped."
    ),
    out: Path | None = typer.Option(None, "--figure", help="Figure written (.png, .pdf or .svg)."),
    json_out: bool = json_option("the doublings, lid line and edges"),
    csv_out: Path | None = typer.Option(None, "--csv", help="Every impact written as CSV (file)."),
    nc_out: Path | None = typer.Option(
        None, "--nc", help="Dataset written: a .nc file or a .zarr folder."
    ),
    locate: bool = typer.Option(True, "--locate/--no-locate", help="Bisect period doublings."),
    quiet: bool = quiet_option(),
    force: bool = typer.Option(False, "--force", help="Run above the one-hour time cap."),
) -> None:
    """Orbit (bifurcation) diagram: impact phases of the attractor against Gamma or f."""
    from ..model.attractors import bifurcation

    nf, ng = range_size("f", f, "Hz"), range_size("gamma", gamma)
    if nf > 1 and ng > 1:
        raise InputError(f"f={f!r} is not allowed together with a Gamma range: sweep one")
    axis, shown = ("f", f) if nf > 1 else ("gamma", gamma)
    _check_bifurcation_size(axis, shown, nf * ng, impacts, params, continuation, force)
    fa = parse_range("f", f, "Hz")
    ga = parse_range("gamma", gamma)
    if continuation not in (None, "up", "down"):
        raise InputError(f"continuation={continuation!r} is not allowed: one of up, down")
    check_outputs(
        [
            ("figure", out, (".png", ".pdf", ".svg")),
            ("csv", csv_out, (".csv",)),
            ("nc", nc_out, (".nc", ".zarr"), "directory" if _zarr(nc_out) else "file"),
        ],
        inputs={"preset": preset_input()},
    )
    n_impacts = float(nf * ng) * impacts
    check_space(
        [
            ("csv", csv_out, 48.0 * n_impacts + 4096),  # value, impact, phase, wall, sticks
            ("nc", nc_out, 12.0 * n_impacts + 65536),  # phase (8), wall, stick; HDF5 header
        ]
    )
    bif = bifurcation(
        params,
        fa if fa.size > 1 else float(fa[0]),
        ga if ga.size > 1 or fa.size > 1 else ga,
        impacts=impacts,
        continuation=continuation,
        locate=locate,
    )
    if out is not None:
        from ..plotting.attractors import plot_bifurcation

        plot_bifurcation(bif, filename=out)  # a .png brings its .pdf twin
    if nc_out is not None:
        from ..sweep.diagram import write_dataset

        write_dataset(bif.to_dataset(params), nc_out)
    if csv_out is not None:
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow([bif.parameter, "impact", "phase_rad", "wall", "sticks"])
        for i, x in enumerate(bif.values):
            for j in range(bif.phase.shape[1]):
                if bif.wall[i, j] < 0:
                    continue
                w.writerow(
                    [
                        f"{x:.10g}",
                        j,
                        f"{bif.phase[i, j]:.12g}",
                        "bottom" if bif.wall[i, j] == 0 else "lid",
                        int(bif.stuck[i, j]),
                    ]
                )
        write_text(csv_out, buf.getvalue(), name="csv")
    if json_out:
        unit = "1" if bif.parameter == "gamma" else "Hz"  # of the swept parameter
        units = {k: unit for k in ("value", "values", "lid_line", "class_edges")}
        units["fixed"] = "Hz" if bif.parameter == "gamma" else "1"
        echo_json(bif.to_dict(), "bifurcation", units=units)
        return
    for d in bif.doublings:
        typer.echo(
            f"period doubling at {d.parameter} = {d.value:.7f}: period {d.before} -> {d.after}"
        )
    if bif.lid_line is not None:
        typer.echo(f"lid contact from {bif.parameter} = {bif.lid_line:.6g}")
    for path in (out, csv_out, nc_out):
        if path is not None:
            typer.echo(f"wrote {path}")


@app.command("coexistence", rich_help_panel="Diagrams", renamed={"--out": "--figure"})
def coexistence_cmd(
    dataset: Path = typer.Argument(..., help="Diagram computed with --basins (.nc or .zarr)."),
    out: Path = typer.Option(
        Path("coexistence.png"), "--figure", help="Figure written (.png, .pdf or .svg)."
    ),
    json_out: bool = json_option("the share of cells with coexisting attractors"),
) -> None:
    """Figure of the cells with more than one attractor, coloured by the pair of periods."""
    from ..plotting.attractors import plot_coexistence
    from ..sweep.diagram import read_dataset

    check_outputs([("figure", out, (".png", ".pdf", ".svg"))], inputs={"dataset": dataset})
    ds = read_dataset(dataset)
    if "n_attractors" not in ds:  # named with its value, before the figure is started
        raise InputError(
            f"dataset={str(dataset)!r} is not allowed: it has no basin variables (compute it "
            "with diagram --basins N)"
        )
    plot_coexistence(ds, filename=out)
    multi = float(np.mean(ds["n_attractors"].values >= 2))
    if json_out:
        echo_json({"coexisting_fraction": multi, "files": [str(out)]}, "coexistence")
        return
    typer.echo(f"cells with coexisting attractors: {100 * multi:.2f} %")
    typer.echo(f"wrote {out}")


@app.command("onset-observables", rich_help_panel="Experiment")
def onset_observables_cmd(
    observations: Path = typer.Argument(..., help="Observation CSV (run,direction,f_Hz,...)."),
    preset: str = typer.Option("A", "--preset", help="Parameter set of rows without one."),
    json_out: bool = json_option("the onsets"),
    step: float = typer.Option(
        0.05, "--step", help="Gamma step of the model continuation.", click_type=quantity("step")
    ),
    quiet: bool = quiet_option(),
    force: bool = typer.Option(False, "--force", help="Run above the one-hour time cap."),
) -> None:
    """The model's lid impact velocity and dissipated energy at every observed onset.

    The model is swept in each observation's direction (continuation in Gamma).  Deprecated:
    ``wetgranular experiment compare`` places every onset on the observables too (its
    ``--json`` rows carry them); this command goes in the next release.
    """
    from ..experiment import load_observations
    from ._common import deprecation

    def notice() -> None:  # after the work: a refused command prints its one error line only
        deprecation(
            "wetgranular onset-observables",
            "wetgranular experiment compare (its rows carry the observables at each onset)",
        )

    from ..experiment.onset_observables import onset_observables
    from ..model.attractors import OBSERVABLE_UNITS

    rows = onset_observables(
        load_observations(observations), experiment_preset=preset, step=step, force=force
    )
    if json_out:
        echo_json({"units": {k: v[0] for k, v in OBSERVABLE_UNITS.items()},
                   "onsets": [r.to_dict() for r in rows]}, "onset-observables")  # fmt: skip
        notice()
        return
    typer.echo(
        "preset state           dir   f_Hz    Gamma   model        v_lid(m/s)  E_diss(J/kg)"
    )
    for r in rows:
        v = r.observables["lid_impact_velocity"]
        e = r.observables["dissipated_energy"]
        typer.echo(
            f"{r.preset:<6} {r.state:<15} {r.direction:<5} {r.f:<7.4g} {r.gamma:<7.4g} "
            f"{r.model_state[:8]:<8} {str(r.model_period):<3} "
            f"{'-' if v is None else f'{v:.4g}':<11} {'-' if e is None else f'{e:.4g}'}"
        )
    notice()
