"""Signals held while an all-or-nothing block renames its outputs, with other threads alive.

Regression (found reviewing the Ctrl-C handling this session): ``signals_held`` blocked
SIGINT and SIGTERM in the main thread only.  Once the process has another thread (numba's
workers, a progress bar's monitor, a timer) the kernel hands a signal to that thread, and
Python runs its handler in the main thread all the same: a Ctrl-C between two renames left
the first output under its final name and the second as a temporary file.
"""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

from wetgranular.base import io as wio


@pytest.fixture
def another_thread():
    """A second thread in the process, as numba's workers or tqdm's monitor are."""
    stop = threading.Event()
    t = threading.Thread(target=stop.wait, daemon=True)
    t.start()
    yield t
    stop.set()
    t.join()


def _signal_after_first_rename(monkeypatch, signum: int) -> list[str]:
    real = wio._commit_now
    done: list[str] = []

    def commit(tmp, final):
        real(tmp, final)
        done.append(os.path.basename(final))
        if len(done) == 1:
            os.kill(os.getpid(), signum)  # process-directed, as a Ctrl-C or kill is
            for _ in range(20):  # Python lines: where an unheld handler would run
                time.sleep(0.005)

    monkeypatch.setattr(wio, "_commit_now", commit)
    return done


def _files(folder) -> list[str]:
    return sorted(os.listdir(folder))


@pytest.mark.parametrize("handler", ["cli", "python-default"])
def test_a_ctrl_c_between_two_renames_waits_for_both_with_threads_running(
    tmp_path, monkeypatch, another_thread, handler
):
    done = _signal_after_first_rename(monkeypatch, signal.SIGINT)

    def block() -> None:
        with wio.all_or_nothing():
            wio.write_text(tmp_path / "a.csv", "one\n")
            wio.write_text(tmp_path / "b.csv", "two\n")

    def in_the_cli() -> None:
        with wio.sigint_remembered():
            block()

    with pytest.raises(KeyboardInterrupt):
        (in_the_cli if handler == "cli" else block)()
    assert done == ["a.csv", "b.csv"]
    assert _files(tmp_path) == ["a.csv", "b.csv"]
    assert (tmp_path / "b.csv").read_text() == "two\n"


def test_a_sigterm_between_two_renames_waits_for_both_with_threads_running(
    tmp_path, monkeypatch, another_thread
):
    prev = signal.getsignal(signal.SIGTERM)
    wio.install_sigterm_handler()
    try:
        done = _signal_after_first_rename(monkeypatch, signal.SIGTERM)

        def block() -> None:
            with wio.all_or_nothing():
                wio.write_text(tmp_path / "a.csv", "one\n")
                wio.write_text(tmp_path / "b.csv", "two\n")

        with pytest.raises(wio.Terminated):
            block()
    finally:
        signal.signal(signal.SIGTERM, prev)
    assert done == ["a.csv", "b.csv"]
    assert _files(tmp_path) == ["a.csv", "b.csv"]


def test_the_held_block_restores_the_handlers_and_lets_the_next_signal_through(
    another_thread,
):
    """The class: the block leaves no handler of its own behind, held or not."""
    before = (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM))
    with wio.signals_held():
        pass
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before
    with pytest.raises(KeyboardInterrupt):
        with wio.signals_held():
            signal.raise_signal(signal.SIGINT)
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before
    with pytest.raises(KeyboardInterrupt):
        signal.raise_signal(signal.SIGINT)


def test_a_ctrl_c_while_a_sweep_block_is_written_keeps_the_block_whole(another_thread):
    """Regression: ``diagram --basins`` interrupted as its one block was written left a chunk.

    ``test_ctrl_c_gives_one_line_exit_130_and_leaves_no_output[diagram-basins]`` failed twice
    (fresh clones): the Ctrl-C, now held while numba boxed the kernel's result, landed in the
    block's write, between its data (zarr, written by zarr's I/O thread) and its done-marker;
    the block did not count as kept, the checkpoint was discarded, and the chunk file was
    still written into it.  The runner now writes a block with the signals held: the block is
    whole (data and marker) and kept, and the interrupt is raised after it.
    """
    from wetgranular.sweep.runner import Task, run

    class Store:
        def __init__(self):
            self.data, self.marked = {}, set()

        def done(self):
            return set(self.marked)

        def write(self, key, result):
            self.data[key] = result
            os.kill(os.getpid(), signal.SIGINT)  # between the data and the marker
            for _ in range(20):
                time.sleep(0.005)
            self.marked.add(key)

    store = Store()
    tasks = [Task(k, (k,), size=1) for k in range(3)]
    with pytest.raises(KeyboardInterrupt):
        run(lambda k: k * k, tasks, store, progress=False)
    assert store.data == {0: 0}
    assert store.marked == {0}
