"""Output files of a pattern run, each written with the package's atomic writer (``_io``).

* PNG figures (matplotlib),
* TIFF stacks of camera/strobe frames (tifffile, uint16, one page per cycle),
* animated GIF or MP4 movies (imageio; MP4 through imageio-ffmpeg),
* the complex field at save times as NetCDF (``.nc``, h5netcdf) or zarr (``.zarr``) with
  ``units``/``long_name`` attrs and the full parameter set,
* JSON summaries and CSV tip trajectories.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError
from ..base.io import atomic_path

__all__ = [
    "atomic_path",
    "write_tiff_stack",
    "write_movie",
    "write_fields",
    "read_fields",
    "write_json",
    "write_tracks_csv",
    "to_uint8",
]


def to_uint8(frames: np.ndarray, lo: float | None = None, hi: float | None = None) -> np.ndarray:
    """Scale float frames linearly to uint8 (``lo`` -> 0, ``hi`` -> 255; default min/max).

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.patterns.io import to_uint8
    >>> to_uint8(np.array([0.0, 0.5, 1.0])).tolist()
    [0, 127, 255]
    """
    f = np.asarray(frames, dtype=np.float64)
    lo = float(np.min(f)) if lo is None else lo
    hi = float(np.max(f)) if hi is None else hi
    scale = 255.0 / (hi - lo) if hi > lo else 0.0
    return np.clip((f - lo) * scale, 0, 255).astype(np.uint8)


def write_tiff_stack(
    path: str | os.PathLike, frames: np.ndarray, *, description: str = ""
) -> Path:
    """Write frames (cycles, M, N) in [0, 1] as a uint16 multi-page TIFF.

    Parameters
    ----------
    path : str or os.PathLike
        Output ``.tif`` file.
    frames : numpy.ndarray
        Float frames in [0, 1] (values outside are clipped).
    description : str
        Image description stored in the first page.

    Returns
    -------
    pathlib.Path
        The written file.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> import tifffile
    >>> from wetgranular.patterns.io import write_tiff_stack
    >>> frames = np.linspace(0, 1, 2 * 8 * 8).reshape(2, 8, 8)
    >>> path = write_tiff_stack(Path(tempfile.mkdtemp()) / "s.tif", frames)
    >>> frames = tifffile.imread(path)
    >>> frames.shape, frames.dtype, int(frames.max())
    ((2, 8, 8), dtype('uint16'), 65535)
    """
    import tifffile

    data = (np.clip(np.asarray(frames, dtype=np.float64), 0, 1) * 65535).astype(np.uint16)
    with atomic_path(path) as tmp:
        tifffile.imwrite(tmp, data, photometric="minisblack", description=description)
    return Path(path)


def write_movie(path: str | os.PathLike, frames: np.ndarray, *, fps: float = 10.0) -> Path:
    """Write uint8 frames (m, M, N) or (m, M, N, 3) as an animated GIF or an MP4.

    The format follows the suffix: ``.gif`` (imageio pillow plugin, looping) or ``.mp4``
    (imageio-ffmpeg, H.264; frame sides are padded to a multiple of 16).

    Returns
    -------
    pathlib.Path
        The written file.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> from wetgranular.patterns.io import write_movie
    >>> frames = (np.arange(3 * 16 * 16) % 256).astype(np.uint8).reshape(3, 16, 16)
    >>> path = write_movie(Path(tempfile.mkdtemp()) / "m.gif", frames, fps=5)
    >>> path.suffix, path.stat().st_size > 0
    ('.gif', True)
    """
    import imageio.v3 as iio

    path = Path(path)
    suffix = path.suffix.lower()
    frames = np.asarray(frames, dtype=np.uint8)
    if suffix == ".gif":
        with atomic_path(path) as tmp:
            iio.imwrite(tmp, frames, extension=".gif", duration=1000.0 / fps, loop=0)
    elif suffix == ".mp4":
        m, h, w = frames.shape[:3]
        ph, pw = (-h) % 16, (-w) % 16
        pad = [(0, 0), (0, ph), (0, pw)] + ([(0, 0)] if frames.ndim == 4 else [])
        frames = np.pad(frames, pad)
        if frames.ndim == 3:
            frames = np.repeat(frames[..., None], 3, axis=3)
        with atomic_path(path) as tmp:
            iio.imwrite(
                tmp,
                frames,
                plugin="FFMPEG",
                extension=".mp4",
                fps=fps,
                codec="libx264",
                macro_block_size=16,
            )
    else:
        raise InputError(f"movie={str(path)!r} is not allowed: use a .gif or .mp4 name")
    return path


def _dataset(
    times: np.ndarray, fields: np.ndarray, x: np.ndarray, y: np.ndarray, attrs: dict[str, Any]
):
    import xarray as xr

    ds = xr.Dataset(
        {
            "A_real": (("time", "y", "x"), np.real(fields).astype(np.float32)),
            "A_imag": (("time", "y", "x"), np.imag(fields).astype(np.float32)),
        },
        coords={"time": times, "y": y, "x": x},
    )
    ds["A_real"].attrs.update(units="1", long_name="real part of the complex amplitude A")
    ds["A_imag"].attrs.update(units="1", long_name="imaginary part of the complex amplitude A")
    ds["time"].attrs.update(units="tau", long_name="slow time of the amplitude equation")
    ds["x"].attrs.update(units="ell", long_name="x position (box centre at 0)")
    ds["y"].attrs.update(units="ell", long_name="y position (box centre at 0)")
    clean = {}
    for key, v in attrs.items():
        if isinstance(v, bool):
            v = int(v)
        if v is None or (isinstance(v, float) and not math.isfinite(v)):
            v = "none"
        clean[key] = v
    ds.attrs.update(clean)
    return ds


def write_fields(
    path: str | os.PathLike,
    times: np.ndarray,
    fields: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    attrs: dict[str, Any],
) -> Path:
    """Write the complex field at save times to NetCDF (``.nc``) or zarr (``.zarr``).

    Parameters
    ----------
    path : str or os.PathLike
        Output name; the suffix selects the format.
    times : numpy.ndarray
        Save times (tau), shape (m,).
    fields : numpy.ndarray
        Complex fields (m, ny, nx); stored as float32 real and imaginary parts.
    x, y : numpy.ndarray
        Coordinates (ell).
    attrs : dict
        Global attributes (parameters, package version, units).

    Returns
    -------
    pathlib.Path
        The written file or store.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> from wetgranular.patterns.container import coordinates
    >>> from wetgranular.patterns.io import read_fields, write_fields
    >>> x, y = coordinates(4.0, 4)
    >>> fields = np.ones((2, 4, 4), complex) * np.array([1.0, 1j])[:, None, None]
    >>> path = Path(tempfile.mkdtemp()) / "f.nc"
    >>> path = write_fields(path, np.array([0.0, 1.0]), fields, x, y, {"k": 2})
    >>> times, back, attrs = read_fields(path)
    >>> times.tolist(), complex(back[1, 0, 0]), attrs["k"]
    ([0.0, 1.0], 1j, np.int64(2))
    """
    path = Path(path)
    ds = _dataset(np.asarray(times, dtype=float), np.asarray(fields), x, y, attrs)
    if path.suffix == ".nc":
        with atomic_path(path) as tmp:
            ds.to_netcdf(tmp, engine="h5netcdf")
    elif path.suffix == ".zarr":
        with atomic_path(path, directory=True) as tmp:
            ds.to_zarr(tmp, mode="w", consolidated=False)
    else:
        raise InputError(f"fields={str(path)!r} is not allowed: use a .nc or .zarr name")
    return path


def read_fields(path: str | os.PathLike):
    """Read a field file written by :func:`write_fields`.

    Returns
    -------
    times : numpy.ndarray
        Save times (tau).
    fields : numpy.ndarray
        Complex fields (m, ny, nx).
    attrs : dict
        Global attributes.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> from wetgranular.patterns.container import coordinates
    >>> from wetgranular.patterns.io import read_fields, write_fields
    >>> x, y = coordinates(4.0, 4)
    >>> path = Path(tempfile.mkdtemp()) / "f.zarr"
    >>> path = write_fields(path, np.array([0.0]), np.ones((1, 4, 4), complex), x, y, {})
    >>> times, fields, attrs = read_fields(path)
    >>> fields.shape, fields.dtype
    ((1, 4, 4), dtype('complex64'))
    """
    import xarray as xr

    path = Path(path)
    if path.suffix == ".zarr":
        ds = xr.open_zarr(path, consolidated=False)
    else:
        ds = xr.open_dataset(path, engine="h5netcdf")
    with ds:
        a = ds["A_real"].values + 1j * ds["A_imag"].values
        return ds["time"].values, a, dict(ds.attrs)


def write_json(path: str | os.PathLike, obj: Any) -> Path:
    """Write ``obj`` as indented JSON (NaN/inf become null).

    Examples
    --------
    >>> import json
    >>> import math
    >>> import tempfile
    >>> from pathlib import Path
    >>> from wetgranular.patterns.io import write_json
    >>> summary = {"k": 3, "rotation_frequency": math.nan}
    >>> path = write_json(Path(tempfile.mkdtemp()) / "s.json", summary)
    >>> json.loads(path.read_text())
    {'k': 3, 'rotation_frequency': None}
    """

    def clean(x: Any) -> Any:
        if isinstance(x, dict):
            return {str(k): clean(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [clean(v) for v in x]
        if isinstance(x, np.ndarray):
            return clean(x.tolist())
        if isinstance(x, np.generic):
            return clean(x.item())
        if isinstance(x, float) and not math.isfinite(x):
            return None
        return x

    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(clean(obj), indent=2) + "\n")
    return Path(path)


def write_tracks_csv(path: str | os.PathLike, tracks: list[dict[str, Any]]) -> Path:
    """Write the trajectories of the tips alive at the end of the run as CSV.

    Columns ``track,charge,t_tau,x_ell,y_ell``: one row is one tip (phase singularity) seen
    at one analysis snapshot, at time t (tau) and position x, y (ell); ``track`` numbers the
    tips 0 .. n_tips - 1, so the file holds exactly the ``n_tips`` tips of the summary.
    Tracks that died during the run (transient defects, e.g. the short-lived singularities
    on the kinks of a k = 2 pattern) are left out; the summary counts them.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> from wetgranular.patterns.io import write_tracks_csv
    >>> track = {"charge": 1, "t": np.array([0.0, 1.0]), "x": np.array([0.0, 0.5]),
    ...          "y": np.array([0.0, 0.0]), "alive": True}
    >>> dead = dict(track, alive=False)
    >>> path = write_tracks_csv(Path(tempfile.mkdtemp()) / "tips.csv", [dead, track])
    >>> print(path.read_text().strip())
    track,charge,t_tau,x_ell,y_ell
    0,1,0,0,0
    0,1,1,0.5,0
    """
    lines = ["track,charge,t_tau,x_ell,y_ell"]
    for i, tr in enumerate([tr for tr in tracks if tr["alive"]]):
        for t, x, y in zip(tr["t"], tr["x"], tr["y"], strict=False):
            lines.append(f"{i},{tr['charge']},{t:.6g},{x:.6g},{y:.6g}")
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    return Path(path)
