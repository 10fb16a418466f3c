"""What the sidewall set did to a raw file sampled before 2026-12-22: its profiles with every
listed sidewall contact, against the same with the zero-force ones left out.

Until 2026-12-22 simulate's sampling (observe.plane_contacts) kept every sidewall contact of
the solver's list, open ones within the alert distance included, and those grains entered
v_x, v_z, T_x, T_z and the contact count of "grains in contact with a sidewall". The raw file
keeps each contact's force but not its gap, so here "in contact" is "carries a force": the new
sampling also keeps touching contacts at zero force (gap <= 0), rare in a sheared bed under
load. Prints per slice both versions of vx / V, sqrt(Tx) / V and the contacts per sample,
with the reference's where ``--ref`` gives its profile; the last line is one JSON object with
the largest changes over the slices up to ``--z-max``.

Usage: python benchmarks/sidewall_set.py RAW.nc [--ref LAMMPS_PROFILE.nc] [--z-max 20]
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import xarray as xr

from wallfriction.reduce.profiles import reduce_case


def without_open_contacts(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` with the sidewall contacts that carry no force left out of every sample."""
    keep = np.any(ds["side_force"].values != 0.0, axis=1)
    sample_of = np.repeat(np.arange(ds.sizes["sample"]), ds["side_count"].values)
    counts = np.bincount(sample_of[keep], minlength=ds.sizes["sample"])
    out = ds.isel(side_contact=np.flatnonzero(keep))
    out["side_count"] = (("sample",), counts.astype(ds["side_count"].dtype), ds["side_count"].attrs)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("raw")
    ap.add_argument("--ref", help="the reference's reduced profile, for comparison")
    ap.add_argument("--z-max", type=float, default=20.0)
    ap.add_argument("--width", type=float, default=2.0)
    args = ap.parse_args(argv)
    with xr.open_dataset(args.raw, engine="netcdf4") as ds:
        ds = ds.load()
    V = float(ds["V"])
    share_open = float(np.mean(np.all(ds["side_force"].values == 0.0, axis=1)))
    old = reduce_case(ds, width=args.width)
    new = reduce_case(without_open_contacts(ds), width=args.width)
    ref = xr.load_dataset(args.ref) if args.ref else None
    keep = old["z"].values <= args.z_max
    cols = ("vx/V", "sqrt(Tx)/V", "contacts")

    def row(p):
        return (p["vx"].values / V, np.sqrt(p["Tx"].values) / V, p["n_side_contacts"].values)

    print(f"open (zero-force) share of the listed sidewall contacts: {share_open:.3f}")
    print(f"{'z':>5} " + " ".join(f"{c + ' ' + w:>18}" for c in cols for w in ("all", "in contact", "ref")
                                  if w != "ref" or ref is not None))
    rows = {"all": row(old), "in contact": row(new), **({"ref": row(ref)} if ref is not None else {})}
    for k in np.flatnonzero(keep):
        print(f"{old['z'].values[k]:5.1f} " + " ".join(f"{rows[w][c][k]:18.4f}" for c in range(3)
                                                       for w in rows))
    change = {name: float(np.nanmax(np.abs(rows["in contact"][c][keep] - rows["all"][c][keep])))
              for c, name in enumerate(("vx_over_V", "sqrt_Tx_over_V", "contacts_per_sample"))}
    print(json.dumps({"open_share": share_open, "largest_change": change}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
