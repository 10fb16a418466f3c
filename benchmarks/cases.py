"""Production steps of the shear cell for any case: sweeps, step time, seconds per time unit.

For checks beside benchmarks/convergence.py (which fixes V~ = 1, M~ = 0.2): a heavier wall
(--M 2), a slow case with larger steps (--V 0.1 --dt-max 0.02). The cell is built from the
workflow's packing (`snakemake -j1 results/prepared/N10000_seed1.nc`), sheared for
--shear-time time units sqrt(d/g) with the default solver, then --steps steps are timed with
each --momentum value (0 = plain NLGS) from the same state, on --threads threads.

Usage: python benchmarks/cases.py --n 10000 --M 2 [--V 1] [--dt-max 2e-3] [--shear-time 0.4]
The last line printed is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numba

sys.path.insert(0, str(Path(__file__).parent))

from convergence import load_packing, log  # noqa: E402
from wallfriction.simulate import CaseSpec, build_case  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--V", type=float, default=1.0)
    ap.add_argument("--M", type=float, default=0.2)
    ap.add_argument("--mu-pw", type=float, default=0.3)
    ap.add_argument("--dt-max", type=float, default=2e-3)
    ap.add_argument("--shear-time", type=float, default=0.4, help="time units of shear before timing")
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--momentum", type=float, nargs="+", default=[0.9, 0.0])
    ap.add_argument("--threads", type=int, default=min(2, numba.config.NUMBA_NUM_THREADS))
    args = ap.parse_args(argv)

    numba.set_num_threads(args.threads)
    spec = CaseSpec(case="bench", V=args.V, M=args.M, mu_pw=args.mu_pw, dt_max=args.dt_max)
    sim = build_case(spec, load_packing(args.n))
    shear_steps = round(args.shear_time / spec.dt)
    t = time.perf_counter()
    for s in range(shear_steps):
        sim.step(spec.dt)
        if s % 100 == 0:
            log(f"shear step {s}/{shear_steps} ({time.perf_counter() - t:.0f} s)")
    state = sim.state_dict()
    out = {"benchmark": "cases", "n_grains": args.n, "V": args.V, "M": args.M, "mu_pw": args.mu_pw,
           "dt": spec.dt, "shear_steps": shear_steps, "threads": args.threads, "runs": {}}
    for beta in args.momentum:
        sim.load_state_dict(state)
        sim.settings.momentum = beta
        sweeps, ms, overlap = [], [], 0.0
        for _ in range(args.steps):
            t = time.perf_counter()
            rep = sim.step(spec.dt)
            ms.append(1e3 * (time.perf_counter() - t))
            sweeps.append(rep.sweeps)
            overlap = max(overlap, rep.max_overlap)
        med = statistics.median(ms)
        run = {"sweeps": sweeps, "sweeps_per_step_median": statistics.median(sweeps), "step_ms_median": med,
               "seconds_per_time_unit": med * 1e-3 / spec.dt,
               "capped_steps": sum(s >= sim.settings.max_sweeps for s in sweeps), "max_overlap": overlap}
        out["runs"][f"momentum_{beta:g}"] = run
        log(f"momentum {beta:g}: {json.dumps(run)}")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
