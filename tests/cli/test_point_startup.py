"""``wetgranular point`` answers with the kernels interpreted when that is faster (issue 9).

The console entry point (:func:`wetgranular.cli.run`) runs one cheap point without importing
numba (about 0.27 s for the whole command against about 1 s with the compiled kernels, see
``benchmarks/bench_point.py``); many starts (``--basins``) or a large cycle cap stay compiled.
"""

import os
import subprocess
import sys

import pytest

from wetgranular.cli._common import INTERPRETED_CAP, _one_cheap_point

CHILD = r"""
import sys
sys.argv = ["wetgranular"] + sys.argv[1:]
from wetgranular.cli import run
try:
    run()
except SystemExit as exc:
    code = exc.code
else:
    code = 0
print("NUMBA", "numba" in sys.modules, code)
"""


@pytest.mark.parametrize(
    ("argv", "cheap"),
    [
        (["point", "--f", "60", "--gamma", "20"], True),
        (["point", "--f", "60", "--gamma", "20", "--json"], True),
        (["point", "--f", "60", "--gamma", "20", "--cycle-cap", str(INTERPRETED_CAP)], True),
        (["point", "--f", "60", "--gamma", "20", f"--cycle-cap={INTERPRETED_CAP}"], True),
        (["point", "--f", "60", "--gamma", "20", "--cycle-cap", str(INTERPRETED_CAP + 1)], False),
        (["point", "--f", "60", "--gamma", "20", "--cycle-cap=5000"], False),
        (["point", "--f", "60", "--gamma", "20", "--basins", "8"], False),
        (["point", "--help"], False),
        (["diagram", "--f", "20:120:11", "--gamma", "0:30:11"], False),
        ([], False),
    ],
)
def test_one_cheap_point_is_recognised(argv, cheap):
    assert _one_cheap_point(argv) is cheap


def _run(*args, env_extra=None):
    env = {k: v for k, v in os.environ.items() if k != "WETGRANULAR_KERNELS"}
    env.update(env_extra or {})
    res = subprocess.run(
        [sys.executable, "-c", CHILD, *args], env=env, capture_output=True, text=True, timeout=300
    )
    return res.stdout, res.stderr


def test_point_runs_without_numba_and_prints_the_compiled_answer():
    out, _ = _run("point", "--f", "60", "--gamma", "20")
    assert "NUMBA False 0" in out
    assert "attractor_period  4" in out  # preset A at 60 Hz, Gamma 20 sticks every 4 cycles
    out_c, _ = _run(
        "point", "--f", "60", "--gamma", "20", env_extra={"WETGRANULAR_KERNELS": "compiled"}
    )
    assert "NUMBA True 0" in out_c
    assert out.split("NUMBA")[0] == out_c.split("NUMBA")[0]


def test_point_with_basins_or_large_cap_stays_compiled():
    out, _ = _run("point", "--f", "60", "--gamma", "20", "--cycle-cap", "5000")
    assert "NUMBA True 0" in out


def test_bad_point_input_still_one_line_and_exit_2_when_interpreted():
    out, err = _run("point", "--f", "60", "--gamma", "-3")
    assert "NUMBA False 2" in out
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert "gamma" in lines[0].lower()
    assert "Traceback" not in err
