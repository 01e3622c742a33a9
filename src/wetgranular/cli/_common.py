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
from typer.core import TyperCommand, TyperGroup

try:  # typer's vendored click (the one its commands use)
    from typer import _click as click
    from typer._click import types as _click_types  # noqa: F401
except ImportError:  # pragma: no cover
    import click  # type: ignore[no-redef]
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
    "experiment_app",
    "dem_app",
    "json_option",
    "quiet_option",
    "quantity",
    "warn_option",
    "parse_phase",
    "parse_phase_range",
    "main",
    "fail",
    "param_command",
    "parse_float",
    "parse_range",
    "range_size",
    "number_option",
    "echo_json",
    "shown",
    "progress_on",
]

#: ``-h`` and ``--help`` on every command and sub-app.
CONTEXT = {"help_option_names": ["-h", "--help"]}

#: The one metavar vocabulary of every help (tests/cli/test_grammar.py checks it):
#: FILE, FOLDER, PATH (file or folder by suffix), VALUE (a number, a unit allowed),
#: N (an integer), RANGE (start:stop:step or one value, a unit allowed), DRIVE (q:r:phi
#: terms), PHASE (cycles, or with a unit: 90deg), NAME (a choice or an identifier),
#: LIST (comma-separated), TEXT (anything else), ADDRESS (host, port or URL).
METAVARS = ("FILE", "FOLDER", "PATH", "VALUE", "N", "RANGE", "DRIVE", "PHASE", "NAME", "LIST",
            "TEXT", "ADDRESS")  # fmt: skip

#: Help panels of ``wetgranular --help``, in this order.
PANELS = (
    "Model at one point",
    "Diagrams",
    "Design and reproduction",
    "Experiment",
    "Simulations",
    "Interactive",
)


def _program(ctx) -> str:
    """``wetgranular SUB CMD`` for a context, whatever the program was called."""
    names = []
    while ctx is not None and ctx.parent is not None:
        names.append(ctx.info_name)
        ctx = ctx.parent
    return " ".join(["wetgranular", *reversed(names)])


def deprecation(old: str, new: str) -> None:
    """The one-line notice of a deprecated name on stderr."""
    typer.echo(
        f"`{old}` is deprecated: use `{new}`; the old name goes in the next release", err=True
    )


def _auto_metavar(param) -> str | None:
    """The metavar of an option or argument that did not name one (see :data:`METAVARS`)."""
    if getattr(param, "is_flag", False) or getattr(param, "count", False):
        return None
    kind = type(param.type).__name__
    help_text = (getattr(param, "help", None) or "").lower()
    if kind in ("Path", "TyperPath") or param.name in _FILE_NAMES:
        if "folder" in help_text and "file" in help_text:
            return "PATH"
        return "FOLDER" if "folder" in help_text else "FILE"
    if kind in ("IntParamType", "IntRange"):
        return "N"
    if kind in ("FloatParamType", "FloatRange", "NumberType"):
        return "VALUE"
    if kind == "Choice":
        return "NAME"
    if "start:stop:step" in help_text:
        return "RANGE"
    if "phase" in param.name:
        return "PHASE"
    if param.name in _NUMBER_NAMES:
        return "VALUE"
    if param.name in _N_NAMES:
        return "N"
    if param.name in _NAME_NAMES or "|" in help_text or " or " in help_text[:40]:
        return "NAME"
    return "TEXT"


#: Options and arguments (by parameter name) whose text values are files or folders, numbers
#: with an optional unit, integers and names: their metavar when the option names none.
_FILE_NAMES = {"out", "figure", "csv_out", "events_csv", "npy", "nc", "nc_out", "observations",
               "stack", "stacks", "traces", "dataset", "observed", "write_preset", "points",
               "average_out", "init"}  # fmt: skip
_NUMBER_NAMES = {"f", "gamma", "fps", "frames_per_cycle", "px_size", "radius_px",
                 "container_radius", "f_min", "f_max", "gamma_max", "stroke_max", "mu", "nu",
                 "alpha", "beta", "drive_coupling", "forcing", "box", "radius", "wall_damping",
                 "dt", "t_end", "noise", "cycle_time", "camera_noise", "shear_stiffness",
                 "shear_rupture_distance", "shear_damping", "mobility_share", "mobility_time",
                 "mobility_max", "connect_timeout"}  # fmt: skip
_N_NAMES = {"k", "seed", "size", "cycles", "saves", "strobe_cycles", "grid_size", "workers",
            "steps_per_cycle", "period", "top"}  # fmt: skip
_NAME_NAMES = {"preset", "presets", "experiment_preset", "kind", "movie", "fields", "scheme",
               "precision", "unit", "dtype", "parameter", "continuation", "direction",
               "continuation_axis", "orbit_class", "rupture", "from_model", "vary",
               "observables", "overlay"}  # fmt: skip


#: Factors from a phase unit to cycles (one turn of the drive).
_PHASE_UNITS = {"cycle": 1.0, "cycles": 1.0, "turn": 1.0, "deg": 1 / 360, "rad": 1 / (2 * math.pi)}


def _phase_split(text: str) -> tuple[str, str | None]:
    t = text.strip()
    for unit in sorted(_PHASE_UNITS, key=len, reverse=True):
        if t.endswith(unit):
            return t[: -len(unit)].strip(), unit
    return t, None


def _canon(unit: str) -> str:
    return "cycle" if unit in ("cycle", "cycles", "turn") else unit


def _bare_notice(name: str, text: str, bare: str) -> None:
    warn_text(
        f"a bare --{name.replace('_', '-')} {text} is read in {bare} and is deprecated: write "
        f"the unit ({text}{bare}) or cycles; bare numbers become cycles in the next release"
    )


def parse_phase(
    name: str, text: str, *, bare: str = "cycle", to: str = "cycle", notice: bool = True
) -> float:
    """A drive phase in cycles (``0.25``) or with a unit (``90deg``, ``1.57rad``, ``0.25cycle``).

    ``bare`` is the unit of a bare number: ``cycle`` is the grammar; an option whose bare
    numbers were degrees or radians keeps reading them so for one release, with a notice.
    Returns the phase in the unit ``to`` (unchanged, bit for bit, when it is already in it).
    """
    number, unit = _phase_split(str(text))
    if unit is None:
        unit = bare
        if notice and _canon(bare) != "cycle":
            _bare_notice(name, str(text), bare)
    value = to_number(name, number)
    if _canon(unit) == _canon(to):
        return value
    return value * _PHASE_UNITS[unit] / _PHASE_UNITS[to]


def parse_phase_range(name: str, text: str, *, bare: str = "cycle", to: str = "cycle"):
    """``start:stop:step`` (stop inclusive) or one phase, each with its own unit or none."""
    import numpy as np

    from ..base.errors import grid_count

    parts = str(text).split(":")
    last = _phase_split(parts[-1])[1]
    if last is not None and all(_phase_split(p)[1] is None for p in parts[:-1]):
        parts = [p + last for p in parts[:-1]] + [parts[-1]]  # 0:360:5deg
    if len(parts) not in (1, 3):
        raise InputError(f"{name}={text!r} is not allowed: use start:stop:step or one value")
    if _canon(bare) != "cycle" and any(_phase_split(p)[1] is None for p in parts):
        _bare_notice(name, str(text), bare)
    values = [parse_phase(name, p, bare=bare, to=to, notice=False) for p in parts]
    if len(values) == 1:
        return np.array(values)
    start, stop, step = values
    count = grid_count(name, start, stop, step, shown=text)
    return start + step * np.arange(count)


def to_number(name: str, text: str) -> float:
    from ..base.errors import to_number as check

    return check(name, text)


def warn_text(text: str) -> None:
    """One deprecation line on stderr, as it is written."""
    typer.echo(text, err=True)


def warn_option(old: str, new: str) -> None:
    """The one-line notice of a deprecated option of the running command."""
    from typer._click.globals import get_current_context

    ctx = get_current_context(silent=True)
    where = _program(ctx) if ctx is not None else "wetgranular"
    deprecation(f"{where} {old}", f"{where} {new}")


class GrammarCommand(TyperCommand):
    """A command with the shared grammar: styled metavars and deprecated option names.

    ``renamed`` maps a deprecated option (``--plot``) to its new name (``--figure``): the old
    name still works for one release, hidden from the help, with a one-line notice.
    ``deprecated_name`` is set on the hidden command of a deprecated command name.
    """

    renamed: dict[str, str] = {}
    new_name: str | None = None

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        for param in self.params:
            if getattr(param, "metavar", None) is None:
                meta = _auto_metavar(param)
                if meta is not None:
                    param.metavar = meta

    def parse_args(self, ctx, args: list[str]) -> list[str]:
        if self.new_name is not None:
            deprecation(_program(ctx), self.new_name)
        if self.renamed:
            args = _rename_options(ctx, args, self.renamed)
        return super().parse_args(ctx, args)


def _rename_options(ctx, args: list[str], renamed: dict[str, str]) -> list[str]:
    out = []
    told = set()
    for i, a in enumerate(args):
        if a == "--":
            out.extend(args[i:])
            break
        flag, eq, value = a.partition("=")
        if flag in renamed:
            if flag not in told:
                told.add(flag)
                where = _program(ctx)
                deprecation(f"{where} {flag}", f"{where} {renamed[flag]}")
            a = renamed[flag] + eq + value
        out.append(a)
    return out


class GrammarGroup(TyperGroup):
    """A group whose help lists its commands by topic (plain text, no rich needed).

    ``default_command``: a group that replaced a command of the same name (``dem``) runs
    that command (with the deprecation notice) when the first argument is an option.
    """

    default_command: str | None = None

    def format_commands(self, ctx, formatter) -> None:
        rows: dict[str, list[tuple[str, str]]] = {}
        commands = [
            (name, cmd)
            for name in self.list_commands(ctx)
            if (cmd := self.get_command(ctx, name)) is not None and not cmd.hidden
        ]
        if not commands:
            return
        limit = formatter.width - 6 - max(len(n) for n, _ in commands)
        for name, cmd in commands:
            panel = getattr(cmd, "rich_help_panel", None) or "Commands"
            rows.setdefault(panel, []).append((name, cmd.get_short_help_str(limit)))
        order = [p for p in PANELS if p in rows] + [p for p in rows if p not in PANELS]
        for panel in order:
            with formatter.section(panel):
                formatter.write_dl(rows[panel])

    def parse_args(self, ctx, args: list[str]) -> list[str]:
        names = ctx.help_option_names
        if self.default_command and args and args[0].startswith("-") and args[0] not in names:
            deprecation(_program(ctx), f"{_program(ctx)} {self.default_command}")
            args = [self.default_command, *args]
        return super().parse_args(ctx, args)


class App(typer.Typer):
    """The typer app of the package: :class:`GrammarCommand` commands, ``-h``, topic panels."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("cls", GrammarGroup)
        kwargs.setdefault("context_settings", CONTEXT)
        kwargs.setdefault("add_completion", False)
        kwargs.setdefault("pretty_exceptions_enable", False)
        kwargs.setdefault("rich_markup_mode", None)
        kwargs.setdefault("no_args_is_help", True)
        super().__init__(*args, **kwargs)

    def command(self, name: str | None = None, *, renamed: dict[str, str] | None = None,
                new_name: str | None = None, **kwargs: Any):  # fmt: skip
        """Register a command; ``renamed`` old -> new option names (deprecated aliases)."""
        if "cls" not in kwargs:
            attrs = {"renamed": dict(renamed or {}), "new_name": new_name}
            kwargs["cls"] = type("Command", (GrammarCommand,), attrs)
        return super().command(name, **kwargs)

    def deprecated(self, old: str, new: str, func, renamed: dict[str, str] | None = None):
        """Keep ``wetgranular OLD`` working for one release (hidden, one-line notice)."""
        self.command(old, hidden=True, new_name=new, renamed=renamed)(func)
        return func


_TREES: dict[tuple, Any] = {}


def _registry_key(a: typer.Typer) -> tuple:
    groups = tuple(
        _registry_key(g.typer_instance) for g in a.registered_groups if g.typer_instance
    )
    return (id(a), len(a.registered_commands), groups)


def click_tree() -> Any:
    """The app's click command tree, built once per state of the command registry.

    ``typer.main.get_command(app)`` builds the whole tree (35 commands, their options and
    hidden aliases: 50-150 ms); :func:`modern_argv` and every command line run in one process
    (the test suite's in-process runner, the explorer) share one build. It is rebuilt when a
    command or group is registered. Nothing of a run is kept on the tree (click makes a new
    context for each command line).
    """
    import typer.main

    key = _registry_key(app)
    tree = _TREES.get(key)
    if tree is None:
        _TREES.clear()
        tree = _TREES[key] = typer.main.get_command(app)
    return tree


def modern_argv(argv: list[str]) -> list[str]:
    """An old command line in today's grammar: renamed commands and options (issue 24).

    ``["mobility", "s.tif", "--out", "m.png"]`` becomes ``["experiment", "mobility", "s.tif",
    "--figure", "m.png"]``; ``dem --f ...`` becomes ``dem run --f ...``.  Read off the
    commands' own registry (the deprecated names and each command's ``renamed`` options), so
    it follows every rename; scripts and the fault tables written before the grammar use it.
    """
    args = [str(a) for a in argv]
    node: Any = click_tree()
    out: list[str] = []
    i = 0
    while hasattr(node, "commands") and i < len(args):  # a group (typer vendors click)
        name = args[i]
        if name.startswith("-"):
            default = getattr(node, "default_command", None)
            if default is None:
                break
            name, i = default, i - 1  # ``dem --f ...``: the group's default command
        sub = node.commands.get(name)
        if sub is None:
            break
        new = getattr(sub, "new_name", None)
        if new:  # a deprecated name: follow it to the command it became
            path = new.split()[1:]
            node = click_tree()
            for part in path:
                node = node.commands[part]
            out = path
        else:
            out.append(name)
            node = sub
        i += 1
    renamed = getattr(node, "renamed", None) or {}
    rest = []
    for a in args[i:]:
        key, eq, val = a.partition("=")
        if key in renamed:
            a = renamed[key] + (eq + val if eq else "")
        rest.append(a)
    return out + rest


def _version(value: bool) -> None:
    if value:
        from ..base.version import version

        typer.echo(f"wetgranular {version()}")
        raise typer.Exit()


app = App(
    name="wetgranular",
    help="Wet granular matter under vertical vibration: bouncing model, diagrams, experiments.",
)


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """Wet granular matter under vertical vibration: bouncing model, diagrams, experiments."""


#: ``wetgranular experiment ...``: the analyses of recordings and observations.
experiment_app = App(
    name="experiment",
    help="Analyses of experiments: observations, recordings, accelerometer traces, synthetic "
    "data.",
)
#: ``wetgranular dem ...``: the discrete-element simulations (Yade).
dem_app = App(
    name="dem",
    help="Discrete-element simulations of the layer (Yade): one point, many points, pull-off.",
    cls=type("DemGroup", (GrammarGroup,), {"default_command": "run"}),
)
app.add_typer(experiment_app, rich_help_panel="Experiment")
app.add_typer(dem_app, rich_help_panel="Simulations")


class NumberType(click.types.ParamType):
    """A number with an optional unit, converted to SI by :mod:`wetgranular.base.units`."""

    name = "value"

    def __init__(self, unit: str = "", integer: bool = False) -> None:
        self.unit = unit
        self.integer = integer

    def convert(self, value, param, ctx):
        return value  # the option's callback checks the range with the same metadata


def quantity(name: str, unit: str = ""):
    """A click type for ``typer.Option(click_type=...)``: text with a unit -> SI float."""

    class Quantity(click.types.ParamType):
        name = "value"

        def convert(self, value, param, ctx):
            if value is None or isinstance(value, float):
                return value
            return parse_float(name, value, unit)

    return Quantity()


#: The option of every command that prints JSON.
def json_option(what: str = "the result"):
    return typer.Option(False, "--json", help=f"Print {what} as JSON on stdout.")


#: The option of every long command.
def quiet_option():
    return typer.Option(False, "--quiet", help="No progress bar or progress messages.")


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
    cmd = click_tree()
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
        try:
            _main(argv)
        except KeyboardInterrupt:  # before _main's own handling (its imports, its set-up)
            _interrupted()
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
    shown = _show_progress("--quiet" not in argv)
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
    finally:
        _hide_progress(shown)
    sys.exit(0)


def _show_progress(on: bool) -> logging.Handler | None:
    """Show the progress lines and the compile note on stderr (plain lines), unless --quiet.

    They are INFO records of the ``wetgranular.progress`` logger
    (:func:`wetgranular.base.io.progress_bar`, :mod:`wetgranular.base.numba_cache`); with
    ``--quiet`` the logger stays at the root's WARNING level and says nothing.
    """
    from ..base.io import PROGRESS_LOGGER

    if not on:
        return None
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(message)s"))
    lg = logging.getLogger(PROGRESS_LOGGER)
    lg.addHandler(handler)
    lg.setLevel(logging.INFO)
    lg.propagate = False
    return handler


def _hide_progress(handler: logging.Handler | None) -> None:
    from ..base.io import PROGRESS_LOGGER

    if handler is None:
        return
    lg = logging.getLogger(PROGRESS_LOGGER)
    lg.removeHandler(handler)
    lg.setLevel(logging.NOTSET)
    lg.propagate = True


def progress_on(quiet: bool) -> bool:
    """The ``progress`` argument of a library call from a command: on unless ``--quiet``.

    On a terminal that is a tqdm bar; otherwise one line per step or per 10 % on stderr
    (:func:`wetgranular.base.io.progress_bar`).
    """
    return not quiet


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

    return typer.Option(
        default,
        flag,
        help=f"{help}: {allowed}.",
        callback=check,
        click_type=NumberType(unit, integer),
        metavar="N" if integer else "VALUE",
    )


def shown(x: Any, digits: int = 6) -> str:
    """A value for a text table: floats to ``digits`` significant digits, the rest as str.

    Terminal tables show 4-6 significant digits (``5.62548``, not ``5.625479766159749``);
    ``--json``, ``--csv`` and the data files keep full precision.
    """
    if isinstance(x, bool) or x is None:
        return str(x)
    if isinstance(x, float) or (hasattr(x, "dtype") and getattr(x.dtype, "kind", "") == "f"):
        return f"{float(x):.{digits}g}"
    return str(x)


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


def echo_json(
    obj: Any, schema: str, *, units: dict[str, str] | None = None, key: str = "items"
) -> None:
    """Print ``obj`` as a JSON document on stdout (NaN and inf become null).

    The document names its ``schema`` (``"wetgranular.NAME/VERSION"``) and carries the
    ``units`` of its numbers (:func:`wetgranular.base.io.json_document`; a list goes under
    ``key``).
    """
    from ..base.io import json_document

    obj = json_document(obj, schema, units=units, key=key)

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


def param_metavar(name: str) -> str:
    """The metavar of a model parameter's option (see :data:`METAVARS`)."""
    info = PARAM_INFO[name]
    if name == "drive":
        return "DRIVE"
    if "choices" in info or info.get("kind") == "str":
        return "NAME"
    return "N" if info.get("kind") == "int" else "VALUE"


def param_command(func):
    """Decorate a command so it takes ``--preset`` and one option per model parameter.

    The wrapped function receives ``params`` (a :class:`~wetgranular.model.params.Params`).
    A command with an option of its own under a parameter's name (``dem run --restitution``,
    the beads' binary restitution) takes the model parameter as ``--model-NAME``.
    """
    sig = inspect.signature(func)
    # python name of each parameter's option: its own, or model_NAME beside a command's own
    pnames = {n: ("model_" + n if n in sig.parameters else n) for n in PARAM_NAMES}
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
                pnames[name],
                inspect.Parameter.KEYWORD_ONLY,
                default=typer.Option(
                    None,
                    "--" + pnames[name].replace("_", "-"),
                    help=help_text,
                    metavar=param_metavar(name),
                ),
                annotation=str | None,
            )
        )

    takes_phase = "phase_term" in sig.parameters

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        preset = kwargs.pop("preset")
        _PRESET["name"] = preset
        overrides = {name: kwargs.pop(pnames[name]) for name in PARAM_NAMES}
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
