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
) -> None:
    """Periodicity, orbit class and chaos indicator at one (f, Gamma) point."""
    from ..model.point import periodicity

    if basins is not None:
        check_basins(basins, 1, params, force=force)
    res = periodicity(params, _freq(f), _gamma(gamma))
    bas = None
    if basins is not None:
        from ..model.attractors import basins as find_basins

        bas = find_basins(params, _freq(f), _gamma(gamma), n=basins)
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
        typer.echo(f"attractors        {bas.n_attractors} from {bas.n_starts} starts")
        for a in bas.attractors:
            typer.echo(
                f"  {a.basin_fraction:6.3f}  {a.state:<13} period {a.attractor_period} "
                f"class {a.orbit_class}"
            )


def events_beside(csv_path: Path) -> Path | None:
    """The event file written beside ``trajectory --csv PATH``: ``PATH``'s stem + ``_events``.

    None for a path without a file name (the check of ``--csv`` refuses it).
    """
    csv_path = Path(csv_path)
    if not csv_path.name or csv_path.name in (".", ".."):
        return None
    return csv_path.with_name(f"{csv_path.stem}_events{csv_path.suffix or '.csv'}")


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
    json_out: bool = json_option("the files written"),
) -> None:
    """The bouncing-ball figure: layer, bottom and lid against time, impacts and sticking.

    ``--csv traj.csv`` writes the time series (t_s, periods, z_m, bottom_m, lid_m) and, beside
    it, ``traj_events.csv`` with every event (kind, time_s, phase_rad, velocity_m_s,
    position_m); ``--events PATH`` names the event file instead (also without ``--csv``).
    """
    from ..model.point import trajectory

    if events_csv is None and csv_out is not None:
        events_csv = events_beside(csv_out)

    check_outputs(
        [
            ("figure", figure, (".png", ".pdf", ".svg")),
            ("csv", csv_out, (".csv", ".txt")),
            ("events", events_csv, (".csv", ".txt")),
        ],
        inputs={"preset": preset_input()},
    )
    traj = trajectory(params, _freq(f), _gamma(gamma), cycles)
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
    if json_out:
        echo_json(
            {
                "events": [
                    {"kind": e.kind, "time_s": e.time, "phase_rad": e.phase,
                     "velocity_m_s": e.velocity, "position_m": e.position}
                    for e in traj.events
                ],
                "files": written,
            },
            "trajectory",
        )  # fmt: skip
        return
    if out is None and csv_out is None and events_csv is None:
        for e in traj.events:
            typer.echo(
                f"{e.kind:<15} t={e.time:.6f} s  phase={e.phase:.6f} rad  v={e.velocity:+.4f} m/s"
            )
