"""The same shear cell in LAMMPS soft-sphere DEM, for a cost comparison (optional extra ``lammps``).

The cell is studies/reference_dem.py's (the accuracy study's reference): Hookean contacts with
history, kn = 2e5 m g / d, dt = 1e-4 sqrt(d/g), one MPI rank in this process.

    pip install -e ".[lammps]"
    python benchmarks/lammps_cell.py --packing results/prepared/N2000_seed1.nc --steps 2000

Prints one JSON object as its last line: ms per step and seconds per time unit sqrt(d/g).

    python benchmarks/lammps_cell.py --packing archive/paper_random/prepared/N10000_seed1.nc \
        --steps 3000 --threads 1,2 --rounds 3

times the OPENMP package's threads against one (studies.yaml's accuracy_paper.reference_threads):
the thread counts alternate, a fresh cell each round, and the last line gives each count's
median wall and CPU seconds per time unit and the wall-time ratio to the first count. Run it
on idle cores: OpenMP threads spin at their barriers, so a busy core slows them all.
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
                          mu_pw: float = 0.3, steps: int = 2000, warm_steps: int = 200,
                          threads: int = 1) -> dict:
    """Run the cell for ``warm_steps`` then time ``steps``; returns the timing figures."""
    cell = reference_dem.Cell(packing, V=V, M=M, mu_pw=mu_pw, mu=mu, threads=threads)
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
            "lammps_ranks": 1, "lammps_threads": threads, "lammps_kn": cell.kn,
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
    ap.add_argument("--threads", default="1", help="OpenMP thread counts to compare, e.g. 1,2")
    ap.add_argument("--rounds", type=int, default=1, help="timed runs per thread count, alternating")
    args = ap.parse_args(argv)
    packing = read_packing(args.packing)
    counts = [int(t) for t in args.threads.split(",")]
    if counts == [1] and args.rounds == 1:
        out = seconds_per_time_unit(packing, V=args.V, M=args.M, steps=args.steps)
        out["n_grains"] = int(len(packing["radii"]))
        print(json.dumps(out))
        return
    rounds = {t: [] for t in counts}
    for r in range(args.rounds):
        for t in counts:
            out = seconds_per_time_unit(packing, V=args.V, M=args.M, steps=args.steps, threads=t)
            rounds[t].append(out)
            print(json.dumps({"round": r, **out}), flush=True)
    wall = {t: float(np.median([o["lammps_seconds_per_time_unit"] for o in rounds[t]])) for t in counts}
    cpu = {t: float(np.median([o["lammps_cpu_seconds_per_time_unit"] for o in rounds[t]])) for t in counts}
    print(json.dumps({"n_grains": int(len(packing["radii"])), "steps": args.steps, "rounds": args.rounds,
                      "wall_seconds_per_time_unit": wall, "cpu_seconds_per_time_unit": cpu,
                      "wall_ratio_to_first": {t: wall[counts[0]] / wall[t] for t in counts}}))


if __name__ == "__main__":
    main()
