"""Sweep storage that loses nothing: chunked zarr checkpoints, resume, atomic outputs.

Layout while a sweep runs (``OUT`` is the final path, ``diag.zarr`` or ``diag.nc``)::

    .OUT.partial/            hidden folder beside OUT
        store.zarr/          the dataset, one zarr chunk per block of frequencies
        done/00012           empty marker, written after block 12's data is on disk

Only the process that runs the sweep (the client) writes.  A block's marker is created after
its chunk has been written, so a crash at any moment leaves either a complete chunk with its
marker, or a chunk that will be recomputed.  When every block is done the zarr store is
moved to OUT (zarr output; an existing store is swapped: old aside, new in, old deleted, so
OUT always holds one complete store), or written to a temporary NetCDF file (h5netcdf) renamed
to OUT (NetCDF output), all through :mod:`wetgranular.base.io`; the partial folder is then
removed.  Nothing ever appears under OUT until it is complete, and a later run repairs an
interrupted swap and removes the temporary files of a killed one
(:func:`wetgranular.base.io.recover`).

The dataset's ``attrs['wetgranular_sweep']`` holds a JSON signature (package name, the full
parameter set, the options and the grid); ``--resume`` refuses a store whose signature differs
or that has none (written by another program).
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import shutil
from pathlib import Path

import numpy as np

from ..base.errors import InputError

log = logging.getLogger(__name__)

__all__ = ["SweepStore", "signature", "read_dataset", "SIGNATURE_ATTR"]

SIGNATURE_ATTR = "wetgranular_sweep"


def _grid_digest(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a, dtype="<f8").tobytes()).hexdigest()[:32]


def signature(params_dict: dict, options: dict, f: np.ndarray, gamma: np.ndarray) -> str:
    """JSON signature identifying a sweep (parameters, options, grid).

    Examples
    --------
    >>> import numpy as np
    >>> from wetgranular.sweep.store import signature
    >>> f, gamma = np.array([60.0]), np.array([10.0, 20.0])
    >>> s = signature({"mass": 0.113}, {"rupture": "willett"}, f, gamma)
    >>> s == signature({"mass": 0.113}, {"rupture": "willett"}, f, gamma)
    True
    >>> s == signature({"mass": 0.096}, {"rupture": "willett"}, f, gamma)
    False
    """
    return json.dumps(
        {
            "program": "wetgranular",
            "params": params_dict,
            "options": options,
            "f": {
                "n": int(f.size),
                "first": float(f[0]),
                "last": float(f[-1]),
                "sha256": _grid_digest(f),
            },
            "gamma": {
                "n": int(gamma.size),
                "first": float(gamma[0]),
                "last": float(gamma[-1]),
                "sha256": _grid_digest(gamma),
            },
        },
        sort_keys=True,
    )


def read_dataset(path: str | os.PathLike):
    """Open a sweep written by wetgranular (``.nc`` or ``.zarr``), loaded into memory.

    Raises
    ------
    InputError
        If the file cannot be read or was not written by wetgranular.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import wetgranular as wg
    >>> from wetgranular.sweep.diagram import read_dataset
    >>> path = Path(tempfile.mkdtemp()) / "d.zarr"
    >>> _ = wg.diagram(wg.preset("A"), f=[60.0], gamma=[10.0, 20.0], out=path)
    >>> ds = read_dataset(path)
    >>> ds["stick_period"].values.tolist()
    [[2, 4]]
    >>> ds.attrs["wetgranular_version"] == wg.__version__
    True
    """
    import xarray as xr

    from ..base.io import check_input

    p = Path(path)
    check_input(p, "file", folder=True)
    try:
        if p.is_dir():
            ds = xr.open_zarr(p, consolidated=False).load()
        else:
            with xr.open_dataset(p, engine="h5netcdf") as src:
                ds = src.load()
    except Exception as exc:  # noqa: BLE001 - any reader failure is a bad file for the user
        raise InputError(
            f"file={str(p)!r} is not allowed: not a readable NetCDF/zarr dataset "
            f"({type(exc).__name__})"
        ) from None
    if SIGNATURE_ATTR not in ds.attrs:
        raise InputError(
            f"file={str(p)!r} is not allowed: it was not written by wetgranular "
            f"(no {SIGNATURE_ATTR!r} attribute)"
        )
    from .blocks import VARIABLES

    missing = [v for v in (*VARIABLES, "f", "gamma") if v not in ds.variables]
    if missing:
        raise InputError(
            f"file={str(p)!r} is not allowed: not a complete wetgranular diagram (no "
            + ", ".join(repr(m) for m in missing)
            + ")"
        )
    return ds


class SweepStore:
    """Checkpointed zarr store of one sweep (see the module docstring).

    Parameters
    ----------
    out : path
        Final output path (``.zarr`` folder or ``.nc`` file).
    template : xarray.Dataset
        Dataset with lazy (dask) zeros for every variable, coordinates and attrs.
    nblocks : int
        Number of blocks.
    resume : bool
        Continue an existing partial sweep with the same signature.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import wetgranular as wg
    >>> folder = Path(tempfile.mkdtemp())
    >>> _ = wg.diagram(wg.preset("A"), f=[50.0, 60.0], gamma=[10.0, 20.0], out=folder / "d.nc")
    >>> sorted(p.name for p in folder.iterdir())
    ['d.nc']
    """

    def __init__(self, out: str | os.PathLike, template, nblocks: int, *, resume: bool):
        from ..base.io import check_output, recover

        self.out = Path(out)
        check_output(
            self.out, "out", suffixes=(".zarr", ".nc"), directory=self.out.suffix == ".zarr"
        )
        recover(self.out)
        folder = self.out.parent if str(self.out.parent) else Path(".")
        self.partial = folder / f".{self.out.name}.partial"
        self.zpath = self.partial / "store.zarr"
        self.done_dir = self.partial / "done"
        self.nblocks = nblocks
        self.sig = template.attrs[SIGNATURE_ATTR]
        self.already_complete = False
        self.created = False  # this run made the partial store (a full disk removes it)
        if resume and self.partial.exists():
            self._check_signature(self.zpath)
            log.info("resuming %s: %d of %d blocks done", self.out, len(self.done()), nblocks)
        elif resume and self.out.exists():
            self._check_signature(self.out)
            self.already_complete = True
            log.info("%s is already complete", self.out)
        else:
            if self.partial.exists():
                shutil.rmtree(self.partial)
            try:
                self.done_dir.mkdir(parents=True)
                encoding = {v: {"fill_value": None} for v in template.data_vars}
                template.to_zarr(
                    self.zpath, mode="w", compute=False, consolidated=False, encoding=encoding
                )
            except BaseException:  # Ctrl-C while the empty store is made: leave nothing
                shutil.rmtree(self.partial, ignore_errors=True)
                raise
            self.created = True
        from ..base.io import note_resumable

        self._note = note_resumable(self.kept)

    def kept(self) -> str | None:
        """What an interrupted sweep keeps for ``--resume`` (one phrase), or None."""
        n = len(self.done())
        if not n or not self.partial.exists():
            return None
        return f"{n} of {self.nblocks} blocks kept in {str(self.partial)!r}, rerun with --resume"

    def _check_signature(self, path: Path) -> None:
        import xarray as xr

        try:
            if path.is_dir():
                ds = xr.open_zarr(path, consolidated=False)
            else:
                ds = xr.open_dataset(path, engine="h5netcdf")
            sig = ds.attrs.get(SIGNATURE_ATTR)
            ds.close()
        except Exception:  # noqa: BLE001
            raise InputError(
                f"resume={str(path)!r} is not allowed: not a readable wetgranular sweep"
            ) from None
        if sig is None:
            raise InputError(
                f"resume={str(path)!r} is not allowed: it was not written by wetgranular"
            )
        if sig != self.sig:
            old = json.loads(sig)
            new = json.loads(self.sig)
            diff = sorted(
                k
                for k in set(old.get("params", {})) | set(new["params"])
                if old.get("params", {}).get(k) != new["params"].get(k)
            )
            diff += [k for k in ("options", "f", "gamma") if old.get(k) != new.get(k)]
            raise InputError(
                f"resume={str(path)!r} is not allowed: it holds a sweep with other "
                f"parameters/grid (differs in: {', '.join(diff) or 'signature'})"
            )

    def discard(self) -> None:
        """Remove the partial store (a failed sweep with no block done)."""
        from ..base.io import drop_note

        drop_note(getattr(self, "_note", None))
        shutil.rmtree(self.partial, ignore_errors=True)

    def _finished(self) -> None:
        from ..base.io import drop_note

        drop_note(getattr(self, "_note", None))
        shutil.rmtree(self.partial, ignore_errors=True)

    def done(self) -> set[int]:
        """Indices of the blocks already on disk."""
        if not self.done_dir.exists():
            return set()
        return {int(p.name) for p in self.done_dir.iterdir() if p.name.isdigit()}

    def write_block(self, index: int, i0: int, i1: int, data: dict[str, np.ndarray]) -> None:
        """Write block ``index`` (rows i0:i1), then its done-marker."""
        import zarr

        grp = zarr.open_group(str(self.zpath), mode="r+")
        for name, arr in data.items():
            grp[name][i0:i1, :] = arr
        marker = self.done_dir / f"{index:05d}"
        marker.touch()

    def finalize(self):
        """Move the complete store to the final path; return the loaded dataset."""
        import xarray as xr

        from ..base.io import after_commit, atomic_path, commit

        if self.already_complete:
            return read_dataset(self.out)
        missing = set(range(self.nblocks)) - self.done()
        if missing:
            raise RuntimeError(f"sweep incomplete: blocks {sorted(missing)[:5]} missing")
        ds = xr.open_zarr(self.zpath, consolidated=False).load()
        if self.out.suffix == ".zarr":
            from ..base.io import consolidate_zarr

            consolidate_zarr(self.zpath)  # xr.open_zarr opens it without a warning
            # inside an all-or-nothing command the move waits for its other outputs; if they
            # fail the store stays the checkpoint (keep), complete, for --resume
            commit(self.zpath, self.out, keep=True)
        else:
            with atomic_path(self.out) as tmp:
                ds.to_netcdf(tmp, engine="h5netcdf")
        after_commit(self._finished)
        return ds


def write_dataset(ds, out: str | os.PathLike) -> Path:
    """Write a complete dataset atomically to ``.nc`` (h5netcdf) or ``.zarr``.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import wetgranular as wg
    >>> from wetgranular.sweep.diagram import read_dataset, write_dataset
    >>> ds = wg.diagram(wg.preset("A"), f=[60.0], gamma=[10.0, 20.0])
    >>> path = write_dataset(ds, Path(tempfile.mkdtemp()) / "d.nc")
    >>> path.name
    'd.nc'
    >>> bool((read_dataset(path)["state"] == ds["state"]).all())
    True
    """
    from ..base.io import atomic_path

    out = Path(out)
    if out.suffix not in (".nc", ".zarr"):
        raise InputError(f"out={str(out)!r} is not allowed: use a .nc or .zarr path")
    with atomic_path(out, directory=out.suffix == ".zarr") as tmp:
        if out.suffix == ".nc":
            ds.to_netcdf(tmp, engine="h5netcdf")
        else:
            from ..base.io import write_zarr

            write_zarr(ds, tmp)
    return out
