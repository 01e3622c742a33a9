"""``compare`` by sweep direction, with the observed onsets on the model's observables
(issue 27): each onset is held against the model's continuation in its own direction."""

import json
import math

import numpy as np
import pytest

from wetgranular.cli import main
from wetgranular.experiment import (
    compare,
    parse_observations,
    synthetic_observations,
    write_observations,
)
from wetgranular.experiment.onset_observables import onset_observables
from wetgranular.model.attractors import OBSERVABLES, direction_view
from wetgranular.model.presets import preset

GRID = {"gamma": np.arange(12.0, 30.01, 1.0), "gamma_tilde": np.arange(1.5, 4.01, 0.5)}
STEP = 0.5


@pytest.fixture(scope="module")
def obs():
    return synthetic_observations(rng=1)


@pytest.fixture(scope="module")
def comp(obs):
    return compare(obs, ["A"], step=STEP, **GRID)


def test_onsets_keep_their_direction_and_carry_observables(obs, comp):
    assert {o.direction for o in comp.onsets} == {"up", "down"}
    assert {m.direction for m in comp.model} <= {"up", "down"}
    placed = {
        (r.preset, r.state, r.direction, r.f): r
        for r in onset_observables(obs, experiment_preset="A", step=STEP)
    }
    assert placed
    for o in comp.onsets:
        r = placed[(o.preset, o.state, o.direction, o.f)]
        assert o.onset == pytest.approx(r.gamma)
        assert o.model_state == r.model_state
        assert o.model_period == r.model_period
        assert set(o.observables) == set(OBSERVABLES)
        for k, v in r.observables.items():
            w = o.observables[k]
            assert (v is None and w is None) or math.isclose(v, w)


def test_model_edge_is_that_of_the_matching_continuation(comp):
    """An onset's model edge is the lower class II edge of the diagram swept in its
    direction (computed here directly with diagram(continuation=...) and boundaries)."""
    import wetgranular as wg

    p = preset("A")
    f = np.sqrt(GRID["gamma_tilde"] * p.options.gravity / p.L)
    ds = wg.diagram(p, f, GRID["gamma"], progress=False, continuation="both")
    checked = 0
    for direction in ("up", "down"):
        b = wg.boundaries(direction_view(ds, direction), params=p, refine=False)
        for o in comp.onsets:
            if o.direction != direction or not math.isfinite(o.model_low):
                continue
            k = 2 if o.state == "standing_waves" else 3
            lows = []
            for r in b.regions:
                if r.orbit_class != "II" or r.periodicity != k or not r.edges:
                    continue
                x = np.asarray(p.gamma_tilde(np.array([e.f for e in r.edges])))
                y = np.array([e.gamma_low for e in r.edges])
                if x.size > 1 and x[0] <= o.gamma_tilde <= x[-1]:
                    lows.append(float(np.interp(o.gamma_tilde, x, y)))
            assert lows
            assert min(lows) == pytest.approx(o.model_low)
            checked += 1
    assert checked >= 2


def test_one_direction_only_runs_that_continuation():
    rows = ["run,direction,f_Hz,gamma,states"]
    for g in np.arange(30.0, 10.0, -1.0):
        rows.append(f"1,down,65,{g},{'spirals' if g >= 18 else 'liquid'}")
    c = compare(parse_observations("\n".join(rows)), ["A"], step=STEP, **GRID)
    assert {m.direction for m in c.model} <= {"down"}
    assert [o.direction for o in c.onsets] == ["down"]
    assert c.onsets[0].model_state is not None


def test_pooled_is_the_former_comparison(obs):
    c = compare(obs, ["A"], refine=False, by_direction=False, **GRID)
    assert {o.direction for o in c.onsets} == {"all"}
    assert {m.direction for m in c.model} == {None}
    assert all(o.model_state is None and o.observables == {} for o in c.onsets)


def test_cli_json_rows_and_the_deprecated_command(tmp_path, capsys):
    path = tmp_path / "obs.csv"
    write_observations(synthetic_observations(rng=1), path)
    args = ["experiment", "compare", str(path), "--gamma", "12:30:1", "--gamma-tilde",
            "1.5:4:0.5", "--step", "0.5", "--json"]  # fmt: skip
    with pytest.raises(SystemExit) as info:
        main(args)
    out, err = capsys.readouterr()
    assert info.value.code == 0, err
    d = json.loads(out)
    row = d["experiment"][0]
    assert row["direction"] in ("up", "down")
    assert set(row["observables"]) == set(OBSERVABLES)
    assert d["units"]["lid_impact_velocity"] == "m/s"
    with pytest.raises(SystemExit) as info:
        main(args[:-2] + ["0", "--json"])
    _, err = capsys.readouterr()
    assert info.value.code == 2
    assert len(err.strip().splitlines()) == 1
    assert "step" in err
    with pytest.raises(SystemExit) as info:
        main(["onset-observables", str(path), "--json", "--step", "0.5"])
    out, err = capsys.readouterr()
    assert info.value.code == 0
    assert "deprecated" in err
    assert "experiment compare" in err
    assert json.loads(out)["onsets"]
