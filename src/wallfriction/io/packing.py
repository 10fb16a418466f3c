"""Packing files: the grains and walls that a case starts from (prepare's output, or a run's
final state), one NetCDF file of named arrays."""

from __future__ import annotations

import numpy as np
import xarray as xr

from wallfriction.io.atomic import atomic_path

PACKING_DIMS = {"positions": "grain", "radii": "grain", "velocities": "grain",
                "angular_velocities": "grain", "bottom_positions": "bottom_sphere",
                "bottom_radii": "bottom_sphere", "top_positions": "top_sphere",
                "top_radii": "top_sphere"}


def packing_dataset(packing: dict, attrs: dict | None = None) -> xr.Dataset:
    """A packing (prepare's mapping of arrays) as the dataset its NetCDF file holds."""
    def dims(name, value):
        base = PACKING_DIMS.get(name)
        return () if base is None else (base, "xyz")[: np.ndim(value)]

    ds = xr.Dataset({k: (dims(k, v), np.asarray(v)) for k, v in packing.items()})
    ds.attrs.update(attrs or {})
    return ds


def write_packing(packing: dict, path, attrs: dict | None = None) -> None:
    with atomic_path(path) as tmp:
        packing_dataset(packing, attrs).to_netcdf(tmp, engine="netcdf4")


def read_packing(path) -> dict:
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return {k: ds[k].values for k in ds.data_vars}
