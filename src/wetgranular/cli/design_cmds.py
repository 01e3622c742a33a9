"""CLI command ``design``: which parameter set makes period k widest within a shaker's limits."""

from __future__ import annotations

from pathlib import Path

import typer

from ..base.errors import InputError
from ..base.io import all_or_nothing, check_output
from ..model.params import Params
from ._common import (
    app,
    echo_json,
    json_option,
    param_command,
    parse_float,
    parse_range,
    quiet_option,
    warn_option,
)

__all__ = ["design_cmd"]


def _check_design_size(text: str, vary: dict, nf: int, ngamma: int, params, force: bool) -> None:
    """Refuse a design whose diagrams (sets x nf x ngamma orbits) take too long or too much."""
    import math

    from ..base.limits import check_budget, orbit_seconds
    from ..sweep.blocks import DIAGRAM_BYTES_PER_CELL

    sets = math.prod(len(x) for x in vary.values())
    cells = float(nf) * ngamma
    check_budget(
        "vary",
        value=text,
        what=f"the design of {sets:.3g} sets x {cells:.3g} cells",
        nbytes=cells * DIAGRAM_BYTES_PER_CELL + sets * 2048.0,
        seconds=orbit_seconds(sets * cells, cycle_cap=params.cycle_cap),
        force=force,
        hint="use fewer sets, or coarser --f / --gamma",
    )


@app.command("design", rich_help_panel="Design and reproduction")
@param_command
@all_or_nothing()  # the table and figures appear together (the per-set results stay)
def design_cmd(
    params: Params,
    period: int = typer.Option(..., "--period", help="Periodicity k looked for (cycles)."),
    vary: list[str] = typer.Option(
        ...,
        "--vary",
        help="One or two parameters name=start:stop:count, e.g. "
        "mass=40g:200g:20,container_height=6mm:20mm:20 (also drive_r0, drive_phase0); "
        "or one --vary per parameter.",
    ),
    orbit_class: str = typer.Option("II", "--class", help="Orbit class of the region: I or II."),
    f: str | None = typer.Option(
        None,
        "--f",
        help="Frequencies of every diagram start:stop:step (Hz; stop = the shaker's highest "
        "frequency) [10:150:1.4].",
    ),
    gamma: str | None = typer.Option(
        None,
        "--gamma",
        help="Gamma values of every diagram 1:stop:step (stop = the shaker's highest Gamma) "
        "[301 values from 1 to 30].",
    ),
    stroke_max: str = typer.Option(
        "5mm", "--stroke-max", help="Shaker's largest displacement amplitude (length)."
    ),
    f_min: str | None = typer.Option(None, "--f-min", hidden=True),
    f_max: str | None = typer.Option(None, "--f-max", hidden=True),
    gamma_max: str | None = typer.Option(None, "--gamma-max", hidden=True),
    nf: int | None = typer.Option(None, "--nf", hidden=True),
    ngamma: int | None = typer.Option(None, "--ngamma", hidden=True),
    scheduler: str | None = typer.Option(
        None, "--scheduler", help="Dask scheduler: 'local' or tcp://HOST:PORT."
    ),
    out: Path = typer.Option(..., "--out", help="Folder written (table, figures; resumes)."),
    json_out: bool = json_option("the ranked table"),
    top: int = typer.Option(5, "--top", help="Rows of the ranked table printed."),
    quiet: bool = quiet_option(),
    force: bool = typer.Option(False, "--force", help="Run above the one-hour time cap."),
) -> None:
    """Rank parameter sets by the area of their period-k region within the shaker's limits."""
    from ..apps.design import design, parse_vary, shown_units, write_design

    f_min, f_max, nf, gamma_max, ngamma = _axes(f, gamma, f_min, f_max, nf, gamma_max, ngamma)
    if orbit_class.upper() not in ("I", "II"):
        raise InputError(f"class={orbit_class!r} is not allowed: I or II")
    if nf < 2 or ngamma < 2:
        raise InputError(f"grid={nf}x{ngamma} is not allowed: at least 2 x 2 cells")
    if top < 1:
        raise InputError(f"top={top!r} is not allowed: an integer >= 1")
    if out.exists() and not out.is_dir():
        raise InputError(f"out={str(out)!r} is not allowed: a folder (it is a file)")
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"out={str(out)!r} is not allowed: folder {str(parent)!r} does not exist")
    check_output(out, "out", folder=True)  # and its lock, until the table is written
    fmin = parse_float("f_min", f_min, "Hz")
    fmax = parse_float("f_max", f_max, "Hz")
    gmax = parse_float("gamma_max", gamma_max)
    smax = parse_float("stroke_max", stroke_max, "m")
    if not fmin > 0:
        raise InputError(f"f_min={f_min!r} is not allowed: a frequency > 0 Hz")
    vary_text = ",".join(vary)
    v = parse_vary(vary_text)
    _check_design_size(vary_text, v, nf, ngamma, params, force)
    res = design(
        params,
        period,
        v,
        orbit_class=orbit_class.upper(),
        f_min=fmin,
        f_max=fmax,
        gamma_max=gmax,
        stroke_max=smax,
        nf=nf,
        ngamma=ngamma,
        scheduler=scheduler,
        out=out,
        progress=not quiet,  # a bar on a terminal, else one line per 10 %
    )
    paths = write_design(res, out, units=shown_units(vary_text))
    table = res.to_dataframe()
    if json_out:
        echo_json(table.head(top).to_dict(orient="records"), "design", key="sets")
    else:
        typer.echo(
            f"design: {len(res.rows)} parameter sets, class {res.orbit_class} period "
            f"{res.period}, f {fmin:g}-{fmax:g} Hz, Gamma <= {gmax:g}, stroke <= {smax * 1e3:g} mm"
        )
        typer.echo(table.head(top).to_string(index=False, float_format=lambda x: f"{x:.5g}"))
        for p in paths.values():
            typer.echo(f"wrote {p}")


def _axes(f, gamma, f_min, f_max, nf, gamma_max, ngamma):
    """The diagram axes of ``design`` from ``--f``/``--gamma`` (or the deprecated options).

    Returns ``(f_min, f_max, nf, gamma_max, ngamma)`` as the texts and counts ``design``
    reads; without any option, the defaults 10, 150, 101, 30, 301 exactly as before.
    """
    old = {"--f-min": f_min, "--f-max": f_max, "--nf": nf}
    if f is not None and any(v is not None for v in old.values()):
        raise InputError("f is not allowed together with --f-min/--f-max/--nf: give --f")
    for flag, value in old.items():
        if value is not None:
            warn_option(flag, "--f START:STOP:STEP")
    oldg = {"--gamma-max": gamma_max, "--ngamma": ngamma}
    if gamma is not None and any(v is not None for v in oldg.values()):
        raise InputError("gamma is not allowed together with --gamma-max/--ngamma: give --gamma")
    for flag, value in oldg.items():
        if value is not None:
            warn_option(flag, "--gamma 1:STOP:STEP")
    if f is not None:
        fa = parse_range("f", f, "Hz")
        f_min, f_max, nf = repr(float(fa[0])), repr(float(fa[-1])), int(fa.size)
    if gamma is not None:
        ga = parse_range("gamma", gamma)
        if abs(float(ga[0]) - 1.0) > 1e-12:
            raise InputError(
                f"gamma={gamma!r} is not allowed: the Gamma axis of design starts at 1 "
                "(1:STOP:STEP)"
            )
        gamma_max, ngamma = repr(float(ga[-1])), int(ga.size)
    return (
        "10" if f_min is None else f_min,
        "150" if f_max is None else f_max,
        101 if nf is None else nf,
        "30" if gamma_max is None else gamma_max,
        301 if ngamma is None else ngamma,
    )
