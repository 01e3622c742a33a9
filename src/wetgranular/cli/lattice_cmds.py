"""CLI command ``lattice``: the lattice of coupled bouncing columns (docs/lattice.md)."""

from __future__ import annotations

import math

import typer

from ..base.errors import InputError
from ..base.io import all_or_nothing, check_outputs
from ..model.params import Params
from ._common import app, echo_json, param_command, parse_float, parse_phase, preset_input

__all__ = ["lattice_cmd"]


def _int(name: str, text: str, low: int) -> int:
    try:
        x = float(text)
    except ValueError:
        raise InputError(f"{name}={text!r} is not allowed: an integer >= {low}") from None
    if not math.isfinite(x) or x != int(x) or x < low:
        raise InputError(f"{name}={text!r} is not allowed: an integer >= {low}")
    return int(x)


def _check_lattice_size(size: int, cycles: int, lp, shown: dict, force: bool) -> None:
    """Refuse a run whose arrays or run time are too large, before the first allocation.

    Memory: per column the recorded strobe heights of every cycle (float32), their grid and
    field copies, the order-parameter snapshots and the phase-resolved frames; time: columns
    x cycles x macro steps (:data:`wetgranular.base.limits.COLUMN_STEP_SECONDS`).
    """
    from ..base.limits import COLUMN_STEP_SECONDS, check_budget, cores

    cells = float(size) * size
    columns = math.pi / 4.0 * cells
    frames = 6 * lp.frames_per_cycle
    nbytes = cells * (cycles * 40.0 + frames * 48.0 + 600.0)
    seconds = columns * cycles * lp.steps_per_cycle * COLUMN_STEP_SECONDS / cores()
    # name the option that drives the estimate most
    share = {"size": cells / 16384.0, "cycles": cycles / 500.0}
    if lp.steps_per_cycle != 60:
        share["steps_per_cycle"] = lp.steps_per_cycle / 60.0
    name = max(share, key=share.get)
    check_budget(
        name,
        value=shown[name],
        what=f"the lattice of {columns:.3g} columns x {cycles:.3g} cycles x "
        f"{lp.steps_per_cycle} steps",
        nbytes=nbytes,
        seconds=seconds,
        force=force,
        hint="use a smaller --size, fewer --cycles or --steps-per-cycle",
    )


def _load_init(path: str, size: int):
    """Read an ``--init`` hold-time array, checking its header before loading the data."""
    import numpy as np

    from ..base.io import check_input

    check_input(path, "init")
    bad = f"init={path!r} is not allowed: "
    try:
        with open(path, "rb") as fh:
            version = np.lib.format.read_magic(fh)
            read = (
                np.lib.format.read_array_header_1_0
                if version == (1, 0)
                else np.lib.format.read_array_header_2_0
            )
            shape, _fortran, dtype = read(fh)
    except (OSError, ValueError, SyntaxError, TypeError) as exc:
        raise InputError(bad + f"not a .npy array file ({exc})") from None
    if dtype.kind not in "biuf":
        raise InputError(bad + f"{dtype} values; hold times are numbers (cycles)")
    if tuple(shape) != (size, size):
        raise InputError(bad + f"an array of shape {tuple(shape)}; --size {size} needs "
                         f"{(size, size)}")  # fmt: skip
    try:
        return np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise InputError(bad + f"cannot read it ({exc})") from None


@app.command("lattice", rich_help_panel="Simulations")
@param_command
@all_or_nothing()  # every file of the folder appears together or none
def lattice_cmd(
    params: Params,
    f: str = typer.Option(..., "--f", help="Drive frequency [Hz]."),
    gamma: str = typer.Option(..., "--gamma", help="Peak acceleration Gamma (dimensionless)."),
    size: str = typer.Option("128", "--size", help="Columns N across the diameter [128]."),
    cycles: str = typer.Option("500", "--cycles", help="Drive cycles [500]."),
    seed: str = typer.Option("1", "--seed", help="Random seed [1]."),
    init: str = typer.Option(
        "phases",
        "--init",
        help="phases (random phases), uniform, random (heights), kink, spiral, or a .npy "
        "file of hold times in cycles (N x N).",
    ),
    k: str | None = typer.Option(
        None, "--k", help="Phases of --init phases/spiral and of the analysis [model's k]."
    ),
    out: str = typer.Option(..., "--out", help="Folder written (created)."),
    json_out: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar."),
    steps_per_cycle: str | None = typer.Option(
        None, "--steps-per-cycle", help="Macro steps per cycle [60]."
    ),
    shear_stiffness: str | None = typer.Option(
        None, "--shear-stiffness", help="Face bond stiffness [N/m] [derived]."
    ),
    shear_rupture_distance: str | None = typer.Option(
        None, "--shear-rupture-distance", help="Face bond rupture height difference [m] [derived]."
    ),
    shear_damping: str | None = typer.Option(
        None, "--shear-damping", help="Damping of bonded neighbours [1/s] [critical]."
    ),
    mobility_share: str | None = typer.Option(
        None, "--mobility-share", help="Share of the face impact energy [0.001]."
    ),
    mobility_time: str | None = typer.Option(
        None, "--mobility-time", help="Recovery time of the wall bridges [s] [2 ms]."
    ),
    mobility_max: str | None = typer.Option(
        None, "--mobility-max", help="Largest fraction of wall cohesion removed [0.9]."
    ),
    mechanism: str | None = typer.Option(
        None,
        "--mechanism",
        help="transport (mass moves between columns, face bonds with memory) or columns "
        "(the lattice before issue 28) [transport].",
    ),
    restitution: str | None = typer.Option(
        None, "--restitution", help="Bead-bead restitution coefficient e (Haff cooling) [0.5]."
    ),
    agitated_packing_fraction: str | None = typer.Option(
        None,
        "--agitated-packing-fraction",
        help="Volume fraction nu of the grains after an impact (kinetic theory) [0.1].",
    ),
    heat_share: str | None = typer.Option(
        None, "--heat-share", help="Share of the impact energy becoming temperature [1]."
    ),
    diffusion_scale: str | None = typer.Option(
        None, "--diffusion-scale", help="Factor on the Enskog self-diffusion (0: none) [1]."
    ),
    bond_friction: str | None = typer.Option(
        None, "--bond-friction", help="Sliding friction coefficient of stretched bonds [0.2]."
    ),
    strobe_phase: str | None = typer.Option(
        None,
        "--strobe-phase",
        help="Drive phase of the strobe frames (cycles, or with a unit: 90deg, 1.5rad; a bare "
        "number is read as radians, deprecated) [0].",
    ),
    movie: str = typer.Option("gif", "--movie", help="Movie format: gif or mp4."),
    fields: str = typer.Option("nc", "--fields", help="Field file format: nc or zarr."),
    camera_noise: str = typer.Option("0.03", "--camera-noise", help="Camera noise (0..1)."),
    force: bool = typer.Option(False, "--force", help="Run above the one-hour time cap."),
    route: str = typer.Option(
        "lattice",
        "--route",
        help="lattice (coupled columns) or cml (coupled impact maps, docs/lattice.md "
        '"Coupled-map route").',
    ),
    coupling: str | None = typer.Option(
        None, "--coupling", help="--route cml: impact-time coupling eps in [0, 1] [0.1]."
    ),
) -> None:
    """Run the lattice of coupled bouncing columns and write figures, stacks, fields, summary.

    Each column is the single-particle model of ``wetgranular point`` (same --preset, model
    options and --drive q:r:phi,...); neighbours pull each other's heights together through
    the liquid
    bridges on their shared face until the height difference exceeds the rupture distance
    (a kink), and a neighbour's impact makes a column more mobile.  With --mechanism
    transport (the default) impacts heat the columns, mass diffuses from hot to cold columns
    and broken face bonds re-form only on contact.  Writes strobe.png,
    strobe.tif, camera.tif, camera_phases.tif, movie.gif|mp4, fields.nc|zarr, tips.csv and
    summary.json into --out.
    """
    from ..lattice import LatticeParams
    from ..lattice.output import check_out
    from ..lattice.study import study
    from ..model.point import check_point

    movie = movie.lower()
    fields = fields.lower()
    route = route.lower()
    if route not in ("lattice", "cml"):
        raise InputError(f"route={route!r} is not allowed: lattice or cml")
    if route == "lattice" and coupling is not None:
        raise InputError(f"coupling={coupling!r} is not allowed with --route lattice: "
                         "it is the impact-time coupling of --route cml")  # fmt: skip
    if route == "cml":
        given = [name for name, val in (
            ("steps_per_cycle", steps_per_cycle), ("shear_stiffness", shear_stiffness),
            ("shear_rupture_distance", shear_rupture_distance),
            ("shear_damping", shear_damping), ("mobility_share", mobility_share),
            ("mobility_time", mobility_time), ("mobility_max", mobility_max),
        ) if val is not None]  # fmt: skip
        if given:
            raise InputError(f"{given[0]}={locals()[given[0]]!r} is not allowed with --route "
                             "cml: it belongs to --route lattice")  # fmt: skip
    check_out(out, movie, fields)
    check_outputs(  # and its lock, for the whole run; never over an input
        [("out", out, None, "folder")],
        inputs={"preset": preset_input(), "init": init if init.lower().endswith(".npy") else None},
    )
    fv = parse_float("f", f, "Hz")
    try:
        gv = float(gamma)
    except ValueError:
        raise InputError(f"gamma={gamma!r} is not allowed: a number > 0") from None
    fv, gv = check_point(fv, gv)
    if gv <= 0:
        raise InputError(f"gamma={gamma!r} is not allowed: a number > 0")
    kw: dict[str, object] = {"size": _int("size", size, 4)}
    for name, val in (
        ("steps_per_cycle", steps_per_cycle),
        ("shear_stiffness", shear_stiffness),
        ("shear_rupture_distance", shear_rupture_distance),
        ("shear_damping", shear_damping),
        ("mobility_share", mobility_share),
        ("mobility_time", mobility_time),
        ("mobility_max", mobility_max),
        ("mechanism", mechanism),
        ("restitution", restitution),
        ("agitated_packing_fraction", agitated_packing_fraction),
        ("heat_share", heat_share),
        ("diffusion_scale", diffusion_scale),
        ("bond_friction", bond_friction),
    ):
        if val is not None:
            kw[name] = val
    if strobe_phase is not None:
        kw["strobe_phase"] = parse_phase("strobe_phase", strobe_phase, bare="rad", to="rad")
    lp = LatticeParams(**kw)
    ncyc = _int("cycles", cycles, 1)
    if route == "cml":
        _cml(params, fv, gv, lp, out, ncyc, init, k, seed, coupling, fields, json_out, force,
             size, cycles)  # fmt: skip
        return
    sd = _int("seed", seed, 0)
    kk = None if k is None else _int("k", k, 1)
    if kk is not None and kk > min(ncyc, 100):  # phases of a period-k orbit, seen in the run
        raise InputError(
            f"k={k!r} is not allowed: an integer from 1 to {min(ncyc, 100)} (at most 100 "
            "phases, and no more than --cycles)"
        )
    noise = parse_float("camera_noise", camera_noise, "")
    if not 0 <= noise <= 1:
        raise InputError(f"camera_noise={camera_noise!r} is not allowed: a number in [0, 1]")
    shown = {"size": size, "cycles": cycles, "steps_per_cycle": steps_per_cycle}
    _check_lattice_size(lp.size, ncyc, lp, shown, force)
    from ..base.io import check_space

    # fields (height every cycle, order parameter, phase frames), TIFF stacks, movie, figure
    cells = float(lp.size) ** 2
    check_space([("out", out, cells * (ncyc * 14.0 + 60 * lp.frames_per_cycle * 8 + 400) + 2e6)])
    init_arg: object = _load_init(init, lp.size) if init.lower().endswith(".npy") else init
    summary = study(
        params, fv, gv, lp, out, cycles=ncyc, init=init_arg, k=kk, seed=sd, movie=movie,
        fields=fields, camera_noise=noise, progress=not quiet,
    )  # fmt: skip
    paths = summary["files"]
    if json_out:
        echo_json(summary, "lattice", units=summary["coupling_units"])
    else:
        point = summary["model_point"]["attractor_period"]
        typer.echo(headline(summary, point) + f"; {paths['png']}")


def _cml(
    params,
    fv,
    gv,
    lp,
    out,
    ncyc,
    init,
    k,
    seed,
    coupling,
    fields,
    json_out,
    force,
    size_text,
    cycles_text,
) -> None:
    """``wetgranular lattice --route cml``: the coupled-map lattice (docs/lattice.md)."""
    from ..base.limits import check_budget
    from ..lattice.cml_study import cml_study

    eps = 0.1 if coupling is None else parse_float("coupling", coupling, "")
    if not 0.0 <= eps <= 1.0:
        raise InputError(f"coupling={coupling!r} is not allowed: a number in [0, 1]")
    kk = None if k is None else _int("k", k, 1)
    if kk is not None and kk > min(ncyc, 100):
        raise InputError(f"k={k!r} is not allowed: an integer from 1 to {min(ncyc, 100)}")
    sites = math.pi / 4.0 * lp.size**2
    name = "size" if lp.size**2 / 16384.0 >= ncyc / 500.0 else "cycles"
    check_budget(
        name,
        value={"size": size_text, "cycles": cycles_text}[name],
        what=f"the coupled-map lattice of {sites:.3g} sites x {ncyc} cycles",
        nbytes=lp.size**2 * (ncyc * 16.0 + 600.0),
        seconds=sites * ncyc * 3e-5,
        force=force,
        hint="use a smaller --size or fewer --cycles",
    )
    init_arg: object = _load_init(init, lp.size) if init.lower().endswith(".npy") else init
    summary = cml_study(
        params, fv, gv, out, size=lp.size, coupling=eps, cycles=ncyc, init=init_arg, k=kk,
        seed=_int("seed", seed, 0), strobe_phase=lp.strobe_phase, fields=fields,
    )  # fmt: skip
    if json_out:
        echo_json(summary, "lattice", units={"coupling": "1"})
    else:
        point = summary["model_point"]["attractor_period"]
        typer.echo("cml " + headline(summary, point) + f"; {summary['files']['png']}")


def _shown(x: float | None, unit: str, scale: float = 1.0) -> str:
    """``x * scale`` to 4 significant digits with its unit, or ``none`` (not measured)."""
    return f"{x * scale:.4g} {unit}" if x is not None and math.isfinite(x) else "none"


def headline(summary: dict, point_period: int | None) -> str:
    """The one-line summary of a lattice run: what the lattice measured, never NaN.

    ``k`` and the fraction of columns locked to it come first (``k_source`` says whether the
    lattice, ``--k`` or the single-particle period chose it); the point's period follows in
    brackets; a kink length, rotation or front speed that was not measured reads ``none``.
    """
    by = {"lattice": "", "given": ", --k", "default": ", none locked: the point's k"}
    source = by.get(summary.get("k_source", "lattice"), "")
    point = "none" if point_period is None else point_period
    return (
        f"lattice k={summary['k']} ({summary.get('locked_fraction', 0.0):.0%} of columns "
        f"locked{source}; point: {point}), {summary['n_domains']} domains, kink length "
        f"{_shown(summary['kink_length_per_area_per_m'], '1/m')}, "
        f"{summary['defects_three_phases']} three-phase points, rotation "
        f"{_shown(summary['rotation_frequency_hz'], 'Hz')}, front speed "
        f"{_shown(summary['mean_front_speed_m_per_s'], 'mm/s', 1e3)}"
    )
