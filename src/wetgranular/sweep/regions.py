"""What a periodicity diagram means: regions, their Gamma edges, onsets, the lid line.

Definitions chosen here (documented in :doc:`/guide/diagrams`):

* A **region** is a 4-connected set of grid cells with the same attractor periodicity, the
  same class (I: no lid contact, II: lid contact) and the same stickiness (sticking orbits vs
  non-sticking periodic orbits).  Regions smaller than ``min_cells`` cells are dropped
  (isolated cells in the chaotic strips).
* Its **edges** at a frequency are the lowest and highest Gamma of the region's cells in that
  column, each refined by bisection on the model between the last cell inside and the
  neighbouring cell outside, to ``tol`` in Gamma (vectorised over all edges at once).
* The **onset** f_min of a region is the lowest frequency at which the region covers at least
  ``min_width`` of Gamma (cells in the column times the grid step), and
  Gamma~_c = f_min^2 (H - h) / g.
* The **lid line** is, per frequency, the lowest Gamma at which the orbit touches the lid,
  refined by bisection like the edges; it is reported next to the analytic estimate
  sqrt(8 pi^2 f^2 (H-h)/g + (n+1)^2) of :doc:`/guide/model`.
"""

from __future__ import annotations

import json
import logging
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..base.errors import InputError, bad_value
from ..model.params import Params

log = logging.getLogger(__name__)

__all__ = [
    "Edge",
    "Region",
    "Boundaries",
    "boundaries",
    "params_from_dataset",
    "refine_edges",
]


@dataclass(frozen=True)
class Edge:
    """Gamma range of a region at one frequency (refined edges).

    Attributes
    ----------
    f : float
        Frequency (Hz).
    gamma_low, gamma_high : float
        Lowest and highest Gamma of the region at ``f`` (1), refined on the model by
        bisection where the region ends inside the grid.
    cells : int
        Grid cells of the region at ``f``.

    Examples
    --------
    >>> import numpy as np
    >>> import wetgranular as wg
    >>> ds = wg.diagram(wg.preset("A"), f=[60.0, 61.0], gamma=np.arange(6.0, 16.0, 0.1))
    >>> b = wg.boundaries(ds)
    >>> e = b.select(periodicity=2, orbit_class="I", sticking=True)[0].edges[0]
    >>> e.f, round(e.gamma_low, 2), round(e.gamma_high, 2)
    (60.0, 9.65, 11.74)
    """

    f: float
    gamma_low: float
    gamma_high: float
    cells: int = 0


@dataclass
class Region:
    """A connected region of equal attractor periodicity, class and stickiness.

    Attributes
    ----------
    periodicity : int
        Attractor period of the region (cycles of f).
    orbit_class : str
        ``"I"`` (no lid contact) or ``"II"`` (lid contact).
    sticking : bool
        The orbits stick to the bottom once per orbit (``state == "sticking"``).
    n_cells : int
        Grid cells of the region.
    f_min : float or None
        Onset frequency: the lowest f at which the region is at least ``min_width`` wide in
        Gamma (Hz); None if it never is.
    gamma_tilde_c : float or None
        f_min^2 (H - h) / g at the onset (1); None with ``f_min``.
    edges : list of Edge
        The Gamma range at each frequency the region spans, in order of f.

    Examples
    --------
    >>> import numpy as np
    >>> import wetgranular as wg
    >>> ds = wg.diagram(wg.preset("A"), f=[60.0, 61.0], gamma=np.arange(6.0, 16.0, 0.1))
    >>> b = wg.boundaries(ds)
    >>> r = b.select(periodicity=2, orbit_class="I", sticking=True)[0]
    >>> r.periodicity, r.orbit_class, r.sticking, len(r.edges)
    (2, 'I', True, 2)
    >>> sorted(r.to_dict())  # "class": the old name of orbit_class, kept for one release
    ['class', 'edges', 'f_min', 'gamma_tilde_c', 'n_cells', 'orbit_class', 'periodicity',
     'sticking']
    """

    periodicity: int
    orbit_class: str
    sticking: bool
    n_cells: int
    f_min: float | None
    gamma_tilde_c: float | None
    edges: list[Edge] = field(default_factory=list)

    def __repr__(self) -> str:
        f = [e.f for e in self.edges]
        span = f", f {min(f):.4g}-{max(f):.4g} Hz" if f else ""
        return (
            f"Region(periodicity={self.periodicity}, orbit_class={self.orbit_class!r}, "
            f"sticking={self.sticking}, {self.n_cells} cells, {len(self.edges)} edges{span})"
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON form used by ``wetgranular boundaries --json``."""
        return {
            "periodicity": int(self.periodicity),
            "orbit_class": self.orbit_class,
            "class": self.orbit_class,  # the old name: deprecated, removed in the next release
            "sticking": bool(self.sticking),
            "n_cells": int(self.n_cells),
            "f_min": self.f_min,
            "gamma_tilde_c": self.gamma_tilde_c,
            "edges": [
                {"f": e.f, "gamma_low": e.gamma_low, "gamma_high": e.gamma_high}
                for e in self.edges
            ],
        }


@dataclass
class Boundaries:
    """Regions of a diagram plus the model's and the analytic lid line.

    Attributes
    ----------
    regions : list of Region
        Sorted by class, periodicity, sticking first, then size.
    lid_f : ndarray
        Frequencies of the lid line (Hz).
    lid_gamma_model : ndarray
        The model's lid line: the lowest Gamma with lid contact at each ``lid_f`` (1;
        refined by bisection, NaN where the grid has none).
    lid_gamma_analytic : ndarray
        The analytic lid line sqrt(8 pi^2 f^2 (H - h) / g + (n + 1)^2) (1; NaN for a drive
        that is not a pure sine).
    params : Params
        The parameter set of the diagram.
    gamma_min, gamma_max : float
        The Gamma range of the diagram (1).

    Examples
    --------
    >>> import numpy as np
    >>> import wetgranular as wg
    >>> ds = wg.diagram(wg.preset("A"), f=[60.0, 61.0], gamma=np.arange(6.0, 16.0, 0.1))
    >>> b = wg.boundaries(ds)
    >>> sorted({(r.periodicity, r.orbit_class) for r in b.select(sticking=True)})
    [(1, 'I'), (2, 'I'), (3, 'I'), (4, 'I'), (6, 'I')]
    >>> b.lid_f.tolist()
    [60.0, 61.0]
    """

    regions: list[Region]
    lid_f: np.ndarray
    lid_gamma_model: np.ndarray
    lid_gamma_analytic: np.ndarray
    params: Params
    gamma_min: float = 0.0
    gamma_max: float = math.inf

    def __repr__(self) -> str:
        kinds = sorted({(r.periodicity, r.orbit_class) for r in self.regions})
        shown = ", ".join(f"{p}/{c}" for p, c in kinds[:8]) + (" ..." if len(kinds) > 8 else "")
        return (
            f"Boundaries({len(self.regions)} regions (periodicity/class: {shown}), lid line at "
            f"{self.lid_f.size} frequencies, Gamma {self.gamma_min:.4g}-{self.gamma_max:.4g})"
        )

    def _repr_html_(self) -> str:
        """A table of the regions for notebooks (periodicity, class, cells, f_min, Gamma~_c)."""
        import html

        rows = []
        for r in self.regions[:50]:
            fm = "-" if r.f_min is None else f"{r.f_min:.4g}"
            gc = "-" if r.gamma_tilde_c is None else f"{r.gamma_tilde_c:.4g}"
            rows.append(
                f"<tr><td>{r.periodicity}</td><td>{html.escape(str(r.orbit_class))}</td>"
                f"<td>{r.sticking}</td><td>{r.n_cells}</td><td>{fm}</td><td>{gc}</td></tr>"
            )
        more = len(self.regions) - len(rows)
        tail = f"<p>... {more} more regions</p>" if more > 0 else ""
        return (
            f"<p><b>Boundaries</b>: {len(self.regions)} regions</p><table><tr>"
            "<th>periodicity</th><th>class</th><th>sticking</th><th>cells</th>"
            "<th>f_min (Hz)</th><th>Gamma~_c</th></tr>" + "".join(rows) + "</table>" + tail
        )

    def to_list(self) -> list[dict[str, Any]]:
        """Regions as JSON-ready dictionaries."""
        return [r.to_dict() for r in self.regions]

    def select(
        self,
        periodicity: int | None = None,
        orbit_class: str | None = None,
        sticking: bool | None = None,
    ) -> list[Region]:
        """Regions matching the given periodicity / class / stickiness."""
        out = []
        for r in self.regions:
            if periodicity is not None and r.periodicity != periodicity:
                continue
            if orbit_class is not None and r.orbit_class != orbit_class:
                continue
            if sticking is not None and r.sticking != sticking:
                continue
            out.append(r)
        return out


def params_from_dataset(ds) -> Params:
    """The parameter set stored in a diagram's attrs.

    Examples
    --------
    >>> import wetgranular as wg
    >>> from wetgranular.sweep.regions import params_from_dataset
    >>> ds = wg.diagram(wg.preset("B"), f=[60.0], gamma=[10.0])
    >>> params_from_dataset(ds) == wg.preset("B")
    True
    """
    try:
        table = json.loads(ds.attrs["parameters"])
    except (KeyError, ValueError):
        raise InputError("dataset is not allowed: it carries no wetgranular parameters") from None
    return Params.create(**{k: v for k, v in table.items() if v is not None})


def _key(period: np.ndarray, lid: np.ndarray, state: np.ndarray) -> np.ndarray:
    """Integer key per cell: 0 for no region, else period*4 + 2*lid + sticking."""
    k = period.astype(np.int64) * 4 + 2 * lid.astype(np.int64) + (state == 1).astype(np.int64)
    k[period <= 0] = 0
    return k


def _classify_key(params: Params, f: np.ndarray, g: np.ndarray) -> np.ndarray:
    from .blocks import compute_points

    out = compute_points(params, f, g)
    return _key(out["attractor_period"], out["lid_contact"], out["state"])


def _bisections(inside: np.ndarray, outside: np.ndarray, tol: float) -> int:
    """Number of bisection steps :func:`refine_edges` takes for these brackets."""
    a = np.asarray(inside, dtype=float)
    if a.size == 0:
        return 0
    width = float(np.max(np.abs(np.asarray(outside, dtype=float) - a)))
    return max(0, int(math.ceil(math.log2(width / tol)))) if width > tol else 0


def refine_edges(
    f: np.ndarray, inside: np.ndarray, outside: np.ndarray, predicate, tol: float
) -> np.ndarray:
    """Bisection of many edges at once.

    Parameters
    ----------
    f : ndarray
        Frequency of each edge (Hz).
    inside, outside : ndarray
        Gamma known inside / outside the set for each edge.
    predicate : callable
        ``predicate(f, gamma) -> bool array``: True where inside.
    tol : float
        Target width of the final bracket in Gamma.

    Returns
    -------
    ndarray
        Midpoints of the final brackets (within tol/2 of a transition).

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.sweep.regions import refine_edges
    >>> edge = refine_edges(np.array([1.0, 2.0]), np.array([0.0, 0.0]), np.array([10.0, 10.0]),
    ...                     lambda f, g: g < 3.0 * f, tol=1e-6)
    >>> np.round(edge, 5).tolist()
    [3.0, 6.0]
    """
    a = np.asarray(inside, dtype=float).copy()
    b = np.asarray(outside, dtype=float).copy()
    if a.size == 0:
        return a
    for _ in range(_bisections(a, b, tol)):
        mid = 0.5 * (a + b)
        ins = predicate(f, mid)
        a = np.where(ins, mid, a)
        b = np.where(ins, b, mid)
    return 0.5 * (a + b)


def boundaries(
    ds,
    *,
    params: Params | None = None,
    tol: float = 1e-3,
    min_width: float = 0.5,
    min_cells: int = 4,
    refine: bool = True,
    progress: bool | None = None,
) -> Boundaries:
    """Regions, refined edges, onsets and lid line of a periodicity diagram.

    Parameters
    ----------
    ds : xarray.Dataset
        Result of :func:`wetgranular.diagram` (or a file read by
        :func:`wetgranular.sweep.diagram.read_dataset`).
    params : Params, optional
        Parameter set; by default the one stored in ``ds.attrs``.
    tol : float
        Bisection tolerance of the edges in Gamma (> 0).
    min_width : float
        Minimal Gamma coverage of a region at a frequency for its onset f_min (>= 0).
    min_cells : int
        Regions with fewer cells are ignored.
    refine : bool
        Refine the edges by bisection on the model (else grid edges).
    progress : bool, optional
        Progress over the bisection steps (each classifies every edge at once;
        :func:`wetgranular.base.io.progress_bar`: default a bar only on a terminal).

    Returns
    -------
    Boundaries

    Raises
    ------
    InputError
        ``tol`` <= 0 or ``min_width`` < 0.

    Examples
    --------
    >>> import numpy as np
    >>> import wetgranular as wg
    >>> ds = wg.diagram(wg.preset("A"), f=np.arange(60.0, 64.0), gamma=np.arange(6.0, 30.0, 0.1))
    >>> b = wg.boundaries(ds)
    >>> band = b.select(periodicity=2, orbit_class="I", sticking=True)[0]
    >>> [round(e.gamma_low, 3) for e in band.edges]
    [9.651, 9.68, 9.709, 9.737]
    >>> np.round(b.lid_gamma_model, 2).tolist()  # the analytic line assumes instant rupture
    [16.99, 17.27, 17.56, 17.85]
    """
    from scipy import ndimage

    from ..model.theory import lid_gamma

    if not (tol > 0 and math.isfinite(tol)):
        raise bad_value("tol", tol, "a number > 0")
    if not (min_width >= 0 and math.isfinite(min_width)):
        raise bad_value("min_width", min_width, "a number >= 0")
    if params is None:
        params = params_from_dataset(ds)
    f = np.asarray(ds["f"].values, dtype=float)
    g = np.asarray(ds["gamma"].values, dtype=float)
    state = np.asarray(ds["state"].values)
    period = np.asarray(ds["attractor_period"].values)
    lid = np.asarray(ds["lid_contact"].values).astype(bool)
    key = _key(period, lid, state)
    step = float(np.median(np.diff(g))) if g.size > 1 else 0.0
    regions: list[Region] = []
    pending: list[tuple[Region, np.ndarray, np.ndarray, np.ndarray, int]] = []
    edge_f, edge_in, edge_out, edge_key, edge_slot = [], [], [], [], []
    for code in np.unique(key[key > 0]):
        labels, nlab = ndimage.label(key == code)
        if nlab == 0:
            continue
        sizes = ndimage.sum_labels(np.ones_like(labels), labels, index=np.arange(1, nlab + 1))
        for lab in np.nonzero(sizes >= min_cells)[0] + 1:
            mask = labels == lab
            rows = np.nonzero(mask.any(axis=1))[0]
            jlo = np.array([np.nonzero(mask[i])[0][0] for i in rows])
            jhi = np.array([np.nonzero(mask[i])[0][-1] for i in rows])
            cells = mask[rows].sum(axis=1)
            reg = Region(
                periodicity=int(code // 4),
                orbit_class="II" if (code // 2) % 2 else "I",
                sticking=bool(code % 2),
                n_cells=int(mask.sum()),
                f_min=None,
                gamma_tilde_c=None,
            )
            lo = g[jlo].astype(float)
            hi = g[jhi].astype(float)
            base = len(pending)
            pending.append((reg, rows, lo, hi, int(code)))
            if refine:
                for t, i in enumerate(rows):
                    if jlo[t] > 0:
                        edge_f.append(f[i])
                        edge_in.append(g[jlo[t]])  # noqa: E702
                        edge_out.append(g[jlo[t] - 1])
                        edge_key.append(code)  # noqa: E702
                        edge_slot.append((base, t, 0))
                    if jhi[t] < g.size - 1:
                        edge_f.append(f[i])
                        edge_in.append(g[jhi[t]])  # noqa: E702
                        edge_out.append(g[jhi[t] + 1])
                        edge_key.append(code)  # noqa: E702
                        edge_slot.append((base, t, 1))
            reg.edges = [
                Edge(float(f[i]), float(lo[t]), float(hi[t]), int(cells[t]))
                for t, i in enumerate(rows)
            ]
    first = np.where(lid.any(axis=1), lid.argmax(axis=1), -1)
    lid_rows = np.nonzero(first > 0)[0]
    from ..base.io import progress_bar

    steps = 0
    if refine:
        steps = _bisections(np.array(edge_in), np.array(edge_out), tol) + _bisections(
            g[first[lid_rows]], g[first[lid_rows] - 1], tol
        )
    bar = progress_bar(steps, progress, "boundaries", "bisection")
    if refine and edge_f:
        ekey = np.array(edge_key)

        def pred(fv, gv):
            bar.update(1)
            return _classify_key(params, fv, gv) == ekey

        refined = refine_edges(np.array(edge_f), np.array(edge_in), np.array(edge_out), pred, tol)
        for (base, t, side), value in zip(edge_slot, refined):
            reg, rows, lo, hi, _ = pending[base]
            if side == 0:
                lo[t] = value
            else:
                hi[t] = value
    for reg, rows, lo, hi, _ in pending:
        reg.edges = [
            Edge(float(f[i]), float(lo[t]), float(hi[t]), e.cells)
            for t, (i, e) in enumerate(zip(rows, reg.edges))
        ]
        for e in reg.edges:
            if e.cells * step >= min_width - 1e-12:
                reg.f_min = e.f
                reg.gamma_tilde_c = float(params.gamma_tilde(e.f))
                break
        regions.append(reg)
    regions.sort(key=lambda r: (r.orbit_class, r.periodicity, not r.sticking, -r.n_cells))
    # lid line
    lid_model = np.full(f.size, np.nan)
    rows = lid_rows
    lid_model[first == 0] = g[0]
    lid_model[rows] = g[first[rows]]
    if refine and rows.size:

        def lid_pred(fv, gv):
            from .blocks import compute_points

            bar.update(1)
            return compute_points(params, fv, gv)["lid_contact"].astype(bool)

        lid_model[rows] = refine_edges(f[rows], g[first[rows]], g[first[rows] - 1], lid_pred, tol)
    bar.close()
    if params.is_sine:
        analytic = np.asarray(lid_gamma(f, params.L, params.n), dtype=float)
    else:  # the analytic estimates (docs/model.md) hold for a pure sine only
        log.info("drive %r is not a pure sine: no analytic lid line", params.drive)
        analytic = np.full(f.shape, np.nan)
    return Boundaries(
        regions=regions,
        lid_f=f,
        lid_gamma_model=lid_model,
        lid_gamma_analytic=analytic,
        params=params,
        gamma_min=float(g[0]),
        gamma_max=float(g[-1]),
    )
