"""DEM smoke test: a real Yade run of ~100 beads for 3 cycles (skipped without Yade).

The layer must leave the bottom well above Gamma = n + 1 and stay on it at Gamma = 2, where a
dry layer (n = 0, leaves at Gamma > 1) would fly: the liquid bridges hold it.  (The DEM's own
cohesion is below the model's n, see docs/dem.md and dem-pulloff, so "below n + 1" is tested
at a Gamma below the DEM's n_eff + 1 as well.)
"""

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.dem import DemConfig

pytestmark = [pytest.mark.slow, pytest.mark.needs_yade]  # skips naming the Debian package

P = wg.preset("A")
CFG = DemConfig(beads=100, cycles=3, threads=1, settle_max=0.08)


def _run(tmp_path, gamma):
    from wetgranular.dem.run import run_point

    return run_point(P, 60.0, gamma, tmp_path / f"g{gamma}", config=CFG)


def test_layer_leaves_above_n_plus_one(tmp_path):
    res = _run(tmp_path, 1.6 * (P.n + 1))
    tr = res.trajectory
    kinds = [k for k, _ in res.analysis.events]
    assert "flight_bottom" in kinds
    assert np.max(tr.gap) > 5 * P.s_c  # it flies, not just rattles
    assert tr.meta["beads"] == 100
    # the walls followed the drive z0 sin(phi) (phase from the drive time)
    z = res.drive.z(2 * np.pi * res.drive.f * tr.t)
    assert np.max(np.abs(tr.bottom - z)) < 1e-3 * res.drive.z0
    assert np.allclose(tr.lid, tr.bottom, atol=1e-9)
    assert (res.folder / "heights.tif").stat().st_size > 0  # for strobe and mobility
    # the script is kept, self-contained, and a second call reuses the finished run
    again = _run(tmp_path, 1.6 * (P.n + 1))
    assert again.wall_seconds == res.wall_seconds


def test_layer_stays_below_its_cohesion(tmp_path):
    res = _run(tmp_path, 2.0)
    tr = res.trajectory
    sel = tr.cycles > 1.0
    assert res.analysis.state == "no_detachment"
    assert np.max(tr.gap[sel]) < P.s_c
