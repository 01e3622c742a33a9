r"""Find Debian's Yade and run a generated script in it, as a subprocess.

Yade is never imported into the project's environment.  :func:`find_yade` locates the
``yade`` launcher on ``PATH`` and reads from it the interpreter it runs under (its shebang)
and its library directory (the ``sys.path.insert`` line); :func:`run_script` then runs the
generated script with that interpreter, the script putting the library directory on its own
``sys.path`` ("Yade as a Python library").

Why not the launcher itself: ``yade`` (2023.02a) always starts a TCP Python prompt on port
9000 (or the next free one) and an XML-RPC info server on port 21000 (or next), both bound to
all interfaces (the prompt refuses non-loopback clients, the XML-RPC server does not).
Library mode starts neither: a DEM run opens no listening socket at all (checked with
``ss -ltnp`` during a run, see :doc:`/guide/dem`).

Examples
--------
>>> from wetgranular.dem.runner import parse_launcher
>>> text = "#!/usr/bin/python3.11\nsys.path.insert(1,'/usr/lib/yade-double/py')\n"
>>> parse_launcher(text)
('/usr/bin/python3.11', '/usr/lib/yade-double/py')
"""

from __future__ import annotations

import logging
import os
import re
import shutil
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from ..base.errors import InputError

__all__ = ["YadeInstall", "YadeMissing", "YadeFailed", "find_yade", "parse_launcher", "run_script"]

log = logging.getLogger(__name__)

#: The one-line message when Yade is absent (the CLI exits with code 2).
MISSING = (
    "yade is not installed: the DEM needs Debian's package (apt-get install -y yade; "
    "pip install wetgranular[dem] brings nothing from PyPI)"
)


class YadeMissing(InputError):
    """Yade is not installed (or its launcher cannot be understood)."""


class YadeFailed(RuntimeError):
    """A Yade run exited with an error; the message ends with its last stderr lines."""


@dataclass(frozen=True)
class YadeInstall:
    """Where Yade lives.

    Attributes
    ----------
    launcher : str
        Path of the ``yade`` executable.
    python : str
        Interpreter the launcher runs under.
    libdir : str
        Yade's Python library directory (holds ``yade/__init__.py``).
    """

    launcher: str
    python: str
    libdir: str


def parse_launcher(text: str) -> tuple[str, str]:
    """Interpreter and library directory from the text of the ``yade`` launcher."""
    first = text.splitlines()[0] if text else ""
    if not first.startswith("#!"):
        raise YadeMissing(f"{MISSING} (the yade launcher has no #! line)")
    python = first[2:].strip().split()[0]
    m = re.search(r"sys\.path\.insert\(\s*1\s*,\s*['\"]([^'\"]+)['\"]\s*\)", text)
    if m is None:
        raise YadeMissing(f"{MISSING} (no library path in the yade launcher)")
    return python, m.group(1)


def find_yade(executable: str | None = None) -> YadeInstall:
    """Locate Yade (``$WETGRANULAR_YADE`` or ``yade`` on ``PATH``).

    Raises
    ------
    YadeMissing
        With the one-line message :data:`MISSING` when it is not there.
    """
    exe = executable or os.environ.get("WETGRANULAR_YADE") or "yade"
    path = shutil.which(exe)
    if path is None:
        raise YadeMissing(MISSING)
    try:
        text = Path(path).read_text(encoding="utf-8", errors="replace")[:20000]
    except OSError:
        raise YadeMissing(f"{MISSING} (cannot read {path})") from None
    python, libdir = parse_launcher(text)
    if not (Path(libdir) / "yade" / "__init__.py").is_file() or shutil.which(python) is None:
        raise YadeMissing(f"{MISSING} (incomplete installation at {libdir})")
    return YadeInstall(launcher=path, python=python, libdir=libdir)


def _kill_group(proc: subprocess.Popen) -> None:
    """Kill a run's process group (SIGKILL) and reap it."""
    import signal

    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError, OSError):
        proc.kill()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:  # pragma: no cover - a process in D state
        log.warning("yade (pid %d) did not end after SIGKILL", proc.pid)


def run_script(
    install: YadeInstall,
    script: str | os.PathLike,
    *,
    threads: int = 1,
    log_path: str | os.PathLike | None = None,
    timeout: float | None = None,
) -> float:
    """Run a generated script with Yade's interpreter; return the wall time (s).

    Parameters
    ----------
    install : YadeInstall
        From :func:`find_yade`.
    script : path
        The generated script, absolute or relative to the current directory (made absolute
        before the interpreter starts in its folder).
    threads : int
        OpenMP threads (``OMP_NUM_THREADS``, what ``yade -j`` sets); ``OMP_WAIT_POLICY`` is
        ``PASSIVE`` unless the environment sets it.
    log_path : path, optional
        Where Yade's stdout and stderr go (default: next to the script, ``.log``).
    timeout : float, optional
        Seconds before the run is killed.

    Raises
    ------
    YadeFailed
        When the run exits non-zero (with the tail of its log).
    """
    # absolute once: the interpreter runs in the script's folder, so a relative path handed
    # over as well would be resolved a second time there (d1/d1/dem.py)
    script = Path(os.path.abspath(os.fspath(script)))
    logp = Path(log_path) if log_path is not None else script.with_suffix(".log")
    env = dict(os.environ)
    env["OMP_NUM_THREADS"] = str(int(threads))
    # idle OpenMP threads sleep instead of spinning: on a shared machine a spinning second
    # thread made a run 11-13x slower (docs/dem.md, "Speed"); OMP_WAIT_POLICY set by the
    # caller wins
    env.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    env.pop("DISPLAY", None)  # no GUI (what yade -n does)
    env["PYTHONNOUSERSITE"] = "1"
    for key in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV"):
        env.pop(key, None)  # Yade's interpreter, not the project's environment
    t0 = time.perf_counter()
    with open(logp, "w", encoding="utf-8") as fh:
        # its own process group: on the time limit (or Ctrl-C) Yade and whatever it started
        # are killed together, never left running
        proc = subprocess.Popen(
            [install.python, str(script)],
            stdout=fh,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            env=env,
            cwd=str(script.parent),
            start_new_session=True,
        )
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            raise YadeFailed(
                f"yade run {script} killed after the {timeout:g} s limit per point "
                "(--timeout to change it)"
            ) from None
        except BaseException:
            _kill_group(proc)
            raise
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        tail = logp.read_text(encoding="utf-8", errors="replace").strip().splitlines()[-5:]
        raise YadeFailed(
            f"yade run {script.name} failed (exit {proc.returncode}): " + " | ".join(tail)
        )
    log.info("yade run %s took %.1f s", script.name, wall)
    return wall
