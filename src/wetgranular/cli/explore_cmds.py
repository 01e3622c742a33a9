"""CLI command ``explore``: the interactive explorer in the browser (a local web server)."""

from __future__ import annotations

import functools
import inspect
from pathlib import Path
from typing import Any

import typer

from ..base.errors import InputError
from ..model.params import PARAM_INFO, PARAM_NAMES
from ._common import app, echo_json, number_option

__all__ = ["explore_cmd"]


def _with_parameter_options(func):
    """Add ``--preset`` (default: the dataset's, else A) and one option per model parameter.

    Unlike :func:`~wetgranular.cli._common.param_command` the command receives the preset
    name (None when not given) and the overrides, because a dataset given on the command
    line brings its own parameters.
    """
    sig = inspect.signature(func)
    kept = [p for p in sig.parameters.values() if p.name not in ("preset", "overrides")]
    extra = [
        inspect.Parameter(
            "preset",
            inspect.Parameter.KEYWORD_ONLY,
            default=typer.Option(
                None, "--preset", help="Preset name (A-D) or a TOML file (default: the "
                "dataset's parameters, else A)."
            ),
            annotation=str | None,
        )
    ]  # fmt: skip
    for name in PARAM_NAMES:
        info = PARAM_INFO[name]
        unit = info.get("unit") or ""
        help_text = info["description"] + (f" [{unit}]" if unit else "")
        if "choices" in info:
            help_text += " (" + "|".join(info["choices"]) + ")"
        extra.append(
            inspect.Parameter(
                name,
                inspect.Parameter.KEYWORD_ONLY,
                default=typer.Option(None, "--" + name.replace("_", "-"), help=help_text),
                annotation=str | None,
            )
        )

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        preset = kwargs.pop("preset")
        overrides = {name: kwargs.pop(name) for name in PARAM_NAMES}
        return func(*args, preset=preset, overrides=overrides, **kwargs)

    wrapper.__signature__ = sig.replace(parameters=kept + extra)  # type: ignore[attr-defined]
    return wrapper


def _warm_up(session) -> None:
    """Load the click's kernels in the background (trajectory, strip): the first click is fast."""
    import threading

    def run() -> None:
        from ..model.attractors import bifurcation
        from ..model.point import trajectory

        try:
            f0, g0 = float(session.f[session.f.size // 2]), float(session.gamma[-1])
            trajectory(session.params, f0, g0, 1.0)
            bifurcation(session.params, f0, [g0 / 2, g0], impacts=2, locate=False)
        except Exception:  # noqa: BLE001 - only a warm-up; the click reports real errors
            pass

    threading.Thread(target=run, name="wetgranular-warm-up", daemon=True).start()


@app.command("explore", rich_help_panel="Interactive")
@_with_parameter_options
def explore_cmd(
    dataset: Path | None = typer.Argument(
        None, help="Diagram to start from (.nc or .zarr, from `diagram --out`)."
    ),
    f: str | None = typer.Option(
        None, "--f", help="Frequencies start:stop:step (Hz; default the dataset's or 20:120:0.5)."
    ),
    gamma: str | None = typer.Option(
        None, "--gamma", help="Gamma values start:stop:step (default the dataset's or 0:30:0.05)."
    ),
    port: int = typer.Option(8765, "--port", help="Port (0: any free port)."),
    host: str = typer.Option(
        "127.0.0.1", "--host", help="Address to listen on (default: this machine only)."
    ),
    no_browser: bool = typer.Option(False, "--no-browser", help="Do not open a browser."),
    json_out: bool = typer.Option(
        False, "--json", help="Print the explorer's address as JSON on stdout."
    ),
    workers: int | None = typer.Option(None, "--workers", help="Cores to use (default all)."),
    basins: str | None = number_option(
        "--basins",
        None,
        "Find coexisting attractors from N starts per cell (the hover shows how many)",
        low=1,
        integer=True,
        optional=True,
    ),
    observables: str | None = typer.Option(
        None,
        "--observables",
        help="Orbit observables in the hover: all or a comma-separated list.",
        metavar="LIST",
    ),
    preset: str | None = None,
    overrides: dict | None = None,
) -> None:
    """Interactive explorer in the browser: click a cell, see its orbit; change a parameter."""
    from ..explore.server import check_host_port

    check_host_port(host, port)
    if workers is not None and workers < 1:
        raise InputError(f"workers={workers!r} is not allowed: an integer >= 1")
    if observables is not None:  # '' or ',,' is refused, not taken as none or all
        from ..model.attractors import check_observables

        check_observables(observables)
    if dataset is not None and dataset.suffix.lower() not in (".nc", ".zarr"):
        raise InputError(
            f"dataset={str(dataset)!r} is not allowed: a diagram file ending in .nc or .zarr"
        )
    if f is not None or gamma is not None:  # the grid's memory and time, before serving a page
        from .sweep_cmds import DEFAULT_F, DEFAULT_GAMMA, check_cells

        check_cells(f or DEFAULT_F, gamma or DEFAULT_GAMMA, False, workers=workers)
    try:
        import panel  # noqa: F401
    except ImportError:
        raise InputError(
            "explore is not allowed: Panel is not installed (pip install 'wetgranular[explore]')"
        ) from None
    from ..explore import make_session
    from ..explore.app import Explorer
    from ..explore.server import serve
    from ..sweep.diagram import read_dataset

    ds = read_dataset(dataset) if dataset is not None else None
    ov = dict(overrides or {})
    ov.update(basins=basins, observables=observables)
    # build one session now: bad parameters or grids fail here, with the CLI's one line
    first = [make_session(ds, preset=preset, f=f, gamma=gamma, workers=workers, **ov)]
    title = "wetgranular explorer" + (f": {dataset.name}" if dataset is not None else "")
    _warm_up(first[0])

    def page():
        s = (
            first.pop()
            if first
            else make_session(ds, preset=preset, f=f, gamma=gamma, workers=workers, **ov)
        )
        if dataset is not None:
            s.source = str(dataset)
        return Explorer(s, title=title).layout

    def ready(url: str) -> None:
        from ._common import release_warnings

        release_warnings()  # the server runs: its warnings (a public address) show now
        if json_out:
            echo_json({"url": url}, "explore")
        else:
            typer.echo(f"explorer at {url} (Ctrl-C to stop)")

    serve(page, host=host, port=port, show=not no_browser, title=title, ready=ready)
