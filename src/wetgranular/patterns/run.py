"""One pattern simulation from parameters to analysed result and output files."""

from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError
from .analysis import PatternAnalyzer, label_domains
from .container import coordinates, inside
from .params import PatternParams
from .render import camera_images, strobe_frames
from .solver import Solver

__all__ = ["PatternResult", "simulate", "write_outputs", "strobe_figure"]

log = logging.getLogger(__name__)


@dataclass
class PatternResult:
    """Everything a pattern run produced.

    Attributes
    ----------
    params : PatternParams
        Parameters of the run.
    times : numpy.ndarray
        Save times (tau), shape (m,).
    fields : numpy.ndarray
        Complex field A at the save times (m, n, n), complex64.
    strobe_cycles : numpy.ndarray
        Drive cycle indices of the stroboscopic sequence after the run, shape (c,).
    strobe_fields : numpy.ndarray
        A at those consecutive cycles (c, n, n), complex64.
    camera : numpy.ndarray
        Synthetic camera images of those cycles (c, n, n), float32 in [0, 1].
    summary : dict
        Analysis summary (see :meth:`PatternAnalyzer.summary`) plus units and the run cost.
    tracks : list of dict
        Tip trajectories (``charge``, ``t``, ``x``, ``y``, ``alive``).

    Examples
    --------
    >>> from wetgranular.patterns import PatternParams, simulate
    >>> p = PatternParams.default(2, grid_size=32, box=16.0, radius="none", t_end=2.0)
    >>> result = simulate(p, n_saves=2, n_strobe=4)
    >>> result.strobe.shape, [c.shape for c in result.coords]
    ((4, 32, 32), [(32,), (32,)])
    """

    params: PatternParams
    times: np.ndarray
    fields: np.ndarray
    strobe_cycles: np.ndarray
    strobe_fields: np.ndarray
    camera: np.ndarray
    summary: dict[str, Any]
    tracks: list[dict[str, Any]] = field(default_factory=list)

    def __repr__(self) -> str:
        p = self.params
        return (
            f"PatternResult(k={p.k}, {len(self.times)} saves of {self.fields.shape[1:]} cells, "
            f"{len(self.strobe_cycles)} strobe frames, {len(self.tracks)} tip tracks)"
        )

    @property
    def strobe(self) -> np.ndarray:
        """Stroboscopic heights ``Re(A e^{2 pi i j/k})`` of the strobe sequence (c, n, n)."""
        return strobe_frames(self.strobe_fields, self.strobe_cycles, self.params.k)

    @property
    def coords(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell-centre coordinates x, y (ell)."""
        return coordinates(self.params.box, self.params.grid_size)


def simulate(
    params: PatternParams,
    *,
    a0: np.ndarray | None = None,
    n_saves: int = 40,
    analyse_every: float = 1.0,
    n_strobe: int = 24,
    camera_noise: float = 0.03,
    progress: bool = False,
    drive_frequency: float | None = None,
) -> PatternResult:
    """Run the k:1 medium, analyse it on the fly and render the stroboscopic sequence.

    Parameters
    ----------
    params : PatternParams
        Validated parameters (``t_end``, ``dt``, geometry, coefficients).
    a0 : numpy.ndarray, optional
        Initial field (n, n); default from ``params.init`` and ``params.seed``.
    n_saves : int
        Number of snapshots stored (evenly spaced, the last at ``t_end``).
    analyse_every : float
        Time between analysis snapshots (tips, rotation, fronts) (tau).
    n_strobe : int
        Consecutive drive cycles rendered after the run (strobe frames, camera images).
    camera_noise : float
        Camera noise standard deviation (intensity units in [0, 1]).
    progress : bool
        Progress between chunks of steps: a tqdm bar on a terminal, else one log line per
        10 % (:func:`wetgranular.base.io.progress_bar`).
    drive_frequency : float, optional
        Drive frequency f (Hz), only used to express rates in Hz in the summary.

    Returns
    -------
    PatternResult
        Fields, strobe sequence, camera images, tracks and summary.

    Raises
    ------
    InputError
        A count below its minimum, ``analyse_every`` <= 0, or a grid that does not fit in
        the free memory.

    Examples
    --------
    >>> from wetgranular.patterns import PatternParams, simulate
    >>> p = PatternParams.default(2, grid_size=32, box=16.0, radius="none", t_end=2.0, seed=1)
    >>> result = simulate(p, n_saves=2, n_strobe=4)
    >>> result.fields.shape, result.camera.shape, result.summary["k"]
    ((2, 32, 32), (4, 32, 32), 2)
    """
    import time

    from ..base.io import progress_bar

    p = params
    for name, value, low in (("n_saves", n_saves, 1), ("n_strobe", n_strobe, 1)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
            raise InputError(f"{name}={value!r} is not allowed: an integer >= {low}")
    if not (analyse_every > 0 and math.isfinite(analyse_every)):
        raise InputError(f"analyse_every={analyse_every!r} is not allowed: a number > 0 (tau)")
    from ..base.errors import to_number
    from ..base.limits import check_memory

    camera_noise = to_number("camera_noise", camera_noise, low=0.0, high=1.0)
    n2 = float(p.grid_size) ** 2
    # solver: field, its spectrum and about ten ETDRK4 coefficient arrays (complex128);
    # stored: n_saves fields, n_strobe strobe heights, camera images and fields (float64)
    nbytes = n2 * (16 * 14 + 16 * n_saves + 8 * 3 * n_strobe)
    check_memory("grid_size", nbytes, value=p.grid_size, what="the pattern run")
    solver = Solver(p, a0)
    analyzer = PatternAnalyzer(p)
    total = p.n_steps
    every = max(1, int(round(analyse_every / p.dt)))
    save_steps = sorted({int(round(total * (i + 1) / n_saves)) for i in range(n_saves)})
    times: list[float] = []
    fields: list[np.ndarray] = []
    t0 = time.perf_counter()
    bar = progress_bar(total, bool(progress), f"pattern k={p.k}", "step", delay=0.0)
    analyzer.update(0.0, solver.field)
    with bar:
        while solver.steps < total:
            nxt = min(
                [solver.steps + every - solver.steps % every, total]
                + [s for s in save_steps if s > solver.steps]
            )
            n_before = solver.steps
            solver.run(nxt * p.dt)
            bar.update(solver.steps - n_before)
            a = solver.field
            if solver.steps % every == 0 or solver.steps == total:
                analyzer.update(solver.t, a)
            if solver.steps in save_steps:
                times.append(solver.t)
                fields.append(a.astype(np.complex64))
    wall = time.perf_counter() - t0
    # consecutive drive cycles after the run, stepping one cycle at a time
    m = max(1, math.ceil(p.cycle_time / p.dt))
    cyc = Solver(p.replace(dt=p.cycle_time / m, t_end=max(p.t_end, p.cycle_time)), solver.field)
    j0 = int(round(p.t_end / p.cycle_time))
    cycles = np.arange(j0, j0 + n_strobe)
    sfields = []
    for i in range(n_strobe):
        if i:
            cyc.step(m)
        sfields.append(cyc.field.astype(np.complex64))
    strobe_fields = np.stack(sfields)
    camera = camera_images(
        strobe_fields, cycles, p.k, box=p.box, radius=p.radius, noise=camera_noise, rng=p.seed
    )
    summary = analyzer.summary()
    summary.update(_units(summary, p, drive_frequency))
    summary["steps"] = total
    summary["wall_time_s"] = wall
    summary["steps_per_second"] = total / wall if wall > 0 else float("nan")
    summary["strobe_period_detected"] = _detect_period(camera)
    tracks = analyzer.tracker.trajectories()
    summary["n_tip_tracks_died"] = sum(1 for tr in tracks if not tr["alive"])
    log.info("pattern k=%d: %d steps in %.1f s", p.k, total, wall)
    return PatternResult(
        params=p,
        times=np.array(times),
        fields=np.stack(fields),
        strobe_cycles=cycles,
        strobe_fields=strobe_fields,
        camera=camera,
        summary=summary,
        tracks=tracks,
    )


def _units(summary: dict[str, Any], p: PatternParams, f: float | None) -> dict[str, Any]:
    """Rates and speeds in drive cycles, metres and (when f is known) Hz.

    The summary's rates are per tau and its speeds in ell/tau; one drive cycle lasts
    ``p.cycle_time`` tau and one ell is ``p.length_unit`` m, so

    - rate per cycle = rate (1/tau) * cycle_time (tau/cycle),
    - speed per cycle = speed (ell/tau) * length_unit (m/ell) * cycle_time (tau/cycle),
    - per second = per cycle * f (cycles/s).
    """
    rot = summary["rotation_frequency"]
    speed = summary["mean_front_speed"]
    per_cycle = speed * p.length_unit * p.cycle_time
    out: dict[str, Any] = {
        "length_unit_m": p.length_unit,
        "cycle_time_tau": p.cycle_time,
        "rotation_frequency_per_cycle": rot * p.cycle_time,
        "mean_front_speed_m_per_cycle": per_cycle,
    }
    if f is not None:
        out["drive_frequency_hz"] = f
        out["rotation_frequency_hz"] = rot * p.cycle_time * f
        out["mean_front_speed_m_per_s"] = per_cycle * f
    return out


def _detect_period(camera: np.ndarray) -> int | None:
    """Period found by the experiment tools' strobe detector on the camera images, if present."""
    try:
        from ..experiment import strobe_period
    except ImportError:  # pragma: no cover - experiment tools absent
        return None
    try:
        k, _conf = strobe_period(camera, max_period=6)
    except (ValueError, TypeError) as exc:  # pragma: no cover - defensive
        log.warning("strobe_period failed on the camera images: %s", exc)
        return None
    return None if k is None else int(k)


def strobe_figure(result: PatternResult, path: str | os.PathLike) -> Path:
    """PNG of k consecutive stroboscopic frames, the domains with tips and trajectories.

    Parameters
    ----------
    result : PatternResult
        A finished run.
    path : str or os.PathLike
        Output ``.png``.

    Returns
    -------
    pathlib.Path
        The written file.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from wetgranular.patterns import PatternParams, simulate
    >>> from wetgranular.patterns.run import strobe_figure
    >>> p = PatternParams.default(2, grid_size=32, box=16.0, radius="none", t_end=2.0)
    >>> result = simulate(p, n_saves=2, n_strobe=4)
    >>> strobe_figure(result, Path(tempfile.mkdtemp()) / "strobe.png").name
    'strobe.png'
    """
    from ..plotting.figure import close_figure, new_figure, save_figure

    p = result.params
    k = p.k
    x, _y = result.coords
    half = p.box / 2
    ext = (-half, half, -half, half)
    scale = p.length_unit * 100  # cm per ell
    ext_cm = tuple(e * scale for e in ext)
    heights = result.strobe
    mask = inside(p.box, p.grid_size, p.radius)
    ncols = k + 1
    w = 7.0 / ncols  # page-wide whatever k
    fig, axes = new_figure((7.0, 0.95 * w + 0.85), 1, ncols, layout="constrained")
    vmax = float(np.max(np.abs(heights[:k][:, mask]))) or 1.0
    for j in range(k):
        ax = axes[j]
        img = np.where(mask, heights[j], np.nan)
        ax.imshow(img, origin="lower", extent=ext_cm, cmap="gray", vmin=-vmax, vmax=vmax)
        ax.set_title(f"cycle j = {result.strobe_cycles[j]}  (phase 2\u03c0j/{k})", fontsize=7)
        ax.set_xlabel("x (cm)")
    axes[0].set_ylabel("y (cm)")
    ax = axes[k]
    a = result.strobe_fields[0]
    lab = label_domains(a, k, mask=mask).astype(float)
    lab[lab < 0] = np.nan
    ax.imshow(lab, origin="lower", extent=ext_cm, cmap="viridis", vmin=0, vmax=max(k - 1, 1))
    for tr in result.tracks:
        if tr["alive"] and len(tr["t"]):
            ax.plot(
                np.asarray(tr["x"]) * scale, np.asarray(tr["y"]) * scale, "-", lw=0.8, color="w"
            )
            ax.plot(
                tr["x"][-1] * scale,
                tr["y"][-1] * scale,
                "o",
                ms=4,
                color="r" if tr["charge"] > 0 else "c",
            )
    s = result.summary
    rot = s["rotation_frequency"]
    title = f"domains, tips: {s['n_tips']}"
    if math.isfinite(rot):
        title += f", f_rot = {rot:.3g}/\u03c4"
    ax.set_title(title, fontsize=7)
    ax.set_xlabel("x (cm)")
    fig.suptitle(
        f"{k}:1 forced CGLE, t = {p.t_end:g} \u03c4, mean front speed "
        f"{s['mean_front_speed']:.3g} \u2113/\u03c4",
        fontsize=8,
    )
    try:
        save_figure(fig, path)
    finally:
        close_figure(fig)
    return Path(path)


def write_outputs(
    result: PatternResult,
    out: str | os.PathLike,
    *,
    movie: str = "gif",
    fields: str = "nc",
    extra_attrs: dict[str, Any] | None = None,
) -> dict[str, str]:
    """Write all outputs of a run into the folder ``out`` (created if missing).

    Files: ``strobe.png`` (k consecutive stroboscopic frames + domains and tips),
    ``strobe.tif`` (stroboscopic heights of consecutive cycles, uint16), ``camera.tif``
    (synthetic camera images with bright kinks and noise), ``movie.gif``/``movie.mp4``
    (camera images at every k-th cycle through the run), ``fields.nc``/``fields.zarr``
    (A at the save times), ``tips.csv`` (trajectories of the ``n_tips`` tips alive at the
    end, one row per tip and analysis snapshot), ``summary.json``.

    Returns
    -------
    dict
        Output kind -> path.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from wetgranular.patterns import PatternParams, simulate, write_outputs
    >>> p = PatternParams.default(2, grid_size=32, box=16.0, radius="none", t_end=2.0)
    >>> result = simulate(p, n_saves=2, n_strobe=4)
    >>> written = write_outputs(result, Path(tempfile.mkdtemp()) / "k2")
    >>> sorted(written)
    ['camera_tiff', 'fields', 'movie', 'png', 'strobe_tiff', 'summary', 'tips']
    """
    if movie not in ("gif", "mp4"):
        raise InputError(f"movie={movie!r} is not allowed: gif or mp4")
    if fields not in ("nc", "zarr"):
        raise InputError(f"fields={fields!r} is not allowed: nc or zarr")
    from ..base.io import output_folder

    with output_folder(out) as folder:
        return _write_outputs(result, folder, movie, fields, extra_attrs)


def _write_outputs(result, out: Path, movie: str, fields: str, extra_attrs) -> dict[str, str]:
    from ..base.version import __version__
    from .io import (
        to_uint8,
        write_fields,
        write_json,
        write_movie,
        write_tiff_stack,
        write_tracks_csv,
    )
    from .render import camera_image

    p = result.params
    paths: dict[str, str] = {}
    paths["png"] = str(strobe_figure(result, out / "strobe.png"))
    h = result.strobe
    mask = inside(p.box, p.grid_size, p.radius)
    hmax = float(np.max(np.abs(h[:, mask]))) or 1.0
    hs = np.where(mask, 0.5 + 0.5 * h / hmax, 0.0)
    desc = f"wetgranular pattern k={p.k} cycles {result.strobe_cycles[0]}.."
    paths["strobe_tiff"] = str(write_tiff_stack(out / "strobe.tif", hs, description=desc))
    paths["camera_tiff"] = str(
        write_tiff_stack(out / "camera.tif", result.camera, description=desc + " camera")
    )
    frames = []
    for t, a in zip(result.times, result.fields, strict=False):
        j = p.k * int(round(t / (p.k * p.cycle_time)))
        frames.append(camera_image(a, j, p.k, box=p.box, radius=p.radius))
    paths["movie"] = str(write_movie(out / f"movie.{movie}", to_uint8(np.stack(frames), 0, 1)))
    x, y = result.coords
    attrs = p.to_attrs()
    attrs.update(
        wetgranular_version=__version__,
        equation="dA/dt = (mu+i nu)A + (1+i alpha) lap A - (1+i beta)|A|^2 A "
        "+ gamma conj(A)^(k-1)",
        length_unit="ell",
        time_unit="tau",
    )
    attrs.update(extra_attrs or {})
    paths["fields"] = str(
        write_fields(out / f"fields.{fields}", result.times, result.fields, x, y, attrs)
    )
    paths["tips"] = str(write_tracks_csv(out / "tips.csv", result.tracks))
    summary = dict(result.summary)
    summary["files"] = dict(paths)
    summary["params"] = p.to_attrs()
    summary["files"]["summary"] = str(out / "summary.json")
    from ..base.io import json_document

    write_json(out / "summary.json", json_document(summary, "pattern"))
    paths["summary"] = str(out / "summary.json")
    return paths
