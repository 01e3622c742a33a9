"""Observed onsets placed on the model's observables (issue 13 section 4)."""

import json
import math

import numpy as np
import pytest

from wetgranular.cli import main
from wetgranular.experiment import synthetic_observations
from wetgranular.experiment.onset_observables import onset_observables
from wetgranular.model.attractors import continuation_points, observables_points
from wetgranular.model.presets import preset


@pytest.fixture(scope="module")
def rows():
    obs = synthetic_observations(rng=1)
    return onset_observables(obs, step=0.25)


def test_every_onset_has_observables_in_its_direction(rows):
    assert {r.direction for r in rows} == {"up", "down"}
    assert {r.state for r in rows} == {"standing_waves", "spirals"}
    for r in rows:
        assert set(r.observables) >= {"lid_impact_velocity", "dissipated_energy"}
        e = r.observables["dissipated_energy"]
        assert e is None or e >= 0.0


def test_onset_matches_a_direct_continuation(rows):
    """The value at an onset is the last cell of the continuation in its direction."""
    r = next(x for x in rows if x.direction == "up")
    p = preset(r.preset)
    g = np.append(np.arange(0.0, r.gamma - 1e-9, 0.25), r.gamma)
    c = continuation_points(p, np.array([r.f]), g, direction="up")
    o = observables_points(
        p, r.f, r.gamma, state=c["state"][0, -1:], period=c["attractor_period"][0, -1:],
        end=c["end"][0, -1][None, :],
    )  # fmt: skip
    v = float(o["dissipated_energy"][0])
    assert (r.observables["dissipated_energy"] is None and math.isnan(v)) or math.isclose(
        r.observables["dissipated_energy"], v
    )


def test_cli_onset_observables(tmp_path, capsys):
    from wetgranular.experiment import write_observations

    path = tmp_path / "obs.csv"
    write_observations(synthetic_observations(rng=1), path)
    with pytest.raises(SystemExit) as info:
        main(["onset-observables", str(path), "--json", "--step", "0.5"])
    out = capsys.readouterr().out
    assert info.value.code == 0
    d = json.loads(out)
    assert d["units"]["lid_impact_velocity"] == "m/s"
    assert d["onsets"]
    with pytest.raises(SystemExit) as info:
        main(["onset-observables", str(path), "--step", "0"])
    assert info.value.code == 2
