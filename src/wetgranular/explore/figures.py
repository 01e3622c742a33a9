"""Bokeh figures of the explorer: the periodicity diagram and the trajectory panel.

The data builders (:func:`diagram_data`, :func:`overlay_data`, :func:`trajectory_data`) are
plain NumPy and are tested without a browser; the figure builders create the Bokeh models
once, and the page then only replaces their data sources.  Colours and legend entries come
from :func:`wetgranular.plotting.diagram.diagram_colours`, so the page and the PNG figures
agree.

Examples
--------
>>> import numpy as np, xarray as xr
>>> from wetgranular.explore.figures import diagram_data
>>> ds = xr.Dataset(
...     {v: (("f", "gamma"), np.ones((2, 3), dtype="int16"))
...      for v in ("state", "stick_period", "attractor_period", "lid_contact")},
...     coords={"f": [40.0, 50.0], "gamma": [1.0, 2.0, 3.0]})
>>> ds["lyapunov"] = (("f", "gamma"), np.zeros((2, 3)))
>>> d = diagram_data(ds)
>>> d["image"][0].shape, d["x"], d["dw"]
((3, 2), [35.0], [20.0])
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from ..plotting.diagram import LegendEntry, diagram_colours

__all__ = [
    "diagram_data",
    "extra_fields",
    "hover_tooltips",
    "overlay_data",
    "trajectory_data",
    "legend_html",
    "point_html",
    "make_diagram_figure",
    "make_trajectory_figure",
    "make_strip_figure",
    "strip_data",
    "STATE_NAMES",
]

#: Names of the state flags, in flag order (the datasets' ``flag_meanings``).
STATE_NAMES = ("no detachment", "sticking", "periodic", "chaotic", "unresolved")


def _rgba(img: np.ndarray) -> np.ndarray:
    """(n_f, n_gamma, 3) floats -> (n_gamma, n_f) uint32 RGBA as Bokeh's image_rgba wants."""
    rgb = np.clip(np.round(np.transpose(img, (1, 0, 2)) * 255), 0, 255).astype(np.uint8)
    rgba = np.empty(rgb.shape[:2] + (4,), dtype=np.uint8)
    rgba[..., :3] = rgb
    rgba[..., 3] = 255
    return np.ascontiguousarray(rgba).view(np.uint32)[..., 0]


def _half_step(a: np.ndarray) -> float:
    return float(a[1] - a[0]) / 2 if a.size > 1 else 0.5


def diagram_data(ds, max_period: int = 16) -> dict[str, list]:
    """Column data of the diagram image: RGBA plus one 2-D array per hover field.

    Parameters
    ----------
    ds : xarray.Dataset
        Diagram.
    max_period : int
        Highest periodicity with its own colour.

    Returns
    -------
    dict
        ``image`` (uint32 RGBA, shape (n_gamma, n_f)), ``x``, ``y``, ``dw``, ``dh`` (the
        image extent: cell edges, Hz and Gamma), and per cell ``state``, ``stick``,
        ``period``, ``cls`` (1 class I, 2 class II, 0 none), ``lyap`` (NaN when undefined)
        and ``gt`` (Gamma~), and one per :func:`extra_fields` entry of ``ds`` (by variable
        name: ``n_attractors``, the observables in SI), each a one-element list as Bokeh's
        ColumnDataSource wants.
    """
    f = np.asarray(ds["f"].values, dtype=float)
    g = np.asarray(ds["gamma"].values, dtype=float)
    img, _ = diagram_colours(ds, max_period)
    df, dg = _half_step(f), _half_step(g)
    state = np.asarray(ds["state"].values)
    lid = np.asarray(ds["lid_contact"].values).astype(bool)
    cls = np.where(state == 0, 0, np.where(lid, 2, 1)).astype(np.int8)
    if "gamma_tilde" in ds.coords:
        gt1 = np.asarray(ds["gamma_tilde"].values, dtype=float)
    else:
        gt1 = np.full(f.size, np.nan)
    gt = np.broadcast_to(gt1[:, None], state.shape)

    def t(a, dtype=None):
        return np.ascontiguousarray(np.asarray(a, dtype=dtype).T)

    out = {
        "image": [_rgba(img)],
        "x": [float(f[0] - df)],
        "y": [float(g[0] - dg)],
        "dw": [float(f[-1] - f[0] + 2 * df)],
        "dh": [float(g[-1] - g[0] + 2 * dg)],
        "state": [t(state, np.int8)],
        "stick": [t(ds["stick_period"].values, np.int16)],
        "period": [t(ds["attractor_period"].values, np.int16)],
        "cls": [t(cls)],
        "lyap": [t(ds["lyapunov"].values, np.float32)],
        "gt": [t(gt, np.float32)],
    }
    for name, _label, _unit in extra_fields(ds):
        dtype = np.int16 if name == "n_attractors" else np.float32
        out[name] = [t(ds[name].values, dtype)]
    return out


def extra_fields(ds) -> list[tuple[str, str, str]]:
    """The hover fields a dataset has beyond the plain diagram: (variable, label, unit).

    ``n_attractors`` (from ``diagram --basins``) and every observable
    (:data:`~wetgranular.model.attractors.OBSERVABLE_UNITS`, from ``diagram --observables``)
    that is a variable of ``ds`` on the (f, Gamma) grid, in that order.
    """
    from ..model.attractors import OBSERVABLE_UNITS

    out = []
    names = [("n_attractors", "1")] + [(n, u) for n, (u, _) in OBSERVABLE_UNITS.items()]
    for name, unit in names:
        if name in ds.data_vars and ds[name].dims == ("f", "gamma"):
            label = "attractors" if name == "n_attractors" else name.replace("_", " ")
            out.append((name, label, "" if unit == "1" else unit))
    return out


def overlay_data(ds, params) -> dict[str, dict[str, Any]]:
    """Lines over the diagram: the model's lid line, the analytic lid line and band edges.

    The model's lid line here is, per frequency, the lowest Gamma of the grid whose orbit
    touches the lid (cell resolution; the exported figures refine it by bisection as
    ``wetgranular diagram --plot`` does).

    Returns
    -------
    dict
        ``lid_model``, ``lid_analytic`` (``x``, ``y`` arrays), ``edges`` (``xs``, ``ys``
        lists of the class I band edges, one segment each).
    """
    from ..model.theory import class1_band_edge, lid_gamma

    f = np.asarray(ds["f"].values, dtype=float)
    g = np.asarray(ds["gamma"].values, dtype=float)
    state = np.asarray(ds["state"].values)
    lid = np.asarray(ds["lid_contact"].values).astype(bool) & (state > 0)
    has = lid.any(axis=1)
    first = np.where(has, lid.argmax(axis=1), 0)
    lid_y = np.where(has, g[first], np.nan)
    derived = json.loads(ds.attrs.get("derived", "{}")) if params is None else params.derived()
    n, L = derived.get("n"), derived.get("L")
    gravity = params.gravity if params is not None else 9.81
    out: dict[str, dict[str, Any]] = {
        "lid_model": {"x": f, "y": lid_y},
        "lid_analytic": {"x": np.array([]), "y": np.array([])},
        "edges": {"xs": [], "ys": []},
    }
    if n is not None and L is not None:
        ff = np.linspace(f[0], f[-1], 200)
        out["lid_analytic"] = {"x": ff, "y": np.asarray(lid_gamma(ff, L, n, gravity))}
        xs, ys = [], []
        T = 1
        while T < 200:
            edge = float(class1_band_edge(T, n))
            if edge > g[-1]:
                break
            xs.append([float(f[0]), float(f[-1])])
            ys.append([edge, edge])
            T += 1
        out["edges"] = {"xs": xs, "ys": ys}
    return out


def trajectory_data(traj) -> dict[str, dict[str, Any]]:
    """Column data of the trajectory panel (positions in mm against time in periods).

    Returns
    -------
    dict
        ``lines`` (``t``, ``z``, ``bottom``, ``lid``), ``impacts`` (``t``, ``z``, ``wall``),
        ``sticks`` (``left``, ``right``, ``wall``, ``colour``).
    """
    mm = 1e3
    f = traj.f
    imp = [e for e in traj.events if e.kind in ("impact_bottom", "impact_lid")]
    sticks = traj.stick_intervals()
    return {
        "lines": {
            "t": traj.periods,
            "z": traj.z * mm,
            "bottom": traj.bottom * mm,
            "lid": traj.lid * mm,
        },
        "impacts": {
            "t": np.array([e.time * f for e in imp]),
            "z": np.array([e.position * mm for e in imp]),
            "wall": [e.kind.split("_")[1] for e in imp],
            "colour": [
                IMPACT_COLOURS[0] if e.kind == "impact_bottom" else IMPACT_COLOURS[1] for e in imp
            ],
        },
        "sticks": {
            "left": np.array([a * f for _, a, _ in sticks]),
            "right": np.array([b * f for _, _, b in sticks]),
            "wall": [w for w, _, _ in sticks],
            "colour": ["#ff7f0e" if w == "bottom" else "#2ca02c" for w, _, _ in sticks],
        },
    }


#: Colours of bottom and lid impacts (those of the trajectory panel).
IMPACT_COLOURS = ("#d62728", "#9467bd")


def strip_data(bif) -> dict[str, Any]:
    """Column data of the bifurcation strip: one row per recorded impact.

    Parameters
    ----------
    bif : wetgranular.model.attractors.Bifurcation
        A Gamma sweep (:func:`wetgranular.bifurcation`).

    Returns
    -------
    dict
        ``gamma``, ``phase`` (impact phase modulo the drive period, rad), ``wall``
        (``bottom``/``lid``), ``colour``; impacts that were not found (NaN) are left out.
    """
    ph = np.asarray(bif.phase, dtype=float)
    wall = np.asarray(bif.wall)
    ok = np.isfinite(ph) & (wall >= 0)
    rows, _ = np.nonzero(ok)
    w = wall[ok]
    return {
        "gamma": np.asarray(bif.values, dtype=float)[rows],
        "phase": ph[ok],
        "wall": np.where(w == 1, "lid", "bottom"),
        "colour": np.where(w == 1, IMPACT_COLOURS[1], IMPACT_COLOURS[0]),
    }


def _hex(c) -> str:
    r, g, b = (int(round(255 * v)) for v in c)
    return f"#{r:02x}{g:02x}{b:02x}"


def legend_html(entries: list[LegendEntry], onsets: list[dict] | None = None) -> str:
    """HTML legend of the diagram colours (one swatch or two per entry) and observed states."""
    rows = []
    for e in entries:
        sw = "".join(
            f'<span style="display:inline-block;width:14px;height:12px;background:{_hex(c)};'
            'border:1px solid #999;margin-right:1px"></span>'
            for c in e.colours
        )
        rows.append(
            f'<div style="white-space:nowrap;line-height:16px">'
            f'<span style="display:inline-block;width:32px">{sw}</span> {_esc(e.label)}</div>'
        )
    head = '<div style="font-weight:bold">periodicity</div><div>(pale: no sticking)</div>'
    if onsets:
        rows.append('<div style="font-weight:bold;margin-top:6px">observed onsets</div>')
        for o in onsets:
            dot = (
                f'<span style="display:inline-block;width:10px;height:10px;border-radius:5px;'
                f'background:{o["colour"]};border:1px solid #000"></span>'
            )
            rows.append(
                f'<div style="white-space:nowrap;line-height:16px">'
                f'<span style="display:inline-block;width:32px">{dot}</span> '
                f"{_esc(str(o['state']))}</div>"
            )
    return '<div class="wg-legend" style="font-size:12px">' + head + "".join(rows) + "</div>"


def _esc(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _fmt(v: Any, spec: str = "") -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        if not math.isfinite(v):
            return "-"
        return format(v, spec or ".6g")
    return _esc(str(v))


def point_html(point) -> str:
    """HTML of the clicked point's result (the fields ``wetgranular point`` prints)."""
    if point is None:
        return '<div class="wg-point">Click a cell of the diagram to see its orbit.</div>'
    r = point.result
    d = r.to_dict()
    rows = [
        ("f", f"{point.f:.6g} Hz"),
        ("Gamma", f"{point.gamma:.6g}"),
        ("Gamma~", _fmt(d["gamma_tilde"], ".4g")),
        ("state", _fmt(d["state"])),
        ("stick period", _fmt(d["stick_period"])),
        ("attractor period", _fmt(d["attractor_period"])),
        ("class", _fmt(r.orbit_class)),
        ("Lyapunov exponent", _fmt(d["lyapunov"], ".4g")),
        ("n", _fmt(d["n"], ".4g")),
        ("computed in", f"{point.seconds * 1e3:.0f} ms"),
    ]
    if d.get("reason"):
        rows.insert(6, ("reason", _fmt(d["reason"])))
    body = "".join(
        f'<tr><td style="padding-right:8px">{k}</td><td class="wg-{k.replace(" ", "-")}">'
        f"{v}</td></tr>"
        for k, v in rows
    )
    return f'<div class="wg-point"><table style="font-size:13px">{body}</table></div>'


_STATE_JS = """
const names = ["no detachment", "sticking", "periodic", "chaotic", "unresolved"];
return names[value] ?? "-";
"""
_PERIOD_JS = "return value > 0 ? String(value) : '-';"
_CLASS_JS = "return value == 1 ? 'I' : (value == 2 ? 'II' : '-');"
_LYAP_JS = "return Number.isFinite(value) ? value.toPrecision(4) : '-';"
_COUNT_JS = "return value > 0 ? String(value) : '-';"


def hover_tooltips(data: dict) -> tuple[list[tuple[str, str]], dict[str, Any]]:
    """Tooltips and formatters of the diagram hover for the columns of ``data``.

    The plain diagram's fields always; the number of attractors and the observables (with
    their SI units, ``-`` where not defined) when ``data`` has their columns.
    """
    from bokeh.models import CustomJSHover

    from ..model.attractors import OBSERVABLE_UNITS

    tips = [
        ("f", "$x{0.00} Hz"),
        ("Γ", "$y{0.000}"),
        ("Γ~", "@gt{0.000}"),
        ("state", "@state{custom}"),
        ("stick period", "@stick{custom}"),
        ("attractor period", "@period{custom}"),
        ("class", "@cls{custom}"),
        ("Lyapunov", "@lyap{custom}"),
    ]
    fmt = {
        "@state": CustomJSHover(code=_STATE_JS),
        "@stick": CustomJSHover(code=_PERIOD_JS),
        "@period": CustomJSHover(code=_PERIOD_JS),
        "@cls": CustomJSHover(code=_CLASS_JS),
        "@lyap": CustomJSHover(code=_LYAP_JS),
    }
    if "n_attractors" in data:
        tips.append(("attractors", "@n_attractors{custom}"))
        fmt["@n_attractors"] = CustomJSHover(code=_COUNT_JS)
    for name, (unit, _) in OBSERVABLE_UNITS.items():
        if name in data:
            label = name.replace("_", " ") + (f" [{unit}]" if unit != "1" else "")
            tips.append((label, f"@{name}{{custom}}"))
            fmt[f"@{name}"] = CustomJSHover(code=_LYAP_JS)
    return tips, fmt


def make_diagram_figure(data: dict, overlays: dict, *, width: int = 760, height: int = 550):
    """The Bokeh diagram figure and its data sources (names used by the page and tests).

    Returns
    -------
    fig : bokeh.plotting.figure
        Named ``diagram``; tools pan, wheel zoom, box zoom, reset, hover (image), tap.
    sources : dict
        ``image``, ``lid_model``, ``lid_analytic``, ``edges``, ``onsets``, ``marker``.
    """
    from bokeh.models import (
        ColumnDataSource,
        HoverTool,
        Legend,
        LegendItem,
        TapTool,
        Whisker,
    )
    from bokeh.plotting import figure

    src = {
        "image": ColumnDataSource(data, name="diagram_image"),
        "lid_model": ColumnDataSource(overlays["lid_model"], name="lid_model"),
        "lid_analytic": ColumnDataSource(overlays["lid_analytic"], name="lid_analytic"),
        "edges": ColumnDataSource(overlays["edges"], name="band_edges"),
        "onsets": ColumnDataSource(
            {"f": [], "gamma": [], "lo": [], "hi": [], "state": [], "colour": []},
            name="onsets",
        ),
        "marker": ColumnDataSource({"f": [], "gamma": []}, name="marker"),
    }
    fig = figure(
        name="diagram",
        width=width,
        height=height,
        tools="pan,wheel_zoom,box_zoom,reset",
        active_scroll="wheel_zoom",
        x_axis_label="frequency f (Hz)",
        y_axis_label="peak acceleration Γ",
        x_range=(data["x"][0], data["x"][0] + data["dw"][0]),
        y_range=(data["y"][0], data["y"][0] + data["dh"][0]),
        output_backend="canvas",
    )
    img = fig.image_rgba(image="image", x="x", y="y", dw="dw", dh="dh", source=src["image"])
    tips, fmt = hover_tooltips(data)
    hover = HoverTool(renderers=[img], tooltips=tips, formatters=fmt, name="diagram_hover")
    fig.add_tools(hover, TapTool(renderers=[img]))
    edges = fig.multi_line(
        xs="xs", ys="ys", source=src["edges"], line_color="black", line_dash="dotted"
    )
    lid_a = fig.line("x", "y", source=src["lid_analytic"], line_color="black", line_dash="dashed")
    lid_o = fig.line("x", "y", source=src["lid_model"], line_color="black", line_width=3.5)
    lid_m = fig.line("x", "y", source=src["lid_model"], line_color="white", line_width=1.5)
    ons = fig.scatter(
        "f",
        "gamma",
        source=src["onsets"],
        marker="circle",
        size=7,
        fill_color="colour",
        line_color="black",
    )
    fig.add_layout(
        Whisker(source=src["onsets"], base="f", lower="lo", upper="hi", line_color="black")
    )
    mark = fig.scatter(
        "f", "gamma", source=src["marker"], marker="x", size=14, line_color="black", line_width=3
    )
    legend = Legend(
        items=[
            LegendItem(label="class I edges (analytic)", renderers=[edges]),
            LegendItem(label="lid line (analytic)", renderers=[lid_a]),
            LegendItem(label="lid line (model, grid)", renderers=[lid_o, lid_m]),
            LegendItem(label="observed onsets", renderers=[ons]),
            LegendItem(label="clicked cell", renderers=[mark]),
        ],
        orientation="horizontal",
        label_text_font_size="8pt",
        spacing=8,
        padding=2,
        margin=2,
    )
    fig.add_layout(legend, "below")
    fig.toolbar.logo = None
    return fig, src


def make_trajectory_figure(*, width: int = 560, height: int = 300):
    """The Bokeh trajectory figure (named ``trajectory``) and its data sources."""
    from bokeh.models import ColumnDataSource
    from bokeh.plotting import figure

    src = {
        "lines": ColumnDataSource({"t": [], "z": [], "bottom": [], "lid": []}, name="traj_lines"),
        "impacts": ColumnDataSource({"t": [], "z": [], "wall": [], "colour": []}, name="impacts"),
        "sticks": ColumnDataSource(
            {"left": [], "right": [], "wall": [], "colour": []}, name="sticks"
        ),
    }
    fig = figure(
        name="trajectory",
        width=width,
        height=height,
        tools="pan,wheel_zoom,box_zoom,reset",
        x_axis_label="time t f (periods)",
        y_axis_label="position z (mm)",
        title="click a cell of the diagram",
    )
    fig.quad(
        left="left",
        right="right",
        bottom=-1e3,
        top=1e3,
        source=src["sticks"],
        fill_color="colour",
        fill_alpha=0.3,
        line_alpha=0,
        legend_label="stuck on a wall",
    )
    lines = src["lines"]
    r_lid = fig.line("t", "lid", source=lines, color="#737373", line_width=2, legend_label="lid")
    r_bot = fig.line(
        "t", "bottom", source=lines, color="black", line_width=2, legend_label="bottom"
    )
    r_z = fig.line("t", "z", source=lines, color="#1f77b4", line_width=1.5, legend_label="layer")
    fig.y_range.renderers = [r_lid, r_bot, r_z]
    fig.x_range.renderers = [r_z]
    fig.scatter(
        "t", "z", source=src["impacts"], marker="triangle", size=7, fill_color="colour",
        line_color="colour", legend_label="impacts",
    )  # fmt: skip
    # below the plot, never on the curves
    legend = fig.legend[0]
    legend.orientation = "horizontal"
    legend.label_text_font_size = "8pt"
    legend.spacing = 8
    legend.padding = 2
    legend.margin = 2
    fig.center.remove(legend)
    fig.add_layout(legend, "below")
    fig.toolbar.logo = None
    return fig, src


def make_strip_figure(*, width: int = 330, height: int = 300):
    """The bifurcation strip (named ``strip``): impact phases against Gamma at the clicked f.

    Returns
    -------
    fig : bokeh.plotting.figure
    sources : dict
        ``points`` (named ``strip_points``: ``gamma``, ``phase``, ``wall``, ``colour``) and
        ``cursor``, the :class:`~bokeh.models.Span` at the clicked Gamma.
    """
    from bokeh.models import ColumnDataSource, HoverTool, Span
    from bokeh.plotting import figure

    src = ColumnDataSource(
        {"gamma": [], "phase": [], "wall": [], "colour": []}, name="strip_points"
    )
    fig = figure(
        name="strip",
        width=width,
        height=height,
        tools="pan,wheel_zoom,box_zoom,reset",
        x_axis_label="peak acceleration Γ",
        y_axis_label="impact phase ωt mod T (rad)",
        title="impacts against Γ at the clicked f",
        output_backend="canvas",
    )
    pts = fig.scatter(
        "gamma", "phase", source=src, size=2.5, fill_color="colour", line_color="colour"
    )
    cursor = Span(dimension="height", location=float("nan"), line_color="black", line_width=1)
    cursor.name = "strip_cursor"
    fig.add_layout(cursor)
    fig.add_tools(
        HoverTool(renderers=[pts], tooltips=[("Γ", "@gamma{0.000}"), ("phase", "@phase{0.000}"),
                                             ("wall", "@wall")])
    )  # fmt: skip
    fig.toolbar.logo = None
    return fig, {"points": src, "cursor": cursor}
