"""Link to the bouncing model's periodicity (written last: periodicity exists)."""

import json
from types import SimpleNamespace

import pytest

import wetgranular as wg
from wetgranular.cli import main
from wetgranular.patterns import link
from wetgranular.patterns.link import k_from_model


def test_preset_a_70hz_gamma_20_gives_the_model_k():
    params = wg.preset("A")
    point = wg.periodicity(params, 70.0, 20.0)
    lk = k_from_model(params, 70.0, 20.0)
    if (
        point.state in ("no_detachment", "chaotic")
        or not point.attractor_period
        or point.attractor_period > 4
    ):
        assert lk.k is None
    else:
        assert lk.k == point.attractor_period
    assert str(70) in lk.reason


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
    point = wg.periodicity(wg.preset("A"), 70.0, 20.0)
    if s.get("pattern", True):
        assert s["k"] == point.attractor_period
        assert s["model"]["state"] == point.state
        assert s["drive_frequency_hz"] == 70.0
    else:
        assert s["k"] is None and s["reason"]


def test_no_detachment_point_forms_no_pattern(tmp_path, capsys):
    # Gamma = 3 < n + 1 = 6.6 for preset A: the layer never leaves the bottom
    with pytest.raises(SystemExit) as exc:
        main(
            ["pattern", "--preset", "A", "--f", "70", "--gamma", "3", "--out", str(tmp_path / "o")]
        )
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "no pattern" in out and "never leaves the bottom" in out
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "state, k, expect",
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
    monkeypatch.setattr(wg, "periodicity", lambda *a: fake, raising=False)
    lk = link.k_from_model(wg.preset("A"), 50.0, 10.0)
    if expect is None:
        assert lk.k == k
    else:
        assert lk.k is None and expect in lk.reason
    assert lk.as_dict()["state"] == state


def test_bad_drive_values():
    with pytest.raises(wg.InputError, match=r"^f="):
        k_from_model(wg.preset("A"), -1.0, 10.0)
