"""What one explorer page holds and does, without any web code (unit-testable).

A :class:`Session` owns the parameter set, the requested (f, Gamma) grid, the diagram on
show, the clicked point and the observations.  A parameter or grid change starts a
recomputation in one background thread: first a coarse diagram (at most
:data:`COARSE_CELLS` cells, a stride of the requested axes), published as soon as it is
ready, then the requested grid, block by block with progress.  The previous diagram stays on
show until a new one is published.  A new change cancels the running recomputation between
two blocks and replaces any queued one: requests are never stacked.  Full diagrams are kept
in a small cache shared by the sessions of the process (a new tab, or a return to earlier
parameters, is drawn at once), and :meth:`Session.close` stops a session whose tab closed.

The page (:mod:`wetgranular.explore.app`) polls :attr:`Session.version` and redraws when it
changes; nothing here touches Bokeh or Panel.

Examples
--------
>>> import numpy as np, wetgranular as wg
>>> from wetgranular.explore.session import Session
>>> s = Session(wg.preset("A", rupture="instant"), np.linspace(40, 60, 3), np.linspace(5, 15, 5))
>>> s.recompute(wait=True)
>>> s.shown.coarse, s.shown.ds["state"].shape
(False, (3, 5))
>>> s.click(50.0, 10.0).result.attractor_period == int(s.shown.ds["attractor_period"][1, 2])
True
"""

from __future__ import annotations

import hashlib
import io
import json
import logging
import math
import tempfile
import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError
from ..model.params import Params
from .fields import apply_field, field_texts, message

log = logging.getLogger(__name__)

__all__ = [
    "Session",
    "Shown",
    "Point",
    "COARSE_CELLS",
    "ORBIT_OPTIONS",
    "STRIP_VALUES",
    "STRIP_IMPACTS",
    "coarse_axes",
    "strip_axis",
    "orbit_options",
    "Cancelled",
]

#: Most cells of the coarse pass (about 100 x 300).
COARSE_CELLS = 32_000
#: Cells per block of the refining pass: the cancellation and progress granularity.
REFINE_BLOCK_CELLS = 4096
#: Most Gamma values of the bifurcation strip of a click (a stride of the diagram's axis
#: through the clicked Gamma) and the impacts recorded at each.
STRIP_VALUES = 201
STRIP_IMPACTS = 48


#: Full diagrams computed by any session of this process, by request key (parameters and
#: grid): a new browser tab or a return to earlier parameters is drawn at once.
_CACHE: OrderedDict[str, Any] = OrderedDict()
_CACHE_SIZE = 6
_CACHE_LOCK = threading.Lock()


#: Options of :func:`wetgranular.diagram` beyond the plain diagram that a session carries
#: from the dataset it opened into its recomputations (basins, continuation, observables).
ORBIT_OPTIONS = (
    "basins",
    "max_attractors",
    "basin_confidence",
    "basin_min_fraction",
    "continuation",
    "continuation_axis",
    "observables",
)


def orbit_options(ds: Any) -> dict[str, Any]:
    """The basins / continuation / observables options a diagram was computed with.

    Read from the dataset's ``options`` attribute (written by :func:`wetgranular.diagram`);
    an empty dict for a plain diagram.
    """
    try:
        opts = json.loads(ds.attrs.get("options", "{}"))
    except (TypeError, ValueError):
        return {}
    return {k: opts[k] for k in ORBIT_OPTIONS if k in opts}


def _diagram_options(opts: dict[str, Any]) -> dict[str, Any]:
    """Keyword arguments of :func:`wetgranular.diagram` for the options ``opts``."""
    if not opts:
        return {}
    out = {
        "basins": opts.get("basins"),
        "continuation": opts.get("continuation"),
        "continuation_axis": opts.get("continuation_axis", "gamma"),
        "observables": list(opts["observables"]) if opts.get("observables") else None,
    }
    if "max_attractors" in opts:
        out["max_attractors"] = int(opts["max_attractors"])
    for name in ("basin_confidence", "basin_min_fraction"):  # the basins' early stop, if any
        if opts.get(name) is not None:
            out[name] = float(opts[name])
    return out


def _key(params: Params, f: np.ndarray, gamma: np.ndarray, opts: dict | None = None) -> str:
    h = hashlib.sha256(json.dumps(params.to_dict(), sort_keys=True).encode())
    h.update(json.dumps(opts or {}, sort_keys=True).encode())
    h.update(np.ascontiguousarray(f, dtype=float).tobytes())
    h.update(b"|")
    h.update(np.ascontiguousarray(gamma, dtype=float).tobytes())
    return h.hexdigest()


def _cached(key: str):
    with _CACHE_LOCK:
        ds = _CACHE.get(key)
        if ds is not None:
            _CACHE.move_to_end(key)
        return ds


def _remember(key: str, ds: Any) -> None:
    with _CACHE_LOCK:
        _CACHE[key] = ds
        _CACHE.move_to_end(key)
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)


class Cancelled(Exception):
    """Raised inside a recomputation that a newer request replaced."""


def coarse_axes(f: np.ndarray, gamma: np.ndarray, cells: int = COARSE_CELLS):
    """Strided sub-axes of ``f`` and ``gamma`` with at most ``cells`` cells (same stride).

    Returns
    -------
    f, gamma : ndarray
        Every ``s``-th value, ``s`` the smallest integer stride that fits; the original axes
        when they already fit.
    """
    s = coarse_stride(f.size, gamma.size, cells)
    return f[::s], gamma[::s]


def coarse_stride(nf: int, ng: int, cells: int = COARSE_CELLS) -> int:
    """Smallest integer stride ``s`` with ceil(nf / s) * ceil(ng / s) <= ``cells``."""
    s = 1
    while math.ceil(nf / s) * math.ceil(ng / s) > cells:
        s += 1
    return s


def strip_axis(gamma: np.ndarray, j: int, values: int = STRIP_VALUES) -> np.ndarray:
    """Gamma values of a click's bifurcation strip: every s-th of ``gamma`` through ``gamma[j]``.

    ``s`` is the smallest stride giving at most ``values`` values.
    """
    gamma = np.asarray(gamma, dtype=float)
    s = max(1, math.ceil(gamma.size / values))
    return gamma[j % s :: s]


@dataclass(frozen=True)
class Shown:
    """A published diagram: the dataset, the parameters it was computed with, coarse or not."""

    ds: Any
    params: Params
    coarse: bool
    seconds: float
    generation: int


@dataclass(frozen=True)
class Point:
    """The clicked cell: its grid point, the point result, the trajectory and the strip.

    ``strip`` is the :class:`~wetgranular.model.attractors.Bifurcation` at the clicked f:
    impact phases of the attractor reached from rest against Gamma (:func:`strip_axis`).
    """

    f: float
    gamma: float
    result: Any
    trajectory: Any
    params: Params
    seconds: float
    strip: Any = None


@dataclass
class Progress:
    """State of the running recomputation."""

    phase: str = "idle"  # idle | coarse | refine | done | cancelled | failed
    done: int = 0
    total: int = 0
    message: str = ""


@dataclass
class _Request:
    generation: int
    params: Params
    f: np.ndarray
    gamma: np.ndarray
    options: dict


class Session:
    """State and actions of one explorer page.

    Parameters
    ----------
    params : Params
        Initial parameter set.
    f, gamma : array_like
        Requested grid (Hz; dimensionless), strictly increasing.
    ds : xarray.Dataset, optional
        A diagram to show at once (from the command line); not recomputed until a parameter
        or the grid changes.
    coarse_cells : int
        Most cells of the coarse pass.
    workers : int, optional
        Cores of the sweeps (default all).
    source : str, optional
        Name of the dataset file, for the page title.
    options : dict, optional
        Basins / continuation / observables options of the recomputed diagrams (as
        :func:`orbit_options` reads them from a dataset; default: those of ``ds``, else
        none): the hover then shows the number of attractors and the observables.
    """

    def __init__(
        self,
        params: Params,
        f: Any,
        gamma: Any,
        *,
        ds: Any = None,
        coarse_cells: int = COARSE_CELLS,
        workers: int | None = None,
        source: str | None = None,
        options: dict[str, Any] | None = None,
    ) -> None:
        self.params = params
        self.options = dict(
            orbit_options(ds) if options is None and ds is not None else options or {}
        )
        self.f = np.asarray(f, dtype=float)
        self.gamma = np.asarray(gamma, dtype=float)
        self.coarse_cells = int(coarse_cells)
        self.workers = workers
        self.source = source
        self.texts = field_texts(params)
        self.errors: dict[str, str] = {}
        self.shown: Shown | None = None
        self.point: Point | None = None
        self.onsets: list[dict[str, Any]] = []
        self.observations_name: str | None = None
        self.progress = Progress()
        self.timings: dict[str, float] = {}
        self.version = 0
        self._generation = 0
        self._lock = threading.Lock()
        self._wake = threading.Condition(self._lock)
        self._pending: _Request | None = None
        self._running: int | None = None
        self._thread: threading.Thread | None = None
        self._listeners: list[Callable[[], None]] = []
        self._closed = False
        if ds is not None:
            self.shown = Shown(ds, params, False, 0.0, 0)
            self.version += 1

    # ------------------------------------------------------------------ parameters and grid
    def set_field(self, name: str, text: str) -> str | None:
        """Set parameter ``name`` from typed ``text``; recompute if it is valid.

        Returns
        -------
        str or None
            The CLI's one-line error message (and nothing is recomputed), or None.
        """
        try:
            new = apply_field(self.params, name, text)
        except InputError as exc:
            self.errors[name] = message(exc)
            self._touch()
            return self.errors[name]
        self.errors.pop(name, None)
        self.texts[name] = str(text).strip()
        if new.to_dict() != self.params.to_dict():
            self.params = new
            self.recompute()
        else:
            self._touch()
        return None

    def set_grid(self, f_text: str, gamma_text: str) -> str | None:
        """Set the requested grid from ``start:stop:step`` texts (as the CLI's ``--f``)."""
        from ..base.units import parse_range  # the CLI's --f/--gamma parser and messages
        from ..sweep.diagram import MAX_CELLS, check_axis

        try:
            f = check_axis("f", parse_range("f", f_text, "Hz"))
            g = check_axis("gamma", parse_range("gamma", gamma_text))
        except InputError as exc:
            self.errors["grid"] = message(exc)
            self._touch()
            return self.errors["grid"]
        self.errors.pop("grid", None)
        if f.size * g.size > MAX_CELLS:
            self.errors["grid"] = (
                f"error: grid={f.size}x{g.size} is not allowed: {f.size * g.size} cells exceed "
                f"the memory cap of {MAX_CELLS}"
            )
            self._touch()
            return self.errors["grid"]
        self.f, self.gamma = f, g
        self.recompute()
        return None

    # ------------------------------------------------------------------ recomputation
    def recompute(self, *, wait: bool = False, timeout: float | None = None) -> None:
        """Start recomputing the diagram (coarse, then the requested grid).

        A running recomputation is cancelled at its next block; an earlier queued request is
        dropped.  ``wait=True`` blocks until this request is published (for tests and
        notebooks).
        """
        with self._lock:
            self._generation += 1
            gen = self._generation
            self._pending = _Request(
                gen, self.params, self.f.copy(), self.gamma.copy(), dict(self.options)
            )
            self.progress = Progress("queued", 0, 0, "")
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(
                    target=self._loop, name="wetgranular-explore", daemon=True
                )
                self._thread.start()
            self._wake.notify_all()
        self._touch()
        if wait:
            self.wait(gen, timeout=timeout)

    def wait(self, generation: int | None = None, timeout: float | None = None) -> bool:
        """Block until request ``generation`` (default the latest) is fully published."""
        deadline = None if timeout is None else time.monotonic() + timeout
        with self._lock:
            gen = self._generation if generation is None else generation
            while True:
                shown = self.shown
                if shown is not None and shown.generation >= gen and not shown.coarse:
                    return True
                if self.progress.phase == "failed" and self._running is None:
                    return False
                left = None if deadline is None else deadline - time.monotonic()
                if left is not None and left <= 0:
                    return False
                self._wake.wait(timeout=0.05 if left is None else min(left, 0.05))

    @property
    def busy(self) -> bool:
        """Whether a recomputation is running or queued."""
        return self._running is not None or self._pending is not None

    def close(self) -> None:
        """Stop: cancel the running recomputation, drop the queued one, end the thread.

        Called when the browser tab goes away, so that closed pages compute nothing.
        """
        with self._lock:
            self._closed = True
            self._generation += 1
            self._pending = None
            self._wake.notify_all()
        self._listeners.clear()

    def _loop(self) -> None:
        while True:
            with self._lock:
                while self._pending is None and not self._closed:
                    self._wake.wait()
                if self._closed:
                    return
                req, self._pending = self._pending, None
                self._running = req.generation
            try:
                self._run(req)
            except Cancelled:
                log.info("recomputation %d cancelled", req.generation)
                with self._lock:
                    if self._pending is None and self._generation == req.generation:
                        self.progress = Progress("cancelled", 0, 0, "cancelled")
            except Exception as exc:  # noqa: BLE001 - shown on the page, logged here
                log.exception("recomputation failed")
                text = message(exc) if isinstance(exc, InputError) else f"error: {exc}"
                with self._lock:
                    self.progress = Progress("failed", 0, 0, text)
            finally:
                with self._lock:
                    self._running = None
                    self._wake.notify_all()
                self._touch()

    def _check(self, gen: int) -> None:
        if self._generation != gen:
            raise Cancelled

    def _run(self, req: _Request) -> None:
        from ..sweep.diagram import diagram

        gen = req.generation
        key = _key(req.params, req.f, req.gamma, req.options)
        opts = _diagram_options(req.options)
        hit = _cached(key)
        if hit is not None:
            self._publish(gen, hit, req.params, False, 0.0)
            return
        fc, gc = coarse_axes(req.f, req.gamma, self.coarse_cells)
        total = req.f.size * req.gamma.size
        if fc.size * gc.size < total:
            self._set_progress(gen, "coarse", 0, fc.size * gc.size)
            t0 = time.perf_counter()
            ds_c = diagram(
                req.params,
                fc,
                gc,
                workers=self.workers,
                progress=False,
                callback=lambda done, tot: self._step(gen, "coarse", done, tot),
                **opts,
            )
            self._publish(gen, ds_c, req.params, True, time.perf_counter() - t0)
        self._set_progress(gen, "refine", 0, total)
        t0 = time.perf_counter()
        if fc.size * gc.size < total and not opts:
            # the coarse cells are cells of the full grid (each cell is computed from rest
            # on its own): only the others are computed
            ds = self._refine(req, ds_c, coarse_stride(req.f.size, req.gamma.size,
                                                       self.coarse_cells))  # fmt: skip
        else:
            ds = diagram(
                req.params,
                req.f,
                req.gamma,
                workers=self.workers,
                progress=False,
                block_cells=REFINE_BLOCK_CELLS,
                callback=lambda done, tot: self._step(gen, "refine", done, tot),
                **opts,
            )
        _remember(key, ds)
        self._publish(gen, ds, req.params, False, time.perf_counter() - t0)

    def _refine(self, req: _Request, ds_c: Any, s: int) -> Any:
        """The requested plain diagram from its coarse pass (every ``s``-th f and Gamma).

        Computes the rows of f outside the coarse pass (all Gamma) and, on the coarse rows,
        the Gamma outside it, then puts the three parts together: equal, variables,
        coordinates and attributes, to ``wg.diagram(params, f, gamma,
        block_cells=REFINE_BLOCK_CELLS)`` at 1 - 1/s^2 of its cost.
        """
        import xarray as xr

        from ..sweep.diagram import diagram
        from ..sweep.store import SIGNATURE_ATTR, signature

        gen = req.generation
        f, g = req.f, req.gamma
        rest_f = np.ones(f.size, dtype=bool)
        rest_f[::s] = False
        rest_g = np.ones(g.size, dtype=bool)
        rest_g[::s] = False
        n_a = int(rest_f.sum()) * g.size
        total = n_a + f[::s].size * int(rest_g.sum())

        def part(ff, gg, offset):
            return diagram(
                req.params,
                ff,
                gg,
                workers=self.workers,
                progress=False,
                block_cells=REFINE_BLOCK_CELLS,
                callback=lambda done, tot: self._step(gen, "refine", offset + done, total),
            )

        rows = ds_c
        if rest_g.any():  # the coarse rows: their other Gamma values
            rows = xr.concat([ds_c, part(f[::s], g[rest_g], n_a)], dim="gamma").sortby("gamma")
        ds = rows
        if rest_f.any():  # the other rows, every Gamma
            ds = xr.concat([rows, part(f[rest_f], g, 0)], dim="f").sortby("f")
        # the attributes of one diagram call on the requested grid
        options = {"block_rows": max(1, min(f.size, math.ceil(REFINE_BLOCK_CELLS / g.size)))}
        ds.attrs = dict(ds_c.attrs)
        ds.attrs["options"] = json.dumps(options, sort_keys=True)
        ds.attrs[SIGNATURE_ATTR] = signature(req.params.to_dict(), options, f, g)
        return ds

    def _step(self, gen: int, phase: str, done: int, total: int) -> None:
        self._check(gen)
        self._set_progress(gen, phase, done, total)

    def _set_progress(self, gen: int, phase: str, done: int, total: int) -> None:
        with self._lock:
            if self._generation == gen:
                self.progress = Progress(phase, done, total, "")
        self._touch()

    def _publish(self, gen: int, ds: Any, params: Params, coarse: bool, seconds: float) -> None:
        with self._lock:
            if self._generation != gen:
                raise Cancelled
            self.shown = Shown(ds, params, coarse, seconds, gen)
            self.timings["coarse" if coarse else "full"] = seconds
            if not coarse:
                self.progress = Progress("done", 0, 0, "")
            self._wake.notify_all()
        self._touch()

    # ------------------------------------------------------------------ listeners
    def on_change(self, fn: Callable[[], None]) -> None:
        """Call ``fn()`` (from any thread) after every change of the session."""
        self._listeners.append(fn)

    def _touch(self) -> None:
        self.version += 1
        for fn in list(self._listeners):
            try:
                fn()
            except Exception:  # noqa: BLE001 - a page that went away must not stop the worker
                log.debug("listener failed", exc_info=True)

    # ------------------------------------------------------------------ click
    def cell(self, f: float, gamma: float) -> tuple[int, int]:
        """Indices of the shown diagram's cell that contains (f, gamma)."""
        if self.shown is None:
            raise InputError("click is not allowed: no diagram is shown yet")
        fa = np.asarray(self.shown.ds["f"].values)
        ga = np.asarray(self.shown.ds["gamma"].values)
        return int(np.abs(fa - float(f)).argmin()), int(np.abs(ga - float(gamma)).argmin())

    def click(self, f: float, gamma: float, cycles: float | None = None) -> Point:
        """Point result, trajectory and bifurcation strip of the shown cell at (f, gamma).

        The point is the cell's grid point and the parameters are those the shown diagram
        was computed with, so the result equals that cell.  The strip is
        :func:`wetgranular.bifurcation` at that f over :func:`strip_axis` of the diagram's
        Gamma axis (every value from rest, as the diagram's cells; no bisection), so its
        column at the clicked Gamma is the clicked cell's attractor.
        """
        from ..model.attractors import bifurcation
        from ..model.point import periodicity, trajectory

        i, j = self.cell(f, gamma)
        shown = self.shown
        assert shown is not None
        fv = float(shown.ds["f"].values[i])
        ga = np.asarray(shown.ds["gamma"].values, dtype=float)
        gv = float(ga[j])
        t0 = time.perf_counter()
        res = periodicity(shown.params, fv, gv)
        t1 = time.perf_counter()
        k = res.attractor_period or res.stick_period or 3
        cyc = cycles if cycles is not None else float(min(24, max(6, 2 * k)))
        traj = trajectory(shown.params, fv, gv, cyc)
        t2 = time.perf_counter()
        strip = bifurcation(
            shown.params, fv, strip_axis(ga, j), impacts=STRIP_IMPACTS, locate=False
        )
        t3 = time.perf_counter()
        self.point = Point(fv, gv, res, traj, shown.params, t3 - t0, strip)
        self.timings.update(
            click=t3 - t0, click_point=t1 - t0, click_trajectory=t2 - t1, click_strip=t3 - t2
        )
        self._touch()
        return self.point

    # ------------------------------------------------------------------ observations
    def load_states(self, data: bytes | str, name: str = "states.csv") -> str | None:
        """Read a states CSV (the ``stability`` command's schema) and keep its onsets.

        Returns
        -------
        str or None
            The CLI's one-line error message, or None.
        """
        from ..experiment.observations import parse_observations
        from ..experiment.stability import STATE_COLORS, stability_diagram

        try:
            if isinstance(data, bytes):
                try:
                    text = data.decode("utf-8-sig")
                except UnicodeDecodeError:
                    raise InputError(
                        f"observations={name!r} is not allowed: not UTF-8 text"
                    ) from None
            else:
                text = data
            sd = stability_diagram(parse_observations(text, source=name))
        except InputError as exc:
            self.errors["observations"] = message(exc)
            self._touch()
            return self.errors["observations"]
        self.errors.pop("observations", None)
        onsets = []
        for state in sd.states:
            o = sd.onset(state)
            if o["f"].size:
                onsets.append(
                    {
                        "state": state,
                        "f": o["f"],
                        "gamma": o["gamma"],
                        "err": o["err"],
                        "colour": STATE_COLORS.get(state, "#000000"),
                    }
                )
        self.onsets = onsets
        self.observations_name = name
        self._touch()
        return None

    # ------------------------------------------------------------------ exports
    def _shown_or_fail(self) -> Shown:
        if self.shown is None:
            raise InputError("export is not allowed: no diagram is shown yet")
        return self.shown

    def export_netcdf(self) -> bytes:
        """The shown diagram as the NetCDF file ``wetgranular diagram --out x.nc`` writes."""
        from ..sweep.diagram import write_dataset

        shown = self._shown_or_fail()
        return _through_file("diagram.nc", lambda p: write_dataset(shown.ds, p))

    def export_figure(self, fmt: str = "png") -> bytes:
        """The shown diagram as the figure ``wetgranular diagram --plot x.png`` writes."""
        from ..plotting.diagram import save_diagram_figure

        if fmt not in ("png", "pdf", "svg"):
            raise InputError(f"format={fmt!r} is not allowed: png, pdf or svg")
        shown = self._shown_or_fail()
        return _through_file(
            f"diagram.{fmt}",
            lambda p: save_diagram_figure(shown.ds, p, params=shown.params, pdf=False),
        )

    def export_preset(self) -> bytes:
        """The current parameters as a preset TOML file (``--preset FILE`` reads it)."""
        from ..model.presets import write_preset

        return _through_file(
            "preset.toml",
            lambda p: write_preset(
                p, self.params, name="explorer", description="parameters set in the explorer"
            ),
        )

    def export_point(self) -> bytes:
        """The clicked point as the JSON object ``wetgranular point --json`` prints."""
        from ..model.attractors import observables

        if self.point is None:
            raise InputError("export is not allowed: no point has been clicked")
        pt = self.point
        d = pt.result.to_dict()
        d["observables"] = observables(pt.params, pt.f, pt.gamma)
        from ..base.io import json_document

        return (json.dumps(_clean(json_document(d, "point")), indent=2) + "\n").encode()


def _clean(x: Any) -> Any:
    """JSON-ready copy: NaN and inf become null (as the CLI's ``--json``)."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if hasattr(x, "item") and callable(x.item):
        return _clean(x.item())
    return x


def _through_file(name: str, write: Callable[[Path], Any]) -> bytes:
    """Bytes of the file that ``write(path)`` writes, through a private temporary folder."""
    with tempfile.TemporaryDirectory(prefix="wetgranular-explore-") as tmp:
        path = Path(tmp) / name
        write(path)
        with open(path, "rb") as fh:
            return fh.read()


def as_stream(data: bytes) -> io.BytesIO:
    """A rewound stream of ``data`` (what Panel's FileDownload callbacks return)."""
    return io.BytesIO(data)
