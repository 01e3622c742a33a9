"""CLI command ``design``: which parameter set makes period k widest within a shaker's limits."""

from __future__ import annotations

from pathlib import Path

import typer

from ..base.errors import InputError
from ..base.io import all_or_nothing, check_output
from ..model.params import Params
from ._common import app, echo_json, param_command, parse_float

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
        hint="use fewer sets, --nf or --ngamma",
    )


@app.command("design")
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
    f_min: str = typer.Option("10", "--f-min", help="Lowest frequency of the diagrams (Hz)."),
    f_max: str = typer.Option("150", "--f-max", help="Shaker's highest frequency (Hz)."),
    gamma_max: str = typer.Option("30", "--gamma-max", help="Shaker's highest Gamma."),
    stroke_max: str = typer.Option(
        "5mm", "--stroke-max", help="Shaker's largest displacement amplitude (length)."
    ),
    nf: int = typer.Option(101, "--nf", help="Frequencies per diagram."),
    ngamma: int = typer.Option(301, "--ngamma", help="Gamma values per diagram."),
    scheduler: str | None = typer.Option(
        None, "--scheduler", help="Dask scheduler: 'local' or tcp://HOST:PORT."
    ),
    out: Path = typer.Option(..., "--out", help="Output folder (table, figures; resumes)."),
    json_out: bool = typer.Option(False, "--json", help="Print the ranked table as JSON."),
    top: int = typer.Option(5, "--top", help="Rows of the ranked table printed."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar."),
    force: bool = typer.Option(False, "--force", help="Run above the one-hour time cap."),
) -> None:
    """Rank parameter sets by the area of their period-k region within the shaker's limits."""
    from ..apps.design import design, parse_vary, shown_units, write_design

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
        progress=None if not quiet else False,
    )
    paths = write_design(res, out, units=shown_units(vary_text))
    table = res.to_dataframe()
    if json_out:
        echo_json(table.head(top).to_dict(orient="records"))
    else:
        typer.echo(
            f"design: {len(res.rows)} parameter sets, class {res.orbit_class} period "
            f"{res.period}, f {fmin:g}-{fmax:g} Hz, Gamma <= {gmax:g}, stroke <= {smax * 1e3:g} mm"
        )
        typer.echo(table.head(top).to_string(index=False))
        for p in paths.values():
            typer.echo(f"wrote {p}")
