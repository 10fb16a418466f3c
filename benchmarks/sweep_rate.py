"""Sweep throughput at fixed threads and slabs: the solve kernels alone, on one frozen step.

benchmarks/solver.py measures a whole step with the adaptive thread choice on, which picks one
or two threads from its own timings; two runs can then differ by 40 % for that reason alone.
Here every mode is fixed: the bed of benchmarks/solver.py (its cache), one step prepared, then
``--sweeps`` sweeps of the solve loop (tol 0: no early stop) repeated ``--repeats`` times from
the same start, for each of: serial (slabs 1, one thread), slabs 2 on one thread, slabs 2 on
two threads; plain NLGS and momentum 0.9. Reported: the median microseconds per sweep and
contact updates per second.

    python benchmarks/sweep_rate.py [--n 2000] [--sweeps 200] [--repeats 7]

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

from solver import box_scene, deposit  # noqa: E402
from wallfriction.engine import Simulation, SolverSettings  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--sweeps", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args(argv)
    log = lambda s: print(s, file=sys.stderr, flush=True)  # noqa: E731
    pos, radii, vel, omega = deposit(args.n, 1, log)
    out = {"n_grains": args.n, "sweeps": args.sweeps, "repeats": args.repeats}
    h = 1e-3
    for slabs, threads in ((1, 1), (2, 1), (2, 2)):
        for beta in (0.0, 0.9):
            numba.set_num_threads(threads)
            sim = Simulation(box_scene(pos, radii), SolverSettings(tol=1.666e-4, slabs=slabs, momentum=beta,
                                                                   adaptive_threads=False))
            sim.v[:], sim.w[:] = vel, omega
            for _ in range(3):
                sim.step(h)
            sim.prepare(h)
            start = (sim.v.copy(), sim.w.copy(), sim.wall_v.copy(), sim.cs.impulse.copy())
            times = []
            for _ in range(args.repeats + 1):  # the first compiles or loads the kernels
                sim.v[:], sim.w[:], sim.wall_v[:], sim.cs.impulse[:] = start
                t = time.perf_counter()
                sim.solve(0.0, args.sweeps)
                times.append(time.perf_counter() - t)
            us = 1e6 * statistics.median(times[1:]) / args.sweeps
            name = f"slabs{slabs}_threads{threads}_{'momentum' if beta else 'plain'}"
            out[f"{name}_us_per_sweep"] = us
            out[f"{name}_updates_per_s"] = sim.cs.n / (us * 1e-6)
            log(f"{name}: {us:.1f} us per sweep, {sim.cs.n} contacts")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
