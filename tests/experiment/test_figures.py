"""Figures for a paper: rendered without warnings, 300 dpi + PDF, palettes, open edges."""

import json
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.figure import Figure

import wetgranular as wg
from wetgranular.calibration import ObservedEdges
from wetgranular.cli import main
from wetgranular.experiment import parse_observations, stability_diagram, synthetic_observations
from wetgranular.experiment.compare import (
    Comparison,
    ExperimentOnset,
    ModelBoundary,
    main_regions,
    plot_compare,
    summary_lines,
)
from wetgranular.experiment.figures import (
    DPI,
    plot_maps,
    plot_mobility,
    plot_residuals,
    save_figure,
)
from wetgranular.experiment.stability import (
    STATE_COLORS,
    plot_stability,
    state_color,
)
from wetgranular.plotting.observations import overlay_observations


def run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return exc.value.code, out, err


def test_save_figure_png_300dpi_and_pdf(tmp_path):
    import imageio.v3 as iio

    fig = Figure(figsize=(2, 1))
    fig.add_subplot().plot([0, 1])
    written = save_figure(fig, tmp_path / "a.png")
    assert written == [str(tmp_path / "a.png"), str(tmp_path / "a.pdf")]
    assert iio.immeta(tmp_path / "a.png")["dpi"] == pytest.approx((DPI, DPI), rel=1e-4)
    assert (tmp_path / "a.pdf").read_bytes()[:4] == b"%PDF"
    assert save_figure(fig, tmp_path / "b.svg") == [str(tmp_path / "b.svg")]


def test_state_palette_is_okabe_ito_and_user_states_get_their_own():
    assert STATE_COLORS["spirals"] == "#D55E00"
    assert STATE_COLORS["standing_waves"] == "#009E73"
    states = ["liquid", "oscillons", "plasma"]
    cols = {state_color(s, states) for s in states}
    assert len(cols) == 3
    assert not cols & (set(STATE_COLORS.values()) - {STATE_COLORS["liquid"]})


def test_stability_figure_open_edges_panels_single_frequency(tmp_path):
    d = stability_diagram(synthetic_observations(rng=1))  # hysteresis 0.5: two panels
    res = plot_stability(d, title="synthetic")
    assert len(res["axes"]) == 2
    assert set(res["regions"]) == set(d.states)
    # the solid's lower and the gas's upper edge are at the sweep limits: open triangles
    opens = [a for a in res["errorbars"] if hasattr(a, "get_marker") and a.get_marker() in "^v"]
    assert opens
    assert all(a.get_markerfacecolor() in ("w", "white") for a in opens)
    # no region is filled with a colour: overlaps are hatches in the legend's colours
    for art in res["regions"].values():
        fc = art.get_facecolor()
        assert len(fc) == 0 or np.all(np.asarray(fc)[:, 3] == 0.0)
    save_figure(res["ax"].figure, tmp_path / "s.png")
    text = "run,direction,f_Hz,gamma,states\n" + "".join(
        f"1,up,50,{g},{'liquid' if g < 12 else 'liquid;spirals'}\n" for g in range(8, 16)
    )
    one = plot_stability(stability_diagram(parse_observations(text)))
    assert list(one["ax"].get_xticks()) == [50.0]
    lo, hi = one["ax"].get_xlim()
    assert lo < 50 < hi
    assert hi - lo < 10
    save_figure(one["ax"].figure, tmp_path / "one.svg")


def test_labels_do_not_collide():
    d = stability_diagram(synthetic_observations(rng=1, hysteresis=0.0))
    res = plot_stability(d)
    pos = [(t.get_position()[0], t.get_position()[1]) for t in res["labels"]]
    for i, (x, y) in enumerate(pos):
        for x2, y2 in pos[i + 1 :]:
            assert not (abs(x - x2) < 1e-9 and abs(y - y2) < 0.5)


def test_mobility_colour_bar_normalised_and_mm_axes():
    maps = np.random.default_rng(0).uniform(1e5, 2e5, size=(3, 20, 30))
    fig = Figure()
    ax = fig.add_subplot()
    im = plot_mobility(maps[0], ax, px_size=5e-5)
    assert np.mean(im.get_array()) == pytest.approx(1.0)
    assert ax.get_xlabel() == "x (mm)"
    assert im.get_extent()[1] == pytest.approx(30 * 0.05)
    assert "langle" in fig.axes[-1].get_ylabel()
    raw = plot_mobility(maps[0], Figure().add_subplot(), raw_scale=True)
    assert np.mean(raw.get_array()) > 1e4
    plot_maps(maps, px_size=5e-5).savefig("/dev/null", format="png")


def test_overlay_observations_on_a_diagram_axes():
    obs = parse_observations(
        "run,direction,f_Hz,gamma,states\n1,up,60,18,liquid\n1,up,60,19,spirals\n"
        "1,up,60,20,spirals\n1,up,60,21,standing_waves\n2,down,60,21,standing_waves\n"
        "2,down,60,20,spirals\n2,down,60,19,liquid\n"
    )
    fig = Figure()
    ax = fig.add_subplot()
    ax.set_xlim(40, 80)
    arts = overlay_observations(ax, stability_diagram(obs))
    assert arts
    labels = ax.get_legend_handles_labels()[1]
    assert "observed spirals (up sweeps)" in labels
    assert "observed spirals (down sweeps)" in labels
    fig.savefig("/dev/null", format="png")


def test_residual_figure_title_names_the_parameter_set():
    p = wg.preset("B")
    o = ObservedEdges.from_arrays([60, 70], [20.0, 25.0], [3, 2], "lower", sigma=[0.5, 0.5])
    res = SimpleNamespace(
        observed=o,
        model_gamma=np.array([20.2, np.nan]),
        residuals=np.array([0.2, np.nan]),
        parameter="bridge_volume",
        value=1.2e-12,
        uncertainty=1e-13,
        unit="m^3",
        rms=0.2,
        params=p,
    )
    fig = plot_residuals(res)
    title = fig.axes[0].get_title()
    assert "m = 96 g" in title
    assert "bridge_volume = 0.0012 +- 0.0001 mm\u00b3" in title  # the units of V_b = ... mm³
    fig.savefig("/dev/null", format="png")


def _mb(preset, k, n, g0):
    gt = np.linspace(1, 3, n)
    return ModelBoundary(preset, k, gt * 10, gt, g0 + 5 * gt, g0 + 8 * gt, 1.0)


def test_compare_figure_drops_fragments_and_legend_is_complete():
    model = [_mb("A", 2, 20, 10), _mb("A", 2, 2, 30), _mb("B", 2, 18, 11), _mb("A", 3, 20, 5)]
    kept = main_regions(model)
    assert len(kept) == 3
    assert all(m.f.size >= 3 for m in kept)
    onsets = [
        ExperimentOnset("A", "standing_waves", 20.0, 2.0, 20.5, 0.5, 26, 0.5, 20.0),
        ExperimentOnset("A", "spirals", 20.0, 2.0, 15.2, 0.5, 21, 0.5, 15.0),
    ]
    comp = Comparison(onsets, model, ["A", "B"])
    res = plot_compare(comp, title="t")
    labels = [t.get_text() for t in res["ax"].get_legend().get_texts()]
    assert "model A: class II period 2" in labels
    assert "model B: class II period 2" in labels
    assert "observed end" in labels
    assert any("upper (thin)" in x for x in labels)
    from matplotlib.lines import Line2D

    styles = {ln.get_linestyle() for ln in res["model"] if isinstance(ln, Line2D)}
    assert {"-", "--"} <= styles
    res["ax"].figure.savefig("/dev/null", format="png")
    lines = summary_lines(comp)
    assert len(lines) == 4  # one per pattern and parameter set
    assert "+0.50" in lines[0]
    assert "model A class II period 2" in lines[0]


def test_accel_and_melt_csv_tables(tmp_path, capsys):
    assert (
        run(["synth", "accel-sweep", "--out", tmp_path / "sw", "--gamma", "10:14:1"], capsys)[0]
        == 0
    )
    code, out, err = run(
        ["accel", tmp_path / "sw", "--f", "60", "--csv", tmp_path / "a.csv", "--json"], capsys
    )
    assert code == 0, err
    head = (tmp_path / "a.csv").read_text().splitlines()
    assert head[0] == "trace,gamma,gamma_err,noise_g,f_Hz"
    assert len(head) == 6
    assert json.loads(out)["units"]["noise"].startswith("g")
    assert run(["synth", "melt", "--out", tmp_path / "m", "--gamma", "4:8:1"], capsys)[0] == 0
    code, out, err = run(
        ["melt", tmp_path / "m" / "manifest.csv", "--csv", tmp_path / "m.csv"], capsys
    )
    assert code == 0, err
    assert (tmp_path / "m.csv").read_text().startswith("stack,gamma,indicator")
