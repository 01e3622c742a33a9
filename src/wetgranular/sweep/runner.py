"""The one sweep runner: independent tasks, a store that keeps what finished, local or Dask.

Every sweep of the package (the diagram with or without basins, continuation and
observables, the phase diagram, ``design``, ``dem-compare``, the lattice's Gamma sweep) is a
list of independent :class:`Task` objects (a block of cells, a parameter set, a DEM point)
and one picklable compute function.  :func:`run` computes the tasks that its store does not
hold yet and hands every result to the store, then:

* **resume**: ``store.done()`` are skipped (a checkpointed store on disk: the blocks of a
  killed run); every result is written as soon as it arrives, so an error or a Ctrl-C keeps
  every block finished before it;
* **where**: by default the tasks run one after the other in this process, each with the
  numba threads of ``workers`` (all cores by default); with ``scheduler`` they are tasks on
  Dask (:func:`wetgranular.sweep.distributed.map_tasks`: ``"local"`` starts a LocalCluster of
  ``workers`` single-threaded processes, an address connects to a running scheduler, a
  ``distributed.Client`` is used as is); large blocks are cut into parts for load balance
  when the caller gives ``split``/``join``;
* **progress**: one tqdm bar (on a terminal, after one second, or as ``progress`` says) and
  ``callback(done, total)`` in progress units (cells, sets, points) after every task;
* **Ctrl-C**: the ``KeyboardInterrupt`` (also one that a parallel kernel wrapped in a
  ``SystemError``) is raised again after the store has kept its blocks; the store's own
  :func:`wetgranular.base.io.note_resumable` line is what the CLI prints (``interrupted: N of
  M blocks kept in ..., rerun with --resume``, exit 130).  A store that kept nothing is
  discarded (``store.discard()``), so a failed first run leaves nothing behind.

A store is any object with ``done() -> set of keys`` and ``write(key, result)`` (and
optionally ``discard()``); :class:`MemoryStore` keeps the results in a dict, :class:`JsonStore`
one JSON file per task in a folder (with a signature: another sweep's files are dropped).

Examples
--------
>>> from wetgranular.sweep.runner import MemoryStore, Task, run
>>> store = MemoryStore()
>>> report = run(pow, [Task(k, (k, 2)) for k in range(4)], store, progress=False)
>>> store.results, report.computed
({0: 0, 1: 1, 2: 4, 3: 9}, 4)
"""

from __future__ import annotations

import json
import logging
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from ..base.errors import interruption

log = logging.getLogger(__name__)

__all__ = ["Task", "Store", "MemoryStore", "JsonStore", "Report", "run", "progress_bar"]


@dataclass(frozen=True)
class Task:
    """One independent piece of a sweep.

    Attributes
    ----------
    key : int
        Its key in the store (a block index, a parameter set's number).
    args : tuple
        Arguments of the compute function (picklable for Dask).
    size : int
        Progress units it stands for (cells of a block; 1 for a set or a point); on Dask
        also what decides whether a block is split.

    Examples
    --------
    >>> from wetgranular.sweep.runner import Task
    >>> Task(3, (1.0, 2.0), size=120).size
    120
    """

    key: int
    args: tuple
    size: int = 1


class Store(Protocol):
    """Where finished tasks go: ``done()`` are skipped, ``write`` keeps a result.

    Examples
    --------
    >>> from wetgranular.sweep.runner import MemoryStore
    >>> callable(MemoryStore().done) and callable(MemoryStore().write)
    True
    """

    def done(self) -> set[int]:  # pragma: no cover - protocol
        """Keys of the tasks already kept."""
        ...

    def write(self, key: int, result: Any) -> None:  # pragma: no cover - protocol
        """Keep the result of task ``key``."""
        ...


class MemoryStore:
    """Results in a dict (``results``), key -> result; nothing survives the process.

    Examples
    --------
    >>> from wetgranular.sweep.runner import MemoryStore
    >>> store = MemoryStore({0: "kept"})
    >>> store.write(2, "new")
    >>> sorted(store.done())
    [0, 2]
    """

    def __init__(self, results: dict[int, Any] | None = None):
        self.results: dict[int, Any] = dict(results or {})

    def done(self) -> set[int]:
        """Keys of the results held."""
        return set(self.results)

    def write(self, key: int, result: Any) -> None:
        """Hold the result of task ``key``."""
        self.results[key] = result


class JsonStore:
    """One JSON file per finished task in ``folder`` (``<prefix>_<key>.json``), for resume.

    Parameters
    ----------
    folder : path
        Created if missing; removed again by :meth:`discard` if this store created it.
    signature : str
        What the sweep is (parameters, grid): files written under another signature are
        dropped when the store opens.
    total : int
        Number of tasks of the sweep (for the interrupted line).
    what : str
        What a task is, plural (``"parameter sets"``).
    hint : str
        How to resume (``"rerun the same command to resume"``).
    remove : sequence of path
        Folders to remove with :meth:`discard` (a first run that kept nothing).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from wetgranular.sweep.runner import JsonStore
    >>> folder = Path(tempfile.mkdtemp()) / "parts"
    >>> store = JsonStore(folder, "sig-1", total=3)
    >>> store.write(2, {"area": 1.5})
    >>> JsonStore(folder, "sig-1", total=3).results
    {2: {'area': 1.5}}
    >>> JsonStore(folder, "sig-2", total=3).results
    {}
    """

    def __init__(
        self,
        folder: str | os.PathLike,
        signature: str,
        *,
        total: int,
        prefix: str = "set",
        what: str = "tasks",
        hint: str = "rerun with --resume",
        remove: Sequence[str | os.PathLike] = (),
        valid: Callable[[int, Any], bool] | None = None,
    ):
        from ..base.io import note_resumable

        self.folder = Path(folder)
        self.prefix = prefix
        self.total = total
        self.what = what
        self.hint = hint
        self._remove = [Path(p) for p in remove]
        self.folder.mkdir(parents=True, exist_ok=True)
        sigfile = self.folder / "signature.json"
        if sigfile.exists() and sigfile.read_text() != signature:
            for old in self.folder.glob(f"{prefix}_*.json"):
                old.unlink()
        _atomic_text(sigfile, signature)
        self.results: dict[int, Any] = {}
        for fp in self.folder.glob(f"{prefix}_*.json"):
            try:
                key = int(fp.stem[len(prefix) + 1 :])
                res = json.loads(fp.read_text())
                if valid is not None and not valid(key, res):
                    raise ValueError("not a result of this task")
                self.results[key] = res
            except (ValueError, UnicodeDecodeError, OSError) as exc:
                log.warning("%s is not a result of this run (%s): computed again", fp, exc)
                fp.unlink(missing_ok=True)  # a torn, foreign or lying file
        self._note = note_resumable(self.kept)

    def done(self) -> set[int]:
        """Keys of the tasks whose file is on disk."""
        return set(self.results)

    def write(self, key: int, result: Any) -> None:
        """Write the result of task ``key`` atomically (a JSON-ready value)."""
        _atomic_text(self.folder / f"{self.prefix}_{key:05d}.json", json.dumps(result))
        self.results[key] = result

    def kept(self) -> str | None:
        """The interrupted line's phrase, or None when nothing is kept on disk."""
        n = sum(1 for _ in self.folder.glob(f"{self.prefix}_*.json"))
        if not n:
            return None
        return f"{n} of {self.total} {self.what} kept in {str(self.folder)!r}, {self.hint}"

    def discard(self) -> None:
        """Remove the folders this first run created (nothing was kept)."""
        import shutil

        from ..base.io import drop_note

        drop_note(self._note)
        for q in reversed(self._remove):
            shutil.rmtree(q, ignore_errors=True)

    def close(self) -> None:
        """The sweep finished: its files stay, but an interrupt later is not this sweep's."""
        from ..base.io import drop_note

        drop_note(self._note)


def _atomic_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


@dataclass(frozen=True)
class Report:
    """What :func:`run` did.

    Attributes
    ----------
    total, skipped, computed : int
        Tasks of the sweep, tasks already in the store, tasks computed now.
    units_done, units_total : int
        Progress units (cells) done (stored before included) and in all.
    wall_s : float
        Seconds spent computing now.
    dask : RunStats or None
        Tasks, workers and busy fraction of a Dask run.

    Examples
    --------
    >>> from wetgranular.sweep.runner import MemoryStore, Task, run
    >>> rep = run(abs, [Task(0, (-1,)), Task(1, (-2,))], MemoryStore({0: 1}), progress=False)
    >>> rep.skipped, rep.computed, rep.dask is None
    (1, 1, True)
    """

    total: int
    skipped: int
    computed: int
    units_done: int
    units_total: int
    wall_s: float
    dask: Any = field(default=None)


def progress_bar(
    total: int, enabled: bool | None, desc: str, unit: str = "cell", initial: int = 0
):
    """The sweeps' progress: :func:`wetgranular.base.io.progress_bar`, the package's one.

    A tqdm bar on a terminal (shown after one second), one line per 10 % when stderr is not
    a terminal and progress is asked for, nothing with ``False``.

    Examples
    --------
    >>> from wetgranular.sweep.runner import progress_bar
    >>> bar = progress_bar(10, False, "test")
    >>> bar.close()
    """
    from ..base.io import progress_bar as one_bar

    return one_bar(total, enabled, desc, unit, initial=initial, unit_scale=unit == "cell")


def _local(fn: Callable[..., Any], args: tuple, threads: int | None) -> Any:
    """One task in this process, with ``threads`` numba threads (None: numba's setting)."""
    if threads is None:
        return fn(*args)
    import numba

    old = numba.get_num_threads()
    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    try:
        return fn(*args)
    finally:
        numba.set_num_threads(old)


def run(
    compute: Callable[..., Any],
    tasks: Sequence[Task],
    store: Store,
    *,
    scheduler: Any = None,
    workers: int | None = None,
    connect_timeout: float | None = None,
    retries: int | None = None,
    split: Callable[[tuple, int], list[tuple]] | None = None,
    join: Callable[[list[Any]], Any] | None = None,
    progress: bool | None = None,
    desc: str = "sweep",
    unit: str = "cell",
    callback: Callable[[int, int], None] | None = None,
    name: str = "block",
) -> Report:
    """Compute every task the store does not hold yet; write each result as it arrives.

    Parameters
    ----------
    compute : callable
        ``compute(*task.args)`` -> the task's result; a module-level function (picklable)
        when ``scheduler`` is given.
    tasks : sequence of Task
        All tasks of the sweep (keys unique); those in ``store.done()`` are skipped.
    store : Store
        ``done()`` and ``write(key, result)`` (called on this process only, in completion
        order); ``discard()``, if it has one, when the run fails having kept nothing.
    scheduler : str or distributed.Client, optional
        Run on Dask (see :func:`wetgranular.sweep.distributed.connect`); default: here.
    workers : int, optional
        Here: numba threads per task (default all); with ``scheduler="local"``: worker
        processes of the LocalCluster.
    connect_timeout : float, optional
        Seconds to wait for a scheduler address.
    retries : int, optional
        Retries of a Dask task that raises (default
        :data:`wetgranular.sweep.distributed.RETRIES`).
    split, join : callable, optional
        On Dask: ``split(args, parts)`` cuts a task's arguments into at most ``parts``
        pieces, ``join(results)`` puts their results back together (see
        :func:`~wetgranular.sweep.distributed.map_tasks`).
    progress : bool, optional
        Show the bar (default: on a terminal).
    desc, unit : str
        Label and unit of the bar.
    callback : callable, optional
        ``callback(units_done, units_total)`` after every task.
    name : str
        What a task is, in Dask's task keys and the log.

    Returns
    -------
    Report

    Raises
    ------
    KeyboardInterrupt
        On Ctrl-C, after the store kept every finished task.

    Examples
    --------
    >>> from wetgranular.sweep.runner import MemoryStore, Task, run
    >>> store, seen = MemoryStore(), []
    >>> tasks = [Task(k, (k, 3), size=2) for k in range(3)]
    >>> _ = run(pow, tasks, store, progress=False, callback=lambda d, t: seen.append(d))
    >>> store.results, seen
    ({0: 0, 1: 1, 2: 8}, [2, 4, 6])
    """
    from ..base.io import check_interrupted, signals_held

    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):
        raise ValueError("run: task keys must be unique")
    done = set(store.done())
    todo = [t for t in tasks if t.key not in done]
    units_total = sum(t.size for t in tasks)
    units_done = units_total - sum(t.size for t in todo)
    size_of = {t.key: t.size for t in tasks}
    bar = progress_bar(units_total, progress, desc, unit, initial=units_done)
    t0 = time.perf_counter()
    stats = None

    def sink(key: int, result: Any) -> None:
        nonlocal units_done
        with signals_held():  # a Ctrl-C now keeps the block whole (its data and its marker)
            store.write(key, result)
        units_done += size_of[key]
        bar.update(size_of[key])
        if callback is not None:
            callback(units_done, units_total)
        check_interrupted()  # a Ctrl-C swallowed while a kernel compiled: stop here

    try:
        if scheduler is None:
            for t in todo:
                sink(t.key, _local(compute, t.args, workers))
        else:
            from .distributed import RETRIES, map_tasks

            stats = map_tasks(
                scheduler,
                compute,
                [(t.key, t.size, t.args) for t in todo],
                sink,
                split=split,
                join=join,
                workers=workers,
                connect_timeout=connect_timeout,
                retries=RETRIES if retries is None else retries,
                name=name,
            )
    except BaseException as exc:
        stop = interruption(exc)
        kept = store.done()
        if not kept and hasattr(store, "discard"):
            store.discard()  # nothing to resume from: leave nothing behind
        elif kept and stop is None and len(kept) > len(done):
            log.warning(
                "sweep stopped: %d of %d %ss kept for --resume", len(kept), len(tasks), name
            )
        if stop is not None and stop is not exc:
            # Ctrl-C inside a parallel kernel surfaces as a SystemError: raise the interrupt
            raise KeyboardInterrupt(*stop.args) from exc
        raise
    finally:
        bar.close()
    if hasattr(store, "close"):
        store.close()  # finished: a later Ctrl-C in this process is not this sweep's
    wall = time.perf_counter() - t0
    log.info("%s: %d of %d %ss computed in %.2f s", desc, len(todo), len(tasks), name, wall)
    return Report(
        len(tasks), len(tasks) - len(todo), len(todo), units_done, units_total, wall, stats
    )
