"""Time and peak memory of the per-case reduction on a paper-scale raw record.

Writes a synthetic raw file shaped like a paper-scale case (10,000 grains, ``--samples``
samples, about 1,800 sidewall contacts per sample, the simulate step's encoding), then runs the
reduce step on it in a child process (``python -m wallfriction reduce``), and a child that only
imports what the step imports, for the baseline memory. Prints one JSON object as its last line:
``reduce_seconds`` (wall time of the child), ``peak_rss_mb`` of the child, ``baseline_rss_mb``,
``n_grains``, ``n_samples``, ``raw_file_mb``. Memory stays flat in the number of samples when the
reduction streams (compare ``--samples 100`` and ``--samples 400``).

Usage: python benchmarks/reduce.py [--grains 10000] [--samples 100]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_PEAK = ("import resource, runpy, sys; sys.argv = {argv!r}; "
         "exec({code!r}); "
         "print('PEAK', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, file=sys.stderr)")


def _child(code, argv):
    res = subprocess.run([sys.executable, "-c", _PEAK.format(code=code, argv=argv)],
                         capture_output=True, text=True, check=True)
    peak = [float(line.split()[1]) for line in res.stderr.splitlines() if line.startswith("PEAK")]
    return peak[0]


def synthetic_raw(n, samples, seed=0):
    import numpy as np
    import xarray as xr

    rng = np.random.default_rng(seed)
    f4 = np.float32
    pos = np.empty((samples, n, 3), f4)
    pos[..., 0] = rng.uniform(0, 20, (samples, n))
    pos[..., 1] = rng.uniform(0.5, 9.5, (samples, n))
    pos[..., 2] = rng.uniform(1, 46, (samples, n))
    vel = rng.normal(0, 0.1, (samples, n, 3)).astype(f4)
    vel[..., 0] += np.exp(-pos[..., 2] / 5.0)
    moment = rng.normal(0, 1, (samples, n, 4)).astype(f4)
    counts = rng.integers(1700, 1900, samples)
    total = int(counts.sum())
    grains = rng.integers(0, n, total)
    point = np.column_stack([rng.uniform(0, 20, total), rng.integers(0, 2, total) * 10.0,
                             rng.uniform(1, 46, total)]).astype(f4)
    force = rng.normal(0, 1, (total, 3)).astype(f4)
    ds = xr.Dataset({
        "position": (("sample", "grain", "xyz"), pos), "velocity": (("sample", "grain", "xyz"), vel),
        "contact_moment": (("sample", "grain", "moment"), moment),
        "radius": ("grain", rng.uniform(0.45, 0.55, n)),
        "side_count": ("sample", counts.astype(np.int32)),
        "side_grain": ("side_contact", grains.astype(np.int32)),
        "side_wall": ("side_contact", (point[:, 1] > 5).astype(np.int8)),
        "side_point": (("side_contact", "xyz"), point), "side_force": (("side_contact", "xyz"), force),
        "V": 1.0, "M": 0.2, "mu_pw": 0.3,
    }, coords={"time": ("sample", np.arange(samples, dtype=float))})
    return ds


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grains", type=int, default=10000)
    ap.add_argument("--samples", type=int, default=100)
    ap.add_argument("--spec", default="{}", help="reduce options (JSON)")
    ap.add_argument("--write", help=argparse.SUPPRESS)  # child: write the synthetic file only
    args = ap.parse_args(argv)
    if args.write:
        from wallfriction.simulate import _encoding

        ds = synthetic_raw(args.grains, args.samples)
        ds.to_netcdf(args.write, engine="netcdf4", encoding=_encoding(ds))
        return
    # The parent stays small and writes nothing itself: a child's peak RSS starts from its
    # parent's on Linux (ru_maxrss survives fork and exec).
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "raw.nc"
        subprocess.run([sys.executable, __file__, "--grains", str(args.grains), "--samples",
                        str(args.samples), "--write", str(path)], check=True)
        size = path.stat().st_size / 1e6
        baseline = _child("import xarray, wallfriction.reduce.profiles, wallfriction.cli", [])
        t = time.perf_counter()
        peak = _child("from wallfriction.cli import main; main()",
                      ["wallfriction", "reduce", "--raw", str(path), "--spec", args.spec,
                       "-o", str(Path(tmp) / "p.nc")])
        seconds = time.perf_counter() - t
    print(json.dumps({"benchmark": "reduce", "n_grains": args.grains, "n_samples": args.samples,
                      "raw_file_mb": round(size, 1), "reduce_seconds": round(seconds, 2),
                      "peak_rss_mb": round(peak, 1), "baseline_rss_mb": round(baseline, 1)}))


if __name__ == "__main__":
    main()
