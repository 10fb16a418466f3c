"""All cases' profiles in one (case, z) dataset, with V, M, mu_pw as coordinates along case."""

from __future__ import annotations

import numpy as np
import xarray as xr


def combine(per_case: dict[str, xr.Dataset], run_warnings: dict[str, list[str]] | None = None) -> xr.Dataset:
    """``per_case`` maps case id -> profile dataset (as written by the reduce step);
    ``run_warnings``: case id -> what its run's checks flagged (analysis/run_health.py), kept as
    the variable of that name so that the regimes table and the figures can say it.

    Profiles of different heights are aligned on the union of slice centres (NaN where a case
    has no slice); the force-orientation PDFs keep their own dims.
    """
    names = list(per_case)
    datasets = []
    for cid in names:
        ds = per_case[cid].drop_vars("z_bounds", errors="ignore")
        ds = ds.expand_dims(case=[cid])
        ds = ds.assign_coords(V=("case", [float(per_case[cid].attrs["V"])]),
                              M=("case", [float(per_case[cid].attrs["M"])]),
                              mu_pw=("case", [float(per_case[cid].attrs["mu_pw"])]))
        datasets.append(ds)
    out = xr.concat(datasets, dim="case", join="outer", combine_attrs="drop_conflicts")
    out["case"].attrs.update(long_name="case id (V~, M~, mu_pw)")
    out["V"].attrs.update(units="1", long_name="bottom wall velocity V / sqrt(g d)")
    out["M"].attrs.update(units="1", long_name="top wall mass M / (N m)")
    out["mu_pw"].attrs.update(units="1", long_name="grain-sidewall friction coefficient")
    for name in out.data_vars:  # concat keeps the first dataset's attrs; make sure they exist
        first = per_case[names[0]]
        if name in first:
            out[name].attrs = dict(first[name].attrs)
    for name in ("z", "pdf_height", "angle"):
        out[name].attrs = dict(per_case[names[0]][name].attrs)
        out[name].attrs.pop("bounds", None)
    if run_warnings is None:
        return out
    text = ["; ".join(run_warnings.get(c, [])) for c in names]
    out["run_warnings"] = ("case", np.array(text, dtype=object))
    out["run_warnings"].attrs.update(long_name="what the case's run flagged (analysis/run_health.py); "
                                               "empty: nothing")
    return out


def encoding(ds: xr.Dataset) -> dict:
    """No fill value on coordinates (CF); compact floats."""
    enc = {name: {"_FillValue": None} for name in ds.coords
           if np.issubdtype(ds[name].dtype, np.floating)}
    if "z_bounds" in ds:
        enc["z_bounds"] = {"_FillValue": None}  # CF: boundary variables carry no fill value
    return enc
