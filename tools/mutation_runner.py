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

                code = int(pytest.main(args))
                os._exit(code)
            code = _wait(pid, conn)
            try:
                conn.sendall(f"{code}\n".encode())
            except OSError:
                pass


def _wait(pid: int, conn: socket.socket) -> int:
    """Exit code of the child; kill it if the client goes away (a mutmut timeout)."""
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return os.waitstatus_to_exitcode(status)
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
    return int(reply)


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
