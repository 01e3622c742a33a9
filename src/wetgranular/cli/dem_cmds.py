"""DEM commands: ``dem`` (one point), ``dem-compare`` (model vs DEM), ``dem-pulloff``."""

from __future__ import annotations

import functools
import sys
from pathlib import Path

import typer

from ..base.errors import InputError
from ..model.params import Params
from ._common import (
    app,
    dem_app,
    echo_json,
    json_option,
    param_command,
    parse_float,
    quantity,
    quiet_option,
    warn_option,
)


def _yade_errors(func):
    """Report a failed Yade run as one line with exit code 1 (bad input stays exit 2)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        from ..dem.runner import YadeFailed

        try:
            return func(*args, **kwargs)
        except YadeFailed as exc:
            typer.echo(f"error: {exc}", err=True)
            sys.exit(1)

    return wrapper


def _config(**kw):
    from ..dem import DemConfig

    return DemConfig(**{k: v for k, v in kw.items() if v is not None})


def _terms(term: list[str] | None) -> list[tuple[float, float, float]]:
    out = []
    for t in term or []:
        parts = t.split(",")
        if len(parts) != 3:
            raise InputError(f"term={t!r} is not allowed: use r,q,phi (e.g. 0.2,0.5,0)")
        try:
            out.append(tuple(float(x) for x in parts))
        except ValueError:
            raise InputError(f"term={t!r} is not allowed: three numbers r,q,phi") from None
    return out


def _e_eff(text: str | None) -> tuple[float, float | None] | None:
    """``--e-eff BOTTOM[:LID]`` as (bottom, lid or None)."""
    if text is None:
        return None
    parts = text.split(":")
    try:
        if len(parts) not in (1, 2):
            raise ValueError
        vals = [float(x) for x in parts]
    except ValueError:
        raise InputError(
            f"e_eff={text!r} is not allowed: BOTTOM or BOTTOM:LID, restitutions in [0, 1]"
        ) from None
    return vals[0], (vals[1] if len(vals) == 2 else None)


_BEADS = typer.Option(None, "--beads", help="Beads in the periodic patch (default 2000).")
_CYCLES = typer.Option(
    None,
    "--cycles",
    help="Drive cycles after settling (default 40).",
    click_type=quantity("cycles"),
)
_THREADS = typer.Option(None, "--threads", help="OpenMP threads of Yade (default 2).")
_SEED = typer.Option(None, "--seed", help="Seed of the initial bead cloud (default 1).")
_FRICTION = typer.Option(
    None,
    "--friction",
    help="Coulomb friction coefficient (0.3).",
    click_type=quantity("friction"),
)
_REST = typer.Option(
    None,
    "--restitution",
    help="Normal restitution coefficient e_n (0.5).",
    click_type=quantity("restitution"),
)
_TC = typer.Option(
    None,
    "--contact-time",
    help="Binary contact duration t_c (e.g. 0.2ms; default 2e-4 s).",
    click_type=quantity("contact_time", "s"),
)
_QUIET = quiet_option()
_TIMEOUT = typer.Option(
    None,
    "--timeout",
    help="Seconds before a point's Yade run is killed (default: from --beads and --cycles, "
    "about 2.9 h for 2000 beads x 40 cycles).",
    click_type=quantity("timeout", "s"),
)


@dem_app.command("run")
@param_command
@_yade_errors
def dem_cmd(
    params: Params,
    f: str = typer.Option(..., "--f", help="Frequency (Hz)."),
    gamma: str = typer.Option(..., "--gamma", help="Peak acceleration Gamma (in g)."),
    out: Path = typer.Option(..., "--out", help="Folder written: the run (created; reused)."),
    beads: int | None = _BEADS,
    cycles: float | None = _CYCLES,
    threads: int | None = _THREADS,
    seed: int | None = _SEED,
    friction: float | None = _FRICTION,
    restitution: float | None = _REST,
    contact_time: float | None = _TC,
    term: list[str] | None = typer.Option(None, "--term", hidden=True),
    as_json: bool = json_option("the summary"),
    quiet: bool = _QUIET,
    timeout: float | None = _TIMEOUT,
) -> None:
    """Run the DEM of the layer (Yade) at one point and compare with the model."""
    from ..dem.analysis import DemTrajectory
    from ..dem.compare import summary_row
    from ..dem.figures import point_figure
    from ..dem.run import run_point

    fv = parse_float("f", f, "Hz")
    gv = parse_float("gamma", gamma)
    config = _config(
        beads=beads,
        cycles=cycles,
        threads=threads,
        seed=seed,
        friction=friction,
        restitution=restitution,
        contact_time=contact_time,
    )
    if term:
        warn_option("--term r,q,phi", "--drive q:r:phi")
    terms = _terms(term)
    # run_point checks the point, the set-up and --out before it looks for Yade
    res = run_point(params, fv, gv, out, config=config, terms=terms, timeout=timeout)
    summary = res.summary()
    row = summary_row(params, fv, gv, summary, config.cycles)
    point_figure(
        params, DemTrajectory.load(res.folder / "trajectory.npz"), row, res.folder / "point.png"
    )
    if as_json:
        from ..dem.run import DEM_UNITS

        echo_json({"dem": summary, "comparison": row}, "dem", units=DEM_UNITS)
        return
    typer.echo(
        f"DEM  f={fv:g} Hz Gamma={gv:g}: {summary['state']}, period "
        f"{summary['period_text'] or summary['attractor_period']}, class "
        f"{summary['orbit_class']} ({summary['beads']} beads, {config.cycles:g} cycles, "
        f"{res.wall_seconds:.0f} s)"
    )
    typer.echo(
        f"model: {row['model_state']}, period {row['model_attractor_period']}, "
        f"class {row['model_orbit_class']}"
    )
    typer.echo(f"wrote {res.folder}/trajectory.npz, summary.json, point.png")


@dem_app.command("compare")
@param_command
@_yade_errors
def dem_compare_cmd(
    params: Params,
    out: Path = typer.Option(..., "--out", help="Folder written: the comparison (resumes)."),
    points: Path | None = typer.Option(None, "--points", help="CSV with columns f, gamma."),
    auto: int | None = typer.Option(None, "--auto", help="Pick N points from the diagram."),
    beads: int | None = _BEADS,
    cycles: float | None = _CYCLES,
    threads: int | None = _THREADS,
    seed: int | None = _SEED,
    friction: float | None = _FRICTION,
    restitution: float | None = _REST,
    contact_time: float | None = _TC,
    scheduler: str | None = typer.Option(
        None, "--scheduler", help="Dask scheduler: 'local' or tcp://HOST:PORT."
    ),
    workers: int | None = typer.Option(None, "--workers", help="Workers of a local cluster."),
    n_eff: float | None = typer.Option(
        None,
        "--n-eff",
        help="Measured cohesion (dem pulloff): also compare with that model.",
        click_type=quantity("n_eff"),
    ),
    e_eff: str | None = typer.Option(
        None,
        "--e-eff",
        metavar="VALUE",
        help="Measured restitution (dem measure), BOTTOM or BOTTOM:LID: also compare with "
        "the model at n_eff and that restitution (needs the model's --restitution).",
    ),
    as_json: bool = json_option("the rows"),
    quiet: bool = _QUIET,
    timeout: float | None = _TIMEOUT,
) -> None:
    """Model against DEM at many points: table.csv, table.md and a figure per point."""
    from ..dem.compare import (
        auto_points,
        check_auto_count,
        compare,
        read_points,
        table_markdown,
        with_cohesion,
        with_restitution,
    )
    from ..dem.run import check_config, check_out, check_point, check_timeout
    from ..dem.runner import find_yade

    if (points is None) == (auto is None):
        raise InputError("points/auto is not allowed: give exactly one of --points or --auto")
    if workers is not None and workers < 1:
        raise InputError(f"workers={workers!r} is not allowed: an integer >= 1")
    config = _config(
        beads=beads,
        cycles=cycles,
        threads=threads,
        seed=seed,
        friction=friction,
        restitution=restitution,
        contact_time=contact_time,
    )
    if scheduler is not None:
        from ..sweep.distributed import check_scheduler

        check_scheduler(scheduler)
    if n_eff is not None:
        with_cohesion(params, n_eff)
    e_pair = _e_eff(e_eff)
    if e_pair is not None:
        with_restitution(params, *e_pair)
    check_out(out)
    check_config(params, config)
    check_timeout(timeout)
    if points is not None:
        pts = read_points(points)
        for fv, gv in pts:
            check_point(params, fv, gv, config=config)
    else:
        check_auto_count(auto)
    find_yade()  # every option is checked first; the diagram of --auto only with Yade
    if points is None:
        pts = [(fv, gv) for fv, gv, _ in auto_points(params, auto)]
    rows = compare(
        params,
        pts,
        out,
        config=config,
        scheduler=scheduler,
        workers=workers,
        n_eff=n_eff,
        e_eff=e_pair,
        progress=not quiet,
        timeout=timeout,
    )
    if as_json:
        from ..dem.run import DEM_UNITS

        echo_json(rows, "dem-compare", key="points", units=DEM_UNITS)
        return
    typer.echo(table_markdown(rows), nl=False)
    typer.echo(f"wrote {out}/table.csv, table.md, figures/")


@dem_app.command("pulloff")
@param_command
@_yade_errors
def dem_pulloff_cmd(
    params: Params,
    out: Path = typer.Option(..., "--out", help="Folder written: the run (created; reused)."),
    beads: int | None = _BEADS,
    threads: int | None = _THREADS,
    seed: int | None = _SEED,
    ramp: float | None = typer.Option(
        None, "--ramp", help="Seconds per g of pull (0.01).", click_type=quantity("ramp", "s")
    ),
    as_json: bool = json_option("the summary"),
    quiet: bool = _QUIET,
    timeout: float | None = _TIMEOUT,
) -> None:
    """Quasi-static pull-off: the DEM's effective cohesion n_eff against the model's n."""
    from ..dem.run import pull_off

    config = _config(beads=beads, threads=threads, seed=seed, pull_ramp=ramp)
    # pull_off checks the set-up and --out before it looks for Yade
    res = pull_off(params, out, config=config, timeout=timeout)
    s = res.summary()
    if as_json:
        from ..dem.run import DEM_UNITS

        echo_json(s, "dem-pulloff", units=DEM_UNITS)
        return
    typer.echo(
        f"effective cohesion n_eff = {s['n_eff']:.3g} (F_b = {s['F_b_eff']:.3g} N for the "
        f"container); model n = {s['n_model']:.3g} (pi N_c sigma d cos theta = "
        f"{s['F_b_model']:.3g} N), sphere-plate n = {s['n_sphere_plate']:.3g}"
    )
    typer.echo(
        f"bead-bottom contacts per area {s['contacts_per_area']:.3g} /m^2 = "
        f"{s['contacts_ratio_to_model']:.2f} x the model's N_c / (pi R^2)"
    )


@dem_app.command("measure")
@param_command
@_yade_errors
def dem_measure_cmd(
    params: Params,
    out: Path = typer.Option(..., "--out", help="Folder written: the measurement (resumes)."),
    seeds: int = typer.Option(5, "--seeds", help="Independent initial clouds (default 5)."),
    f: str = typer.Option("60", "--f", help="Frequency of the shaken runs (Hz, default 60)."),
    gamma: str = typer.Option("17", "--gamma", help="Peak acceleration Gamma (default 17)."),
    beads: int | None = _BEADS,
    cycles: float | None = _CYCLES,
    threads: int | None = _THREADS,
    seed: int | None = typer.Option(None, "--seed", help="First seed (default 1)."),
    friction: float | None = _FRICTION,
    restitution: float | None = _REST,
    contact_time: float | None = _TC,
    scheduler: str | None = typer.Option(
        None, "--scheduler", help="Dask scheduler: 'local' or tcp://HOST:PORT."
    ),
    workers: int | None = typer.Option(None, "--workers", help="Workers of a local cluster."),
    as_json: bool = json_option("the measurement"),
    quiet: bool = _QUIET,
    timeout: float | None = _TIMEOUT,
) -> None:
    """The layer's effective parameters over seeds: n_eff, restitution, rupture delay, spread."""
    from ..dem.measure import check_seeds, measure

    fv = parse_float("f", f, "Hz")
    gv = parse_float("gamma", gamma)
    check_seeds(seeds)
    if workers is not None and workers < 1:
        raise InputError(f"workers={workers!r} is not allowed: an integer >= 1")
    config = _config(
        beads=beads,
        cycles=cycles,
        threads=threads,
        seed=seed,
        friction=friction,
        restitution=restitution,
        contact_time=contact_time,
    )
    # measure checks the set-up, the point and --out before it looks for Yade
    res = measure(
        params,
        out,
        seeds=seeds,
        f=fv,
        gamma=gv,
        config=config,
        scheduler=scheduler,
        workers=workers,
        progress=not quiet,
        timeout=timeout,
    )
    if as_json:
        from ..dem.run import DEM_UNITS

        echo_json(res.to_dict(), "dem-measure", units=DEM_UNITS)
        return
    typer.echo(res.table_markdown(), nl=False)
    typer.echo(f"wrote {res.folder}/measure.json, seeds.csv, table.md")


app.deprecated("dem-compare", "wetgranular dem compare", dem_compare_cmd)
app.deprecated("dem-pulloff", "wetgranular dem pulloff", dem_pulloff_cmd)
