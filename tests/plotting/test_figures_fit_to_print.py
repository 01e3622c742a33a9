"""Every figure kind is fit to print (issue 25): 300 dpi PNG plus a PDF twin, a page's size,
every legend inside the figure, and a legend inside the axes on no curve.

Each row renders one kind through its public writer on small synthetic data; the figure is
caught on its way through :func:`wetgranular.plotting.figure.save_figure` (the one way a
figure reaches the disk) and checked after a draw.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from matplotlib.legend import Legend
from PIL import Image

import wetgranular as wg
import wetgranular.plotting.figure as figmod

#: A journal page's printable area (inch): 183 mm wide (two columns), 9.5 inch high.
MAX_WIDTH, MAX_HEIGHT = 7.3, 9.5


@pytest.fixture
def caught(monkeypatch):
    """The figures written through save_figure, with their files (saved as usual)."""
    seen: list[tuple[object, list[str]]] = []
    original = figmod.save_figure

    def recording(fig, path, **kw):
        files = original(fig, path, **kw)
        seen.append((fig, files))
        return files

    monkeypatch.setattr(figmod, "save_figure", recording)
    return seen


def _legends(fig) -> list[Legend]:
    out = list(fig.legends)
    for ax in fig.axes:
        out += [a for a in ax.get_children() if isinstance(a, Legend)]
    return list(dict.fromkeys(out))


def check_figure(fig, files: list[str]) -> dict:
    png = Path(files[0])
    assert png.suffix == ".png"
    pdf = png.with_suffix(".pdf")
    assert files == [str(png), str(pdf)], "a PNG comes with its PDF twin"
    assert pdf.read_bytes()[:5] == b"%PDF-"
    with Image.open(png) as im:
        dpi = im.info["dpi"]
        width, height = im.size
    assert dpi == pytest.approx((300, 300), rel=1e-3)
    assert width / 300 <= MAX_WIDTH, f"{width / 300:.2f} inch wide"
    assert height / 300 <= MAX_HEIGHT, f"{height / 300:.2f} inch high"
    assert width / 300 >= 2.5, "not a stamp"
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)  # a closed pyplot figure keeps no canvas of its own
    fig.draw_without_rendering()  # the layout and every artist's place, no pixels
    r = canvas.get_renderer()
    box = fig.bbox
    legends = _legends(fig)
    for leg in legends:
        e = leg.get_window_extent(r)
        inside_figure = (
            e.x0 >= box.x0 - 1 and e.x1 <= box.x1 + 1 and e.y0 >= box.y0 - 1 and e.y1 <= box.y1 + 1
        )
        assert inside_figure, f"legend off the figure: {e} {box}"
        ax = leg.axes
        if ax is None or not e.overlaps(ax.bbox):
            continue  # beside the axes
        # inside the axes: no vertex of a curve under it
        for line in ax.get_lines():
            if line.get_label().startswith("_child") and not line.get_visible():
                continue
            xy = line.get_xydata()
            if not len(xy):
                continue
            pts = line.get_transform().transform(xy)
            pts = pts[np.isfinite(pts).all(axis=1)]
            inside = (
                (pts[:, 0] > e.x0) & (pts[:, 0] < e.x1) & (pts[:, 1] > e.y0) & (pts[:, 1] < e.y1)
            )
            assert not inside.any(), f"legend on the curve {line.get_label()!r}"
    return {"legends": len(legends), "size_in": (width / 300, height / 300)}


def _caught_png(caught, name: str):
    hits = [(f, files) for f, files in caught if Path(files[0]).name == name]
    assert hits, f"{name} was not written through save_figure: {[c[1] for c in caught]}"
    return hits[-1]


# ------------------------------------------------------------------ shared small data
@pytest.fixture(scope="module")
def diagram_a():
    p = wg.preset("A")
    ds = wg.diagram(p, np.arange(20.0, 120.5, 5.0), np.arange(0.0, 30.05, 0.5), progress=False)
    return ds, wg.boundaries(ds)


@pytest.fixture(scope="module")
def observations():
    import wetgranular.experiment as ex

    return ex.synthetic_observations((35.0, 45.0, 55.0, 65.0), runs=2, preset="A", rng=0)


# ------------------------------------------------------------------ the rows
def test_diagram(tmp_path, caught, diagram_a):
    from wetgranular.plotting.diagram import save_diagram_figure

    ds, b = diagram_a
    save_diagram_figure(ds, tmp_path / "d.png", boundaries=b)
    fig, files = _caught_png(caught, "d.png")
    assert check_figure(fig, files)["legends"] == 1


def test_diagram_class1_edges_stay_below_the_lid_line(diagram_a):
    from wetgranular.plotting.diagram import plot_diagram

    ds, b = diagram_a
    art = plot_diagram(ds, boundaries=b)
    ok = np.isfinite(b.lid_gamma_model)
    x = art["class1_edges"][0].get_xdata()
    lid = np.interp(x, b.lid_f[ok], b.lid_gamma_model[ok], left=np.nan, right=np.nan)
    known = np.isfinite(lid)
    for line in art["class1_edges"]:
        y = np.asarray(line.get_ydata(), dtype=float)
        drawn = np.isfinite(y)
        assert drawn.any()
        assert (y[drawn & known] < lid[drawn & known]).all()  # below the model's lid line
        assert not (drawn & known & (y > lid)).any()
    figmod.close_figure(art["fig"])


def test_diagram_with_observations(tmp_path, caught, diagram_a, observations):
    from wetgranular.experiment import stability_diagram
    from wetgranular.plotting.diagram import save_diagram_figure

    ds, b = diagram_a
    save_diagram_figure(
        ds, tmp_path / "o.png", boundaries=b, observations=stability_diagram(observations)
    )
    fig, files = _caught_png(caught, "o.png")
    assert check_figure(fig, files)["legends"] == 2
    labels = [t.get_text() for leg in _legends(fig) for t in leg.get_texts()]
    assert sum("lid line (model)" in s for s in labels) == 1, labels
    assert sum("lid line (analytic)" in s for s in labels) == 1, labels
    assert "observed spirals (up sweeps)" in labels


def test_trajectory(tmp_path, caught):
    from wetgranular.plotting.trajectory import plot_trajectory

    tr = wg.trajectory(wg.preset("A"), 60.0, 20.0, cycles=6)
    art = plot_trajectory(tr, filename=tmp_path / "t.png")
    fig, files = _caught_png(caught, "t.png")
    check_figure(fig, files)
    assert art["files"] == files
    # every stick interval is shaded wide enough to see (the bottom one lasts 20 us)
    walls = {w for w, _, _ in tr.stick_intervals()}
    assert walls == {"bottom", "lid"}
    span = tr.periods[-1] - tr.periods[0]
    for patch in art["stuck"]:
        width = patch.get_width() if hasattr(patch, "get_width") else np.ptp(patch.get_xy()[:, 0])
        assert width >= 0.004 * span * 0.999
        assert patch.get_alpha() >= 0.3
    labels = [t.get_text() for t in art["legend"].get_texts()]
    assert "stuck on bottom" in labels
    assert "stuck on lid" in labels


def test_bifurcation(tmp_path, caught):
    from wetgranular.plotting.attractors import plot_bifurcation

    bif = wg.attractors.bifurcation(wg.preset("A"), 60.0, np.arange(6.0, 30.05, 1.0), impacts=40)
    art = plot_bifurcation(bif, filename=tmp_path / "b.png")
    fig, files = _caught_png(caught, "b.png")
    check_figure(fig, files)
    labels = [t.get_text() for t in art["legend"].get_texts()]
    if bif.doublings:
        assert "period doublings" in labels
    assert "class I sticking edges" in labels
    assert art["axes"][1].get_yscale() == "log"


def test_calibration_residuals(tmp_path, caught):
    from wetgranular.calibration import ObservedEdges
    from wetgranular.experiment.figures import plot_residuals, save_figure

    p = wg.preset("A")
    o = ObservedEdges.from_arrays(
        [60.0, 60.0, 80.0], [10.0, 12.5, 11.0], [2, 2, 3], ["lower", "lower", "lower"],
        sigma=[0.05, 0.05, 0.05],
    )  # fmt: skip
    res = _fake_result(p, o, unit="m^3")
    fig = plot_residuals(res)
    files = save_figure(fig, tmp_path / "r.png")
    check_figure(fig, files)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "observed lower edge" in labels
    assert "observed upper edge" not in labels
    title = fig.axes[0].get_title()
    assert "m^3" not in title
    assert "mm\u00b3" in title


def test_calibration_residuals_lower_and_upper_apart():
    from wetgranular.calibration import ObservedEdges
    from wetgranular.experiment.figures import plot_residuals

    o = ObservedEdges.from_arrays(
        [60.0, 60.0], [10.0, 12.0], [2, 2], ["lower", "upper"], sigma=[0.05, 0.05]
    )
    res = _fake_result(wg.preset("A"), o, unit="m^3", residuals=[0.1, 0.1])
    fig = plot_residuals(res)
    axr = fig.axes[1]
    xs = sorted({round(float(c.lines[0].get_xdata()[0]), 6) for c in axr.containers})
    assert len(xs) == 2
    assert xs[0] < 60.0 < xs[1]
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "observed upper edge" in labels


def _fake_result(p, o, *, unit, residuals=None):
    from types import SimpleNamespace

    n = len(o)
    return SimpleNamespace(
        observed=o,
        model_gamma=np.asarray(o.gamma) + 0.1,
        residuals=np.asarray(residuals if residuals is not None else [0.1] * n),
        params=p,
        parameter="bridge_volume",
        value=p.V_b,
        uncertainty=0.05 * p.V_b,
        unit=unit,
        rms=0.1,
    )


def test_design_score_map_in_the_users_units(tmp_path, caught):
    from wetgranular.apps.design import design, parse_vary, shown_units, write_design

    vary = "mass=90g:130g:2,container_height=9mm:11mm:2"
    res = design(
        wg.preset("A"), 2, parse_vary(vary), orbit_class="I", nf=6, ngamma=31, progress=False
    )
    write_design(res, tmp_path / "des", units=shown_units(vary))
    fig, files = _caught_png(caught, "score_map.png")
    check_figure(fig, files)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "container_height (mm)"
    assert ax.get_ylabel() == "mass (g)"
    lo, hi = ax.get_ylim()
    assert lo > 50
    assert hi < 200
    fig, files = _caught_png(caught, "best_diagram.png")
    check_figure(fig, files)
    assert " g" in fig.axes[0].get_title()
    assert " mm" in fig.axes[0].get_title()
    assert json.loads((tmp_path / "des" / "design.json").read_text())["units"]["mass"] == "kg"


def test_lattice(tmp_path, caught):
    from wetgranular.lattice.analysis import analyse
    from wetgranular.lattice.model import run_lattice
    from wetgranular.lattice.output import strobe_figure
    from wetgranular.lattice.params import LatticeParams
    from wetgranular.lattice.sweep import sweep_figure

    run = run_lattice(wg.preset("A"), 50.0, 17.3, LatticeParams(size=16), cycles=20, k=3)
    summary = analyse(run, 3)
    strobe_figure(run, summary, tmp_path / "strobe.png")
    check_figure(*_caught_png(caught, "strobe.png"))
    rows = [
        {
            "gamma": g,
            "rotation_frequency_hz": 0.5 * i,
            "mean_front_speed_m_per_s": 1e-3 * (i + 1),
            "n_tips": i,
            "drive_frequency_hz": 50.0,
        }
        for i, g in enumerate((15.0, 17.0, 19.0))
    ]
    sweep_figure(rows, tmp_path / "sweep.png")
    check_figure(*_caught_png(caught, "sweep.png"))


@pytest.mark.parametrize("k", [2, 3])
def test_pattern(tmp_path, caught, k):
    from wetgranular.patterns import PatternParams, simulate
    from wetgranular.patterns.run import strobe_figure

    p = PatternParams.default(
        k, grid_size=32, box=24.0, radius=7.0, t_end=4.0, precision="single", seed=1
    )
    strobe_figure(simulate(p, n_saves=2, n_strobe=2 * k), tmp_path / "p.png")
    check_figure(*_caught_png(caught, "p.png"))


def test_experiment_stability_and_mobility(tmp_path, observations):
    import wetgranular.experiment as ex
    from wetgranular.experiment.figures import plot_maps, plot_mobility, save_figure

    art = ex.plot_stability(ex.stability_diagram(observations), title="synthetic")
    fig = art["ax"].figure
    check_figure(fig, save_figure(fig, tmp_path / "s.png"))
    st = ex.synthetic_stack((64, 64), cycles=4, frames_per_cycle=6, period=2, bead_px=4, rng=2)
    maps = ex.mobility_stack(st.frames, 4, frames_per_cycle=6, per_cycle=True, normalized=True)
    fig = plot_maps(maps, normalized=True, max_panels=3)
    check_figure(fig, save_figure(fig, tmp_path / "maps.png"))
    im = plot_mobility(maps[0], px_size=5e-5, filename=tmp_path / "m.png")
    assert (tmp_path / "m.pdf").exists()
    assert im is not None


def test_experiment_compare_figure(tmp_path, observations):
    import wetgranular.experiment as ex
    from wetgranular.experiment.figures import save_figure

    comp = ex.compare(
        observations,
        ["A"],
        gamma=np.arange(5.0, 40.01, 1.0),
        gamma_tilde=np.arange(0.3, 5.01, 0.4),
    )
    art = ex.plot_compare(comp, title="onsets")
    check_figure(art["fig"], save_figure(art["fig"], tmp_path / "c.png"))


def test_dem_point_figure(tmp_path, caught):
    from wetgranular.dem.analysis import synthetic
    from wetgranular.dem.figures import point_figure

    tr = synthetic(f=60.0, period=2, cycles=12, lid=True)
    tr.meta.update(h=3e-3, com_rest=1e-3, mass=0.1, f=60.0)
    p = wg.preset("A")
    row = {
        "f": 60.0, "gamma": 18.0, "model_state": "sticking", "model_attractor_period": 2,
        "model_orbit_class": "II", "dem_state": "sticking", "dem_attractor_period": 2,
        "dem_orbit_class": "II",
    }  # fmt: skip
    point_figure(p, tr, row, tmp_path / "dem.png")
    info = check_figure(*_caught_png(caught, "dem.png"))
    assert info["legends"] == 2


def test_the_explorer_orbit_legend_is_below_the_plot():
    pytest.importorskip("bokeh")
    from wetgranular.explore.figures import make_trajectory_figure

    fig, _ = make_trajectory_figure()
    assert any(type(m).__name__ == "Legend" for m in fig.below)
    assert not any(type(m).__name__ == "Legend" for m in fig.center)


def test_plot_on_axes_draws_into_given_axes_and_leaves_them_open(tmp_path):
    import matplotlib.pyplot as plt

    from wetgranular.plotting.trajectory import plot_trajectory

    tr = wg.trajectory(wg.preset("A"), 60.0, 20.0, cycles=2)
    fig, ax = plt.subplots()
    art = plot_trajectory(tr, ax=ax, title="mine", filename=tmp_path / "x.png")
    assert art["ax"] is ax
    assert art["fig"] is fig
    assert ax.get_title() == "mine"
    assert plt.fignum_exists(fig.number)  # the caller's figure stays open
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.pdf", "x.png"]
    plt.close(fig)
    art = plot_trajectory(tr, filename=tmp_path / "y.png")
    assert not plt.fignum_exists(art["fig"].number)  # a figure it made is closed once saved


def test_save_figure_refuses_other_suffixes(tmp_path):
    from matplotlib.figure import Figure

    from wetgranular.base.errors import InputError

    with pytest.raises(InputError, match=r"\.png, \.pdf or \.svg"):
        figmod.save_figure(Figure(), tmp_path / "a.jpg")
    assert figmod.save_figure(Figure(), tmp_path / "a.svg") == [str(tmp_path / "a.svg")]


def test_plotting_modules_import_no_analysis():
    """experiment/figures.py draws: it imports neither stability nor any other analysis."""
    import ast

    import wetgranular.experiment.figures as ef

    tree = ast.parse(Path(ef.__file__).read_text())
    imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    # (``transitions`` only for a type annotation, under TYPE_CHECKING)
    assert not imported & {"stability", "compare", "workflows", "mobility", "strobe"}
