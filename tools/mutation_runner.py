"""Fast test runner for mutmut: a fork server with the heavy libraries already imported.

mutmut 2 runs its test command once per mutant.  Starting Python and importing numpy, scipy,
numba, pint, xarray and matplotlib costs seconds per run, more than most test selections
take.  ``serve`` imports those libraries once (never wetgranular itself, whose files are the
ones being mutated) and, for every request, forks a child that runs ``pytest.main`` on the
mutated source; ``run`` is the test command given to mutmut: it sends its pytest arguments to
the server and exits with pytest's exit code.  When mutmut kills ``run`` on a timeout, the
server notices the closed connection and kills the child.

Usage (done by tools/mutation.py)::

    python tools/mutation_runner.py serve SOCKET      # in the mutmut work folder
    python tools/mutation_runner.py run SOCKET -- PYTEST_ARGS...
"""

from __future__ import annotations

import json
import os
import select
import signal
import socket
import sys
import time

PRELOAD = (
    "numpy",
    "scipy.optimize",
    "scipy.integrate",
    "scipy.ndimage",
    "scipy.fft",
    "numba",
    "pint",
    "xarray",
    "matplotlib.pyplot",
    "typer",
    "tifffile",
    "pytest",
    "hypothesis",
)


def serve(path: str) -> None:
    """Accept requests on the unix socket ``path`` until killed."""
    import importlib

    import matplotlib

    matplotlib.use("Agg")
    for name in PRELOAD:
        try:
            importlib.import_module(name)
        except ImportError:  # pragma: no cover - optional library missing
            pass
    if os.path.exists(path):
        os.unlink(path)
    srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    srv.bind(path)
    srv.listen(1)
    print(f"mutation runner serving on {path}", flush=True)
    baseline = None  # seconds of the first passing run (mutmut's unmutated baseline)
    while True:
        conn, _ = srv.accept()
        with conn:
            data = b""
            while not data.endswith(b"\n"):
                chunk = conn.recv(65536)
                if not chunk:
                    break
                data += chunk
            if not data:
                continue
            args = json.loads(data)
            pid = os.fork()
            if pid == 0:  # child: run the tests on the files as they are on disk now
                srv.close()
                conn.close()
                target = os.environ.get("WG_MUTATION_LOG", os.devnull)  # for debugging
                sink = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
                os.dup2(sink, 1)
                os.dup2(sink, 2)
                import pytest

                code = int(pytest.main(args, plugins=[FastestFirst(DURATIONS)]))
                os._exit(code)
            start = time.monotonic()
            limit = None if baseline is None else TIMEOUT_FACTOR * baseline + TIMEOUT_BASE
            code = _wait(pid, conn, limit)
            if baseline is None and code == 0:
                baseline = time.monotonic() - start
            try:
                conn.sendall(f"{code}\n".encode())
            except OSError:
                pass


#: Test durations of the first (unmutated) run, in the work folder; tools/mutation.py removes
#: it before every mutmut run.
DURATIONS = ".mutation-durations.json"


class FastestFirst:
    """pytest plugin: run the tests fastest first, by their durations in the unmutated run.

    mutmut's first run is the unmutated baseline: it records every test's duration.  Later
    runs (one per mutant, with ``-x``) sort the tests by that duration, so a mutant is killed
    by the fastest test that catches it.  Tests unknown to the baseline run first.
    """

    def __init__(self, path: str) -> None:
        self.path = path
        self.times: dict[str, float] = {}
        try:
            with open(path) as fh:
                self.known: dict[str, float] | None = json.load(fh)
        except (OSError, ValueError):
            self.known = None

    def pytest_collection_modifyitems(self, items: list) -> None:  # noqa: D102
        if self.known:
            items.sort(key=lambda it: self.known.get(it.nodeid, 0.0))

    def pytest_runtest_logreport(self, report) -> None:  # noqa: D102
        self.times[report.nodeid] = self.times.get(report.nodeid, 0.0) + report.duration

    def pytest_sessionfinish(self, exitstatus: int) -> None:  # noqa: D102
        if self.known is None and exitstatus == 0:
            with open(self.path + ".tmp", "w") as fh:
                json.dump(self.times, fh)
            os.replace(self.path + ".tmp", self.path)


#: A run longer than TIMEOUT_FACTOR * baseline + TIMEOUT_BASE seconds is stopped and counts
#: as killed (a mutant that loops for ever).  mutmut's own limit, 10 x baseline, would cost
#: minutes per looping kernel mutant; the runs are counted in TIMEOUTS in the work folder.
TIMEOUT_FACTOR = 2.0
TIMEOUT_BASE = 5.0
TIMEOUTS = ".mutation-timeouts"


def _mutated_line() -> str:
    """``file:line: text`` of the mutant under test, for the record of stopped runs.

    The one line that differs from the pristine copy that tools/mutation.py makes.
    """
    from pathlib import Path

    for f in sorted(Path("src").rglob("*.py")):
        ref = Path("pristine") / f
        if not ref.exists():
            continue
        a, b = ref.read_text().splitlines(), f.read_text().splitlines()
        if a != b:
            for i, (x, y) in enumerate(zip(a, b, strict=False)):
                if x != y:
                    return f"{f}:{i + 1}: {y.strip()}"
            return f"{f}: (lines added or removed)"
    return "?"


def _wait(pid: int, conn: socket.socket, limit: float | None = None) -> int:
    """Exit code of the child, 1 if it ran longer than ``limit`` seconds.

    The child is killed when the client goes away (a mutmut timeout) or at the limit.
    """
    deadline = None if limit is None else time.monotonic() + limit
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return os.waitstatus_to_exitcode(status)
        if deadline is not None and time.monotonic() > deadline:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            with open(TIMEOUTS, "a") as fh:
                fh.write(f"{limit:.1f} {_mutated_line()}\n")
            return 1
        readable, _, _ = select.select([conn], [], [], 0.05)
        if readable:
            try:
                gone = conn.recv(1, socket.MSG_PEEK) == b""
            except OSError:
                gone = True
            if gone:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                return -9


def run(path: str, args: list[str]) -> int:
    """Send one pytest run to the server; return its exit code."""
    for _ in range(600):
        try:
            cli = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            cli.connect(path)
            break
        except OSError:
            cli.close()
            time.sleep(0.1)
    else:
        print(f"mutation runner: no server on {path}", file=sys.stderr)
        return 3
    with cli:
        cli.sendall((json.dumps(args) + "\n").encode())
        reply = b""
        while not reply.endswith(b"\n"):
            chunk = cli.recv(64)
            if not chunk:
                return 3
            reply += chunk
    code = int(reply)
    # mutmut 2 counts a mutant as killed only on exit code 1; pytest exits with 2 when a
    # mutant breaks the import of a test module (a collection error) and with 4 when it
    # breaks the import of a conftest.py (the command line itself passed the baseline run):
    # both kill it too.
    return 1 if code in (2, 4) else code


def main(argv: list[str]) -> int:
    """Command line: ``serve SOCKET`` or ``run SOCKET -- PYTEST_ARGS``."""
    if len(argv) >= 2 and argv[0] == "serve":
        serve(argv[1])
        return 0
    if len(argv) >= 2 and argv[0] == "run":
        rest = argv[2:]
        if rest and rest[0] == "--":
            rest = rest[1:]
        return run(argv[1], rest)
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
