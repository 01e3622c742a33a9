import json

import numpy as np
import pytest

from wetgranular.base.errors import InputError
from wetgranular.cli import main
from wetgranular.experiment import (
    compare,
    model_class2_boundaries,
    parse_observations,
    plot_compare,
    synthetic_observations,
    write_observations,
)

GRID = {"gamma": np.arange(12.0, 30.01, 1.0), "gamma_tilde": np.arange(1.5, 4.01, 0.5)}


@pytest.fixture(scope="module")
def comparison():
    return compare(synthetic_observations(rng=1), ["A", "D"], refine=False, **GRID)


def test_model_class2_boundaries_period3_of_preset_a():
    bnd = model_class2_boundaries("A", refine=False, **GRID)
    p3 = [b for b in bnd if b.periodicity == 3]
    assert p3, "the model has a class II period-3 region for preset A"
    for b in bnd:
        assert b.periodicity in (2, 3)
        assert np.all(b.gamma_low <= b.gamma_high)
        assert np.all(np.diff(b.gamma_tilde) > 0)
    # class II periodicity 3 begins near Gamma~_c = T^2 / 8 = 2 (T = 4, model.md section 5);
    # on this coarse grid (Gamma~ step 0.5, onset needs 0.5 of Gamma coverage) a bit later
    assert 1.5 <= min(b.gamma_tilde_c for b in p3) <= 3.0


def test_compare_onsets_and_model(comparison):
    states = {o.state for o in comparison.onsets}
    assert states == {"standing_waves", "spirals"}
    assert {m.preset for m in comparison.model} <= {"A", "D"}
    o = [x for x in comparison.onsets if x.state == "spirals" and x.f == 65.0][0]
    assert o.preset == "A"
    assert o.gamma_tilde == pytest.approx(65.0**2 * 0.0070862 / 9.81, rel=1e-2)
    assert np.isfinite(o.model_low)
    assert o.deviation == pytest.approx(o.onset - o.model_low)
    d = comparison.to_dict()
    json.dumps(d)
    assert d["units"]["f"] == "Hz"
    df = comparison.to_dataframe()
    assert len(df) == len(comparison.onsets)
    assert "model_class2_low" in df.columns
    assert repr(comparison).startswith("Comparison(")
    assert len(repr(comparison)) < 200
    res = plot_compare(comparison)
    assert res["model"]
    assert res["experiment"]


def test_preset_column_sets_gamma_tilde():
    text = ["run,direction,f_Hz,gamma,states,preset"]
    for g in np.arange(10, 20.01, 1.0):
        text.append(f"1,up,50,{g},{'spirals' if g >= 14 else 'liquid'},D")
    c = compare(parse_observations("\n".join(text)), ["A"], refine=False, **GRID)
    assert {o.preset for o in c.onsets} == {"D"}


def test_compare_errors():
    obs = parse_observations("run,direction,f_Hz,gamma,states\n1,up,50,1,solid\n")
    with pytest.raises(InputError, match="neither standing_waves nor spirals"):
        compare(obs, ["A"], refine=False, **GRID)
    with pytest.raises(InputError, match="preset='Z'"):
        compare(synthetic_observations(), ["A", "Z"], **GRID)
    with pytest.raises(InputError, match="distinct"):
        compare(synthetic_observations(), ["A", "A"], **GRID)


def test_compare_cli(tmp_path, capsys):
    p = tmp_path / "obs.csv"
    write_observations(synthetic_observations(rng=2), p)
    args = [
        "compare",
        str(p),
        "--presets",
        "A,B",
        "--preset",
        "C",
        "--gamma",
        "12:30:1",
        "--gamma-tilde",
        "1.5:4:0.5",
        "--no-refine",
        "--out",
        str(tmp_path / "c.png"),
    ]
    with pytest.raises(SystemExit) as exc:
        main(args + ["--json"])
    out, err = capsys.readouterr()
    assert exc.value.code == 0, err
    d = json.loads(out)
    assert d["presets"] == ["C", "A", "B"]
    assert (tmp_path / "c.png").stat().st_size > 1000
    with pytest.raises(SystemExit) as exc:
        main(["compare", str(p), "--preset", "nope", "--out", str(tmp_path / "d.png")])
    _, err = capsys.readouterr()
    assert exc.value.code == 2
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "d.png").exists()
    with pytest.raises(SystemExit) as exc:
        main(["compare", str(p), "--gamma-tilde", "0:1:2"])
    _, err = capsys.readouterr()
    assert exc.value.code == 2
