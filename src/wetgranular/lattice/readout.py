"""The lab's own tools read the lattice: camera-like stacks from a lattice's height field.

Both routes (the lattice of coupled columns, :func:`~wetgranular.lattice.model.run_lattice`,
and the coupled-map lattice, :func:`~wetgranular.lattice.cml.run_cml`) produce the same
two fields: the height of every column above the bottom once per cycle at the strobe phase
(``strobe``) and at ``frames_per_cycle`` phases of the last cycles (``phase``).  A
:class:`LatticeMovie` holds them, from a run (:func:`movie_from_run`) or from the
``fields.nc|zarr`` file either route writes (:func:`movie_from_fields`); :func:`render`
turns heights into camera frames; :func:`read_back` hands them to the experiment's
:func:`~wetgranular.experiment.strobe_period` and
:func:`~wetgranular.experiment.mobility_stack`, exactly as for a camera recording.

The rendering (the only rule added here): every column is ``px`` x ``px`` pixels showing

    I = 0.35 + 0.3 (h - <h>) / L + 0.15 T(x, y + d_px h / d) + noise

with ``T`` a bead texture of bead-sized blobs (:func:`wetgranular.experiment.synthetic.
bead_texture`, scaled to [-1, 1]), ``d_px`` the bead diameter in pixels and ``h / d`` the
column's height in bead diameters: the texture seen on a column is displaced by its height,
so a column at rest on a wall shows the same texture in consecutive frames (correlated:
"still" for ``mobility``) and one that moved by a bead diameter or more shows a new one
(decorrelated: "mobile"), the rule of the synthetic camera stacks
(:func:`~wetgranular.experiment.synthetic_stack` displaces the texture of its mobile regions).
Outside the container the image is 0.02.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError, bad_value

__all__ = [
    "LatticeMovie",
    "movie_from_run",
    "movie_from_fields",
    "render",
    "write_camera_stacks",
    "read_back",
    "swap_correlations",
]


@dataclass
class LatticeMovie:
    """Height fields of a lattice run, as a camera would film them.

    Attributes
    ----------
    strobe : numpy.ndarray
        Heights above the bottom at the strobe phase, one frame per cycle (cycles, N, N)
        (m), NaN outside the container.
    phase : numpy.ndarray
        Heights at ``frames_per_cycle`` phases per cycle (frames, N, N) (m); may be empty.
    frames_per_cycle : int
        Frames per cycle of ``phase``.
    spacing : float
        Column side a (m).
    bead_diameter : float
        Bead diameter d (m).
    scale : float
        Height scale of the brightness (m), the free height L = H - h.
    f : float
        Drive frequency (Hz).
    route : str
        ``lattice`` or ``cml``.
    """

    strobe: np.ndarray
    phase: np.ndarray
    frames_per_cycle: int
    spacing: float
    bead_diameter: float
    scale: float
    f: float
    route: str = "lattice"

    def __repr__(self) -> str:
        return (
            f"LatticeMovie({self.route}, {self.strobe.shape[0]} strobe frames, "
            f"{self.phase.shape[0]} phase frames at {self.frames_per_cycle}/cycle, "
            f"{self.strobe.shape[1]}x{self.strobe.shape[2]} columns)"
        )


def movie_from_run(run: Any) -> LatticeMovie:
    """The :class:`LatticeMovie` of a lattice run of either route.

    ``run`` is a :class:`~wetgranular.lattice.model.LatticeRun` or a
    :class:`~wetgranular.lattice.cml.CmlRun`.
    """
    route = getattr(run, "route", "lattice")
    fpc = run.frames_per_cycle if route == "cml" else run.lattice.frames_per_cycle
    phase = run.geo.to_grid(np.asarray(run.phase_frames, dtype=float))
    return LatticeMovie(
        strobe=np.asarray(run.strobe_grid(), dtype=float),
        phase=phase,
        frames_per_cycle=int(fpc),
        spacing=float(run.geo.spacing),
        bead_diameter=float(run.params.bead_diameter),
        scale=float(run.params.L),
        f=float(run.f),
        route=route,
    )


def movie_from_fields(path: str | os.PathLike) -> LatticeMovie:
    """Read the ``fields.nc|zarr`` of either route into a :class:`LatticeMovie`.

    Needs the variables ``height`` (cycle, y, x) and, for the phase frames,
    ``phase_height`` (phase_time, y, x) in metres, and the attributes ``f_hz``,
    ``bead_diameter`` and ``lattice_spacing_m``; the height scale is the attribute
    ``free_height_m`` if present, else computed from the parameters stored in the file.

    Raises
    ------
    InputError
        The file is missing, unreadable or lacks one of these.
    """
    import xarray as xr

    p = Path(path)
    if not p.exists():
        raise InputError(f"fields={str(p)!r} is not allowed: no such file or folder")
    try:
        ds = xr.open_zarr(p, consolidated=False) if p.suffix == ".zarr" else xr.open_dataset(p)
    except Exception as exc:  # noqa: BLE001 - any reader error is a bad input
        raise InputError(f"fields={str(p)!r} is not allowed: cannot read it ({exc})") from None
    with ds:
        for name in ("height",):
            if name not in ds:
                raise InputError(f"fields={str(p)!r} is not allowed: no variable {name!r}")
        for key in ("f_hz", "bead_diameter", "lattice_spacing_m"):
            if key not in ds.attrs:
                raise InputError(f"fields={str(p)!r} is not allowed: no attribute {key!r}")
        strobe = np.asarray(ds["height"].values, dtype=float)
        if "phase_height" in ds:
            phase = np.asarray(ds["phase_height"].values, dtype=float)
            t = np.asarray(ds["phase_time"].values, dtype=float)
            fpc = int(round(1.0 / float(np.median(np.diff(t))))) if t.size > 1 else 1
        else:
            phase = np.zeros((0,) + strobe.shape[1:])
            fpc = 1
        attrs = dict(ds.attrs)
    scale = attrs.get("free_height_m")
    if scale is None:
        scale = _free_height(attrs)
    return LatticeMovie(
        strobe=strobe,
        phase=phase,
        frames_per_cycle=fpc,
        spacing=float(attrs["lattice_spacing_m"]),
        bead_diameter=float(attrs["bead_diameter"]),
        scale=float(scale),
        f=float(attrs["f_hz"]),
        route=str(attrs.get("route", "lattice")),
    )


def _free_height(attrs: dict) -> float:
    """Free height L = H - h from the parameters stored in a fields file."""
    from ..model.params import Params

    names = {f for f in Params.__dataclass_fields__}
    kw = {k: v for k, v in attrs.items() if k in names and v != "derived"}
    try:
        return float(Params(**kw).L)
    except Exception:  # noqa: BLE001 - an incomplete parameter set: a plain fallback
        return float(np.nanmax(attrs.get("container_height", 0.01)))


def render(
    heights: np.ndarray,
    *,
    scale: float,
    bead_diameter: float,
    spacing: float,
    px: int = 4,
    noise: float = 0.01,
    rng: int | np.random.Generator | None = 0,
) -> np.ndarray:
    """Camera frames (frames, N px, N px) in [0, 1] of lattice heights (frames, N, N) (m).

    See the module docstring for the rule.  ``px`` pixels per column (the bead diameter in
    pixels is ``px d / a``, at least 1), ``noise`` the standard deviation of the camera
    noise (intensity).
    """
    from ..experiment.synthetic import bead_texture

    h = np.asarray(heights, dtype=float)
    if h.ndim != 3:
        raise bad_value("heights", f"shape {h.shape}", "(frames, N, N)")
    if isinstance(px, bool) or not isinstance(px, (int, np.integer)) or px < 1:
        raise bad_value("px", px, "a whole number of pixels per column >= 1")
    gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    nf, ny, nx = h.shape
    bead_px = max(1.0, px * bead_diameter / spacing)
    hmax = float(np.nanmax(h)) if np.any(np.isfinite(h)) else 0.0
    shift_max = int(math.ceil(bead_px * max(hmax, 0.0) / bead_diameter)) + 1
    M, N = ny * px, nx * px
    tex = bead_texture((M + shift_max, N), bead_px, gen)
    inside = np.isfinite(h)
    mean = float(np.nanmean(h)) if np.any(inside) else 0.0
    rows = np.arange(M)
    out = np.empty((nf, M, N), dtype=np.float32)
    for t in range(nf):
        ht = np.nan_to_num(h[t])
        big = np.repeat(np.repeat(ht, px, axis=0), px, axis=1)
        shift = np.rint(bead_px * np.clip(big, 0.0, None) / bead_diameter).astype(np.int64)
        shift = np.minimum(shift, shift_max - 1)
        tx = tex[rows[:, None] + shift, np.arange(N)[None, :]]
        img = 0.35 + 0.3 * (big - mean) / scale + 0.15 * tx
        if noise > 0:
            img = img + noise * gen.standard_normal(img.shape)
        ins = np.repeat(np.repeat(inside[t], px, axis=0), px, axis=1)
        out[t] = np.clip(np.where(ins, img, 0.02), 0.0, 1.0)
    return out


def write_camera_stacks(
    movie: LatticeMovie, out: str | os.PathLike, *, px: int = 4, noise: float = 0.01
) -> dict[str, str]:
    """Write ``camera.tif`` (one frame per cycle) and ``camera_phases.tif`` into ``out``.

    Both are 16-bit TIFF stacks of :func:`render` (the experiment's TIFF writer,
    :func:`wetgranular.patterns.io.write_tiff_stack`), readable by ``wetgranular strobe``
    (``--frames-per-cycle 1``) and ``wetgranular mobility`` (``--frames-per-cycle``
    ``movie.frames_per_cycle``, ``--bead-px`` the returned ``bead_px``).
    """
    from ..patterns.io import write_tiff_stack

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    kw = dict(scale=movie.scale, bead_diameter=movie.bead_diameter, spacing=movie.spacing, px=px)
    paths = {}
    cam = render(movie.strobe, noise=noise, rng=0, **kw)
    desc = f"wetgranular lattice ({movie.route}) f={movie.f:g}Hz, one frame per cycle"
    paths["camera_tiff"] = str(write_tiff_stack(out / "camera.tif", cam, description=desc))
    if movie.phase.shape[0]:
        pc = render(movie.phase, noise=noise, rng=1, **kw)
        paths["camera_phases_tiff"] = str(
            write_tiff_stack(
                out / "camera_phases.tif",
                pc,
                description=f"{desc[:-20]}{movie.frames_per_cycle} frames per cycle",
            )
        )
    paths["bead_px"] = str(max(1, int(round(px * movie.bead_diameter / movie.spacing))))
    return paths


def swap_correlations(maps: np.ndarray, k: int = 2) -> tuple[float, float]:
    """Correlation of per-cycle maps with the next cycle's and with the one k cycles later.

    The time mean of every pixel is removed first; then r_1 is the Pearson correlation of
    all pairs (M_c, M_{c+1}) and r_k of (M_c, M_{c+k}).  Regions that swap every cycle
    give r_1 close to -1 and r_2 close to +1.
    """
    m = np.asarray(maps, dtype=float)
    if m.ndim != 3 or m.shape[0] < k + 1:
        raise bad_value("maps", f"shape {m.shape}", f"(cycles >= {k + 1}, M, N)")
    d = m - m.mean(axis=0, keepdims=True)

    def corr(lag: int) -> float:
        a, b = d[:-lag].ravel(), d[lag:].ravel()
        den = math.sqrt(float(np.dot(a, a)) * float(np.dot(b, b)))
        return float(np.dot(a, b) / den) if den > 0 else float("nan")

    return corr(1), corr(k)


def read_back(
    movie: LatticeMovie,
    *,
    px: int = 4,
    noise: float = 0.01,
    max_period: int = 6,
    normalized: bool = True,
) -> dict[str, Any]:
    """The experiment's tools on a lattice movie: strobe period k and per-cycle mobility.

    Returns
    -------
    dict
        ``strobe_k`` and ``strobe_confidence`` (:func:`~wetgranular.experiment.
        strobe_period` on the rendered strobe frames), ``bead_px``, and when the movie has
        phase frames ``mobility_maps`` (cycles, M, N) (one map per cycle from
        :func:`~wetgranular.experiment.mobility_stack` with ``per_cycle``), and the swap
        correlations ``mobility_r1`` and ``mobility_rk`` (lag 1 and lag k = max(2, strobe_k),
        :func:`swap_correlations`).
    """
    from ..experiment.mobility import mobility_stack
    from ..experiment.strobe import strobe_period

    kw = dict(scale=movie.scale, bead_diameter=movie.bead_diameter, spacing=movie.spacing, px=px)
    cam = render(movie.strobe, noise=noise, rng=0, **kw)
    P = max(1, min(max_period, cam.shape[0] - 1))
    k, conf = strobe_period(cam, P)
    bead_px = max(1, int(round(px * movie.bead_diameter / movie.spacing)))
    res: dict[str, Any] = {
        "strobe_k": int(k),
        "strobe_confidence": float(conf),
        "bead_px": bead_px,
    }
    if movie.phase.shape[0] >= 2 * movie.frames_per_cycle:
        pc = render(movie.phase, noise=noise, rng=1, **kw)
        maps = mobility_stack(
            pc,
            bead_px,
            frames_per_cycle=movie.frames_per_cycle,
            per_cycle=True,
            normalized=normalized,
            workers=1,
        )
        res["mobility_maps"] = maps
        kk = max(2, int(k))
        if maps.shape[0] >= kk + 1:
            r1, rk = swap_correlations(maps, kk)
            res["mobility_r1"], res["mobility_rk"] = r1, rk
    return res
