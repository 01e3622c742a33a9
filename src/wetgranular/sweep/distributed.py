"""Dask backend of the sweeps: the blocks of a diagram as tasks on a dask.distributed cluster.

One task is one block of the sweep (whole frequencies times all Gamma values, about 16k cells
and 0.1-1 s of compute), so Dask's cost of about a millisecond per task stays far below 5 % of
the run.  When a sweep has fewer than :data:`TASKS_PER_WORKER` blocks per worker, each block
is cut into row ranges (never below :data:`MIN_TASK_CELLS` cells), so that every worker gets
work and none idles while the last large block runs; the client joins the parts again before
the block is written.  The scheduler does everything a cluster needs: placement, load
balancing, and recomputing the tasks of a worker that dies (its results in memory included).
Nothing home-made sits in between.

Who writes the zarr store
-------------------------
Only the client writes.  Each task returns its block's arrays (a few hundred kB) to the client,
which hands them, in completion order, to the ``sink`` of :func:`wetgranular.diagram`; the sink
writes the block's chunk into the checkpoint store, then its done-marker, and advances the
progress bar.  Workers never touch the output, so the race of several writers on shared zarr
chunks (xarray issue "Possible race condition writing to zarr store with dask distributed and
region kwarg") cannot happen, workers need no shared file system, and a worker killed while
"writing" cannot leave a torn chunk.  The price, moving every result through the client, is
small: the results are about 20 bytes per cell, and the computation, not the transfer, is the
cost.

Faults
------
A worker killed mid-sweep: the scheduler notices, and recomputes on the other workers every
task that was running on it or whose result was still held there; the client only sees
results, so the dataset is complete and identical.  Tasks that raise are retried
(``retries``).  A client killed mid-sweep: the scheduler forgets its tasks; the blocks already
written are marked done in the store, and ``resume=True`` (``--resume``) computes the rest.
"""

from __future__ import annotations

import contextlib
import logging
import os
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..base.errors import InputError, bad_value
from ..model.params import Params
from .blocks import compute_block

if TYPE_CHECKING:
    from distributed import LocalCluster

log = logging.getLogger(__name__)

__all__ = [
    "run_blocks",
    "connect",
    "check_scheduler",
    "local_cluster",
    "RunStats",
    "CONNECT_TIMEOUT",
    "RETRIES",
]

#: Seconds to wait for a scheduler address to answer before giving up.
CONNECT_TIMEOUT = 10.0
#: Aim for at least this many tasks per worker, so that no worker idles at the end of a sweep;
#: blocks are cut into row ranges when there are fewer.
TASKS_PER_WORKER = 4
#: ... but a task never has fewer cells than this (about 0.1 s of one core), so that Dask's
#: cost of about a millisecond per task stays far below 5 %.
MIN_TASK_CELLS = 4096
#: Times a task that raises is retried (a lost worker is handled by the scheduler anyway).
RETRIES = 3
_ALLOWED = (
    "'local', the address of a running Dask scheduler 'tcp://HOST:PORT', or a distributed.Client"
)


@dataclass(frozen=True)
class RunStats:
    """What a distributed run cost.

    Attributes
    ----------
    tasks : int
        Number of tasks computed (blocks, or row ranges of blocks).
    workers : int
        Task slots (worker threads) of the cluster when the run started: the number of
        worker processes when each has one thread.
    wall_s : float
        Wall time from the first submission to the last result handed to the sink (s).
    compute_s : float
        Sum of the compute times measured inside the tasks (s).

    Examples
    --------
    >>> from wetgranular.sweep.distributed import RunStats
    >>> stats = RunStats(tasks=8, workers=2, wall_s=2.0, compute_s=3.6)
    >>> stats.tasks, stats.workers
    (8, 2)
    """

    tasks: int
    workers: int
    wall_s: float
    compute_s: float

    @property
    def efficiency(self) -> float:
        """Fraction of the workers' time spent computing: ``compute_s / (workers wall_s)``."""
        if self.wall_s <= 0 or self.workers == 0:
            return float("nan")
        return self.compute_s / (self.workers * self.wall_s)


def _is_client(obj: Any) -> bool:
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - distributed is a dependency
        return False
    return isinstance(obj, Client)


def _is_local(obj: Any) -> bool:
    return isinstance(obj, str) and obj.strip().lower() == "local"


def _usable_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


def _parse_address(scheduler: Any) -> str:
    """Validate a scheduler address, returning it normalised (no network access)."""
    if not isinstance(scheduler, str):
        raise bad_value("scheduler", scheduler, _ALLOWED)
    text = scheduler.strip()
    if "://" not in text:
        raise bad_value("scheduler", scheduler, _ALLOWED)
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        protocol, loc = parse_address(text, strict=True)
        if protocol not in ("tcp", "tls"):
            raise ValueError(protocol)
        host, port = parse_host_port(loc)
        if not host or not 0 < int(port) < 65536:
            raise ValueError(loc)
    except (ValueError, TypeError):
        raise bad_value("scheduler", scheduler, _ALLOWED) from None
    return text


def _probe(address: str, timeout: float) -> None:
    """Check that a ``tcp://`` address speaks the Dask protocol, within ``timeout`` seconds.

    A Dask scheduler writes its handshake as soon as it accepts a connection: a message that
    starts with an 8-byte little-endian frame count.  A port that accepts but stays silent
    (dask's own client would wait for ever), or answers something else (an HTTP server, whose
    ``HTTP/1.1`` the client would read as a frame length of exabytes), is refused here in
    one line instead.
    """
    import socket
    import struct

    from distributed.comm.addressing import parse_address, parse_host_port

    protocol, loc = parse_address(address)
    if protocol != "tcp":
        return  # tls: the handshake needs certificates; left to the client's timeout
    host, port = parse_host_port(loc)
    deadline = time.monotonic() + timeout
    sock = None
    while sock is None:  # a refused port is retried (a scheduler may be starting), as dask does
        try:
            sock = socket.create_connection((host, int(port)), timeout=timeout)
        except ConnectionRefusedError:
            if time.monotonic() >= deadline:
                raise InputError(
                    f"scheduler={address!r} is not allowed: no Dask scheduler answered there "
                    f"within {timeout:g} s (use {_ALLOWED})"
                ) from None
            time.sleep(max(0.0, min(0.1, deadline - time.monotonic())) + 1e-3)
        except OSError as exc:
            raise InputError(
                f"scheduler={address!r} is not allowed: cannot connect "
                f"({exc.strerror or type(exc).__name__}; use {_ALLOWED})"
            ) from None
    try:
        with sock:
            got = b""
            while len(got) < 8:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError
                sock.settimeout(left)
                chunk = sock.recv(8 - len(got))
                if not chunk:
                    raise InputError(
                        f"scheduler={address!r} is not allowed: the port closed the connection "
                        "without a Dask handshake"
                    )
                got += chunk
    except TimeoutError:
        raise InputError(
            f"scheduler={address!r} is not allowed: no Dask scheduler answered there within "
            f"{timeout:g} s (connect_timeout; use {_ALLOWED})"
        ) from None
    except OSError as exc:
        raise InputError(
            f"scheduler={address!r} is not allowed: cannot connect "
            f"({exc.strerror or type(exc).__name__}; use {_ALLOWED})"
        ) from None
    (count,) = struct.unpack("<Q", got)
    if count > 1 << 32:
        shown = got.decode("latin-1").split("\r")[0]
        raise InputError(
            f"scheduler={address!r} is not allowed: it is not a Dask scheduler (it answered "
            f"{shown!r})"
        )


def _open_client(address: str, timeout: float):
    from distributed import Client

    _probe(address, timeout)
    try:
        return Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError):
        raise InputError(
            f"scheduler={address!r} is not allowed: no Dask scheduler answered there within "
            f"{timeout:g} s (use {_ALLOWED})"
        ) from None
    except Exception as exc:  # noqa: BLE001 - any protocol failure is a bad address for the user
        line = (str(exc).strip().splitlines() or [type(exc).__name__])[0][:160]
        raise InputError(
            f"scheduler={address!r} is not allowed: the Dask connection failed ({line})"
        ) from None


def check_scheduler(scheduler: Any, *, timeout: float | None = None) -> None:
    """Check a ``scheduler`` option before a sweep touches its output.

    An address is contacted (and the connection closed again); ``"local"`` and a
    ``distributed.Client`` are accepted without starting anything.

    Parameters
    ----------
    scheduler : str or distributed.Client
        ``"local"``, ``"tcp://HOST:PORT"`` (or ``tls://``) or a client.
    timeout : float, optional
        Seconds to wait for an address to answer (default :data:`CONNECT_TIMEOUT`).

    Raises
    ------
    InputError
        If the value is malformed or no scheduler answers at the address within ``timeout``.

    Examples
    --------
    >>> from wetgranular.base.errors import InputError
    >>> from wetgranular.sweep.distributed import check_scheduler
    >>> try:
    ...     check_scheduler("not-an-address")
    ... except InputError as err:
    ...     print(str(err).split(":")[0])
    scheduler='not-an-address' is not allowed
    """
    if _is_client(scheduler) or _is_local(scheduler):
        return
    address = _parse_address(scheduler)
    with _quiet_distributed():
        client = _open_client(address, CONNECT_TIMEOUT if timeout is None else timeout)
        client.close()


@contextlib.contextmanager
def _quiet_distributed() -> Iterator[None]:
    """Show only warnings of distributed's loggers while a cluster or client of ours runs.

    Dask configures the ``distributed`` logger at INFO, which would print every worker start
    and stop on a command line; warnings (a lost worker, a restart) still get through.  A
    client passed in by the user is left to the user's logging setup.
    """
    logger = logging.getLogger("distributed")
    old = logger.level
    if logger.getEffectiveLevel() < logging.WARNING:
        logger.setLevel(logging.WARNING)
    try:
        yield
    finally:
        logger.setLevel(old)


def local_cluster(workers: int | None = None) -> LocalCluster:
    """Start the ``LocalCluster`` that ``scheduler="local"`` uses.

    Parameters
    ----------
    workers : int, optional
        Worker processes (default: the usable cores), one thread each.

    Returns
    -------
    distributed.LocalCluster
        Scheduler and workers listening on the loopback interface only, without dashboard.
        Use it as a context manager (or call ``close()``) to shut it down.

    Examples
    --------
    >>> from distributed import Client
    >>> from wetgranular.sweep.distributed import local_cluster
    >>> with local_cluster(1) as cluster, Client(cluster) as client:
    ...     print(len(client.scheduler_info()["workers"]), "worker")
    ...
    1 worker
    """
    from distributed import LocalCluster

    n = workers or _usable_cores()
    log.info("starting a LocalCluster of %d worker processes on 127.0.0.1", n)
    return LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        # no dashboard; the scheduler's small HTTP server (health, metrics) goes to a free
        # loopback port, so two clusters never compete for 8787 (which would warn)
        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
    )


@contextlib.contextmanager
def connect(
    scheduler: Any, *, workers: int | None = None, timeout: float | None = None
) -> Iterator[Any]:
    """Context manager yielding a ``distributed.Client`` for ``scheduler``.

    Parameters
    ----------
    scheduler : str or distributed.Client
        ``"local"``: start a ``LocalCluster`` of ``workers`` single-threaded worker processes
        on the loopback interface, without dashboard, and shut it down on exit.  An address
        ``"tcp://HOST:PORT"``: connect to that running scheduler (and disconnect on exit; the
        cluster keeps running).  A ``distributed.Client``: used as is and left open.
    workers : int, optional
        Worker processes of a ``"local"`` cluster (default: the usable cores); ignored
        otherwise.
    timeout : float, optional
        Seconds to wait for an address to answer (default :data:`CONNECT_TIMEOUT`).

    Yields
    ------
    distributed.Client
        The client to submit to.

    Raises
    ------
    InputError
        If the value is malformed or no scheduler answers at the address within ``timeout``.

    Examples
    --------
    >>> from distributed import Client, LocalCluster
    >>> from wetgranular.sweep.distributed import connect
    >>> with LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cluster:
    ...     with Client(cluster) as mine, connect(mine) as client:
    ...         print(client is mine)
    ...
    True
    """
    if _is_client(scheduler):
        yield scheduler
        return
    if _is_local(scheduler):
        from distributed import Client

        with (
            _quiet_distributed(),
            local_cluster(workers) as cluster,
            Client(cluster, set_as_default=False) as client,
        ):
            yield client
        return
    address = _parse_address(scheduler)
    if workers is not None:
        log.info("workers=%s is ignored with scheduler=%r: the cluster decides", workers, address)
    with _quiet_distributed():
        client = _open_client(address, CONNECT_TIMEOUT if timeout is None else timeout)
        try:
            yield client
        finally:
            client.close()


def _parts_per_block(nblocks: int, nworkers: int, rows: int, ncols: int) -> int:
    """Tasks per block: enough for load balance, never below :data:`MIN_TASK_CELLS` each."""
    want = -(-TASKS_PER_WORKER * max(nworkers, 1) // nblocks)
    by_size = max(1, rows * ncols // MIN_TASK_CELLS)
    return max(1, min(want, by_size, rows))


def _split_rows(i0: int, i1: int, parts: int) -> list[tuple[int, int]]:
    """``[i0, i1)`` cut into ``parts`` contiguous row ranges of nearly equal length."""
    edges = np.linspace(i0, i1, max(1, min(parts, i1 - i0)) + 1).round().astype(int)
    return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:]) if b > a]


def _join(got: dict[int, dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Stack the parts of a block (part number -> arrays) back along the frequency axis."""
    if len(got) == 1:
        return got[0]
    order = [got[k] for k in sorted(got)]
    return {name: np.concatenate([d[name] for d in order], axis=0) for name in order[0]}


def _block_task(
    params: Params, f_block: np.ndarray, gamma: np.ndarray
) -> tuple[dict[str, np.ndarray], float]:
    """Worker side: compute one block with one numba thread; return (arrays, seconds)."""
    t0 = time.perf_counter()
    data = compute_block(params, f_block, gamma, threads=1)
    return data, time.perf_counter() - t0


def run_blocks(
    scheduler: Any,
    params: Params,
    f: np.ndarray,
    gamma: np.ndarray,
    slices: Sequence[tuple[int, int]],
    todo: Sequence[int],
    sink: Callable[[int, dict[str, np.ndarray]], None],
    *,
    workers: int | None = None,
    connect_timeout: float | None = None,
    retries: int = RETRIES,
) -> RunStats:
    """Compute blocks of a sweep as Dask tasks, handing each result to ``sink`` on the client.

    One task per block; with fewer than :data:`TASKS_PER_WORKER` blocks per worker, each block
    is cut into row ranges of at least :data:`MIN_TASK_CELLS` cells, joined again on the
    client.  Every task runs the numba kernel on one thread.

    Parameters
    ----------
    scheduler : str or distributed.Client
        Where to run, see :func:`connect`.
    params : Params
        Parameter set (pickled into every task; it is small).
    f : ndarray
        All frequencies of the sweep (Hz).
    gamma : ndarray
        All Gamma values of the sweep (dimensionless).
    slices : sequence of (int, int)
        Row range ``[i0, i1)`` of ``f`` of every block.
    todo : sequence of int
        Indices of the blocks to compute (the others are already done).
    sink : callable
        ``sink(index, arrays)``, called on the client in completion order; it alone writes.
    workers : int, optional
        Worker processes of a ``"local"`` cluster.
    connect_timeout : float, optional
        Seconds to wait for a scheduler address (default :data:`CONNECT_TIMEOUT`).
    retries : int
        Retries of a task that raises.

    Returns
    -------
    RunStats
        Number of tasks, workers, wall time and summed in-task compute time.

    Raises
    ------
    InputError
        If ``scheduler`` is malformed or does not answer within ``connect_timeout``.

    Examples
    --------
    >>> import numpy as np
    >>> import wetgranular as wg
    >>> from wetgranular.sweep.distributed import run_blocks
    >>> f, gamma = np.array([40.0, 60.0]), np.array([10.0, 20.0])
    >>> got = {}
    >>> from distributed import Client, LocalCluster
    >>> with LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cluster:
    ...     with Client(cluster) as client:
    ...         stats = run_blocks(
    ...             client, wg.preset("A"), f, gamma, [(0, 1), (1, 2)], [0, 1],
    ...             lambda i, block: got.update({i: block["stick_period"].tolist()}),
    ...         )
    ...
    >>> got[0], got[1], stats.tasks
    ([[2, 1]], [[2, 4]], 2)
    """
    if not todo:
        return RunStats(0, 0, 0.0, 0.0)
    from distributed import as_completed

    f = np.asarray(f, dtype=float)
    gamma = np.asarray(gamma, dtype=float)
    with connect(scheduler, workers=workers, timeout=connect_timeout) as client:
        nworkers = sum(client.nthreads().values())  # task slots; = workers at 1 thread each
        if nworkers == 0:
            log.warning("the Dask cluster has no workers yet: the sweep waits for them")
        parts = _parts_per_block(
            len(todo), nworkers, (slices[todo[0]][1] - slices[todo[0]][0]), gamma.size
        )
        run = uuid.uuid4().hex[:8]
        t0 = time.perf_counter()
        task_of = {}  # future key -> (block index, part number)
        nparts = {}  # block index -> number of parts
        futures = []
        for index in todo:
            i0, i1 = slices[index]
            pieces = _split_rows(i0, i1, min(parts, (i1 - i0) * gamma.size // MIN_TASK_CELLS))
            nparts[index] = len(pieces)
            for part, (a, b) in enumerate(pieces):
                fut = client.submit(
                    _block_task,
                    params,
                    f[a:b],
                    gamma,
                    key=f"wetgranular-block-{run}-{index:05d}-{part}",
                    retries=retries,
                )
                task_of[fut.key] = (index, part)
                futures.append(fut)
        compute_s = 0.0
        pending = {fut.key: fut for fut in futures}
        arrived: dict[int, dict[int, dict[str, np.ndarray]]] = {}
        try:
            for fut, (data, seconds) in as_completed(futures, loop=client.loop, with_results=True):
                index, part = task_of[fut.key]
                compute_s += seconds
                del pending[fut.key]
                fut.release()
                got = arrived.setdefault(index, {})
                got[part] = data
                if len(got) == nparts[index]:
                    del arrived[index]
                    sink(index, _join(got))
        finally:
            if pending:  # the sink or a task failed: do not leave work on a shared cluster
                client.cancel(list(pending.values()))
        wall = time.perf_counter() - t0
    stats = RunStats(len(futures), nworkers, wall, compute_s)
    log.info(
        "dask: %d blocks as %d tasks on %d workers in %.2f s wall, %.2f s compute (%.0f %% busy)",
        len(todo),
        stats.tasks,
        stats.workers,
        wall,
        compute_s,
        100 * stats.efficiency,
    )
    return stats
