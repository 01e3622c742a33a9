"""Long work talks (issue 25): one progress mechanism, and a note before the first compile.

On a terminal a tqdm bar; when stderr is not a terminal (here: pytest's capture) one line per
step, or per 10 %, through the ``wetgranular.progress`` logger that the CLI shows on stderr;
``--quiet`` silences both.  On a cold numba cache the first kernel import says once that the
kernels compile.
"""

from __future__ import annotations

import logging
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import wetgranular
from wetgranular.base.io import PROGRESS_LOGGER, progress_bar
from wetgranular.base.numba_cache import COMPILE_NOTE, is_cold
from wetgranular.cli import main

from .conftest import run


def _lines(caplog, total, enabled, n=None):
    caplog.clear()
    with caplog.at_level(logging.INFO, logger=PROGRESS_LOGGER):
        bar = progress_bar(total, enabled, "job", "step")
        for _ in range(total if n is None else n):
            bar.update(1)
        bar.close()
    return [r.getMessage() for r in caplog.records if r.name == PROGRESS_LOGGER]


def test_lines_per_step_or_per_ten_percent_when_not_a_terminal(caplog):
    assert not sys.stderr.isatty()
    few = _lines(caplog, 3, True)
    assert len(few) == 3
    assert few[0].startswith("job: 1/3 steps (33 %)")
    many = _lines(caplog, 200, True)
    assert len(many) == 10
    assert many[-1].startswith("job: 200/200 steps (100 %)")
    assert _lines(caplog, 50, None) == []  # the library default: a bar on a terminal only
    assert _lines(caplog, 50, False) == []


STEPPED = [
    (
        "collapse",
        ["collapse", "--presets", "A,B", "--f", "60:100:20", "--gamma", "0:30:0.5"]
        + ["--out", "c.png"],
        "collapse: 1/2 presets",
    ),
    ("boundaries", ["boundaries", "b.nc"], "boundaries: "),
    ("calibrate", ["calibrate", "in/edges.csv"], "calibrate: "),
    (
        "compare",
        ["compare", "in/obs.csv", "--gamma", "5:30:0.5", "--gamma-tilde", "0.5:3:0.25"]
        + ["--no-refine"],
        "compare: 1/1 presets",
    ),
    (
        "design",
        ["design", "--period", "2", "--class", "I", "--vary", "mass=90g:130g:2"]
        + ["--nf", "4", "--ngamma", "6", "--out", "des"],
        "design: 1/2 sets",
    ),
    (
        "lattice",
        ["lattice", "--f", "50", "--gamma", "17.3", "--size", "8", "--cycles", "20"]
        + ["--out", "lat"],
        "lattice: 10/20 cycles",  # chunks of 10 cycles
    ),
    ("diagram", ["diagram", "--f", "40:60:10", "--gamma", "0:20:2"], "diagram: "),
]


@pytest.fixture(scope="module")
def boundaries_input(tmp_path_factory) -> Path:
    """The diagram ``boundaries`` reads, written once by the CLI for every case."""
    nc = tmp_path_factory.mktemp("progress") / "b.nc"
    with pytest.raises(SystemExit) as exc:
        main(["diagram", "--f", "40:60:5", "--gamma", "0:24:1", "--out", str(nc), "--quiet"])
    assert exc.value.code == 0
    return nc


@pytest.mark.parametrize(("name", "argv", "line"), STEPPED, ids=[s[0] for s in STEPPED])
def test_long_commands_say_lines_on_a_pipe_and_nothing_with_quiet(
    name, argv, line, ws, capsys, boundaries_input
):
    shutil.copy2(boundaries_input, ws / "b.nc")
    code, _, err = run(argv, capsys)
    assert code == 0, err
    assert line in err, err
    shown = [x for x in err.splitlines() if x.startswith(f"{name}: ")]
    assert 1 <= len(shown) <= 11, err
    for path in ("c.png", "des", "lat"):
        p = ws / path
        if p.is_dir():
            shutil.rmtree(p)
        elif p.exists():
            p.unlink()
    code, _, err = run([*argv, "--quiet"], capsys)
    assert code == 0, err
    assert not [x for x in err.splitlines() if x.startswith(f"{name}: ")], err


def test_is_cold(tmp_path):
    core = tmp_path / "core" / "__pycache__"
    core.mkdir(parents=True)
    assert is_cold(tmp_path)
    assert is_cold(tmp_path, removed=3)  # refresh just dropped a stale cache
    (core / "bounce.step_c-165.py311.nbi").write_bytes(b"index")
    assert not is_cold(tmp_path)


CHILD = (
    "import sys; from wetgranular.cli import run; sys.argv = ['wetgranular', *sys.argv[1:]]; run()"
)


def _fresh_copy(tmp_path: Path) -> Path:
    src = Path(wetgranular.__file__).parent
    dest = tmp_path / "src" / "wetgranular"
    shutil.copytree(src, dest, ignore=shutil.ignore_patterns("__pycache__", "*.nb?"))
    return dest.parent


def _cli(src: Path, *args: str, jit: bool = True) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("WETGRANULAR_KERNELS",)}
    env["PYTHONPATH"] = str(src)
    env.pop("NUMBA_CACHE_DIR", None)
    if not jit:  # the note is decided at import; interpreted kernels spare a cold compile
        env["NUMBA_DISABLE_JIT"] = "1"
    return subprocess.run(
        [sys.executable, "-c", CHILD, *args], env=env, capture_output=True, text=True, timeout=900
    )


def test_a_command_refused_on_a_cold_cache_says_one_line(tmp_path):
    """Regression: the compile note came at the kernels' import, before the refusal (2 lines).

    Its class: every command refused before it computes, on a cold cache, says its one
    line only; the note waits for numba's first compile (none happens here).
    """
    src = _fresh_copy(tmp_path)
    for argv in (
        ("trajectory", "--f", "60", "--gamma", "20", "--figure", str(tmp_path / "no" / "t.png")),
        ("diagram", "--f", "60", "--gamma", "10:20:5", "--out", str(tmp_path / "no" / "d.nc")),
        ("bifurcation", "--f", "60", "--gamma", "30:10:1"),
    ):
        got = _cli(src, *argv)
        lines = got.stderr.strip().splitlines()
        assert got.returncode == 2, (argv, got.stderr)
        assert len(lines) == 1, (argv, got.stderr)
        assert lines[0].startswith("error: "), got.stderr


@pytest.mark.slow
def test_the_first_compile_is_announced_once_and_only_on_a_cold_cache(tmp_path):
    """The note on a fresh copy of the package: once, at the first real compile, and never warm.

    The compiling command is ``trajectory``, the first command of the README's main job that
    compiles (``params`` and ``point`` run interpreted), so this is the note a new user sees
    first; its cold compile is the cheapest real one (about 10 CPU-s, a diagram's 20).  The
    ``--quiet`` run is a diagram with interpreted kernels (the note is decided at import).
    """
    src = _fresh_copy(tmp_path)
    point = _cli(src, "point", "--f", "60", "--gamma", "20")  # interpreted: nothing compiles
    assert point.returncode == 0, point.stderr
    assert COMPILE_NOTE not in point.stderr
    quiet = _cli(src, "diagram", "--f", "60", "--gamma", "10:20:5", "--quiet", jit=False)
    assert quiet.returncode == 0, quiet.stderr
    assert quiet.stderr == ""  # --quiet on a cold cache: not even the note
    trajectory = ("trajectory", "--f", "60", "--gamma", "20", "--cycles", "2")
    cold = _cli(src, *trajectory)
    assert cold.returncode == 0, cold.stderr
    assert cold.stderr.count("compiling the kernels, once per install: about") == 1
    warm = _cli(src, *trajectory)
    assert warm.returncode == 0, warm.stderr
    assert "compiling the kernels" not in warm.stderr
