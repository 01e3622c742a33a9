"""Link to the bouncing model's periodicity (written last: periodicity exists)."""

import json
from types import SimpleNamespace

import pytest

import wetgranular as wg
from wetgranular.cli import main
from wetgranular.patterns import link
from wetgranular.patterns.link import k_from_model


def test_preset_a_70hz_gamma_20_gives_the_model_k():
    """Preset A at 70 Hz, Gamma 20 sticks with period 4 touching the lid (docs/patterns.md)."""
    lk = k_from_model(wg.preset("A"), 70.0, 20.0)
    assert lk.k == 4
    assert lk.reason == (
        "f=70 Hz, Gamma=20: the layer locks to period 4 (sticking), so the 4:1 forced medium "
        "is simulated"
    )
    d = lk.as_dict()
    assert (d["state"], d["stick_period"], d["attractor_period"]) == ("sticking", 4, 4)
    assert d["lid_contact"] is True
    assert d["pattern"] is True
    assert (d["f"], d["gamma"]) == (70.0, 20.0)


def test_cli_model_link(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(
            [
                "pattern",
                "--preset",
                "A",
                "--f",
                "70",
                "--gamma",
                "20",
                "--out",
                str(tmp_path / "o"),
                "--json",
                "--quiet",
                "--grid-size",
                "48",
                "--box",
                "30",
                "--radius",
                "11",
                "--t-end",
                "10",
                "--saves",
                "3",
                "--strobe-cycles",
                "8",
            ]
        )
    assert exc.value.code == 0
    s = json.loads(capsys.readouterr().out)
    assert s["k"] == 4
    assert s["model"]["state"] == "sticking"
    assert s["model"]["attractor_period"] == 4
    assert s["drive_frequency_hz"] == 70.0


def test_no_detachment_point_forms_no_pattern(tmp_path, capsys):
    # Gamma = 3 < n + 1 = 6.6 for preset A: the layer never leaves the bottom
    with pytest.raises(SystemExit) as exc:
        main(
            ["pattern", "--preset", "A", "--f", "70", "--gamma", "3", "--out", str(tmp_path / "o")]
        )
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "no pattern" in out
    assert "never leaves the bottom" in out
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("state", "k", "expect"),
    [
        ("chaotic", None, "chaotic"),
        ("periodic", 6, "k > 4"),
        ("sticking", 2, None),
        ("periodic", 3, None),
    ],
)
def test_link_states(monkeypatch, state, k, expect):
    fake = SimpleNamespace(
        state=state, attractor_period=k, stick_period=k, lid_contact=False, lyapunov=0.1
    )
    monkeypatch.setattr("wetgranular.model.point.periodicity", lambda *a: fake)
    lk = link.k_from_model(wg.preset("A"), 50.0, 10.0)
    assert lk.k == (k if expect is None else None)
    assert (expect or "medium is simulated") in lk.reason
    assert lk.as_dict()["state"] == state
    assert lk.as_dict()["pattern"] is (expect is None)


def test_bad_drive_values():
    with pytest.raises(wg.InputError, match=r"^f="):
        k_from_model(wg.preset("A"), -1.0, 10.0)
