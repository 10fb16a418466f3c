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


# units (reduced: io/cf.py) and long names of a packing's arrays
PACKING_META = {
    "positions": ("d", "grain centre"), "radii": ("d", "grain radius"),
    "velocities": ("sqrt(g d)", "grain velocity"),
    "angular_velocities": ("sqrt(g / d)", "grain angular velocity"),
    "bottom_positions": ("d", "centre of a sphere of the bumpy bottom wall"),
    "bottom_radii": ("d", "radius of a sphere of the bumpy bottom wall"),
    "top_positions": ("d", "centre of a sphere of the bumpy top wall"),
    "top_radii": ("d", "radius of a sphere of the bumpy top wall"),
    "reference_load": ("1", "top wall mass / (N m) the packing was prepared under"),
    "box_lx": ("d", "periodic length of the box along x"),
    "box_ly": ("d", "distance between the sidewalls (y)"),
    "rest_sink_rate": ("sqrt(g d)", "top wall sink rate reached at the end of the rest stage"),
    "rest_time": ("sqrt(d / g)", "duration of the rest stage"),
    "rest_reached": ("1", "1 if the rest criterion was met"),
    "rest_mean_speed": ("sqrt(g d)", "grains' mean speed at the end of the rest stage"),
}


def box_of(record) -> tuple[float, float]:
    """(l_x, l_y) in d of a packing, a final state or a raw or profile file's attributes: the
    periodic length along x and the sidewall gap, which every writer stores as numbers. A record
    without them is refused, so that a study that varies the box cannot be reduced with the
    paper's 20 x 10 d by mistake."""
    try:
        return float(record["box_lx"]), float(record["box_ly"])
    except KeyError:
        raise ValueError("the record has no box size (box_lx, box_ly); it was written by a version "
                         "before the box was stored: prepare or run it again") from None


def packing_dataset(packing: dict, attrs: dict | None = None) -> xr.Dataset:
    """A packing (prepare's mapping of arrays) as the dataset its NetCDF file holds."""
    from wallfriction.io.cf import conform

    def dims(name, value):
        base = PACKING_DIMS.get(name)
        return () if base is None else (base, "xyz")[: np.ndim(value)]

    ds = xr.Dataset({k: (dims(k, v), np.asarray(v)) for k, v in packing.items()})
    for name, (units, long_name) in PACKING_META.items():
        if name in ds:
            ds[name].attrs.update(units=units, long_name=long_name)
    if "xyz" in ds.dims:
        ds = ds.assign_coords(xyz=("xyz", ["x", "y", "z"], {"long_name": "component"}))
    ds.attrs.update(attrs or {})
    return conform(ds, title="Shear-cell packing: grains and bumpy walls")


def write_packing(packing: dict, path, attrs: dict | None = None) -> None:
    with atomic_path(path) as tmp:
        packing_dataset(packing, attrs).to_netcdf(tmp, engine="netcdf4")


def read_packing(path) -> dict:
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return {k: ds[k].values for k in ds.data_vars}


def read_packing_spec(path) -> str:
    """The preparation a packing file was made with (its ``packing_spec`` attribute, JSON:
    N, seed, walls...), or "unknown" for a file that has none (a sheared state)."""
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return str(ds.attrs.get("packing_spec", "unknown"))
