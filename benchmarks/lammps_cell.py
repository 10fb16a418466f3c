"""The same shear cell in LAMMPS soft-sphere DEM, for a cost comparison (optional extra ``lammps``).

The cell is studies/reference_dem.py's (the accuracy study's reference): Hookean contacts with
history, kn = 2e5 m g / d, dt = 1e-4 sqrt(d/g), one MPI rank in this process.

    pip install -e ".[lammps]"
    python benchmarks/lammps_cell.py --packing results/prepared/N2000_seed1.nc --steps 2000

Prints one JSON object as its last line: ms per step and seconds per time unit sqrt(d/g).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from wallfriction.studies import reference_dem


def available() -> bool:
    return reference_dem.available()


def seconds_per_time_unit(packing: dict, V: float = 1.0, M: float = 0.2, mu: float = 0.5,
                          mu_pw: float = 0.3, steps: int = 2000, warm_steps: int = 200) -> dict:
    """Run the cell for ``warm_steps`` then time ``steps``; returns the timing figures."""
    cell = reference_dem.Cell(packing, V=V, M=M, mu_pw=mu_pw, mu=mu)
    cell.run(warm_steps * cell.dt)
    z0 = cell.sample()["top_z"]
    cpu, t = time.process_time(), time.perf_counter()
    cell.run(steps * cell.dt)
    wall, cpu = time.perf_counter() - t, time.process_time() - cpu
    s = cell.sample()
    cell.close()
    ms = 1e3 * wall / steps
    return {"lammps_ms_per_step": ms, "lammps_dt": cell.dt,
            "lammps_seconds_per_time_unit": ms * 1e-3 / cell.dt,
            "lammps_cpu_seconds_per_time_unit": cpu / (steps * cell.dt), "lammps_steps": steps,
            "lammps_ranks": 1, "lammps_kn": cell.kn,
            # sanity: the lid holds (moves by a small fraction of d) and nothing blows up
            "lammps_top_dz": s["top_z"] - z0,
            "lammps_grain_vmax": float(np.abs(s["velocity"]).max())}


def main(argv=None):
    from wallfriction.io.packing import read_packing

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--packing", required=True)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--V", type=float, default=1.0)
    ap.add_argument("--M", type=float, default=0.2)
    args = ap.parse_args(argv)
    packing = read_packing(args.packing)
    out = seconds_per_time_unit(packing, V=args.V, M=args.M, steps=args.steps)
    out["n_grains"] = int(len(packing["radii"]))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
