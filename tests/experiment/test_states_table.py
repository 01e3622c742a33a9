"""The states table as the one observation table: vocabulary, delimiters, calibration."""

import json
import logging

import numpy as np
import pytest

import wetgranular as wg
from wetgranular.base.errors import InputError
from wetgranular.calibration import calibrate
from wetgranular.cli import main
from wetgranular.experiment import parse_observations, stability_diagram, write_observations
from wetgranular.experiment.observations import (
    is_states_table,
    normalise_state,
    read_calibration_table,
)
from wetgranular.experiment.synthetic import model_observations, model_pattern_regions

CANON = "run,direction,f_Hz,gamma,states\n1,down,40,6.0,gas\n1,down,40,5.5,gas;gas_bubbles\n"


def run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return exc.value.code, out, err


@pytest.mark.parametrize(
    "text",
    [
        CANON,
        "Run;Direction;f [Hz];Gamma;States\n1;Down;40;6,0;Gas\n1;DOWN;40;5,5;Gas; Gas Bubbles\n",
        "run\tdir\tfrequency (Hz)\tΓ\tstate\n1\tdecreasing\t40\t6\tgas\n1\tdecreasing\t40\t5.5\t"
        "gas + gas-bubbles\n",
        'RUN,Sweep direction,F,gamma,Phases\n1,down,40,6,GAS\n1,down,40,5.5,"gas, Gas_Bubbles"\n',
        "run;direction;f [kHz];gamma;states\n1;down;0,040;6;gas\n1;down;0,04;5,5;gas|bubbles\n",
    ],
)
def test_vocabulary_aliases_and_delimiters_give_the_same_table(text):
    ref = parse_observations(CANON)
    obs = parse_observations(text)
    assert len(obs.sweeps) == 1
    a, b = ref.sweeps[0], obs.sweeps[0]
    assert (b.direction, b.f) == ("down", pytest.approx(40.0))
    np.testing.assert_allclose(b.gamma, a.gamma)
    assert b.states == a.states


@pytest.mark.parametrize(
    ("raw", "name"),
    [
        ("standing waves", "standing_waves"),
        ("Standing-Waves", "standing_waves"),
        ("STANDING_WAVES", "standing_waves"),
        ("standing wave", "standing_waves"),
        ("Spiral", "spirals"),
        ("gas  bubbles", "gas_bubbles"),
        ("liquid-like", "liquid"),
        ("Oscillons", "oscillons"),
    ],
)
def test_normalise_state(raw, name):
    assert normalise_state(raw) == name


def test_user_states_kept_with_one_warning(caplog):
    text = (
        "run,direction,f_Hz,gamma,states\n1,up,40,5,liquid\n1,up,40,5.5,liquid;Oscillons\n"
        "1,up,40,6,oscillons;Plasma\n1,up,40,6.5,gas\n"
    )
    with caplog.at_level(logging.WARNING, logger="wetgranular.experiment.observations"):
        obs = parse_observations(text, source="lab.csv")
    warnings = [r for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warnings) == 1
    assert "oscillons, plasma" in warnings[0].getMessage()
    assert obs.states == ["liquid", "gas", "oscillons", "plasma"]
    d = stability_diagram(obs)
    assert "oscillons" in d.states  # shown in the stability diagram
    lo = d.get("oscillons", "lower")[0]
    assert lo.gamma == 5.5
    df = obs.to_dataframe()
    assert list(df["oscillons"]) == [False, True, True, False]
    assert set(df.columns) >= {"run", "direction", "f_Hz", "gamma", "states", "preset"}
    assert "4 steps" in repr(obs)


def test_missing_columns_name_the_delimiter():
    with pytest.raises(InputError, match="semicolon delimiter") as exc:
        parse_observations("run;direction;frequency;states\n1;down;40;gas\n", source="x.csv")
    assert "missing column(s) gamma" in str(exc.value)


def test_write_keeps_user_states(tmp_path):
    obs = parse_observations("run,direction,f_Hz,gamma,states\n1,up,40,5,liquid;oscillons\n")
    write_observations(obs, tmp_path / "o.csv")
    assert "liquid;oscillons" in (tmp_path / "o.csv").read_text()


def test_onset_edges_midpoints_and_censoring():
    text = (
        "run,direction,f_Hz,gamma,states\n"
        "1,up,60,10,liquid\n1,up,60,10.5,liquid\n1,up,60,11,spirals\n1,up,60,11.5,spirals\n"
        "2,up,60,10,liquid\n2,up,60,10.5,spirals\n2,up,60,11,spirals\n"
        "3,down,60,12,standing_waves\n3,down,60,11.5,standing_waves\n"  # censored onset
    )
    e = parse_observations(text).onset_edges()
    assert len(e) == 1
    assert e.periodicity[0] == 3
    assert e.edge[0] == "lower"
    assert e.orbit_class[0] == "II"
    assert e.gamma[0] == pytest.approx(np.mean([10.75, 10.25]))
    assert e.sigma[0] == pytest.approx(0.5)
    with pytest.raises(InputError, match="nothing to calibrate"):
        parse_observations("run,direction,f_Hz,gamma,states\n1,up,6,1,solid\n").onset_edges()


def test_is_states_table(tmp_path):
    (tmp_path / "s.csv").write_text("Run;Dir;f;Gamma;State\n")
    (tmp_path / "e.csv").write_text("f_Hz,gamma,periodicity,edge\n60,20,2,lower\n")
    assert is_states_table(tmp_path / "s.csv")
    assert not is_states_table(tmp_path / "e.csv")
    assert len(read_calibration_table(tmp_path / "e.csv")) == 1


@pytest.fixture(scope="module")
def planted():
    base = wg.preset("A")
    true = base.replace(bridge_volume=1.6 * base.V_b)
    obs = model_observations(
        "A",
        (60.0, 70.0, 80.0),
        params=true,
        runs=1,
        step=0.05,
        hysteresis=0.0,
        jitter=0.0,
        gamma_min=10.0,
        gamma_max=40.0,
    )
    return base, true, obs


# slow like the other user of the module fixture ``planted``: tests/conftest.py runs the slow
# tests first, and a fixture shared across that cut is computed once on each side
@pytest.mark.slow
def test_model_observations_follow_the_model_regions(planted):
    _, true, obs = planted
    regions = obs.planted["regions"]
    for sw in obs.sweeps:
        lo, hi = regions["spirals"][str(sw.f)]
        present = sw.present("spirals")
        assert np.all(present == ((sw.gamma >= lo) & (sw.gamma <= hi)))
    # like against like: the planted regions are the model's class II period-3 main runs
    again = model_pattern_regions(true, [70.0], gamma_min=10.0, gamma_max=40.0)
    assert again["spirals"][70.0] == pytest.approx(tuple(regions["spirals"]["70.0"]))


@pytest.mark.slow
def test_calibration_from_states_table_recovers_planted_bridge_volume(planted, tmp_path):
    base, true, obs = planted
    write_observations(obs, tmp_path / "states.csv")
    edges = read_calibration_table(tmp_path / "states.csv")
    assert set(edges.periodicity) == {2, 3}
    # 9 scan points over the 2.5x bounds (default 17): the same minimum, a quarter fewer fits
    res = calibrate(
        base, edges, gamma_range=(10.0, 40.0), bounds=(base.V_b, 2.5 * base.V_b), n_scan=9
    )
    # start 1.6x away from the planted value; the onsets move ~0.45 Gamma per e-fold of V_b,
    # so a 0.05 Gamma step resolves V_b to a few per cent
    assert res.value == pytest.approx(true.V_b, rel=0.05, abs=0)
    assert abs(res.value / base.V_b - 1) > 0.4


def test_cli_synth_from_model_and_stability(tmp_path, capsys):
    code, out, err = run(
        [
            "experiment",
            "synth",
            "observations",
            "--from-model",
            "A",
            "--frequencies",
            "60,70",
            "--offset",
            "0.5",
            "--out",
            tmp_path / "obs.csv",
        ],
        capsys,
    )
    assert code == 0, err
    text = (tmp_path / "obs.csv").read_text()
    assert "spirals" in text
    assert "standing_waves" in text
    assert ",A" in text
    code, out, err = run(
        [
            "experiment",
            "stability",
            tmp_path / "obs.csv",
            "--csv",
            tmp_path / "b.csv",
            "--figure",
            tmp_path / "st.svg",
            "--json",
        ],
        capsys,
    )
    assert code == 0, err
    d = json.loads(out)
    assert d["units"]["f"] == "Hz"
    assert (tmp_path / "b.csv").read_text().startswith("f_Hz,state,edge,direction,gamma,")
    assert (tmp_path / "st.svg").exists()


@pytest.mark.slow
def test_cli_calibrate_states_table_and_diagram_overlay(tmp_path, capsys):
    obs = tmp_path / "obs.csv"
    code, _, err = run(
        [
            "experiment",
            "synth",
            "observations",
            "--from-model",
            "A",
            "--frequencies",
            "60",  # one sweep frequency: its onsets fix V_b to 2 % (two took twice the fit)
            "--step",
            "0.1",
            "--hysteresis",
            "0",
            "--jitter",
            "0",
            "--out",
            obs,
        ],
        capsys,
    )
    assert code == 0, err
    code, out, err = run(
        ["calibrate", obs, "--preset", "A", "--figure", tmp_path / "res.png", "--json"], capsys
    )
    assert code == 0, err
    d = json.loads(out)
    assert d["parameter"] == "bridge_volume"
    assert d["value"] == pytest.approx(wg.preset("A").V_b, rel=0.1, abs=0)  # planted: A
    assert (tmp_path / "res.png").exists()
    assert (tmp_path / "res.pdf").exists()
    code, out, err = run(
        [
            "diagram",
            "--preset",
            "A",
            "--f",
            "55:75:10",
            "--gamma",
            "14:30:0.5",
            "--quiet",
            "--figure",
            tmp_path / "d.png",
            "--observations",
            obs,
        ],
        capsys,
    )
    assert code == 0, err
    assert (tmp_path / "d.png").exists()
    code, out, err = run(
        ["diagram", "--f", "60", "--gamma", "10:12:1", "--observations", obs], capsys
    )
    assert code == 2
    assert "needs" not in out
    assert "without --figure" in err
