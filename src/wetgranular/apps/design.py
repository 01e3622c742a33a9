"""Experiment design: where period k lives within the limits of a shaker.

For every parameter set of a grid (one or two varied parameters) the (f, Gamma) diagram is
computed inside the shaker's limits (f <= f_max, Gamma <= Gamma_max, displacement amplitude
z0 = Gamma g / (2 pi f)^2 <= stroke_max, all cells outside are skipped), the period-k region
of the requested class is found (its largest connected component, as in
:func:`wetgranular.boundaries`), and the sets are ranked by the area of that region (Hz x
Gamma) and then by its smallest width in Gamma (over the frequencies it spans).  One
parameter set is one task: locally in turn (numba threads), or on a Dask cluster
(``scheduler``); a killed design resumes from the per-set results already written.
"""

from __future__ import annotations

import itertools
import json
import logging
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError, bad_value
from ..base.io import locked_outputs
from ..base.units import to_si
from ..model.params import PARAM_INFO, Params, format_drive
from ..sweep.runner import JsonStore, MemoryStore, Task, run

log = logging.getLogger(__name__)

__all__ = ["DesignResult", "design", "parse_vary", "range_edges", "score_region", "shaker_mask"]

#: Parameters a design may vary besides the model parameters: a drive term's ratio or phase.
DRIVE_KEYS = ("drive_r", "drive_phase")


def parse_vary(text: str) -> dict[str, np.ndarray]:
    """Parse ``name=start:stop:count[,name=...]`` into SI arrays (one or two parameters).

    ``name`` is a model parameter (``mass``, ``container_height``, ``liquid_content``,
    ``bridge_volume``, ...) or ``drive_r<j>`` / ``drive_phase<j>`` for the ratio or phase of
    extra drive term j (phases in degrees unless units are given).  ``count`` values are spaced
    evenly from ``start`` to ``stop`` (both included).

    Raises
    ------
    InputError
        A part that is not ``name=start:stop:count``, an unknown name, a count outside
        1-1000, ``stop < start``, a parameter given twice, or not one or two parameters.

    Examples
    --------
    >>> v = parse_vary("mass=40g:200g:5")
    >>> [round(x, 3) for x in v["mass"]]
    [0.04, 0.08, 0.12, 0.16, 0.2]
    """
    out: dict[str, np.ndarray] = {}
    for part in [p for p in str(text).split(",") if p.strip()]:
        if "=" not in part:
            raise bad_value("vary", text, "name=start:stop:count[,name=start:stop:count]")
        name, rng = (x.strip() for x in part.split("=", 1))
        unit = _unit_of(name, text)
        pieces = [x.strip() for x in rng.split(":")]
        if len(pieces) != 3:
            raise bad_value("vary", part, "name=start:stop:count, e.g. mass=40g:200g:20")
        try:
            count = int(pieces[2])
        except ValueError:
            raise bad_value("vary", part, "an integer count >= 1 as the third field") from None
        if count < 1 or count > 1000:
            raise bad_value("vary", part, "a count between 1 and 1000")
        if name.startswith("drive_phase"):
            lo = _phase(pieces[0])
            hi = _phase(pieces[1])
        else:
            lo, hi = to_si(name, pieces[0], unit), to_si(name, pieces[1], unit)
        if hi < lo:
            raise bad_value("vary", part, "stop >= start")
        if name in out:
            raise bad_value("vary", part, f"each parameter once ({name} is varied twice)")
        out[name] = np.linspace(lo, hi, count)
    if not 1 <= len(out) <= 2:
        raise bad_value("vary", text, "one or two varied parameters")
    return out


def shown_units(text: str) -> dict[str, tuple[str, float]]:
    """The units the user typed in a ``--vary`` text, for the figures: name -> (unit, SI per unit).

    ``mass=90g:130g:5`` shows the mass in g (0.001 kg per g); a value without a unit is shown
    in SI (``drive_phase`` in degrees, as it is read).

    Examples
    --------
    >>> shown_units("mass=90g:130g:5,container_height=8mm:12mm:3")
    {'mass': ('g', 0.001), 'container_height': ('mm', 0.001)}
    """
    import re

    out: dict[str, tuple[str, float]] = {}
    for part in [p for p in str(text).split(",") if p.strip() and "=" in p]:
        name, rng = (x.strip() for x in part.split("=", 1))
        start = rng.split(":")[0].strip()
        m = re.fullmatch(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?\s*(.*)", start)
        unit = m.group(1).strip() if m else ""
        if name.startswith("drive_phase"):
            out[name] = (unit or "deg", 1.0 if unit == "rad" else math.pi / 180.0)
            continue
        si = _unit_label(name)
        if not unit or unit == si:
            out[name] = (si, 1.0)
            continue
        try:
            out[name] = (unit, to_si(name, f"1 {unit}", _unit_of(name, name)))
        except Exception:  # noqa: BLE001 - parse_vary reports bad values; show SI here
            out[name] = (si, 1.0)
    return out


def _phase(text: str) -> float:
    try:
        return math.radians(float(text))
    except ValueError:
        return to_si("drive_phase", text, "rad")


def _unit_of(name: str, text: str) -> str:
    for key in DRIVE_KEYS:
        if name.startswith(key) and name[len(key) :].isdigit():
            return "rad" if key == "drive_phase" else ""
    info = PARAM_INFO.get(name)
    if info is None or info.get("kind") != "number":
        allowed = [k for k, v in PARAM_INFO.items() if v.get("kind") == "number"]
        raise bad_value(
            "vary",
            name,
            "a numeric model parameter (" + ", ".join(allowed) + ") or "
            "drive_r<j> / drive_phase<j>",
        )
    return info["unit"]


def _apply(params: Params, values: dict[str, float]) -> Params:
    flat = {}
    terms = list(params.drive_terms)
    for name, v in values.items():
        if name.startswith("drive_r") or name.startswith("drive_phase"):
            key = "drive_r" if name.startswith("drive_r") else "drive_phase"
            j = int(name[len(key) :])
            if j >= len(terms):
                raise bad_value(
                    "vary", name, f"a drive term index < {len(terms)} (give the term in --drive)"
                )
            q, r, ph = terms[j]
            terms[j] = (q, float(v), ph) if key == "drive_r" else (q, r, float(v))
        else:
            flat[name] = float(v)
    if terms:
        flat["drive"] = format_drive(tuple(terms))
    return params.replace(**flat)


def shaker_mask(
    f: np.ndarray,
    gamma: np.ndarray,
    *,
    f_max: float,
    gamma_max: float,
    stroke_max: float,
    gravity: float = 9.81,
) -> np.ndarray:
    """Cells of the (f, Gamma) grid a shaker can reach (bool, shape (f.size, gamma.size)).

    Displacement amplitude z0 = Gamma g / (2 pi f)^2 (of the fundamental) <= ``stroke_max``.
    """
    ff, gg = np.meshgrid(f, gamma, indexing="ij")
    z0 = gg * gravity / (2 * math.pi * ff) ** 2
    return (ff <= f_max) & (gg <= gamma_max) & (z0 <= stroke_max)


def score_region(
    attractor_period: np.ndarray,
    lid_contact: np.ndarray,
    state: np.ndarray,
    reach: np.ndarray,
    *,
    period: int,
    orbit_class: str,
    df: float,
    dgamma: float,
) -> dict[str, Any]:
    """Area (Hz) and smallest Gamma width of the largest period-k region of a class.

    The region is the largest 4-connected component of reachable cells with attractor
    period ``period`` and class ``orbit_class`` (``"I"``: no lid contact, ``"II"``: lid
    contact) in a sticking or periodic state.

    Returns
    -------
    dict
        ``area`` (Hz, cells x df x dGamma), ``min_width`` (Gamma, the smallest extent of the
        region at any frequency it spans), ``cells``, and the region ``mask``.

    Examples
    --------
    >>> per = np.array([[4, 4, 1], [4, 4, 4]])
    >>> lid = np.ones((2, 3), bool)
    >>> st = np.ones((2, 3), np.int8)
    >>> s = score_region(per, lid, st, np.ones((2, 3), bool), period=4, orbit_class="II",
    ...                  df=1.0, dgamma=0.1)
    >>> s["cells"], round(s["area"], 3), round(s["min_width"], 3)
    (5, 0.5, 0.2)
    """
    from scipy import ndimage

    want = (
        reach
        & (attractor_period == period)
        & ((state == 1) | (state == 2))
        & (lid_contact if orbit_class == "II" else ~lid_contact)
    )
    lab, nlab = ndimage.label(want)
    if nlab == 0:
        return {"area": 0.0, "min_width": 0.0, "cells": 0, "mask": want}
    sizes = ndimage.sum(want, lab, index=np.arange(1, nlab + 1))
    big = int(np.argmax(sizes)) + 1
    mask = lab == big
    widths = mask.sum(axis=1)
    widths = widths[widths > 0]
    return {
        "area": float(mask.sum() * df * dgamma),
        "min_width": float(widths.min() * dgamma),
        "cells": int(mask.sum()),
        "mask": mask,
    }


@dataclass
class DesignResult:
    """Ranked parameter sets of a design.

    Attributes
    ----------
    rows : list of dict
        One row per parameter set, best first: the varied values (SI), ``area`` (Hz x Gamma),
        ``min_width`` (Gamma, 1), ``cells``, ``f_range`` (Hz) and ``gamma_range`` (1) of the
        region, ``valid`` and ``note`` (why a set is physically impossible).
    varied : dict of str to ndarray
        The varied parameters and their values (SI).
    best : dict
        The best row with its ``params`` (a :class:`~wetgranular.model.params.Params`).
    f : ndarray
        The frequencies of every diagram (Hz).
    gamma : ndarray
        The Gamma values of every diagram (1).
    period : int
        The periodicity looked for (cycles of f).
    orbit_class : str
        ``"I"`` or ``"II"``.
    limits : dict
        The shaker's limits: ``f_min``, ``f_max`` (Hz), ``gamma_max`` (1), ``stroke_max`` (m).
    at_edge : list of dict
        The varied parameters whose best value is the first or last value searched
        (``parameter``, ``value`` in SI, ``side``: ``"lower"`` or ``"upper"``): the optimum
        may lie outside the searched range; empty when the best set is interior.
    """

    rows: list[dict[str, Any]]
    varied: dict[str, np.ndarray]
    best: dict[str, Any]
    f: np.ndarray
    gamma: np.ndarray
    period: int
    orbit_class: str
    limits: dict[str, float] = field(default_factory=dict)
    at_edge: list[dict[str, Any]] = field(default_factory=list)

    @property
    def edge_warning(self) -> str | None:
        """One line saying that the best set lies on the edge of the searched range, or None."""
        if not self.at_edge:
            return None
        where = "; ".join(
            f"{e['parameter']} = {e['value']:.4g} {_unit_label(e['parameter'])} is the "
            f"{e['side']} limit searched"
            for e in self.at_edge
        )
        return f"the best set lies on the edge of the searched range ({where}): widen it"

    def to_dataframe(self):
        """The ranked table as a pandas DataFrame (columns with units in their names)."""
        import pandas as pd

        return pd.DataFrame([_table_row(r, self.varied) for r in self.rows])

    def __repr__(self) -> str:
        b = self.best
        vals = ", ".join(f"{k}={b[k]:.4g}" for k in self.varied)
        return (
            f"DesignResult(period={self.period}, class={self.orbit_class}, "
            f"{len(self.rows)} sets, best: {vals}, area={b['area']:.4g} Hz, "
            f"min width={b['min_width']:.3g})"
        )


def _unit_label(name: str) -> str:
    if name.startswith("drive_phase"):
        return "rad"
    if name.startswith("drive_r"):
        return "1"
    return PARAM_INFO[name]["unit"] or "1"


def _table_row(r: dict[str, Any], varied: dict[str, np.ndarray]) -> dict[str, Any]:
    out: dict[str, Any] = {"rank": r["rank"]}
    for k in varied:
        out[f"{k} [{_unit_label(k)}]"] = r[k]
    out["area [Hz]"] = r["area"]
    out["min_width [Gamma]"] = r["min_width"]
    out["cells"] = r["cells"]
    out["f_min [Hz]"], out["f_max [Hz]"] = r["f_range"]
    out["gamma_min"], out["gamma_max"] = r["gamma_range"]
    out["valid"] = r.get("valid", True)
    out["note"] = r.get("note", "")
    return out


def _evaluate(params_json: str, values: dict[str, float], f, gamma, reach, period, cls):
    """One parameter set: its reachable diagram cells, scored (runs locally or on a worker)."""
    from ..sweep.blocks import compute_points

    base = Params.create(**json.loads(params_json))
    p = _apply(base, values)
    ff, gg = np.meshgrid(f, gamma, indexing="ij")
    sel = reach.ravel()
    shape = ff.shape
    per = np.full(ff.size, -1, dtype=np.int16)
    lid = np.zeros(ff.size, dtype=bool)
    st = np.zeros(ff.size, dtype=np.int8)
    if sel.any():
        out = compute_points(p, ff.ravel()[sel], gg.ravel()[sel])
        per[sel] = out["attractor_period"]
        lid[sel] = out["lid_contact"]
        st[sel] = out["state"]
    df = float(f[1] - f[0]) if f.size > 1 else 1.0
    dg = float(gamma[1] - gamma[0]) if gamma.size > 1 else 1.0
    s = score_region(
        per.reshape(shape),
        lid.reshape(shape),
        st.reshape(shape),
        reach,
        period=period,
        orbit_class=cls,
        df=df,
        dgamma=dg,
    )
    mask = s.pop("mask")
    rows, cols = np.nonzero(mask)
    s["f_range"] = [float(f[rows.min()]), float(f[rows.max()])] if rows.size else [None, None]
    s["gamma_range"] = (
        [float(gamma[cols.min()]), float(gamma[cols.max()])] if cols.size else [None, None]
    )
    return {**{k: float(v) for k, v in values.items()}, **s, "valid": True, "note": ""}


@locked_outputs()  # the folder is locked for the whole design (a second run is refused)
def _plausible_part(res: Any, combo: dict | None) -> bool:
    """Whether a resumed ``set_*.json`` is a result of this set (a lying file is recomputed)."""
    if combo is None or not isinstance(res, dict):
        return False
    for key in ("area", "min_width"):
        x = res.get(key)
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            return False
        if x < 0:
            return False
    if not isinstance(res.get("valid", True), bool):
        return False
    for k, v in combo.items():
        x = res.get(k)
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            return False
        if not math.isclose(float(x), float(v), rel_tol=1e-9, abs_tol=1e-300):
            return False
    return True


def design(
    params: Params,
    period: int,
    vary: dict[str, Any],
    *,
    orbit_class: str = "II",
    f_min: float = 10.0,
    f_max: float = 150.0,
    gamma_max: float = 30.0,
    stroke_max: float = 5e-3,
    nf: int = 101,
    ngamma: int = 301,
    scheduler: Any = None,
    out: str | os.PathLike | None = None,
    progress: bool | None = None,
) -> DesignResult:
    """Rank parameter sets by the size of their period-k region within the shaker's limits.

    Parameters
    ----------
    params : Params
        Base parameter set (the varied parameters are replaced).
    period : int
        The periodicity k looked for (cycles), >= 1.
    vary : dict
        Parameter name -> values (SI; or a ``name=start:stop:count`` string, see
        :func:`parse_vary`); one or two parameters.
    orbit_class : {'I', 'II'}
        Class of the region (II: the orbit touches the lid).
    f_min, f_max : float
        Frequency range of every diagram (Hz); ``nf`` points.
    gamma_max : float
        Largest Gamma of the shaker; the Gamma axis runs from 1 to it with ``ngamma`` points.
    stroke_max : float
        Largest displacement amplitude of the shaker (m).
    scheduler : str or distributed.Client, optional
        Dask backend (``"local"``, ``"tcp://host:port"`` or a client): one task per set.
    out : path, optional
        Folder: per-set results are kept in ``out/.design_parts`` so that a killed design
        resumes; ``design.csv``, ``design.json`` (and the figures, from the CLI) go there.
    progress : bool, optional
        Show a tqdm bar over the parameter sets (default: only on a terminal).

    Returns
    -------
    DesignResult

    Raises
    ------
    InputError
        Not one or two varied parameters, an unknown parameter, ``period`` not an integer
        >= 1, ``orbit_class`` not I or II, ``f_max`` <= ``f_min``, ``gamma_max`` <= 1,
        ``stroke_max`` <= 0, more than 2e6 cells per diagram, or a varied value outside its
        parameter's range.

    Examples
    --------
    >>> import wetgranular as wg
    >>> r = design(wg.preset("A"), 2, {"mass": [0.1, 0.12]}, orbit_class="I", nf=6,
    ...            ngamma=31, progress=False)
    >>> len(r.rows), r.rows[0]["area"] >= r.rows[1]["area"]
    (2, True)
    """
    if isinstance(vary, str):
        vary = parse_vary(vary)
    vary = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in vary.items()}
    if not 1 <= len(vary) <= 2:
        raise bad_value("vary", list(vary), "one or two varied parameters")
    for k in vary:
        _unit_of(k, k)
    if int(period) != period or period < 1:
        raise bad_value("period", period, "an integer >= 1")
    if orbit_class not in ("I", "II"):
        raise bad_value("orbit_class", orbit_class, "I or II")
    for name, v, lo in (("f_max", f_max, f_min), ("gamma_max", gamma_max, 1.0)):
        if not (math.isfinite(v) and v > lo):
            raise bad_value(name, v, f"a number > {lo:g}")
    if not (math.isfinite(stroke_max) and stroke_max > 0):
        raise bad_value("stroke_max", stroke_max, "a length > 0 m")
    if nf * ngamma > 2_000_000:
        raise bad_value("grid", f"{nf}x{ngamma}", "at most 2e6 cells per diagram")
    f = np.linspace(f_min, f_max, nf)
    gamma = np.linspace(1.0, gamma_max, ngamma)
    reach = shaker_mask(
        f,
        gamma,
        f_max=f_max,
        gamma_max=gamma_max,
        stroke_max=stroke_max,
        gravity=params.gravity,
    )
    names = list(vary)
    combos = [dict(zip(names, vals, strict=True)) for vals in itertools.product(*vary.values())]
    # every set is built before any computation: a value outside a parameter's range fails
    # at once (one line); a set that is physically impossible (a layer thicker than the
    # container, a free height below the rupture distance) is kept as an invalid row
    invalid: dict[int, str] = {}
    for i, c in enumerate(combos):
        try:
            _apply(params, c)
        except InputError as exc:
            if any(w in str(exc) for w in ("must exceed", "layer thickness")):
                invalid[i] = str(exc)
            else:
                raise
    if len(invalid) == len(combos):
        raise bad_value(
            "vary",
            {k: [v[0], v[-1]] for k, v in vary.items()},
            "ranges with at least one possible parameter set: " + invalid[0],
        )
    pjson = json.dumps(params.to_dict(), sort_keys=True)
    sig = json.dumps(
        {
            "params": params.to_dict(),
            "vary": {k: v.tolist() for k, v in vary.items()},
            "period": int(period),
            "class": orbit_class,
            "f": f.tolist()[:: max(1, nf - 1)],
            "nf": nf,
            "ngamma": ngamma,
            "gamma_max": gamma_max,
            "stroke_max": stroke_max,
        },
        sort_keys=True,
    )
    if scheduler is not None:  # an unreachable scheduler is refused before the folder is made
        from ..sweep.distributed import check_scheduler

        check_scheduler(scheduler)
    if out is not None:
        from ..base.io import check_output

        check_output(out, "out", folder=True)  # and its lock, for the whole design
        parts = Path(out) / ".design_parts"
        created = [q for q in (Path(out), parts) if not q.exists()]
        store = JsonStore(
            parts,
            sig,
            total=len(combos),
            what="parameter sets",
            hint="rerun the same command to resume",
            remove=created,
            # a lying set_*.json (edited, foreign) is recomputed, never trusted (issue 26)
            valid=lambda i, res: _plausible_part(res, combos[i] if 0 <= i < len(combos) else None),
        )
    else:
        store = MemoryStore()
    tasks = [
        Task(i, (pjson, combos[i], f, gamma, reach, int(period), orbit_class))
        for i in range(len(combos))
        if i not in invalid
    ]
    run(
        _evaluate,
        tasks,
        store,
        scheduler=scheduler,
        progress=progress,
        desc="design",
        unit="set",
        name="set",
    )
    # invalid sets first, then the others by number: ties keep one order however they ran
    done: dict[int, dict[str, Any]] = {}
    for i, why in invalid.items():
        done[i] = {
            **{k: float(v) for k, v in combos[i].items()},
            "area": 0.0,
            "min_width": 0.0,
            "cells": 0,
            "f_range": [None, None],
            "gamma_range": [None, None],
            "valid": False,
            "note": why,
        }
    for i in sorted(store.results):
        done[i] = store.results[i]
    # ties (equal area and width) in the order of the sets (their index), not of completion
    order = sorted(
        done,
        key=lambda i: (not done[i].get("valid", True), -done[i]["area"], -done[i]["min_width"], i),
    )
    rows = [done[i] for i in order]
    for rank, r in enumerate(rows, 1):
        r["rank"] = rank
    best = dict(rows[0])
    best["params"] = _apply(params, {k: best[k] for k in names})
    at_edge = range_edges(best, vary)
    result = DesignResult(
        rows=rows,
        varied=vary,
        best=best,
        f=f,
        gamma=gamma,
        period=int(period),
        orbit_class=orbit_class,
        limits={"f_min": f_min, "f_max": f_max, "gamma_max": gamma_max, "stroke_max": stroke_max},
        at_edge=at_edge,
    )
    if result.edge_warning:
        log.warning("%s", result.edge_warning)
    return result


def range_edges(best: dict[str, Any], vary: dict[str, np.ndarray]) -> list[dict[str, Any]]:
    """The varied parameters whose value in ``best`` is an end of the searched range.

    A parameter searched at one value only has no range and is never reported; nor is any
    parameter when ``best`` has no region at all (area 0 or an invalid set).

    Parameters
    ----------
    best : dict
        The best row of a design (the varied values in SI, ``area`` in Hz, ``valid``).
    vary : dict of str to ndarray
        The values searched per parameter (SI).

    Returns
    -------
    list of dict
        ``{"parameter", "value", "side"}`` per parameter at an edge (``side``: ``"lower"``
        or ``"upper"``).

    Examples
    --------
    >>> vary = {"mass": np.array([0.04, 0.12, 0.2])}
    >>> range_edges({"mass": 0.2, "area": 1.0}, vary)
    [{'parameter': 'mass', 'value': 0.2, 'side': 'upper'}]
    >>> range_edges({"mass": 0.12, "area": 1.0}, vary)
    []
    """
    if not best.get("valid", True) or not best.get("area", 0.0) > 0:
        return []
    out = []
    for name, values in vary.items():
        values = np.asarray(values, dtype=float)
        if values.size < 2 or values.min() == values.max():
            continue
        v = float(best[name])
        tol = 1e-9 * (values.max() - values.min())
        side = "lower" if v <= values.min() + tol else "upper" if v >= values.max() - tol else None
        if side is not None:
            out.append({"parameter": name, "value": v, "side": side})
    return out


def write_design(
    result: DesignResult,
    out: str | os.PathLike,
    *,
    units: dict[str, tuple[str, float]] | None = None,
) -> dict[str, Path]:
    """Write ``design.csv``, ``design.json``, the score map and the best set's diagram.

    The table and the JSON are in SI; the figures show the varied parameters in ``units``
    (name -> (unit, SI per unit), e.g. from :func:`shown_units`: the units the user typed),
    SI where not given.  Figures are PNG at 300 dpi plus a PDF.  Returns the paths written,
    by kind.
    """
    import csv
    import io

    import matplotlib.pyplot as plt

    from ..base.io import make_folder, write_text
    from ..plotting.figure import save_figure

    out = make_folder(out)
    table = [_table_row(r, result.varied) for r in result.rows]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(table[0]))
    w.writeheader()
    w.writerows(table)
    paths = {"csv": out / "design.csv", "json": out / "design.json"}
    write_text(paths["csv"], buf.getvalue())  # all or nothing with the figures (CLI)
    meta = {
        "period": result.period,
        "orbit_class": result.orbit_class,
        "limits": {
            "f_min_Hz": result.limits["f_min"],
            "f_max_Hz": result.limits["f_max"],
            "gamma_max": result.limits["gamma_max"],
            "stroke_max_m": result.limits["stroke_max"],
        },
        "grid": {"nf": int(result.f.size), "ngamma": int(result.gamma.size)},
        "units": {k: _unit_label(k) for k in result.varied}
        | {"area": "Hz", "min_width": "1 (Gamma)", "f_range": "Hz", "gamma_range": "1"},
        "sets": [{k: v for k, v in r.items()} for r in result.rows],
        "at_edge": list(result.at_edge),
        "edge_warning": result.edge_warning,
    }
    from ..base.io import json_document

    write_text(paths["json"], json.dumps(json_document(meta, "design"), indent=2))
    # score map, in the user's units
    names = list(result.varied)
    units = dict(units or {})

    def shown(name: str, value):
        unit, per = units.get(name, (_unit_label(name), 1.0))
        return np.asarray(value, dtype=float) / per, unit

    fig, ax = plt.subplots(figsize=(4.2, 3.2), constrained_layout=True)
    if len(names) == 2:
        a, b = (result.varied[n] for n in names)
        score = np.zeros((a.size, b.size))
        for r in result.rows:
            i = int(np.argmin(np.abs(a - r[names[0]])))
            j = int(np.argmin(np.abs(b - r[names[1]])))
            score[i, j] = r["area"]
        (bs, bu), (as_, au) = shown(names[1], b), shown(names[0], a)
        im = ax.pcolormesh(bs, as_, score, shading="nearest", cmap="viridis")
        ax.set_xlabel(f"{names[1]} ({bu})")
        ax.set_ylabel(f"{names[0]} ({au})")
        fig.colorbar(
            im,
            ax=ax,
            label=f"area of the class {result.orbit_class} period-{result.period} region (Hz)",
        )
        ax.plot(
            shown(names[1], result.best[names[1]])[0],
            shown(names[0], result.best[names[0]])[0],
            "r*",
            ms=10,
        )
        ax.annotate(  # named at the star: a legend box would sit on the map
            "best",
            (shown(names[1], result.best[names[1]])[0], shown(names[0], result.best[names[0]])[0]),
            xytext=(5, 5),
            textcoords="offset points",
            color="r",
            fontsize=7,
        )
    else:
        a = result.varied[names[0]]
        by = sorted(result.rows, key=lambda r: r[names[0]])
        xs, xu = shown(names[0], [r[names[0]] for r in by])
        ax.plot(xs, [r["area"] for r in by], "o-")
        ax.set_xlabel(f"{names[0]} ({xu})")
        ax.set_ylabel(f"area of period-{result.period} region (Hz)")
    ax.set_title(f"where class {result.orbit_class} period {result.period} lives", fontsize=8)
    paths["map"] = out / "score_map.png"
    save_figure(fig, paths["map"])
    plt.close(fig)
    # best set's diagram with the region outlined
    from ..plotting.diagram import plot_diagram
    from ..sweep.diagram import diagram

    bp = result.best["params"]
    ds = diagram(bp, result.f, result.gamma, progress=False)
    reach = shaker_mask(
        result.f,
        result.gamma,
        f_max=result.limits["f_max"],
        gamma_max=result.limits["gamma_max"],
        stroke_max=result.limits["stroke_max"],
        gravity=bp.gravity,
    )
    s = score_region(
        ds["attractor_period"].values,
        ds["lid_contact"].values.astype(bool),
        ds["state"].values,
        reach,
        period=result.period,
        orbit_class=result.orbit_class,
        df=1.0,
        dgamma=1.0,
    )
    art = plot_diagram(ds)
    ax = art["ax"]
    ax.contour(
        result.f, result.gamma, s["mask"].T.astype(float), levels=[0.5], colors="k", linewidths=1.6
    )
    ax.contour(
        result.f,
        result.gamma,
        reach.T.astype(float),
        levels=[0.5],
        colors="r",
        linewidths=0.8,
        linestyles="--",
    )
    vals = ", ".join("{} = {:.4g} {}".format(k, *shown(k, result.best[k])) for k in names)
    ax.set_title(
        f"best: {vals} (black: period-{result.period} region; red: shaker limits)", fontsize=6
    )
    paths["diagram"] = out / "best_diagram.png"
    save_figure(art["fig"], paths["diagram"])
    plt.close(art["fig"])
    return paths
