"""The overlaps a state stores, per slice along z, beside the phi of profiles run from it.

Reads a packing or state file (``positions``, ``radii``, the walls) or a raw file's last
sample, and prints per 2 d slice the overlapping pairs, their mean overlap, the volumetric
strain they store (reduce/overlaps.py) and the state's own phi (one snapshot, with the
reduction's exact sphere-slice volumes); with ``--profiles RUN REF`` also each profile's phi
and the relative differences RUN / REF - 1 and STATE / REF - 1, to set the stored strain
beside them. A snapshot of a creeping bed stands in for a profile only roughly: the plain
V~ = 0.1 state at 300 d differs from its own next 70 d average by up to 0.9 % in a slice
(docs/notes/2026-12-22-proj-shear-in-steady.md at commit 2276497). The last line is one JSON object:
``overlapping_pairs``, ``mean_overlap``, ``max_overlap``, ``bed_strain`` (sum of delta l
over the bed's volume, floor to top wall), ``peak_strain`` with its slice ``peak_z``, and
``phi_bed_state`` (the state's mean phi over the bed's slices, BED_MARGIN in from each wall,
as the accuracy study's phi_bed) with ``phi_bed_run`` and ``phi_bed_ref`` over the same
slices when profiles are given.

Usage: python benchmarks/overlap_strain.py STATE [--profiles RUN.nc REF.nc] [--width 2]
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import xarray as xr

from wallfriction.reduce.overlaps import grain_gaps, overlap_strain, stored_strain
from wallfriction.reduce.slabs import bin_sum, volume_fractions
from wallfriction.studies.accuracy_paper import BED_MARGIN


def snapshot_phi(pos, rad, lx, ly, edges):
    """phi per slice of one configuration: each grain's exact volume share in each slice."""
    idx, sl, frac = volume_fractions(pos[:, 2], rad, edges)
    solid = bin_sum(sl, frac * (4.0 / 3.0) * np.pi * rad[idx] ** 3, len(edges) - 1)
    return solid / (lx * ly * np.diff(edges))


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
    phi = snapshot_phi(pos, rad, lx, ly, edges)
    # the bed's slices: wholly between the floor's spheres and the top wall's, less the accuracy
    # study's margin at each wall (its phi_bed)
    zc = s["z"]
    bed = (edges[:-1] >= floor) & (edges[1:] <= top)
    bed &= (zc >= zc[bed].min() + BED_MARGIN) & (zc <= zc[bed].max() - BED_MARGIN)
    profiles = [xr.open_dataset(p) for p in args.profiles] if args.profiles else None
    print("z  pairs  mean_overlap  stored_strain  phi_state"
          + ("  phi_run  phi_ref  run/ref-1  state/ref-1" if profiles else ""))
    phi_bed = {"phi_bed_state": float(phi[bed].mean())}
    if profiles:
        prof_phi = [np.array([float(p["phi"].sel(z=z)) if z in p["z"].values else np.nan
                              for z in s["z"]]) for p in profiles]
        phi_bed.update(phi_bed_run=float(prof_phi[0][bed].mean()), phi_bed_ref=float(prof_phi[1][bed].mean()))
    for k, z in enumerate(s["z"]):
        line = f"{z:5.1f} {s['count'][k]:6d} {s['mean_overlap'][k]:.2e} {s['strain'][k]:.2e}  {phi[k]:.4f}"
        if profiles:
            a, b = prof_phi[0][k], prof_phi[1][k]
            line += f"  {a:.4f} {b:.4f} {a / b - 1:+.4f} {phi[k] / b - 1:+.4f}" if b > 0 else ""
        print(line)
    k = int(np.argmax(s["strain"]))
    print(json.dumps({"overlapping_pairs": len(delta),
                      "mean_overlap": float(delta.mean()) if len(delta) else 0.0,
                      "max_overlap": s["max_overlap"],
                      "bed_strain": stored_strain(g, lx * ly * (top - floor)),
                      "peak_strain": float(s["strain"][k]), "peak_z": float(s["z"][k]), **phi_bed}))


if __name__ == "__main__":
    main()
