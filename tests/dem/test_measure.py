"""The layer's effective parameters (issue 29): restitution, spreads, statistics over seeds.

The pure parts are checked on constructed trajectories with a known answer (a ball bouncing
on a plate with a prescribed restitution, moving or not); the whole measurement on a tiny
real Yade run (skipped without Debian's ``yade``).
"""

import math

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.dem.analysis import DemTrajectory
from wetgranular.dem.measure import (
    check_seeds,
    event_spreads,
    impact_restitution,
    mean_sem,
)

G = 9.81


def _bouncer(e: float, *, wall_speed: float = 0.0, lid: bool = False, stick: bool = False):
    """Centre of mass hitting a wall (moving at constant ``wall_speed``) at 1 m/s relative
    speed, a compressive pulse of 0.02 cycle, then leaving at e m/s (or staying: ``stick``).
    Returns the trajectory and the impact time."""
    f = 50.0
    n = 400
    t = np.arange(n) / (100 * f)
    i0, i1 = 200, 202  # pulse samples [i0, i1]
    mg = 1e-3
    v = np.where(np.arange(n) < i0, -1.0, e)
    v[i0 : i1 + 1] = np.linspace(-1.0, e, i1 - i0 + 1)
    F = np.zeros(n)
    # the pulse carries the momentum change m (1 + e) v (the layer's landing, not a few beads)
    F[i0 : i1 + 1] = max(5.0 * mg, (mg / G) * (1.0 + e) / ((i1 - i0 + 1) * (t[1] - t[0])))
    if stick:
        F[i0:] = F[i0]
        v[i1:] = 0.0
    if lid:
        v = -v
    wall = wall_speed * t
    zeros = np.zeros(n)
    tr = DemTrajectory(
        t=t,
        bottom=wall,
        lid=wall + 5e-3,
        com=wall + 1e-3,
        com_v=v + wall_speed,
        force_bottom=zeros if lid else F,
        force_lid=F if lid else zeros,
        bridges_bottom=zeros,
        contacts_bottom=zeros,
        bridges_lid=zeros,
        contacts_lid=zeros,
        z_std=np.full(n, 1e-4),
        z_min=zeros,
        z_max=zeros,
        patch_com=np.zeros((n, 2, 2)),
        meta={"f": f, "mass": mg / G, "gravity": G, "com_rest": 1e-3},
    )
    return tr, float(t[i0] - 0.5 / (100 * f))


@pytest.mark.parametrize("e", [0.0, 0.3, 0.8])
def test_restitution_of_a_known_bounce(e):
    tr, t_imp = _bouncer(e)
    got = impact_restitution(tr, "bottom", events=[("impact_bottom", t_imp)])
    assert got == pytest.approx([e], abs=1e-9)


def test_restitution_is_relative_to_the_moving_wall():
    tr, t_imp = _bouncer(0.5, wall_speed=0.7)
    got = impact_restitution(tr, "bottom", events=[("impact_bottom", t_imp)])
    assert got == pytest.approx([0.5], abs=1e-6)


def test_restitution_at_the_lid():
    tr, t_imp = _bouncer(0.4, lid=True)
    got = impact_restitution(tr, "lid", events=[("impact_lid", t_imp)])
    assert got == pytest.approx([0.4], abs=1e-9)
    # a bottom impact is not a lid impact
    assert impact_restitution(tr, "bottom", events=[("impact_lid", t_imp)]).size == 0


def test_an_impact_that_sticks_is_completely_inelastic():
    tr, t_imp = _bouncer(0.6, stick=True)
    got = impact_restitution(tr, "bottom", events=[("impact_bottom", t_imp)])
    assert got == pytest.approx([0.0])


def test_a_few_beads_touching_are_not_the_layer_landing():
    tr, t_imp = _bouncer(0.5)
    tr.force_bottom[:] = 0.0
    tr.force_bottom[200] = 1e-3  # one sample of one m g: far below the layer's momentum
    assert impact_restitution(tr, "bottom", events=[("impact_bottom", t_imp)]).size == 0


def test_bad_wall():
    tr, _ = _bouncer(0.5)
    with pytest.raises(InputError, match="wall="):
        impact_restitution(tr, "side", events=[])


def test_event_spreads():
    tr, t_imp = _bouncer(0.5)
    tr.z_std[:] = 1e-4
    tr.z_std[150:] = 3e-4  # the layer is 2e-4 m more spread from sample 150 on
    tr.patch_com[:, 0, 0] = 2e-4
    hs, ps = event_spreads(tr, "impact_bottom", events=[("impact_bottom", t_imp)])
    assert hs == pytest.approx(2e-4)
    assert ps == pytest.approx(2e-4)
    assert event_spreads(tr, "depart_bottom", events=[]) == (None, None)


def test_mean_sem():
    m, e, n = mean_sem([2.0, 4.0, None, math.nan, 6.0])
    assert (m, n) == (4.0, 3)
    assert e == pytest.approx(2.0 / math.sqrt(3))  # std 2 (ddof 1) / sqrt(3)
    assert mean_sem([1.5]) == (1.5, None, 1)
    assert mean_sem([]) == (None, None, 0)


@pytest.mark.parametrize("bad", [0, -2, 2.5, "x", True, None])
def test_bad_seeds(bad):
    with pytest.raises(InputError) as exc:
        check_seeds(bad)
    assert str(exc.value).startswith("seeds=")
    assert "\n" not in str(exc.value)


def test_cli_bad_seeds_exit_2_before_yade(fake_yade, tmp_path, capsys, monkeypatch):
    from wetgranular.cli import main
    from wetgranular.cli._common import modern_argv

    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(modern_argv(["dem", "measure", "--seeds", "0", "--out", "m"]))
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert [x for x in err.splitlines() if x.strip()] == [
        "error: seeds=0 is not allowed: an integer >= 1"
    ]
    assert not fake_yade.calls()
    assert not (tmp_path / "m").exists()


@pytest.mark.slow
@pytest.mark.needs_yade
def test_measure_on_a_tiny_run(tmp_path):
    """Two seeds of 100 beads: every quantity has a value, the seeds differ, the files exist."""
    from wetgranular.dem import DemConfig
    from wetgranular.dem.measure import measure

    p = wg.preset("A")
    cfg = DemConfig(beads=100, cycles=4, threads=1, settle_max=0.05)
    res = measure(p, tmp_path / "m", seeds=2, f=60.0, gamma=17.0, config=cfg, progress=False)
    assert [r["seed"] for r in res.seeds] == [1, 2]
    n = res.stats["n_eff"]
    assert n["n"] == 2
    assert n["sem"] is not None
    # the bridges hold the layer: a pull beyond one g is needed, below the sphere-plate value
    assert 0.2 < n["mean"] < res.reference["n_sphere_plate"]
    assert res.stats["e_bottom"]["n"] >= 1
    assert 0.0 <= res.stats["e_bottom"]["mean"] <= 1.0
    for name in ("measure.json", "seeds.csv", "table.md"):
        assert (tmp_path / "m" / name).stat().st_size > 0
    assert "n_eff" in res.table_markdown()
