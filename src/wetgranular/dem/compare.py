"""Model against DEM at many (f, Gamma) points: the agreement table and a figure per point.

Points come from a CSV file (columns ``f``, ``gamma``) or from :func:`auto_points`, which
places them inside class I bands and class II regions of the model's diagram, away from their
edges (the middle of each region's widest Gamma interval, from
:func:`wetgranular.sweep.regions.boundaries` on a :func:`wetgranular.diagram` grid).  Each point
is an independent DEM run in its own folder (``points/f60.00_g17.000``), reused when finished,
so a killed comparison resumes point by point; with ``scheduler`` the points are tasks on the
Dask backend of the sweeps.

Examples
--------
>>> from wetgranular.dem.compare import wrap_phase
>>> round(wrap_phase(6.0), 4)
-0.2832
"""

from __future__ import annotations

import csv
import io
import logging
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError, parse_number
from ..model.params import Params
from ..sweep.runner import MemoryStore, Task, run
from .config import DemConfig

__all__ = [
    "auto_points",
    "check_auto_count",
    "read_points",
    "compare",
    "model_summary",
    "wrap_phase",
    "with_restitution",
    "with_cohesion",
    "table_markdown",
    "TABLE_COLUMNS",
    "PHASE_KINDS",
]

log = logging.getLogger(__name__)
TWO_PI = 2.0 * math.pi
PHASE_KINDS = ("depart_bottom", "flight_bottom", "impact_bottom", "impact_lid")
#: The labels of an orbit in a row, after ``model_``, ``dem_`` or ``model_neff_``: the keys of
#: the model's results (:class:`wetgranular.model.point.PointResult`).
LABELS = ("state", "stick_period", "attractor_period", "orbit_class")
#: Old names of labels (kept beside the new ones for one release): ``period`` is
#: ``attractor_period``, ``class`` is ``orbit_class``.
OLD_LABELS = {"period": "attractor_period", "class": "orbit_class"}
TABLE_COLUMNS = (
    ["f", "gamma", "gamma_tilde"]
    + [f"model_{k}" for k in LABELS]
    + [f"dem_{k}" for k in LABELS]
    + ["dem_periods_seen", "dem_period_confidence", "dem_period_share"]
    + ["period_agrees", "class_agrees"]
    + [f"{w}_{k}" for k in PHASE_KINDS for w in ("model", "dem", "diff")]
    + ["height_spread_d", "patch_spread_d", "beads", "cycles", "wall_seconds"]
    + ["n_eff"]
    + [f"model_neff_{k}" for k in LABELS]
    + ["e_eff_bottom", "e_eff_lid"]
    + [f"model_neff_e_{k}" for k in LABELS]
    + [f"{w}_{old}" for w in ("model", "dem", "model_neff") for old in OLD_LABELS]
)


def wrap_phase(x: float) -> float:
    """Phase difference wrapped to (-pi, pi] (rad)."""
    return float((x + math.pi) % TWO_PI - math.pi) if x == x else x


def read_points(path: Any) -> list[tuple[float, float]]:
    """(f, Gamma) points from a CSV file with columns ``f`` (Hz) and ``gamma``."""
    from ..base.io import check_input

    p = check_input(path, "points")  # a folder or a FIFO is named as such
    try:
        text = p.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(
            f"points={str(p)!r} is not allowed: not UTF-8 text (byte {exc.object[exc.start]:#x} "
            f"at offset {exc.start})"
        ) from None
    except OSError as exc:
        raise InputError(
            f"points={str(p)!r} is not allowed: cannot read it ({exc.strerror})"
        ) from None
    reader = csv.DictReader(io.StringIO(text))
    cols = [c.strip() for c in (reader.fieldnames or [])]
    if "f" not in cols or "gamma" not in cols:
        raise InputError(f"points={str(p)!r} is not allowed: it needs the columns f and gamma")
    out = []
    for i, row in enumerate(reader, start=2):
        row = {k.strip(): (v or "").strip() for k, v in row.items() if k}
        where = f"{p.name} line {i}: "
        f = parse_number(where, "f", row["f"], low=0.0, low_open=True)
        g = parse_number(where, "gamma", row["gamma"], low=0.0, low_open=True)
        out.append((f, g))
    if not out:
        raise InputError(f"points={str(p)!r} is not allowed: it holds no points")
    return out


def check_auto_count(count: Any) -> int:
    """The number of :func:`auto_points`, checked (an integer >= 1).

    Raises
    ------
    InputError
        Naming ``auto`` when ``count`` is not an integer >= 1.
    """
    try:
        ok = int(count) == count and count >= 1
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise InputError(f"auto={count!r} is not allowed: an integer >= 1")
    return int(count)


def auto_points(
    params: Params,
    count: int,
    *,
    f_range: tuple[float, float] = (25.0, 110.0),
    gamma_max: float = 25.0,
    min_spacing: float = 15.0,
) -> list[tuple[float, float, str]]:
    """Points inside class I bands and class II regions of the model's diagram.

    Parameters
    ----------
    params : Params
    count : int
        Number of points (>= 1).
    f_range : (float, float)
        Frequencies considered (Hz).
    gamma_max : float
        Largest Gamma considered.
    min_spacing : float
        Minimal frequency distance (Hz) of two points of the same region.

    Returns
    -------
    list of (f, gamma, label)
        ``label`` names the region, e.g. ``"I-3 sticking"``; regions alternate between
        class I and class II, the widest first, each point in the middle of the region's
        Gamma interval at a frequency where that interval is widest.
    """
    from ..sweep.diagram import diagram
    from ..sweep.regions import boundaries

    check_auto_count(count)
    f_lo, f_hi = f_range
    fa = np.arange(f_lo, f_hi + 1e-9, 2.5)
    ga = np.arange(0.0, gamma_max + 1e-9, 0.25)
    ds = diagram(params, fa, ga, progress=False)
    b = boundaries(ds, params=params, tol=0.02)
    per_region = []
    for reg in b.regions:
        if reg.periodicity < 1:
            continue
        edges = sorted(reg.edges, key=lambda e: e.gamma_high - e.gamma_low, reverse=True)
        picks: list[tuple[float, float, float]] = []
        for e in edges:
            width = e.gamma_high - e.gamma_low
            if width < 0.6:
                break
            if all(abs(e.f - p[0]) >= min_spacing for p in picks):
                picks.append((e.f, 0.5 * (e.gamma_low + e.gamma_high), width))
            if len(picks) >= 3:
                break
        if picks:
            label = f"{reg.orbit_class}-{reg.periodicity} " + (
                "sticking" if reg.sticking else "periodic"
            )
            per_region.append((reg.orbit_class, picks[0][2], label, picks))
    by_cls = {
        c: sorted((r for r in per_region if r[0] == c), key=lambda r: -r[1]) for c in ("I", "II")
    }
    order = []
    for k in range(max(len(by_cls["I"]), len(by_cls["II"]))):
        order += [lst[k] for lst in (by_cls["I"], by_cls["II"]) if k < len(lst)]
    out: list[tuple[float, float, str]] = []
    rnd = 0
    while len(out) < count and any(len(r[3]) > rnd for r in order):
        for r in order:
            if len(r[3]) > rnd and len(out) < count:
                f, g, _ = r[3][rnd]
                out.append((float(f), round(float(g), 3), r[2]))
        rnd += 1
    if not out:
        raise InputError("auto is not allowed: the model's diagram has no region wide enough")
    return out


def model_summary(params: Params, f: float, gamma: float, cycles: float) -> dict[str, Any]:
    """The model at a point: its labels (:data:`LABELS`) and steady event phases (rad)."""
    from ..model.point import periodicity, trajectory
    from .analysis import model_events, phase_stats

    res = periodicity(params, f, gamma)
    period = res.attractor_period
    out: dict[str, Any] = {
        "state": res.state,
        "stick_period": res.stick_period,
        "attractor_period": period,
        "orbit_class": res.orbit_class,
        "gamma_tilde": res.gamma_tilde,
    }
    n_cyc = max(float(cycles), 3.0 * (period or 1) + 2.0)
    if res.state != "no_detachment":
        tr = trajectory(params, f, gamma, n_cyc)
        ev = model_events(tr)
        start = n_cyc / 3.0
        for kind in PHASE_KINDS:
            times = np.array([t for k, t in ev if k == kind and t * f >= start])
            out[kind] = phase_stats(times, f)[0]
    else:
        for kind in PHASE_KINDS:
            out[kind] = None
    return out


def _task(
    params_dict: dict, f: float, g: float, folder: str, cfg: dict, timeout: float | None = None
) -> dict:
    """One point (picklable for Dask): run the DEM and return its summary."""
    from .run import run_point

    params = Params.create(**{k: v for k, v in params_dict.items() if v is not None})
    res = run_point(params, f, g, folder, config=DemConfig(**cfg), timeout=timeout)
    return res.summary()


def with_cohesion(params: Params, n_eff: float) -> Params:
    """The parameter set whose cohesion number is ``n_eff`` (N_c scaled via eta_2D).

    F_b = pi N_c sigma d cos(theta) and N_c = 4 eta_2D R^2 / d^2, so scaling eta_2D by
    n_eff / n gives n_eff and leaves everything else as it is.
    """
    if not (n_eff > 0 and math.isfinite(n_eff)):
        raise InputError(f"n_eff={n_eff!r} is not allowed: a cohesion number > 0")
    eta = params.packing_fraction_2d * n_eff / params.n
    if eta >= 1.0:
        raise InputError(f"n_eff={n_eff!r} is not allowed: it needs eta_2D = {eta:.3g} >= 1")
    return params.replace(packing_fraction_2d=eta)


def with_restitution(params: Params, e_bottom: float, e_lid: float | None = None) -> Params:
    """The parameter set with the impact restitution ``e_bottom`` (and ``e_lid`` at the lid).

    Needs the model's restitution parameters (``restitution``, ``restitution_lid``: the
    impact law of issue 29); a model without them is refused with one line, so the
    comparison "model with n_eff and e_eff" runs as soon as the model has them.

    Raises
    ------
    InputError
        Naming ``e_eff`` for a value outside [0, 1] or a model without restitution.
    """
    from ..model.params import PARAM_NAMES

    for e in (e_bottom, e_lid):
        if e is not None and not (0.0 <= e <= 1.0 and math.isfinite(e)):
            raise InputError(f"e_eff={e!r} is not allowed: a restitution in [0, 1]")
    if "restitution" not in PARAM_NAMES:
        raise InputError(
            f"e_eff={e_bottom!r} is not allowed: this model has no impact restitution "
            "(the model's --restitution of issue 29 is not installed)"
        )
    kw: dict[str, Any] = {"restitution": float(e_bottom)}
    if e_lid is not None:
        kw["restitution_lid"] = float(e_lid)
    return params.replace(**kw)


def _labels(prefix: str, d: dict) -> dict[str, Any]:
    """The row's label columns of one side (model, DEM, model at n_eff), old names too."""
    out = {f"{prefix}_{k}": d[k] for k in LABELS}
    for old, new in OLD_LABELS.items():
        out[f"{prefix}_{old}"] = out[f"{prefix}_{new}"]  # old name: removed next release
    return out


def summary_row(
    params: Params,
    f: float,
    g: float,
    dem: dict,
    cycles: float,
    n_eff: float | None = None,
    e_eff: tuple[float, float | None] | None = None,
) -> dict[str, Any]:
    """One comparison row: the model's and the DEM's labels, phases and spreads.

    Columns :data:`TABLE_COLUMNS`: for each side (``model_``, ``dem_``, ``model_neff_``)
    the labels :data:`LABELS` under the model's names and, for one release, under the old
    names ``*_period`` (= ``*_attractor_period``) and ``*_class`` (= ``*_orbit_class``).
    ``period_agrees`` compares the attractor periods (the stick periods of sticking orbits);
    ``dem_periods_seen``, ``dem_period_confidence`` and ``dem_period_share`` say how well the
    run showed the DEM's period (:func:`wetgranular.dem.analysis.period_evidence`; the
    model's period is a recurrence of its impact map, exact to its ``recurrence_tol``).
    """
    mod = model_summary(params, f, g, cycles)
    row: dict[str, Any] = {
        "f": f,
        "gamma": g,
        "gamma_tilde": mod["gamma_tilde"],
        **_labels("model", mod),
        **_labels("dem", dem),
        "dem_periods_seen": dem.get("periods_seen"),
        "dem_period_confidence": dem.get("period_confidence"),
        "dem_period_share": dem.get("period_share"),
        "period_agrees": mod["attractor_period"] is not None
        and mod["attractor_period"] == dem["attractor_period"],
        "class_agrees": mod["orbit_class"] == dem["orbit_class"],
    }
    for kind in PHASE_KINDS:
        a, b = mod.get(kind), dem["phases"].get(kind)
        row[f"model_{kind}"] = a
        row[f"dem_{kind}"] = b
        row[f"diff_{kind}"] = wrap_phase(b - a) if a is not None and b is not None else None
    d = params.bead_diameter
    row["height_spread_d"] = dem["height_spread"] / d
    row["patch_spread_d"] = dem["patch_spread"] / d
    row["beads"] = dem["beads"]
    row["cycles"] = dem["cycles"]
    row["wall_seconds"] = dem["wall_seconds"]
    row["n_eff"] = n_eff
    if n_eff is not None:
        eff = model_summary(with_cohesion(params, n_eff), f, g, cycles)
        row.update(_labels("model_neff", eff))
    if e_eff is not None:
        row["e_eff_bottom"], row["e_eff_lid"] = e_eff
        base = with_cohesion(params, n_eff) if n_eff is not None else params
        eff = model_summary(with_restitution(base, *e_eff), f, g, cycles)
        row.update(_labels("model_neff_e", eff))
    return row


def _fmt(x: Any) -> str:
    if x is None:
        return ""
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        return f"{x:.4g}"
    return str(x)


def _period_text(r: dict[str, Any]) -> str:
    """The DEM's period of a row with its evidence (rows without it: the bare period)."""
    from .analysis import describe_period

    conf = r.get("dem_period_confidence")
    if conf is None:
        return _fmt(r.get("dem_attractor_period"))
    return describe_period(
        r.get("dem_attractor_period"), int(r.get("dem_periods_seen") or 0), conf
    )


def table_markdown(rows: list[dict[str, Any]]) -> str:
    """The agreement table as Markdown (phases in rad)."""
    cols = [
        ("f", "f (Hz)"),
        ("gamma", "Gamma"),
        ("model_state", "model"),
        ("model_attractor_period", "T model"),
        ("model_orbit_class", "class model"),
        ("dem_state", "DEM"),
        ("dem_period_text", "T DEM (seen, confidence)"),
        ("dem_orbit_class", "class DEM"),
        ("diff_depart_bottom", "d phase depart"),
        ("diff_impact_bottom", "d phase impact"),
        ("diff_impact_lid", "d phase lid"),
        ("height_spread_d", "spread/d"),
        ("patch_spread_d", "patches/d"),
    ]
    rows = [{**r, "dem_period_text": _period_text(r)} for r in rows]
    lines = ["| " + " | ".join(c[1] for c in cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        lines.append("| " + " | ".join(_fmt(r.get(c[0])) for c in cols) + " |")
    if rows and rows[0].get("n_eff") is not None:
        cols[5:5] = [
            ("model_neff_attractor_period", "T model(n_eff)"),
            ("model_neff_orbit_class", "class(n_eff)"),
        ]
        lines = ["| " + " | ".join(c[1] for c in cols) + " |", "|" + "---|" * len(cols)]
        lines += ["| " + " | ".join(_fmt(r.get(c[0])) for c in cols) + " |" for r in rows]
    if rows and rows[0].get("e_eff_bottom") is not None:
        at = 7 if rows[0].get("n_eff") is not None else 5
        cols[at:at] = [
            ("model_neff_e_attractor_period", "T model(n_eff, e_eff)"),
            ("model_neff_e_orbit_class", "class(n_eff, e_eff)"),
        ]
        lines = ["| " + " | ".join(c[1] for c in cols) + " |", "|" + "---|" * len(cols)]
        lines += ["| " + " | ".join(_fmt(r.get(c[0])) for c in cols) + " |" for r in rows]
    agree_p = sum(bool(r["period_agrees"]) for r in rows)
    agree_c = sum(bool(r["class_agrees"]) for r in rows)
    lines.append("")
    lines.append(f"period agrees at {agree_p}/{len(rows)} points, class at {agree_c}/{len(rows)}")
    confs = [r.get("dem_period_confidence") for r in rows]
    if any(c is not None for c in confs):
        lines.append(
            "DEM periods: "
            + ", ".join(
                f"{sum(c == k for c in confs)} {k.replace('_', ' ')}"
                for k in ("high", "low", "too_short")
            )
            + " (too short: fewer than 3 orbits seen; high: >= 5, 90 % within 0.25 cycle)"
        )
    if rows and rows[0].get("n_eff") is not None:
        ap = sum(r["model_neff_attractor_period"] == r["dem_attractor_period"] for r in rows)
        ac = sum(r["model_neff_orbit_class"] == r["dem_orbit_class"] for r in rows)
        lines.append(
            f"with the measured n_eff = {rows[0]['n_eff']:.3g}: period agrees at "
            f"{ap}/{len(rows)}, class at {ac}/{len(rows)}"
        )
    if rows and rows[0].get("e_eff_bottom") is not None:
        ap = sum(r["model_neff_e_attractor_period"] == r["dem_attractor_period"] for r in rows)
        ac = sum(r["model_neff_e_orbit_class"] == r["dem_orbit_class"] for r in rows)
        lines.append(
            f"with n_eff and e_eff = {rows[0]['e_eff_bottom']:.3g} (bottom), "
            f"{_fmt(rows[0]['e_eff_lid'])} (lid): period agrees at {ap}/{len(rows)}, "
            f"class at {ac}/{len(rows)}"
        )
    return "\n".join(lines) + "\n"


def compare(
    params: Params,
    points: list[tuple[float, float]],
    out_dir: Any,
    *,
    config: DemConfig | None = None,
    scheduler: Any = None,
    workers: int | None = None,
    figures: bool = True,
    callback: Any = None,
    n_eff: float | None = None,
    e_eff: tuple[float, float | None] | None = None,
    progress: bool | None = None,
    timeout: float | None = None,
) -> list[dict[str, Any]]:
    """Run the DEM at every point and compare with the model.

    Parameters
    ----------
    params : Params
    points : list of (f, gamma)
    out_dir : path
        Folder of the comparison: ``points/<point>/`` (each run), ``table.csv``,
        ``table.md``, ``figures/<point>.png``.
    config : DemConfig, optional
    scheduler : str or distributed.Client, optional
        Run the points as tasks on Dask (``"local"`` or ``tcp://host:port``); default: one
        after the other in this process.
    workers : int, optional
        Worker processes of a ``"local"`` cluster.
    figures : bool
        Write the figure of every point.
    callback : callable, optional
        ``callback(done, total)`` after every point.
    n_eff : float, optional
        The DEM's measured cohesion number (``dem-pulloff``): the table then also shows the
        model with that cohesion (:func:`with_cohesion`).
    e_eff : (float, float or None), optional
        The DEM's measured restitution of the centre of mass at the bottom and the lid
        (``dem measure``): the table then also shows the model with n_eff (if given) and
        that restitution (:func:`with_restitution`; needs the model's impact restitution).
    progress : bool, optional
        Progress over the points (:func:`wetgranular.base.io.progress_bar`).
    timeout : float, optional
        Seconds before a point's Yade run is killed (default
        :func:`wetgranular.dem.run.default_timeout` of ``config``).

    Returns
    -------
    list of dict
        One row per point (columns :data:`TABLE_COLUMNS`).

    Raises
    ------
    InputError
        A bad point, configuration, output folder or scheduler.
    YadeMissing
        Yade is not installed (the message names the Debian package).
    """
    from .run import check_out, check_point, prepare_run, write_run_text
    from .runner import find_yade

    config = config or DemConfig()
    if n_eff is not None:
        with_cohesion(params, n_eff)  # validate before any run
    if e_eff is not None:
        with_restitution(params, *e_eff)
    for f, g in points:  # every point, before the first run
        check_point(params, f, g, config=config)
    check_out(out_dir)
    find_yade()  # a missing Yade fails after the input is checked and before any work
    out = prepare_run(out_dir)  # absolute: the tasks' folders do not depend on a worker's cwd
    (out / "points").mkdir(exist_ok=True)
    folders = [str(out / "points" / f"f{f:.2f}_g{g:.3f}") for f, g in points]
    cfg = config.to_dict()
    pd = params.to_dict()
    if scheduler is not None:
        from ..sweep.distributed import check_scheduler

        check_scheduler(scheduler)

    def on_point(done: int, total: int) -> None:
        log.info("DEM point %d/%d done", done, total)
        if callback is not None:
            callback(done, total)

    # one task per point; a point's folder is its checkpoint (run_point reuses a finished
    # identical run), so a killed comparison resumes point by point
    store = MemoryStore()
    run(
        _task,
        [
            Task(i, (pd, f, g, folder, cfg, timeout))
            for i, ((f, g), folder) in enumerate(zip(points, folders))
        ],
        store,
        scheduler=scheduler,
        workers=workers if scheduler is not None else None,
        retries=0,
        progress=progress,
        desc="dem-compare",
        unit="point",
        callback=on_point,
        name="point",
    )
    summaries = [store.results[i] for i in range(len(points))]
    rows = [
        summary_row(params, f, g, s, config.cycles, n_eff, e_eff)
        for (f, g), s in zip(points, summaries)
    ]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(TABLE_COLUMNS), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in TABLE_COLUMNS})
    write_run_text(out / "table.csv", buf.getvalue())
    write_run_text(out / "table.md", table_markdown(rows))
    if figures:
        (out / "figures").mkdir(exist_ok=True)
        from .analysis import DemTrajectory
        from .figures import point_figure

        for folder, r in zip(folders, rows):
            tr = DemTrajectory.load(Path(folder) / "trajectory.npz")
            point_figure(params, tr, r, Path(out / "figures" / f"{Path(folder).name}.png"))
    return rows
