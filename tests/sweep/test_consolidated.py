"""zarr stores are consolidated when finalised: ``xr.open_zarr`` opens them silently (issue 25)."""

import warnings

import numpy as np
import xarray as xr

import wetgranular as wg
from wetgranular.sweep.store import write_dataset


def _opens_silently(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        xr.open_zarr(path).close()


def test_diagram_store_and_written_dataset_are_consolidated(tmp_path):
    out = tmp_path / "d.zarr"
    ds = wg.diagram(wg.preset("A"), [40.0, 60.0], [0.0, 10.0, 20.0], out=out, progress=False)
    _opens_silently(out)
    assert (out / "zarr.json").exists()
    again = write_dataset(ds, tmp_path / "w.zarr")
    _opens_silently(again)
    assert np.array_equal(xr.open_zarr(again)["state"].values, ds["state"].values)
