"""Shared CLI machinery: the typer app, one-line errors, parameter options with units."""

from __future__ import annotations

import functools
import inspect
import json
import logging
import math
import sys
from typing import Any

import typer

try:  # typer >= 0.20 vendors its own click; 0.28 moved Abort and Exit to typer.exceptions
    from typer._click import exceptions as _click_exc
except ImportError:  # pragma: no cover
    from click import exceptions as _click_exc
try:
    from typer import exceptions as _typer_exc
except ImportError:  # pragma: no cover
    _typer_exc = _click_exc

from ..base.errors import InputError
from ..base.units import parse_float, parse_range, range_size  # noqa: F401 (the commands use them)
from ..model.params import PARAM_INFO, PARAM_NAMES, Params, range_help

__all__ = [
    "app",
    "main",
    "fail",
    "param_command",
    "parse_float",
    "parse_range",
    "range_size",
    "number_option",
    "echo_json",
]

app = typer.Typer(
    name="wetgranular",
    help="Wet granular matter under vertical vibration: bouncing model, diagrams, experiments.",
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    no_args_is_help=True,
)

log = logging.getLogger("wetgranular.cli")


def fail(message: str) -> None:
    """Abort the command with one line on stderr and exit code 2."""
    raise InputError(message)


class _Never(Exception):
    """Placeholder for an exception class the installed click does not define."""


_USAGE = getattr(_click_exc, "UsageError", _Never)
_ABORT = getattr(_typer_exc, "Abort", None) or getattr(_click_exc, "Abort", _Never)
_EXIT = getattr(_typer_exc, "Exit", None) or getattr(_click_exc, "Exit", _Never)


#: Largest cycle cap for which ``wetgranular point`` runs the kernels interpreted.
INTERPRETED_CAP = 1000


def _one_cheap_point(argv: list[str]) -> bool:
    """Whether the command line asks for one point whose kernels run faster interpreted.

    That is ``point`` without ``--basins`` (many starts) and with a cycle cap of at most
    :data:`INTERPRETED_CAP` (a chaotic point runs until the cap: about 0.2 s interpreted at
    the default 400, against about 0.5 s for importing numba and loading the compiled kernels).
    """
    if not argv or argv[0] != "point" or "--basins" in argv or "--help" in argv:
        return False
    for i, a in enumerate(argv):
        value = None
        if a == "--cycle-cap" and i + 1 < len(argv):
            value = argv[i + 1]
        elif a.startswith("--cycle-cap="):
            value = a.split("=", 1)[1]
        if value is not None:
            try:
                if float(value) > INTERPRETED_CAP:
                    return False
            except ValueError:
                return True  # the parameter check reports it
    return True


def run() -> None:
    """Console entry point (``wetgranular ...``): :func:`main` on ``sys.argv``.

    For one cheap point (:func:`_one_cheap_point`) the kernels run interpreted, without
    importing numba (see :mod:`wetgranular.core._jit`): the same results, about 3x sooner.
    ``WETGRANULAR_KERNELS=compiled`` in the environment keeps them compiled.
    """
    import os

    argv = sys.argv[1:]
    if _one_cheap_point(argv) and "wetgranular.core._jit" not in sys.modules:
        os.environ.setdefault("WETGRANULAR_KERNELS", "interpreted")
    main(argv)


def _invoke(argv: list[str]) -> None:
    """Run the command line through click directly.

    Not ``app(args, standalone_mode=False)``: typer turns a ``KeyboardInterrupt`` into
    ``Exit(130)`` and *returns* it there, which loses the interrupt (and what it kept).
    """
    try:
        from typer._click.utils import _detect_program_name

        prog = _detect_program_name()
    except (ImportError, AttributeError):  # pragma: no cover
        prog = "wetgranular"
    cmd = typer.main.get_command(app)
    with cmd.make_context(prog, list(argv)) as ctx:
        cmd.invoke(ctx)


def _interrupted() -> None:
    from ..base.io import resumable_note

    note = resumable_note()
    typer.echo(f"interrupted: {note}" if note else "interrupted", err=True)
    _forget_unhandled_interrupt()
    sys.exit(130)


def _forget_unhandled_interrupt() -> None:
    """Keep exit code 130 when Ctrl-C hit an import run by a C extension.

    CPython notes a ``KeyboardInterrupt`` escaping code that C runs with ``PyRun_*`` (some
    extension modules do while they are imported) and, even though the interrupt was then
    handled here, ``python -m`` ends by killing itself with SIGINT (exit code -2 instead of
    130).  Running one statement through ``PyRun_SimpleStringFlags`` clears that note.
    """
    try:
        import ctypes

        ctypes.pythonapi.PyRun_SimpleStringFlags(b"pass", None)
    except (ImportError, AttributeError, OSError):  # pragma: no cover - not CPython
        pass


class _HeldWarnings(logging.Filter):
    """Hold the warnings of a command back until it ends (installed on the stderr handlers).

    A refused command (exit 2) then prints only its one error line (a warning about a
    column, a public address, ... is dropped with it); any other ending shows them.
    """

    def __init__(self) -> None:
        super().__init__()
        self.held: list[logging.LogRecord] = []
        self.handlers: list[logging.Handler] = []

    def install(self) -> None:
        self.held.clear()
        self.handlers = [
            h
            for h in logging.getLogger().handlers
            if isinstance(h, logging.StreamHandler) and getattr(h, "stream", None) is sys.stderr
        ]
        for h in self.handlers:
            h.addFilter(self)

    def filter(self, record: logging.LogRecord) -> bool:
        if record.levelno >= logging.WARNING and self.handlers:
            if not any(r is record for r in self.held):
                self.held.append(record)
            return False
        return True

    def release(self, show: bool = True) -> None:
        """Stop holding; print the held warnings (``show``) or drop them."""
        handlers, self.handlers = self.handlers, []
        for h in handlers:
            h.removeFilter(self)
        held, self.held = self.held, []
        if show:
            for record in held:
                for h in handlers:
                    h.handle(record)


_HELD = _HeldWarnings()


def release_warnings() -> None:
    """Print the warnings held back so far (a long-running command that has started)."""
    _HELD.release(show=True)


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the app, turning bad input into one line and exit code 2.

    Ctrl-C gives one line (``interrupted``, or ``interrupted: WHAT kept, rerun with
    --resume`` when the run kept something to resume from) and exit code 130, also when the
    interrupt arrives inside a compiled kernel (a ``SystemError`` carrying it).  Every output
    is locked for the life of the command (:func:`wetgranular.base.io.locked_outputs`).
    """
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    _HELD.install()  # warnings are shown when the command ends, unless it is refused
    try:
        _main(argv)
    except SystemExit as end:
        _HELD.release(show=end.code != 2)
        raise
    except BaseException:
        _HELD.release(show=True)
        raise


def _main(argv: list[str]) -> None:
    from ..base.errors import interruption
    from ..base.io import (
        Terminated,
        check_interrupted,
        forget_sizes,
        install_sigterm_handler,
        locked_outputs,
        set_command,
        sigint_remembered,
    )

    install_sigterm_handler()
    set_command(argv)
    forget_sizes()
    try:
        with sigint_remembered(), locked_outputs():
            _invoke(argv)
            check_interrupted()  # a Ctrl-C that a library swallowed still ends in 130
    except Terminated:
        typer.echo("error: terminated", err=True)
        sys.exit(143)
    except SystemExit:
        raise
    except BaseException as exc:  # noqa: BLE001 - every failure becomes one line
        if interruption(exc) is not None or isinstance(exc, _ABORT):
            _interrupted()
        _report(exc)
    sys.exit(0)


def _report(exc: BaseException) -> None:
    """One line and an exit code for a failure that is not an interruption."""
    if isinstance(exc, InputError):
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)
    if isinstance(exc, _USAGE):
        typer.echo(f"error: {exc.format_message()}", err=True)
        sys.exit(2)
    if isinstance(exc, _EXIT):
        sys.exit(exc.exit_code)
    if isinstance(exc, FileNotFoundError):
        typer.echo(f"error: file not found: {exc.filename}", err=True)
        sys.exit(2)
    if isinstance(exc, BrokenPipeError):
        sys.stderr.close()
        sys.exit(0)
    if isinstance(exc, MemoryError):
        typer.echo("error: out of memory (use a smaller grid, stack or size)", err=True)
        sys.exit(1)
    from ..base.io import is_no_space, no_space_error

    if is_no_space(exc):  # the outputs of this run are already removed
        typer.echo(f"error: {no_space_error(exc)}", err=True)
        sys.exit(2)
    if isinstance(exc, OSError):  # a fault of the machine (I/O error), not the input
        where = f": {exc.filename}" if getattr(exc, "filename", None) else ""
        text = str(exc).strip()
        what = exc.strerror or (text.splitlines()[0][:200] if text else type(exc).__name__)
        typer.echo(f"error: {what}{where}", err=True)
        sys.exit(1)
    raise exc


def number_option(
    flag: str,
    default: Any,
    help: str,  # noqa: A002 - typer's name
    *,
    low: float | None = None,
    low_open: bool = False,
    high: float | None = None,
    high_open: bool = False,
    integer: bool = False,
    unit: str = "",
    optional: bool = False,
) -> Any:
    """A typer option whose help text and validation come from the same range metadata.

    The help reads ``"<help>: <allowed> [default]"`` and the value is checked by
    :func:`~wetgranular.base.errors.to_number` / :func:`~wetgranular.base.errors.to_int` with
    exactly
    that range, so an option never accepts what its help refuses (NaN, inf, out of range).
    """
    from ..base.errors import range_text, to_int, to_number

    name = flag.lstrip("-").replace("-", "_")
    allowed = range_text(
        low=low, low_open=low_open, high=high, high_open=high_open, integer=integer, unit=unit
    )

    def check(value: Any) -> Any:
        if value is None and optional:
            return None
        if integer:
            return to_int(name, value, low=low, high=high)  # type: ignore[arg-type]
        return to_number(
            name, value, low=low, low_open=low_open, high=high, high_open=high_open, unit=unit
        )

    return typer.Option(default, flag, help=f"{help}: {allowed}.", callback=check)


#: Bytes per start of ``--basins``: the start table (n x 5 floats) and its construction.
BASIN_START_BYTES = 72


def check_basins(
    basins: int,
    cells: int,
    params: Params,
    *,
    force: bool = False,
    workers: int | None = None,
    cell_bytes: float = 0.0,
    copies: int = 1,
) -> None:
    """Refuse ``--basins N`` on ``cells`` points whose memory or time is too large.

    Parameters
    ----------
    basins : int
        Starts per cell (already an integer >= 1).
    cells : int
        Points (cells) that get ``basins`` starts each.
    params : Params
        For the cycle cap (a chaotic orbit runs to it).
    force : bool
        Lift the one-hour time cap (``--force``).
    workers : int, optional
        Cores used (default all).
    cell_bytes : float
        Memory of the rest of the run (bytes), checked with the starts.
    copies : int
        Orbits per start (2 for an up and a down continuation).
    """
    from ..base.limits import check_budget, cores, orbit_seconds

    orbits = float(basins) * cells * copies
    used = min(cores(workers), max(1, int(cells)))  # the cells run in parallel, not the starts
    check_budget(
        "basins",
        value=basins,
        what=f"{orbits:.3g} orbits ({basins} starts x {cells} cells)",
        nbytes=BASIN_START_BYTES * float(basins) + cell_bytes,
        seconds=orbit_seconds(orbits, cycle_cap=params.cycle_cap, workers=used),
        force=force,
        hint="use fewer starts or cells",
    )


def echo_json(obj: Any) -> None:
    """Print ``obj`` as JSON on stdout (NaN and inf become null)."""

    def clean(x: Any) -> Any:
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [clean(v) for v in x]
        if hasattr(x, "item") and callable(x.item):
            return clean(x.item())
        return x

    typer.echo(json.dumps(clean(obj), indent=2))


def params_from_options(preset: str, overrides: dict[str, Any]) -> Params:
    """Build parameters from a preset name and CLI overrides (strings with optional units)."""
    from ..model.presets import preset as load

    clean = {k: v for k, v in overrides.items() if v is not None}
    for key in ("cycle_cap",):
        if key in clean:
            try:
                clean[key] = int(clean[key])
            except ValueError:
                raise InputError(f"{key}={clean[key]!r} is not allowed: an integer") from None
    return load(preset, **clean)


_PRESET: dict[str, str] = {}


def preset_input() -> str | None:
    """The preset TOML file the running command reads (an input), or None for a shipped set."""
    name = _PRESET.get("name")
    return name if name is not None and str(name).lower().endswith(".toml") else None


def param_command(func):
    """Decorate a command so it takes ``--preset`` and one option per model parameter.

    The wrapped function receives ``params`` (a :class:`~wetgranular.model.params.Params`).
    """
    sig = inspect.signature(func)
    kept = [p for p in sig.parameters.values() if p.name not in ("params", "phase_term")]
    extra = [
        inspect.Parameter(
            "preset",
            inspect.Parameter.KEYWORD_ONLY,
            default=typer.Option("A", "--preset", help="Preset name (A-D) or a TOML file."),
            annotation=str,
        )
    ]
    for name in PARAM_NAMES:
        info = PARAM_INFO[name]
        unit = info.get("unit") or ""
        help_text = info["description"] + (f" [{unit}]" if unit else "")
        allowed = range_help(name)  # the same metadata validates the value
        help_text += f": {allowed}" if allowed else ""
        extra.append(
            inspect.Parameter(
                name,
                inspect.Parameter.KEYWORD_ONLY,
                default=typer.Option(None, "--" + name.replace("_", "-"), help=help_text),  # noqa: E501
                annotation=str | None,
            )
        )

    takes_phase = "phase_term" in sig.parameters

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        preset = kwargs.pop("preset")
        _PRESET["name"] = preset
        overrides = {name: kwargs.pop(name) for name in PARAM_NAMES}
        drive = overrides.get("drive")
        if drive is not None and "PHI" in drive:
            # a swept drive phase: --drive 1/2:0.2:PHI --phase 0:360:5
            terms = drive.split(",")
            marked = [i for i, t in enumerate(terms) if t.strip().endswith(":PHI")]
            if not takes_phase or len(marked) != 1:
                raise InputError(
                    f"drive={drive!r} is not allowed: PHI (a swept phase) needs `diagram "
                    "--phase START:STOP:STEP` and exactly one term written q:r:PHI"
                )
            overrides["drive"] = drive.replace("PHI", "0")
            kwargs["phase_term"] = marked[0]
        params = params_from_options(preset, overrides)
        return func(*args, params=params, **kwargs)

    wrapper.__signature__ = sig.replace(parameters=kept + extra)  # type: ignore[attr-defined]
    return wrapper
