"""What a paper-scale case costs: the old settings against config.yaml's defaults, in one run.

The N = 10000 cell at V~ = 1, M~ = 0.2, mu_pw = 0.3, from one sheared state: each setting runs
``--warm`` d to settle its solver (warm-start impulses, the slab threads), then ``--timed`` d
whose CPU time is the figure: CPU seconds per d of bottom-wall displacement. The old settings
are the ones before the paper-cost study (tol 1.666e-4, displacement per step 2e-3, cap 1000,
momentum 0.9); the defaults are config.yaml's (its V~ = 1 case group). With the ``lammps``
extra the LAMMPS reference cell (studies/reference_dem.py) runs from the same state too.

    python benchmarks/paper_cost.py [--state STATE.nc] [--threads 1] [--timed 1.0]

The sheared state: ``--state`` (a packing file, e.g. a run's --final-state), or else one made
once and cached in benchmarks/.cache (benchmarks/threads.py's packing sheared ``--shear-in`` d
with the defaults). The last line printed is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

OLD = {"tol": 1.666e-4, "displacement_per_step": 2.0e-3, "dt_max": 2.0e-3, "max_sweeps": 1000,
       "momentum": 0.9}
CASE = {"V": 1.0, "M": 0.2, "mu_pw": 0.3}


def default_settings(config_path="config.yaml") -> dict:
    """config.yaml's simulate and solver settings for the V~ = 1, M~ = 0.2, mu_pw = 0.3 case."""
    from wallfriction import workflow as wf

    config = wf.load_config([config_path])
    spec = wf.case_spec(config, wf.case_id(**CASE))
    return {k: spec[k] for k in ("tol", "displacement_per_step", "dt_max", "max_sweeps", "momentum")}


def sheared_state(shear_in: float, threads: int) -> Path:
    import numba

    from threads import CACHE, packing_path
    from wallfriction.io.packing import write_packing
    from wallfriction.scenes.shear_cell import packing_from_state
    from wallfriction.simulate import CaseSpec, build_case

    path = CACHE / f"paper_cost_state_N10000_shear{shear_in:g}.nc"
    if path.exists():
        return path
    import numpy as np

    with np.load(packing_path(10000, 1)) as d:
        packing = {k: d[k] for k in d.files}
    numba.set_num_threads(threads)
    spec = CaseSpec(case="paper_cost", **CASE, **default_settings())
    sim = build_case(spec, packing)
    for k in range(round(shear_in / (spec.V * spec.dt))):
        sim.step(spec.dt)
        if k % 500 == 0:
            print(f"shear-in: {k * spec.dt * spec.V:.1f} / {shear_in:g} d", file=sys.stderr, flush=True)
    write_packing(packing_from_state(sim, packing), path)
    return path


def cpu_seconds_per_d(state: dict, settings: dict, warm: float, timed: float) -> dict:
    import numpy as np

    from wallfriction.simulate import CaseSpec, build_case

    spec = CaseSpec(case="paper_cost", **CASE, **settings)
    sim = build_case(spec, state)
    h = spec.dt
    for _ in range(max(1, round(warm / (spec.V * h)))):
        sim.step(h)
    steps = max(1, round(timed / (spec.V * h)))
    sweeps = []
    cpu, wall = time.process_time(), time.perf_counter()
    for _ in range(steps):
        sweeps.append(sim.step(h).sweeps)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    disp = steps * h * spec.V
    return {"cpu_seconds_per_d": cpu / disp, "wall_seconds_per_d": wall / disp, "steps": steps,
            "dt": h, "sweeps_median": float(np.median(sweeps)), "sweeps_max": int(max(sweeps))}


def lammps_cpu_seconds_per_d(state: dict, warm: float, timed: float) -> float | None:
    from wallfriction.studies import reference_dem

    if not reference_dem.available():
        return None
    cell = reference_dem.Cell(state, **CASE)
    cell.run(warm / CASE["V"])
    cpu = time.process_time()
    cell.run(timed / CASE["V"])
    cpu = time.process_time() - cpu
    cell.close()
    return cpu / timed


def main(argv=None) -> None:
    import numba

    from wallfriction.io.packing import read_packing

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--state", help="sheared state (packing file); default: made once and cached")
    ap.add_argument("--shear-in", type=float, default=20.0, help="d of shearing for the cached state")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--warm", type=float, default=0.2, help="d before the timed part")
    ap.add_argument("--timed", type=float, default=1.0, help="d timed per setting")
    ap.add_argument("--config", default="config.yaml")
    ap.add_argument("--only-default", action="store_true",
                    help="time config.yaml's defaults alone (no old settings, no LAMMPS, no speedup): "
                    "for comparing two versions of the code (benchmarks/compare_versions.py)")
    args = ap.parse_args(argv)
    numba.set_num_threads(args.threads)
    state_path = Path(args.state) if args.state else sheared_state(args.shear_in, args.threads)
    state = read_packing(state_path)
    default = default_settings(args.config)
    out = {"state": str(state_path), "n_grains": int(len(state["radii"])), "threads": args.threads,
           "timed_displacement": args.timed, "old_settings": OLD, "default_settings": default}
    runs = (("default", default),) if args.only_default else (("old", OLD), ("default", default))
    for name, settings in runs:
        r = cpu_seconds_per_d(state, settings, args.warm, args.timed)
        print(f"{name}: {json.dumps(r)}", file=sys.stderr, flush=True)
        out[f"cpu_seconds_per_d_{name}"] = r["cpu_seconds_per_d"]
        out[f"{name}_detail"] = r
    if args.only_default:
        print(json.dumps(out))
        return
    out["speedup"] = out["cpu_seconds_per_d_old"] / out["cpu_seconds_per_d_default"]
    lmp = lammps_cpu_seconds_per_d(state, 0.05, min(args.timed, 0.5))
    if lmp is not None:
        out["lammps_cpu_seconds_per_d"] = lmp
    print(json.dumps(out))


if __name__ == "__main__":
    main()
