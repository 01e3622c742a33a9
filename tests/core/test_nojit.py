"""The kernels run as plain Python (NUMBA_DISABLE_JIT=1) and give the compiled results."""

import json
import os
import subprocess
import sys

import wetgranular as wg

POINTS = [(60.0, 10.0), (60.0, 20.0), (100.0, 25.0), (40.0, 6.5)]

SCRIPT = """
import json, wetgranular as wg
p = wg.preset("A")
print(json.dumps([wg.periodicity(p, f, g).to_dict() for f, g in %r]))
"""


def test_pure_python_kernels_agree_with_compiled():
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    r = subprocess.run(
        [sys.executable, "-c", SCRIPT % (POINTS,)],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    slow = json.loads(r.stdout)
    p = wg.preset("A")
    for (f, g), d in zip(POINTS, slow):
        fast = wg.periodicity(p, f, g).to_dict()
        for key in ("state", "stick_period", "attractor_period", "lid_contact"):
            assert d[key] == fast[key]
