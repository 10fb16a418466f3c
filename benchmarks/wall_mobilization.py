"""Where two runs' sidewall friction differs: mu_w / mu_pw = mobilization * alignment, per slice.

Reads raw records (simulate's or the LAMMPS reference's, results/accuracy_paper/raw/...) and
prints per slice each run's mu_w / mu_pw, its two factors (analysis/wall_mobilization.py:
the share of the Coulomb bound the contacts use, and the share of the tangential force along
x) and the normal-force share of contacts at the bound. The last line is one JSON object,
{label: {z, mu_w_over_mu_pw, mobilization, alignment, sliding, n_contacts_per_sample}}, for
the slices up to ``--z-max``.

Usage: python benchmarks/wall_mobilization.py LABEL=RAW.nc [LABEL=RAW.nc ...] [--width 2] [--z-max 20]
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import xarray as xr

from wallfriction.analysis.wall_mobilization import mobilization_profile


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="LABEL=RAW.nc")
    ap.add_argument("--width", type=float, default=2.0)
    ap.add_argument("--z-max", type=float, default=20.0, help="the highest slice centre shown (d)")
    args = ap.parse_args(argv)
    out = {}
    for item in args.runs:
        label, _, path = item.partition("=")
        with xr.open_dataset(path, engine="netcdf4") as ds:
            prof = mobilization_profile(ds, width=args.width)
            n_samples = ds.sizes["sample"]
            mu_pw = float(ds["mu_pw"])
        keep = prof["z"] <= args.z_max
        out[label] = {"z": prof["z"][keep].tolist(),
                      "mu_w_over_mu_pw": (prof["mu_w"][keep] / mu_pw).tolist(),
                      **{k: prof[k][keep].tolist() for k in ("mobilization", "alignment", "sliding")},
                      "n_contacts_per_sample": (prof["n_contacts"][keep] / n_samples).tolist()}
    print(f"{'run':<24} {'z':>5} {'mu_w/mu_pw':>10} {'mobiliz.':>9} {'align.':>7} {'sliding':>8} "
          f"{'contacts':>9}")
    for label, p in out.items():
        for i, z in enumerate(p["z"]):
            print(f"{label:<24} {z:5.1f} {p['mu_w_over_mu_pw'][i]:10.3f} {p['mobilization'][i]:9.3f} "
                  f"{p['alignment'][i]:7.3f} {p['sliding'][i]:8.3f} {p['n_contacts_per_sample'][i]:9.1f}")
    # strict JSON: a slice without contacts is null
    print(json.dumps({label: {k: [None if np.isnan(x) else x for x in v] for k, v in p.items()}
                      for label, p in out.items()}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
