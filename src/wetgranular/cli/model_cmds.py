"""CLI commands of the bouncing model: ``params``, ``point``, ``trajectory``."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import typer

from ..base.errors import InputError
from ..base.io import all_or_nothing, check_outputs, write_text
from ..model.params import Params, range_help
from ._common import (
    app,
    check_basins,
    echo_json,
    json_option,
    number_option,
    param_command,
    parse_float,
    preset_input,
    quantity,
    shown,
)

__all__ = ["params_cmd", "point_cmd", "trajectory_cmd"]

_DERIVED_DOC = {
    "h": "layer thickness m/(pi R^2 rho_g eta)",
    "filling_fraction": "filling fraction m/(pi R^2 rho_g H)",
    "N_c": "contacts layer-container 4 eta_2D R^2/d^2",
    "F_b": "cohesive force pi N_c sigma d cos(theta)",
    "n": "cohesion number F_b/(m g)",
    "a_b": "acceleration to leave the bottom -(n+1) g",
    "a_l": "acceleration to leave the lid (n-1) g",
    "L": "free height of travel H - h",
    "V_b": "liquid bridge volume",
    "s_c": "rupture distance",
}


def _freq(text: str) -> float:
    return parse_float("f", text, "Hz")


def _gamma(text: str) -> float:
    try:
        g = float(text)
    except ValueError:
        raise InputError(f"gamma={text!r} is not allowed: a dimensionless number >= 0") from None
    return g


@app.command("params", rich_help_panel="Model at one point")
@param_command
def params_cmd(
    params: Params,
    json_out: bool = json_option("the parameters and derived quantities"),
) -> None:
    """Print the parameters and the derived quantities (model.md section 2)."""
    derived = params.derived()
    if json_out:
        echo_json(
            {"parameters": params.to_dict(), "derived": derived, "units": Params.DERIVED_UNITS},
            "params",
        )
        return
    lines = ["derived quantity    value          unit    meaning"]
    for key, value in derived.items():
        unit = Params.DERIVED_UNITS[key]
        lines.append(f"{key:<19} {value:<14.6g} {unit:<7} {_DERIVED_DOC[key]}")
    lines.append("")
    lines.append("parameter           value (SI)")
    for key, value in params.to_dict().items():
        lines.append(f"{key:<19} {shown(value)}")
    typer.echo("\n".join(lines))


@app.command("point", rich_help_panel="Model at one point")
@param_command
def point_cmd(
    params: Params,
    f: str = typer.Option(..., "--f", help="Frequency ('60' or '60Hz'): " + range_help("f")),
    gamma: str = typer.Option(
        ..., "--gamma", help="Peak acceleration Gamma: " + range_help("gamma")
    ),
    json_out: bool = json_option("the point's result"),
    basins: str | None = number_option(
        "--basins",
        None,
        "Also list the coexisting attractors from N starts",
        low=1,
        integer=True,
        optional=True,
    ),
    force: bool = typer.Option(False, "--force", help="Run --basins above the one-hour cap."),
    basin_confidence: float | None = number_option(
        "--basin-confidence",
        None,
        "Early stop of --basins: stop once no attractor with a basin >= --basin-min-fraction "
        "can have been missed at this confidence (1: every start) [0.95]",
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
) -> None:
    """Periodicity, orbit class and chaos indicator at one (f, Gamma) point."""
    from ..model.attractors import CONFIDENCE, MIN_FRACTION
    from ..model.point import periodicity

    if basins is None:
        for name, value in (
            ("basin_confidence", basin_confidence),
            ("basin_min_fraction", basin_min_fraction),
        ):
            if value is not None:
                raise InputError(f"{name}={value!r} is not allowed: only with --basins")
    if basins is not None:
        check_basins(basins, 1, params, force=force)
    res = periodicity(params, _freq(f), _gamma(gamma))
    bas = None
    if basins is not None:
        from ..model.attractors import basins as find_basins

        bas = find_basins(
            params,
            _freq(f),
            _gamma(gamma),
            n=basins,
            confidence=CONFIDENCE if basin_confidence is None else basin_confidence,
            min_fraction=MIN_FRACTION if basin_min_fraction is None else basin_min_fraction,
        )
    if json_out:
        from ..model.attractors import observables

        d = res.to_dict()
        d["observables"] = observables(params, _freq(f), _gamma(gamma))
        if bas is not None:
            d["basins"] = bas.to_dict()
        echo_json(d, "point")
        return
    d = res.to_dict()
    for key in (
        "state",
        "stick_period",
        "attractor_period",
        "orbit_class",
        "lid_contact",
        "lyapunov",
        "n",
        "gamma_tilde",
    ):
        typer.echo(f"{key:<17} {shown(d[key])}")
    if bas is not None:
        typer.echo(
            f"attractors        {bas.n_attractors} from {bas.starts_used} of {bas.n_starts} "
            f"starts (confidence {bas.confidence:.4g} that none with a basin >= "
            f"{bas.min_fraction:.3g} was missed)"
        )
        for a in bas.attractors:
            typer.echo(
                f"  {a.basin_fraction:6.3f}  {a.state:<13} period {a.attractor_period} "
                f"class {a.orbit_class}"
            )


def events_beside(csv_path: Path, what: str = "events") -> Path | None:
    """The file written beside ``trajectory --csv PATH``: ``PATH``'s stem + ``_events``.

    ``what`` names the file (``events``, ``observables``).  None for a path without a file
    name (the check of ``--csv`` refuses it).
    """
    csv_path = Path(csv_path)
    if not csv_path.name or csv_path.name in (".", ".."):
        return None
    return csv_path.with_name(f"{csv_path.stem}_{what}{csv_path.suffix or '.csv'}")


def observables_csv(obs: dict) -> str:
    """The observables of a point as CSV: ``name,value,unit`` (empty value: not defined)."""
    from ..model.attractors import OBSERVABLE_UNITS

    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["name", "value", "unit"])
    for name, (unit, _) in OBSERVABLE_UNITS.items():
        x = obs.get(name)
        w.writerow([name, "" if x is None else f"{x:.12g}", unit])
    return buf.getvalue()


@app.command("trajectory", rich_help_panel="Model at one point", renamed={"--out": "--figure"})
@param_command
@all_or_nothing()  # the figure and the CSVs appear together or not at all
def trajectory_cmd(
    params: Params,
    f: str = typer.Option(..., "--f", help="Frequency: " + range_help("f")),
    gamma: str = typer.Option(
        ..., "--gamma", help="Peak acceleration Gamma: " + range_help("gamma")
    ),
    cycles: float = typer.Option(
        6.0, "--cycles", help="Vibration periods to follow.", click_type=quantity("cycles")
    ),
    figure: Path | None = typer.Option(
        None, "--figure", help="Figure file written (.png, .pdf or .svg)."
    ),
    csv_out: Path | None = typer.Option(
        None,
        "--csv",
        help="Time series written as CSV (file); the events go beside it into "
        "NAME_events.csv (or --events).",
    ),
    events_csv: Path | None = typer.Option(
        None, "--events", help="Event list written as CSV (file) [NAME_events.csv beside --csv]."
    ),
    observables_out: Path | None = typer.Option(
        None,
        "--observables",
        help="Observables of the orbit (as point --json) written as CSV (file) "
        "[NAME_observables.csv beside --csv].",
    ),
    json_out: bool = json_option("the events, the observables and the files written"),
) -> None:
    """The bouncing-ball figure: layer, bottom and lid against time, impacts and sticking.

    ``--csv traj.csv`` writes the time series (t_s, periods, z_m, bottom_m, lid_m) and, beside
    it, ``traj_events.csv`` with every event (kind, time_s, phase_rad, velocity_m_s,
    position_m); ``--events PATH`` names the event file instead (also without ``--csv``).
    The observables of the orbit (the attractor reached from rest, as ``point --json``:
    same keys and units) go into ``--json`` and, as ``name,value,unit`` rows, into
    ``traj_observables.csv`` beside ``--csv`` (or ``--observables PATH``).
    """
    from ..model.point import trajectory

    if events_csv is None and csv_out is not None:
        events_csv = events_beside(csv_out)
    if observables_out is None and csv_out is not None:
        observables_out = events_beside(csv_out, "observables")

    check_outputs(
        [
            ("figure", figure, (".png", ".pdf", ".svg")),
            ("csv", csv_out, (".csv", ".txt")),
            ("events", events_csv, (".csv", ".txt")),
            ("observables", observables_out, (".csv", ".txt")),
        ],
        inputs={"preset": preset_input()},
    )
    traj = trajectory(params, _freq(f), _gamma(gamma), cycles)
    obs = None
    if json_out or observables_out is not None:
        from ..model.attractors import observables

        obs = observables(params, _freq(f), _gamma(gamma))
    written = []
    say = (lambda path: written.append(str(path))) if json_out else (
        lambda path: typer.echo(f"wrote {path}")
    )  # fmt: skip
    out = figure
    if out is not None:
        from ..plotting.trajectory import plot_trajectory

        art = plot_trajectory(traj, filename=out)  # a .png brings its .pdf twin
        if json_out:
            written.extend(str(p) for p in art["files"])
        else:
            typer.echo("wrote " + ", ".join(art["files"]))
    if csv_out is not None:
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow(["t_s", "periods", "z_m", "bottom_m", "lid_m"])
        for row in zip(traj.t, traj.periods, traj.z, traj.bottom, traj.lid):
            w.writerow([f"{x:.12g}" for x in row])
        write_text(csv_out, buf.getvalue(), name="csv")
        say(csv_out)
    if events_csv is not None:
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow(["kind", "time_s", "phase_rad", "velocity_m_s", "position_m"])
        for e in traj.events:
            w.writerow(
                [
                    e.kind,
                    f"{e.time:.15g}",
                    f"{e.phase:.15g}",
                    f"{e.velocity:.12g}",
                    f"{e.position:.12g}",
                ]
            )
        write_text(events_csv, buf.getvalue(), name="events")
        say(events_csv)
    if observables_out is not None and obs is not None:
        write_text(observables_out, observables_csv(obs), name="observables")
        say(observables_out)
    if json_out:
        echo_json(
            {
                "events": [
                    {"kind": e.kind, "time_s": e.time, "phase_rad": e.phase,
                     "velocity_m_s": e.velocity, "position_m": e.position}
                    for e in traj.events
                ],
                "observables": obs,
                "files": written,
            },
            "trajectory",
        )  # fmt: skip
        return
    if out is None and csv_out is None and events_csv is None and observables_out is None:
        for e in traj.events:
            typer.echo(
                f"{e.kind:<15} t={e.time:.6f} s  phase={e.phase:.6f} rad  v={e.velocity:+.4f} m/s"
            )
