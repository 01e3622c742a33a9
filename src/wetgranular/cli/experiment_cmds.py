"""CLI commands of the experiment analysis.

Commands: stability, compare, mobility, strobe, accel, melt, synth.  Each parses its options,
calls one library function of :mod:`wetgranular.experiment` and prints its report; bad input
is one line with exit code 2.
"""

from __future__ import annotations

import numpy as np
import typer

from ..base.errors import InputError, bad_value, check_values
from ._common import (
    app,
    echo_json,
    experiment_app,
    fail,
    json_option,
    number_option,
    parse_float,
    parse_phase,
    parse_range,
    progress_on,
    quiet_option,
)

FIG = (".png", ".pdf", ".svg")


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


def _opt_float(name: str, text: str | None, unit: str = "") -> float | None:
    return None if text is None else parse_float(name, text, unit)


def _px_size(px_size: str | None, radius_px: str | None, container_radius: str) -> float | None:
    """Pixel size (m) from --px-size or from the container radius in pixels."""
    if px_size is not None and radius_px is not None:
        fail("px_size is not allowed together with --radius-px: give one")
    if px_size is not None:
        v = parse_float("px_size", px_size, "m")
        if not v > 0:
            fail(f"px_size={px_size!r} is not allowed: a length > 0 (e.g. 0.05mm)")
        return v
    if radius_px is not None:
        r = parse_float("radius_px", radius_px)
        if not r > 0:
            fail(f"radius_px={radius_px!r} is not allowed: a number of pixels > 0")
        return parse_float("container_radius", container_radius, "m") / r
    return None


def _report(rep, json_out: bool, schema: str) -> None:
    for note in getattr(rep, "notes", ()):
        typer.echo(f"info: {note}", err=True)
    if json_out:
        echo_json(rep.data, schema)
    else:
        for line in rep.lines:
            typer.echo(line)


# options shared by the image commands
FPS_OPT = typer.Option(
    None, "--fps", help="Camera frame rate (frames/s); default: the rate stored in the file."
)
F_OPT = typer.Option(None, "--f", help="Drive frequency (Hz, e.g. 60 or 60Hz).")
FPC_HELP = "Frames per drive cycle, any positive real (default fps / f)."
PHASE_OFFSET_OPT = typer.Option(
    "0",
    "--phase-offset",
    help="Drive phase of frame 0 from the trigger (cycles, or with a unit: 90deg).",
)
PX_OPT = typer.Option(None, "--px-size", help="Pixel size (e.g. 0.05mm): mm on the figures.")
RADIUS_PX_OPT = typer.Option(
    None, "--radius-px", help="Container radius in pixels (pixel size = R / this)."
)
RADIUS_OPT = typer.Option("8cm", "--container-radius", help="Container radius R for --radius-px.")


# ---------------------------------------------------------------------------------- stability
@experiment_app.command(renamed={"--out": "--figure"})
def stability(
    observations: str = typer.Argument(..., help="States table CSV (docs/experiment.md)."),
    figure: str | None = typer.Option(
        None, "--figure", help="Figure written (.png, .pdf or .svg)."
    ),
    csv_out: str | None = typer.Option(
        None, "--csv", help="Boundaries written as a CSV table (file)."
    ),
    json_out: bool = json_option("the boundaries"),
    title: str | None = typer.Option(None, "--title", help="Figure title."),
) -> None:
    """Stability diagram from observations: boundaries, hysteresis, coexistence, figure."""
    from ..experiment.stability import analyse_stability

    rep = analyse_stability(observations, figure=figure, table=csv_out, title=title)
    _report(rep, json_out, "stability")


# ---------------------------------------------------------------------------------- compare
PRESET_OPT = typer.Option(None, "--preset", help="Parameter set (A-D or TOML); repeatable.")


@experiment_app.command(renamed={"--out": "--figure"})
def compare(
    observations: str = typer.Argument(..., help="States table CSV (docs/experiment.md)."),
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
        True, "--refine/--no-refine", help="Refine model edges by bisection (with --pooled)."
    ),
    figure: str | None = typer.Option(
        None, "--figure", help="Figure written (.png, .pdf or .svg)."
    ),
    json_out: bool = json_option("the comparison"),
    quiet: bool = quiet_option(),
    pooled: bool = typer.Option(
        False,
        "--pooled",
        help="The former comparison: the model from rest, up and down onsets pooled, "
        "no observables.",
    ),
    step: float = number_option(
        "--step",
        0.05,
        "Gamma step of the model's continuation to each observed onset",
        low=0.0,
        low_open=True,
    ),
    force: bool = typer.Option(False, "--force", help="Run above the one-hour time cap."),
) -> None:
    """Pattern onsets against the model's class II period-2 and period-3 boundaries.

    Standing waves (k=2) and spirals (k=3) are drawn with the model regions in the
    Gamma - Gamma~ plane for every parameter set given.  Each onset is held against the
    model swept the same way (the table's direction column: Gamma stepped up or down) and
    placed on the model's observables there (lid impact velocity, dissipated energy, ...:
    what ``onset-observables`` printed); ``--pooled`` compares with the model from rest.
    """
    from ..experiment.compare import analyse_compare

    names = list(preset or [])
    if presets:
        names += [x.strip() for x in presets.split(",") if x.strip()]
    g = parse_range("gamma", gamma)
    gt = parse_range("gamma_tilde", gamma_tilde)
    if g.size < 2:
        fail(f"gamma={gamma!r} is not allowed: a grid start:stop:step of at least 2 values")
    if gt.size < 2 or gt[0] <= 0:
        fail(
            f"gamma_tilde={gamma_tilde!r} is not allowed: a grid start:stop:step of at "
            "least 2 values > 0"
        )
    rep = analyse_compare(
        observations,
        names or ["A"],
        experiment_preset=experiment_preset,
        gamma=g,
        gamma_tilde=gt,
        refine=refine,
        figure=figure,
        progress=progress_on(quiet),
        by_direction=not pooled,
        step=step,
        force=force,
    )
    _report(rep, json_out, "compare")


# ---------------------------------------------------------------------------------- mobility
@experiment_app.command(renamed={"--out": "--figure"})
def mobility(
    stack: str = typer.Argument(..., help="Recording: TIFF, mraw/cihx, cine, npy, folder, video."),
    bead_px: int = number_option(
        "--bead-px", ..., "Bead diameter d in pixels", low=1, integer=True
    ),
    fps: str | None = FPS_OPT,
    f: str | None = F_OPT,
    frames_per_cycle: str | None = typer.Option(None, "--frames-per-cycle", help=FPC_HELP),
    phase_offset: str = PHASE_OFFSET_OPT,
    dt: int = number_option("--dt", 1, "Frame lag of the pairs (frames)", low=1, integer=True),
    per_cycle: bool = typer.Option(False, "--per-cycle", help="One map per drive cycle."),
    phase_bins: str | None = number_option(
        "--phase-bins",
        None,
        "One map per drive-phase bin (N equal bins)",
        low=1,
        integer=True,
        optional=True,
    ),
    normalized: bool = typer.Option(
        False, "--normalized", help="Local correlation coefficient instead of C."
    ),
    raw: bool = typer.Option(False, "--raw", help="Colour bar in C (intensity^2), not C/<C>."),
    start: int = number_option("--start", 0, "First frame", low=0, integer=True),
    stop: int | None = number_option(
        "--stop", None, "Stop frame (exclusive)", low=1, integer=True, optional=True
    ),
    px_size: str | None = PX_OPT,
    radius_px: str | None = RADIUS_PX_OPT,
    container_radius: str = RADIUS_OPT,
    figure: str | None = typer.Option(
        None, "--figure", help="Figure written (.png [+ .pdf], .pdf or .svg)."
    ),
    npy: str | None = typer.Option(None, "--npy", help="Map(s) written as .npy (file)."),
    nc: str | None = typer.Option(None, "--nc", help="Map(s) written as NetCDF (.nc file)."),
    json_out: bool = json_option("a summary"),
    progress: bool = typer.Option(False, "--progress", help="Show a progress bar (stderr)."),
    quiet: bool = quiet_option(),
) -> None:
    """Mobility map(s) C(x, y) of consecutive frames (model.md section 6)."""
    from ..experiment.workflows import analyse_mobility

    bar = report = None
    if progress and not quiet:
        from tqdm.auto import tqdm

        bar = tqdm(unit="pair", desc="mobility", leave=False)

        def report(done: int, total: int) -> None:
            bar.total = total
            bar.n = done
            bar.refresh()

    try:
        rep = analyse_mobility(
            stack,
            bead_px,
            fps=_opt_float("fps", fps),
            f=_opt_float("f", f, "Hz"),
            frames_per_cycle=_opt_float("frames_per_cycle", frames_per_cycle),
            phase_offset=parse_phase("phase_offset", phase_offset),
            dt=dt,
            per_cycle=per_cycle,
            phase_bins=phase_bins,
            normalized=normalized,
            start=start,
            stop=stop,
            figure=figure,
            npy=npy,
            nc=nc,
            px_size=_px_size(px_size, radius_px, container_radius),
            raw_scale=raw,
            progress=report,
        )
    finally:
        if bar is not None:
            bar.close()
    _report(rep, json_out, "mobility")


# ---------------------------------------------------------------------------------- strobe
@experiment_app.command(renamed={"--average-out": "--figure"})
def strobe(
    stack: str = typer.Argument(..., help="Recording: TIFF, mraw/cihx, cine, npy, folder, video."),
    fps: str | None = FPS_OPT,
    f: str | None = F_OPT,
    frames_per_cycle: str | None = typer.Option(
        None, "--frames-per-cycle", help=FPC_HELP + " 1: already stroboscopic."
    ),
    phase_offset: str = PHASE_OFFSET_OPT,
    phase: str | None = typer.Option(
        None,
        "--phase",
        help="Drive phase sampled in each cycle (cycles 0..1, or with a unit: 90deg).",
    ),
    phase_index: int = number_option(
        "--phase-index", 0, "Frame of each cycle (whole frames per cycle)", low=0, integer=True
    ),
    max_period: int = number_option(
        "--max-period", 6, "Largest period tried (cycles)", low=1, high=1000, integer=True
    ),
    max_cycles: int | None = number_option(
        "--max-cycles", None, "Use at most N cycles", low=2, integer=True, optional=True
    ),
    px_size: str | None = PX_OPT,
    radius_px: str | None = RADIUS_PX_OPT,
    container_radius: str = RADIUS_OPT,
    average_out: str | None = typer.Option(
        None, "--figure", help="Figure written of the k-cycle average (contrast enhanced)."
    ),
    json_out: bool = json_option("the result"),
    quiet: bool = quiet_option(),
) -> None:
    """Stroboscopic periodicity k (cycles) of a stack, with a confidence in [0, 1].

    The frames must be placed in drive cycles: --fps with --f, --frames-per-cycle (1 for a
    stack that is already stroboscopic), or a file storing its frame interval with --f.
    """
    from ..experiment.workflows import analyse_strobe

    rep = analyse_strobe(
        stack,
        fps=_opt_float("fps", fps),
        f=_opt_float("f", f, "Hz"),
        frames_per_cycle=_opt_float("frames_per_cycle", frames_per_cycle),
        phase_offset=parse_phase("phase_offset", phase_offset),
        phase=None if phase is None else parse_phase("phase", phase),
        phase_index=phase_index,
        max_period=max_period,
        max_cycles=max_cycles,
        average_figure=average_out,
        px_size=_px_size(px_size, radius_px, container_radius),
    )
    _report(rep, json_out, "strobe")


# ---------------------------------------------------------------------------------- accel
TRACES_ARG = typer.Argument(
    ..., help="Trace file(s), CSV or NPY, or one folder of traces; several = a sweep."
)


@experiment_app.command(renamed={"--out": "--figure"})
def accel(
    traces: list[str] = TRACES_ARG,
    f: str = typer.Option(..., "--f", help="Drive frequency (Hz, e.g. 60 or 60Hz)."),
    unit: str = typer.Option("m/s^2", "--unit", help="Acceleration unit of the files: m/s^2|g."),
    harmonics: int = number_option(
        "--harmonics", 5, "Harmonics removed with the drive", low=0, high=100, integer=True
    ),
    refine: bool = typer.Option(False, "--refine", help="Refine f within +-1 %."),
    min_ratio: float = number_option("--min-ratio", 1.5, "Noise jump counted if >= this", low=1.0),
    figure: str | None = typer.Option(
        None, "--figure", help="Figure written of noise vs Gamma (sweep)."
    ),
    csv_out: str | None = typer.Option(
        None, "--csv", help="Table of the sweep written as CSV (file)."
    ),
    json_out: bool = json_option("the result"),
) -> None:
    """Gamma and noise level from accelerometer trace(s); with several, the gas transition."""
    from ..experiment.workflows import analyse_accel

    freq = parse_float("f", f, "Hz")
    if freq <= 0:
        fail(f"f={f!r} is not allowed: a frequency > 0 (Hz)")
    rep = analyse_accel(
        traces,
        freq,
        unit=unit,
        harmonics=harmonics,
        refine=refine,
        min_ratio=min_ratio,
        figure=figure,
        table=csv_out,
    )
    _report(rep, json_out, "accel")


# ---------------------------------------------------------------------------------- melt
STACKS_ARG = typer.Argument(
    ..., help="One stack per Gamma step, or one manifest CSV with columns gamma,path."
)


@experiment_app.command(renamed={"--out": "--figure"})
def melt(
    stacks: list[str] = STACKS_ARG,
    gamma: str | None = typer.Option(
        None, "--gamma", help="Gamma of the stacks: start:stop:step or a,b,c."
    ),
    fps: str | None = FPS_OPT,
    f: str | None = F_OPT,
    frames_per_cycle: str | None = typer.Option(None, "--frames-per-cycle", help=FPC_HELP),
    phase: str = typer.Option(
        "0", "--phase", help="Drive phase compared (cycles 0..1, or with a unit: 90deg)."
    ),
    min_ratio: float = number_option("--min-ratio", 1.5, "Jump counted if >= this", low=1.0),
    figure: str | None = typer.Option(
        None, "--figure", help="Figure written of the indicator vs Gamma."
    ),
    csv_out: str | None = typer.Option(
        None, "--csv", help="Indicator table written as CSV (file)."
    ),
    json_out: bool = json_option("the result"),
    quiet: bool = quiet_option(),
) -> None:
    """Melting indicator per Gamma step and the solid-to-liquid Gamma."""
    from ..experiment.workflows import analyse_melt

    rep = analyse_melt(
        stacks,
        None if gamma is None else _parse_gammas(gamma),
        min_ratio=min_ratio,
        figure=figure,
        table=csv_out,
        fps=_opt_float("fps", fps),
        f=_opt_float("f", f, "Hz"),
        frames_per_cycle=_opt_float("frames_per_cycle", frames_per_cycle),
        phase=parse_phase("phase", phase),
    )
    _report(rep, json_out, "melt")


# ---------------------------------------------------------------------------------- synth
@experiment_app.command()
def synth(
    kind: str = typer.Argument(..., help="observations | stack | accel | accel-sweep | melt"),
    out: str = typer.Option(
        ..., "--out", help="Data written: a file (.csv, .tif, .npy, .cih) or a folder."
    ),
    json_out: bool = json_option("what was written"),
    seed: int = number_option("--seed", 0, "Random seed", low=0, integer=True),
    period: int = number_option(
        "--period", 2, "stack: period k of the mobile regions", low=1, high=100, integer=True
    ),
    cycles: int = number_option(
        "--cycles", 12, "stack: number of cycles", low=1, high=100000, integer=True
    ),
    frames_per_cycle: str = typer.Option(
        "10", "--frames-per-cycle", help="stack: frames per cycle (any real > 0)."
    ),
    fps: str | None = typer.Option(
        None, "--fps", help="stack: frame rate (frames/s); frames per cycle = fps / f."
    ),
    size: int = number_option(
        "--size", 96, "stack/melt: frame side (px)", low=8, high=65536, integer=True
    ),
    bead_px: int = number_option(
        "--bead-px", 4, "stack/melt: bead diameter (px)", low=1, high=1000, integer=True
    ),
    dtype: str = typer.Option("uint8", "--dtype", help="stack: uint8 | uint16 | float32."),
    f: str = typer.Option("60", "--f", help="accel, stack with --fps: drive frequency (Hz)."),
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
    from_model: str | None = typer.Option(
        None,
        "--from-model",
        help="observations: take the pattern states from this preset's model (A-D or TOML).",
    ),
    frequencies: str = typer.Option(
        "40,50,60,70", "--frequencies", help="observations: drive frequencies (Hz), a,b,c."
    ),
    offset: float = number_option(
        "--offset",
        0.0,
        "observations: Gamma shift of the model onsets (energy threshold)",
        low=-100.0,
        high=100.0,
    ),
    hysteresis: float = number_option(
        "--hysteresis",
        0.5,
        "observations: up-minus-down shift of the edges",
        low=-100.0,
        high=100.0,
    ),
    jitter: float = number_option(
        "--jitter", 0.1, "observations: run-to-run scatter", low=0.0, high=100.0
    ),
    step: float = number_option(
        "--step",
        0.5,
        "observations: Gamma step of the sweeps",
        low=0.0,
        low_open=True,
        high=100.0,
    ),
) -> None:
    """Write synthetic data with known ground truth (for tests, examples and demos)."""
    from ..experiment.workflows import write_synthetic

    obs_opts: dict | None = {"step": step, "hysteresis": hysteresis, "jitter": jitter}
    if from_model is not None and kind != "observations":
        raise bad_value("from_model", from_model, "only with `synth observations`")
    if from_model is not None:
        from ._common import params_from_options

        try:  # an unknown preset is refused before any work
            params_from_options(from_model, {})
        except InputError as exc:
            raise InputError(str(exc).replace("preset=", "from_model=", 1)) from None
        try:
            freqs = [parse_float("frequencies", x, "Hz") for x in frequencies.split(",") if x]
        except ValueError:
            raise bad_value("frequencies", frequencies, "comma-separated frequencies") from None
        obs_opts = dict(
            preset=from_model,
            frequencies=freqs,
            offset=offset,
            hysteresis=hysteresis,
            jitter=jitter,
            step=step,
        )
    sweep = ":" in gamma or "," in gamma
    rep = write_synthetic(
        kind,
        out,
        seed=seed,
        period=period,
        cycles=cycles,
        frames_per_cycle=parse_float("frames_per_cycle", frames_per_cycle),
        fps=_opt_float("fps", fps),
        size=size,
        bead_px=bead_px,
        dtype=dtype,
        f=parse_float("f", f, "Hz"),
        gamma=None if sweep else parse_float("gamma", gamma),
        gammas=_parse_gammas(gamma) if sweep else None,
        gamma_gas=gamma_gas,
        gamma_melt=gamma_melt,
        duration=duration,
        observations=obs_opts,
    )
    _report(rep, json_out, "synth")


for _cmd in (stability, compare, mobility, strobe, accel, melt, synth):
    app.deprecated(_cmd.__name__, f"wetgranular experiment {_cmd.__name__}", _cmd)
