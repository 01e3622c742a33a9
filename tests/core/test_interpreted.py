"""The kernels run interpreted (``WETGRANULAR_KERNELS=interpreted``) give the compiled results.

The interpreted mode (see ``wetgranular.core._jit``) runs the kernel source in the Python
interpreter without importing numba; the CLI uses it for a single point.  The same source with
the same floating-point operations in the same order must give bit-identical results: state,
periods, lid contact, the Lyapunov exponent and the cycles simulated, on random points of
both bridge laws, with and without lid, and for two Fourier drives.
"""

import json
import os
import subprocess
import sys

import numpy as np

import wetgranular as wg

CHILD = r"""
import json, sys
import wetgranular as wg
cases = json.loads(sys.stdin.read())
out = []
for kw, f, g in cases:
    r = wg.periodicity(wg.preset("A", **kw), f, g)
    out.append([r.state, r.stick_period, r.attractor_period, bool(r.lid_contact), r.lyapunov,
                r.cycles])
print(json.dumps({"numba": "numba" in sys.modules, "out": out}))
"""

SETS = [
    {},
    {"rupture": "instant"},
    {"container_height": 100.0},
    {"drive": "1/2:0.2:0"},
    {"drive": "2:0.3:90deg", "rupture": "instant"},
]


def _row(r):
    return [r.state, r.stick_period, r.attractor_period, bool(r.lid_contact), r.lyapunov, r.cycles]


def test_interpreted_kernels_equal_compiled_and_do_not_import_numba():
    rng = np.random.default_rng(7)
    cases = [
        (kw, float(rng.uniform(20, 120)), float(rng.uniform(6, 30)))
        for kw in SETS
        for _ in range(24)
    ]
    env = dict(os.environ, WETGRANULAR_KERNELS="interpreted")
    env.pop("NUMBA_DISABLE_JIT", None)
    res = subprocess.run(
        [sys.executable, "-c", CHILD],
        input=json.dumps(cases),
        env=env,
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
    )
    got = json.loads(res.stdout)
    assert got["numba"] is False
    states = set()
    for (kw, f, g), row in zip(cases, got["out"], strict=True):
        want = _row(wg.periodicity(wg.preset("A", **kw), f, g))
        assert row == want, (kw, f, g)
        states.add(want[0])
    assert {"sticking", "periodic"} <= states  # more than one branch of the classifier ran


def test_no_drive_gives_no_warning_interpreted():
    """Gamma = 0 divided by zero in the sine windows: numba returns inf silently, the
    interpreter printed RuntimeWarnings on the CLI (found by issue 11's kernel runs)."""
    env = dict(os.environ, WETGRANULAR_KERNELS="interpreted")
    code = "import wetgranular as wg; print(wg.periodicity(wg.preset('A'), 60.0, 0.0).state)"
    res = subprocess.run(
        [sys.executable, "-W", "error", "-c", code],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "no_detachment"
    assert res.stderr == ""


def test_interpreted_kernels_equal_compiled_with_restitution():
    """The impact law (rebounds, summed chatter, 2-D Lyapunov exponent) interpreted too."""
    cases = [
        ({"restitution": 0.5}, 90.0, 12.0),
        ({"restitution": 0.5}, 40.0, 9.0),
        ({"restitution": "bottom=0.3,lid=0.5", "rupture": "instant"}, 60.0, 10.0),
        ({"restitution": 0.3, "surface_tension": 0.0, "container_height": 100.0}, 50.0, 1.2),
        ({"restitution": 0.5, "surface_tension": 0.0, "container_height": 100.0}, 50.0, 1.3),
    ]
    env = dict(os.environ, WETGRANULAR_KERNELS="interpreted")
    env.pop("NUMBA_DISABLE_JIT", None)
    res = subprocess.run(
        [sys.executable, "-c", CHILD],
        input=json.dumps(cases),
        env=env,
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
    )
    got = json.loads(res.stdout)
    assert got["numba"] is False
    for (kw, f, g), row in zip(cases, got["out"], strict=True):
        assert row == _row(wg.periodicity(wg.preset("A", **kw), f, g)), (kw, f, g)
