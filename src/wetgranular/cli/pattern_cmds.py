"""CLI command ``pattern``: simulate the k:1 forced Ginzburg-Landau medium (docs/patterns.md)."""

from __future__ import annotations

import math
import sys

import typer

from ..base.errors import InputError
from ..model.params import Params
from ._common import app, echo_json, number_option, param_command, parse_float

__all__ = ["pattern_cmd"]


def _num(name: str, text: str | None) -> float | None:
    if text is None:
        return None
    try:
        x = float(text)
    except ValueError:
        raise InputError(f"{name}={text!r} is not allowed: a number") from None
    if not math.isfinite(x):
        raise InputError(f"{name}={text!r} is not allowed: a finite number")
    return x


def _int(name: str, text: str | None) -> int | None:
    x = _num(name, text)
    if x is None:
        return None
    if x != int(x):
        raise InputError(f"{name}={text!r} is not allowed: an integer")
    return int(x)


@app.command("pattern")
@param_command
def pattern_cmd(
    params: Params,
    k: str | None = typer.Option(None, "--k", help="Resonance order k (1..4): run directly."),
    f: str | None = typer.Option(
        None, "--f", help="Drive frequency [Hz]; with --gamma, k is taken from the model."
    ),
    gamma: str | None = typer.Option(
        None, "--gamma", help="Drive peak acceleration Gamma (dimensionless), with --f."
    ),
    out: str | None = typer.Option(
        None, "--out", help="Output folder (created); default pattern-k<k>."
    ),
    seed: str | None = typer.Option(None, "--seed", help="Seed of the initial noise [0]."),
    json_out: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar."),
    mu: str | None = typer.Option(None, "--mu", help="Growth rate mu [1/tau]."),
    nu: str | None = typer.Option(None, "--nu", help="Detuning nu [1/tau]."),
    alpha: str | None = typer.Option(None, "--alpha", help="Dispersion alpha."),
    beta: str | None = typer.Option(None, "--beta", help="Nonlinear frequency shift beta."),
    drive_coupling: str | None = typer.Option(
        None,
        "--drive-coupling",
        help="Direct resonant forcing per unit amplitude ratio of a --drive term at f/k "
        "(1/tau, default 1): h = coupling r exp(i (phi - pi/2)).",
    ),
    forcing: str | None = typer.Option(
        None, "--forcing", help="Forcing strength gamma of the k:1 term (the CGLE's gamma)."
    ),
    grid_size: str | None = typer.Option(
        None, "--grid-size", "--n", help="Grid points per side (even) [256]."
    ),
    box: str | None = typer.Option(None, "--box", help="Box side L [ell] [108]."),
    radius: str | None = typer.Option(
        None, "--radius", help="Container radius [ell] [48]; 'none' for a periodic box."
    ),
    wall_damping: str | None = typer.Option(
        None, "--wall-damping", help="Damping rate outside the wall [1/tau] [3]."
    ),
    dt: str | None = typer.Option(None, "--dt", help="Time step [tau] [0.2]."),
    t_end: str | None = typer.Option(None, "--t-end", help="Run length [tau] [250]."),
    scheme: str | None = typer.Option(None, "--scheme", help="etdrk4 (default) or etd2."),
    precision: str | None = typer.Option(None, "--precision", help="double or single."),
    init: str | None = typer.Option(
        None,
        "--init",
        help="random, vortex [k=3: vortex, else random] or a .npy file with A (square, complex).",
    ),
    noise: str | None = typer.Option(None, "--noise", help="Initial noise amplitude [0.1]."),
    cycle_time: str | None = typer.Option(
        None, "--cycle-time", help="Slow time per drive cycle [tau] [0.05]."
    ),
    saves: str = typer.Option("40", "--saves", help="Snapshots stored and in the movie."),
    strobe_cycles: str = typer.Option(
        "24", "--strobe-cycles", help="Consecutive cycles in the TIFF stacks."
    ),
    camera_noise: float = number_option(
        "--camera-noise", 0.03, "Camera noise (fraction of full scale)", low=0.0, high=1.0
    ),
    movie: str = typer.Option("gif", "--movie", help="Movie format: gif or mp4."),
    fields: str = typer.Option("nc", "--fields", help="Field file format: nc or zarr."),
    workers: str | None = typer.Option(None, "--workers", help="FFT threads [auto]."),
) -> None:
    """Simulate the k:1 forced CGLE in the round container and write figures, movie, fields.

    Give --k to run a chosen resonance, or --f and --gamma to take k from the bouncing
    model's attractor periodicity at that drive point (with --preset and the model options).
    Writes strobe.png, strobe.tif, camera.tif, movie.gif|mp4, fields.nc|zarr, tips.csv and
    summary.json into --out.
    """
    from ..patterns import PatternParams, simulate, write_outputs

    movie = movie.lower()
    fields = fields.lower()
    if movie not in ("gif", "mp4"):
        raise InputError(f"movie={movie!r} is not allowed: gif or mp4")
    if fields not in ("nc", "zarr"):
        raise InputError(f"fields={fields!r} is not allowed: nc or zarr")
    link = None
    if k is not None and (f is not None or gamma is not None):
        raise InputError(
            f"k={k!r} is not allowed together with --f/--gamma: give one or the other"
        )
    if k is None:
        if f is None and gamma is None:
            raise InputError("k=None is not allowed: give --k (1..4) or --f and --gamma")
        if f is None or gamma is None:
            missing = "f" if f is None else "gamma"
            raise InputError(f"{missing}=None is not allowed: --f and --gamma go together")
        from ..patterns.link import k_from_model

        fv = parse_float("f", f, "Hz")
        gv = _num("gamma", gamma)
        if gv is None or gv <= 0:
            raise InputError(f"gamma={gamma!r} is not allowed: a number > 0")
        if fv <= 0:
            raise InputError(f"f={f!r} is not allowed: a frequency > 0 Hz")
        link = k_from_model(params, fv, gv)
        if link.k is None:
            if json_out:
                echo_json(link.as_dict())
            else:
                typer.echo(link.reason)
            return
        kk = link.k
        if not json_out:
            typer.echo(link.reason, err=True)
    else:
        kk = _int("k", k)
        if kk is None or not 1 <= kk <= 4:
            raise InputError(f"k={k!r} is not allowed: an integer in 1..4")
    rad: object = None
    if radius is not None:
        rad = "none" if radius.strip().lower() == "none" else _num("radius", radius)
    overrides = dict(
        mu=_num("mu", mu),
        nu=_num("nu", nu),
        alpha=_num("alpha", alpha),
        beta=_num("beta", beta),
        forcing=_num("forcing", forcing),
        grid_size=_int("grid_size", grid_size),
        box=_num("box", box),
        radius=rad,
        wall_damping=_num("wall_damping", wall_damping),
        dt=_num("dt", dt),
        t_end=_num("t_end", t_end),
        scheme=scheme,
        precision=precision,
        init=init,
        noise=_num("noise", noise),
        seed=_int("seed", seed),
        cycle_time=_num("cycle_time", cycle_time),
        workers=_int("workers", workers),
        container_radius_m=params.container_radius,
    )
    from ..base.io import check_input, check_outputs

    folder = out if out is not None else f"pattern-k{kk}"
    init_file = init if init is not None and init.lower().endswith(".npy") else None
    if init_file is not None:
        check_input(init_file, "init")
    check_outputs([("out", folder, None, "folder")], inputs={"init": init_file})
    a0 = None
    if init is not None and init.lower().endswith(".npy"):
        import numpy as np

        try:
            a0 = np.load(init, allow_pickle=False)
        except (OSError, ValueError) as exc:
            raise InputError(f"init={init!r} is not allowed: cannot read it ({exc})") from None
        overrides["init"] = None
        if a0.ndim != 2 or a0.shape[0] != a0.shape[1]:
            raise InputError(f"init={init!r} is not allowed: need a square 2-D array")
        if overrides["grid_size"] is None:
            overrides["grid_size"] = a0.shape[0]
    p = PatternParams.default(kk, **overrides)
    from ..patterns.link import drive_bias

    coupling = _num("drive_coupling", drive_coupling)
    bias, bias_phase = drive_bias(params, kk, 1.0 if coupling is None else coupling)
    if bias > 0.0:
        import dataclasses

        # a drive term at f/k: the direct resonant forcing h = bias exp(i bias_phase)
        p = dataclasses.replace(p, bias=bias, bias_phase=bias_phase)
    n_saves = _int("saves", saves)
    n_strobe = _int("strobe_cycles", strobe_cycles)
    cam = camera_noise
    progress = not quiet and sys.stderr.isatty()
    result = simulate(
        p,
        a0=a0,
        n_saves=n_saves,
        n_strobe=n_strobe,
        camera_noise=cam,
        progress=progress,
        drive_frequency=None if link is None else link.f,
    )
    extra = (
        {}
        if link is None
        else {
            f"model_{a}": v
            for a, v in link.as_dict().items()
            if v is not None and not isinstance(v, bool)
        }
    )
    paths = write_outputs(result, folder, movie=movie, fields=fields, extra_attrs=extra)
    summary = {key: v for key, v in result.summary.items()}
    if link is not None:
        summary["model"] = link.as_dict()
    summary["drive_bias"] = {"bias_per_tau": p.bias, "bias_phase_rad": p.bias_phase}
    summary["files"] = paths
    if json_out:
        echo_json(summary)
    else:
        rot = summary["rotation_frequency"]
        rot_txt = f"{rot:.4g} /tau" if math.isfinite(rot) else "none"
        speed = summary["mean_front_speed"]
        speed_txt = f"{speed:.4g} ell/tau" if math.isfinite(speed) else "none (no kinks)"
        typer.echo(
            f"k={kk}: {summary['n_tips']} spiral tips, rotation frequency {rot_txt}, mean front "
            f"speed {speed_txt}; strobe figure {paths['png']}"
        )
