"""Issue 26, fault 1: Ctrl-C on every long command.

Before: ``diagram`` (nc and zarr), ``diagram --basins`` and ``design`` exited 1 with a long
traceback (``CPUDispatcher(classify_grid) returned a result with an exception set``);
``lattice``, ``trajectory`` and ``bifurcation`` exited 0 with no message (once bifurcation had
written its ``.nc`` but not its ``.csv``).  Wanted: exactly one stderr line (``interrupted``,
or ``interrupted: ... kept, rerun ...`` when something can be resumed), exit code 130, no
traceback, nothing under a final name, pre-existing files byte-identical, no lock left.

Each command runs as a child whose SIGINT is at its default (a child started from a
background job inherits it ignored), is caught in its long computation (a checkpoint block
or a result file on disk; or its lock file, then its first parallel kernel seen through the
numba threading layer it maps, or a moment for a serial one) and gets SIGINT.  The first run
of a command may still be compiling a kernel then, where llvmlite swallows the interrupt in a
ctypes callback: the run must still stop before any output appears.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from wetgranular.cli import main
from wetgranular.cli._common import modern_argv


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _snapshot(root: Path) -> dict[str, str]:
    out = {}
    for dirpath, _dirs, files in os.walk(root):
        for name in files:
            p = Path(dirpath) / name
            out[str(p.relative_to(root))] = hashlib.sha1(p.read_bytes()).hexdigest()
    return out


def _start(argv: list[str], cwd: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "wetgranular", *modern_argv(argv)],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_sigint,
    )


def _wait_for(proc: subprocess.Popen, cwd: Path, pattern: str, limit: float = 120.0) -> None:
    """Wait until ``pattern`` (a glob under ``cwd``) exists, i.e. the child is computing."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        if list(cwd.glob(pattern)):
            return
        if proc.poll() is not None:
            out, err = proc.communicate()
            pytest.fail(f"the command ended (rc {proc.returncode}) before {pattern}: {err}")
        time.sleep(0.02)
    proc.kill()
    pytest.fail(f"{pattern} never appeared")


def _warm_lattice() -> None:
    """Two cycles of a 4-column lattice through the kernels the ``lattice`` command runs.

    In this process: numba writes (or finds) the on-disk kernel cache the child then loads,
    without a second interpreter start nor the figures and files a CLI run writes (seconds).
    """
    import wetgranular as wg
    from wetgranular.lattice import LatticeParams
    from wetgranular.lattice.model import run_lattice

    run = run_lattice(wg.preset("A"), 60.0, 5.0, LatticeParams(size=4), cycles=2)
    assert run.geo.n_columns > 0


#: A tiny run of each command that compiles its kernels, so that the SIGINT lands in the
#: computation and not in a cold-cache compilation (a fresh clone: minutes under load, and a
#: Ctrl-C during numba's compilation is only acted on once the compiled call returns).
WARM = {"lattice": _warm_lattice}


def _warm(command: str) -> None:
    warm = WARM.get(command)
    if warm is not None:
        warm()


#: numba's threading layers (numba/np/ufunc/{tbbpool,omppool,workqueue}*.so): a child maps
#: one when it launches its first parallel kernel, i.e. once it is inside the computation.
THREADING_LAYERS = ("tbbpool", "omppool", "workqueue")


def _wait_for_kernel(proc: subprocess.Popen, fallback: float, limit: float = 120.0) -> None:
    """Wait until the child runs a parallel kernel (a threading layer is mapped).

    Where ``/proc/PID/maps`` cannot be read (not Linux), sleep ``fallback`` seconds instead.
    """
    maps = Path(f"/proc/{proc.pid}/maps")
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        try:
            text = maps.read_text()
        except OSError:
            if proc.poll() is None:  # no procfs here
                time.sleep(fallback)
                return
            text = ""
        if any(layer in text for layer in THREADING_LAYERS):
            return
        if proc.poll() is not None:
            out, err = proc.communicate()
            pytest.fail(f"the command ended (rc {proc.returncode}) before its kernel ran: {err}")
        time.sleep(0.02)
    proc.kill()
    pytest.fail("no parallel kernel ever ran")


def interrupt(argv, cwd: Path, ready: str, extra: float = 0.0) -> tuple[int, str, str]:
    """Start ``argv``, wait for ``ready``, then SIGINT; (rc, stdout, stderr).

    ``extra`` > 0: the command runs a parallel kernel after ``ready``; the signal goes once
    that kernel runs (``extra`` is the wait where that cannot be seen).  ``extra`` < 0: a
    plain sleep of ``-extra`` seconds after ``ready`` (a serial kernel leaves no trace).
    """
    proc = _start(argv, cwd)
    _wait_for(proc, cwd, ready)
    if extra > 0:
        _wait_for_kernel(proc, extra)
    elif extra < 0:
        time.sleep(-extra)
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:  # pragma: no cover - a hang is the failure
        proc.kill()
        out, err = proc.communicate()
        pytest.fail(f"no exit after SIGINT: {err}")
    return proc.returncode, out, err


#: 51 x 1501 cells: 5 checkpoint blocks of 11 frequencies (diagram.BLOCK_CELLS = 16384 cells),
#: so the SIGINT sent once block 00001 is done still finds 3 blocks to do.
DIAGRAM = ["diagram", "--f", "20:120:2", "--gamma", "0:30:0.02", "--quiet"]

# (id, command line, what shows the child is computing, extra wait (s, see interrupt();
# > 0: a parallel kernel follows), final names, note)
# note: text the one line must contain after "interrupted: " (None: plain "interrupted")
CASES = [
    (
        "diagram-nc",
        [*DIAGRAM, "--out", "d.nc", "--figure", "d.png"],
        ".d.nc.partial/done/00001",
        0.0,
        ["d.nc", "d.png"],
        "blocks kept in '.d.nc.partial', rerun with --resume",
    ),
    (
        "diagram-zarr",
        [*DIAGRAM, "--out", "d.zarr"],
        ".d.zarr.partial/done/00001",
        0.0,
        ["d.zarr"],
        "blocks kept in '.d.zarr.partial', rerun with --resume",
    ),
    (
        "diagram-basins",
        ["diagram", "--f", "40:80:2", "--gamma", "5:25:0.5", "--basins", "16"]
        + ["--out", "b.nc", "--quiet"],
        "b.nc.lock",
        1.5,
        ["b.nc"],
        None,
    ),
    (
        "design",
        ["design", "--period", "2", "--vary", "mass=90g:130g:400", "--class", "I"]
        + ["--f", "10:150:5", "--gamma", "1:30:0.3", "--out", "des", "--quiet"],
        "des/.design_parts/set_00000.json",
        0.0,
        ["des/design.csv", "des/design.json", "des/score_map.png", "des/best_diagram.png"],
        "parameter sets kept in 'des/.design_parts', rerun the same command to resume",
    ),
    (
        "lattice",
        ["lattice", "--f", "60", "--gamma", "5", "--size", "24", "--cycles", "4000"]
        + ["--out", "lat", "--quiet"],
        "lat.lock",
        1.5,
        ["lat"],
        None,
    ),
    (
        "trajectory",
        ["trajectory", "--f", "60", "--gamma", "5", "--cycles", "10000"]
        + ["--csv", "t.csv", "--events", "e.csv", "--out", "t.png"],
        "t.csv.lock",
        -1.0,  # serial kernel: a plain wait
        ["t.csv", "e.csv", "t.png"],
        None,
    ),
    (
        "bifurcation",
        ["bifurcation", "--f", "60", "--gamma", "6:30:0.02"]
        + ["--nc", "b.nc", "--csv", "b.csv", "--out", "b.png"],
        "b.nc.lock",
        1.0,
        ["b.nc", "b.csv", "b.png"],
        None,
    ),
]


def _interrupted(argv, cwd: Path, ready: str, extra: float) -> tuple[dict, int, str]:
    """Files that must survive in ``cwd``, then :func:`interrupt`: (their snapshot, rc, err)."""
    (cwd / "keep.txt").write_text("precious\n")
    (cwd / "old.nc").write_bytes(b"an older result\n")
    before = _snapshot(cwd)
    rc, _out, err = interrupt(argv, cwd, ready, extra)
    return before, rc, err


@pytest.fixture(scope="module")
def interrupted_sweep(tmp_path_factory) -> tuple[Path, dict, int, str]:
    """The diagram-nc case, interrupted once: its case checks the Ctrl-C contract on it and
    the resume test resumes a copy of what it kept (one child run instead of two)."""
    _id, argv, ready, extra, *_ = CASES[0]
    cwd = tmp_path_factory.mktemp("interrupted-sweep")
    return (cwd, *_interrupted(argv, cwd, ready, extra))


@pytest.mark.parametrize(
    ("argv", "ready", "extra", "finals", "note"),
    [c[1:] for c in CASES],
    ids=[c[0] for c in CASES],
)
def test_ctrl_c_gives_one_line_exit_130_and_leaves_no_output(
    tmp_path, request, argv, ready, extra, finals, note
):
    if argv == CASES[0][1]:  # diagram-nc: the run the resume test shares
        tmp_path, before, rc, err = request.getfixturevalue("interrupted_sweep")
    else:
        _warm(argv[0])
        before, rc, err = _interrupted(argv, tmp_path, ready, extra)
    lines = [x for x in err.splitlines() if x.strip()]
    assert rc == 130, err
    assert len(lines) == 1, err
    assert "Traceback" not in err
    if note is None:  # plain, or (stopped after a block) what a resume would use
        assert lines[0] == "interrupted" or lines[0].endswith("rerun with --resume"), err
    else:
        assert lines[0].startswith("interrupted: "), err
        assert note in lines[0], err
    for name in finals:
        assert not (tmp_path / name).exists(), f"{name} exists after Ctrl-C"
    after = _snapshot(tmp_path)
    assert {k: v for k, v in after.items() if k in before} == before
    left = [p.name for p in tmp_path.rglob("*") if p.name.endswith(".lock") or "wgtmp" in p.name]
    assert left == []
    if lines[0] == "interrupted":  # nothing to resume: nothing at all is left
        assert sorted(after) == sorted(before), sorted(set(after) - set(before))


def test_ctrl_c_sweep_resumes_to_the_same_diagram(
    tmp_path, capsys, monkeypatch, interrupted_sweep
):
    """The blocks an interrupted sweep kept are used by --resume (the checkpoint survives)."""
    shared, before, rc, err = interrupted_sweep
    assert rc == 130, err
    shutil.copytree(shared, tmp_path, dirs_exist_ok=True)  # the shared run stays as it was
    kept = sorted(os.listdir(tmp_path / ".d.nc.partial" / "done"))
    assert len(kept) >= 2
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main([*DIAGRAM, "--out", "d.nc", "--resume"])  # the figure is not part of a sweep
    assert exc.value.code == 0, capsys.readouterr().err
    assert sorted(os.listdir(tmp_path)) == sorted(["d.nc", *before])
    assert {k: v for k, v in _snapshot(tmp_path).items() if k in before} == before
    from wetgranular.sweep.diagram import read_dataset

    ds = read_dataset(tmp_path / "d.nc")
    assert dict(ds.sizes) == {"f": 51, "gamma": 1501}


def test_ctrl_c_while_writing_leaves_none_of_the_outputs(tmp_path, monkeypatch, capsys):
    """Regression: bifurcation once wrote its .nc but not its .csv when interrupted."""
    from wetgranular.cli import bifurcation_cmds

    def interrupted(*_a, **_k):
        raise KeyboardInterrupt

    monkeypatch.setattr(bifurcation_cmds, "write_text", interrupted)  # the CSV, after the .nc
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["bifurcation", "--f", "60", "--gamma", "6:8:0.5", "--no-locate"]
             + ["--nc", "b.nc", "--csv", "b.csv", "--impacts", "20"])  # fmt: skip
    err = capsys.readouterr().err
    assert exc.value.code == 130, err
    assert err.strip() == "interrupted"
    assert os.listdir(tmp_path) == []


def test_interrupt_inside_a_numba_kernel_is_reported_as_an_interruption(
    tmp_path, monkeypatch, capsys
):
    """A KeyboardInterrupt inside a parallel kernel arrives as a SystemError carrying it."""
    import wetgranular.sweep.diagram as sw

    def kernel(*_a, **_k):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as ki:
            raise SystemError(
                "CPUDispatcher(classify_grid) returned a result with an exception set"
            ) from ki

    monkeypatch.setattr(sw, "compute_block", kernel)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["diagram", "--f", "40:60:10", "--gamma", "0:6:3", "--out", "d.nc", "--quiet"])
    err = capsys.readouterr().err
    assert exc.value.code == 130, err
    assert err.strip() == "interrupted"
    assert os.listdir(tmp_path) == []


def test_library_diagram_raises_keyboardinterrupt_not_systemerror(tmp_path, monkeypatch):
    import wetgranular as wg
    import wetgranular.sweep.diagram as sw

    def kernel(*_a, **_k):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as ki:
            raise SystemError("returned a result with an exception set") from ki

    monkeypatch.setattr(sw, "compute_block", kernel)
    with pytest.raises(KeyboardInterrupt):
        wg.diagram(wg.preset("A"), [40.0, 60.0], [0.0, 3.0], out=tmp_path / "d.nc")
    assert os.listdir(tmp_path) == []


def test_typer_abort_and_exit_classes_are_the_ones_main_catches():
    """Regression: typer 0.28 moved Abort/Exit to typer.exceptions; main matched neither."""
    import typer.exceptions

    from wetgranular.cli import _common

    assert _common._EXIT is typer.exceptions.Exit
    assert _common._ABORT is typer.exceptions.Abort


def _swallowed_interrupt() -> None:
    """What llvmlite does while numba compiles: Ctrl-C inside a ctypes callback, dropped."""
    import ctypes

    def callback():
        raise KeyboardInterrupt

    ctypes.CFUNCTYPE(None)(callback)()


def test_interrupt_swallowed_while_a_kernel_compiles_still_stops_the_sweep(
    tmp_path, monkeypatch, capsys
):
    """Regression: the interrupt vanished in a ctypes callback and the run exited 0."""
    import wetgranular.sweep.diagram as sw

    real = sw.compute_block

    def compiling(*a, **k):
        _swallowed_interrupt()
        return real(*a, **k)

    monkeypatch.setattr(sw, "compute_block", compiling)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["diagram", "--f", "40:60:10", "--gamma", "0:6:3", "--out", "d.nc", "--quiet"])
    err = capsys.readouterr().err
    assert exc.value.code == 130, err
    assert err.splitlines() == [
        "interrupted: 1 of 1 blocks kept in '.d.nc.partial', rerun with --resume"
    ]
    assert os.listdir(tmp_path) == [".d.nc.partial"]


def test_interrupt_swallowed_during_a_command_leaves_none_of_its_outputs(
    tmp_path, monkeypatch, capsys
):
    import wetgranular.model.attractors as at

    real = at.bifurcation

    def compiling(*a, **k):
        _swallowed_interrupt()
        return real(*a, **k)

    monkeypatch.setattr(at, "bifurcation", compiling)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["bifurcation", "--f", "60", "--gamma", "6:8:0.5", "--no-locate", "--impacts", "20"]
             + ["--nc", "b.nc", "--csv", "b.csv", "--figure", "b.png"])  # fmt: skip
    err = capsys.readouterr().err
    assert exc.value.code == 130, err
    assert err.splitlines() == ["interrupted"]
    assert os.listdir(tmp_path) == []


def _wait_for_mapped(proc: subprocess.Popen, library: str, limit: float = 60.0) -> bool:
    """Wait until the child has mapped a shared library (False where procfs is missing)."""
    maps = Path(f"/proc/{proc.pid}/maps")
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        try:
            if library in maps.read_text():
                return True
        except OSError:
            return False
        time.sleep(0.001)
    return False


@pytest.mark.parametrize("library", ["_multiarray_umath", "libllvmlite"])
def test_ctrl_c_while_the_command_line_loads_is_one_line_exit_130(tmp_path, library):
    """Regression: a Ctrl-C during the command line's imports (numpy, typer: the first
    second) printed a KeyboardInterrupt traceback and the process died of SIGINT. Its class:
    an interrupt at the loading (numpy) and at the kernels' import (llvmlite) is one line,
    exit code 130, nothing written."""
    proc = _start(["diagram", "--f", "60", "--gamma", "10:20:5", "--out", "d.nc"], tmp_path)
    if not _wait_for_mapped(proc, library):
        proc.kill()
        proc.communicate()
        pytest.skip(f"cannot see {library} mapped in /proc (not Linux, or it ended first)")
    proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err.strip() == "interrupted", err
    assert "Traceback" not in err
    assert not (tmp_path / "d.nc").exists()


def test_interrupt_swallowed_while_the_lattice_runs_stops_it_at_its_next_chunk(
    tmp_path, monkeypatch, capsys
):
    """Regression: a Ctrl-C swallowed while the lattice's kernel loaded ran all its cycles.

    Found as ``test_second_writer_is_refused_naming_the_holder[lattice-folder]`` taking 89 s
    (once over 120 s) in a loaded suite: writer A, a 4000-cycle lattice, got its SIGINT while
    numba loaded a kernel, lost it in llvmlite's ctypes callback, and ran to the end before the
    CLI's final check said 130.  The lattice loop now stops at its next chunk of cycles.
    """
    import wetgranular.lattice.model as lm

    real = lm.kn.run_steps
    calls = []

    def loading(*a, **k):
        calls.append(1)
        if len(calls) == 1:
            _swallowed_interrupt()
        return real(*a, **k)

    monkeypatch.setattr(lm.kn, "run_steps", loading)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["lattice", "--f", "60", "--gamma", "5", "--size", "8", "--cycles", "200"]
             + ["--out", "lat", "--quiet"])  # fmt: skip
    err = capsys.readouterr().err
    assert exc.value.code == 130, err
    assert err.splitlines() == ["interrupted"]
    assert len(calls) == 1, f"{len(calls)} chunks of 20 ran after the interrupt"
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("enabled", [False, None, True], ids=["quiet", "library", "lines"])
def test_a_swallowed_interrupt_stops_every_loop_that_moves_a_progress_bar(enabled, capsys):
    """The class of the lattice's defect: the package's one progress bar checks for it.

    Every long loop (lattice, patterns, calibration, boundaries, reproduce, compare, collapse,
    the sweep runner) moves a :func:`~wetgranular.base.io.progress_bar` once per chunk; in the
    CLI's ``sigint_remembered`` block its ``update`` raises a Ctrl-C a library swallowed, in
    each of the bar's three forms (nothing, a tqdm bar, log lines), and only then.
    """
    from wetgranular.base.io import progress_bar, sigint_remembered

    with sigint_remembered():
        with progress_bar(5, enabled, "loop", "chunk") as bar:
            bar.update(1)  # nothing swallowed yet: the loop goes on
            _swallowed_interrupt()
            with pytest.raises(KeyboardInterrupt):
                bar.update(1)
    with progress_bar(5, enabled, "loop", "chunk") as bar:  # the block's end forgets it
        bar.update(5)


def test_ctrl_c_while_numba_loads_a_kernel_is_held_until_it_lets_go(tmp_path, monkeypatch, capsys):
    """Regression: a Ctrl-C while ``bifurcation`` loaded its kernel from the cache crashed it.

    ``test_ctrl_c_gives_one_line_exit_130_and_leaves_no_output[bifurcation]`` failed once
    with exit code -11 (SIGSEGV).  One cause: the ``KeyboardInterrupt`` raised while numba
    rebuilt the kernel from its cache left it half-loaded, and numba wrote its environment
    through a null pointer (``codegen.set_env``; 1 in 15 interrupts sent right then).  The
    interrupt is now held while the main thread holds numba's compiler lock and raised at
    the first line of the package's own Python after it: here the "load" inside the lock
    runs to its end, the command says ``interrupted`` with exit 130.
    """
    from numba.core.compiler_lock import global_compiler_lock

    import wetgranular.model.attractors as at

    steps = []

    def loading(*_a, **_k):
        with global_compiler_lock:  # as numba's Dispatcher.compile, loading or compiling
            with global_compiler_lock:  # nested, as a kernel's callees are
                signal.raise_signal(signal.SIGINT)
                steps.append("inner")
            steps.append("outer")
        for _ in range(200):  # the package's Python again: raised here within ~20 ms
            time.sleep(0.01)
        steps.append("not interrupted")

    monkeypatch.setattr(at, "bifurcation", loading)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["bifurcation", "--f", "60", "--gamma", "6:8:0.5", "--nc", "b.nc"])
    err = capsys.readouterr().err
    assert exc.value.code == 130, err
    assert err.splitlines() == ["interrupted"]
    assert steps == ["inner", "outer"]
    assert os.listdir(tmp_path) == []


BOXING = """
import os, signal, sys, threading, time
import numpy as np
import numba
from wetgranular.base.io import sigint_remembered

@numba.njit
def kernel(n, loops):
    a = np.zeros(n)
    s = 0.0
    for k in range(loops):
        s += np.sin(k * 1e-7)
    a[0] = s
    return a, np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int8)

kernel(1, 1)  # compiled before the interrupt
sent = []

def later():
    time.sleep(0.1)
    sent.append(time.perf_counter())
    os.kill(os.getpid(), signal.SIGINT)

with sigint_remembered():
    threading.Thread(target=later, daemon=True).start()
    try:
        out = kernel(4, 150_000_000)
        returned = time.perf_counter()
        for _ in range(300):
            time.sleep(0.01)
        print("not interrupted")
    except KeyboardInterrupt:
        print("interrupted after the kernel returned", "out" in dir(), sent[0] < returned)
"""


def test_ctrl_c_while_a_kernel_runs_is_raised_after_numba_boxed_its_result(tmp_path):
    """Regression, the other cause of the -11: numba boxing a kernel's result.

    A SIGINT that arrives while a kernel runs is handled at the first Python line after it,
    which is numba's own (``numba.core.serialize._numba_unpickle``, once per returned
    array's dtype, while it boxes the result).  Raised there, the call failed with
    "SystemError: CPUDispatcher(...) returned a result with an exception set", and in
    ``bifurcation`` (its kernel returns a tuple of six arrays) the tuple kept a NULL and the
    interpreter crashed unpacking it (13 of 20 interrupts sent as the kernel returned).
    Now the interrupt is held through numba's code and raised after the call returned.
    """
    script = tmp_path / "boxing.py"
    script.write_text(BOXING)
    env = {**os.environ, "PYTHONFAULTHANDLER": "1"}
    got = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=300, env=env
    )
    assert got.returncode == 0, got.stderr
    assert got.stdout.split() == "interrupted after the kernel returned True True".split(), (
        got.stdout,
        got.stderr,
    )
    assert "SystemError" not in got.stderr


def test_only_the_main_threads_hold_on_numba_holds_a_ctrl_c():
    """The class: an interrupt is held exactly while the main thread is inside numba.

    Outside numba it is raised at once; numba's lock held by another thread (the explorer's
    warm-up compiles in one) does not hold the main thread's interrupt; one held inside the
    lock is raised once the main thread runs its own Python again, and the next one at once.
    """
    import threading

    from numba.core.compiler_lock import global_compiler_lock

    from wetgranular.base.io import sigint_remembered

    with sigint_remembered():
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGINT)
        taken, release = threading.Event(), threading.Event()

        def hold() -> None:
            with global_compiler_lock:
                taken.set()
                release.wait(10)

        other = threading.Thread(target=hold)
        other.start()
        try:
            taken.wait(10)
            with pytest.raises(KeyboardInterrupt):
                signal.raise_signal(signal.SIGINT)
        finally:
            release.set()
            other.join()
        reached = []

        def held_in_the_lock() -> None:
            with global_compiler_lock:
                signal.raise_signal(signal.SIGINT)
                reached.append("in the lock")
            reached.append("after it")
            for _ in range(300):
                time.sleep(0.01)
            reached.append("never")

        with pytest.raises(KeyboardInterrupt):
            held_in_the_lock()
        assert reached == ["in the lock", "after it"]
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGINT)
