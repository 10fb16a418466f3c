"""The overlaps a state stores, per slice along z, beside the phi of profiles run from it.

Reads a packing or state file (``positions``, ``radii``, the walls) or a raw file's last
sample, and prints per 2 d slice the overlapping pairs, their mean overlap and the
volumetric strain they store (analysis/overlaps.py); with ``--profiles RUN REF`` also each
profile's phi and the relative difference, to set the stored strain beside it. The last line
is one JSON object: ``overlapping_pairs``, ``mean_overlap``, ``max_overlap``,
``bed_strain`` (sum of delta l over the bed's volume, floor to top wall) and ``peak_strain``
with its slice ``peak_z``.

Usage: python benchmarks/overlap_strain.py STATE [--profiles RUN.nc REF.nc] [--width 2]
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import xarray as xr

from wallfriction.analysis.overlaps import grain_gaps, overlap_strain, stored_strain


def load(path):
    ds = xr.open_dataset(path)
    if "positions" in ds:
        floor, top = ds["bottom_positions"].values[:, 2].max(), ds["top_positions"].values[:, 2].min()
        return (ds["positions"].values, ds["radii"].values, float(ds["box_lx"]), float(ds["box_ly"]),
                float(floor), float(top))
    pos = ds["position"].values[-1]
    # a raw file keeps no wall spheres: the bed spans the grains
    return (pos, ds["radius"].values, float(ds.attrs["box_lx"]), float(ds.attrs["box_ly"]),
            float(pos[:, 2].min()), float(pos[:, 2].max()))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("state")
    ap.add_argument("--profiles", nargs=2, metavar=("RUN", "REF"))
    ap.add_argument("--width", type=float, default=2.0)
    args = ap.parse_args(argv)
    pos, rad, lx, ly, floor, top = load(args.state)
    edges = np.arange(0.0, pos[:, 2].max() + rad.max() + args.width, args.width)
    g = grain_gaps(pos, rad, lx)
    s = overlap_strain(g, lx, ly, edges)
    delta = -g["gap"][g["gap"] < 0]
    profiles = [xr.open_dataset(p) for p in args.profiles] if args.profiles else None
    print("z  pairs  mean_overlap  stored_strain" + ("  phi_run  phi_ref  rel_diff" if profiles else ""))
    for k, z in enumerate(s["z"]):
        line = f"{z:5.1f} {s['count'][k]:6d} {s['mean_overlap'][k]:.2e} {s['strain'][k]:.2e}"
        if profiles and all(z in p["z"].values for p in profiles):
            a, b = (float(p["phi"].sel(z=z)) for p in profiles)
            line += f"  {a:.4f} {b:.4f} {a / b - 1:+.4f}" if b > 0 else ""
        print(line)
    k = int(np.argmax(s["strain"]))
    print(json.dumps({"overlapping_pairs": len(delta),
                      "mean_overlap": float(delta.mean()) if len(delta) else 0.0,
                      "max_overlap": s["max_overlap"],
                      "bed_strain": stored_strain(g, lx * ly * (top - floor)),
                      "peak_strain": float(s["strain"][k]), "peak_z": float(s["z"][k])}))


if __name__ == "__main__":
    main()
