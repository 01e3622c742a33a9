import numpy as np
import pytest

from wetgranular.experiment import (
    parse_observations,
    planted_range,
    plot_stability,
    stability_diagram,
    synthetic_observations,
)

HYST = 0.5


@pytest.fixture(scope="module")
def diagram():
    return stability_diagram(synthetic_observations(rng=7, hysteresis=HYST, jitter=0.05))


@pytest.mark.parametrize("state", ["liquid", "standing_waves", "spirals", "gas_bubbles"])
@pytest.mark.parametrize("direction", ["down", "up"])
def test_recovers_planted_boundaries(diagram, state, direction):
    shift = (-0.5 if direction == "down" else 0.5) * HYST
    for edge, k in (("lower", 0), ("upper", 1)):
        for b in diagram.get(state, edge, direction):
            true = planted_range(state, b.f)[k] + shift
            # a lower edge is observed at the first step above it, an upper edge at the last
            # step below it: within one Gamma step, i.e. within the uncertainty
            assert abs(b.gamma - true) <= b.uncertainty + 0.15, (state, edge, b)
            assert b.uncertainty >= 0.5  # the Gamma step
            assert b.n_runs == 2


def test_hysteresis_reported(diagram):
    h = [x for x in diagram.hysteresis() if x["state"] == "spirals" and x["edge"] == "lower"]
    assert len(h) == 4
    for x in h:
        assert abs(x["delta"] - HYST) <= x["uncertainty"] + 0.2


def test_events_and_censoring(diagram):
    (gas_hi,) = [b for b in diagram.get("gas", "upper", "down") if b.f == 35.0]
    assert gas_hi.censored
    assert gas_hi.event == "appears"
    (solid_lo,) = [b for b in diagram.get("solid", "lower", "up") if b.f == 35.0]
    assert solid_lo.censored
    assert solid_lo.event == "appears"
    (sp,) = [b for b in diagram.get("spirals", "lower", "down") if b.f == 35.0]
    assert not sp.censored
    assert sp.event == "disappears"


def test_uncertainty_is_spread_when_larger():
    rows = ["run,direction,f_Hz,gamma,states"]
    for run, edge in (("a", 5.0), ("b", 7.0), ("c", 6.0)):
        for g in np.arange(9.0, 2.9, -0.5):
            rows.append(f"{run},down,50,{g},{'spirals' if g >= edge else 'liquid'}")
    d = stability_diagram(parse_observations("\n".join(rows)))
    (b,) = d.get("spirals", "lower", "down")
    assert b.gamma == pytest.approx(6.0)
    assert b.spread == pytest.approx(1.0)
    assert b.uncertainty == pytest.approx(1.0)
    assert b.step == pytest.approx(0.5)


def test_coexistence(diagram):
    pairs = {tuple(c["states"]) for c in diagram.coexistence()}
    assert ("liquid", "standing_waves") in pairs
    assert ("gas_bubbles", "gas") in pairs


def test_to_dict_and_plot(diagram, tmp_path):
    d = diagram.to_dict()
    assert set(d) == {
        "units",
        "states",
        "frequencies_Hz",
        "boundaries",
        "hysteresis",
        "coexistence",
    }
    assert d["units"]["f"] == "Hz"
    res = plot_stability(diagram, title="synthetic")
    assert set(res["regions"]) == set(diagram.states)
    assert len(res["labels"]) == len(diagram.states)
    assert res["errorbars"]
    res["ax"].figure.savefig(tmp_path / "s.png")
    assert (tmp_path / "s.png").stat().st_size > 1000


def test_single_frequency_plot():
    text = "run,direction,f_Hz,gamma,states\n1,up,50,1,solid\n1,up,50,2,liquid\n"
    res = plot_stability(stability_diagram(parse_observations(text)))
    assert set(res["regions"]) == {"solid", "liquid"}


def test_hysteresis_is_significant_at_two_sigma_and_says_so():
    """Issue 25: +0.750 +- 0.707 is not significant; the level is stated in the summary."""
    weak = stability_diagram(synthetic_observations(rng=7, hysteresis=0.5, jitter=0.05))
    assert all(h["level"] == 2.0 for h in weak.hysteresis())
    assert not any(h["significant"] for h in weak.hysteresis())
    (line,) = [s for s in weak.summary_lines() if s.startswith("hysteresis")]
    assert "none significant at 2 sigma" in line
    strong = stability_diagram(synthetic_observations(rng=7, hysteresis=2.0, jitter=0.05))
    sig = [h for h in strong.hysteresis() if h["significant"]]
    assert sig
    assert all(abs(h["delta"]) > 2 * h["uncertainty"] for h in sig)
    lines = [s for s in strong.summary_lines() if s.startswith("hysteresis")]
    assert lines
    assert all("(1 sigma), significant at 2 sigma" in s for s in lines)
