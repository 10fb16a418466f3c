"""CF conventions for every NetCDF file the project writes.

Every quantity is in reduced units: lengths in d (the mean grain diameter), times in
sqrt(d / g), velocities in sqrt(g d), forces in m g, stresses in m g / d^2. UDUNITS has no such
units, and would read "d" as days and "g" as grams. So the convention is: a quantity in
reduced units has ``units = "1"`` (it is a number) and its unit of measure in
``reduced_units`` (for example "sqrt(g d)"); the global ``comment`` states this. Angles keep
their UDUNITS units ("rad", "1/rad").
"""

from __future__ import annotations

import xarray as xr

CONVENTIONS = "CF-1.10"
REFERENCES = ("R. Artoni and P. Richard, Effective Wall Friction in Wall-Bounded 3D Dense Granular "
              "Flows, Phys. Rev. Lett. 115, 158001 (2015), doi:10.1103/PhysRevLett.115.158001")
UNITS_COMMENT = ("Reduced units: d the mean grain diameter, g gravity, m the mass of a grain of "
                 "diameter d. A variable whose units are '1' is a number in the unit its "
                 "'reduced_units' attribute names (for example sqrt(g d) for a velocity); "
                 "without reduced_units it is dimensionless.")
UDUNITS_OK = {"1", "rad", "1/rad", "radian", "degree"}


def conform(ds: xr.Dataset, title: str, source: str | None = None, history: str = "") -> xr.Dataset:
    """``ds`` with CF attributes (changed in place and returned): reduced units moved to
    ``reduced_units``, a long_name on every variable, ``positive: up`` on z, and the global
    Conventions, title, source, references, history and comment."""
    from wallfriction.io.provenance import versions

    bounds = {str(ds[v].attrs["bounds"]) for v in ds.variables if "bounds" in ds[v].attrs}
    for name in list(ds.variables):
        var = ds[name]
        if name in bounds:  # set below, from its coordinate's
            continue
        attrs = var.attrs
        units = attrs.get("units")
        if units is not None and str(units) not in UDUNITS_OK:
            attrs["reduced_units"] = str(units)
            attrs["units"] = "1"
        if "units" not in attrs and var.dtype.kind == "f":
            attrs["units"] = "1"
        attrs.setdefault("long_name", name.replace("_", " "))
    if "z" in ds.coords:
        ds["z"].attrs.update(positive="up", axis="Z")
    for name in bounds:  # CF: a boundary variable's attributes must agree with its coordinate's
        owner = ds[_owner(ds, name)].attrs
        ds[name].attrs = {k: owner[k] for k in ("units", "reduced_units") if k in owner}
    ds.attrs.update(
        Conventions=CONVENTIONS, title=title, references=REFERENCES, comment=UNITS_COMMENT,
        source=source or f"wallfriction {versions()['wallfriction']} (non-smooth contact dynamics, "
        "Moreau-Jean time stepping, nonlinear Gauss-Seidel)",
    )
    if history:
        ds.attrs["history"] = history
    else:
        ds.attrs.setdefault("history", f"written by wallfriction {versions()['wallfriction']}")
    return ds


def _owner(ds: xr.Dataset, bounds_name: str) -> str:
    return next(v for v in ds.variables if ds[v].attrs.get("bounds") == bounds_name)
