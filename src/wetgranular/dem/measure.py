"""The layer's effective parameters, measured in DEM over seeds, with error bars.

What the single-particle model assumes and the DEM can measure (issue 29), each over
``seeds`` independent initial clouds (mean and standard error of the seeds' values):

* the **effective cohesion** n_eff: the quasi-static pull-off (:func:`~.run.pull_off`),
  against the model's pi N_c sigma d cos(theta) (sphere-sphere bridges) and the
  sphere-plate value (twice that);
* the **effective restitution** of the layer's centre of mass at the bottom and at the lid:
  per impact, the relative speed after over the relative speed before
  (:func:`impact_restitution`), its mean per run and its spread over the impacts;
* the **rupture delay**: the DEM's departure phase against the model's rupture phase at the
  same cohesion (the seed's n_eff) and at the assumed one;
* **one body?**: the spread of the bead heights (standard deviation minus its rest value) and
  of the lateral patches' centre-of-mass heights at the departures and at the impacts.

Each seed is two runs (a pull-off and a shaken point) in ``<out>/seed<k>/pulloff`` and
``<out>/seed<k>/shake``, reused when finished, so a killed measurement resumes; with
``scheduler`` the runs are tasks on the Dask backend like the points of ``dem compare``.

Examples
--------
>>> import numpy as np
>>> from wetgranular.dem.measure import mean_sem
>>> mean_sem([1.0, 2.0, 3.0])
(2.0, 0.5773502691896258, 3)
"""

from __future__ import annotations

import csv
import io
import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError
from ..model.params import Params
from ..sweep.runner import MemoryStore, Task, run
from .analysis import DemTrajectory, analyse, phase_stats
from .config import DemConfig

__all__ = [
    "QUANTITIES",
    "MeasureResult",
    "check_seeds",
    "collect",
    "event_spreads",
    "impact_restitution",
    "mean_sem",
    "measure",
    "shake_quantities",
]

log = logging.getLogger(__name__)
TWO_PI = 2.0 * math.pi

#: The measured quantities (per seed), their unit and meaning; the table's rows.
QUANTITIES = {
    "n_eff": ("1", "effective cohesion number (pull-off peak over m g)"),
    "pull_at_detach": ("g", "pull at which the layer came free of the bottom"),
    "contacts_ratio": ("1", "bead-bottom contacts at rest over the model's N_c"),
    "e_bottom": ("1", "restitution of the centre of mass at the bottom (mean per run)"),
    "e_bottom_spread": ("1", "standard deviation of e over the run's bottom impacts"),
    "e_lid": ("1", "restitution of the centre of mass at the lid (mean per run)"),
    "e_lid_spread": ("1", "standard deviation of e over the run's lid impacts"),
    "depart_phase": ("rad", "DEM departure phase (circular mean)"),
    "model_depart_phase": ("rad", "model's rupture phase at the assumed n"),
    "model_neff_depart_phase": ("rad", "model's rupture phase at the seed's n_eff"),
    "delay_neff": ("rad", "DEM departure - model rupture at n_eff"),
    "delay_assumed": ("rad", "DEM departure - model rupture at the assumed n"),
    "spread_depart_d": ("d", "bead-height spread over rest at departures"),
    "spread_impact_d": ("d", "bead-height spread over rest at bottom impacts"),
    "patches_depart_d": ("d", "patch centre-of-mass spread at departures"),
    "patches_impact_d": ("d", "patch centre-of-mass spread at bottom impacts"),
}


def mean_sem(values: Any) -> tuple[float | None, float | None, int]:
    """Mean, standard error of the mean (sample std / sqrt(k)) and count of the finite values.

    One value: its standard error is None (no spread to estimate); none: (None, None, 0).
    """
    x = np.asarray([v for v in values if v is not None], dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return None, None, 0
    if x.size == 1:
        return float(x[0]), None, 1
    return float(x.mean()), float(x.std(ddof=1) / math.sqrt(x.size)), int(x.size)


def _wall_velocity(tr: DemTrajectory) -> np.ndarray:
    """Velocity of the walls (m/s; bottom and lid move together) from their positions."""
    return np.gradient(tr.bottom, tr.t)


def impact_restitution(
    tr: DemTrajectory,
    wall: str,
    *,
    events: list | None = None,
    start: float = 0.0,
    window: float = 1.0,
    free: float = 0.2,
    min_impulse: float = 0.5,
) -> np.ndarray:
    """Restitution of the layer's centre of mass at each impact on ``wall``.

    e = (relative speed away from the wall when the compressive pulse ends) / (relative
    speed towards it at the last sample before the impact), relative to the moving wall.
    The pulse ends at the first sample after the impact where the wall's force is below
    ``free`` m g (compression gone: the layer bounced off, or it rested and the drive pulls
    it away, with a speed near zero: e ~ 0, the model's completely inelastic impact); a
    pulse longer than ``window`` cycles counts as stuck (e = 0).  A pulse whose impulse is
    below ``min_impulse`` x m x (approach speed) is a few beads touching, not the layer
    landing, and is left out (the layer's own landing follows as an impact of its own).

    Parameters
    ----------
    tr : DemTrajectory
    wall : {'bottom', 'lid'}
    events : list of (kind, time s), optional
        From :func:`~.analysis.detect_events` (default: detected here).
    start : float
        Only impacts at or after this drive cycle.
    window : float
        Longest compressive pulse (cycles) before the impact counts as stuck.
    free : float
        Force threshold (in m g) of the pulse's end.
    min_impulse : float
        Smallest impulse of the pulse, in units of the approaching layer's momentum.

    Returns
    -------
    ndarray
        e of every impact of the layer in time order.
    """
    from .analysis import detect_events

    if wall not in ("bottom", "lid"):
        raise InputError(f"wall={wall!r} is not allowed: 'bottom' or 'lid'")
    if events is None:
        events = detect_events(tr)
    f = tr.f
    mass = float(tr.meta["mass"])
    mg = mass * float(tr.meta.get("gravity", 9.81))
    force = getattr(tr, f"force_{wall}")
    F = force / mg
    v_rel = tr.com_v - _wall_velocity(tr)
    toward = -1.0 if wall == "bottom" else 1.0  # sign of v_rel when approaching the wall
    dt = np.gradient(tr.t)
    out = []
    for kind, t in events:
        if kind != f"impact_{wall}" or t * f < start:
            continue
        i = int(np.searchsorted(tr.t, t))
        if i < 1 or i >= tr.t.size:
            continue
        approach = toward * v_rel[i - 1]
        if approach <= 0.0:
            continue
        j_end = min(int(np.searchsorted(tr.t, t + window / f)), tr.t.size)
        after = np.nonzero(F[i:j_end] < free)[0]
        k = i + int(after[0]) if after.size else j_end
        impulse = float(np.sum(np.clip(force[i:k], 0.0, None) * dt[i:k]))
        if impulse < min_impulse * mass * approach:
            continue  # a few beads, not the layer
        if after.size == 0:
            out.append(0.0)  # still pressed on the wall after `window`: stuck
            continue
        out.append(max(0.0, -toward * v_rel[k]) / approach)
    return np.asarray(out, dtype=float)


def event_spreads(
    tr: DemTrajectory, kind: str, *, events: list | None = None, start: float = 0.0
) -> tuple[float | None, float | None]:
    """Mean bead-height spread over rest and mean patch spread (m) at the events ``kind``.

    The bead-height spread is the standard deviation of the bead heights minus its rest
    value, the patch spread max - min of the lateral patches' centre-of-mass heights, both
    interpolated / taken at the sample nearest to each event at or after cycle ``start``.
    """
    from .analysis import detect_events

    if events is None:
        events = detect_events(tr)
    times = np.array([t for k, t in events if k == kind and t * tr.f >= start])
    if times.size == 0:
        return None, None
    rest = float(tr.z_std[0])
    hs = float(np.mean(np.interp(times, tr.t, tr.z_std)) - rest)
    idx = np.clip(np.searchsorted(tr.t, times), 0, tr.t.size - 1)
    pc = tr.patch_com.reshape(tr.patch_com.shape[0], -1)[idx]
    ps = float(np.nanmean(np.nanmax(pc, axis=1) - np.nanmin(pc, axis=1)))
    return hs, ps


def shake_quantities(tr: DemTrajectory, d: float) -> dict[str, Any]:
    """Restitution, departure phase and spreads of one shaken run (its analysis window).

    Parameters
    ----------
    tr : DemTrajectory
    d : float
        Bead diameter (m): spreads are returned in diameters.

    Returns
    -------
    dict
        ``e_bottom``, ``e_bottom_spread``, ``impacts_bottom``, ``e_lid``, ``e_lid_spread``,
        ``impacts_lid``, ``e_bottom_all`` / ``e_lid_all`` (every impact), ``depart_phase``
        (rad), ``spread_depart_d``, ``spread_impact_d``, ``patches_depart_d``,
        ``patches_impact_d`` and the run's labels (``state``, ``attractor_period``,
        ``orbit_class``, ``periods_seen``, ``period_confidence``).
    """
    a = analyse(tr)
    start = a.window[0]
    out: dict[str, Any] = {}
    for wall in ("bottom", "lid"):
        e = impact_restitution(tr, wall, events=a.events, start=start)
        out[f"e_{wall}_all"] = [float(x) for x in e]
        out[f"impacts_{wall}"] = int(e.size)
        out[f"e_{wall}"] = float(e.mean()) if e.size else None
        out[f"e_{wall}_spread"] = float(e.std(ddof=1)) if e.size > 1 else None
    dep = np.array([t for k, t in a.events if k == "depart_bottom" and t * tr.f >= start])
    out["depart_phase"] = phase_stats(dep, tr.f)[0]
    for kind, name in (("depart_bottom", "depart"), ("impact_bottom", "impact")):
        hs, ps = event_spreads(tr, kind, events=a.events, start=start)
        out[f"spread_{name}_d"] = None if hs is None else hs / d
        out[f"patches_{name}_d"] = None if ps is None else ps / d
    labels = a.to_dict()
    for key in ("state", "attractor_period", "orbit_class", "periods_seen", "period_confidence"):
        out[key] = labels[key]
    return out


def check_seeds(seeds: Any) -> int:
    """The number of seeds, checked (an integer >= 1).

    Raises
    ------
    InputError
        Naming ``seeds`` when it is not an integer >= 1.
    """
    try:
        ok = not isinstance(seeds, bool) and int(seeds) == seeds and seeds >= 1
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise InputError(f"seeds={seeds!r} is not allowed: an integer >= 1")
    return int(seeds)


def _task(kind: str, params_dict: dict, folder: str, cfg: dict, f: float, g: float, timeout):
    """One run of a measurement (picklable for Dask): a pull-off or a shaken point."""
    from .run import pull_off, run_point

    params = Params.create(**{k: v for k, v in params_dict.items() if v is not None})
    config = DemConfig(**cfg)
    if kind == "pulloff":
        return pull_off(params, folder, config=config, timeout=timeout).summary()
    res = run_point(params, f, g, folder, config=config, timeout=timeout)
    return {**shake_quantities(res.trajectory, params.bead_diameter), "summary": res.summary()}


@dataclass
class MeasureResult:
    """Effective parameters over seeds.

    Attributes
    ----------
    seeds : list of dict
        One row per seed: the quantities of :data:`QUANTITIES` and the run's labels.
    stats : dict
        Quantity -> {``mean``, ``sem``, ``n``} over the seeds.
    impacts : dict
        ``bottom`` / ``lid`` -> {``mean``, ``std``, ``n``} over every impact of every seed.
    reference : dict
        :func:`~.run.pulloff_reference` of the parameter set.
    point : dict
        ``f`` (Hz), ``gamma``, ``beads``, ``cycles`` of the shaken runs.
    folder : Path
    cpu_seconds : float
        CPU seconds of all the Yade runs.
    """

    seeds: list
    stats: dict
    impacts: dict
    reference: dict
    point: dict
    folder: Path
    cpu_seconds: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (also ``measure.json``)."""
        return {
            "point": self.point,
            "reference": self.reference,
            "stats": self.stats,
            "impacts": self.impacts,
            "seeds": self.seeds,
            "cpu_seconds": self.cpu_seconds,
        }

    def table_markdown(self) -> str:
        """The quantities as a Markdown table: mean +- standard error (n seeds)."""
        ref = self.reference
        lines = [
            "| quantity | mean +- s.e. | seeds | unit | meaning |",
            "|---|---|---|---|---|",
        ]
        for name, (unit, meaning) in QUANTITIES.items():
            s = self.stats.get(name, {})
            m, e, n = s.get("mean"), s.get("sem"), s.get("n", 0)
            if m is None:
                val = "-"
            elif e is None:
                val = f"{m:.3g}"
            else:
                val = f"{m:.3g} +- {e:.2g}"
            lines.append(f"| {name} | {val} | {n} | {unit} | {meaning} |")
        lines.append("")
        lines.append(
            f"model n = pi N_c sigma d cos(theta) / (m g) = {ref['n_model']:.3g} "
            f"(sphere-sphere bridges), sphere-plate {ref['n_sphere_plate']:.3g}"
        )
        s = self.stats.get("n_eff", {})
        if s.get("mean") is not None:
            lines.append(
                f"n_eff / n = {s['mean'] / ref['n_model']:.3g}, n_eff / n_sphere_plate = "
                f"{s['mean'] / ref['n_sphere_plate']:.3g}"
            )
        for wall, st in self.impacts.items():
            if st["n"]:
                spread = "" if st["std"] is None else f", spread (std) {st['std']:.2g}"
                lines.append(
                    f"every {wall} impact: e = {st['mean']:.3g}{spread}, {st['n']} impacts"
                )
        return "\n".join(lines) + "\n"


def measure(
    params: Params,
    out_dir: Any,
    *,
    seeds: int = 5,
    f: float = 60.0,
    gamma: float = 17.0,
    config: DemConfig | None = None,
    scheduler: Any = None,
    workers: int | None = None,
    progress: bool | None = None,
    timeout: float | None = None,
) -> MeasureResult:
    """Measure the layer's effective parameters over ``seeds`` seeds (pull-off + shaken run).

    Parameters
    ----------
    params : Params
    out_dir : path
        Folder of the measurement: ``seed<k>/pulloff``, ``seed<k>/shake``,
        ``measure.json``, ``seeds.csv``, ``table.md``.
    seeds : int
        Number of seeds (``config.seed``, ``config.seed + 1``, ...).
    f, gamma : float
        The shaken point (Hz, peak acceleration in g): a point where the layer flies and
        hits the lid, so that both restitutions are measured.
    config : DemConfig, optional
        Beads, cycles, threads, contact parameters (the seed is the first seed).
    scheduler, workers : optional
        Dask backend, as in :func:`~.compare.compare`.
    progress : bool, optional
    timeout : float, optional
        Seconds before one run is killed.

    Returns
    -------
    MeasureResult
    """
    from .run import check_config, check_out, check_point, check_timeout, prepare_run
    from .runner import find_yade

    config = config or DemConfig()
    k = check_seeds(seeds)
    check_config(params, config)
    check_point(params, f, gamma, config=config)
    check_out(out_dir)
    check_timeout(timeout)
    if scheduler is not None:
        from ..sweep.distributed import check_scheduler

        check_scheduler(scheduler)
    find_yade()
    out = prepare_run(out_dir)
    seed_list = [config.seed + i for i in range(k)]
    pd = params.to_dict()
    tasks = []
    for i, s in enumerate(seed_list):
        cfg = {**config.to_dict(), "seed": s}
        (out / f"seed{s}").mkdir(exist_ok=True)
        for j, kind in enumerate(("pulloff", "shake")):
            folder = str(out / f"seed{s}" / kind)
            tasks.append(Task(2 * i + j, (kind, pd, folder, cfg, f, gamma, timeout)))
    store = MemoryStore()
    run(
        _task,
        tasks,
        store,
        scheduler=scheduler,
        workers=workers if scheduler is not None else None,
        retries=0,
        progress=progress,
        desc="dem-measure",
        unit="run",
        name="run",
    )
    return collect(params, out, seed_list, f, gamma, config.cycles)


def collect(
    params: Params, out_dir: Any, seeds: list[int], f: float, gamma: float, cycles: float
) -> MeasureResult:
    """The measurement from its finished runs in ``out_dir`` (no Yade needed).

    Reads ``seed<k>/pulloff/summary.json`` and ``seed<k>/shake/trajectory.npz`` of every
    seed in ``seeds``, computes the quantities and writes ``measure.json``, ``seeds.csv``
    and ``table.md``: a finished measurement can be analysed again after a change of the
    analysis without running Yade again.

    Parameters
    ----------
    params : Params
    out_dir : path
        Folder of :func:`measure`.
    seeds : list of int
    f, gamma, cycles : float
        The shaken point and its cycles (for the model's phases).

    Returns
    -------
    MeasureResult
    """
    import json

    from .compare import model_summary, with_cohesion, wrap_phase
    from .run import json_document, pulloff_reference, write_json, write_run_text

    out = Path(out_dir)
    store = MemoryStore()
    for i, s in enumerate(seeds):
        po = out / f"seed{s}" / "pulloff" / "summary.json"
        sh = out / f"seed{s}" / "shake"
        if not po.is_file() or not (sh / "summary.json").is_file():
            raise InputError(f"out={str(out)!r} is not allowed: seed {s} has not finished")
        store.write(2 * i, json.loads(po.read_text(encoding="utf-8")))
        tr = DemTrajectory.load(sh / "trajectory.npz")
        summary = json.loads((sh / "summary.json").read_text(encoding="utf-8"))
        store.write(2 * i + 1, {**shake_quantities(tr, params.bead_diameter), "summary": summary})
    seed_list = list(seeds)
    ref = pulloff_reference(params)
    base = model_summary(params, f, gamma, cycles)
    rows = []
    pooled: dict[str, list[float]] = {"bottom": [], "lid": []}
    cpu = 0.0
    for i, s in enumerate(seed_list):
        po, sh = store.results[2 * i], store.results[2 * i + 1]
        n_eff = po["n_eff"]
        try:
            eff = model_summary(with_cohesion(params, n_eff), f, gamma, cycles)
        except InputError:  # n_eff beyond what eta_2D < 1 can give
            eff = {"depart_bottom": None}
        dep = sh["depart_phase"]
        row = {
            "seed": s,
            "n_eff": n_eff,
            "pull_at_detach": po["pull_at_detach"],
            "contacts_ratio": po["contacts_ratio_to_model"],
            **{k2: sh[k2] for k2 in QUANTITIES if k2 in sh},
            "model_depart_phase": base["depart_bottom"],
            "model_neff_depart_phase": eff["depart_bottom"],
            "delay_neff": None
            if dep is None or eff["depart_bottom"] is None
            else wrap_phase(dep - eff["depart_bottom"]),
            "delay_assumed": None
            if dep is None or base["depart_bottom"] is None
            else wrap_phase(dep - base["depart_bottom"]),
            "impacts_bottom": sh["impacts_bottom"],
            "impacts_lid": sh["impacts_lid"],
            **{
                k2: sh[k2]
                for k2 in ("state", "attractor_period", "orbit_class", "periods_seen")
                + ("period_confidence",)
            },
        }
        rows.append(row)
        for wall in pooled:
            pooled[wall] += sh[f"e_{wall}_all"]
        cpu += float(po.get("cpu_seconds") or 0.0) + float(sh["summary"].get("cpu_seconds") or 0.0)
    stats = {}
    for name in QUANTITIES:
        if name.endswith("phase"):
            vals = [r.get(name) for r in rows if r.get(name) is not None]
            if vals:  # phases: circular mean, spread as the s.e. of the unwrapped values
                c = float(np.angle(np.exp(1j * np.asarray(vals)).mean()) % TWO_PI)
                dev = [wrap_phase(v - c) for v in vals]
                _, sem, n = mean_sem(dev)
                stats[name] = {"mean": c, "sem": sem, "n": n}
            else:
                stats[name] = {"mean": None, "sem": None, "n": 0}
            continue
        m, e, n = mean_sem([r.get(name) for r in rows])
        stats[name] = {"mean": m, "sem": e, "n": n}
    impacts = {
        wall: {
            "mean": float(np.mean(v)) if v else None,
            "std": float(np.std(v, ddof=1)) if len(v) > 1 else None,
            "n": len(v),
        }
        for wall, v in pooled.items()
    }
    beads = store.results[1]["summary"].get("beads") if seed_list else None
    point = {"f": f, "gamma": gamma, "beads": beads, "cycles": cycles}
    res = MeasureResult(rows, stats, impacts, ref, point, out, cpu)
    write_json(out / "measure.json", json_document(res.to_dict(), "dem-measure"))
    cols = ["seed"] + list(QUANTITIES) + ["impacts_bottom", "impacts_lid", "state"]
    cols += ["attractor_period", "orbit_class", "periods_seen", "period_confidence"]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n", extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({c: ("" if r.get(c) is None else r.get(c)) for c in cols})
    write_run_text(out / "seeds.csv", buf.getvalue())
    write_run_text(out / "table.md", res.table_markdown())
    return res
