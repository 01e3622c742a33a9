"""Issue 26, class 4: sizes refused before allocating.

Every example of the issue is a row: the command line must exit 2 with one line naming the
option, before allocating (memory estimated against a fixed 8 GiB machine here) or running
for more than an hour (time estimated with :func:`wetgranular.base.limits.check_time`), and leave
the workspace untouched (``conftest.assert_refused``).
"""

import numpy as np
import pytest

from wetgranular.base import limits as _limits

GIB = float(1 << 30)


@pytest.fixture(autouse=True)
def fixed_machine(monkeypatch):
    """8 GiB of memory and 2 cores, whatever runs the tests."""
    monkeypatch.setattr(_limits, "available_memory", lambda: 8 * GIB)
    monkeypatch.setattr(_limits, "cores", lambda workers=None: 2 if workers is None else workers)


@pytest.fixture
def slow_machine(monkeypatch):
    """A machine 100 times slower than the estimates assume (orbit runs of an hour)."""
    monkeypatch.setattr(_limits, "ORBIT_SECONDS", 100 * _limits.ORBIT_SECONDS)


def _extra_inputs(ws):
    from numpy.lib import format as npf

    from wetgranular.experiment import synthetic_stack

    s = synthetic_stack((32, 32), cycles=100, frames_per_cycle=2, period=2, bead_px=4, rng=0)
    np.save(ws / "in" / "stack200.npy", s.frames)
    with open(ws / "in" / "huge.npy", "wb") as fh:  # a header claiming 1e5 x 1e5 float64
        npf.write_array_header_1_0(
            fh, {"descr": "<f8", "fortran_order": False, "shape": (100000, 100000)}
        )
        fh.write(b"\0" * 64)


MOB = ["mobility", "--bead-px", "4", "--frames-per-cycle", "2", "--npy", "m.npy"]
LAT = ["lattice", "--f", "60", "--gamma", "5", "--out", "L"]

# (command line, parameter named)
ROWS = [
    (["point", "--f", "60", "--gamma", "5", "--basins", "1e9"], "basins"),
    (["point", "--f", "60", "--gamma", "5", "--basins", "1000000000"], "basins"),
    (["bifurcation", "--f", "60", "--gamma", "5:6:1", "--impacts", "1e9"], "impacts"),
    (["bifurcation", "--f", "60", "--gamma", "6:30:1e-6"], "gamma"),
    (["onset-observables", "in/obs.csv", "--step", "1e-9"], "step"),
    ([*LAT, "--size", "1e6"], "size"),
    ([*LAT, "--size", "20000"], "size"),
    ([*LAT, "--cycles", "1e9"], "cycles"),
    ([*LAT, "--steps-per-cycle", "1e9"], "steps_per_cycle"),
    ([*LAT, "--init", "in/huge.npy"], "init"),
    (["synth", "observations", "--step", "1e-9", "--out", "o.csv"], "step"),
    ([*MOB[:1], "in/stack.npy", *MOB[1:], "--phase-bins", "1e9"], "phase_bins"),
    ([*MOB[:1], "in/stack200.npy", *MOB[1:], "--phase-bins", "1e5"], "phase_bins"),
    (
        [
            "design",
            "--period",
            "2",
            "--vary",
            "mass=1e-3:2e-3:1000",
            "--vary",
            "surface_tension=0.01:0.07:1000",
            "--out",
            "D",
        ],
        "vary",
    ),
    (["explore", "--f", "20:120:0.001", "--gamma", "0:30:0.0001", "--no-browser"], "f/gamma"),
]

# the examples that finish in seconds here are refused on a machine 100 times slower
SLOW_ROWS = [
    (["point", "--f", "60", "--gamma", "5", "--basins", "1e7"], "basins"),
    (["diagram", "--f", "58:62:2", "--gamma", "5:7:1", "--basins", "1e6"], "basins"),
    (["diagram", "--basins", "64"], "basins"),
]


def _ids(rows):
    return [" ".join(r[0][:1] + [r[1]]) + f"-{i}" for i, r in enumerate(rows)]


@pytest.mark.timeout(600)
@pytest.mark.parametrize(("argv", "name"), ROWS, ids=_ids(ROWS))
def test_class4_size_refused_before_allocating(refused, ws, argv, name):
    _extra_inputs(ws)
    refused(argv, name)


@pytest.mark.timeout(600)
@pytest.mark.parametrize(("argv", "name"), SLOW_ROWS, ids=_ids(SLOW_ROWS))
def test_class4_long_run_refused_unless_forced(refused, ws, slow_machine, argv, name):
    line = refused(argv, name)
    assert "--force" in line
    assert "would take about" in line


def test_class4_estimates_of_the_quick_examples_are_below_the_cap():
    """Here (2 cores) the three examples above run in 20-30 s; their estimates agree."""
    for orbits, cells in ((1e7, 1), (9e6, 9), (201 * 601 * 64, 201 * 601)):
        seconds = _limits.orbit_seconds(orbits, workers=min(2, cells))
        assert 10 < seconds < _limits.MAX_SECONDS


def test_class4_time_cap_messages():
    from wetgranular.base.errors import InputError

    with pytest.raises(InputError, match=r"^x=3 is not allowed: .*--force"):
        _limits.check_time("x", 2 * _limits.MAX_SECONDS, value=3)
    _limits.check_time("x", 2 * _limits.MAX_SECONDS, value=3, force=True)
    with pytest.raises(InputError, match="more than the 7 days allowed"):
        _limits.check_time("x", 2 * _limits.HARD_SECONDS, value=3, force=True)
    assert _limits.format_seconds(5400) == "1.5 h"
